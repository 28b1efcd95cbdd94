#include "framework/training/keyframes.h"

#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace hemiface {

cv::Mat KeyframeThumbnail(const cv::Mat& bgr_image) {
  cv::Mat grey, small;
  cv::cvtColor(bgr_image, grey, cv::COLOR_BGR2GRAY);
  const int height = std::max(1, static_cast<int>(std::lround(grey.rows * static_cast<double>(kThumbnailWidth) / grey.cols)));
  cv::resize(grey, small, cv::Size(kThumbnailWidth, height), 0, 0, cv::INTER_AREA);
  return small;
}

double ThumbnailDistance(const cv::Mat& a, const cv::Mat& b) {
  assert(a.size() == b.size() && a.type() == b.type());
  return cv::norm(a, b, cv::NORM_L1) / static_cast<double>(a.total());
}

std::vector<int64_t> SelectKeyframes(const std::vector<cv::Mat>& thumbnails, double tolerance) {
  std::vector<int64_t> kept;
  if (thumbnails.empty()) return kept;
  kept.push_back(0);
  for (size_t i = 1; i < thumbnails.size(); ++i)
    if (ThumbnailDistance(thumbnails[i], thumbnails[static_cast<size_t>(kept.back())]) > tolerance)
      kept.push_back(static_cast<int64_t>(i));
  return kept;
}

KeyframeSelection SelectAboutKeyframes(const std::vector<cv::Mat>& thumbnails, int count) {
  assert(count >= 1 && !thumbnails.empty());
  double high = 0;
  for (size_t i = 1; i < thumbnails.size(); ++i) high = std::max(high, ThumbnailDistance(thumbnails[i], thumbnails[0]));
  high = high * 2 + 1;  // above every distance that can occur: keeps frame 0 only
  double low = 0;
  KeyframeSelection best{SelectKeyframes(thumbnails, low), low};
  auto better = [&](const std::vector<int64_t>& frames) {
    const auto gap = [&](size_t n) { return std::abs(static_cast<double>(n) - count); };
    return gap(frames.size()) < gap(best.frames.size());
  };
  // More tolerance keeps fewer frames (not strictly, hence the best-so-far).
  constexpr int kBisections = 40;
  for (int i = 0; i < kBisections; ++i) {
    const double middle = 0.5 * (low + high);
    std::vector<int64_t> frames = SelectKeyframes(thumbnails, middle);
    if (better(frames)) best = {frames, middle};
    if (static_cast<int>(frames.size()) > count) {
      low = middle;
    } else {
      high = middle;
    }
  }
  return best;
}

std::vector<int64_t> EvenlySpacedFrames(int64_t num_frames, int count) {
  std::vector<int64_t> frames;
  if (count >= num_frames) {
    for (int64_t k = 0; k < num_frames; ++k) frames.push_back(k);
    return frames;
  }
  if (count == 1) return {0};
  for (int i = 0; i < count; ++i)
    frames.push_back(static_cast<int64_t>(std::llround(static_cast<double>(i) * static_cast<double>(num_frames - 1) / (count - 1))));
  return frames;
}

}  // namespace hemiface
