#include "framework/pose/head_pose_fitter.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>

#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr int kPoseParams = 6;  // rotation (axis-angle increment, camera frame), translation

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// The landmarks a fit uses: indices, image positions, weights.
struct Observations {
  std::vector<int> index;
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> weight;
};

// The fit's residuals and Jacobian at one state. Residuals are 2-D errors in mm at the face
// (pixels * Z_face / fx) over the noise sd, times sqrt(weight); columns: rotation (3),
// translation (3), expression (K), identity (when asked).
struct Linearisation {
  Eigen::VectorXd residuals;
  Eigen::MatrixXd jacobian;
  double data_cost = 0;
};

// The model points of a face (3N flat, head frame) and, for jaw points, their outline as
// seen from `camera_in_head`; `frontal` gives the outline seen along the head's z axis.
class ModelGeometry {
 public:
  // contour_model "strip": the built-in model's strips (only the built-in model has them).
  ModelGeometry(const FaceModel3d& model, const std::string& contour_model = "circle", double softness_mm = 0.5)
      : model_(model), contour_of_(static_cast<size_t>(model.num_points), -1), softness_mm_(softness_mm) {
    if (contour_model == "strip") strips_ = &BuiltinContourStrips();
    if (strips_) {
      for (size_t k = 0; k < strips_->size(); ++k) contour_of_[static_cast<size_t>((*strips_)[k].point)] = static_cast<int>(k);
    } else {
      for (size_t k = 0; k < model.contour.size(); ++k) contour_of_[static_cast<size_t>(model.contour[k].point)] = static_cast<int>(k);
    }
  }

  // Point i of `shape` (3N), moved onto its outline when it is a contour point.
  Eigen::Vector3d Point(const Eigen::VectorXd& shape, int i, const Eigen::Vector3d* camera_in_head) const {
    Eigen::Vector3d p = shape.segment<3>(3 * i);
    const int c = contour_of_[static_cast<size_t>(i)];
    if (c < 0) return p;
    if (strips_) return StripOutline((*strips_)[static_cast<size_t>(c)], p, camera_in_head);
    const ContourCircle& circle = model_.contour[static_cast<size_t>(c)];
    const Eigen::Vector3d u1 = circle.outward, u2 = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d normal = u1;  // seen from the front
    if (camera_in_head) {
      const Eigen::Vector3d ray = p - *camera_in_head;
      double a = ray.dot(u1), b = ray.dot(u2);
      const double n = std::hypot(a, b);
      if (n > 0) {
        a /= n;
        b /= n;
        // The in-plane normal perpendicular to the ray, on the outward side.
        normal = -b > 0 ? Eigen::Vector3d(-b * u1 + a * u2) : Eigen::Vector3d(b * u1 - a * u2);
      }
    }
    return p + circle.centre_offset + circle.radius * normal;
  }

 private:
  // The strip's outline as seen from `camera_in_head` (null: along the head's z axis): the
  // soft maximum, over its points, of their reach along `outward` in a view along the ray
  // through p (perspective: the reach over the depth along that ray, times the ray's length).
  Eigen::Vector3d StripOutline(const ContourStrip& strip, const Eigen::Vector3d& p, const Eigen::Vector3d* camera_in_head) const {
    Eigen::Vector3d view = Eigen::Vector3d::UnitZ(), w = strip.outward;
    double distance = 0;
    if (camera_in_head) {
      const Eigen::Vector3d ray = p - *camera_in_head;
      distance = ray.norm();
      view = ray / distance;
      w = (strip.outward - strip.outward.dot(view) * view).normalized();
    }
    const Eigen::Index n = strip.offsets_mm.rows();
    Eigen::VectorXd reach(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Vector3d o = strip.offsets_mm.row(k).transpose();
      reach(k) = camera_in_head ? distance * (distance * view + o).dot(w) / (distance * view + o).dot(view) : o.dot(w);
    }
    const double best = reach.maxCoeff();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double total = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const double weight = std::exp((reach(k) - best) / softness_mm_);
      sum += weight * strip.offsets_mm.row(k).transpose();
      total += weight;
    }
    return p + sum / total;
  }

  const FaceModel3d& model_;
  std::vector<int> contour_of_;
  double softness_mm_;
  const std::vector<ContourStrip>* strips_ = nullptr;
};

}  // namespace

