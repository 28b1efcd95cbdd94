hemiface_add_library(
  NAME hemiface_backends
  SRCS
    builtin_trackers.cc
    dlib/dlib_tracker.cc
    dlib/flat_shape_predictor.cc
    replay/replay_tracker.cc
  PUBLIC_LINK
    hemiface_framework
  PRIVATE_LINK
    dlib::dlib
)
