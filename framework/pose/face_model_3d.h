#pragma once
// FaceModel3d: a linear 3-D model of a landmark scheme's points, for head pose and
// frontalisation. Point i of a face with identity weights a and expression weights e is
//   X_i = mean_i + sum_k a_k identity_k,i + sum_j e_j expression_j,i
// in the HEAD frame, millimetres: x toward the subject's left, y down, z into the head (away
// from a viewer the face looks at), so a face looking straight into a camera (x right, y
// down, z forward) has camera_from_head = identity, as in OpenFace.
//
// The built-in model (iBUG 68) is derived from ICT-FaceKit (USC ICT, MIT licence) by
// scripts/derive_face_model.py into framework/pose/data/face3d_ibug68.txt (licence beside it) and
// embedded in the library; identity weights are ~N(0, 1) for a random person, expression
// weights in [0, 1], `_L`/`_R` the subject's left/right.

#include <Eigen/Core>
#include <istream>
#include <string>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface {

// A jaw point lies on the visible outline, which slides over the face as the head turns.
// Its cross-section (the plane of `outward` and the head's z axis) is modelled as a circle;
// seen along a ray, the outline is the circle's point whose normal is perpendicular to the
// ray. The circle moves with the point's model position (identity, expression).
struct ContourCircle {
  int point = -1;
  Eigen::Vector3d outward = Eigen::Vector3d::Zero();  // unit, in the x-y plane, away from the face
  Eigen::Vector3d centre_offset = Eigen::Vector3d::Zero();  // circle centre - mean_i, mm
  double radius = 0;  // mm
};

// The same outline found among surface points instead: the face mesh's vertices of the jaw
// point's cross-section (FaceMesh3d::Strip), as offsets from the point that move with it.
// Seen along a ray, the outline is the offset lying outermost (along `outward`) in the view.
struct ContourStrip {
  int point = -1;
  Eigen::Vector3d outward = Eigen::Vector3d::Zero();  // unit, in the x-y plane
  Points3 offsets_mm;                                 // strip vertex - the point, neutral face
};

struct FaceModel3d {
  std::string name;       // e.g. "ict-facekit-ibug68"
  int num_points = 0;
  Eigen::VectorXd mean;   // 3N: x_0, y_0, z_0, x_1, ... (mm, head frame)
  Eigen::MatrixXd identity;    // 3N x K_id, displacement of each mode at weight 1
  Eigen::MatrixXd expression;  // 3N x K_exp
  std::vector<std::string> identity_names, expression_names;
  std::vector<ContourCircle> contour;
  // Two points whose distance normalises lengths (iBUG 68: outer eye corners 36 and 45).
  int normalisation_a = -1, normalisation_b = -1;

  // The model's points for weights (sizes: identity_weights <= K_id, the rest taken as 0).
  Points3 Shape(const Eigen::VectorXd& identity_weights, const Eigen::VectorXd& expression_weights) const;
  // Index of an expression by name, or -1.
  int ExpressionIndex(const std::string& name) const;
};

// Each point's mirror partner (the point at its mirror image, x -> -x) in the mean face,
// found from the geometry: the nearest point to each point's mirror image (a point on the
// midline is its own). Empty when the mean face is not mirror-symmetric: some point's mirror
// image lies more than 0.5 mm from every point, or the pairing is not mutual.
std::vector<int> MirrorPartners(const FaceModel3d& model);

// The identity modes' mirror-symmetric parts (3N x K_id): each mode plus its mirror image
// (each point's displacement taken from its partner, x negated), halved. A face over them is
// the symmetric part of the face the same weights give. Empty without MirrorPartners.
Eigen::MatrixXd SymmetricIdentityModes(const FaceModel3d& model);

// Reads the text format written by scripts/derive_face_model.py (cm, ICT's axes: x left,
// y up, z toward the viewer; converted to the head frame above). `name` stands for the file
// in messages. Throws Error(kModel) naming the problem.
FaceModel3d ReadFaceModel3d(std::istream& in, const std::string& name);

// The built-in iBUG 68 model (embedded; parsed once, thread safe).
const FaceModel3d& BuiltinFaceModel3d();

// The built-in model's jaw points' strips, from the built-in face mesh (parsed on first use,
// thread safe).
const std::vector<ContourStrip>& BuiltinContourStrips();

// The model for a scheme, or nullptr when the scheme has none (custom schemes).
const FaceModel3d* FaceModelForScheme(const std::string& scheme_name);

}  // namespace hemiface
