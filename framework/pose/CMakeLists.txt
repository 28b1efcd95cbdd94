# The pose step: the 3-D face model and mesh, the head-pose fit, the trackers' pose bias and
# the stage that runs them per frame.
#
# Files it needs at run time, compiled in so the binary needs no data file: the 3-D face model
# (data/face3d_ibug68.txt), the face mesh of the 3-D phantoms (data/face3d_mesh.txt) and the
# pretrained dlib model's pose bias (data/dlib68_pose_bias.txt).
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/data/face3d_ibug68.txt kFace3dIbug68 embedded_face3d_ibug68)
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/data/face3d_mesh.txt kFace3dMesh embedded_face3d_mesh)
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/data/dlib68_pose_bias.txt kDlib68PoseBias embedded_dlib68_pose_bias)

hemiface_add_library(
  NAME hemiface_pose
  SRCS
    ${embedded_face3d_ibug68}
    ${embedded_face3d_mesh}
    ${embedded_dlib68_pose_bias}
    face_mesh_3d.cc
    face_model_3d.cc
    head_pose_fitter.cc
    head_pose_stage.cc
    tracker_pose_bias.cc
  PUBLIC_LINK
    hemiface_util
    hemiface_geometry
    hemiface_stats
    hemiface_core
    Eigen3::Eigen
    nlohmann_json::nlohmann_json
)
