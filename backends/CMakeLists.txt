hemiface_add_library(
  NAME hemiface_backends
  SRCS
    aam/aam_fitter.cc
    aam/aam_model.cc
    aam/aam_tracker.cc
    asm/asm_fitter.cc
    asm/asm_model.cc
    asm/asm_tracker.cc
    asm/regression_search.cc
    builtin_trackers.cc
    common/chimeric_face.cc
    common/face_crop.cc
    common/face_detector.cc
    common/model_cache.cc
    common/model_tracking.cc
    common/shape_model.cc
    common/track_checks.cc
    dlib/dlib_cascade_training.cc
    dlib/dlib_trainer.cc
    dlib/dlib_tracker.cc
    dlib/flat_shape_predictor.cc
    replay/replay_tracker.cc
  # Trackers see the plugin contract and what it stands on, never the pose step, the
  # pipeline, phantoms or training (tests/scripts/check_layers.py).
  PUBLIC_LINK
    hemiface_util
    hemiface_geometry
    hemiface_stats
    hemiface_core
    hemiface_io
  PRIVATE_LINK
    dlib::dlib
)

if(HEMIFACE_SANITIZE)
  # dlib's trainer unchecked and at full speed in the checking build (dlib_cascade_training.h).
  set_source_files_properties(dlib/dlib_cascade_training.cc PROPERTIES COMPILE_OPTIONS "-fno-sanitize=address,undefined;-O3")
endif()
