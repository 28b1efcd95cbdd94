# Validation phantoms: the script format, the 2-D warp of a photo, the 3-D head rendered from
# the face mesh, and synthetic 3-D faces.
hemiface_add_library(
  NAME hemiface_phantom
  SRCS
    mesh_renderer.cc
    phantom_2d.cc
    phantom_3d.cc
    phantom_script.cc
    synthetic_face_3d.cc
  PUBLIC_LINK
    hemiface_util
    hemiface_geometry
    hemiface_pose
    Eigen3::Eigen
    nlohmann_json::nlohmann_json
    opencv_core opencv_imgproc
)
