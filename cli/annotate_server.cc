#include "cli/annotate_server.h"

// After Eigen (through annotate_server.h): <httplib.h> brings <resolv.h>, whose _res macro
// breaks Eigen's headers.
#include <httplib.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "framework/geometry/landmark_scheme.h"
#include "framework/io/opencv_io.h"
#include "framework/util/errors.h"

extern char** environ;

namespace hemiface {
// The page, embedded at build time from cli/annotate_page/ (cmake/embed_file.cmake).
extern const unsigned char kAnnotateIndexHtml[];
extern const unsigned long kAnnotateIndexHtmlSize;
extern const unsigned char kAnnotateJs[];
extern const unsigned long kAnnotateJsSize;
extern const unsigned char kAnnotateCss[];
extern const unsigned long kAnnotateCssSize;
}  // namespace hemiface

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

std::string Embedded(const unsigned char* bytes, unsigned long size) {
  return std::string(reinterpret_cast<const char*>(bytes), size);
}

// Compares in time independent of where the strings differ.
bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

void SetJson(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void SetError(httplib::Response& res, int status, const std::string& message) {
  SetJson(res, status, {{"error", message}});
}

std::string LowerExtension(const std::string& name) {
  std::string ext = fs::path(name).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

nlohmann::json SchemeJson(const LandmarkScheme& scheme) {
  nlohmann::json pairs = nlohmann::json::array();
  for (const MirrorPair& p : scheme.pairs) pairs.push_back({{"left", p.left}, {"right", p.right}});
  return {{"name", scheme.name},
          {"num_points", scheme.num_points},
          {"pairs", pairs},
          {"midline", scheme.midline},
          {"note", "left and right are the subject's; in iBUG 68, points 36-41 (0-based) are the subject's right eye"}};
}

nlohmann::json RecordJson(const ReviewRecord& r) {
  if (r.saves == 0) return nullptr;
  return {{"saves", r.saves}, {"last_saved", r.last_saved}, {"moved_points", r.moved_points}};
}

// Runs xdg-open on `url` without waiting; reports on `out` if it is missing or fails.
void OpenBrowser(const std::string& url, std::ostream& out, std::mutex* out_mutex) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);  // the server thread blocks SIGINT/SIGTERM
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> argv = {const_cast<char*>("xdg-open"), const_cast<char*>(url.c_str()), nullptr};
  pid_t pid = 0;
  const int error = posix_spawnp(&pid, "xdg-open", &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (error != 0) {
    out << "--open: cannot run xdg-open (" << std::strerror(error) << "); open the URL yourself\n" << std::flush;
    return;
  }
  std::thread([pid, &out, out_mutex] {
    int status = 0;
    if (waitpid(pid, &status, 0) == pid && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      std::lock_guard<std::mutex> lock(*out_mutex);
      out << "--open: xdg-open failed; open the URL yourself\n" << std::flush;
    }
  }).detach();
}

// Answers only requests with the token and the server's own Host (cross-site or rebinding
// pages reach the port under another Host); `port` is read at each request, so it may be set
// once the server is bound. Every answer is kept out of caches and other sites' frames.
void GuardRequests(httplib::Server& server, const std::string& token, const int& port) {
  server.set_pre_routing_handler([&token, &port](const httplib::Request& req, httplib::Response& res) {
    const std::string host = req.get_header_value("Host");
    const bool host_ok = host == "127.0.0.1:" + std::to_string(port) || host == "localhost:" + std::to_string(port);
    const std::string given = req.has_param("token") ? req.get_param_value("token") : req.get_header_value("X-Hemiface-Token");
    if (!host_ok || !SameToken(given, token)) {
      res.status = 403;
      res.set_content("403 forbidden: this server answers only the URL with the token that 'hemiface annotate' printed\n",
                      "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  server.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("Content-Security-Policy", "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
  });
}

// The page (index.html with the token in it, annotate.js, annotate.css) and the scheme.
void ServePage(httplib::Server& server, const std::string& token, const LandmarkScheme& scheme) {
  std::string index_html = Embedded(kAnnotateIndexHtml, kAnnotateIndexHtmlSize);
  for (size_t at; (at = index_html.find("__TOKEN__")) != std::string::npos;) index_html.replace(at, 9, token);
  server.Get("/", [index_html](const httplib::Request&, httplib::Response& res) { res.set_content(index_html, "text/html; charset=utf-8"); });
  server.Get("/annotate.js", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(Embedded(kAnnotateJs, kAnnotateJsSize), "text/javascript; charset=utf-8");
  });
  server.Get("/annotate.css", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(Embedded(kAnnotateCss, kAnnotateCssSize), "text/css; charset=utf-8");
  });
  server.Get("/api/scheme", [&scheme](const httplib::Request&, httplib::Response& res) { SetJson(res, 200, SchemeJson(scheme)); });
}

// Runs `handle` for the image the request names, answering 400 for a name outside the
// folder, 404 for one that is not an annotated image, 400 for invalid data.
template <typename Handle>
void WithImage(AnnotationFolder* folder, const httplib::Request& req, httplib::Response& res, const Handle& handle) {
  const std::string name = req.has_param("name") ? req.get_param_value("name") : "";
  try {
    ResolveInside(folder->root(), name);
    const std::vector<std::string> names = folder->ImageNames();
    if (std::find(names.begin(), names.end(), name) == names.end())
      return SetError(res, 404, "no annotated image '" + name + "' in the folder");
    handle(name);
  } catch (const Error& e) {
    SetError(res, e.kind() == ErrorKind::kOutput ? 500 : 400, e.what());
  }
}

// The image as the browser can show it: PNG and JPEG as they are, other formats as PNG.
void SendImage(const AnnotationFolder& folder, const std::string& name, httplib::Response& res) {
  const std::string path = folder.ImagePath(name);
  const std::string ext = LowerExtension(name);
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    if (!in) return SetError(res, 500, "cannot read '" + name + "'");
    res.set_content(bytes.str(), ext == ".png" ? "image/png" : "image/jpeg");
    return;
  }
  // Browsers show no TIFF, PPM or PGM: sent as PNG, same pixels.
  const cv::Mat image = ReadImageFile(path);
  std::vector<unsigned char> png;
  if (image.empty() || !EncodeImageFile(".png", image, &png)) return SetError(res, 500, "cannot decode '" + name + "'");
  res.set_content(reinterpret_cast<const char*>(png.data()), png.size(), "image/png");
}

