#include "backends/aam/aam_fitter.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

// What of a texture error (texture - mean texture) the texture modes cannot explain.
Eigen::VectorXf OffModel(const AamLevel& level, const Eigen::VectorXf& error) {
  return error - level.texture_modes * (level.texture_modes.transpose() * error);
}

// Mean |texture - its projection on the texture modes|, normalised units.
double Residual(const AamLevel& level, const Eigen::VectorXf& texture) {
  return static_cast<double>(OffModel(level, texture - level.texture_mean).cwiseAbs().mean());
}

// Both fitters' objective: the texture error with the texture modes projected out, squared.
double ProjectedOut(const AamLevel& level, const Eigen::VectorXf& error) {
  return static_cast<double>(OffModel(level, error).squaredNorm());
}

double MaxMove(const Points& a, const Points& b) { return std::sqrt((a - b).rowwise().squaredNorm().maxCoeff()); }

// Coarse to fine over the crop pyramid; `fit_level` refines a shape (level crop coordinates)
// and returns its iteration count.
template <typename FitLevel>
AamFitResult FitPyramid(const AamModel& model, const cv::Mat& image, const Points& estimate, FitLevel fit_level) {
  const FaceCrop crop = model.Crop(image, estimate);
  const int levels = static_cast<int>(model.levels().size());
  Points shape = crop.ToCrop(estimate) * std::pow(0.5, levels - 1);
  AamFitResult result;
  AamModel::FeatureLevel finest;
  for (int l = levels - 1; l >= 0; --l) {
    const AamModel::FeatureLevel features = model.Features(crop.levels[static_cast<size_t>(l)]);
    result.iterations += fit_level(features, l, &shape);
    if (l > 0) shape *= 2.0;
    else finest = features;
  }
  result.residual = Residual(model.levels()[0], model.SampleTexture(finest, shape, 0));
  result.shape = crop.ToImage(shape);
  return result;
}

class ProjectOutFitter final : public AamFitter {
 public:
  // `alternating`: the template's gradients are those of the mean texture plus the current
  // appearance, recomputed each iteration (see the header).
  ProjectOutFitter(const AamModel& model, const AamFitOptions& options, bool alternating)
      : model_(model), options_(options), alternating_(alternating) {
    for (size_t l = 0; l < model.levels().size(); ++l) levels_.push_back(Precompute(static_cast<int>(l)));
    const int points = model.shape_model().num_points();
    triangles_of_vertex_.resize(static_cast<size_t>(points));
    for (size_t t = 0; t < model.triangles().size(); ++t)
      for (int v : model.triangles()[t]) triangles_of_vertex_[static_cast<size_t>(v)].push_back(static_cast<int>(t));
  }

  AamFitResult Fit(const cv::Mat& image, const Points& estimate) const override {
    return FitPyramid(model_, image, estimate, [&](const AamModel::FeatureLevel& crop, int l, Points* shape) { return FitLevel(crop, l, shape); });
  }

  std::string name() const override { return alternating_ ? "alternating" : "project-out"; }

 private:
  struct Level {
    Eigen::MatrixXd basis;      // 2N x P, orthonormal: 4 similarity directions, then shape modes
    Eigen::MatrixXf update;     // P x pixels: (H + D)^-1 SD^T with the texture modes projected out
    Eigen::MatrixXd prior;      // P x (shape modes): (H + D)^-1 D, the pull of the shape prior
    std::vector<Eigen::Matrix2d> triangle_inverse;  // per triangle: [a1 - a0, a2 - a0]^-1 over s0 (NaN if degenerate)
  };

