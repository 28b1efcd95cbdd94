add_library(hemiface_doctest_main OBJECT doctest_main.cc)
target_link_libraries(hemiface_doctest_main PRIVATE doctest::doctest)

# Helpers only (paths, synthetic faces); test cases live in the test executables.
hemiface_add_library(
  NAME hemiface_test_support
  SRCS support/phantom_faces.cc support/test_support.cc
  # The tests read and write image and video files with OpenCV directly too (the library's
  # own calls go through libhemiface_opencv_io.so, framework/io/opencv_io.h).
  PUBLIC_LINK hemiface_framework opencv_imgcodecs opencv_videoio
)
target_compile_definitions(hemiface_test_support PRIVATE
  HEMIFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HEMIFACE_BINARY_DIR="${PROJECT_BINARY_DIR}"
  HEMIFACE_EXECUTABLE="$<TARGET_FILE:hemiface>")
add_dependencies(hemiface_test_support hemiface)

# The demo video every integration test uses, generated from the packaged real photo.
add_test(NAME fixture/demo_video
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/make_demo_video.sh ${PROJECT_BINARY_DIR}/demo/demo.mp4)
set_tests_properties(fixture/demo_video PROPERTIES FIXTURES_SETUP demo_video)

# The documentation's links and images, and the README sections the code names: no build needed.
add_test(NAME docs/links COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/scripts/check_doc_links.py ${PROJECT_SOURCE_DIR})

# framework/'s layering (docs/development.md, "Layout"): every include and link of the tree in
# the dependency order, and each rule broken on purpose in the checker's own fixture trees.
# Debian's interpreter, the one python3-pytest is installed for (scripts/setup.sh), also in
# builds without the Python module.
if(Python3_EXECUTABLE)
  set(pytest_python ${Python3_EXECUTABLE})
elseif(EXISTS /usr/bin/python3)
  set(pytest_python /usr/bin/python3)
else()
  set(pytest_python python3)
endif()
add_test(NAME framework/layers
         COMMAND ${pytest_python} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/scripts/check_layers_test.py)

add_subdirectory(framework)
add_subdirectory(measures)
add_subdirectory(backends)
add_subdirectory(cli)
add_subdirectory(fuzz)
if(HEMIFACE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(HEMIFACE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
