#pragma once
// Image files read and written, and video files written, by OpenCV's imgcodecs and videoio.
// Debian builds those two modules with GDAL, GStreamer and more: 99 shared libraries that
// hemiface would not load otherwise, which cost every process about 0.13 s to load (docs/speed.md, "Process start"), though most
// runs (`measure` on a video without a report, `list`, `batch --no-report`) use neither. So
// hemiface does not link them: they come with its module libhemiface_opencv_io.so
// (framework/io/opencv_io_module.cc), loaded the first time one of these functions is called.
//
// The module is looked for, in order: at $HEMIFACE_OPENCV_IO_MODULE (a file path); in
// ../lib/hemiface/ beside the running program (bin/hemiface in the build tree and in an
// install prefix); in ../../lib/hemiface/ (the build tree's tests and Python package); in
// ../../../hemiface/ beside the Python extension module (PREFIX/lib/python3/dist-packages/hemiface).
// A program of one's own built against the installed package sets HEMIFACE_OPENCV_IO_MODULE
// to PREFIX/lib/hemiface/libhemiface_opencv_io.so if it reads or writes such files.
// When it cannot be loaded, these functions throw std::runtime_error (the CLI's exit code 1,
// an internal error: the installation is incomplete), naming where it was looked for.

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace hemiface {

// cv::imread(path, cv::IMREAD_COLOR): BGR, turned by the file's EXIF orientation; empty when
// the file cannot be read or decoded.
cv::Mat ReadImageFile(const std::string& path);

// cv::imwrite(path, image, params): the format from the file name's extension; false when
// it cannot be written.
bool WriteImageFile(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {});

// cv::imencode(extension, image, bytes) (extension: ".png", ...); false when it fails.
bool EncodeImageFile(const std::string& extension, const cv::Mat& image, std::vector<unsigned char>* bytes);

// cv::VideoWriter::fourcc, without the module.
int VideoFourcc(char c1, char c2, char c3, char c4);

// The OpenCV capture API numbers OpenVideoFileWriter takes (cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG)
// and VideoWriter's quality property (cv::VIDEOWRITER_PROP_QUALITY), checked against OpenCV's
// headers by the module's test.
inline constexpr int kVideoApiFfmpeg = 1900, kVideoApiOpencvMjpeg = 2200, kVideoWriterQuality = 1;

// A video file being written by cv::VideoWriter. Closes the file when destroyed.
class VideoFileWriter {
 public:
  virtual ~VideoFileWriter() = default;
  // cv::VideoWriter::write.
  virtual void Write(const cv::Mat& frame) = 0;
  // cv::VideoWriter::release: the file is complete; no Write after it.
  virtual void Close() = 0;
};

// cv::VideoWriter(path, api, fourcc, fps, size, params); nullptr when OpenCV cannot open it.
std::unique_ptr<VideoFileWriter> OpenVideoFileWriter(const std::string& path, int api, int fourcc, double fps,
                                                     cv::Size size, const std::vector<int>& params = {});

// Where the module was loaded from (loading it if it is not yet): for the tests.
std::string OpenCvIoModulePath();

}  // namespace hemiface
