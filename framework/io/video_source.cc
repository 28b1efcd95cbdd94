#include "framework/io/video_source.h"

#include <algorithm>
#include <cctype>
#include <exception>
#include <filesystem>
#include <fstream>
#include <thread>

#include "framework/io/ffmpeg_reader.h"
#include "framework/io/opencv_io.h"
#include "framework/util/bounded_queue.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace fs = std::filesystem;
namespace {

// For an MP4/MOV file (it starts with an "ftyp" box): whether its top-level boxes end
// before a "moov" box (the index) is found. A file cut short loses the index FFmpeg writes
// last, and then no frame can be read.
bool Mp4WithoutIndex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const auto size = static_cast<uint64_t>(fs::file_size(path));
  uint64_t offset = 0;
  bool is_mp4 = false;
  while (offset + 8 <= size) {
    unsigned char header[16];
    in.seekg(static_cast<std::streamoff>(offset));
    if (!in.read(reinterpret_cast<char*>(header), 8)) break;
    uint64_t box = (uint64_t{header[0]} << 24) | (uint64_t{header[1]} << 16) | (uint64_t{header[2]} << 8) | header[3];
    const std::string type(reinterpret_cast<const char*>(header + 4), 4);
    if (offset == 0 && type != "ftyp") return false;
    is_mp4 = true;
    if (type == "moov") return false;
    if (box == 1) {  // 64-bit size follows
      if (!in.read(reinterpret_cast<char*>(header + 8), 8)) break;
      box = 0;
      for (int i = 8; i < 16; ++i) box = (box << 8) | header[i];
    } else if (box == 0) {  // to the end of the file
      break;
    }
    if (box < 8) break;
    offset += box;
  }
  return is_mp4;
}

// A video file, decoded on the calling thread by FFmpeg (framework/io/ffmpeg_reader.h: the
// frames of OpenCV's FFmpeg reader, without its decoding threads).
class VideoFileSource final : public VideoSource {
 public:
  explicit VideoFileSource(const std::string& path) : reader_(FfmpegReader::Open(path)) {
    info_.path = path;
    info_.kind = "video";
    if (!reader_) {
      if (Mp4WithoutIndex(path))
        throw Error(ErrorKind::kInput, "cannot decode '" + path +
                                           "': an MP4 without its index (moov box), as a file cut short or still being "
                                           "written is; no frame can be read");
      throw Error(ErrorKind::kInput, "cannot decode '" + path + "' as a video");
    }
    info_.fps = reader_->fps();
    if (!(info_.fps > 0 && info_.fps < 1000)) info_.fps = 25.0;
    const int64_t count = reader_->frame_count();
    info_.expected_frames = count > 0 ? count : -1;
    info_.width = reader_->width();
    info_.height = reader_->height();
    if (!reader_->Read(&first_) || first_.empty())
      throw Error(ErrorKind::kInput, "'" + path + "' holds no decodable video frame");
  }

  bool Next(Frame* frame) override {
    cv::Mat image;
    if (!first_.empty()) {
      image = first_;
      first_.release();
    } else if (!reader_->Read(&image) || image.empty()) {
      return false;
    }
    frame->index = next_index_++;
    // Timestamps are index / container fps (as OpenFace writes them).
    frame->timestamp_s = static_cast<double>(frame->index) / info_.fps;
    frame->image = image;
    frame->source_name.clear();
    frame->decode_error.clear();
    frame->starts_sequence = frame->index == 0;
    return true;
  }

  bool Skip() override {
    if (!first_.empty()) {
      first_.release();
    } else if (!reader_->Grab()) {
      return false;
    }
    ++next_index_;
    return true;
  }

  const VideoInfo& info() const override { return info_; }

 private:
  std::unique_ptr<FfmpegReader> reader_;
  cv::Mat first_;
  VideoInfo info_;
  int64_t next_index_ = 0;
};

class ImageFolderSource final : public VideoSource {
 public:
  ImageFolderSource(const std::string& path, const VideoSourceOptions& options)
      : files_(ListImageFiles(path)), stills_(options.stills) {
    info_.path = path;
    info_.kind = stills_ ? "stills" : "image_sequence";
    info_.fps = stills_ ? 0.0 : options.folder_fps;
    info_.expected_frames = static_cast<int64_t>(files_.size());
    if (files_.empty()) throw Error(ErrorKind::kInput, "image folder '" + path + "' holds no images");
    const cv::Mat first = ReadImageFile(files_.front());
    info_.width = first.cols;
    info_.height = first.rows;
  }

  bool Next(Frame* frame) override {
    if (next_ >= files_.size()) return false;
    const std::string& file = files_[next_];
    frame->index = static_cast<int64_t>(next_);
    frame->timestamp_s = stills_ ? 0.0 : static_cast<double>(next_) / info_.fps;
    frame->source_name = fs::path(file).filename().string();
    frame->image = ReadImageFile(file);
    frame->decode_error = frame->image.empty() ? "cannot decode image '" + file + "'" : "";
    frame->starts_sequence = stills_ || next_ == 0;
    ++next_;
    return true;
  }

