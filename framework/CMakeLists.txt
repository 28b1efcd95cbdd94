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
# The face mesh of the 3-D phantoms (framework/data/face3d_mesh.txt), embedded the same way.
set(face_mesh_source ${CMAKE_CURRENT_SOURCE_DIR}/data/face3d_mesh.txt)
set(face_mesh_embedded ${CMAKE_CURRENT_BINARY_DIR}/face3d_mesh_embedded.cc)
add_custom_command(
  OUTPUT ${face_mesh_embedded}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${face_mesh_source} -DOUTPUT=${face_mesh_embedded} -DSYMBOL=kFace3dMesh
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
  DEPENDS ${face_mesh_source} ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
  COMMENT "Embedding the 3-D face mesh")

hemiface_add_library(
  NAME hemiface_framework
  SRCS
    ${face3d_embedded}
    ${face_mesh_embedded}
    agreement.cc
    csv.cc
    face_mesh_3d.cc
    face_model_3d.cc
    file_hash.cc
    frames_csv.cc
    head_pose.cc
    head_pose_fitter.cc
    head_pose_stage.cc
    mesh_renderer.cc
    synthetic_face_3d.cc
    keyframes.cc
    landmark_scheme.cc
    phantom.cc
    phantom_3d.cc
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
