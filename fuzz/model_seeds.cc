#include "fuzz/model_seeds.h"

#include <random>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "backends/aam/aam_model.h"
#include "backends/asm/asm_model.h"
#include "framework/geometry/landmark_scheme.h"

namespace hemiface::fuzz {
namespace {

struct Faces {
  std::vector<cv::Mat> images;
  std::vector<Points> shapes;
};

// Three 64 x 64 grey images of noise with dark marks at the eyes and mouth, and the iBUG 68
// reference shape (16 px inter-ocular distance) jittered by 0.5 px per face.
Faces SyntheticFaces() {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  std::mt19937 random(7);
  std::normal_distribution<double> jitter(0.0, 0.5);
  Faces faces;
  for (int k = 0; k < 3; ++k) {
    cv::Mat image(64, 64, CV_8UC1);
    cv::randu(image, 100, 160);
    Points shape = (scheme.reference_shape * 16.0).array() + 32.0;
    for (Eigen::Index i = 0; i < shape.rows(); ++i) shape.row(i) += Eigen::RowVector2d(jitter(random), jitter(random));
    for (const int i : {37, 44, 51, 57})
      cv::circle(image, cv::Point(static_cast<int>(shape(i, 0)), static_cast<int>(shape(i, 1))), 2, cv::Scalar(40), -1);
    faces.images.push_back(image);
    faces.shapes.push_back(shape);
  }
  return faces;
}

template <typename Model>
std::string Bytes(const Model& model) {
  std::ostringstream out;
  model.Save(out);
  return out.str();
}

}  // namespace

std::string TinyAamModelBytes() {
  const Faces faces = SyntheticFaces();
  AamTrainingOptions options;
  options.reference_size = 8;
  options.levels = 1;
  options.regression_images = 0;
  return Bytes(AamModel::Train(faces.images, faces.shapes, LandmarkScheme::IBug68(), FaceBoxRelation(), options));
}

std::string TinyAsmModelBytes() {
  const Faces faces = SyntheticFaces();
  AsmTrainingOptions options;
  options.reference_size = 8;
  options.levels = 1;
  options.profile_half_length = 1;
  return Bytes(AsmModel::Train(faces.images, faces.shapes, LandmarkScheme::IBug68(), FaceBoxRelation(), options));
}

}  // namespace hemiface::fuzz