  const VideoInfo& info() const override { return info_; }

 private:
  std::vector<std::string> files_;
  bool stills_;
  size_t next_ = 0;
  VideoInfo info_;
};

class LandmarkOnlySource final : public VideoSource {
 public:
  LandmarkOnlySource(const std::string& path, std::vector<double> timestamps)
      : timestamps_(std::move(timestamps)) {
    info_.path = path;
    info_.kind = "landmarks";
    info_.expected_frames = static_cast<int64_t>(timestamps_.size());
    if (timestamps_.size() >= 2 && timestamps_[1] > timestamps_[0]) info_.fps = 1.0 / (timestamps_[1] - timestamps_[0]);
  }

  bool Next(Frame* frame) override {
    if (next_ >= timestamps_.size()) return false;
    frame->index = static_cast<int64_t>(next_);
    frame->timestamp_s = timestamps_[next_];
    frame->image.release();
    frame->source_name.clear();
    frame->decode_error.clear();
    frame->starts_sequence = next_ == 0;
    ++next_;
    return true;
  }

  const VideoInfo& info() const override { return info_; }

 private:
  std::vector<double> timestamps_;
  size_t next_ = 0;
  VideoInfo info_;
};

class PrefetchingSource final : public VideoSource {
 public:
  PrefetchingSource(std::unique_ptr<VideoSource> source, int depth)
      : source_(std::move(source)), queue_(static_cast<size_t>(std::max(1, depth))), thread_([this] { Produce(); }) {}

  ~PrefetchingSource() override {
    queue_.Abandon();
    thread_.join();
  }

  bool Next(Frame* frame) override { return queue_.Pop(frame); }

  const VideoInfo& info() const override { return source_->info(); }

 private:
  void Produce() {
    std::exception_ptr error;
    try {
      while (true) {
        Frame frame;
        if (!source_->Next(&frame) || !queue_.Push(std::move(frame))) break;
      }
    } catch (...) {
      error = std::current_exception();
    }
    queue_.Finish(error);
  }

  std::unique_ptr<VideoSource> source_;
  BoundedQueue<Frame> queue_;
  std::thread thread_;  // last: starts after every other member is constructed
};

class SkippingSource final : public VideoSource {
 public:
  SkippingSource(std::unique_ptr<VideoSource> source, int64_t count, bool continued)
      : source_(std::move(source)), to_skip_(count), continued_(continued) {}

  bool Next(Frame* frame) override {
    const bool first = to_skip_ >= 0 && !continued_;
    for (; to_skip_ > 0; --to_skip_)
      if (!source_->Next(frame)) return false;
    to_skip_ = -1;
    if (!source_->Next(frame)) return false;
    if (first) frame->starts_sequence = true;
    return true;
  }

  const VideoInfo& info() const override { return source_->info(); }

 private:
  std::unique_ptr<VideoSource> source_;
  int64_t to_skip_;  // -1 once the first frame after the skipped ones was given out
  bool continued_;
};

}  // namespace

bool VideoSource::Skip() {
  Frame frame;
  return Next(&frame);
}

bool VideoSourceOptions::Check(std::string* error) const {
  if (!(folder_fps > 0 && folder_fps <= 1000)) {
    if (error) *error = "folder_fps must be in (0, 1000], got " + std::to_string(folder_fps);
    return false;
  }
  return true;
}

std::vector<std::string> ListImageFiles(const std::string& directory) {
  static const std::vector<std::string> kExtensions = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".ppm", ".pgm"};
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (std::find(kExtensions.begin(), kExtensions.end(), ext) != kExtensions.end())
      files.push_back(entry.path().string());
  }
  if (ec) throw Error(ErrorKind::kInput, "cannot list folder '" + directory + "': " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
}

std::unique_ptr<VideoSource> OpenVideoSource(const std::string& path, const VideoSourceOptions& options) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw Error(ErrorKind::kInput, "input '" + path + "' does not exist");
  if (fs::is_directory(status)) return std::make_unique<ImageFolderSource>(path, options);
  if (!std::ifstream(path)) throw Error(ErrorKind::kInput, "input '" + path + "' is not readable");
  if (fs::file_size(path, ec) == 0) throw Error(ErrorKind::kInput, "input '" + path + "' is an empty file");
  return std::make_unique<VideoFileSource>(path);
}

std::unique_ptr<VideoSource> CreatePrefetchingSource(std::unique_ptr<VideoSource> source, int depth) {
  return std::make_unique<PrefetchingSource>(std::move(source), depth);
}

std::unique_ptr<VideoSource> SkipFrames(std::unique_ptr<VideoSource> source, int64_t count, bool continued) {
  return std::make_unique<SkippingSource>(std::move(source), std::max<int64_t>(0, count), continued);
}

std::unique_ptr<VideoSource> CreateLandmarkOnlySource(const std::string& path, std::vector<double> timestamps) {
  return std::make_unique<LandmarkOnlySource>(path, std::move(timestamps));
}

}  // namespace hemiface
