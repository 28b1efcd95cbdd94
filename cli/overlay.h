#pragma once
// Drawing landmarks coloured by side (report thumbnails, the overlay video), and the sink
// that writes the overlay video of `measure --overlay FILE`.

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "framework/geometry/landmark_scheme.h"
#include "framework/io/opencv_io.h"
#include "framework/pipeline/pipeline.h"

namespace hemiface::cli {

// Draws `points` on `image`: the subject's left side blue, right side orange, midline green,
// others grey; dots sized to the face.
void DrawLandmarks(cv::Mat* image, const Points& points, const LandmarkScheme& scheme);

// Where the column `name` is among the measures' columns (`measure_columns[k]`: the k-th
// measure's): *measure and *column, or both -1 if no measure has it (the last one wins).
void FindMeasureColumn(const std::vector<std::vector<std::string>>& measure_columns, const std::string& name, int* measure,
                       int* column);

// The input video with each frame's landmarks and its shape asymmetry (procrustes_asym, if
// measured) drawn, or "no face: <reason>" on frames without one. MPEG-4 part 2 (mp4v) at the
// input's frame rate and size.
class OverlayWriter final : public FrameSink {
 public:
  // `measure_columns[k]`: the column names of the k-th measure. Throws Error(kOutput) if the
  // file cannot be opened (at the first frame, when the size is known).
  OverlayWriter(const std::string& path, double fps, const LandmarkScheme& scheme,
                const std::vector<std::vector<std::string>>& measure_columns);
  void Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) override;
  // Finishes the file; throws Error(kOutput) if nothing could be written.
  void Close();
  int64_t frames_written() const { return frames_; }

 private:
  std::string path_;
  double fps_;
  LandmarkScheme scheme_;
  int measure_ = -1, column_ = -1;  // where procrustes_asym is
  std::unique_ptr<VideoFileWriter> writer_;
  int64_t frames_ = 0;
};

}  // namespace hemiface::cli
