#include "framework/stats/agreement.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>

#include "framework/stats/descriptive.h"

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

}  // namespace hemiface