// The API that reads the folder: its images, an image, its points.
void ServeFolder(httplib::Server& server, AnnotationFolder* folder) {
  server.Get("/api/images", [folder](const httplib::Request&, httplib::Response& res) {
    try {
      nlohmann::json images = nlohmann::json::array();
      for (const std::string& name : folder->ImageNames())
        images.push_back({{"name", name}, {"review", RecordJson(folder->Record(name))}});
      SetJson(res, 200, {{"folder", folder->root()}, {"images", images}});
    } catch (const Error& e) {
      SetError(res, 500, e.what());
    }
  });
  server.Get("/api/image", [folder](const httplib::Request& req, httplib::Response& res) {
    WithImage(folder, req, res, [&](const std::string& name) { SendImage(*folder, name, res); });
  });
  server.Get("/api/points", [folder](const httplib::Request& req, httplib::Response& res) {
    WithImage(folder, req, res, [&](const std::string& name) {
      const Points points = folder->ReadPoints(name);
      nlohmann::json xy = nlohmann::json::array();
      for (Eigen::Index i = 0; i < points.rows(); ++i) xy.push_back({points(i, 0), points(i, 1)});
      SetJson(res, 200, {{"name", name}, {"points", xy}, {"review", RecordJson(folder->Record(name))}});
    });
  });
}

// POST /api/save: writes the .pts, counted in *saves and said on `out`.
void ServeSave(httplib::Server& server, AnnotationFolder* folder, std::ostream& out, std::mutex* out_mutex,
               std::atomic<int>* saves) {
  server.Post("/api/save", [folder, &out, out_mutex, saves](const httplib::Request& req, httplib::Response& res) {
    WithImage(folder, req, res, [&](const std::string& name) {
      const SaveResult saved = folder->Save(name, req.body);
      const ReviewRecord record = folder->Record(name);
      ++*saves;
      {
        std::lock_guard<std::mutex> lock(*out_mutex);
        out << "saved " << record.pts << ": " << saved.moved_points << (saved.moved_points == 1 ? " point" : " points")
            << " moved from the original, "
            << saved.moved_last_save << " by this save" << (saved.original_kept ? " (original kept as " + record.pts + ".orig)" : "")
            << "\n"
            << std::flush;
      }
      SetJson(res, 200,
              {{"name", name},
               {"moved_points", saved.moved_points},
               {"moved_last_save", saved.moved_last_save},
               {"original_kept", saved.original_kept},
               {"review", RecordJson(record)}});
    });
  });
}

