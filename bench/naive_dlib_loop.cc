#include "bench/naive_dlib_loop.h"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <vector>

#include "framework/util/errors.h"

namespace hemiface::bench {

NaiveLoopResult RunNaiveDlibLoop(const std::string& video_path, const std::string& model_path, int64_t max_frames) {
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  std::ifstream model(model_path, std::ios::binary);
  if (!model) throw Error(ErrorKind::kModel, "cannot read dlib model '" + model_path + "'");
  try {
    dlib::deserialize(predictor, model);
  } catch (const std::exception&) {
    throw Error(ErrorKind::kModel, "'" + model_path + "' is not a dlib shape predictor model");
  }
  cv::VideoCapture capture(video_path, cv::CAP_FFMPEG);
  if (!capture.isOpened()) throw Error(ErrorKind::kInput, "cannot decode '" + video_path + "' as a video");

  NaiveLoopResult result;
  cv::Mat image;
  const auto start = std::chrono::steady_clock::now();
  while (result.frames < max_frames && capture.read(image) && !image.empty()) {
    ++result.frames;
    const dlib::cv_image<dlib::bgr_pixel> frame(image);
    const std::vector<dlib::rectangle> faces = detector(frame);
    if (faces.empty()) continue;
    const dlib::rectangle largest = *std::max_element(
        faces.begin(), faces.end(), [](const dlib::rectangle& a, const dlib::rectangle& b) { return a.area() < b.area(); });
    // Counting only frames whose prediction has every point keeps the predictor's work
    // observable, so the optimiser cannot drop it.
    if (predictor(frame, largest).num_parts() == predictor.num_parts()) ++result.frames_with_face;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace hemiface::bench