std::vector<std::string> DefaultPoseExpressions() {
  return {"mouthSmile_L",  "mouthSmile_R",    "mouthStretch_L",   "mouthStretch_R", "browInnerUp_L", "browInnerUp_R",
          "browOuterUp_L", "browOuterUp_R",   "eyeBlink_L",       "eyeBlink_R",     "jawOpen"};
}

HeadPoseFitOptions HeadPoseFitOptions::ForExactLandmarks() {
  HeadPoseFitOptions options;
  options.symmetric_identity = true;
  options.identity_prior_per_frame = 0.3;
  return options;
}

bool HeadPoseFitOptions::Check(const FaceModel3d& model, std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "pose: " + what;
    return false;
  };
  if (identity_rounds < 1 || identity_rounds > 100) return fail("identity_rounds must be in [1, 100]");
  if (!(identity_prior_per_frame > 0 && std::isfinite(identity_prior_per_frame)))
    return fail("identity_prior_per_frame must be > 0");
  if (identity_modes < 0 || identity_modes > model.identity.cols())
    return fail("identity_modes must be in [0, " + std::to_string(model.identity.cols()) + "]");
  if (symmetric_identity && MirrorPartners(model).empty())
    return fail("symmetric_identity needs a 3-D model whose mean face is mirror-symmetric");
  if (!(noise_mm > 0 && std::isfinite(noise_mm))) return fail("noise_mm must be > 0");
  if (!(expression_sd >= 0 && std::isfinite(expression_sd))) return fail("expression_sd must be >= 0");
  if (!(contour_weight >= 0 && std::isfinite(contour_weight))) return fail("contour_weight must be >= 0");
  if (!(identity_contour_weight >= 0 && std::isfinite(identity_contour_weight)))
    return fail("identity_contour_weight must be >= 0");
  if (!(max_contour_weight >= contour_weight && max_contour_weight >= identity_contour_weight && std::isfinite(max_contour_weight)))
    return fail("max_contour_weight must be at least contour_weight and identity_contour_weight");
  if (max_iterations < 1 || max_iterations > 1000) return fail("max_iterations must be in [1, 1000]");
  if (contour_model != "circle" && contour_model != "strip") return fail("contour_model must be circle or strip");
  if (contour_model == "strip" && model.num_points != 68) return fail("only the built-in 68-point model has contour strips");
  if (!(strip_softness_mm > 0)) return fail("strip_softness_mm must be > 0");
  if (!(max_residual > 0)) return fail("max_residual must be > 0");
  if (model.normalisation_a < 0 || model.normalisation_b < 0) return fail("the model has no normalisation points");
  for (const std::string& name : expressions)
    if (model.ExpressionIndex(name) < 0) return fail("the 3-D model has no expression '" + name + "'");
  return true;
}

