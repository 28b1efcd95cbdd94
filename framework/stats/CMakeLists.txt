# Descriptive statistics, distributions, agreement between two series, a study's statistics
# and the Procrustes ANOVA of symmetry.
hemiface_add_library(
  NAME hemiface_stats
  SRCS
    agreement.cc
    descriptive.cc
    distributions.cc
    study_statistics.cc
    symmetry_anova.cc
  PUBLIC_LINK
    hemiface_util
    hemiface_geometry
    Eigen3::Eigen
    nlohmann_json::nlohmann_json
)
