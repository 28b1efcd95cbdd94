#include "framework/training/asymmetric_augment.h"

#include <algorithm>
#include <random>
#include <sstream>

#include <opencv2/core.hpp>

#include "framework/phantom/phantom_3d.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

// The largest weight of a shape: three times the blendshape's extent, the most the refinement
// bench's deformations used (docs/asymmetric_model.md).
constexpr int kMaxAugmentWeight = 3;

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

AugmentedFace MirroredFace(const cv::Mat& image, const Points& landmarks, const LandmarkScheme& scheme) {
  AugmentedFace mirrored;
  mirrored.landmarks = MirroredLandmarks(landmarks, image.cols, scheme);
  cv::flip(image, mirrored.image, 1);
  mirrored.description = "mirror";
  return mirrored;
}

std::vector<std::string> DefaultAsymmetricShapes() {
  std::vector<std::string> shapes;
  for (const char* family : {"mouthDimple", "mouthFrown", "mouthPress", "mouthUpperUp", "mouthLowerDown", "cheekSquint",
                             "noseSneer", "eyeSquint", "browDown"})
    for (const char* side : {"_L", "_R"}) shapes.push_back(std::string(family) + side);
  shapes.push_back("mouthLeft");
  shapes.push_back("mouthRight");
  return shapes;
}

int BlendshapeSide(const std::string& name) {
  if (EndsWith(name, "_L") || EndsWith(name, "Left")) return 1;
  if (EndsWith(name, "_R") || EndsWith(name, "Right")) return -1;
  return 0;
}

bool AsymmetricAugmentOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "asymmetric augmentation: " + what;
    return false;
  };
  if (deformations < 0 || deformations > 100) return fail("deformations must be in 0..100, got " + std::to_string(deformations));
  if (max_shapes < 1 || max_shapes > 5) return fail("max_shapes must be in 1..5, got " + std::to_string(max_shapes));
  if (!(min_weight > 0 && min_weight <= max_weight && max_weight <= kMaxAugmentWeight))
    return fail("weights must satisfy 0 < min_weight <= max_weight <= " + std::to_string(kMaxAugmentWeight) + ", got " +
                std::to_string(min_weight) + " and " + std::to_string(max_weight));
  if (shapes.empty()) return fail("shapes is empty");
  for (const std::string& shape : shapes)
    if (BlendshapeSide(shape) == 0)
      return fail("shape '" + shape + "' is not one-sided (its name ends in neither _L/Left nor _R/Right)");
  return true;
}

bool CheckShapesInMesh(const AsymmetricAugmentOptions& options, const FaceMesh3d& mesh, std::string* error) {
  for (const std::string& shape : options.shapes)
    if (mesh.ExpressionIndex(shape) < 0) {
      if (error) *error = "asymmetric augmentation: the face mesh has no blendshape '" + shape + "' (a face3d folder adds 57)";
      return false;
    }
  return true;
}

std::vector<AugmentedFace> OneSidedDeformations(const cv::Mat& photo, const Points& landmarks, const FaceMesh3d& mesh,
                                                const FaceModel3d& model, const AsymmetricAugmentOptions& options,
                                                std::uint64_t photo_index) {
  std::string error;
  if (!options.Check(&error) || !CheckShapesInMesh(options, mesh, &error)) throw Error(ErrorKind::kUsage, error);
  std::vector<AugmentedFace> faces;
  if (options.deformations == 0) return faces;

  std::vector<int> left, right;  // expression indices per side
  for (const std::string& shape : options.shapes)
    (BlendshapeSide(shape) > 0 ? left : right).push_back(mesh.ExpressionIndex(shape));
  std::seed_seq seed{static_cast<std::uint32_t>(options.seed), static_cast<std::uint32_t>(photo_index),
                     static_cast<std::uint32_t>(photo_index >> 32)};
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> weight(options.min_weight, options.max_weight);

  // The person's own face (not symmetrised): its asymmetry stays, the blendshapes add to it.
  Phantom3dOptions render_options;
  render_options.symmetrise = false;
  const Phantom3dRenderer renderer(photo, landmarks, mesh, model, render_options);
  const Eigen::Index num_expressions = static_cast<Eigen::Index>(mesh.expressions.size());
  const Phantom3dFrame neutral = renderer.Render(renderer.photo_euler(), Eigen::VectorXd::Zero(num_expressions));
  for (int k = 0; k < options.deformations; ++k) {
    const bool use_left = right.empty() || (!left.empty() && std::uniform_int_distribution<int>(0, 1)(random) == 1);
    std::vector<int> pool = use_left ? left : right;
    const int count = std::uniform_int_distribution<int>(1, std::min<int>(options.max_shapes, static_cast<int>(pool.size())))(random);
    Eigen::VectorXd weights = Eigen::VectorXd::Zero(num_expressions);
    std::ostringstream description;
    for (int s = 0; s < count; ++s) {
      // A partial Fisher-Yates shuffle: `count` distinct shapes.
      const int pick = std::uniform_int_distribution<int>(s, static_cast<int>(pool.size()) - 1)(random);
      std::swap(pool[s], pool[pick]);
      weights(pool[s]) = weight(random);
      description << (s ? " " : "") << mesh.expressions[pool[s]].name << "=" << weights(pool[s]);
    }
    Phantom3dFrame frame = renderer.Render(renderer.photo_euler(), weights);
    AugmentedFace face;
    face.image = std::move(frame.image);
    face.landmarks = landmarks + (frame.landmarks - neutral.landmarks);
    face.description = description.str();
    faces.push_back(std::move(face));
  }
  return faces;
}

}  // namespace hemiface
