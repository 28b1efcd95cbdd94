#include "framework/training/keyframes.h"

#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

using namespace hemiface;

namespace {

// A sequence of `scenes` still scenes (grey levels 20, 30, ...), each held for `hold` frames.
std::vector<cv::Mat> Scenes(int scenes, int hold) {
  std::vector<cv::Mat> thumbnails;
  for (int s = 0; s < scenes; ++s)
    for (int k = 0; k < hold; ++k) thumbnails.push_back(KeyframeThumbnail(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(20 + 10 * s))));
  return thumbnails;
}

}  // namespace

TEST_CASE("thumbnails are 64 px wide grey, distances are mean absolute grey differences") {
  const cv::Mat a = KeyframeThumbnail(cv::Mat(360, 640, CV_8UC3, cv::Scalar::all(100)));
  CHECK(a.cols == 64);
  CHECK(a.rows == 36);
  CHECK(a.type() == CV_8UC1);
  const cv::Mat b = KeyframeThumbnail(cv::Mat(360, 640, CV_8UC3, cv::Scalar::all(110)));
  CHECK(ThumbnailDistance(a, b) == doctest::Approx(10.0));
  CHECK(ThumbnailDistance(a, a) == 0.0);
}

TEST_CASE("the report's rule: a frame is kept when it differs from the last kept one") {
  const std::vector<cv::Mat> thumbnails = Scenes(5, 10);  // grey levels 20, 30, ..., 60
  CHECK(SelectKeyframes(thumbnails, 5.0) == std::vector<int64_t>{0, 10, 20, 30, 40});
  CHECK(SelectKeyframes(thumbnails, 15.0) == std::vector<int64_t>{0, 20, 40});  // 20 apart each
  CHECK(SelectKeyframes(thumbnails, 50.0) == std::vector<int64_t>{0});
}

TEST_CASE("the tolerance is found for about the requested count") {
  const std::vector<cv::Mat> thumbnails = Scenes(20, 3);
  for (int count : {1, 5, 10, 20}) {
    const KeyframeSelection s = SelectAboutKeyframes(thumbnails, count);
    CAPTURE(count);
    CHECK(std::abs(static_cast<int>(s.frames.size()) - count) <= 1);
    CHECK(SelectKeyframes(thumbnails, s.tolerance) == s.frames);
  }
  // Asking for more keyframes than there are distinct scenes gives every scene once.
  CHECK(SelectAboutKeyframes(thumbnails, 50).frames.size() == 20);
}

TEST_CASE("evenly spaced frames: the first and the last included, no repeats") {
  CHECK(EvenlySpacedFrames(350, 20) == std::vector<int64_t>{0, 18, 37, 55, 73, 92, 110, 129, 147, 165, 184, 202, 220, 239, 257,
                                                           276, 294, 312, 331, 349});
  CHECK(EvenlySpacedFrames(10, 4) == std::vector<int64_t>{0, 3, 6, 9});
  CHECK(EvenlySpacedFrames(5, 1) == std::vector<int64_t>{0});
  CHECK(EvenlySpacedFrames(3, 3) == std::vector<int64_t>{0, 1, 2});
  CHECK(EvenlySpacedFrames(3, 20) == std::vector<int64_t>{0, 1, 2});  // more than there are: every frame once
}
