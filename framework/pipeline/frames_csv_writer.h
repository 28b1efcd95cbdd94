#pragma once
// The pipeline's sink that writes frames.csv (framework/io/frames_table.h: its columns), one row
// per frame as the frames arrive, so a killed run leaves a valid prefix.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "framework/io/frames_table.h"
#include "framework/pipeline/pipeline.h"

namespace hemiface {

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

}  // namespace hemiface
