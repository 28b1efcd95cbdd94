#pragma once
// What libhemiface_opencv_io.so (framework/io/opencv_io_module.cc) gives framework/io/opencv_io.cc:
// a table of functions, found by the symbol below. Both sides are compiled in the same build,
// with the same compiler and headers; the version and the table's size guard against a module
// left from another build.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace hemiface {

struct OpenCvIoModule {
  int version;       // kOpenCvIoModuleVersion
  size_t size;       // sizeof(OpenCvIoModule)
  const char* hemiface_version;  // kVersion of the build that made it
  cv::Mat (*read)(const std::string& path);
  bool (*write)(const std::string& path, const cv::Mat& image, const std::vector<int>& params);
  bool (*encode)(const std::string& extension, const cv::Mat& image, std::vector<unsigned char>* bytes);
  // An opened cv::VideoWriter, or nullptr.
  void* (*open_writer)(const std::string& path, int api, int fourcc, double fps, cv::Size size, const std::vector<int>& params);
  void (*write_frame)(void* writer, const cv::Mat& frame);
  void (*release_writer)(void* writer);  // releases and deletes it
};

inline constexpr int kOpenCvIoModuleVersion = 1;
inline constexpr const char* kOpenCvIoModuleSymbol = "hemiface_opencv_io_module";
inline constexpr const char* kOpenCvIoModuleFile = "libhemiface_opencv_io.so";

}  // namespace hemiface