namespace {

// Everything one fit needs besides the state.
struct FitContext {
  const FaceModel3d& model;
  const Eigen::MatrixXd& expression;     // 3N x K: the fitted expressions' displacements
  const ModelGeometry& geometry;
  const Eigen::VectorXd& identity_mean;  // 3N
  const Eigen::MatrixXd& identity_basis;  // 3N x K_id: the identity modes fitted
  const Camera& camera;
  const Observations& obs;
  double sd = 1;             // noise, mm
  double expression_sd = 0;  // 0: no expression
  int expression_count = 0;
  int identity_count = 0;    // identity columns in the Jacobian (FitIdentity)
};

Eigen::VectorXd ShapeOf(const FitContext& ctx, const PoseFitState& s) {
  Eigen::VectorXd shape = ctx.identity_mean;
  if (ctx.expression_count > 0) shape.noalias() += ctx.expression * s.expression;
  return shape;
}

// Residuals (and the Jacobian if `jacobian`) at state `s`.
Linearisation Linearise(const FitContext& ctx, const PoseFitState& s, bool jacobian) {
  const int n = static_cast<int>(ctx.obs.index.size());
  const int k_exp = ctx.expression_count, k_id = ctx.identity_count;
  const int params = kPoseParams + k_exp + k_id;
  Linearisation lin;
  lin.residuals.resize(2 * n);
  if (jacobian) lin.jacobian.resize(2 * n, params);
  const Eigen::VectorXd shape = ShapeOf(ctx, s);
  const Eigen::Matrix3d& r = s.camera_from_head;
  const Eigen::Vector3d camera_in_head = -r.transpose() * s.translation;
  const double face_z = s.translation.z();
  const double mm_per_px = face_z / ctx.camera.fx;
  for (int k = 0; k < n; ++k) {
    const int i = ctx.obs.index[static_cast<size_t>(k)];
    const double scale = std::sqrt(ctx.obs.weight[static_cast<size_t>(k)]) * mm_per_px / ctx.sd;
    const Eigen::Vector3d rotated = r * ctx.geometry.Point(shape, i, &camera_in_head);
    const Eigen::Vector3d x = rotated + s.translation;
    const double inv_z = 1.0 / x.z();
    const Eigen::Vector2d projected(ctx.camera.fx * x.x() * inv_z + ctx.camera.cx, ctx.camera.fy * x.y() * inv_z + ctx.camera.cy);
    lin.residuals.segment<2>(2 * k) = scale * (projected - ctx.obs.xy[static_cast<size_t>(k)]);
    if (!jacobian) continue;
    Eigen::Matrix<double, 2, 3> jp;
    jp << ctx.camera.fx * inv_z, 0, -ctx.camera.fx * x.x() * inv_z * inv_z, 0, ctx.camera.fy * inv_z,
        -ctx.camera.fy * x.y() * inv_z * inv_z;
    jp *= scale;
    lin.jacobian.block<2, 3>(2 * k, 0) = -jp * Skew(rotated);
    lin.jacobian.block<2, 3>(2 * k, 3) = jp;
    const Eigen::Matrix<double, 2, 3> jr = jp * r;
    if (k_exp > 0) lin.jacobian.block(2 * k, kPoseParams, 2, k_exp).noalias() = jr * ctx.expression.middleRows<3>(3 * i);
    if (k_id > 0)
      lin.jacobian.block(2 * k, kPoseParams + k_exp, 2, k_id).noalias() =
          jr * ctx.identity_basis.block(3 * i, 0, 3, k_id);
  }
  lin.data_cost = lin.residuals.squaredNorm();
  return lin;
}

double Cost(const FitContext& ctx, const PoseFitState& s, double data_cost) {
  double cost = data_cost;
  if (ctx.expression_count > 0) cost += s.expression.squaredNorm() / (ctx.expression_sd * ctx.expression_sd);
  return cost;
}

// A frontal start: the mean face seen from the front, similarity-aligned to the landmarks.
PoseFitState FrontalStart(const FitContext& ctx) {
  const int n = static_cast<int>(ctx.obs.index.size());
  Points model_xy(n, 2), image_xy(n, 2);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const int i = ctx.obs.index[static_cast<size_t>(k)];
    const Eigen::Vector3d p = ctx.identity_mean.segment<3>(3 * i);
    model_xy.row(k) = p.head<2>().transpose();
    image_xy.row(k) = ctx.obs.xy[static_cast<size_t>(k)].transpose();
    centroid += p / n;
  }
  const ProcrustesResult fit = AlignProcrustes(model_xy, image_xy, {}, SimilarityOptions());
  PoseFitState s;
  const double roll = std::atan2(fit.rotation(1, 0), fit.rotation(0, 0));
  s.camera_from_head = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double z = ctx.camera.fx / fit.scale;  // depth of the face centroid
  const Eigen::Vector2d image_centroid = Centroid(image_xy);
  const Eigen::Vector3d rotated = s.camera_from_head * centroid;
  s.translation = Eigen::Vector3d((image_centroid.x() - ctx.camera.cx) * z / ctx.camera.fx - rotated.x(),
                                  (image_centroid.y() - ctx.camera.cy) * z / ctx.camera.fy - rotated.y(), z - rotated.z());
  s.expression = Eigen::VectorXd::Zero(ctx.expression_count);
  s.valid = true;
  return s;
}

