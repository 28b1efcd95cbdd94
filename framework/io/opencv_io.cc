#include "framework/io/opencv_io.h"

#include <dlfcn.h>
#include <limits.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <system_error>

#include "framework/io/opencv_io_module.h"
#include "framework/util/version.h"

namespace hemiface {
namespace {

namespace fs = std::filesystem;

// The folder of the running program, and that of the object holding this code (the program
// itself, or the Python extension module).
std::vector<fs::path> OwnFolders() {
  std::vector<fs::path> folders;
  char buffer[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof(buffer) - 1);
  if (n > 0) folders.push_back(fs::path(std::string(buffer, static_cast<size_t>(n))).parent_path());
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&OwnFolders), &info) && info.dli_fname && info.dli_fname[0]) {
    char resolved[PATH_MAX];
    if (realpath(info.dli_fname, resolved)) {
      const fs::path folder = fs::path(resolved).parent_path();
      if (folders.empty() || folders.front() != folder) folders.push_back(folder);
    }
  }
  return folders;
}

std::vector<std::string> Candidates() {
  if (const char* explicit_path = std::getenv("HEMIFACE_OPENCV_IO_MODULE"); explicit_path && explicit_path[0])
    return {explicit_path};
  std::vector<std::string> candidates;
  for (const fs::path& folder : OwnFolders())
    for (const char* relative : {"../lib/hemiface", "../../lib/hemiface", "../../../hemiface"}) {
      const fs::path path = (folder / relative / kOpenCvIoModuleFile).lexically_normal();
      candidates.push_back(path.string());
    }
  return candidates;
}

struct LoadedModule {
  const OpenCvIoModule* table = nullptr;
  std::string path;
};

LoadedModule Load() {
  const std::vector<std::string> candidates = Candidates();
  std::string tried, failure;
  for (const std::string& path : candidates) {
    tried += (tried.empty() ? "" : ", ") + path;
    std::error_code error;
    if (!fs::exists(path, error) && candidates.size() > 1) continue;
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      failure = dlerror();
      break;
    }
    using Entry = const OpenCvIoModule* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, kOpenCvIoModuleSymbol));
    const OpenCvIoModule* table = entry ? entry() : nullptr;
    if (!table || table->version != kOpenCvIoModuleVersion || table->size != sizeof(OpenCvIoModule) ||
        std::string(table->hemiface_version) != kVersion) {
      failure = path + " is not this hemiface " + kVersion + "'s module";
      break;
    }
    return {table, path};
  }
  throw std::runtime_error("cannot load hemiface's module for image and video files, " + std::string(kOpenCvIoModuleFile) +
                           (failure.empty() ? " (looked for " + tried + ")" : ": " + failure) +
                           "; set HEMIFACE_OPENCV_IO_MODULE to its path");
}

const LoadedModule& Module() {
  // A failed load is tried again at the next call (and fails again with the same message).
  static std::mutex mutex;
  static LoadedModule loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (!loaded.table) loaded = Load();
  return loaded;
}

class ModuleVideoWriter final : public VideoFileWriter {
 public:
  ModuleVideoWriter(const OpenCvIoModule* module, void* writer) : module_(module), writer_(writer) {}
  ~ModuleVideoWriter() override { Close(); }
  void Write(const cv::Mat& frame) override {
    if (writer_) module_->write_frame(writer_, frame);
  }
  void Close() override {
    if (writer_) module_->release_writer(writer_);
    writer_ = nullptr;
  }

 private:
  const OpenCvIoModule* module_;
  void* writer_;
};

}  // namespace

cv::Mat ReadImageFile(const std::string& path) { return Module().table->read(path); }

bool WriteImageFile(const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
  return Module().table->write(path, image, params);
}

bool EncodeImageFile(const std::string& extension, const cv::Mat& image, std::vector<unsigned char>* bytes) {
  return Module().table->encode(extension, image, bytes);
}

int VideoFourcc(char c1, char c2, char c3, char c4) {
  return (c1 & 255) + ((c2 & 255) << 8) + ((c3 & 255) << 16) + ((c4 & 255) << 24);
}

std::unique_ptr<VideoFileWriter> OpenVideoFileWriter(const std::string& path, int api, int fourcc, double fps,
                                                     cv::Size size, const std::vector<int>& params) {
  const OpenCvIoModule* module = Module().table;
  void* writer = module->open_writer(path, api, fourcc, fps, size, params);
  if (!writer) return nullptr;
  return std::make_unique<ModuleVideoWriter>(module, writer);
}

std::string OpenCvIoModulePath() { return Module().path; }

}  // namespace hemiface
