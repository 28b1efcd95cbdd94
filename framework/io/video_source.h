#pragma once
// Video sources: a video file (FFmpeg), a folder of images (a sequence by default,
// or independent stills), or a bare frame count for landmark-only inputs.
// Frames are produced one at a time and not kept: memory does not grow with length.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "framework/core/frame.h"

namespace hemiface {

struct VideoInfo {
  std::string path;
  std::string kind;              // "video", "image_sequence", "stills" or "landmarks"
  int64_t expected_frames = -1;  // from the container or folder listing; -1 if unknown
  double fps = 0;                // frames per second used for timestamps (0 for stills)
  int width = 0;                 // of the first frame; 0 if unknown
  int height = 0;
};

class VideoSource {
 public:
  VideoSource() = default;
  VideoSource(const VideoSource&) = delete;
  VideoSource& operator=(const VideoSource&) = delete;
  virtual ~VideoSource() = default;

  // Fills *frame with the next frame and returns true, or returns false at the end.
  // A frame whose image cannot be decoded (a broken file in an image folder) is returned
  // with an empty image and decode_error set; a video stops at its first undecodable frame.
  virtual bool Next(Frame* frame) = 0;

  // Passes over the next frame without giving it out: true if there was one. A video decodes
  // it but does not convert it to BGR (the default is Next, for sources without a cheaper way).
  virtual bool Skip();

  virtual const VideoInfo& info() const = 0;
};

struct VideoSourceOptions {
  // For image folders: treat each image as an independent photo (detect afresh each time).
  bool stills = false;
  // For image folders: frame rate used for timestamps of a sequence.
  double folder_fps = 25.0;

  bool Check(std::string* error) const;
};

// Opens `path`: a directory is an image folder, anything else a video file.
// Throws Error(kInput) with one line when the path is missing, unreadable, not a video,
// or an image folder holds no images.
std::unique_ptr<VideoSource> OpenVideoSource(const std::string& path, const VideoSourceOptions& options);

// A source of `timestamps.size()` frames with no images, for landmark-only inputs.
std::unique_ptr<VideoSource> CreateLandmarkOnlySource(const std::string& path, std::vector<double> timestamps);

// Decodes `source` ahead in a background thread, at most `depth` frames ahead (bounded
// memory), so decoding overlaps tracking on a second core. Frames come out unchanged and in
// order; an exception thrown by the wrapped source is rethrown from Next().
std::unique_ptr<VideoSource> CreatePrefetchingSource(std::unique_ptr<VideoSource> source, int depth = 4);

// The frames of `source` after its first `count`, which are decoded and dropped (to resume
// an interrupted run). Frames keep their indexes. The first one given out starts a sequence,
// so trackers detect afresh, unless `continued` (a run whose tracker and pose step go on
// from their state after the frames dropped: each frame is then as the source gave it).
std::unique_ptr<VideoSource> SkipFrames(std::unique_ptr<VideoSource> source, int64_t count, bool continued = false);

// The image files of a folder, sorted by name (jpg, jpeg, png, bmp, tif, tiff, ppm, pgm).
std::vector<std::string> ListImageFiles(const std::string& directory);

}  // namespace hemiface