// Levenberg-Marquardt over pose and expression from `s`. Returns whether it converged.
bool Minimise(const FitContext& ctx, int max_iterations, PoseFitState* s, int* iterations) {
  const int k_exp = ctx.expression_count;
  const int params = kPoseParams + k_exp;
  const double prior = k_exp > 0 ? 1.0 / (ctx.expression_sd * ctx.expression_sd) : 0;
  double lambda = 1e-3;
  Linearisation lin = Linearise(ctx, *s, true);
  double cost = Cost(ctx, *s, lin.data_cost);
  bool converged = false;
  double last_gain = 1;  // relative
  int it = 0;
  for (; it < max_iterations && !converged; ++it) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(params, params);
    a.selfadjointView<Eigen::Lower>().rankUpdate(lin.jacobian.transpose());
    a = a.selfadjointView<Eigen::Lower>();
    Eigen::VectorXd g = lin.jacobian.transpose() * lin.residuals;
    for (int j = 0; j < k_exp; ++j) {
      const int p = kPoseParams + j;
      a(p, p) += prior;
      g(p) += prior * s->expression(j);
      // A weight at a bound that the gradient pushes further out stays there this step
      // (projected Gauss-Newton; clamping a free step instead stalls the damping).
      const double e = s->expression(j);
      if ((e <= 0 && g(p) > 0) || (e >= 1 && g(p) < 0)) {
        a.row(p).setZero();
        a.col(p).setZero();
        a(p, p) = 1;
        g(p) = 0;
      }
    }
    while (true) {
      Eigen::MatrixXd damped = a;
      damped.diagonal() += lambda * (a.diagonal().array() + 1e-9).matrix();
      const Eigen::VectorXd step = -damped.ldlt().solve(g);
      if (!step.allFinite()) return false;
      PoseFitState trial = *s;
      trial.camera_from_head = ExpSO3(step.head<3>()) * s->camera_from_head;
      trial.translation += step.segment<3>(3);
      if (k_exp > 0) trial.expression = (s->expression + step.tail(k_exp)).cwiseMax(0.0).cwiseMin(1.0);
      if (!(trial.translation.z() > 0)) {
        lambda *= 10;
        if (lambda > 1e10) return false;
        continue;
      }
      // The residuals alone first: near the minimum most trials are refused (the damping
      // grows tenfold a trial up to 1e10), and the Jacobian is only needed at an accepted one.
      const double trial_cost = Cost(ctx, trial, Linearise(ctx, trial, false).data_cost);
      if (std::isfinite(trial_cost) && trial_cost <= cost) {
        last_gain = (cost - trial_cost) / (cost + 1e-12);
        *s = trial;
        lin = Linearise(ctx, trial, true);
        cost = trial_cost;
        lambda = std::max(lambda * 0.3, 1e-9);
        if (last_gain <= 1e-6 || step.norm() < 1e-6) converged = true;
        break;
      }
      lambda *= 10;
      if (lambda > 1e10) {
        converged = true;  // no step lowers the cost: a minimum
        break;
      }
    }
  }
  *iterations = it;
  // Out of iterations while the cost still fell by less than 0.1% a step: close enough.
  return converged || last_gain < 1e-3;
}

}  // namespace

