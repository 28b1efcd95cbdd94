# Landmarks, landmark schemes with their mirror pairs, Procrustes, the piecewise-affine warp
# and the head pose's types.
hemiface_add_library(
  NAME hemiface_geometry
  SRCS
    head_pose.cc
    landmark_scheme.cc
    piecewise_affine.cc
    procrustes.cc
  PUBLIC_LINK
    hemiface_util
    Eigen3::Eigen
    opencv_core opencv_imgproc
  PRIVATE_LINK
    nlohmann_json::nlohmann_json
)
