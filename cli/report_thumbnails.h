#pragma once

// The report's thumbnails: the frames at the highest procrustes_asym peaks (at most
// kMaxThumbnails, at least one second apart), each the face cut out with its landmarks drawn.
// Their pixels come from the run itself when a ThumbnailKeeper watched it, so the input need
// not be decoded again; else from the input decoded again (cli/report.cc).

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "framework/geometry/landmark_scheme.h"
#include "framework/io/frames_table.h"
#include "framework/pipeline/pipeline.h"

namespace hemiface::cli {

constexpr int kMaxThumbnails = 4;

// The peaks' least distance in frames: one second of the input's `fps` (1 frame if unknown).
int64_t PeakGap(double fps);

// Rows of `table` with the highest procrustes_asym (tracked, finite), at least `min_gap`
// frames apart, highest first (ties: the earlier frame first); at most kMaxThumbnails.
std::vector<size_t> PeakRows(const FramesTable& table, int64_t min_gap);

// The part of a `width` x `height` image a thumbnail of the face with landmarks `points` shows.
cv::Rect ThumbnailBox(const Points& points, int width, int height);

// The width of a thumbnail, px.
constexpr int kThumbnailWidth = 240;

// The pixels of a thumbnail: `image` within `box`, scaled to kThumbnailWidth px wide.
cv::Mat ThumbnailPixels(const cv::Mat& image, const cv::Rect& box);

// The thumbnail: `pixels` (ThumbnailPixels of `box`) with the landmarks drawn (`points`, in
// the whole image's coordinates).
cv::Mat Thumbnail(const cv::Mat& pixels, const cv::Rect& box, const Points& points, const LandmarkScheme& scheme);

// A sink that keeps, while a run goes, the thumbnail pixels of every frame that could still
// turn out to be one of PeakRows's peaks, so that the report can cut its thumbnails without
// decoding the input again (about 170 KB a frame, whatever the video's size). A frame cannot be a peak once 2 * kMaxThumbnails frames that rank
// above it (higher procrustes_asym; ties: earlier) are pairwise at least the gap apart: each
// peak chosen before it rules out at most two of them, so kMaxThumbnails are chosen before
// it. Such frames are dropped (exact). If the kept pixels pass `max_bytes`, the lowest-ranked
// are dropped too, and their thumbnails, if needed, come from decoding again. A box narrower
// than a thumbnail is kept as it is and scaled by Find (the same pixels: most frames kept are
// never shown, and scaling each as it came was a tenth of a batch's work on small videos).
class ThumbnailKeeper final : public FrameSink {
 public:
  // `measure_columns[k]`: the column names of the k-th measure (procrustes_asym is looked
  // for); `gap`: PeakGap of the input's fps.
  ThumbnailKeeper(const std::vector<std::vector<std::string>>& measure_columns, int64_t gap, size_t max_bytes = 64u << 20);
  void Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) override;

  // Frame `index`'s ThumbnailPixels (*pixels) and ThumbnailBox (*box) for the landmarks
  // `points`; false if they were not kept, or were cut from another box (the run's own
  // landmarks, of which frames.csv keeps 4 decimals, gave another).
  bool Find(int64_t index, const Points& points, cv::Mat* pixels, cv::Rect* box) const;
  size_t kept() const { return kept_.size(); }
  size_t bytes() const { return bytes_; }

 private:
  struct Kept {
    int64_t index;
    double value;
    cv::Size image;  // the frame's size
    cv::Rect box;    // where `pixels` were cut from
    cv::Mat pixels;  // ThumbnailPixels, or, if `box` is narrower than a thumbnail, its pixels as they are
  };
  // Whether a box's pixels are kept scaled (ThumbnailPixels) rather than as they are.
  static bool KeptScaled(const cv::Rect& box) { return box.width > kThumbnailWidth; }
  // a ranks above b.
  static bool Above(const Kept& a, const Kept& b) { return a.value > b.value || (a.value == b.value && a.index < b.index); }
  void Prune();

  int measure_ = -1, column_ = -1;
  int64_t gap_;
  size_t max_bytes_, bytes_ = 0;
  std::vector<Kept> kept_;  // by rank, highest first
  bool bounded_ = false;    // kept_.back() is the last a peak can be: lower frames need not be kept
};

}  // namespace hemiface::cli
