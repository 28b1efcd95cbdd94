#pragma once
// frames.csv: one row per frame (written by framework/pipeline/frames_csv_writer.h). Columns: frame,
// timestamp, success, confidence, x_0..x_{N-1}, y_0..y_{N-1} (named as OpenFace names them), then one column per measure value. `frame` is the 0-based
// frame index; timestamp in seconds. Fields without a value (landmarks and measures of a
// frame with success = 0) are empty, never filled with zeros.

#include <cstdint>
#include <string>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface {

std::vector<std::string> FramesCsvHeader(int num_points, const std::vector<std::string>& measure_columns);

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
