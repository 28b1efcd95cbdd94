# libFuzzer targets, one per parser (HEMIFACE_FUZZ=ON, clang only; scripts/fuzz.sh builds and
# runs them). The project libraries the targets reach are instrumented for coverage
# (fuzzer-no-link) and checked by ASan and UBSan; asserts stay on, as in HEMIFACE_SANITIZE,
# so a programmer error a bad file can reach is a finding too.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HEMIFACE_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(HEMIFACE_FUZZ_CHECKS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -UNDEBUG)
foreach(library ${HEMIFACE_FRAMEWORK_LIBRARIES} hemiface_backends)
  get_target_property(type ${library} TYPE)
  if(NOT type STREQUAL INTERFACE_LIBRARY)  # hemiface_core: headers only, nothing compiled
    target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link ${HEMIFACE_FUZZ_CHECKS})
  endif()
endforeach()

# The seeds' trainers are not what is fuzzed: sanitized but not coverage-instrumented.
hemiface_add_library(
  NAME hemiface_fuzz_model_seeds
  SRCS model_seeds.cc dlib_seed.cc
  PUBLIC_LINK hemiface_framework hemiface_backends
  PRIVATE_LINK dlib::dlib
)
target_compile_options(hemiface_fuzz_model_seeds PRIVATE ${HEMIFACE_FUZZ_CHECKS})
target_link_options(hemiface_fuzz_model_seeds PUBLIC -fsanitize=address,undefined)

hemiface_add_executable(NAME make_model_seeds SRCS make_model_seeds.cc LINK hemiface_fuzz_model_seeds)
target_compile_options(make_model_seeds PRIVATE ${HEMIFACE_FUZZ_CHECKS})

set(HEMIFACE_FUZZ_TARGETS pts_fuzz replay_csv_fuzz scheme_fuzz phantom_script_fuzz aam_model_fuzz asm_model_fuzz
                          dlib_predictor_fuzz)
foreach(target ${HEMIFACE_FUZZ_TARGETS})
  hemiface_add_executable(NAME ${target} SRCS ${target}.cc LINK hemiface_framework hemiface_backends)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${HEMIFACE_FUZZ_CHECKS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(dlib_predictor_fuzz PRIVATE dlib::dlib)

add_custom_target(hemiface_fuzz DEPENDS ${HEMIFACE_FUZZ_TARGETS} make_model_seeds)
