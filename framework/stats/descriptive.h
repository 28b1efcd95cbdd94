#pragma once
// Descriptive statistics of a series of values: count, mean, sd, percentiles, correlation
// (framework/pipeline/statistics_sink.h collects a run's measure values for them).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hemiface {

struct SeriesStatistics {
  int64_t count = 0;
  double mean = 0, sd = 0, min = 0, median = 0, p95 = 0, max = 0;
  int64_t frame_of_max = -1;
};

// Percentile by linear interpolation between order statistics (numpy's default).
// requires: sorted ascending, non-empty; q in [0, 1].
double Percentile(const std::vector<double>& sorted, double q);

SeriesStatistics ComputeStatistics(const std::vector<double>& values, const std::vector<int64_t>& frames);

nlohmann::json ToJson(const SeriesStatistics& stats);

// Pearson correlation of paired values; NaN when fewer than 2 pairs or a series is constant.
double PearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b);

// Least-squares slope of b on a (b ~ slope * a + intercept); NaN as for Pearson.
double LeastSquaresSlope(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace hemiface
