# The outside example built in the tree (scripts/test-package.sh builds it against the install).
add_test(NAME examples/custom_measure
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/custom_measure_test.py $<TARGET_FILE:custom_measure>
                 ${PROJECT_BINARY_DIR}/demo/demo.mp4 ${CMAKE_CURRENT_BINARY_DIR}/custom_measure)
set_tests_properties(examples/custom_measure PROPERTIES FIXTURES_REQUIRED demo_video
                     ENVIRONMENT "HEMIFACE_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
