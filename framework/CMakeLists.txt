# The 3-D face model (framework/data/face3d_ibug68.txt) compiled into the library, so the
# binary needs no data file at run time.
set(face3d_source ${CMAKE_CURRENT_SOURCE_DIR}/data/face3d_ibug68.txt)
set(face3d_embedded ${CMAKE_CURRENT_BINARY_DIR}/face3d_ibug68_embedded.cc)
add_custom_command(
  OUTPUT ${face3d_embedded}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${face3d_source} -DOUTPUT=${face3d_embedded} -DSYMBOL=kFace3dIbug68
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
  DEPENDS ${face3d_source} ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
  COMMENT "Embedding the 3-D face model")

hemiface_add_library(
  NAME hemiface_framework
  SRCS
    ${face3d_embedded}
    agreement.cc
    csv.cc
    face_model_3d.cc
    file_hash.cc
    frames_csv.cc
    head_pose.cc
    head_pose_fitter.cc
    head_pose_stage.cc
    synthetic_face_3d.cc
    keyframes.cc
    landmark_scheme.cc
    phantom.cc
    piecewise_affine.cc
    pipeline.cc
    procrustes.cc
    pts_io.cc
    shape_model.cc
    statistics.cc
    time_format.cc
    video_source.cc
  PUBLIC_LINK
    Eigen3::Eigen
    opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
    nlohmann_json::nlohmann_json
    Threads::Threads
  PRIVATE_LINK
    OpenSSL::Crypto
)
