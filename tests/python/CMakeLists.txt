# The Python module's pytest suite, on the module in the build tree. scripts/test-package.sh
# runs the same file on the installed one.
add_test(NAME python/module
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/module_test.py)
set_tests_properties(python/module PROPERTIES
  FIXTURES_REQUIRED demo_video
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;HEMIFACE_EXECUTABLE=$<TARGET_FILE:hemiface>;HEMIFACE_DEMO_VIDEO=${PROJECT_BINARY_DIR}/demo/demo.mp4;HEMIFACE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HEMIFACE_TEST_DIR=${CMAKE_CURRENT_BINARY_DIR}/work;HEMIFACE_EXPECT_MODULE_DIR=${PROJECT_BINARY_DIR}/python;HEMIFACE_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
