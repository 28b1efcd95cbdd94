#include "framework/phantom/phantom_3d.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "framework/phantom/mesh_renderer.h"
#include "framework/phantom/phantom_2d.h"
#include "framework/pose/head_pose_fitter.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr int kPoints = 68;

// phi(r) = r radial-basis interpolation in 3-D with an affine part: the displacement field
// that takes `centres` by `displacements` exactly, evaluated at every row of `points`.
Points3 InterpolateDisplacement(const Points3& centres, const Points3& displacements, const Points3& points) {
  const Eigen::Index n = centres.rows();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n + 4, n + 4);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) a(i, j) = (centres.row(i) - centres.row(j)).norm();
    a(i, n) = a(n, i) = 1;
    for (int k = 0; k < 3; ++k) a(i, n + 1 + k) = a(n + 1 + k, i) = centres(i, k);
  }
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n + 4, 3);
  rhs.topRows(n) = displacements;
  const Eigen::MatrixXd coefficients = a.fullPivLu().solve(rhs);
  Points3 field(points.rows(), 3);
  for (Eigen::Index v = 0; v < points.rows(); ++v) {
    Eigen::RowVector3d d = coefficients.row(n) + points.row(v) * coefficients.bottomRows(3);
    for (Eigen::Index i = 0; i < n; ++i) d += (points.row(v) - centres.row(i)).norm() * coefficients.row(i);
    field.row(v) = d;
  }
  return field;
}

// Sets each hidden vertex's row of `values` to the mean of its neighbours' (Gauss-Seidel until
// it settles), the seen vertices' rows fixed.
void FillHidden(const std::vector<std::array<int, 3>>& triangles, const std::vector<char>& hidden, Points* values) {
  std::vector<std::vector<int>> neighbours(hidden.size());
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      neighbours[static_cast<size_t>(t[k])].push_back(t[(k + 1) % 3]);
      neighbours[static_cast<size_t>(t[(k + 1) % 3])].push_back(t[k]);
    }
  for (auto& n : neighbours) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  for (int sweep = 0; sweep < 2000; ++sweep) {
    double change = 0;
    for (size_t v = 0; v < hidden.size(); ++v) {
      if (!hidden[v] || neighbours[v].empty()) continue;
      Eigen::RowVector2d mean = Eigen::RowVector2d::Zero();
      for (int u : neighbours[v]) mean += values->row(u);
      mean /= static_cast<double>(neighbours[v].size());
      change = std::max(change, (mean - values->row(static_cast<Eigen::Index>(v))).cwiseAbs().maxCoeff());
      values->row(static_cast<Eigen::Index>(v)) = mean;
    }
    if (change < 0.01) break;
  }
}

Points3 ToCamera(const Points3& shape, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  return (shape * rotation.transpose()).rowwise() + translation.transpose();
}

}  // namespace

