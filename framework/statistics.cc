#include "framework/statistics.h"

#include <algorithm>
#include <cassert>
#include <cmath>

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

StatisticsSink::StatisticsSink(std::vector<std::vector<std::string>> measure_columns)
    : columns_(std::move(measure_columns)), frames_(columns_.size()), invalid_(columns_.size(), 0) {
  for (const auto& c : columns_) values_.emplace_back(c.size());
}

void StatisticsSink::Consume(const Frame& frame, const TrackResult&, const std::vector<MeasureResult>& measures) {
  assert(measures.size() == columns_.size());
  for (size_t k = 0; k < measures.size(); ++k) {
    const MeasureResult& m = measures[k];
    if (!m.valid || m.values.size() != columns_[k].size()) {
      ++invalid_[k];
      continue;
    }
    frames_[k].push_back(frame.index);
    for (size_t c = 0; c < m.values.size(); ++c) values_[k][c].push_back(m.values[c]);
  }
}

nlohmann::json StatisticsSink::ToJson() const {
  nlohmann::json j = nlohmann::json::object();
  for (size_t k = 0; k < columns_.size(); ++k) {
    for (size_t c = 0; c < columns_[k].size(); ++c) {
      // A column can hold NaN for a valid frame (e.g. a region with no visible pair);
      // statistics use the finite values only.
      std::vector<double> finite;
      std::vector<int64_t> frames;
      for (size_t i = 0; i < values_[k][c].size(); ++i) {
        if (std::isfinite(values_[k][c][i])) {
          finite.push_back(values_[k][c][i]);
          frames.push_back(frames_[k][i]);
        }
      }
      nlohmann::json column = hemiface::ToJson(ComputeStatistics(finite, frames));
      column["frames_without_value"] = invalid_[k] + static_cast<int64_t>(values_[k][c].size() - finite.size());
      j[columns_[k][c]] = column;
    }
  }
  return j;
}

}  // namespace hemiface
