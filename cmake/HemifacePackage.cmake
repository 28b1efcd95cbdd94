# What `cmake --install` puts under the prefix, the CMake package an outside project finds with
# find_package(hemiface), and the Debian package `cpack -G DEB` makes from the same install.
#
# The libraries are static (position-independent, for the Python module): the binary, the
# Python module and an outside program each carry the code they use, so nothing depends on a
# shared library's ABI staying put between 0.x versions, a prefix needs no rpath or ldconfig,
# and dlib's templates stay compiled at -O3 in our own objects. Their private dependencies
# (dlib, OpenSSL, FFmpeg's libraries, Boost.Program_options) are link-only in the exported targets, and
# hemifaceConfig.cmake finds them.

include(CMakePackageConfigHelpers)

set(HEMIFACE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hemiface)

install(TARGETS hemiface RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Where framework/io/opencv_io.cc looks for it: ../lib/hemiface beside bin/hemiface.
install(TARGETS hemiface_opencv_io LIBRARY DESTINATION lib/hemiface)
install(TARGETS ${HEMIFACE_FRAMEWORK_LIBRARIES} hemiface_framework hemiface_backends hemiface_measures hemiface_cli
        EXPORT hemifaceTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# Public headers, in the layout the sources include them by ("framework/core/measure.h").
install(DIRECTORY framework measures DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hemiface
        FILES_MATCHING PATTERN "*.h" PATTERN "data" EXCLUDE)
# dlib's types stay inside backends/dlib/: the header of its flat predictor is not installed.
install(DIRECTORY backends DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hemiface
        FILES_MATCHING PATTERN "*.h" PATTERN "flat_shape_predictor.h" EXCLUDE)
install(FILES cli/measure_video.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hemiface/cli)

install(EXPORT hemifaceTargets NAMESPACE hemiface:: DESTINATION ${HEMIFACE_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/hemifaceConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/hemifaceConfig.cmake
                              INSTALL_DESTINATION ${HEMIFACE_CMAKE_INSTALL_DIR})
# 0.x: a minor version may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hemifaceConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hemifaceConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/hemifaceConfigVersion.cmake
        DESTINATION ${HEMIFACE_CMAKE_INSTALL_DIR})

install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(DIRECTORY examples/custom_measure DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)

# cpack -G DEB: hemiface_<version>_amd64.deb of the same install, prefix /usr. The shared
# libraries the binary and the Python module load give the Depends (dpkg-shlibdeps); the rest
# are files read or programs run at run time.
set(CPACK_PACKAGE_NAME hemiface)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "facial asymmetry per video frame: CLI, C++ library and Python module")
set(CPACK_PACKAGE_CONTACT "hemiface developers <hemiface@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_SOURCE_DIR}/cmake/debian/prerm)
# libdlib-data: the default dlib model (/usr/share/dlib/shape_predictor_68_face_landmarks.dat;
# its licence forbids commercial use). python3-numpy: the Python module's arrays.
set(hemiface_depends "libdlib-data")
if(HEMIFACE_BUILD_PYTHON)
  # The module is built for this interpreter's minor version (its file name says cpython-3XY).
  math(EXPR HEMIFACE_NEXT_PYTHON_MINOR "${Python3_VERSION_MINOR} + 1")
  string(APPEND hemiface_depends ", python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}~), "
         "python3 (<< ${Python3_VERSION_MAJOR}.${HEMIFACE_NEXT_PYTHON_MINOR}), python3-numpy")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${hemiface_depends}")
# gnuplot: the report's plots (without it report.html has none); pandas: measure() returns a
# DataFrame; matplotlib's data: the photo \`hemiface phantom\` uses without --image; the -dev
# packages: building against the CMake package (find_dependency).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox, python3-pandas, python-matplotlib-data")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake, g++, libeigen3-dev, libopencv-dev, libopencv-contrib-dev, libdlib-dev, \
libboost-program-options-dev, nlohmann-json3-dev, libssl-dev, pkg-config, libavformat-dev, libavcodec-dev, \
libswscale-dev")
include(CPack)
