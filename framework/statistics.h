#pragma once
// Descriptive statistics of a measure's values over the valid frames, and the sink that
// collects them. The sink keeps one double and one frame index per valid frame and value
// column (16 bytes; a 20-minute 30 fps video with 10 columns needs ~6 MB): exact medians
// and percentiles are worth that.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "framework/pipeline.h"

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

class StatisticsSink final : public FrameSink {
 public:
  // measure_columns[k] are the column names of the k-th measure.
  explicit StatisticsSink(std::vector<std::vector<std::string>> measure_columns);

  void Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) override;

  // {"column": {count, mean, sd, min, median, p95, max, frame_of_max}, ...} and per measure
  // the number of frames that gave no value.
  nlohmann::json ToJson() const;

  // A statistic between two columns over the frames where both have a finite value:
  // kind "pearson" or "share_greater" (share of frames where a > b). Returns {"value",
  // "frames", "frames_excluded"}; an empty object when a column does not exist.
  nlohmann::json Relation(const std::string& kind, const std::string& column_a, const std::string& column_b) const;

 private:
  std::vector<std::vector<std::string>> columns_;
  // Values of a column by name with their frames, or false if there is no such column.
  bool Series(const std::string& column, const std::vector<double>** values, const std::vector<int64_t>** frames) const;

  std::vector<std::vector<std::vector<double>>> values_;  // [measure][column][frame]
  std::vector<std::vector<int64_t>> frames_;              // [measure][frame]
  std::vector<int64_t> invalid_;                          // [measure]
  int64_t frames_total_ = 0;
};

}  // namespace hemiface
