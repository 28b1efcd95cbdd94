#pragma once
// The HTTP server of `hemiface annotate`: the page (embedded in the binary) and a small API
// over an AnnotationFolder, on 127.0.0.1 only, every request checked against a random token.
//
//   GET  /?token=T                   the page (index.html; annotate.js and annotate.css beside it)
//   GET  /api/scheme?token=T         the landmark scheme: points, mirror pairs, midline
//   GET  /api/images?token=T         the images with a .pts, and their review records
//   GET  /api/image?name=N&token=T   the image (PNG and JPEG as they are, other formats as PNG)
//   GET  /api/points?name=N&token=T  its landmarks, 0-based
//   POST /api/save?name=N&token=T    body: the .pts (300-W, 1-based); JSON result or {"error"}
// The token may come as the `X-Hemiface-Token` header instead of the query. A request without
// the right token, or with a Host other than 127.0.0.1:PORT or localhost:PORT, gets 403.

#include <cstddef>
#include <iosfwd>
#include <string>

#include "framework/training/annotation_folder.h"

namespace hemiface::cli {

struct AnnotateServerOptions {
  int port = 0;                         // 0: any free port
  bool open_browser = false;            // run xdg-open on the URL
  std::size_t max_body_bytes = 64 * 1024;  // a 68-point .pts is ~1.3 KB

  // Names the field and the bound. (port in [0, 65535], max_body_bytes >= 1 KB)
  bool Check(std::string* error) const;
};

// A random hex token of 256 bits from std::random_device (the kernel's random source).
std::string RandomToken();

// Serves `folder` until SIGINT or SIGTERM; prints the URL (with the token) and each save on
// `out`. Throws Error(kUsage) when the port cannot be bound (in use). Returns the exit code.
int ServeAnnotations(AnnotationFolder* folder, const AnnotateServerOptions& options, std::ostream& out);

}  // namespace hemiface::cli