Phantom3dRenderer::Phantom3dRenderer(cv::Mat photo, Points photo_landmarks, const FaceMesh3d& mesh, const FaceModel3d& model,
                                     const Phantom3dOptions& options)
    : photo_(std::move(photo)), mesh_(mesh), options_(options), scheme_(LandmarkScheme::IBug68()) {
  if (photo_landmarks.rows() != kPoints || !photo_landmarks.allFinite())
    throw Error(ErrorKind::kData, "3-D phantom: the photo's landmarks must be 68 finite points");
  if (photo_.empty() || photo_.type() != CV_8UC3) throw Error(ErrorKind::kData, "3-D phantom: the photo must be a colour image");
  camera_ = Camera::ForImage(photo_.cols, photo_.rows);

  // The landmark model's fit to the photo (identity from this one frame), to its 51 inner
  // points: from one photo, identity and pitch trade off through the jaw outline (on the
  // Grace Hopper photo the jaw pulls the fit to 36 deg of pitch, 5.6 without it).
  HeadPoseFitter fitter(model, HeadPoseFitOptions());
  Landmarks landmarks = Landmarks::AllVisible(photo_landmarks);
  for (int i = 0; i < 17; ++i) landmarks.visible[static_cast<size_t>(i)] = false;
  fitter.FitIdentity({landmarks}, camera_);
  PoseFitState state;
  const HeadPose pose = fitter.Fit(landmarks, camera_, &state);
  if (!pose.success) throw Error(ErrorKind::kData, "3-D phantom: the photo's landmarks could not be fitted: " + pose.message);
  fit_residual_ = pose.residual;
  const Eigen::Matrix3d& r = state.camera_from_head;
  const Eigen::Vector3d& t = state.translation;

  // Where each landmark lies in the head frame: on its ray, at the fitted model point's depth.
  Points3 target(kPoints, 3);
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::Vector3d x = pose.points_mm.row(i).transpose();
    const Eigen::Vector3d on_ray = camera_.PointOnRay(photo_landmarks.row(i).transpose(), x.z());
    target.row(i) = (r.transpose() * (on_ray - t)).transpose();
  }
  // The mesh with the fitted expressions, bent onto those places.
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh_.expressions.size()));
  for (size_t k = 0; k < fitter.expression_names().size(); ++k) {
    const int j = mesh_.ExpressionIndex(fitter.expression_names()[k]);
    if (j >= 0) weights(j) = pose.expression(static_cast<Eigen::Index>(k));
  }
  const Points3 expressed = mesh_.Shape(weights);
  Points3 centres(kPoints, 3);
  for (int i = 0; i < kPoints; ++i) centres.row(i) = expressed.row(mesh_.landmark_vertex[static_cast<size_t>(i)]);
  const Points3 fitted = expressed + InterpolateDisplacement(centres, target - centres, expressed);

  // Texture: each vertex's place in the photo. Where the photo does not see the face (its
  // sides, behind the cheeks' outline), the places are filled in smoothly from the seen ones
  // around them (harmonic: each the mean of its neighbours'), so the texture there stretches
  // the outline's instead of repeating what lies in front of it.
  const Points3 in_photo = ToCamera(fitted, r, t);
  uv_ = ProjectPoints(camera_, in_photo);
  const MeshRaster raster = RasteriseMesh(in_photo, mesh_.triangles, camera_, photo_.size());
  std::vector<char> hidden(static_cast<size_t>(fitted.rows()));
  int hidden_count = 0;
  for (Eigen::Index v = 0; v < fitted.rows(); ++v) {
    hidden[static_cast<size_t>(v)] = !PointVisible(raster, camera_, in_photo.row(v).transpose(), options_.hidden_tolerance_mm);
    hidden_count += hidden[static_cast<size_t>(v)];
  }
  FillHidden(mesh_.triangles, hidden, &uv_);
  hidden_share_ = static_cast<double>(hidden_count) / static_cast<double>(fitted.rows());

  // The symmetric face: each vertex averaged with its partner's reflection.
  base_ = fitted;
  if (options_.symmetrise)
    for (Eigen::Index v = 0; v < fitted.rows(); ++v) {
      Eigen::RowVector3d reflected = fitted.row(mesh_.mirror[static_cast<size_t>(v)]);
      reflected.x() = -reflected.x();
      base_.row(v) = 0.5 * (fitted.row(v) + reflected);
    }
  base_front_.resize(kPoints, 2);
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::RowVector3d p = base_.row(mesh_.landmark_vertex[static_cast<size_t>(i)]);
    centroid_ += p.transpose() / kPoints;
    base_front_.row(i) = p.head<2>();
  }
  head_position_ = r * centroid_ + t;
  photo_euler_ = EulerXYZ(RayFromCamera(head_position_).transpose() * r);

  // Each jaw strip's outward direction: across the jaw line, away from the face, in x-y.
  Eigen::Vector2d middle = base_front_.colwise().mean().transpose();
  for (const FaceMesh3d::Strip& strip : mesh_.strips) {
    const Eigen::Vector2d before = base_front_.row(std::max(strip.point - 1, 0)).transpose();
    const Eigen::Vector2d after = base_front_.row(std::min(strip.point + 1, 16)).transpose();
    const Eigen::Vector2d tangent = (after - before).normalized();
    Eigen::Vector2d outward(tangent.y(), -tangent.x());
    if (outward.dot(base_front_.row(strip.point).transpose() - middle) < 0) outward = -outward;
    strip_outward_.emplace_back(outward.x(), outward.y(), 0);
  }

  // The background warp: every border_step-th vertex of each border, and the image's edges.
  for (const std::vector<int>& border : mesh_.borders)
    for (size_t k = 0; k < border.size(); k += static_cast<size_t>(std::max(1, options_.border_step))) warp_vertices_.push_back(border[k]);
  const double w = photo_.cols - 1, h = photo_.rows - 1;
  const double edges[8][2] = {{0, 0}, {w / 2, 0}, {w, 0}, {w, h / 2}, {w, h}, {w / 2, h}, {0, h}, {0, h / 2}};
  warp_source_.resize(static_cast<Eigen::Index>(warp_vertices_.size()) + 8, 2);
  for (size_t k = 0; k < warp_vertices_.size(); ++k) warp_source_.row(static_cast<Eigen::Index>(k)) = uv_.row(warp_vertices_[k]);
  for (int k = 0; k < 8; ++k) warp_source_.row(static_cast<Eigen::Index>(warp_vertices_.size()) + k) << edges[k][0], edges[k][1];
  warp_triangles_ = DelaunayTriangles(warp_source_);
}