  // The steepest-descent images (texture values x parameters) of `template_texture` (a
  // texture of level l: the mean, or the mean plus the current appearance) over `basis`:
  // each channel's gradient over the reference frame, one-sided at the mask's edge, through
  // the warp's derivative.
  Eigen::MatrixXd Steepest(int l, const Eigen::VectorXf& template_texture, const Eigen::MatrixXd& basis) const {
    const AamLevel& level = model_.levels()[static_cast<size_t>(l)];
    const int parameters = static_cast<int>(basis.cols());
    const cv::Size size = level.crop_size;
    const int pixels = level.num_pixels();
    cv::Mat inside(size, CV_8U, cv::Scalar(0));
    for (int j = 0; j < pixels; ++j) {
      const int index = level.pixel_index[static_cast<size_t>(j)];
      inside.at<uchar>(index / size.width, index % size.width) = 1;
    }
    const cv::Mat& triangle_of_pixel = level.layout.triangle_of_pixel();
    const cv::Mat& barycentric = level.layout.barycentric();
    Eigen::MatrixXd steepest(model_.texture_length(l), parameters);
    for (int channel = 0; channel < model_.num_channels(); ++channel) {
      cv::Mat mean_image(size, CV_32F, cv::Scalar(0));
      for (int j = 0; j < pixels; ++j) {
        const int index = level.pixel_index[static_cast<size_t>(j)];
        mean_image.at<float>(index / size.width, index % size.width) = template_texture(channel * pixels + j);
      }
      auto derivative = [&](int x, int y, int dx, int dy) -> float {
        auto in = [&](int xx, int yy) {
          return xx >= 0 && yy >= 0 && xx < size.width && yy < size.height && inside.at<uchar>(yy, xx);
        };
        const bool forward = in(x + dx, y + dy), backward = in(x - dx, y - dy);
        if (forward && backward) return 0.5f * (mean_image.at<float>(y + dy, x + dx) - mean_image.at<float>(y - dy, x - dx));
        if (forward) return mean_image.at<float>(y + dy, x + dx) - mean_image.at<float>(y, x);
        if (backward) return mean_image.at<float>(y, x) - mean_image.at<float>(y - dy, x - dx);
        return 0.0f;
      };
      for (int j = 0; j < pixels; ++j) {
        const int index = level.pixel_index[static_cast<size_t>(j)];
        const int x = index % size.width, y = index / size.width;
        const float gx = derivative(x, y, 1, 0), gy = derivative(x, y, 0, 1);
        const Triangle& t = model_.triangles()[static_cast<size_t>(triangle_of_pixel.at<int>(y, x))];
        const cv::Vec2f bc = barycentric.at<cv::Vec2f>(y, x);
        const double w[3] = {bc[0], bc[1], 1.0 - bc[0] - bc[1]};
        auto row = steepest.row(channel * pixels + j);
        row.setZero();
        for (int k = 0; k < 3; ++k)
          row += w[k] * (gx * basis.row(2 * t[static_cast<size_t>(k)]) +
                         gy * basis.row(2 * t[static_cast<size_t>(k)] + 1));
      }
    }
    return steepest;
  }

  // The Gauss-Newton update of level l for `steepest`: with the texture modes and the
  // constant projected out, and the shape prior: update = (H + D)^-1 SD^T, prior = (H + D)^-1 D.
  void Solve(int l, Eigen::MatrixXd steepest, Eigen::MatrixXf* update, Eigen::MatrixXd* prior) const {
    const AamLevel& level = model_.levels()[static_cast<size_t>(l)];
    const Eigen::Index shape_modes = model_.shape_model().num_modes();
    const Eigen::Index parameters = steepest.cols();
    // Project out the texture modes and the constant (textures are normalised to zero mean).
    const Eigen::MatrixXd modes = level.texture_modes.cast<double>();
    steepest -= modes * (modes.transpose() * steepest);
    steepest.rowwise() -= steepest.colwise().mean();
    Eigen::MatrixXd hessian = steepest.transpose() * steepest;
    const Eigen::MatrixXd d = ShapePrior(l, parameters);
    hessian.bottomRightCorner(shape_modes, shape_modes) += d.bottomRows(shape_modes);
    const auto solver = hessian.ldlt();
    *update = solver.solve(steepest.transpose()).cast<float>();
    *prior = solver.solve(d);
  }

  // Shape prior (Bayesian AAM): D (parameters x shape modes), a Gaussian on the shape
  // parameters with the model's variances, against the texture residual's variance per
  // pixel. Without it, modes that move only blurry parts of the mean texture (the jaw line)
  // take large noisy steps and the fit drifts away even from a training face's true shape.
  Eigen::MatrixXd ShapePrior(int l, Eigen::Index parameters) const {
    const AamLevel& level = model_.levels()[static_cast<size_t>(l)];
    const Eigen::Index shape_modes = model_.shape_model().num_modes();
    const double noise = std::pow(level.residual_median * 1.25, 2);  // mean |r| -> variance (Gaussian)
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(parameters, shape_modes);
    for (Eigen::Index k = 0; k < shape_modes; ++k) {
      const double variance = model_.shape_model().variances()(k) * level.scale * level.scale;
      d(4 + k, k) = options_.shape_prior * noise / variance;
    }
    return d;
  }

