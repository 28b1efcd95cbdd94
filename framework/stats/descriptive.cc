#include "framework/stats/descriptive.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

namespace hemiface {

double Percentile(const std::vector<double>& sorted, double q) {
  assert(!sorted.empty());
  const double position = q * static_cast<double>(sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

SeriesStatistics ComputeStatistics(const std::vector<double>& values, const std::vector<int64_t>& frames) {
  assert(values.size() == frames.size());
  SeriesStatistics s;
  s.count = static_cast<int64_t>(values.size());
  if (values.empty()) return s;
  double sum = 0;
  size_t argmax = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    sum += values[i];
    if (values[i] > values[argmax]) argmax = i;
  }
  s.mean = sum / static_cast<double>(values.size());
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.sd = values.size() > 1 ? std::sqrt(ss / static_cast<double>(values.size() - 1)) : 0.0;
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.median = Percentile(sorted, 0.5);
  s.p95 = Percentile(sorted, 0.95);
  s.frame_of_max = frames[argmax];
  return s;
}

nlohmann::json ToJson(const SeriesStatistics& s) {
  nlohmann::json j = {{"count", s.count}};
  if (s.count == 0) return j;
  j["mean"] = s.mean;
  j["sd"] = s.sd;
  j["min"] = s.min;
  j["median"] = s.median;
  j["p95"] = s.p95;
  j["max"] = s.max;
  j["frame_of_max"] = s.frame_of_max;
  return j;
}

namespace {

// Sums of centred squares and products of paired values: {s_aa, s_bb, s_ab}.
std::array<double, 3> CentredSums(const std::vector<double>& a, const std::vector<double>& b) {
  assert(a.size() == b.size());
  const double n = static_cast<double>(a.size());
  double mean_a = 0, mean_b = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    mean_a += a[i] / n;
    mean_b += b[i] / n;
  }
  std::array<double, 3> sums = {0, 0, 0};
  for (size_t i = 0; i < a.size(); ++i) {
    sums[0] += (a[i] - mean_a) * (a[i] - mean_a);
    sums[1] += (b[i] - mean_b) * (b[i] - mean_b);
    sums[2] += (a[i] - mean_a) * (b[i] - mean_b);
  }
  return sums;
}

}  // namespace

double PearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  const std::array<double, 3> s = CentredSums(a, b);
  return s[0] > 0 && s[1] > 0 ? s[2] / std::sqrt(s[0] * s[1]) : std::numeric_limits<double>::quiet_NaN();
}

double LeastSquaresSlope(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  const std::array<double, 3> s = CentredSums(a, b);
  return s[0] > 0 ? s[2] / s[0] : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace hemiface
