// libhemiface_opencv_io.so: OpenCV's imgcodecs and videoio behind the table of
// framework/io/opencv_io_module.h, loaded by framework/io/opencv_io.cc when first needed.

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "framework/io/opencv_io_module.h"
#include "framework/util/version.h"

namespace {

cv::Mat Read(const std::string& path) { return cv::imread(path, cv::IMREAD_COLOR); }

bool Write(const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
  try {
    return cv::imwrite(path, image, params);
  } catch (const cv::Exception&) {
    return false;  // e.g. an extension no encoder knows
  }
}

bool Encode(const std::string& extension, const cv::Mat& image, std::vector<unsigned char>* bytes) {
  try {
    return cv::imencode(extension, image, *bytes);
  } catch (const cv::Exception&) {
    return false;
  }
}

void* OpenWriter(const std::string& path, int api, int fourcc, double fps, cv::Size size, const std::vector<int>& params) {
  auto writer = std::make_unique<cv::VideoWriter>();
  if (!writer->open(path, api, fourcc, fps, size, params)) return nullptr;
  return writer.release();
}

void WriteFrame(void* writer, const cv::Mat& frame) { static_cast<cv::VideoWriter*>(writer)->write(frame); }

void ReleaseWriter(void* writer) {
  auto* w = static_cast<cv::VideoWriter*>(writer);
  w->release();
  delete w;
}

constexpr hemiface::OpenCvIoModule kModule = {hemiface::kOpenCvIoModuleVersion,
                                              sizeof(hemiface::OpenCvIoModule),
                                              hemiface::kVersion,
                                              Read,
                                              Write,
                                              Encode,
                                              OpenWriter,
                                              WriteFrame,
                                              ReleaseWriter};

}  // namespace

extern "C" __attribute__((visibility("default"))) const hemiface::OpenCvIoModule* hemiface_opencv_io_module() {
  return &kModule;
}