HeadPoseFitter::HeadPoseFitter(const FaceModel3d& model, const HeadPoseFitOptions& options)
    : model_(model),
      options_(options),
      floor_contour_weight_(options.contour_weight),
      floor_identity_contour_weight_(options.identity_contour_weight) {
  std::string error;
  if (!options.Check(model, &error)) throw Error(ErrorKind::kUsage, error);
  if (options.expressions.empty()) {
    expression_ = model.expression;
    expression_names_ = model.expression_names;
  } else {
    expression_.resize(model.expression.rows(), static_cast<Eigen::Index>(options.expressions.size()));
    for (size_t k = 0; k < options.expressions.size(); ++k)
      expression_.col(static_cast<Eigen::Index>(k)) = model.expression.col(model.ExpressionIndex(options.expressions[k]));
    expression_names_ = options.expressions;
  }
  if (options.symmetric_identity) symmetric_identity_modes_ = SymmetricIdentityModes(model);
  set_identity(Eigen::VectorXd());
}

void HeadPoseFitter::set_identity(const Eigen::VectorXd& weights) {
  identity_ = weights;
  identity_mean_ = model_.mean;
  if (weights.size() > 0) identity_mean_.noalias() += identity_basis().leftCols(weights.size()) * weights;
}

namespace {

// Which of the model's points are jaw-contour points (matched to an outline).
std::vector<bool> ContourPoints(const FaceModel3d& model) {
  std::vector<bool> contour(static_cast<size_t>(model.num_points), false);
  for (const ContourCircle& c : model.contour) contour[static_cast<size_t>(c.point)] = true;
  return contour;
}

// Landmark i is visible and finite.
bool Usable(const Landmarks& landmarks, int i) {
  return (landmarks.visible.empty() || landmarks.visible[static_cast<size_t>(i)]) && landmarks.points.row(i).allFinite();
}

// The usable landmarks, or a reason why there are too few.
bool Gather(const Landmarks& landmarks, const FaceModel3d& model, double contour_weight, Observations* obs,
            double* iod, std::string* why) {
  if (landmarks.size() != model.num_points) {
    *why = "pose: " + std::to_string(landmarks.size()) + " landmarks, the 3-D model has " + std::to_string(model.num_points);
    return false;
  }
  const std::vector<bool> contour = ContourPoints(model);
  for (int i = 0; i < model.num_points; ++i) {
    if (!Usable(landmarks, i)) continue;
    const double w = contour[static_cast<size_t>(i)] ? contour_weight : 1.0;
    if (w <= 0) continue;
    obs->index.push_back(i);
    obs->xy.emplace_back(landmarks.points(i, 0), landmarks.points(i, 1));
    obs->weight.push_back(w);
  }
  if (obs->index.size() < 6) {
    *why = "pose: fewer than 6 usable landmarks";
    return false;
  }
  const int a = model.normalisation_a, b = model.normalisation_b;
  *iod = Usable(landmarks, a) && Usable(landmarks, b) ? (landmarks.points.row(a) - landmarks.points.row(b)).norm() : 0;
  if (!(*iod > 1e-3)) {
    *why = "pose: collapsed landmarks (inter-ocular distance " + std::to_string(*iod) + " px)";
    return false;
  }
  return true;
}

}  // namespace

