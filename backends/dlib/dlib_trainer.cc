#include "backends/dlib/dlib_trainer.h"

#include <dlib/image_transforms/assign_image.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/rand.h>

#include <cmath>
#include <fstream>

#include "backends/dlib/dlib_cascade_training.h"
#include "backends/dlib/flat_shape_predictor.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr int kNumPoints = 68;

}  // namespace

bool DlibTrainingOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "dlib training: " + what;
    return false;
  };
  auto positive = [&](const char* name, int value, int most) {
    if (value >= 1 && value <= most) return true;
    return fail(std::string(name) + " must be in 1.." + std::to_string(most) + ", got " + std::to_string(value));
  };
  if (!positive("cascade_depth", cascade_depth, 50) || !positive("trees_per_level", trees_per_level, 5000) ||
      !positive("tree_depth", tree_depth, 10) || !positive("oversampling", oversampling, 1000) ||
      !positive("boxes_per_image", boxes_per_image, 100) || !positive("feature_pool_size", feature_pool_size, 5000) ||
      !positive("threads", threads, 256))
    return false;
  if (!(box_jitter >= 0 && box_jitter <= 0.2)) return fail("box_jitter must be in [0, 0.2], got " + std::to_string(box_jitter));
  if (!(nu > 0 && nu <= 1)) return fail("nu must be in (0, 1], got " + std::to_string(nu));
  return true;
}

DlibTrainingSummary TrainDlibShapePredictor(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                                            const FaceBoxRelation& relation, const DlibTrainingOptions& options,
                                            const std::string& path) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (images.size() != shapes.size() || images.size() < 2)
    throw Error(ErrorKind::kData, "dlib training needs at least 2 annotated images, got " + std::to_string(images.size()));

  dlib::array<dlib::array2d<dlib::bgr_pixel>> dlib_images(images.size());
  std::vector<std::vector<dlib::full_object_detection>> samples(images.size());
  dlib::rand random(std::to_string(options.seed));
  DlibTrainingSummary summary;
  for (size_t i = 0; i < images.size(); ++i) {
    const cv::Mat& image = images[i];
    const Points& shape = shapes[i];
    if (image.empty() || image.type() != CV_8UC3) throw Error(ErrorKind::kData, "dlib training: image " + std::to_string(i) + " is not 8-bit colour");
    if (shape.rows() != kNumPoints || !shape.allFinite())
      throw Error(ErrorKind::kData, "dlib training: image " + std::to_string(i) + " needs 68 finite landmarks");
    if ((shape.col(0).array() < 0).any() || (shape.col(1).array() < 0).any() || (shape.col(0).array() > image.cols - 1).any() ||
        (shape.col(1).array() > image.rows - 1).any())
      throw Error(ErrorKind::kData, "dlib training: image " + std::to_string(i) + " has landmarks outside the image");
    dlib::assign_image(dlib_images[i], dlib::cv_image<dlib::bgr_pixel>(image));
    // dlib's annotations are whole pixels.
    std::vector<dlib::point> parts;
    for (int p = 0; p < kNumPoints; ++p) parts.emplace_back(std::lround(shape(p, 0)), std::lround(shape(p, 1)));
    const FaceBox box = relation.Apply(shape);
    for (int k = 0; k < options.boxes_per_image; ++k) {
      FaceBox jittered = box;
      if (k > 0) {
        const double j = options.box_jitter;
        jittered.cx += j * box.side * (2 * random.get_random_double() - 1);
        jittered.cy += j * box.side * (2 * random.get_random_double() - 1);
        jittered.side *= 1 + j * (2 * random.get_random_double() - 1);
      }
      samples[i].emplace_back(ToDlibRectangle(jittered), parts);
    }
    summary.samples += options.boxes_per_image;
  }
  summary.images = static_cast<int>(images.size());

  TrainAndWriteDlibCascade(dlib_images, samples, options, path);
  // Read back as the tracker reads it: proves the file whole and gives sub-pixel landmarks.
  FlatShapePredictor written;
  std::ifstream in(path, std::ios::binary);
  try {
    written.Load(in);
  } catch (const std::exception& e) {
    throw Error(ErrorKind::kOutput, "model '" + path + "' was not written whole: " + e.what());
  }
  double error_sum = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    const Points predicted = written.Predict(dlib::cv_image<dlib::bgr_pixel>(images[i]), samples[i][0].get_rect());
    error_sum += (predicted - shapes[i]).rowwise().norm().mean();
  }
  summary.training_error_px = error_sum / static_cast<double>(images.size());
  return summary;
}

}  // namespace hemiface
