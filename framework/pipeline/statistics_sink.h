#pragma once
// The pipeline's sink that collects each measure's values over the valid frames, for their
// descriptive statistics (framework/stats/descriptive.h) in summary.json. It keeps one double and
// one frame index per valid frame and value column (16 bytes; a 20-minute 30 fps video with
// 10 columns needs ~6 MB): exact medians and percentiles are worth that.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "framework/pipeline/pipeline.h"
#include "framework/stats/descriptive.h"

namespace hemiface {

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
