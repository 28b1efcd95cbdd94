# Helper functions with explicit source lists (no GLOB), after COLMAP's COLMAP_ADD_LIBRARY.

set(HEMIFACE_WARNINGS -Wall -Wextra -Wpedantic)

# hemiface_add_library(NAME name [SRCS ...] PUBLIC_LINK ... PRIVATE_LINK ...): a static
# library, or without SRCS an interface one (headers only, or an umbrella over others).
function(hemiface_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;PUBLIC_LINK;PRIVATE_LINK" ${ARGN})
  if(ARG_SRCS)
    add_library(${ARG_NAME} STATIC ${ARG_SRCS})
    set(usage PUBLIC)
    # Position-independent so the Python module (a shared object) can link them.
    set_target_properties(${ARG_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(${ARG_NAME} PRIVATE ${HEMIFACE_WARNINGS})
    target_link_libraries(${ARG_NAME} PUBLIC ${ARG_PUBLIC_LINK} PRIVATE ${ARG_PRIVATE_LINK})
  else()
    add_library(${ARG_NAME} INTERFACE)
    set(usage INTERFACE)
    target_link_libraries(${ARG_NAME} INTERFACE ${ARG_PUBLIC_LINK})
  endif()
  # hemiface_measures is hemiface::measures, in the tree (examples/custom_measure built with
  # the project) as in the installed package (cmake/HemifacePackage.cmake).
  string(REGEX REPLACE "^hemiface_" "" short_name ${ARG_NAME})
  set_target_properties(${ARG_NAME} PROPERTIES EXPORT_NAME ${short_name})
  add_library(hemiface::${short_name} ALIAS ${ARG_NAME})
  # Sources include "framework/core/measure.h", "measures/..." from the tree; installed, from
  # include/hemiface.
  target_include_directories(${ARG_NAME} ${usage} $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hemiface>)
endfunction()

# hemiface_embed(INPUT SYMBOL OUT_VAR): generates a C++ source defining `const unsigned char
# SYMBOL[]` and `SYMBOL##Size` (namespace hemiface) with the bytes of INPUT at build time, and
# sets OUT_VAR to it, for a target's source list.
function(hemiface_embed input symbol out_var)
  get_filename_component(name ${input} NAME)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/embedded/${name}.cc)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} -DSYMBOL=${symbol} -P ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
    DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
    COMMENT "Embedding ${name}")
  set(${out_var} ${output} PARENT_SCOPE)
endfunction()

# hemiface_add_executable(NAME name SRCS ... LINK ...)
function(hemiface_add_executable)
  cmake_parse_arguments(ARG "" "NAME;OUTPUT_NAME" "SRCS;LINK" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE ${HEMIFACE_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LINK})
  if(ARG_OUTPUT_NAME)
    set_target_properties(${ARG_NAME} PROPERTIES OUTPUT_NAME ${ARG_OUTPUT_NAME})
  endif()
endfunction()

# hemiface_add_test(FOLDER folder UNIT unit LINK ... [LABELS ...] [ENV ...] [ARGS ...])
# Builds tests/<folder>/<unit>_test.cc into its own executable; CTest name <folder>/<unit>,
# run with ARGS (e.g. a doctest filter).
# Exit code 77 means "skipped" (used when ../shared/data is absent; the test prints why).
function(hemiface_add_test)
  cmake_parse_arguments(ARG "" "FOLDER;UNIT" "LINK;LABELS;ENV;FIXTURES_REQUIRED;EXTRA_SRCS;ARGS" ${ARGN})
  # framework/pose + head_pose: CTest framework/pose/head_pose, executable test_framework_pose_head_pose.
  string(REPLACE "/" "_" target test_${ARG_FOLDER}_${ARG_UNIT})
  add_executable(${target} ${ARG_UNIT}_test.cc ${ARG_EXTRA_SRCS} $<TARGET_OBJECTS:hemiface_doctest_main>)
  # In build/tests/<top folder>/ however deep its folder (tests/framework/pose/...): from
  # there the library finds its image and video module at ../../lib/hemiface
  # (framework/io/opencv_io.cc), as it did before framework had sub-folders.
  string(REGEX REPLACE "/.*" "" top_folder ${ARG_FOLDER})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/${top_folder})
  target_compile_options(${target} PRIVATE ${HEMIFACE_WARNINGS})
  target_link_libraries(${target} PRIVATE doctest::doctest hemiface_test_support ${ARG_LINK})
  add_test(NAME ${ARG_FOLDER}/${ARG_UNIT} COMMAND ${target} ${ARG_ARGS})
  set_tests_properties(${ARG_FOLDER}/${ARG_UNIT} PROPERTIES SKIP_RETURN_CODE 77)
  if(ARG_LABELS)
    set_tests_properties(${ARG_FOLDER}/${ARG_UNIT} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
  # The tests keep their model cache (backends/common/model_cache.h) in the build folder, not the
  # user's; a test that checks the cache itself sets its own.
  set_tests_properties(${ARG_FOLDER}/${ARG_UNIT} PROPERTIES ENVIRONMENT
                       "HEMIFACE_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache;${ARG_ENV}")
  if(ARG_FIXTURES_REQUIRED)
    set_tests_properties(${ARG_FOLDER}/${ARG_UNIT} PROPERTIES FIXTURES_REQUIRED "${ARG_FIXTURES_REQUIRED}")
  endif()
endfunction()
