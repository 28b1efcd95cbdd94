#include "framework/phantom/phantom_2d.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

// Unit vectors of the face's own axes: `across` from the subject's right outer eye corner to
// the left one, `up` perpendicular to it towards the brows (image y points down).
struct FaceAxes {
  Eigen::Vector2d across, up;
  double iod;
};

FaceAxes AxesOf(const Points& neutral, int right_corner, int left_corner) {
  const Eigen::Vector2d span = (neutral.row(left_corner) - neutral.row(right_corner)).transpose();
  FaceAxes axes;
  axes.iod = span.norm();
  axes.across = span / axes.iod;
  axes.up = Eigen::Vector2d(axes.across.y(), -axes.across.x());
  return axes;
}

}  // namespace

nlohmann::json PhantomModel::ToJson() const {
  return {{"units", "neutral inter-ocular distance |p45 - p36| per unit amount; eye_close: fraction of the lid gap"},
          {"smile_out", smile_out},
          {"smile_up", smile_up},
          {"brow_up", brow_up},
          {"eye_close", eye_close},
          {"mouth_pull_out", mouth_pull_out},
          {"mouth_pull_up", mouth_pull_up}};
}

Points PhantomDisplacement(const Points& neutral, PhantomExpression expression, double amount_left, double amount_right,
                           const PhantomModel& model) {
  assert(neutral.rows() == 68);
  const FaceAxes axes = AxesOf(neutral, 36, 45);
  Points d = Points::Zero(neutral.rows(), 2);
  // The subject's left side, then the right; `outward` is +across on the left, -across on the right.
  // A point that follows the mouth corner with fractions (outward, up) of its movement.
  struct Follower {
    int point;
    double outward, up;
  };
  struct Side {
    double amount;
    double outward;
    std::vector<Follower> smile;
    std::vector<int> brow;
    std::vector<std::pair<int, int>> lids;  // (upper, lower below it)
  };
  const Side sides[2] = {
      {amount_left, +1.0,
       {{54, 1, 1}, {64, 1, 1}, {53, 0.5, 0.9}, {63, 0.5, 0.9}, {52, 0.2, 0.7}, {55, 0.5, 0.5}, {65, 0.5, 0.9},
        {56, 0.3, 0.4}, {12, 0.2, 0.3}, {13, 0.15, 0.25}},
       {22, 23, 24, 25, 26}, {{43, 47}, {44, 46}}},
      {amount_right, -1.0,
       {{48, 1, 1}, {60, 1, 1}, {49, 0.5, 0.9}, {61, 0.5, 0.9}, {50, 0.2, 0.7}, {59, 0.5, 0.5}, {67, 0.5, 0.9},
        {58, 0.3, 0.4}, {4, 0.2, 0.3}, {3, 0.15, 0.25}},
       {17, 18, 19, 20, 21}, {{37, 41}, {38, 40}}}};
  for (const Side& side : sides) {
    if (side.amount == 0) continue;
    const double scale = side.amount * axes.iod;
    switch (expression) {
      case PhantomExpression::kSmile:
        for (const Follower& f : side.smile)
          d.row(f.point) = (scale * (f.outward * model.smile_out * side.outward * axes.across +
                                     f.up * model.smile_up * axes.up))
                               .transpose();
        break;
      case PhantomExpression::kBrow:
        for (int i : side.brow) d.row(i) = scale * model.brow_up * axes.up.transpose();
        break;
      case PhantomExpression::kMouthPull: {
        // A smooth sideways stretch of that half of the mouth: each point moves in proportion
        // to its distance from the mouth's midline, the corner the most, so no triangle folds.
        const Eigen::Vector2d centre =
            0.25 * (neutral.row(51) + neutral.row(57) + neutral.row(62) + neutral.row(66)).transpose();
        const int corner = side.outward > 0 ? 54 : 48;
        const double half_width = (neutral.row(corner).transpose() - centre).dot(side.outward * axes.across);
        for (int i = 48; i <= 67; ++i) {
          const double from_midline = (neutral.row(i).transpose() - centre).dot(side.outward * axes.across);
          if (from_midline <= 0 || half_width <= 0) continue;
          const double f = std::min(1.0, from_midline / half_width);
          d.row(i) += (scale * f * (model.mouth_pull_out * side.outward * axes.across + model.mouth_pull_up * axes.up))
                          .transpose();
        }
        break;
      }
      case PhantomExpression::kEyeClose:
        for (const auto& [upper, lower] : side.lids)
          d.row(upper) = side.amount * model.eye_close * (neutral.row(lower) - neutral.row(upper));
        break;
      case PhantomExpression::kNeutral:
      case PhantomExpression::kPan:
      case PhantomExpression::kTurn:
      case PhantomExpression::kBlend:
        break;
    }
  }
  return d;
}

double InjectedAsymmetry(const LandmarkScheme& scheme, const Points& neutral, const Points& displacement) {
  assert(neutral.rows() == scheme.num_points && displacement.rows() == scheme.num_points);
  const FaceAxes axes = AxesOf(neutral, scheme.normalisation_a, scheme.normalisation_b);
  // Displacements in face coordinates (across, up), where mirroring is a sign change of `across`.
  auto in_face = [&](int i) {
    const Eigen::Vector2d v = displacement.row(i).transpose();
    return Eigen::Vector2d(v.dot(axes.across), v.dot(axes.up));
  };
  double sum_squares = 0;
  int count = 0;
  auto add = [&](int left, int right) {
    Eigen::Vector2d reflected_right = in_face(right);
    reflected_right.x() = -reflected_right.x();
    sum_squares += (0.5 * (in_face(left) - reflected_right)).squaredNorm();
    ++count;
  };
  for (const MirrorPair& p : scheme.pairs) add(p.left, p.right);
  for (int m : scheme.midline) add(m, m);
  return count > 0 ? std::sqrt(sum_squares / count) / axes.iod : 0.0;
}

