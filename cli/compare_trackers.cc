#include "cli/compare_trackers.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "framework/stats/agreement.h"
#include "framework/stats/descriptive.h"

namespace hemiface::cli {

nlohmann::json CompareTrackers(const FramesTable& a, const FramesTable& b, const LandmarkScheme& scheme) {
  assert(a.num_points == scheme.num_points && b.num_points == scheme.num_points);
  std::map<int64_t, size_t> row_of_b;
  for (size_t r = 0; r < b.frame.size(); ++r) row_of_b[b.frame[r]] = r;
  int64_t both = 0, only_a = 0, only_b = 0, neither = 0;
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t r = 0; r < a.frame.size(); ++r) {
    const auto it = row_of_b.find(a.frame[r]);
    const bool sa = a.success[r], sb = it != row_of_b.end() && b.success[it->second];
    if (sa && sb) {
      ++both;
      pairs.emplace_back(r, it->second);
    } else if (sa) {
      ++only_a;
    } else if (sb) {
      ++only_b;
    } else {
      ++neither;
    }
  }
  const std::vector<std::string> regions = scheme.RegionNames();
  std::vector<double> nme;
  std::vector<double> region_sum(regions.size(), 0);
  for (const auto& [ra, rb] : pairs) {
    const Points& pa = a.landmarks[ra];
    const Points& pb = b.landmarks[rb];
    const double scale = 0.5 * ((pa.row(scheme.normalisation_a) - pa.row(scheme.normalisation_b)).norm() +
                                (pb.row(scheme.normalisation_a) - pb.row(scheme.normalisation_b)).norm());
    const Eigen::VectorXd distance = (pa - pb).rowwise().norm();
    nme.push_back(distance.mean() / scale);
    for (size_t g = 0; g < regions.size(); ++g) {
      double sum = 0;
      const std::vector<int>& points = scheme.regions.at(regions[g]);
      for (int p : points) sum += distance(p);
      region_sum[g] += sum / static_cast<double>(points.size()) / scale;
    }
  }
  nlohmann::json landmarks = {{"frames", nme.size()}};
  landmarks["mean_nme"] = nme.empty() ? nlohmann::json(nullptr) : nlohmann::json(std::accumulate(nme.begin(), nme.end(), 0.0) /
                                                                                  static_cast<double>(nme.size()));
  std::vector<double> sorted = nme;
  std::sort(sorted.begin(), sorted.end());
  landmarks["median_nme"] = sorted.empty() ? nlohmann::json(nullptr) : nlohmann::json(Percentile(sorted, 0.5));
  landmarks["regions"] = nlohmann::json::object();
  for (size_t g = 0; g < regions.size(); ++g)
    landmarks["regions"][regions[g]] =
        nme.empty() ? nlohmann::json(nullptr) : nlohmann::json(region_sum[g] / static_cast<double>(nme.size()));
  landmarks["normalisation"] = "mean of the two trackers' distances between points " + std::to_string(scheme.normalisation_a) +
                               " and " + std::to_string(scheme.normalisation_b);

  nlohmann::json measures = nlohmann::json::object();
  for (size_t ca = 0; ca < a.value_columns.size(); ++ca) {
    // A status flag (1 when the pose was fitted), not a value to agree on.
    if (a.value_columns[ca] == "pose_success") continue;
    const auto found = std::find(b.value_columns.begin(), b.value_columns.end(), a.value_columns[ca]);
    if (found == b.value_columns.end()) continue;
    const size_t cb = static_cast<size_t>(found - b.value_columns.begin());
    std::vector<double> va, vb;
    for (const auto& [ra, rb] : pairs) {
      const double x = a.values[ca][ra], y = b.values[cb][rb];
      if (std::isfinite(x) && std::isfinite(y)) {
        va.push_back(x);
        vb.push_back(y);
      }
    }
    measures[a.value_columns[ca]] = ToJson(ComputeAgreement(va, vb));
  }
  return {{"frames", {{"both", both}, {"only_a", only_a}, {"only_b", only_b}, {"neither", neither}}},
          {"landmarks", landmarks},
          {"measures", measures}};
}

}  // namespace hemiface::cli
