// The asymmetric augmentation on the Grace Hopper photo: the mirror image and its relabelling,
// one-sided deformations on their side, seeded draws. The built-in mesh's one-sided shapes
// stand in for the default ones (those are in ../shared/data/face3d; tests/cli/shared_data_test.cc).

#include "framework/training/asymmetric_augment.h"

#include <doctest/doctest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

namespace hemiface {
namespace {

struct Scene {
  cv::Mat photo = cv::imread(testing::GraceHopperPhoto(), cv::IMREAD_COLOR);
  Points landmarks = testing::RealFace68();
};

bool Identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// Mean landmark movement over the points of the subject's left side and over those of the right.
void SideMovement(const Points& from, const Points& to, double* left, double* right) {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  *left = *right = 0;
  for (const MirrorPair& pair : scheme.pairs) {
    *left += (to.row(pair.left) - from.row(pair.left)).norm() / static_cast<double>(scheme.pairs.size());
    *right += (to.row(pair.right) - from.row(pair.right)).norm() / static_cast<double>(scheme.pairs.size());
  }
}

AsymmetricAugmentOptions OneShape(const std::string& shape) {
  AsymmetricAugmentOptions options;
  options.shapes = {shape};
  options.deformations = 1;
  options.min_weight = options.max_weight = 1;
  return options;
}

TEST_CASE("the mirror image: pixels reflected, every point relabelled with its partner, twice is the identity") {
  const Scene scene;
  REQUIRE_FALSE(scene.photo.empty());
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const AugmentedFace mirrored = MirroredFace(scene.photo, scene.landmarks, scheme);
  const int w = scene.photo.cols;
  CHECK(mirrored.description == "mirror");
  CHECK(mirrored.image.at<cv::Vec3b>(10, 0) == scene.photo.at<cv::Vec3b>(10, w - 1));
  CHECK(mirrored.image.at<cv::Vec3b>(200, 123) == scene.photo.at<cv::Vec3b>(200, w - 1 - 123));
  // The subject's right outer eye corner (36) of the mirror image is the photo's left one (45)
  // reflected, and still on the image's left: indices keep their meaning.
  CHECK(mirrored.landmarks(36, 0) == doctest::Approx(w - 1 - scene.landmarks(45, 0)));
  CHECK(mirrored.landmarks(36, 1) == scene.landmarks(45, 1));
  CHECK(mirrored.landmarks(30, 0) == doctest::Approx(w - 1 - scene.landmarks(30, 0)));  // nose tip, midline
  for (const MirrorPair& pair : scheme.pairs) {
    CHECK(scene.landmarks(pair.left, 0) > scene.landmarks(pair.right, 0));  // the subject's left: higher x
    CHECK(mirrored.landmarks(pair.left, 0) > mirrored.landmarks(pair.right, 0));
  }
  const AugmentedFace twice = MirroredFace(mirrored.image, mirrored.landmarks, scheme);
  CHECK(Identical(twice.image, scene.photo));
  CHECK((twice.landmarks - scene.landmarks).cwiseAbs().maxCoeff() < 1e-12);
  CHECK_THROWS_AS(MirroredFace(scene.photo, scene.landmarks.topRows(67), scheme), Error);
}

TEST_CASE("a one-sided blendshape moves that side's landmarks, not the other's") {
  const Scene scene;
  for (const char* side : {"_L", "_R"}) {
    for (const char* family : {"mouthSmile", "browInnerUp", "eyeBlink", "mouthStretch"}) {
      const std::string shape = std::string(family) + side;
      const std::vector<AugmentedFace> faces =
          OneSidedDeformations(scene.photo, scene.landmarks, BuiltinFaceMesh3d(), BuiltinFaceModel3d(), OneShape(shape), 0);
      REQUIRE(faces.size() == 1);
      CHECK(faces[0].description == shape + "=1");
      CHECK(faces[0].image.size() == scene.photo.size());
      CHECK_FALSE(Identical(faces[0].image, scene.photo));
      double left = 0, right = 0;
      SideMovement(scene.landmarks, faces[0].landmarks, &left, &right);
      MESSAGE(shape << " at 1: mean movement of the subject's left points " << left << " px, right " << right << " px");
      const double own = side[1] == 'L' ? left : right, other = side[1] == 'L' ? right : left;
      CHECK(own > 0.3);
      CHECK(own > 3 * other);
    }
  }
}

TEST_CASE("deformations are seeded: the same seed and photo index give the same faces, another seed others") {
  const Scene scene;
  AsymmetricAugmentOptions options;
  options.shapes = {"mouthSmile_L", "mouthSmile_R", "browInnerUp_L", "browInnerUp_R", "eyeBlink_L", "eyeBlink_R"};
  options.deformations = 3;
  const auto make = [&](unsigned seed, std::uint64_t index) {
    AsymmetricAugmentOptions o = options;
    o.seed = seed;
    return OneSidedDeformations(scene.photo, scene.landmarks, BuiltinFaceMesh3d(), BuiltinFaceModel3d(), o, index);
  };
  const std::vector<AugmentedFace> a = make(7, 3), b = make(7, 3), c = make(8, 3), d = make(7, 4);
  REQUIRE(a.size() == 3);
  for (size_t k = 0; k < a.size(); ++k) {
    MESSAGE("seed 7, photo 3, deformation " << k << ": " << a[k].description);
    CHECK(a[k].description == b[k].description);
    CHECK(Identical(a[k].image, b[k].image));
    CHECK((a[k].landmarks - b[k].landmarks).cwiseAbs().maxCoeff() == 0);
  }
  CHECK(a[0].description != c[0].description);
  CHECK(a[0].description != d[0].description);
  // Each deformation's shapes are all of one side.
  for (const AugmentedFace& face : a) {
    const bool left = face.description.find("_L") != std::string::npos, right = face.description.find("_R") != std::string::npos;
    CHECK(left != right);
  }
}

TEST_CASE("augmentation options: defaults pass; each bound is named; shapes the mesh lacks are named") {
  AsymmetricAugmentOptions options;
  std::string error;
  CHECK(options.Check(&error));
  const auto fails = [](AsymmetricAugmentOptions o, const std::string& what) {
    std::string e;
    CHECK_FALSE(o.Check(&e));
    CHECK(e.find(what) != std::string::npos);
  };
  AsymmetricAugmentOptions o = options;
  o.deformations = -1;
  fails(o, "deformations must be in 0..100, got -1");
  o = options;
  o.max_shapes = 0;
  fails(o, "max_shapes");
  o = options;
  o.min_weight = 0;
  fails(o, "min_weight");
  o = options;
  o.min_weight = 0.8;
  o.max_weight = 0.5;
  fails(o, "min_weight <= max_weight");
  o = options;
  o.max_weight = 3;  // a blendshape extrapolated to three times its extent, the most allowed
  CHECK(o.Check(&error));
  o.max_weight = 3.01;
  fails(o, "max_weight <= 3, got");
  o = options;
  o.shapes = {"jawOpen"};
  fails(o, "shape 'jawOpen' is not one-sided");
  o = options;
  o.shapes.clear();
  fails(o, "shapes is empty");
  // The default shapes are not the phantoms', and not in the built-in mesh.
  for (const std::string& shape : DefaultAsymmetricShapes())
    for (const char* phantom : {"mouthSmile", "browInnerUp", "browOuterUp", "eyeBlink", "mouthStretch"})
      CHECK(shape.rfind(phantom, 0) == std::string::npos);
  CHECK_FALSE(CheckShapesInMesh(options, BuiltinFaceMesh3d(), &error));
  CHECK(error.find("no blendshape 'mouthDimple_L'") != std::string::npos);
  const Scene scene;
  CHECK_THROWS_AS(OneSidedDeformations(scene.photo, scene.landmarks, BuiltinFaceMesh3d(), BuiltinFaceModel3d(), options, 0), Error);
  CHECK(BlendshapeSide("mouthLeft") == 1);
  CHECK(BlendshapeSide("noseSneer_R") == -1);
  CHECK(BlendshapeSide("jawOpen") == 0);
}

}  // namespace
}  // namespace hemiface
