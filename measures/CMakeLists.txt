hemiface_add_library(
  NAME hemiface_measures
  SRCS
    builtin_measures.cc
    procrustes_asymmetry.cc
  PUBLIC_LINK
    hemiface_framework
)