HeadPose HeadPoseFitter::Fit(const Landmarks& landmarks, const Camera& camera, PoseFitState* state) const {
  HeadPose pose;
  Observations obs;
  double iod = 0;
  if (!Gather(landmarks, model_, options_.contour_weight, &obs, &iod, &pose.message)) {
    state->valid = false;
    return pose;
  }
  const ModelGeometry geometry(model_, options_.contour_model, options_.strip_softness_mm);
  FitContext ctx{model_, expression_, geometry, identity_mean_, identity_basis(), camera, obs, options_.noise_mm, options_.expression_sd,
                 options_.expression_sd > 0 ? static_cast<int>(expression_.cols()) : 0, 0};
  PoseFitState s = state->valid && state->expression.size() == ctx.expression_count ? *state : FrontalStart(ctx);
  const bool converged = Minimise(ctx, options_.max_iterations, &s, &pose.iterations);

  // Residual in pixels over the points used, and the frontal view.
  const Eigen::VectorXd shape = ShapeOf(ctx, s);
  const Eigen::Matrix3d& r = s.camera_from_head;
  const Eigen::Vector3d camera_in_head = -r.transpose() * s.translation;
  pose.points_mm.resize(model_.num_points, 3);
  for (int i = 0; i < model_.num_points; ++i)
    pose.points_mm.row(i) = (r * geometry.Point(shape, i, &camera_in_head) + s.translation).transpose();
  double ss = 0, wsum = 0;
  std::vector<Eigen::Vector3d> lifted(static_cast<size_t>(model_.num_points), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < obs.index.size(); ++k) {
    const int i = obs.index[k];
    const Eigen::Vector3d x = pose.points_mm.row(i).transpose();
    const Eigen::Vector2d projected = camera.Project(x);
    ss += obs.weight[k] * (projected - obs.xy[k]).squaredNorm();
    wsum += obs.weight[k];
    // The landmark's ray met at the model point's depth, less the model point, in the head frame.
    const Eigen::Vector3d on_ray = camera.PointOnRay(obs.xy[k], x.z());
    lifted[static_cast<size_t>(i)] = r.transpose() * (on_ray - x);
  }
  pose.residual_px = std::sqrt(ss / wsum);
  pose.residual = pose.residual_px / iod;
  if (!converged || !s.translation.allFinite() || !(pose.residual <= options_.max_residual)) {
    pose.message = "pose fit did not converge (residual " + std::to_string(pose.residual) + " of the inter-ocular distance)";
    state->valid = false;
    return pose;
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < model_.num_points; ++i) centroid += identity_mean_.segment<3>(3 * i) / model_.num_points;
  pose.camera_from_head = r;
  pose.translation_mm = r * centroid + s.translation;
  pose.euler = EulerXYZ(RayFromCamera(pose.translation_mm).transpose() * r);
  pose.expression = s.expression;
  const double px_per_mm = camera.fx / pose.translation_mm.z();
  pose.px_per_mm = px_per_mm;
  pose.frontal.resize(model_.num_points, 2);
  for (int i = 0; i < model_.num_points; ++i) {
    const Eigen::Vector3d front = geometry.Point(shape, i, nullptr) + lifted[static_cast<size_t>(i)];
    pose.frontal.row(i) = px_per_mm * front.head<2>().transpose();
  }
  pose.success = true;
  *state = s;
  return pose;
}

namespace {

// The inner points' mean squared residual over the jaw points' (each over the frame's
// inter-ocular distance) in `fits` of `frames` (failed fits left out); NaN without jaw points
// or residuals.
double ContourVarianceRatio(const FaceModel3d& model, const Camera& camera, const std::vector<Landmarks>& frames,
                            const std::vector<HeadPose>& fits) {
  const std::vector<bool> contour = ContourPoints(model);
  double inner = 0, jaw = 0;
  int64_t n_inner = 0, n_jaw = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    const Landmarks& landmarks = frames[f];
    if (!fits[f].success) continue;
    const double iod2 = (landmarks.points.row(model.normalisation_a) - landmarks.points.row(model.normalisation_b)).squaredNorm();
    for (int i = 0; i < model.num_points; ++i) {
      if (!Usable(landmarks, i)) continue;
      const double d2 =
          (camera.Project(fits[f].points_mm.row(i).transpose()) - landmarks.points.row(i).transpose()).squaredNorm() / iod2;
      if (contour[static_cast<size_t>(i)]) {
        jaw += d2;
        ++n_jaw;
      } else {
        inner += d2;
        ++n_inner;
      }
    }
  }
  if (n_inner == 0 || n_jaw == 0 || !(jaw > 0)) return std::nan("");
  return (inner / static_cast<double>(n_inner)) / (jaw / static_cast<double>(n_jaw));
}

}  // namespace