// Binds the server to 127.0.0.1 (options.port, or any free port for 0) and returns the port.
// Throws Error(kUsage) when it cannot, with the stop signals unblocked again.
int Bind(httplib::Server& server, const AnnotateServerOptions& options, const sigset_t& stop_signals) {
  const int port =
      options.port == 0 ? server.bind_to_any_port("127.0.0.1") : (server.bind_to_port("127.0.0.1", options.port) ? options.port : -1);
  if (port <= 0) {
    pthread_sigmask(SIG_UNBLOCK, &stop_signals, nullptr);
    throw Error(ErrorKind::kUsage, options.port == 0 ? "cannot listen on 127.0.0.1 (no free port)"
                                                      : "cannot listen on 127.0.0.1:" + std::to_string(options.port) +
                                                            " (in use?); choose another --port, or 0 for any free one");
  }
  return port;
}

void PrintListening(const AnnotationFolder& folder, int stale, int port, const std::string& url, std::ostream& out) {
  const std::vector<std::string> names = folder.ImageNames();
  out << "hemiface annotate: " << names.size() << " images with .pts in " << folder.root();
  if (folder.images_without_pts() > 0) out << " (" << folder.images_without_pts() << " without .pts not listed)";
  if (stale > 0) out << "; removed " << stale << " temporary files of an interrupted save";
  out << "\nlistening on 127.0.0.1:" << port << " only (this machine; not reachable from the network)\n"
      << "open in a browser: " << url << "\n"
      << "Ctrl-C stops the server.\n"
      << std::flush;
}

// Serves until one of `stop_signals` (blocked in every thread but the one that waits for
// them) stops the server; unblocks them. Returns the signal, or 0 when the listening ended
// otherwise (*listened: whether it ended without failing).
int ListenUntilStopped(httplib::Server& server, const sigset_t& stop_signals, bool* listened) {
  std::atomic<int> stopped_by{0};
  std::atomic<bool> listen_ended{false};
  std::thread stopper([&] {
    int signal_number = 0;
    if (sigwait(&stop_signals, &signal_number) == 0 && !listen_ended) stopped_by = signal_number;
    // A signal can come before listen_after_bind has set the server running, when stop()
    // does nothing; so it is repeated until the listening has ended.
    while (!listen_ended) {
      server.stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  *listened = server.listen_after_bind();
  listen_ended = true;
  pthread_kill(stopper.native_handle(), SIGTERM);  // wakes the stopper if no signal did
  stopper.join();
  pthread_sigmask(SIG_UNBLOCK, &stop_signals, nullptr);
  return stopped_by;
}

}  // namespace

bool AnnotateServerOptions::Check(std::string* error) const {
  if (port < 0 || port > 65535) {
    *error = "--port must be in [0, 65535] (0: any free port), got " + std::to_string(port);
    return false;
  }
  if (max_body_bytes < 1024) {
    *error = "max_body_bytes must be >= 1024, got " + std::to_string(max_body_bytes);
    return false;
  }
  return true;
}

std::string RandomToken() {
  std::random_device device;
  std::ostringstream hex;
  hex << std::hex;
  for (int i = 0; i < 8; ++i) {
    const uint32_t word = device();
    for (int shift = 28; shift >= 0; shift -= 4) hex << ((word >> shift) & 0xf);
  }
  return hex.str();
}

int ServeAnnotations(AnnotationFolder* folder, const AnnotateServerOptions& options, std::ostream& out) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const std::string token = RandomToken();
  const int stale = RemoveStaleTemporaries(folder->root());

  // SIGINT and SIGTERM go to one thread that stops the server; the server's threads,
  // created after this, inherit the mask, so a save in progress is never interrupted.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  httplib::Server server;
  std::mutex out_mutex;
  std::atomic<int> saves{0};
  int port = 0;
  server.set_payload_max_length(options.max_body_bytes);
  // httplib's default sets SO_REUSEPORT, which lets a second process listen on the same port
  // (and take half the requests); SO_REUSEADDR alone only allows a restart during TIME_WAIT.
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  GuardRequests(server, token, port);
  ServePage(server, token, scheme);
  ServeFolder(server, folder);
  ServeSave(server, folder, out, &out_mutex, &saves);

  port = Bind(server, options, stop_signals);
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/?token=" + token;
  {
    std::lock_guard<std::mutex> lock(out_mutex);
    PrintListening(*folder, stale, port, url, out);
  }
  if (options.open_browser) OpenBrowser(url, out, &out_mutex);

  bool listened = false;
  const int stopped_by = ListenUntilStopped(server, stop_signals, &listened);
  if (!listened && stopped_by == 0) throw Error(ErrorKind::kOutput, "the server on 127.0.0.1:" + std::to_string(port) + " failed");
  out << "stopped" << (stopped_by == SIGINT ? " (SIGINT)" : stopped_by == SIGTERM ? " (SIGTERM)" : "") << "; " << saves
      << " saves\n";
  return 0;
}

}  // namespace hemiface::cli
