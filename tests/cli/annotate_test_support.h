#pragma once
// `hemiface annotate` run as a child process for the annotate tests: started on a folder,
// its printed URL read, stopped by a signal.

#include <sys/types.h>

#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface::testing {

class AnnotateServer {
 public:
  // Starts `hemiface annotate DIR --port 0 EXTRA...` and waits (up to 20 s) for its URL line.
  // Throws std::runtime_error with what it printed if it exits or prints no URL.
  explicit AnnotateServer(const std::string& folder, const std::vector<std::string>& extra = {});
  ~AnnotateServer();
  AnnotateServer(const AnnotateServer&) = delete;
  AnnotateServer& operator=(const AnnotateServer&) = delete;

  int port() const { return port_; }
  const std::string& token() const { return token_; }
  const std::string& url() const { return url_; }
  // What it printed (stdout and stderr) so far; a thread keeps reading it so that the
  // server never blocks on a full pipe.
  std::string output() const;

  // Sends `signal` and waits; returns the exit code (128 + signal when killed by it), and
  // appends the rest of its output to output(). A server still running 20 s after `signal`
  // is killed and kDidNotStop returned.
  int Stop(int signal);
  static constexpr int kDidNotStop = -2;

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int port_ = 0;
  std::string token_, url_, output_;
  mutable std::mutex output_mutex_;
  std::thread reader_;
};

// A folder with `count` copies of the Grace Hopper photo (image_00.jpg, ...) and their
// landmarks (RealFace68, shifted by i px per copy) as .pts files.
std::string MakeAnnotationFolder(const std::string& name, int count);

}  // namespace hemiface::testing
