# The benchmarks that read or write image and video files with OpenCV directly link its
# imgcodecs and videoio (the library's own calls load them from libhemiface_opencv_io.so).
hemiface_add_executable(
  NAME hemiface_throughput_bench
  SRCS
    machine.cc
    naive_dlib_loop.cc
    throughput_bench.cc
  LINK
    hemiface_framework
    hemiface_backends
    hemiface_measures
    dlib::dlib
    opencv_imgcodecs opencv_videoio
)

hemiface_add_executable(
  NAME hemiface_shape_predictor_bench
  SRCS faces68_split.cc shape_predictor_bench.cc
  LINK hemiface_framework hemiface_backends dlib::dlib opencv_imgcodecs opencv_videoio
)

hemiface_add_executable(
  NAME hemiface_reader_bench
  SRCS machine.cc reader_bench.cc
  LINK hemiface_framework opencv_imgcodecs opencv_videoio
)

hemiface_add_executable(
  NAME hemiface_phantom3d_bench
  SRCS machine.cc phantom3d_bench.cc
  LINK hemiface_framework hemiface_backends opencv_imgcodecs opencv_videoio
)

hemiface_add_executable(
  NAME hemiface_stage_bench
  SRCS stage_bench.cc
  LINK hemiface_framework hemiface_backends hemiface_measures
)

hemiface_add_executable(
  NAME hemiface_dlib_box_relation_bench
  SRCS dlib_box_relation_bench.cc
  LINK hemiface_framework hemiface_backends dlib::dlib opencv_imgcodecs opencv_videoio
)

hemiface_add_executable(
  NAME hemiface_generic_models_bench
  SRCS
    generic_models_bench.cc
    faces68_split.cc
    facemark_aam_peer.cc
    machine.cc
  LINK hemiface_framework hemiface_backends opencv_face opencv_objdetect opencv_imgcodecs opencv_videoio
)

# Runs the hemiface executable of this build as a child process: its path is compiled in, and
# building the benchmark builds it.
hemiface_add_executable(
  NAME hemiface_long_input_memory_bench
  SRCS long_input_memory_bench.cc machine.cc
  LINK hemiface_framework nlohmann_json::nlohmann_json
)
target_compile_definitions(hemiface_long_input_memory_bench PRIVATE HEMIFACE_BINARY="$<TARGET_FILE:hemiface>")
add_dependencies(hemiface_long_input_memory_bench hemiface)

hemiface_add_executable(
  NAME hemiface_pose_bench
  SRCS machine.cc pose_bench.cc
  LINK hemiface_framework hemiface_measures
)

hemiface_add_executable(
  NAME hemiface_regression_search_bench
  SRCS regression_search_bench.cc faces68_split.cc machine.cc
  LINK hemiface_framework hemiface_backends opencv_imgcodecs opencv_videoio
)

hemiface_add_executable(
  NAME hemiface_asymmetric_refine_bench
  SRCS asymmetric_refine_bench.cc faces68_split.cc machine.cc
  LINK hemiface_framework hemiface_backends hemiface_measures opencv_imgcodecs opencv_videoio
)
