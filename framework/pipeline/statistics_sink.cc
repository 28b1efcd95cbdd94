#include "framework/pipeline/statistics_sink.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace hemiface {

StatisticsSink::StatisticsSink(std::vector<std::vector<std::string>> measure_columns)
    : columns_(std::move(measure_columns)), frames_(columns_.size()), invalid_(columns_.size(), 0) {
  for (const auto& c : columns_) values_.emplace_back(c.size());
}

void StatisticsSink::Consume(const Frame& frame, const TrackResult&, const std::vector<MeasureResult>& measures) {
  assert(measures.size() == columns_.size());
  ++frames_total_;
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

namespace hemiface {

bool StatisticsSink::Series(const std::string& column, const std::vector<double>** values,
                            const std::vector<int64_t>** frames) const {
  for (size_t k = 0; k < columns_.size(); ++k) {
    for (size_t c = 0; c < columns_[k].size(); ++c) {
      if (columns_[k][c] != column) continue;
      *values = &values_[k][c];
      *frames = &frames_[k];
      return true;
    }
  }
  return false;
}

nlohmann::json StatisticsSink::Relation(const std::string& kind, const std::string& column_a,
                                        const std::string& column_b) const {
  const std::vector<double>*values_a, *values_b;
  const std::vector<int64_t>*frames_a, *frames_b;
  if (!Series(column_a, &values_a, &frames_a) || !Series(column_b, &values_b, &frames_b)) return nlohmann::json::object();
  // Both series are in frame order: pair them up by frame.
  std::vector<double> a, b;
  size_t i = 0, j = 0;
  while (i < frames_a->size() && j < frames_b->size()) {
    if ((*frames_a)[i] < (*frames_b)[j]) {
      ++i;
    } else if ((*frames_b)[j] < (*frames_a)[i]) {
      ++j;
    } else {
      if (std::isfinite((*values_a)[i]) && std::isfinite((*values_b)[j])) {
        a.push_back((*values_a)[i]);
        b.push_back((*values_b)[j]);
      }
      ++i;
      ++j;
    }
  }
  double value = std::numeric_limits<double>::quiet_NaN();
  if (kind == "pearson") {
    value = PearsonCorrelation(a, b);
  } else if (kind == "share_greater" && !a.empty()) {
    size_t greater = 0;
    for (size_t k = 0; k < a.size(); ++k) greater += a[k] > b[k] ? 1 : 0;
    value = static_cast<double>(greater) / static_cast<double>(a.size());
  }
  nlohmann::json relation = {{"kind", kind}, {"columns", {column_a, column_b}}, {"frames", a.size()},
                             {"frames_excluded", frames_total_ - static_cast<int64_t>(a.size())}};
  relation["value"] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
  return relation;
}

}  // namespace hemiface