Points3 Phantom3dRenderer::Place(const Points3& shape, const Eigen::Vector3d& position, const Eigen::Vector3d& euler,
                                 Eigen::Matrix3d* rotation) const {
  *rotation = RayFromCamera(position) * RotationXYZ(euler);
  return ToCamera(shape, *rotation, position - *rotation * centroid_);
}

Points Phantom3dRenderer::TrackerLandmarks(const Points3& camera_points, const Eigen::Matrix3d& rotation) const {
  Points landmarks(kPoints, 2);
  for (int i = 0; i < kPoints; ++i)
    landmarks.row(i) = camera_.Project(camera_points.row(mesh_.landmark_vertex[static_cast<size_t>(i)]).transpose()).transpose();
  // Outward in the image: from the landmark vertex toward a point 10 mm out along its strip's
  // outward direction, turned with the head.
  for (size_t s = 0; s < mesh_.strips.size(); ++s) {
    const FaceMesh3d::Strip& strip = mesh_.strips[s];
    const Eigen::Vector3d p = camera_points.row(mesh_.landmark_vertex[static_cast<size_t>(strip.point)]).transpose();
    const Eigen::Vector2d origin = camera_.Project(p);
    const Eigen::Vector2d out = (camera_.Project(p + 10.0 * (rotation * strip_outward_[s])) - origin).normalized();
    std::vector<Eigen::Vector2d> projected;
    std::vector<double> reach;
    double best = -1e300;
    for (int v : strip.vertices) {
      projected.push_back(camera_.Project(camera_points.row(v).transpose()));
      reach.push_back((projected.back() - origin).dot(out));
      best = std::max(best, reach.back());
    }
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double total = 0;
    for (size_t k = 0; k < projected.size(); ++k) {
      const double weight = std::exp((reach[k] - best) / options_.silhouette_softness_px);
      sum += weight * projected[k];
      total += weight;
    }
    landmarks.row(strip.point) = (sum / total).transpose();
  }
  return landmarks;
}

