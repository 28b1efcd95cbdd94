# A program of your own with a measure of your own, built against the installed hemiface:
#
#   cmake -S examples/custom_measure -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-example
#   build-example/custom_measure video.mp4 --out results
#
# (With the Debian package, hemiface is found without CMAKE_PREFIX_PATH.) hemiface's own
# build also builds it, with the same targets (examples/CMakeLists.txt).
cmake_minimum_required(VERSION 3.16)
project(hemiface_custom_measure LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(NOT TARGET hemiface::cli)
  find_package(hemiface 0.1 REQUIRED)
endif()

add_executable(custom_measure custom_measure.cc)
target_compile_options(custom_measure PRIVATE -Wall -Wextra -Wpedantic)
# hemiface::measures for the Measure interface and the registry; hemiface::cli for the run.
target_link_libraries(custom_measure PRIVATE hemiface::measures hemiface::cli)
