hemiface_add_library(
  NAME hemiface_measures
  SRCS
    builtin_measures.cc
    movement.cc
    procrustes_asymmetry.cc
    texture_reflection.cc
  # A measure sees the plugin contract and geometry only, never a tracker.
  PUBLIC_LINK
    hemiface_util
    hemiface_geometry
    hemiface_core
)