  // The alternating step (see the header): the appearance c = A^T e of the texture error e,
  // the steepest-descent images J of the template mean + A c, and the Gauss-Newton step with
  // A projected out, formed in the modes' space (H = J^T J - (A^T J)^T A^T J; the gradient
  // J^T e - (A^T J)^T c), in floats: one product of J with the modes per iteration.
  Eigen::VectorXd AlternatingStep(int l, const Level& pre, const Eigen::VectorXf& error, const Eigen::VectorXd& b) const {
    const AamLevel& level = model_.levels()[static_cast<size_t>(l)];
    const Eigen::Index shape_modes = model_.shape_model().num_modes();
    const Eigen::VectorXf c = level.texture_modes.transpose() * error;
    Eigen::MatrixXf j = Steepest(l, level.texture_mean + level.texture_modes * c, pre.basis).cast<float>();
    j.rowwise() -= j.colwise().mean();
    const Eigen::MatrixXf aj = level.texture_modes.transpose() * j;
    Eigen::MatrixXd hessian = (j.transpose() * j - aj.transpose() * aj).cast<double>();
    const Eigen::VectorXd gradient = (j.transpose() * error - aj.transpose() * c).cast<double>();
    const Eigen::MatrixXd d = ShapePrior(l, j.cols());
    hessian.bottomRightCorner(shape_modes, shape_modes) += d.bottomRows(shape_modes);
    return hessian.ldlt().solve(gradient + d * (b * level.scale));
  }

