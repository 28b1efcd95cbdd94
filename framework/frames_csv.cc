#include "framework/frames_csv.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "framework/csv.h"
#include "framework/errors.h"

namespace hemiface {
namespace {

// printf's "%.<decimals>f" in the C locale, to the character (std::to_chars is specified so),
// without parsing a format: frames.csv's 136 landmark coordinates a frame are most of its text.
// requires: 0 <= decimals <= 17.
void AppendFixed(std::string* row, double value, int decimals) {
  char buffer[352];  // the longest double in fixed notation with 17 decimals, and its sign
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  row->append(buffer, result.ptr);
}

// The shortest text that reads back as the same double: a measure's value in frames.csv is
// the one the pipeline computed (the Python module's table and the CLI's file agree to the
// last bit, not to 9 significant digits, which for a value of 10 px is 1e-7).
void AppendExact(std::string* row, double value) {
  char buffer[32];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  row->append(buffer, result.ptr);
}

}  // namespace

std::vector<std::string> FramesCsvHeader(int num_points, const std::vector<std::string>& measure_columns) {
  std::vector<std::string> header = {"frame", "timestamp", "success", "confidence"};
  for (int i = 0; i < num_points; ++i) header.push_back("x_" + std::to_string(i));
  for (int i = 0; i < num_points; ++i) header.push_back("y_" + std::to_string(i));
  header.insert(header.end(), measure_columns.begin(), measure_columns.end());
  return header;
}

FramesCsvWriter::FramesCsvWriter(const std::string& path, int num_points,
                                 std::vector<std::vector<std::string>> measure_columns, bool append)
    : path_(path), num_points_(num_points), measure_columns_(std::move(measure_columns)) {
  file_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (!file_)
    throw Error(ErrorKind::kOutput,
                std::string(append ? "cannot open '" : "cannot create '") + path + "': " + std::strerror(errno));
  if (append) {
    if (std::fseek(file_, 0, SEEK_END) != 0 || (bytes_ = std::ftell(file_)) < 0)
      throw Error(ErrorKind::kOutput, "cannot append to '" + path + "': " + std::strerror(errno));
    return;
  }
  std::string header;
  std::vector<std::string> flat;
  for (const auto& columns : measure_columns_) flat.insert(flat.end(), columns.begin(), columns.end());
  for (const std::string& name : FramesCsvHeader(num_points_, flat)) header += (header.empty() ? "" : ",") + name;
  header += '\n';
  std::fputs(header.c_str(), file_);
  bytes_ = static_cast<int64_t>(header.size());
  Check();
}

FramesCsvWriter::~FramesCsvWriter() {
  if (file_) std::fclose(file_);
}

void FramesCsvWriter::Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) {
  row_.clear();
  row_ += std::to_string(frame.index);
  row_ += ',';
  AppendFixed(&row_, frame.timestamp_s, 6);
  row_ += track.success ? ",1," : ",0,";
  AppendFixed(&row_, track.success ? track.confidence : 0.0, 4);
  const bool has_points = track.success && track.landmarks.size() == num_points_;
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < num_points_; ++i) {
      row_ += ',';
      if (has_points) AppendFixed(&row_, track.landmarks.points(i, c), 4);
    }
  }
  for (size_t k = 0; k < measures.size(); ++k) {
    const MeasureResult& m = measures[k];
    for (size_t v = 0; v < measure_columns_[k].size(); ++v) {
      row_ += ',';
      if (m.valid && v < m.values.size() && std::isfinite(m.values[v])) AppendExact(&row_, m.values[v]);
    }
  }
  row_ += '\n';
  std::fputs(row_.c_str(), file_);
  std::fflush(file_);
  Check();
  bytes_ += static_cast<int64_t>(row_.size());
}

void FramesCsvWriter::Close() {
  if (!file_) return;
  const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) throw Error(ErrorKind::kOutput, "write error on '" + path_ + "'");
}

void FramesCsvWriter::Check() {
  if (std::ferror(file_)) throw Error(ErrorKind::kOutput, "write error on '" + path_ + "': " + std::strerror(errno));
}

FramesTable ReadFramesCsv(const std::string& path) {
  CsvReader reader(path);
  auto fail = [&](const std::string& what) {
    return Error(ErrorKind::kData, "frames.csv '" + path + "' line " + std::to_string(reader.line_number()) + ": " + what);
  };
  const int frame_column = reader.Column("frame"), success_column = reader.Column("success");
  if (frame_column < 0 || success_column < 0) throw fail("no 'frame' or 'success' column; not a hemiface frames.csv");
  FramesTable table;
  while (reader.Column("x_" + std::to_string(table.num_points)) >= 0) ++table.num_points;
  std::vector<int> x(static_cast<size_t>(table.num_points)), y(x.size());
  int last = success_column;
  for (int i = 0; i < table.num_points; ++i) {
    x[static_cast<size_t>(i)] = reader.Column("x_" + std::to_string(i));
    y[static_cast<size_t>(i)] = reader.Column("y_" + std::to_string(i));
    if (y[static_cast<size_t>(i)] < 0) throw fail("column y_" + std::to_string(i) + " is missing");
    last = std::max({last, x[static_cast<size_t>(i)], y[static_cast<size_t>(i)]});
  }
  const std::vector<std::string>& header = reader.header();
  for (size_t c = static_cast<size_t>(last) + 1; c < header.size(); ++c) table.value_columns.push_back(header[c]);
  table.values.resize(table.value_columns.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> f;
  while (reader.Next(&f)) {
    if (f.size() != header.size())
      throw fail("has " + std::to_string(f.size()) + " fields; the header has " + std::to_string(header.size()));
    double number = 0;
    if (!ParseFiniteDouble(f[static_cast<size_t>(frame_column)], &number)) throw fail("frame is not a number");
    table.frame.push_back(static_cast<int64_t>(number));
    const bool success = f[static_cast<size_t>(success_column)] == "1";
    table.success.push_back(success);
    Points points;
    if (success) {
      points.resize(table.num_points, 2);
      for (int i = 0; i < table.num_points; ++i)
        if (!ParseFiniteDouble(f[static_cast<size_t>(x[static_cast<size_t>(i)])], &points(i, 0)) ||
            !ParseFiniteDouble(f[static_cast<size_t>(y[static_cast<size_t>(i)])], &points(i, 1)))
          throw fail("a successful frame without landmark " + std::to_string(i));
    }
    table.landmarks.push_back(std::move(points));
    for (size_t c = 0; c < table.value_columns.size(); ++c) {
      const std::string& field = f[static_cast<size_t>(last) + 1 + c];
      if (field.empty()) {
        table.values[c].push_back(nan);
      } else if (ParseFiniteDouble(field, &number)) {
        table.values[c].push_back(number);
      } else {
        throw fail("'" + field + "' in column " + table.value_columns[c] + " is not a number");
      }
    }
  }
  return table;
}

}  // namespace hemiface
