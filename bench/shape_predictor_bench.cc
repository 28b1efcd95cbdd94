// hemiface_shape_predictor_bench [IMAGE] [--calls N] [--faces DIR [--count K]]
//
// Time per face of dlib::shape_predictor and of hemiface's FlatShapePredictor, on the same
// model, image and boxes, in one run. By default on one image, from boxes that jitter by a
// few pixels; with --faces, on the first K (default 300) held-out photos of the faces68 split
// (bench/faces68_split.h), each from the square about its annotated points: different faces
// take different ways down the trees, as the frames of a video with a moving face do, where
// one image takes nearly the same ways each call. They run in alternating blocks (dlib, flat, dlib, flat)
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
#include "bench/faces68_split.h"

namespace {

constexpr const char* kModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

double Milliseconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

int main(int argc, char** argv) {
  std::string image_path = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
  int calls = 1000, count = 300;
  std::string faces_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--calls" && i + 1 < argc) {
      calls = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--faces" && i + 1 < argc) {
      faces_dir = argv[++i];
    } else if (arg == "--count" && i + 1 < argc) {
      count = std::max(1, std::atoi(argv[++i]));
    } else {
      image_path = arg;
    }
  }
  // What each call predicts from: an image and a box.
  std::vector<cv::Mat> images;
  std::vector<dlib::rectangle> boxes;
  if (faces_dir.empty()) {
    const cv::Mat image = cv::imread(image_path);
    if (image.empty()) {
      std::cerr << "hemiface_shape_predictor_bench: cannot read image '" << image_path << "'\n";
      return 3;
    }
    // Boxes jitter around the face as a tracker's would, so every call walks the trees anew.
    const long cx = image.cols / 2, cy = image.rows / 2, half = std::min(image.cols, image.rows) / 3;
    for (int i = 0; i < calls; ++i) {
      images.push_back(image);
      boxes.emplace_back(cx - half + i % 7, cy - half + i % 5, cx + half + i % 7, cy + half + i % 5);
    }
  } else {
    std::vector<hemiface::bench::Faces68Face> faces;
    if (!hemiface::bench::LoadFaces68Split(faces_dir, &faces, 0, count)) return 0;
    for (const auto& face : faces) {
      const Eigen::Array2d low = face.shape.colwise().minCoeff().transpose().array();
      const Eigen::Array2d high = face.shape.colwise().maxCoeff().transpose().array();
      const Eigen::Array2d centre = (low + high) / 2;
      const double half = 0.55 * (high - low).maxCoeff();
      images.push_back(face.image);
      boxes.emplace_back(std::lround(centre(0) - half), std::lround(centre(1) - half), std::lround(centre(0) + half),
                         std::lround(centre(1) + half));
    }
    image_path = faces_dir + ", " + std::to_string(images.size()) + " held-out photos";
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
  std::vector<dlib::cv_image<dlib::bgr_pixel>> views;
  for (const cv::Mat& image : images) views.emplace_back(image);

  const size_t n = views.size();
  std::chrono::steady_clock::duration dlib_time{}, flat_time{};
  double max_difference = 0, checksum = 0;
  constexpr int kBlocks = 2;
  for (int block = 0; block < kBlocks; ++block) {
    std::vector<dlib::full_object_detection> theirs;
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < n; ++i) theirs.push_back(reference(views[i], boxes[i]));
    const auto t1 = std::chrono::steady_clock::now();
    std::vector<hemiface::Points> ours;
    for (size_t i = 0; i < n; ++i) ours.push_back(flat.Predict(views[i], boxes[i]));
    const auto t2 = std::chrono::steady_clock::now();
    dlib_time += t1 - t0;
    flat_time += t2 - t1;
    for (size_t i = 0; i < n; ++i) {
      for (unsigned long p = 0; p < theirs[i].num_parts(); ++p) {
        const auto q = static_cast<Eigen::Index>(p);
        max_difference = std::max({max_difference, std::abs(ours[i](q, 0) - theirs[i].part(p).x()),
                                   std::abs(ours[i](q, 1) - theirs[i].part(p).y())});
        checksum += ours[i](q, 0);
      }
    }
  }
  const double total = static_cast<double>(n * kBlocks);
  const double dlib_ms = Milliseconds(dlib_time) / total, flat_ms = Milliseconds(flat_time) / total;
  std::cout << "shape predictor benchmark (" << n * kBlocks << " calls each, in alternating blocks, " << image_path << ")\n"
            << "dlib::shape_predictor: " << dlib_ms << " ms per face\n"
            << "FlatShapePredictor:    " << flat_ms << " ms per face\n"
            << "speed-up: " << dlib_ms / flat_ms << "x\n"
            << "largest coordinate difference: " << max_difference << " px (dlib rounds to whole pixels)\n"
            << "checksum: " << checksum << "\n";
  return 0;
}
