hemiface_add_library(
  NAME hemiface_backends
  SRCS
    aam/aam_fitter.cc
    aam/aam_model.cc
    aam/aam_tracker.cc
    builtin_trackers.cc
    common/face_crop.cc
    common/face_detector.cc
    common/track_checks.cc
    dlib/dlib_tracker.cc
    dlib/flat_shape_predictor.cc
    replay/replay_tracker.cc
  PUBLIC_LINK
    hemiface_framework
  PRIVATE_LINK
    dlib::dlib
)
