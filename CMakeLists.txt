cmake_minimum_required(VERSION 3.16)
project(hemiface VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# dlib's templates are compiled inside our translation units and run 3-4x slower at -O2.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(HEMIFACE_BUILD_TESTS "Build the doctest suite" ON)
option(HEMIFACE_BUILD_BENCH "Build the benchmarks" ON)
option(HEMIFACE_BUILD_EXAMPLES "Build the examples" ON)
option(HEMIFACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEMIFACE_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; see scripts/fuzz.sh)" OFF)
option(HEMIFACE_BUILD_PYTHON "Build the Python module (pybind11) and its pytest suite" ON)
option(HEMIFACE_BUILD_MAN "Generate the man page hemiface.1 from the CLI's --help (help2man)" ON)

if(HEMIFACE_SANITIZE)
  # Asserts stay on in the checking build: Eigen's size checks catch a mismatched
  # expression that Release silently computes (one did in the AAM's training).
  # The checking build was most of CI's time (2026-12-17: 74 minutes, the limit 60;
  # docs/development.md). -O1, as ASan's documentation advises: about half the compile time
  # of -O3 (head_pose.cc 39 s against 66 s) and as fast a `measure` under the sanitizers.
  # UBSan without its `null` and `alignment` checks, which instrument every member access and
  # more than doubled each file's compile time (head_pose_fitter.cc 54 s against 28 s): a null
  # dereference still stops the process as ASan's SEGV report, and Eigen's own assertion on
  # unaligned arrays is on (-UNDEBUG). GCC's maybe-uninitialized warnings are false alarms
  # under the sanitizers (in Eigen and libstdc++ headers here).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment -fno-omit-frame-pointer -UNDEBUG -O1
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
  # Instrumented executables as PIE carry ~4 million relative relocations (the sanitizers'
  # metadata) that the loader applies at every start: 0.9 s against 0.65 s without PIE, and
  # the tests start hemiface hundreds of times.
  add_link_options($<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:-no-pie>)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio face objdetect)
find_package(dlib REQUIRED)
find_package(Boost 1.70 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)
# Debian's libcpp-httplib-dev is a compiled library; its pkg-config file carries the
# definitions (OpenSSL, zlib, Brotli support) its class layout was built with.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# FFmpeg's libraries, for the video reader of framework/io/ffmpeg_reader.h (OpenCV links them too).
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
if(HEMIFACE_BUILD_PYTHON)
  # Debian's interpreter: the one python3-numpy and python3-pytest are installed for and whose
  # dist-packages the .deb installs into (a pyenv or venv python3 earlier in PATH is not).
  if(EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
  endif()
  find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  set(HEMIFACE_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
      "Where the Python package goes under the prefix (Debian's path for /usr)")
endif()

# summary.json's version (framework/util/version.h) and the package's must not drift apart.
file(STRINGS framework/util/version.h version_line REGEX "kVersion = \"")
if(NOT version_line MATCHES "\"${PROJECT_VERSION}\"")
  message(FATAL_ERROR "framework/util/version.h (${version_line}) does not say project version ${PROJECT_VERSION}")
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(HemifaceHelpers)

add_subdirectory(framework)
add_subdirectory(backends)
add_subdirectory(measures)
add_subdirectory(cli)
if(HEMIFACE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(HEMIFACE_FUZZ)
  add_subdirectory(fuzz)
endif()

if(HEMIFACE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(HEMIFACE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(HEMIFACE_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

# cmake --install, the CMake package (find_package(hemiface)) and cpack -G DEB.
include(HemifacePackage)