int HeadPoseFitter::FitIdentity(const std::vector<Landmarks>& frames, const Camera& camera) {
  options_.contour_weight = floor_contour_weight_;
  options_.identity_contour_weight = floor_identity_contour_weight_;
  std::vector<HeadPose> fits;
  int used = FitIdentityOnce(frames, camera, &fits);
  contour_weight_estimate_ = std::nan("");
  if (!options_.estimate_contour_weight || used == 0) return used;
  // Two passes, each refitting the identity at the weight the last one's residuals give (the
  // jaw's residual shrinks as its weight grows, so the estimate rises toward its bound for
  // landmarks on the model's outline); none when the first estimate is within the floor. A
  // fixed number of passes keeps the result a continuous function of the landmarks (a resumed
  // run, which reads them rounded from frames.csv, gets the same weights).
  for (int pass = 0; pass < 2; ++pass) {
    contour_weight_estimate_ = ContourVarianceRatio(model_, camera, frames, fits);
    const double w = std::min(options_.max_contour_weight, contour_weight_estimate_);
    if (!(w > floor_contour_weight_ || w > floor_identity_contour_weight_)) break;  // also NaN
    options_.contour_weight = std::max(floor_contour_weight_, w);
    options_.identity_contour_weight = std::max(floor_identity_contour_weight_, w);
    used = FitIdentityOnce(frames, camera, &fits);
    if (used == 0) break;
  }
  return used;
}

