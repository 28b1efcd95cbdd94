#pragma once
// One decoded video frame or photo.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace hemiface {

struct Frame {
  int64_t index = 0;        // 0-based position in the input
  double timestamp_s = 0;   // seconds from the start of the input
  cv::Mat image;            // 8-bit BGR; empty for landmark-only inputs (replay without video)
  std::string source_name;  // file name for image folders, empty for videos
  std::string decode_error; // non-empty when this frame's image could not be decoded
  // True when this frame does not continue the previous one (a still photo, the first frame,
  // a seek): trackers must detect afresh instead of following the previous landmarks.
  bool starts_sequence = false;
};

}  // namespace hemiface
