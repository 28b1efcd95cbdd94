#include "tests/cli/annotate_test_support.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "framework/io/pts_io.h"
#include "tests/support/test_support.h"

namespace hemiface::testing {
namespace fs = std::filesystem;

AnnotateServer::AnnotateServer(const std::string& folder, const std::vector<std::string>& extra) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::vector<std::string> args = {HemifaceBinary(), "annotate", folder, "--port", "0"};
  args.insert(args.end(), extra.begin(), extra.end());
  pid_ = ::fork();
  if (pid_ == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  stdout_fd_ = fds[0];
  // The line "open in a browser: http://127.0.0.1:PORT/?token=HEX".
  const std::string label = "open in a browser: ", host = "http://127.0.0.1:";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  size_t at = std::string::npos, end = std::string::npos;
  while ((at = output_.find(label)) == std::string::npos || (end = output_.find('\n', at)) == std::string::npos) {
    const int left = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count());
    pollfd p{stdout_fd_, POLLIN, 0};
    char buffer[4096];
    const ssize_t n = left > 0 && ::poll(&p, 1, left) > 0 ? ::read(stdout_fd_, buffer, sizeof(buffer)) : 0;
    if (n <= 0) {
      Stop(SIGKILL);
      throw std::runtime_error("hemiface annotate printed no URL: " + output_);
    }
    output_.append(buffer, static_cast<size_t>(n));
  }
  url_ = output_.substr(at + label.size(), end - at - label.size());
  const size_t token_at = url_.find("/?token=");
  if (url_.rfind(host, 0) != 0 || token_at == std::string::npos) throw std::runtime_error("unexpected URL line: " + url_);
  port_ = std::stoi(url_.substr(host.size()));
  token_ = url_.substr(token_at + 8);
  reader_ = std::thread([this] {
    char buffer[4096];
    for (ssize_t n; (n = ::read(stdout_fd_, buffer, sizeof(buffer))) > 0;) {
      std::lock_guard<std::mutex> lock(output_mutex_);
      output_.append(buffer, static_cast<size_t>(n));
    }
  });
}

std::string AnnotateServer::output() const {
  std::lock_guard<std::mutex> lock(output_mutex_);
  return output_;
}

AnnotateServer::~AnnotateServer() {
  if (pid_ > 0) Stop(SIGKILL);
}

int AnnotateServer::Stop(int signal) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, signal);
  int status = 0;
  // A server that does not stop is killed after 20 s, so that the test fails instead of hanging.
  bool exited = false;
  for (int waited_ms = 0; waited_ms < 20000 && !exited; waited_ms += 5) {
    exited = ::waitpid(pid_, &status, WNOHANG) == pid_;
    if (!exited) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!exited) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
  }
  pid_ = -1;
  if (reader_.joinable()) reader_.join();  // reads to the end of the output
  ::close(stdout_fd_);
  stdout_fd_ = -1;
  if (!exited) return kDidNotStop;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string MakeAnnotationFolder(const std::string& name, int count) {
  const std::string dir = FreshDir(name);
  for (int i = 0; i < count; ++i) {
    const std::string stem = dir + "/image_0" + std::to_string(i);
    fs::copy_file(GraceHopperPhoto(), stem + ".jpg");
    Points points = RealFace68();
    points.col(0).array() += i;
    WritePts(stem + ".pts", points);
  }
  return dir;
}

}  // namespace hemiface::testing
