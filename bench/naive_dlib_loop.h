#pragma once
// The loop a user would write with dlib alone, as the baseline the hemiface pipeline is
// compared with: detect on the whole frame, every frame, then predict the landmarks of the
// largest face. No dlib type appears here; naive_dlib_loop.cc is the only file of bench/
// that includes dlib headers (they cost ~15 s of compile per file).

#include <cstdint>
#include <string>

namespace hemiface::bench {

struct NaiveLoopResult {
  int64_t frames = 0;
  int64_t frames_with_face = 0;  // frames where the detector found a face
  double wall_s = 0;             // the frame loop only: opening the video and the model excluded
  double fps() const { return wall_s > 0 ? static_cast<double>(frames) / wall_s : 0; }
};

// Runs the loop over at most `max_frames` frames of `video_path` (decoded with
// cv::VideoCapture and FFmpeg, as every phase of the benchmark decodes).
// Throws Error(kInput) if the video cannot be opened, Error(kModel) if `model_path` is not a
// dlib shape predictor.
NaiveLoopResult RunNaiveDlibLoop(const std::string& video_path, const std::string& model_path, int64_t max_frames);

}  // namespace hemiface::bench
