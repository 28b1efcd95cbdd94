#include "framework/io/ffmpeg_reader.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/display.h>
#include <libavutil/frame.h>
#include <libswscale/swscale.h>
}

namespace hemiface {
namespace {

// OpenCV's limits on packets of other streams and on frames the decoder refuses, in a row.
constexpr int kMaxReadAttempts = 4096;
constexpr int kMaxDecodeAttempts = 64;

double ToDouble(AVRational r) { return r.num == 0 || r.den == 0 ? 0.0 : static_cast<double>(r.num) / r.den; }

}  // namespace

struct FfmpegReader::Impl {
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  int stream_index = -1;
  AVPacket* packet = nullptr;
  AVFrame* picture = nullptr;
  // The converted picture at the coded size (as OpenCV's buffer), for frames that cannot be
  // converted straight into their own buffer; allocated when the first such frame comes.
  AVFrame* bgr = nullptr;
  SwsContext* sws = nullptr;
  int sws_format = -1, sws_width = 0, sws_height = 0;  // what `sws` was made for
  int width = 0, height = 0;
  int rotation = 0;

  ~Impl() {
    sws_freeContext(sws);
    av_frame_free(&bgr);
    av_frame_free(&picture);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    avformat_close_input(&format);
  }

  // OpenCV's grabFrame: the next decoded picture, draining the decoder at the end.
  bool Decode() {
    if (avcodec_receive_frame(codec, picture) >= 0) return true;
    int read_attempts = 0, decode_attempts = 0;
    while (true) {
      av_packet_unref(packet);
      const int read = av_read_frame(format, packet);
      if (read == AVERROR(EAGAIN)) continue;
      AVPacket* to_send = packet;
      if (read < 0) {
        to_send = nullptr;  // the end (or a read error): flush the frames the decoder holds
      } else if (packet->stream_index != stream_index) {
        if (++read_attempts > kMaxReadAttempts) return false;
        continue;
      }
      if (avcodec_send_packet(codec, to_send) < 0) return false;
      const int received = avcodec_receive_frame(codec, picture);
      if (received >= 0) return true;
      if (received == AVERROR(EAGAIN)) continue;
      if (++decode_attempts > kMaxDecodeAttempts) return false;
    }
  }

