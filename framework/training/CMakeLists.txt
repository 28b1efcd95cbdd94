# What training a tracker uses: folders of annotated images, keyframe selection and the
# asymmetric augmentation of a face.
hemiface_add_library(
  NAME hemiface_training
  SRCS
    annotation_folder.cc
    asymmetric_augment.cc
    keyframes.cc
  PUBLIC_LINK
    hemiface_util
    hemiface_geometry
    hemiface_io
    hemiface_pose
    hemiface_phantom
    opencv_core
  PRIVATE_LINK
    nlohmann_json::nlohmann_json
)