  Level Precompute(int l) const {
    const AamLevel& level = model_.levels()[static_cast<size_t>(l)];
    const Points& s0 = level.reference;
    const int n = static_cast<int>(s0.rows());
    const Points centred = Centred(s0);
    const Eigen::Index shape_modes = model_.shape_model().num_modes();
    Eigen::MatrixXd raw(2 * n, 4 + shape_modes);
    for (int i = 0; i < n; ++i) {
      raw.block<1, 4>(2 * i, 0) << centred(i, 0), -centred(i, 1), 1, 0;
      raw.block<1, 4>(2 * i + 1, 0) << centred(i, 1), centred(i, 0), 0, 1;
    }
    raw.rightCols(shape_modes) = model_.shape_model().modes();
    // Gram-Schmidt through QR keeps the similarity directions first and makes the shape
    // modes orthogonal to them.
    Level out;
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(raw);
    out.basis = qr.householderQ() * Eigen::MatrixXd::Identity(2 * n, raw.cols());
    // Householder QR may flip a column's sign; keep each column pointing like its source
    // mode, so shape parameters mean the same in the basis and in the shape model.
    const Eigen::MatrixXd r = qr.matrixQR().topRows(raw.cols()).triangularView<Eigen::Upper>();
    for (Eigen::Index k = 0; k < raw.cols(); ++k)
      if (r(k, k) < 0) out.basis.col(k) *= -1.0;
    const Eigen::MatrixXd steepest = Steepest(l, level.texture_mean, out.basis);
    Solve(l, steepest, &out.update, &out.prior);
    for (const Triangle& t : model_.triangles()) {
      Eigen::Matrix2d from;
      from << (s0.row(t[1]) - s0.row(t[0])).transpose(), (s0.row(t[2]) - s0.row(t[0])).transpose();
      out.triangle_inverse.push_back(std::abs(from.determinant()) > 1e-12
                                         ? Eigen::Matrix2d(from.inverse())
                                         : Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
    return out;
  }

  // The current warp applied to the reference shape moved by -ds: the inverse composition
  // W(x; p) o W(x; dp)^-1, each vertex mapped through the affine maps of its triangles
  // (Matthews & Baker's approximation), averaged.
  Points Compose(const Level& pre, const Points& s0, const Points& shape, const Eigen::VectorXd& ds) const {
    const Eigen::Index n = s0.rows();
    const auto& triangles = model_.triangles();
    Points composed(n, 2);
    for (Eigen::Index v = 0; v < n; ++v) {
      const Eigen::Vector2d q(s0(v, 0) - ds(2 * v), s0(v, 1) - ds(2 * v + 1));
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      int count = 0;
      for (int t : triangles_of_vertex_[static_cast<size_t>(v)]) {
        const Triangle& tri = triangles[static_cast<size_t>(t)];
        const Eigen::Matrix2d& inverse = pre.triangle_inverse[static_cast<size_t>(t)];
        if (!inverse.allFinite()) continue;
        const Eigen::Vector2d w = inverse * (q - s0.row(tri[0]).transpose());
        const Eigen::Vector2d b0 = shape.row(tri[0]).transpose();
        sum += b0 + w.x() * (shape.row(tri[1]).transpose() - b0) + w.y() * (shape.row(tri[2]).transpose() - b0);
        ++count;
      }
      composed.row(v) = count > 0 ? Eigen::RowVector2d(sum.transpose() / count) : shape.row(v);
    }
    return composed;
  }

  int FitLevel(const AamModel::FeatureLevel& crop, int l, Points* shape) const {
    const AamLevel& level = model_.levels()[static_cast<size_t>(l)];
    const Level& pre = levels_[static_cast<size_t>(l)];
    Eigen::VectorXf error = model_.SampleTexture(crop, *shape, l) - level.texture_mean;
    double objective = ProjectedOut(level, error);
    Eigen::VectorXd b;  // shape parameters of *shape
    model_.shape_model().Constrain(*shape, &b);
    int iteration = 0;
    while (iteration < options_.max_iterations) {
      ++iteration;
      const Eigen::VectorXd dp = alternating_ ? AlternatingStep(l, pre, error, b)
                                              : Eigen::VectorXd((pre.update * error).cast<double>() + pre.prior * (b * level.scale));
      // The Gauss-Newton step of the mean texture's linearisation can overshoot where the
      // mean is blurry (generic models); a step that does not lower the objective is halved,
      // twice at most, so the fit never walks away from a good start.
      bool accepted = false;
      double move = 0;
      for (double step = 1.0; step >= 0.25 && !accepted; step *= 0.5) {
        Eigen::VectorXd next_b;
        const Points next =
            model_.shape_model().Constrain(Compose(pre, level.reference, *shape, pre.basis * (step * dp)), &next_b);
        if (!next.allFinite()) break;
        Eigen::VectorXf next_error = model_.SampleTexture(crop, next, l) - level.texture_mean;
        const double next_objective = ProjectedOut(level, next_error);
        if (next_objective < objective) {
          accepted = true;
          move = MaxMove(next, *shape);
          *shape = next;
          b = std::move(next_b);
          error = std::move(next_error);
          objective = next_objective;
        }
      }
      if (!accepted || move < options_.tolerance) break;
    }
    return iteration;
  }

  const AamModel& model_;
  AamFitOptions options_;
  bool alternating_ = false;
  std::vector<Level> levels_;
  std::vector<std::vector<int>> triangles_of_vertex_;
};

class RegressionFitter final : public AamFitter {
 public:
  RegressionFitter(const AamModel& model, const AamFitOptions& options) : model_(model), options_(options) {}

  AamFitResult Fit(const cv::Mat& image, const Points& estimate) const override {
    return FitPyramid(model_, image, estimate, [&](const AamModel::FeatureLevel& crop, int l, Points* shape) { return FitLevel(crop, l, shape); });
  }

  std::string name() const override { return "regression"; }

 private:
  struct State {
    Eigen::VectorXd c;        // combined parameters
    Eigen::Matrix2d m;        // pose: crop = m (x - centre) + centre + t for a model shape x
    Eigen::Vector2d t;
  };

  Points ShapeOf(const AamLevel& level, int l, const State& s) const {
    const int shape_modes = model_.shape_model().num_modes();
    const Points x = model_.LevelShape(level.combined_modes.topRows(shape_modes) * s.c / level.shape_weight, l);
    const Eigen::RowVector2d centre = Centroid(level.reference).transpose();
    return (((x.rowwise() - centre) * s.m.transpose()).rowwise() + centre).rowwise() + s.t.transpose();
  }

  // Texture difference (sampled - model) of a state, and how well the texture model can
  // explain the sampled texture at all (its error with the texture modes projected out). A
  // step is judged by the latter, which depends on the shape alone, so a step that only
  // moves the texture parameters cannot pass for progress.
  double Difference(const AamModel::FeatureLevel& crop, const AamLevel& level, int l, const State& s, Eigen::VectorXf* difference) const {
    const Eigen::Index k = level.texture_modes.cols();
    const Eigen::VectorXf sampled = model_.SampleTexture(crop, ShapeOf(level, l, s), l);
    const Eigen::VectorXf model_texture =
        level.texture_mean + level.texture_modes * (level.combined_modes.bottomRows(k) * s.c).cast<float>();
    *difference = sampled - model_texture;
    return ProjectedOut(level, sampled - level.texture_mean);
  }

  int FitLevel(const AamModel::FeatureLevel& crop, int l, Points* shape) const {
    const AamLevel& level = model_.levels()[static_cast<size_t>(l)];
    const int shape_modes = model_.shape_model().num_modes();
    const Eigen::VectorXd limit = 3.0 * level.combined_variances.cwiseSqrt();
    auto clamp = [&](const Eigen::VectorXd& c) { return Eigen::VectorXd(c.cwiseMax(-limit).cwiseMin(limit)); };
    // Start: the combined parameters nearest zero whose shape is the estimate's. (Projecting
    // the texture under a misplaced start onto the model as well, the first version, let the
    // texture part pull the start shape away before the search began.)
    Eigen::VectorXd b_s;
    model_.shape_model().Constrain(*shape, &b_s);
    const Eigen::MatrixXd q_s = level.combined_modes.topRows(shape_modes);
    State state;
    state.c = clamp(q_s.transpose() * (q_s * q_s.transpose()).ldlt().solve(level.shape_weight * b_s));
    {
      const Points x = model_.LevelShape(level.combined_modes.topRows(shape_modes) * state.c / level.shape_weight, l);
      const ProcrustesResult pose = AlignProcrustes(x, *shape, {}, SimilarityOptions());
      const Eigen::Vector2d centre = Centroid(level.reference);
      state.m = pose.scale * pose.rotation;
      state.t = pose.translation + state.m * centre - centre;
    }
    Eigen::VectorXf difference;
    double error = Difference(crop, level, l, state, &difference);
    int iteration = 0;
    while (iteration < options_.max_iterations) {
      ++iteration;
      const Eigen::VectorXd delta = (level.regression * difference).cast<double>();
      bool improved = false;
      for (double step : {1.0, 0.5, 0.25}) {
        State next = state;
        next.c = clamp(state.c - step * delta.tail(delta.size() - 4));
        // pose o S(-step * delta): S scales/rotates about the centre, then translates.
        const Eigen::Matrix2d s =
            (Eigen::Matrix2d() << 1 - step * delta(0), step * delta(1), -step * delta(1), 1 - step * delta(0)).finished();
        next.m = state.m * s;
        next.t = state.t - state.m * Eigen::Vector2d(step * delta(2), step * delta(3));
        Eigen::VectorXf next_difference;
        const double next_error = Difference(crop, level, l, next, &next_difference);
        if (next_error < error) {
          const double move = MaxMove(ShapeOf(level, l, next), ShapeOf(level, l, state));
          state = next;
          error = next_error;
          difference = std::move(next_difference);
          improved = move >= options_.tolerance;
          break;
        }
      }
      if (!improved) break;
    }
    *shape = ShapeOf(level, l, state);
    return iteration;
  }

  const AamModel& model_;
  AamFitOptions options_;
};

}  // namespace

bool AamFitOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "aam: " + what;
    return false;
  };
  if (max_iterations < 1 || max_iterations > 1000) return fail("max_iterations must be in [1, 1000]");
  if (!(tolerance > 0 && std::isfinite(tolerance))) return fail("tolerance must be > 0");
  if (!(shape_prior >= 0 && std::isfinite(shape_prior))) return fail("shape_prior must be >= 0");
  return true;
}

std::unique_ptr<AamFitter> CreateAamFitter(const std::string& name, const AamModel& model, const AamFitOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (name == "project-out" || name == "alternating") return std::make_unique<ProjectOutFitter>(model, options, name == "alternating");
  if (name == "regression") {
    if (!model.has_regression())
      throw Error(ErrorKind::kModel, "this AAM model was trained without regression matrices; use --aam-fitter project-out");
    return std::make_unique<RegressionFitter>(model, options);
  }
  throw Error(ErrorKind::kUsage, "unknown AAM fitter '" + name + "'; known: project-out, alternating, regression");
}

}  // namespace hemiface
