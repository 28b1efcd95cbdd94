#include "measures/procrustes_asymmetry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One aligned row: the reflected `right` point is aligned onto `left` (equal for midline).
struct Row {
  int left;
  int right;
  double weight;
  std::vector<size_t> regions;  // indices into ProcrustesAsymmetryImpl::region_names_
};

class ProcrustesAsymmetryImpl final : public Measure {
 public:
  ProcrustesAsymmetryImpl(const ProcrustesAsymmetryOptions& options, const LandmarkScheme& scheme)
      : options_(options), scheme_(scheme) {
    std::set<int> selected;
    if (!options.points.empty()) {
      selected.insert(options.points.begin(), options.points.end());
    } else if (!options.regions.empty()) {
      for (const std::string& r : options.regions) selected.insert(scheme.regions.at(r).begin(), scheme.regions.at(r).end());
    } else {
      for (int i = 0; i < scheme.num_points; ++i) selected.insert(i);
    }
    std::vector<double> point_weight(static_cast<size_t>(scheme.num_points), 1.0);
    for (const auto& [region, weight] : options.region_weights)
      for (int i : scheme.regions.at(region)) point_weight[static_cast<size_t>(i)] = weight;

    std::vector<std::pair<int, int>> candidates;
    for (const MirrorPair& p : scheme.pairs) candidates.emplace_back(p.left, p.right);
    if (options.include_midline)
      for (int m : scheme.midline) candidates.emplace_back(m, m);
    for (const auto& [left, right] : candidates) {
      if (!selected.count(left) || !selected.count(right)) continue;
      const double w = 0.5 * (point_weight[static_cast<size_t>(left)] + point_weight[static_cast<size_t>(right)]);
      if (w > 0) rows_.push_back({left, right, w, {}});
    }
    for (const std::string& region : scheme.RegionNames()) {
      const std::vector<int>& members = scheme.regions.at(region);
      bool used = false;
      for (Row& row : rows_) {
        if (std::find(members.begin(), members.end(), row.left) != members.end()) {
          row.regions.push_back(region_names_.size());
          used = true;
        }
      }
      if (used) region_names_.push_back(region);
    }
    if (rows_.size() < 2) throw Error(ErrorKind::kUsage, "procrustes: the chosen points give fewer than 2 mirror pairs");
  }

  std::vector<std::string> ColumnNames() const override {
    std::vector<std::string> names = {"procrustes_asym_px", "procrustes_asym"};
    for (const std::string& r : region_names_) names.push_back("procrustes_asym_" + r);
    if (options_.pose_corrected) names.push_back("procrustes_asym_image");
    return names;
  }

  MeasureResult Compute(const Frame&, const TrackResult& track) override {
    MeasureResult result;
    if (!track.success) {
      result.message = "no landmarks";
      return result;
    }
    const Landmarks& lm = track.landmarks;
    const Points* points = &lm.points;
    if (options_.pose_corrected) {
      if (!track.pose || !track.pose->success || track.pose->excluded) {
        result.message = track.pose ? track.pose->message : "no head pose";
        return result;
      }
      points = &track.pose->frontal;
    }
    if (!Evaluate(*points, lm.visible, &result.values)) {
      result.message = "fewer than 2 visible mirror pairs";
      return result;
    }
    if (options_.pose_corrected) {
      std::vector<double> image;
      Evaluate(lm.points, lm.visible, &image);
      result.values.push_back(image[1]);
    }
    result.valid = true;
    return result;
  }

  nlohmann::json Describe() const override {
    return {{"regions", options_.regions},
            {"points", options_.points},
            {"region_weights", options_.region_weights},
            {"include_midline", options_.include_midline},
            {"pose_corrected", options_.pose_corrected},
            {"rows_aligned", rows_.size()},
            {"normalisation_points", {scheme_.normalisation_a, scheme_.normalisation_b}},
            {"alignment", "reflect right side, translation + proper rotation (det +1), no scale"}};
  }