Points SymmetrisedShape(const LandmarkScheme& scheme, const Points& points) {
  assert(points.rows() == scheme.num_points);
  const std::vector<int> partner = scheme.MirrorPartners();
  const Points reflected = ReflectX(points);
  // Row i of `mirrored` is the reflection of i's partner, so it corresponds to point i.
  Points mirrored(points.rows(), 2);
  Eigen::VectorXd weights = Eigen::VectorXd::Ones(points.rows());
  for (int i = 0; i < scheme.num_points; ++i) {
    const int j = partner[static_cast<size_t>(i)];
    mirrored.row(i) = reflected.row(j < 0 ? i : j);
    if (j < 0) weights(i) = 0;
  }
  // The best reflection-plus-alignment T maps the shape onto itself with partners swapped;
  // T and its inverse fit equally well, so T is an involution (a pure mirror), and averaging
  // each point with T of its partner gives a shape that T maps exactly onto itself.
  const Points mirror_image = AlignProcrustes(mirrored, points, weights).aligned;
  Points symmetric = 0.5 * (points + mirror_image);
  for (int i = 0; i < scheme.num_points; ++i)
    if (partner[static_cast<size_t>(i)] < 0) symmetric.row(i) = points.row(i);
  return symmetric;
}

PhantomRenderer::PhantomRenderer(cv::Mat image, Points photo_landmarks, const PhantomRendererOptions& options)
    : image_(std::move(image)), photo_landmarks_(std::move(photo_landmarks)), options_(options), scheme_(LandmarkScheme::IBug68()) {
  if (photo_landmarks_.rows() != 68)
    throw Error(ErrorKind::kData, "phantom: the photo's landmarks have " + std::to_string(photo_landmarks_.rows()) + " points, not 68");
  if (!photo_landmarks_.allFinite()) throw Error(ErrorKind::kData, "phantom: the photo's landmarks hold a non-finite value");
  if ((photo_landmarks_.row(45) - photo_landmarks_.row(36)).norm() < 1.0)
    throw Error(ErrorKind::kData, "phantom: the photo's outer eye corners (points 36 and 45) are less than 1 px apart");
  neutral_ = options_.symmetrise ? SymmetrisedShape(scheme_, photo_landmarks_) : photo_landmarks_;
  const double w = image_.cols - 1, h = image_.rows - 1;
  border_.resize(8, 2);
  border_ << 0, 0, w / 2, 0, w, 0, w, h / 2, w, h, w / 2, h, 0, h, 0, h / 2;
  // Triangulated where the frames are drawn (the neutral face), so a frame's triangles can
  // only fold when its own displacements turn them over; thin triangles of a closed mouth
  // may invert between the photo and its symmetrised shape, which only mirrors a sliver of
  // texture.
  Points all(neutral_.rows() + border_.rows(), 2);
  all << neutral_, border_;
  triangles_ = DelaunayTriangles(all);
}

Points PhantomRenderer::Displacement(const PhantomState& state) const {
  return PhantomDisplacement(neutral_, state.expression, state.amount_left, state.amount_right, options_.model);
}

Points PhantomRenderer::Landmarks(const PhantomState& state) const {
  return (neutral_ + Displacement(state)).rowwise() + state.pan.transpose();
}

double PhantomRenderer::InjectedAsymmetry(const PhantomState& state) const {
  return hemiface::InjectedAsymmetry(scheme_, neutral_, Displacement(state));
}

Points PhantomRenderer::Target(const PhantomState& state) const {
  Points target(neutral_.rows() + border_.rows(), 2);
  target << Landmarks(state), border_.rowwise() + state.pan.transpose();
  return target;
}

void PhantomRenderer::CheckUnfolded(const PhantomState& state) const {
  const Points target = Target(state);
  Points neutral(target.rows(), 2);
  neutral << neutral_, border_;
  auto signed_area = [](const Points& p, const Triangle& t) {
    const Eigen::RowVector2d a = p.row(t[1]) - p.row(t[0]), b = p.row(t[2]) - p.row(t[0]);
    return a.x() * b.y() - a.y() * b.x();
  };
  for (const Triangle& t : triangles_) {
    if (signed_area(neutral, t) * signed_area(target, t) > 0) continue;
    throw Error(ErrorKind::kData, "phantom frame " + std::to_string(state.frame) + ": the " + ToString(state.expression) +
                                      " turns the warp's triangle (" + std::to_string(t[0]) + ", " + std::to_string(t[1]) +
                                      ", " + std::to_string(t[2]) + ") over; lower the amount");
  }
}

cv::Mat PhantomRenderer::Render(const PhantomState& state) const {
  CheckUnfolded(state);
  Points source(photo_landmarks_.rows() + border_.rows(), 2);
  source << photo_landmarks_, border_;
  const PiecewiseAffineWarp warp(Target(state), triangles_, image_.size());
  return warp.Warp(image_, source, cv::INTER_LINEAR, cv::Scalar::all(128));
}

}  // namespace hemiface
