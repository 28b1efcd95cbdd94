# Video and image sources (FFmpeg's reader, OpenCV's codecs behind a module loaded on first
# use), .pts files, and frames.csv's columns and reader.
hemiface_add_library(
  NAME hemiface_io
  SRCS
    ffmpeg_reader.cc
    frames_table.cc
    opencv_io.cc
    pts_io.cc
    video_source.cc
  PUBLIC_LINK
    hemiface_util
    hemiface_geometry
    hemiface_core
    opencv_core
  PRIVATE_LINK
    PkgConfig::LIBAV
    Threads::Threads
    ${CMAKE_DL_LIBS}
)

# libhemiface_opencv_io.so: OpenCV's imgcodecs and videoio (and the 99 more libraries Debian's
# builds of them bring), loaded only when an image or video file is first read or written
# (framework/io/opencv_io.h). In the build tree it is build/lib/hemiface/, as
# PREFIX/lib/hemiface/ when installed: ../lib/hemiface beside bin/hemiface in both.
add_library(hemiface_opencv_io MODULE opencv_io_module.cc)
set_target_properties(hemiface_opencv_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/hemiface
                                                    CXX_VISIBILITY_PRESET hidden)
target_include_directories(hemiface_opencv_io PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(hemiface_opencv_io PRIVATE ${HEMIFACE_WARNINGS})
target_link_libraries(hemiface_opencv_io PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
# Whatever links the readers gets the module built too.
add_dependencies(hemiface_io hemiface_opencv_io)
