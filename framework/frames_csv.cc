#include "framework/frames_csv.h"

#include <cerrno>
#include <cmath>
#include <cstring>

#include "framework/errors.h"

namespace hemiface {
namespace {

void AppendNumber(std::string* row, const char* format, double value) {
  char buffer[64];
  const int n = std::snprintf(buffer, sizeof(buffer), format, value);
  row->append(buffer, static_cast<size_t>(n));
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
                                 std::vector<std::vector<std::string>> measure_columns)
    : path_(path), num_points_(num_points), measure_columns_(std::move(measure_columns)) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw Error(ErrorKind::kOutput, "cannot create '" + path + "': " + std::strerror(errno));
  std::string header;
  std::vector<std::string> flat;
  for (const auto& columns : measure_columns_) flat.insert(flat.end(), columns.begin(), columns.end());
  for (const std::string& name : FramesCsvHeader(num_points_, flat)) header += (header.empty() ? "" : ",") + name;
  header += '\n';
  std::fputs(header.c_str(), file_);
  Check();
}

FramesCsvWriter::~FramesCsvWriter() {
  if (file_) std::fclose(file_);
}

void FramesCsvWriter::Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) {
  row_.clear();
  row_ += std::to_string(frame.index);
  row_ += ',';
  AppendNumber(&row_, "%.6f", frame.timestamp_s);
  row_ += track.success ? ",1," : ",0,";
  AppendNumber(&row_, "%.4f", track.success ? track.confidence : 0.0);
  const bool has_points = track.success && track.landmarks.size() == num_points_;
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < num_points_; ++i) {
      row_ += ',';
      if (has_points) AppendNumber(&row_, "%.4f", track.landmarks.points(i, c));
    }
  }
  for (size_t k = 0; k < measures.size(); ++k) {
    const MeasureResult& m = measures[k];
    for (size_t v = 0; v < measure_columns_[k].size(); ++v) {
      row_ += ',';
      if (m.valid && v < m.values.size() && std::isfinite(m.values[v])) AppendNumber(&row_, "%.9g", m.values[v]);
    }
  }
  row_ += '\n';
  std::fputs(row_.c_str(), file_);
  std::fflush(file_);
  Check();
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