  // OpenCV's retrieveFrame: the picture converted to BGR by swscale at the coded size
  // (bicubic, swscale's default colour matrix), the visible width × height taken from it.
  bool Convert(cv::Mat* out) {
    if (!picture->data[0]) return false;
    // The coded size, which OpenCV converts at; a decoder that leaves it unset: the picture's.
    const int coded_width = codec->coded_width > 0 ? codec->coded_width : picture->width;
    const int coded_height = codec->coded_height > 0 ? codec->coded_height : picture->height;
    if (coded_width <= 0 || coded_height <= 0) return false;
    if (!sws || sws_format != picture->format || sws_width != coded_width || sws_height != coded_height) {
      sws = sws_getCachedContext(sws, coded_width, coded_height, static_cast<AVPixelFormat>(picture->format),
                                 coded_width, coded_height, AV_PIX_FMT_BGR24, SWS_BICUBIC, nullptr, nullptr, nullptr);
      if (!sws) return false;
      sws_format = picture->format;
      sws_width = coded_width;
      sws_height = coded_height;
    }
    if (picture->height > coded_height || picture->width > coded_width) return false;
    if (rotation == 0 && coded_width == width && picture->height == height) {
      // Converted straight into the frame's own buffer: the rows swscale writes are the
      // frame's (the same bytes, tests/framework/ffmpeg_reader), and a copy of each frame
      // is saved.
      cv::Mat image(height, width, CV_8UC3);
      uint8_t* planes[4] = {image.data, nullptr, nullptr, nullptr};
      int strides[4] = {static_cast<int>(image.step), 0, 0, 0};
      sws_scale(sws, picture->data, picture->linesize, 0, picture->height, planes, strides);
      *out = image;
      return true;
    }
    if (!bgr || bgr->width != coded_width || bgr->height != coded_height) {
      av_frame_free(&bgr);
      bgr = av_frame_alloc();
      if (!bgr) return false;
      bgr->format = AV_PIX_FMT_BGR24;
      bgr->width = coded_width;
      bgr->height = coded_height;
      if (av_frame_get_buffer(bgr, 32) != 0) return false;
    }
    sws_scale(sws, picture->data, picture->linesize, 0, picture->height, bgr->data, bgr->linesize);
    const cv::Mat view(std::min(height, picture->height), std::min(width, picture->width), CV_8UC3, bgr->data[0],
                       static_cast<size_t>(bgr->linesize[0]));
    cv::Mat image;  // a buffer of its own: the caller keeps it after the next frame
    switch (rotation) {
      case 90: cv::rotate(view, image, cv::ROTATE_90_CLOCKWISE); break;
      case 180: cv::rotate(view, image, cv::ROTATE_180); break;
      case 270: cv::rotate(view, image, cv::ROTATE_90_COUNTERCLOCKWISE); break;
      default: view.copyTo(image);
    }
    *out = image;
    return true;
  }
};

std::unique_ptr<FfmpegReader> FfmpegReader::Open(const std::string& path, int threads) {
  // FFmpeg's own messages ("moov atom not found") off, as OpenCV 4.6 leaves them: a file it
  // cannot read gets hemiface's one-line error instead. At every opening: OpenCV sets its own
  // level when its FFmpeg backend first writes or reads a video.
  av_log_set_level(AV_LOG_QUIET);
  auto impl = std::make_unique<Impl>();
  if (avformat_open_input(&impl->format, path.c_str(), nullptr, nullptr) < 0) return nullptr;
  if (avformat_find_stream_info(impl->format, nullptr) < 0) return nullptr;
  for (unsigned i = 0; i < impl->format->nb_streams; ++i) {
    const AVCodecParameters* par = impl->format->streams[i]->codecpar;
    if (par->codec_type != AVMEDIA_TYPE_VIDEO) continue;
    const AVCodec* decoder = avcodec_find_decoder(par->codec_id);
    if (!decoder) return nullptr;
    impl->codec = avcodec_alloc_context3(decoder);
    if (!impl->codec) return nullptr;
    if (threads <= 0) {
      threads = static_cast<int64_t>(par->width) * par->height <= kOneThreadMaxPixels ? 1 : std::min(16, cv::getNumberOfCPUs());
    }
    impl->codec->thread_count = threads;
    if (avcodec_parameters_to_context(impl->codec, par) < 0) return nullptr;
    if (avcodec_open2(impl->codec, decoder, nullptr) < 0) return nullptr;
    impl->stream_index = static_cast<int>(i);
    impl->stream = impl->format->streams[i];
    impl->width = par->width ? par->width : impl->codec->width;
    impl->height = par->height ? par->height : impl->codec->height;
    if (const uint8_t* matrix = av_stream_get_side_data(impl->stream, AV_PKT_DATA_DISPLAYMATRIX, nullptr)) {
      // av_display_rotation_get: degrees counterclockwise; a multiple of 90 is applied.
      int angle = static_cast<int>(std::lrint(av_display_rotation_get(reinterpret_cast<const int32_t*>(matrix))));
      angle = ((angle % 360) + 360) % 360;
      if (angle % 90 == 0) impl->rotation = angle;
    }
    break;
  }
  if (impl->stream_index < 0) return nullptr;
  impl->packet = av_packet_alloc();
  impl->picture = av_frame_alloc();
  if (!impl->packet || !impl->picture) return nullptr;
  return std::unique_ptr<FfmpegReader>(new FfmpegReader(std::move(impl)));
}

FfmpegReader::FfmpegReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FfmpegReader::~FfmpegReader() = default;

bool FfmpegReader::Read(cv::Mat* bgr) { return impl_->Decode() && impl_->Convert(bgr); }
bool FfmpegReader::Grab() { return impl_->Decode(); }

double FfmpegReader::fps() const {
  double fps = ToDouble(impl_->stream->avg_frame_rate);
  if (fps < 0.000025) fps = 1.0 / ToDouble(impl_->stream->time_base);
  return fps;
}

int64_t FfmpegReader::frame_count() const {
  if (impl_->stream->nb_frames != 0) return impl_->stream->nb_frames;
  double seconds = static_cast<double>(impl_->format->duration) / AV_TIME_BASE;
  if (seconds < 0.000025) seconds = static_cast<double>(impl_->stream->duration) * ToDouble(impl_->stream->time_base);
  return static_cast<int64_t>(std::floor(seconds * fps() + 0.5));
}

int FfmpegReader::width() const { return impl_->rotation % 180 == 0 ? impl_->width : impl_->height; }
int FfmpegReader::height() const { return impl_->rotation % 180 == 0 ? impl_->height : impl_->width; }
int FfmpegReader::rotation() const { return impl_->rotation; }
int FfmpegReader::threads() const { return impl_->codec->thread_count; }

}  // namespace hemiface