 private:
  // procrustes_asym_px, procrustes_asym and the regions' values of `points` into *values;
  // false when fewer than 2 mirror pairs are visible.
  bool Evaluate(const Points& points, const std::vector<bool>& visible_flags, std::vector<double>* values) {
    auto visible = [&](int i) { return visible_flags.empty() || visible_flags[static_cast<size_t>(i)]; };
    used_.clear();
    for (size_t r = 0; r < rows_.size(); ++r)
      if (visible(rows_[r].left) && visible(rows_[r].right)) used_.push_back(r);
    if (used_.size() < 2) return false;
    const Eigen::Index n = static_cast<Eigen::Index>(used_.size());
    Points reflected_right(n, 2), left(n, 2);
    Eigen::VectorXd weights(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const Row& row = rows_[used_[static_cast<size_t>(k)]];
      left.row(k) = points.row(row.left);
      reflected_right.row(k) = points.row(row.right);
      weights(k) = row.weight;
    }
    reflected_right = ReflectX(reflected_right);
    const ProcrustesResult fit = AlignProcrustes(reflected_right, left, weights, ProcrustesOptions());

    const int a = scheme_.normalisation_a, b = scheme_.normalisation_b;
    const double scale = visible(a) && visible(b) ? (points.row(a) - points.row(b)).norm() : kNaN;
    const double inv_scale = scale > 0 ? 1.0 / scale : kNaN;

    values->assign(2 + region_names_.size(), 0.0);
    (*values)[0] = fit.rms;
    (*values)[1] = fit.rms * inv_scale;
    std::vector<double> region_ss(region_names_.size(), 0.0), region_w(region_names_.size(), 0.0);
    for (Eigen::Index k = 0; k < n; ++k) {
      const Row& row = rows_[used_[static_cast<size_t>(k)]];
      for (size_t r : row.regions) {
        region_ss[r] += row.weight * fit.residuals(k) * fit.residuals(k);
        region_w[r] += row.weight;
      }
    }
    for (size_t r = 0; r < region_names_.size(); ++r)
      (*values)[2 + r] = region_w[r] > 0 ? std::sqrt(region_ss[r] / region_w[r]) * inv_scale : kNaN;
    return true;
  }

  ProcrustesAsymmetryOptions options_;
  LandmarkScheme scheme_;
  std::vector<Row> rows_;
  std::vector<std::string> region_names_;
  std::vector<size_t> used_;
};

}  // namespace

bool ProcrustesAsymmetryOptions::Check(const LandmarkScheme& scheme, std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "procrustes: " + what;
    return false;
  };
  if (!regions.empty() && !points.empty()) return fail("give regions or points, not both");
  auto known_regions = [&]() {
    std::string names;
    for (const std::string& r : scheme.RegionNames()) names += (names.empty() ? "" : ", ") + r;
    return names;
  };
  for (const std::string& r : regions)
    if (!scheme.regions.count(r)) return fail("unknown region '" + r + "'; known: " + known_regions());
  for (int i : points)
    if (i < 0 || i >= scheme.num_points)
      return fail("point " + std::to_string(i) + " out of range [0, " + std::to_string(scheme.num_points) + ")");
  for (const auto& [r, w] : region_weights) {
    if (!scheme.regions.count(r)) return fail("unknown region '" + r + "' in weights; known: " + known_regions());
    if (!(w >= 0 && std::isfinite(w))) return fail("weight of region '" + r + "' must be finite and >= 0");
  }
  return true;
}

std::unique_ptr<Measure> CreateProcrustesAsymmetry(const ProcrustesAsymmetryOptions& options,
                                                   const LandmarkScheme& scheme) {
  std::string error;
  if (!options.Check(scheme, &error)) throw Error(ErrorKind::kUsage, error);
  return std::make_unique<ProcrustesAsymmetryImpl>(options, scheme);
}

}  // namespace hemiface
