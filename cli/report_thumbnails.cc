#include "cli/report_thumbnails.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "cli/overlay.h"

namespace hemiface::cli {

int64_t PeakGap(double fps) { return std::max<int64_t>(1, static_cast<int64_t>(std::lround(fps > 0 ? fps : 1))); }

std::vector<size_t> PeakRows(const FramesTable& table, int64_t min_gap) {
  const auto it = std::find(table.value_columns.begin(), table.value_columns.end(), "procrustes_asym");
  if (it == table.value_columns.end()) return {};
  const std::vector<double>& v = table.values[static_cast<size_t>(it - table.value_columns.begin())];
  std::vector<size_t> order;
  for (size_t r = 0; r < v.size(); ++r)
    if (std::isfinite(v[r]) && table.success[r]) order.push_back(r);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] > v[b]; });
  std::vector<size_t> chosen;
  for (size_t r : order) {
    bool far = true;
    for (size_t c : chosen) far = far && std::llabs(table.frame[r] - table.frame[c]) >= min_gap;
    if (far) chosen.push_back(r);
    if (static_cast<int>(chosen.size()) == kMaxThumbnails) break;
  }
  return chosen;
}

cv::Rect ThumbnailBox(const Points& points, int width, int height) {
  const double size = std::max(2.0, (points.colwise().maxCoeff() - points.colwise().minCoeff()).maxCoeff());
  const Eigen::RowVector2d centre = 0.5 * (points.colwise().maxCoeff() + points.colwise().minCoeff());
  const double half = 0.8 * size;
  cv::Rect box(static_cast<int>(centre.x() - half), static_cast<int>(centre.y() - half), static_cast<int>(2 * half),
               static_cast<int>(2 * half));
  box &= cv::Rect(0, 0, width, height);
  if (box.width < 2 || box.height < 2) box = cv::Rect(0, 0, width, height);
  return box;
}

cv::Mat ThumbnailPixels(const cv::Mat& image, const cv::Rect& box) {
  cv::Mat out;
  cv::resize(image(box), out, cv::Size(kThumbnailWidth, std::max(1, kThumbnailWidth * box.height / std::max(1, box.width))), 0,
             0, cv::INTER_AREA);
  return out;
}

cv::Mat Thumbnail(const cv::Mat& pixels, const cv::Rect& box, const Points& points, const LandmarkScheme& scheme) {
  cv::Mat canvas = pixels.clone();
  Points scaled = points;
  scaled.col(0) = (scaled.col(0).array() - box.x) * (static_cast<double>(pixels.cols) / box.width);
  scaled.col(1) = (scaled.col(1).array() - box.y) * (static_cast<double>(pixels.rows) / box.height);
  DrawLandmarks(&canvas, scaled, scheme);
  return canvas;
}

namespace {

// The most of `indexes` (sorted) that are pairwise at least `gap` apart.
int MostApart(const std::vector<int64_t>& indexes, int64_t gap) {
  int count = 0;
  for (size_t k = 0, last = 0; k < indexes.size(); ++k)
    if (count == 0 || indexes[k] - indexes[last] >= gap) {
      ++count;
      last = k;
    }
  return count;
}

}  // namespace

ThumbnailKeeper::ThumbnailKeeper(const std::vector<std::vector<std::string>>& measure_columns, int64_t gap, size_t max_bytes)
    : gap_(std::max<int64_t>(1, gap)), max_bytes_(max_bytes) {
  FindMeasureColumn(measure_columns, "procrustes_asym", &measure_, &column_);
}

void ThumbnailKeeper::Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) {
  if (measure_ < 0 || frame.image.empty() || !track.success || track.landmarks.points.rows() == 0) return;
  const MeasureResult& m = measures[static_cast<size_t>(measure_)];
  if (!m.valid || static_cast<size_t>(column_) >= m.values.size() || !std::isfinite(m.values[static_cast<size_t>(column_)])) return;
  Kept k{frame.index, m.values[static_cast<size_t>(column_)], frame.image.size(), cv::Rect(), cv::Mat()};
  if (bounded_ && !kept_.empty() && !Above(k, kept_.back())) return;
  k.box = ThumbnailBox(track.landmarks.points, frame.image.cols, frame.image.rows);
  k.pixels = KeptScaled(k.box) ? ThumbnailPixels(frame.image, k.box) : frame.image(k.box).clone();
  bytes_ += k.pixels.total() * k.pixels.elemSize();
  kept_.insert(std::upper_bound(kept_.begin(), kept_.end(), k, Above), std::move(k));
  Prune();
}

void ThumbnailKeeper::Prune() {
  // The shortest prefix (by rank) holding 2 * kMaxThumbnails frames pairwise apart: the
  // frames after it cannot be peaks.
  auto apart = [&](size_t n) {
    std::vector<int64_t> indexes;
    for (size_t k = 0; k < n; ++k) indexes.push_back(kept_[k].index);
    std::sort(indexes.begin(), indexes.end());
    return MostApart(indexes, gap_);
  };
  if (apart(kept_.size()) >= 2 * kMaxThumbnails) {
    size_t lo = 1, hi = kept_.size();  // the prefix of hi frames has enough; find the least
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (apart(mid) >= 2 * kMaxThumbnails) hi = mid;
      else lo = mid + 1;
    }
    for (size_t k = hi; k < kept_.size(); ++k) bytes_ -= kept_[k].pixels.total() * kept_[k].pixels.elemSize();
    kept_.resize(hi);
    bounded_ = true;
  }
  while (bytes_ > max_bytes_ && !kept_.empty()) {
    bytes_ -= kept_.back().pixels.total() * kept_.back().pixels.elemSize();
    kept_.pop_back();
    bounded_ = true;  // the frames below those dropped are not kept either
  }
}

bool ThumbnailKeeper::Find(int64_t index, const Points& points, cv::Mat* pixels, cv::Rect* box) const {
  for (const Kept& k : kept_) {
    if (k.index != index) continue;
    *box = ThumbnailBox(points, k.image.width, k.image.height);
    if (*box != k.box) return false;
    *pixels = KeptScaled(k.box) ? k.pixels : ThumbnailPixels(k.pixels, cv::Rect(0, 0, k.pixels.cols, k.pixels.rows));
    return true;
  }
  return false;
}

}  // namespace hemiface::cli
