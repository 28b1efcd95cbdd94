// hemiface_shape_predictor_bench [IMAGE] [--calls N]
//
// Time per face of dlib::shape_predictor and of hemiface's FlatShapePredictor, on the same
// model, image and boxes, in one run. They run in alternating blocks (dlib, flat, dlib, flat)
// rather than call by call: each model's leaves fill the caches the way they do while
// tracking, where one predictor runs frame after frame. Prints both times, their ratio and
// the largest coordinate difference (dlib rounds to whole pixels: up to 0.5 px is expected).

#include <dlib/image_processing.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "backends/dlib/flat_shape_predictor.h"

namespace {

constexpr const char* kModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

double Milliseconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

int main(int argc, char** argv) {
  std::string image_path = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
  int calls = 1000;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--calls" && i + 1 < argc) {
      calls = std::max(1, std::atoi(argv[++i]));
    } else {
      image_path = arg;
    }
  }
  const cv::Mat image = cv::imread(image_path);
  if (image.empty()) {
    std::cerr << "hemiface_shape_predictor_bench: cannot read image '" << image_path << "'\n";
    return 3;
  }
  std::ifstream in(kModel, std::ios::binary);
  if (!in) {
    std::cerr << "hemiface_shape_predictor_bench: cannot read model '" << kModel << "'\n";
    return 4;
  }
  hemiface::FlatShapePredictor flat;
  flat.Load(in);
  dlib::shape_predictor reference;
  dlib::deserialize(kModel) >> reference;
  const dlib::cv_image<dlib::bgr_pixel> view(image);

  // Boxes jitter around the face as a tracker's would, so every call walks the trees anew.
  const long cx = image.cols / 2, cy = image.rows / 2, half = std::min(image.cols, image.rows) / 3;
  auto box = [&](int i) { return dlib::rectangle(cx - half + i % 7, cy - half + i % 5, cx + half + i % 7, cy + half + i % 5); };
  std::chrono::steady_clock::duration dlib_time{}, flat_time{};
  double max_difference = 0, checksum = 0;
  constexpr int kBlocks = 2;
  for (int block = 0; block < kBlocks; ++block) {
    std::vector<dlib::full_object_detection> theirs;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) theirs.push_back(reference(view, box(i)));
    const auto t1 = std::chrono::steady_clock::now();
    std::vector<hemiface::Points> ours;
    for (int i = 0; i < calls; ++i) ours.push_back(flat.Predict(view, box(i)));
    const auto t2 = std::chrono::steady_clock::now();
    dlib_time += t1 - t0;
    flat_time += t2 - t1;
    for (int i = 0; i < calls; ++i) {
      for (unsigned long p = 0; p < theirs[i].num_parts(); ++p) {
        const auto q = static_cast<Eigen::Index>(p);
        max_difference = std::max({max_difference, std::abs(ours[i](q, 0) - theirs[i].part(p).x()),
                                   std::abs(ours[i](q, 1) - theirs[i].part(p).y())});
        checksum += ours[i](q, 0);
      }
    }
  }
  calls *= kBlocks;
  const double dlib_ms = Milliseconds(dlib_time) / calls, flat_ms = Milliseconds(flat_time) / calls;
  std::cout << "shape predictor benchmark (" << calls << " calls each, in alternating blocks, " << image_path << ")\n"
            << "dlib::shape_predictor: " << dlib_ms << " ms per face\n"
            << "FlatShapePredictor:    " << flat_ms << " ms per face\n"
            << "speed-up: " << dlib_ms / flat_ms << "x\n"
            << "largest coordinate difference: " << max_difference << " px (dlib rounds to whole pixels)\n"
            << "checksum: " << checksum << "\n";
  return 0;
}