int HeadPoseFitter::FitIdentityOnce(const std::vector<Landmarks>& frames, const Camera& camera, std::vector<HeadPose>* fits) {
  fits->assign(frames.size(), HeadPose());
  const int k_id = std::min<int>(options_.identity_modes, static_cast<int>(model_.identity.cols()));
  if (k_id == 0 || frames.empty()) return 0;
  const ModelGeometry geometry(model_, options_.contour_model, options_.strip_softness_mm);
  // Per frame, its pose and (with identity_expressions) its expression weights are fitted
  // with the shared identity; without, the frames are taken to be neutral.
  const int k_exp = options_.identity_expressions && options_.expression_sd > 0 ? static_cast<int>(expression_.cols()) : 0;
  const double expression_sd = k_exp > 0 ? options_.expression_sd : 0;
  const int block = kPoseParams + k_exp;
  // Start: each frame's pose with the mean face, no expression.
  HeadPoseFitter rigid(model_, options_);
  rigid.options_.expression_sd = 0;
  rigid.options_.contour_weight = options_.identity_contour_weight;
  std::vector<PoseFitState> states(frames.size());
  std::vector<Observations> observations(frames.size());
  for (size_t f = 0; f < frames.size(); ++f) {
    rigid.Fit(frames[f], camera, &states[f]);
    states[f].expression = Eigen::VectorXd::Zero(k_exp);
    double iod = 0;
    std::string why;
    if (states[f].valid) Gather(frames[f], model_, options_.identity_contour_weight, &observations[f], &iod, &why);
  }
  // Gauss-Newton on every frame's pose (and expression) and the shared identity together
  // (prior N(0, 1) on each identity weight), each frame's block eliminated (Schur complement).
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(k_id);
  int valid_frames = 0;
  for (const PoseFitState& st : states) valid_frames += st.valid ? 1 : 0;
  const double prior = valid_frames * options_.identity_prior_per_frame;
  auto total_cost = [&](const Eigen::VectorXd& w, const std::vector<PoseFitState>& st) {
    rigid.set_identity(w);
    double cost = prior * w.squaredNorm();
    for (size_t f = 0; f < frames.size(); ++f) {
      if (!st[f].valid) continue;
      FitContext ctx{model_, expression_, geometry, rigid.identity_mean_, identity_basis(), camera, observations[f], options_.noise_mm, expression_sd, k_exp, 0};
      cost += Cost(ctx, st[f], Linearise(ctx, st[f], false).data_cost);
    }
    return cost;
  };
  double cost = total_cost(weights, states);
  const double expression_prior = k_exp > 0 ? 1.0 / (expression_sd * expression_sd) : 0;
  for (int round = 0; round < options_.identity_rounds; ++round) {
    rigid.set_identity(weights);
    Eigen::MatrixXd schur = prior * Eigen::MatrixXd::Identity(k_id, k_id);
    Eigen::VectorXd rhs = prior * weights;
    struct Block {
      Eigen::MatrixXd inverse;        // block x block
      Eigen::MatrixXd block_identity;  // block x k_id
      Eigen::VectorXd gradient;        // block
    };
    std::vector<Block> blocks(frames.size());
    for (size_t f = 0; f < frames.size(); ++f) {
      if (!states[f].valid) continue;
      FitContext ctx{model_, expression_, geometry, rigid.identity_mean_, identity_basis(), camera, observations[f], options_.noise_mm, expression_sd, k_exp, k_id};
      const Linearisation lin = Linearise(ctx, states[f], true);
      const auto jp = lin.jacobian.leftCols(block);
      const auto ja = lin.jacobian.rightCols(k_id);
      Eigen::MatrixXd app = jp.transpose() * jp;
      app.diagonal() *= 1.0 + 1e-6;
      Block& b = blocks[f];
      b.gradient = jp.transpose() * lin.residuals;
      for (int j = 0; j < k_exp; ++j) {
        app(kPoseParams + j, kPoseParams + j) += expression_prior;
        b.gradient(kPoseParams + j) += expression_prior * states[f].expression(j);
      }
      b.inverse = app.inverse();
      b.block_identity = jp.transpose() * ja;
      // Only the lower triangle: the LDLT below reads no other.
      schur.selfadjointView<Eigen::Lower>().rankUpdate(ja.transpose());
      schur.noalias() -= b.block_identity.transpose() * (b.inverse * b.block_identity);
      rhs.noalias() += ja.transpose() * lin.residuals - b.block_identity.transpose() * b.inverse * b.gradient;
    }
    const Eigen::VectorXd step = -schur.ldlt().solve(rhs);
    // Halve the step until the cost falls.
    bool improved = false;
    for (double scale = 1; scale > 1e-3 && !improved; scale *= 0.5) {
      std::vector<PoseFitState> trial = states;
      for (size_t f = 0; f < frames.size(); ++f) {
        if (!trial[f].valid) continue;
        const Eigen::VectorXd dp = -blocks[f].inverse * (blocks[f].gradient + blocks[f].block_identity * (scale * step));
        trial[f].camera_from_head = ExpSO3(scale * dp.head<3>()) * trial[f].camera_from_head;
        trial[f].translation += scale * dp.segment<3>(3);
        if (k_exp > 0) trial[f].expression = (trial[f].expression + scale * dp.tail(k_exp)).cwiseMax(0.0).cwiseMin(1.0);
      }
      const Eigen::VectorXd trial_weights = weights + scale * step;
      const double trial_cost = total_cost(trial_weights, trial);
      if (std::isfinite(trial_cost) && trial_cost < cost) {
        improved = true;
        const double gain = (cost - trial_cost) / cost;
        cost = trial_cost;
        weights = trial_weights;
        states = std::move(trial);
        if (gain < 1e-7) round = options_.identity_rounds;
      }
    }
    if (!improved) break;
  }
  // The frames whose fit succeeds with this identity.
  set_identity(weights);
  int used = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    PoseFitState state;
    (*fits)[f] = Fit(frames[f], camera, &state);
    if ((*fits)[f].success) ++used;
  }
  if (used == 0) set_identity(Eigen::VectorXd());
  return used;
}

}  // namespace hemiface
