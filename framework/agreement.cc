#include "framework/agreement.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "framework/statistics.h"

namespace hemiface {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// 1-based ranks, ties averaged.
std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> ranks(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (size_t k = i; k <= j; ++k) ranks[order[k]] = rank;
    i = j + 1;
  }
  return ranks;
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

double SpearmanCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  assert(a.size() == b.size());
  if (a.size() < 2) return kNaN;
  return PearsonCorrelation(Ranks(a), Ranks(b));
}

IntraclassCorrelation ComputeIcc(const Eigen::MatrixXd& ratings) {
  const double n = static_cast<double>(ratings.rows()), k = static_cast<double>(ratings.cols());
  if (n < 2 || k < 2) return {kNaN, kNaN};
  const double grand = ratings.mean();
  const double ss_total = (ratings.array() - grand).square().sum();
  const double ss_targets = k * (ratings.rowwise().mean().array() - grand).square().sum();
  const double ss_raters = n * (ratings.colwise().mean().array() - grand).square().sum();
  const double bms = ss_targets / (n - 1);
  const double jms = ss_raters / (k - 1);
  const double ems = (ss_total - ss_targets - ss_raters) / ((n - 1) * (k - 1));
  const double d21 = bms + (k - 1) * ems + k * (jms - ems) / n;
  const double d31 = bms + (k - 1) * ems;
  return {d21 != 0 ? (bms - ems) / d21 : kNaN, d31 != 0 ? (bms - ems) / d31 : kNaN};
}

BlandAltman ComputeBlandAltman(const std::vector<double>& a, const std::vector<double>& b) {
  assert(a.size() == b.size());
  if (a.size() < 2) return {kNaN, kNaN, kNaN, kNaN};
  double mean = 0;
  for (size_t i = 0; i < a.size(); ++i) mean += a[i] - b[i];
  mean /= static_cast<double>(a.size());
  double ss = 0;
  for (size_t i = 0; i < a.size(); ++i) ss += std::pow(a[i] - b[i] - mean, 2);
  const double sd = std::sqrt(ss / static_cast<double>(a.size() - 1));
  return {mean, sd, mean - 1.96 * sd, mean + 1.96 * sd};
}

Agreement ComputeAgreement(const std::vector<double>& a, const std::vector<double>& b) {
  assert(a.size() == b.size());
  Agreement result;
  result.pairs = static_cast<int64_t>(a.size());
  result.pearson = PearsonCorrelation(a, b);
  result.spearman = SpearmanCorrelation(a, b);
  Eigen::MatrixXd ratings(static_cast<Eigen::Index>(a.size()), 2);
  for (size_t i = 0; i < a.size(); ++i) ratings.row(static_cast<Eigen::Index>(i)) << a[i], b[i];
  result.icc = ComputeIcc(ratings);
  result.bland_altman = ComputeBlandAltman(a, b);
  return result;
}

nlohmann::json ToJson(const Agreement& agreement) {
  return {{"pairs", agreement.pairs},
          {"pearson", Number(agreement.pearson)},
          {"spearman", Number(agreement.spearman)},
          {"icc_2_1", Number(agreement.icc.icc21)},
          {"icc_3_1", Number(agreement.icc.icc31)},
          {"bland_altman",
           {{"bias", Number(agreement.bland_altman.bias)},
            {"sd", Number(agreement.bland_altman.sd)},
            {"lower", Number(agreement.bland_altman.lower)},
            {"upper", Number(agreement.bland_altman.upper)}}}};
}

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

}  // namespace hemiface
