hemiface_add_library(
  NAME hemiface_measures
  SRCS
    builtin_measures.cc
    movement.cc
    procrustes_asymmetry.cc
    texture_reflection.cc
  PUBLIC_LINK
    hemiface_framework
)
