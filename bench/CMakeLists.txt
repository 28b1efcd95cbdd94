hemiface_add_executable(
  NAME hemiface_throughput_bench
  SRCS
    naive_dlib_loop.cc
    throughput_bench.cc
  LINK
    hemiface_backends
    hemiface_measures
    dlib::dlib
)
