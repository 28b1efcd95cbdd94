#pragma once
// frames.csv: one row per frame, written as the frames arrive (a killed run leaves a valid
// prefix). Columns: frame, timestamp, success, confidence, x_0..x_{N-1}, y_0..y_{N-1}
// (named as OpenFace names them), then one column per measure value. `frame` is the 0-based
// frame index; timestamp in seconds. Fields without a value (landmarks and measures of a
// frame with success = 0) are empty, never filled with zeros.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "framework/pipeline.h"

namespace hemiface {

std::vector<std::string> FramesCsvHeader(int num_points, const std::vector<std::string>& measure_columns);

class FramesCsvWriter final : public FrameSink {
 public:
  // Throws Error(kOutput) when the file cannot be created.
  // measure_columns[k] are the ColumnNames() of the k-th measure given to the pipeline.
  // `append`: add rows to an existing file that already has this header (a resumed run).
  FramesCsvWriter(const std::string& path, int num_points, std::vector<std::vector<std::string>> measure_columns,
                  bool append = false);
  ~FramesCsvWriter() override;

  void Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) override;

  // Flushes and closes; throws Error(kOutput) on a write error (e.g. disk full).
  void Close();

  // The file's size with the rows consumed so far (each row is flushed as it is written).
  int64_t bytes() const { return bytes_; }

 private:
  void Check();

  std::string path_;
  std::FILE* file_ = nullptr;
  int num_points_;
  std::vector<std::vector<std::string>> measure_columns_;
  std::string row_;
  int64_t bytes_ = 0;
};

// A frames.csv read back.
struct FramesTable {
  int num_points = 0;
  std::vector<int64_t> frame;
  std::vector<bool> success;
  std::vector<Points> landmarks;               // empty Points where success = 0
  std::vector<std::string> value_columns;      // the measure columns, in file order
  std::vector<std::vector<double>> values;     // [column][row]; NaN where the field is empty
};

// Reads a frames.csv written by FramesCsvWriter. Throws Error(kInput) if unreadable,
// Error(kData) naming the line for a missing column, a row of the wrong length, a field
// that is not a number, or a successful frame without all its landmarks.
FramesTable ReadFramesCsv(const std::string& path);

}  // namespace hemiface
