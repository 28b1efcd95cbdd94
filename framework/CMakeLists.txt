# Files the library needs at run time, compiled into it so the binary needs no data file:
# the 3-D face model of the pose step (data/face3d_ibug68.txt), the face mesh of the 3-D
# phantoms (data/face3d_mesh.txt) and the pretrained dlib model's pose bias
# (data/dlib68_pose_bias.txt).
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/data/face3d_ibug68.txt kFace3dIbug68 embedded_face3d_ibug68)
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/data/face3d_mesh.txt kFace3dMesh embedded_face3d_mesh)
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/data/dlib68_pose_bias.txt kDlib68PoseBias embedded_dlib68_pose_bias)

hemiface_add_library(
  NAME hemiface_framework
  SRCS
    ${embedded_face3d_ibug68}
    ${embedded_face3d_mesh}
    ${embedded_dlib68_pose_bias}
    agreement.cc
    asymmetric_augment.cc
    annotation_folder.cc
    chimeric_face.cc
    atomic_file.cc
    csv.cc
    distributions.cc
    face_mesh_3d.cc
    face_model_3d.cc
    ffmpeg_reader.cc
    file_hash.cc
    model_cache.cc
    frames_csv.cc
    frames_csv_writer.cc
    head_pose.cc
    head_pose_fitter.cc
    head_pose_stage.cc
    image_files.cc
    mesh_renderer.cc
    synthetic_face_3d.cc
    tracker_pose_bias.cc
    keyframes.cc
    landmark_scheme.cc
    phantom_2d.cc
    phantom_script.cc
    phantom_3d.cc
    piecewise_affine.cc
    pipeline.cc
    procrustes.cc
    pts_io.cc
    shape_model.cc
    statistics.cc
    statistics_sink.cc
    study_statistics.cc
    symmetry_anova.cc
    time_format.cc
    video_source.cc
  PUBLIC_LINK
    Eigen3::Eigen
    opencv_core opencv_imgproc
    nlohmann_json::nlohmann_json
    Threads::Threads
  PRIVATE_LINK
    OpenSSL::Crypto
    PkgConfig::LIBAV
    ${CMAKE_DL_LIBS}
)

# libhemiface_opencv_io.so: OpenCV's imgcodecs and videoio (and the 99 more libraries Debian's
# builds of them bring), loaded only when an image or video file is first read or written
# (framework/image_files.h). In the build tree it is build/lib/hemiface/, as
# PREFIX/lib/hemiface/ when installed: ../lib/hemiface beside bin/hemiface in both.
add_library(hemiface_opencv_io MODULE opencv_io_module.cc)
set_target_properties(hemiface_opencv_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/hemiface
                                                    CXX_VISIBILITY_PRESET hidden)
target_include_directories(hemiface_opencv_io PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(hemiface_opencv_io PRIVATE ${HEMIFACE_WARNINGS})
target_link_libraries(hemiface_opencv_io PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
# Whatever links the framework gets the module built too.
add_dependencies(hemiface_framework hemiface_opencv_io)