Phantom3dFrame Phantom3dRenderer::Render(const Eigen::Vector3d& euler, const Eigen::VectorXd& weights,
                                         const Eigen::Vector2d& pan_px) const {
  Phantom3dFrame frame;
  const Points3 shape = mesh_.Shape(weights, base_);
  Eigen::Vector3d position = head_position_;
  position.x() += pan_px.x() * position.z() / camera_.fx;
  position.y() += pan_px.y() * position.z() / camera_.fy;
  Eigen::Matrix3d rotation;
  const Points3 camera_points = Place(shape, position, euler, &rotation);
  const MeshRaster raster = RasteriseMesh(camera_points, mesh_.triangles, camera_, photo_.size());
  const Points frame_px = ProjectPoints(camera_, camera_points);

  // The background: the photo warped with the borders, the image's edges fixed.
  Points target = warp_source_;
  for (size_t k = 0; k < warp_vertices_.size(); ++k) target.row(static_cast<Eigen::Index>(k)) = frame_px.row(warp_vertices_[k]);
  cv::Mat map_x, map_y;
  PiecewiseAffineWarp(target, warp_triangles_, photo_.size()).Maps(warp_source_, &map_x, &map_y);
  // The face over it.
  for (int y = 0; y < photo_.rows; ++y) {
    const int* id = raster.triangle.ptr<int>(y);
    const cv::Vec2f* bary = raster.barycentric.ptr<cv::Vec2f>(y);
    float* mx = map_x.ptr<float>(y);
    float* my = map_y.ptr<float>(y);
    for (int x = 0; x < photo_.cols; ++x) {
      if (id[x] < 0) continue;
      const auto& tri = mesh_.triangles[static_cast<size_t>(id[x])];
      const double a = bary[x][0], b = bary[x][1], c = 1.0 - a - b;
      mx[x] = static_cast<float>(a * uv_(tri[0], 0) + b * uv_(tri[1], 0) + c * uv_(tri[2], 0));
      my[x] = static_cast<float>(a * uv_(tri[0], 1) + b * uv_(tri[1], 1) + c * uv_(tri[2], 1));
    }
  }
  cv::remap(photo_, frame.image, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  frame.face_mask = raster.triangle >= 0;

  frame.landmarks = TrackerLandmarks(camera_points, rotation);
  frame.translation_mm = position;
  frame.euler = euler;
  Points displacement(kPoints, 2);
  for (int i = 0; i < kPoints; ++i) {
    const int v = mesh_.landmark_vertex[static_cast<size_t>(i)];
    displacement.row(i) = (shape.row(v) - base_.row(v)).head<2>();
    if (i >= 17 && !PointVisible(raster, camera_, camera_points.row(v).transpose(), options_.hidden_tolerance_mm))
      ++frame.hidden_landmarks;
  }
  frame.injected_asymmetry = InjectedAsymmetry(scheme_, base_front_, displacement);
  return frame;
}

Eigen::VectorXd Phantom3dWeights(const PhantomState& state, const FaceMesh3d& mesh) {
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh.expressions.size()));
  auto add = [&](const std::string& name, double weight) {
    const int k = mesh.ExpressionIndex(name);
    if (k >= 0) weights(k) += weight;
  };
  std::vector<std::string> stems;
  switch (state.expression) {
    case PhantomExpression::kSmile: stems = {"mouthSmile"}; break;
    case PhantomExpression::kBrow: stems = {"browInnerUp", "browOuterUp"}; break;
    case PhantomExpression::kEyeClose: stems = {"eyeBlink"}; break;
    case PhantomExpression::kMouthPull: stems = {"mouthStretch"}; break;
    default: break;
  }
  for (const std::string& stem : stems) {
    add(stem + "_L", state.amount_left);
    add(stem + "_R", state.amount_right);
  }
  for (const auto& [name, weight] : state.blend) add(name, weight);
  return weights;
}

void CheckPhantom3dScript(const PhantomScript& script, const FaceMesh3d& mesh, const std::string& source_name) {
  for (const PhantomSegment& s : script.segments) {
    auto fail = [&](const std::string& what) {
      throw Error(ErrorKind::kData, "'" + source_name + "' line " + std::to_string(s.line) + ": " + what);
    };
    for (const auto& [name, weight] : s.blend)
      if (mesh.ExpressionIndex(name) < 0) {
        std::string known;
        for (const MeshExpression& e : mesh.expressions) known += (known.empty() ? "" : ", ") + e.name;
        fail("unknown blendshape '" + name + "'; the mesh has " + known +
             (mesh.expressions.size() < 57 ? " (--face3d DIR adds all of ICT-FaceKit's)" : ""));
      }
    const bool expression = s.expression == PhantomExpression::kSmile || s.expression == PhantomExpression::kBrow ||
                            s.expression == PhantomExpression::kEyeClose || s.expression == PhantomExpression::kMouthPull;
    if (expression && s.amount > 1)
      fail(std::string(ToString(s.expression)) + " amount must be <= 1 in a 3-D phantom (the blendshape's full weight)");
  }
}

Phantom3dFrame RenderPhantom3dState(const Phantom3dRenderer& renderer, const FaceMesh3d& mesh, const PhantomState& state) {
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
  return renderer.Render(state.euler_deg * kRadPerDeg, Phantom3dWeights(state, mesh), state.pan);
}

nlohmann::json Phantom3dRenderer::Describe() const {
  return {{"mesh", "ICT-FaceKit narrow face (MIT), " + std::to_string(mesh_.vertices_mm.rows()) + " vertices, " +
                       std::to_string(mesh_.triangles.size()) + " triangles"},
          {"camera", {{"fx", camera_.fx}, {"fy", camera_.fy}, {"cx", camera_.cx}, {"cy", camera_.cy}}},
          {"photo_pose", {{"pose_Tx", head_position_.x()}, {"pose_Ty", head_position_.y()}, {"pose_Tz", head_position_.z()},
                          {"pose_Rx", photo_euler_.x()}, {"pose_Ry", photo_euler_.y()}, {"pose_Rz", photo_euler_.z()}}},
          {"fit_residual", fit_residual_},
          {"photo_hidden_vertex_share", hidden_share_},
          {"symmetrised", options_.symmetrise},
          {"expressions", mesh_.expressions.size()}};
}

}  // namespace hemiface
