hemiface_add_library(
  NAME hemiface_framework
  SRCS
    agreement.cc
    csv.cc
    file_hash.cc
    frames_csv.cc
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
