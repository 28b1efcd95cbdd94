# The fuzz targets' corpora and saved crashers (fuzz/) replayed in the normal suite, with the
# normal compiler and no libFuzzer: CTest name fuzz/<target>. Not hemiface_add_test: that
# compiles tests/<folder>/<unit>_test.cc once per unit, while here one runner is linked with
# each harness in turn; and these need no test support (so no CLI build).
set(HEMIFACE_FUZZ_SEED_LIBRARY_SRCS ${PROJECT_SOURCE_DIR}/fuzz/model_seeds.cc ${PROJECT_SOURCE_DIR}/fuzz/dlib_seed.cc)
add_library(hemiface_fuzz_regression_seeds STATIC ${HEMIFACE_FUZZ_SEED_LIBRARY_SRCS})
target_compile_options(hemiface_fuzz_regression_seeds PRIVATE ${HEMIFACE_WARNINGS})
target_link_libraries(hemiface_fuzz_regression_seeds PUBLIC hemiface_framework hemiface_backends PRIVATE dlib::dlib)

# target -> the generated valid model it also gets (model_seeds.h), if any.
set(HEMIFACE_FUZZ_REGRESSIONS
    pts_fuzz: replay_csv_fuzz: scheme_fuzz: phantom_script_fuzz: aam_model_fuzz:TinyAamModelBytes
    asm_model_fuzz:TinyAsmModelBytes dlib_predictor_fuzz:TinyDlibPredictorBytes)
foreach(entry ${HEMIFACE_FUZZ_REGRESSIONS})
  string(REPLACE ":" ";" parts "${entry}:")
  list(GET parts 0 target)
  list(GET parts 1 seed)
  set(test_target test_fuzz_${target})
  add_executable(${test_target} fuzz_regression_test.cc ${PROJECT_SOURCE_DIR}/fuzz/${target}.cc
                                $<TARGET_OBJECTS:hemiface_doctest_main>)
  target_compile_options(${test_target} PRIVATE ${HEMIFACE_WARNINGS})
  target_compile_definitions(${test_target} PRIVATE HEMIFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    HEMIFACE_FUZZ_TARGET="${target}")
  target_link_libraries(${test_target} PRIVATE doctest::doctest hemiface_framework hemiface_backends)
  if(seed)
    target_compile_definitions(${test_target} PRIVATE HEMIFACE_FUZZ_GENERATED_SEED=${seed})
    target_link_libraries(${test_target} PRIVATE hemiface_fuzz_regression_seeds)
  endif()
  add_test(NAME fuzz/${target} COMMAND ${test_target})
endforeach()
target_link_libraries(test_fuzz_dlib_predictor_fuzz PRIVATE dlib::dlib)
