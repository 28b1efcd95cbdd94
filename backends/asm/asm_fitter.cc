#include "backends/asm/asm_fitter.h"

#include <cassert>
#include <cmath>
#include <limits>

namespace hemiface {
namespace {

double MaxMove(const Points& a, const Points& b) { return std::sqrt((a - b).rowwise().squaredNorm().maxCoeff()); }

}  // namespace

bool AsmFitOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "asm: " + what;
    return false;
  };
  if (search_half_length < 1 || search_half_length > 20)
    return fail("search_half_length must be in [1, 20], got " + std::to_string(search_half_length));
  if (max_iterations < 1 || max_iterations > 1000) return fail("max_iterations must be in [1, 1000]");
  if (!(tolerance > 0 && std::isfinite(tolerance))) return fail("tolerance must be > 0");
  if (!(offset_temperature >= 0 && std::isfinite(offset_temperature))) return fail("offset_temperature must be >= 0");
  return true;
}

AsmFitResult FitAsm(const AsmModel& model, const cv::Mat& image, const Points& estimate, const AsmFitOptions& options) {
  assert(!image.empty());
  if (const RegressionSearch* regression = model.regression()) {
    // The learnt search; the profiles only score where it ends.
    const RegressionSearch::Result fit = regression->Fit(image, estimate);
    AsmFitResult result;
    result.shape = fit.shape;
    result.iterations = regression->num_stages();
    result.last_update = fit.last_update;
    result.distance = model.ImageDistance(image, fit.shape);
    return result;
  }
  const FaceCrop crop = model.Crop(image, estimate);
  const int levels = static_cast<int>(model.levels().size());
  const int k = model.profile_half_length(), m = options.search_half_length;
  const int span = 2 * (k + m) + 1;
  const ShapeModel& shapes = model.shape_model();
  Points shape = crop.ToCrop(estimate) * std::pow(0.5, levels - 1);
  AsmFitResult result;
  float profile[129];
  for (int l = levels - 1; l >= 0; --l) {
    const cv::Mat& level_image = crop.levels[static_cast<size_t>(l)];
    for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
      ++result.iterations;
      const Eigen::Matrix<double, Eigen::Dynamic, 2> normals = model.Normals(shape);
      Points target = shape;
      for (Eigen::Index i = 0; i < shape.rows(); ++i) {
        AsmModel::SampleProfile(level_image, shape.row(i), normals.row(i), span, profile);
        double distances[2 * 20 + 1];
        double best = std::numeric_limits<double>::infinity();
        int best_offset = 0;
        for (int offset = -m; offset <= m; ++offset) {
          const double distance = model.Distance(l, static_cast<int>(i), profile + (offset + m));
          distances[offset + m] = distance;
          // Ties go to the smaller move.
          if (distance < best || (distance == best && std::abs(offset) < std::abs(best_offset))) {
            best = distance;
            best_offset = offset;
          }
        }
        double move = best_offset;
        if (options.offset_temperature > 0) {
          double weights = 0, weighted = 0;
          for (int offset = -m; offset <= m; ++offset) {
            const double w = std::exp(-(distances[offset + m] - best) / options.offset_temperature);
            weights += w;
            weighted += w * offset;
          }
          move = weighted / weights;
        }
        target.row(i) += move * normals.row(i);
      }
      const Points next = shapes.Constrain(target);
      const double moved = MaxMove(next, shape);
      shape = next;
      if (moved < options.tolerance) break;
    }
    if (l > 0) shape *= 2.0;
  }
  result.distance = model.MeanDistance(crop.levels[0], 0, shape);
  result.shape = crop.ToImage(shape);
  return result;
}

}  // namespace hemiface
