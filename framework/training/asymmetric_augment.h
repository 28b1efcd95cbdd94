#pragma once
// Training faces for a landmark model that reads one-sided expressions as they are (issue 18).
// A generic model learns a shape prior from its training faces; when those are near-symmetric,
// it pulls a one-sided expression toward symmetry. Two augmentations give it asymmetric faces
// with truthful landmarks:
//  * the mirror image of each photo, its points relabelled with their mirror partners (the
//    subject's left eye of the mirror image is the photo's right eye, reflected);
//  * one-sided deformations: the photo's own face (not symmetrised) fitted and rendered by the
//    3-D phantom renderer (phantom_3d.h) at the photo's own pose, with one-sided blendshapes of
//    the face mesh at random weights. The image is the render; the landmarks are the photo's
//    annotations moved by the render's landmark displacement (render with the weights minus
//    render without), so the annotators' conventions (the jaw line above all, which the
//    renderer places on the mesh outline a few pixels away) stay those of the photo.
//
// The default shapes are none of the validation phantoms' (the 3-D phantom's smile, brow,
// eye_close and mouth_pull are mouthSmile, browInnerUp + browOuterUp, eyeBlink and
// mouthStretch; the 2-D phantom moves landmarks by its own displacement model, phantom_2d.h), so
// a model trained on them is validated on expressions it has not seen.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/landmarks.h"
#include "framework/pose/face_mesh_3d.h"
#include "framework/pose/face_model_3d.h"

namespace hemiface {

struct AugmentedFace {
  cv::Mat image;                // the photo's size and type
  Points landmarks;             // the scheme's points, image pixels (0-based)
  std::string description;     // "mirror", or the blendshapes and weights: "mouthFrown_L=0.62 noseSneer_L=0.31"
};

// The image mirrored left to right (pixel column x -> width - 1 - x) and its landmarks with
// it: point i of the result is the reflection of point partner(i) of the input, so that every
// index keeps its meaning (36-41 stay the subject's right eye). Mirroring twice gives the input.
// Throws Error(kData) when the landmarks are not the scheme's points or a point has no partner.
AugmentedFace MirroredFace(const cv::Mat& image, const Points& landmarks, const LandmarkScheme& scheme);
// Its landmarks alone are MirroredLandmarks (framework/geometry/landmark_scheme.h).

// The face mesh's one-sided blendshapes used by default, both sides of each: mouthDimple,
// mouthFrown, mouthPress, mouthUpperUp, mouthLowerDown, cheekSquint, noseSneer, eyeSquint,
// browDown, each moving its own side's landmarks most; and mouthLeft / mouthRight, which move the
// whole mouth sideways toward that side (at weight 1, 15 px on a near-frontal faces68 photo).
// All are in ../shared/data/face3d (AddFace3dExpressions); none is in the built-in mesh, and none
// is one of the phantoms' expressions.
std::vector<std::string> DefaultAsymmetricShapes();

// The subject's side a blendshape acts on, from its name: +1 left ("..._L", "...Left"), -1 right
// ("..._R", "...Right"), 0 neither (both sides or the midline).
int BlendshapeSide(const std::string& name);

struct AsymmetricAugmentOptions {
  int deformations = 2;  // one-sided deformations per photo
  std::vector<std::string> shapes = DefaultAsymmetricShapes();  // the blendshapes drawn from (each one-sided)
  int max_shapes = 2;    // a deformation combines 1..max_shapes shapes of one side
  // Each shape's weight is uniform in [min_weight, max_weight] (1 is the blendshape's full extent;
  // up to 3, a weight above 1 extrapolates it, as an expression stronger than the mesh's).
  double min_weight = 0.3;
  double max_weight = 1.0;
  unsigned seed = 1;     // with the photo's index, all draws: the same inputs give the same faces

  // Names the field and its bound in *error: deformations in 0..100, max_shapes in 1..5,
  // 0 < min_weight <= max_weight <= 3, shapes not empty and each one-sided.
  bool Check(std::string* error) const;
};

// False, naming the first shape `mesh` lacks, when it has not every one of options.shapes.
bool CheckShapesInMesh(const AsymmetricAugmentOptions& options, const FaceMesh3d& mesh, std::string* error);

// options.deformations one-sided deformations of one photo (8-bit, its 68 iBUG landmarks).
// Each picks a side (uniformly among the sides options.shapes has), 1..max_shapes distinct
// shapes of that side and their weights, from std::mt19937 seeded with (options.seed,
// photo_index): a photo's faces do not depend on which other photos are augmented, or in
// which order. `mesh` and `model` as for Phantom3dRenderer. Throws Error(kUsage) for bad
// options or shapes the mesh lacks, Error(kData) when the photo's landmarks cannot be fitted.
std::vector<AugmentedFace> OneSidedDeformations(const cv::Mat& photo, const Points& landmarks, const FaceMesh3d& mesh,
                                                const FaceModel3d& model, const AsymmetricAugmentOptions& options,
                                                std::uint64_t photo_index);

}  // namespace hemiface
