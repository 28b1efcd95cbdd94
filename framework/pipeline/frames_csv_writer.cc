#include "framework/pipeline/frames_csv_writer.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

#include "framework/util/errors.h"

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

}  // namespace hemiface
