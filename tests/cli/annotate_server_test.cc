// The server of `hemiface annotate`, run as the real binary: the token, path safety, body
// limits, malformed uploads, saves, and a kill during saves.

#include <doctest/doctest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "framework/io/pts_io.h"
#include "framework/training/annotation_folder.h"
#include "tests/cli/annotate_test_support.h"
#include "tests/support/test_support.h"
// After Eigen: <httplib.h> brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

using namespace hemiface;
using hemiface::testing::AnnotateServer;
namespace fs = std::filesystem;

namespace {

std::string Slurp(const std::string& path) { return testing::ReadTextFile(path); }

std::string WithToken(const AnnotateServer& server, const std::string& path) {
  return path + (path.find('?') == std::string::npos ? "?" : "&") + "token=" + server.token();
}

int Status(const httplib::Result& result) { return result ? result->status : -1; }

std::string Body(const httplib::Result& result) { return result ? result->body : ""; }

std::string Encoded(const std::string& name) {
  std::string out;
  char hex[4];
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '_' || c == '.' || c == '-') {
      out += static_cast<char>(c);
    } else {
      std::snprintf(hex, sizeof(hex), "%%%02X", c);
      out += hex;
    }
  }
  return out;
}

Points Shifted(Points p, int index, double dx, double dy) {
  p(index, 0) += dx;
  p(index, 1) += dy;
  return p;
}

}  // namespace

TEST_CASE("annotate: prints where it listens; every request needs the token, else 403") {
  const std::string dir = testing::MakeAnnotationFolder("annotate_server_token", 2);
  AnnotateServer server(dir);
  CHECK(server.output().find("hemiface annotate: 2 images with .pts in ") != std::string::npos);
  CHECK(server.output().find("listening on 127.0.0.1:" + std::to_string(server.port()) + " only") != std::string::npos);
  CHECK(server.token().size() == 64);
  httplib::Client client("127.0.0.1", server.port());
  for (const std::string path : {"/", "/annotate.js", "/api/images", "/api/scheme", "/api/points?name=image_00.jpg",
                                 "/api/image?name=image_00.jpg", "/favicon.ico", "/nothing"}) {
    CAPTURE(path);
    CHECK(Status(client.Get(path)) == 403);
    const std::string wrong = path + (path.find('?') == std::string::npos ? "?" : "&") + "token=" + std::string(64, '0');
    CHECK(Status(client.Get(wrong)) == 403);
    CHECK(Status(client.Get(path + (path.find('?') == std::string::npos ? "?" : "&") + "token=" + server.token().substr(1))) == 403);
  }
  const std::string before = Slurp(dir + "/image_00.pts");
  CHECK(Status(client.Post("/api/save?name=image_00.jpg", Slurp(dir + "/image_01.pts"), "text/plain")) == 403);
  CHECK(Slurp(dir + "/image_00.pts") == before);

  // With the token: the page, the scheme, the list, an image, its points.
  const auto page = client.Get(WithToken(server, "/"));
  REQUIRE(Status(page) == 200);
  CHECK(Body(page).find("annotate.js?token=" + server.token()) != std::string::npos);
  CHECK(page->get_header_value("Cache-Control") == "no-store");
  CHECK(Status(client.Get(WithToken(server, "/annotate.js"))) == 200);
  CHECK(Status(client.Get(WithToken(server, "/annotate.css"))) == 200);
  const nlohmann::json scheme = nlohmann::json::parse(Body(client.Get(WithToken(server, "/api/scheme"))));
  CHECK(scheme["num_points"] == 68);
  CHECK(scheme["pairs"].size() == 29);
  CHECK(scheme["midline"].size() == 10);
  // Points 36-41 are the subject's right eye: 36 pairs with 45 as its right point.
  bool found = false;
  for (const auto& pair : scheme["pairs"]) found |= pair["right"] == 36 && pair["left"] == 45;
  CHECK(found);
  const nlohmann::json images = nlohmann::json::parse(Body(client.Get(WithToken(server, "/api/images"))));
  REQUIRE(images["images"].size() == 2);
  CHECK(images["images"][0]["name"] == "image_00.jpg");
  CHECK(images["images"][0]["review"].is_null());
  const auto image = client.Get(WithToken(server, "/api/image?name=image_00.jpg"));
  REQUIRE(Status(image) == 200);
  CHECK(image->get_header_value("Content-Type") == "image/jpeg");
  CHECK(Body(image) == Slurp(testing::GraceHopperPhoto()));
  const nlohmann::json points = nlohmann::json::parse(Body(client.Get(WithToken(server, "/api/points?name=image_01.jpg"))));
  CHECK(points["points"].size() == 68);
  CHECK(points["points"][48][0].get<double>() == testing::RealFace68()(48, 0) + 1);  // image_01 shifted by 1 px
  // The token as a header works too.
  CHECK(Status(client.Get("/api/scheme", {{"X-Hemiface-Token", server.token()}})) == 200);
  // Another Host (a page on a rebinding domain) gets 403 even with the token.
  CHECK(Status(client.Get(WithToken(server, "/api/scheme"), {{"Host", "attacker.example:" + std::to_string(server.port())}})) == 403);
  CHECK(server.Stop(SIGINT) == 0);
  CHECK(server.output().find("stopped (SIGINT); 0 saves") != std::string::npos);
}

TEST_CASE("annotate: SIGTERM or SIGINT at once after the URL line stops the server") {
  // The URL is printed before the server starts listening; a signal in between used to be
  // lost (httplib's stop() does nothing before listen) and the server listened on forever.
  const std::string dir = testing::MakeAnnotationFolder("annotate_quick_stop", 1);
  for (int round = 0; round < 20; ++round) {
    CAPTURE(round);
    testing::AnnotateServer server(dir);
    const int signal = round % 2 == 0 ? SIGTERM : SIGINT;
    const int code = server.Stop(signal);
    CHECK(code == 0);
    if (code != 0) break;
  }
}

TEST_CASE("annotate: '..', absolute paths, symlinks out and unknown names are refused; nothing outside is read or written") {
  const std::string dir = testing::MakeAnnotationFolder("annotate_server_paths", 1);
  const std::string outside = testing::FreshDir("annotate_server_paths_outside");
  std::ofstream(outside + "/secret.pts") << "version: 1\nn_points: 68\n{\n}\n";
  WritePts(outside + "/victim.pts", testing::RealFace68());
  fs::copy_file(testing::GraceHopperPhoto(), outside + "/victim.jpg");
  // An image and a .pts inside the folder that are symlinks to files outside it.
  fs::create_symlink(outside + "/victim.jpg", dir + "/linked.jpg");
  fs::create_symlink(outside + "/victim.pts", dir + "/linked.pts");
  const std::string victim_before = Slurp(outside + "/victim.pts");
  AnnotateServer server(dir);
  httplib::Client client("127.0.0.1", server.port());
  const std::string valid = PtsText(testing::RealFace68());
  for (const std::string& name : std::vector<std::string>{"../annotate_server_paths_outside/victim.jpg", "../../etc/passwd", outside + "/victim.jpg",
                                 "/etc/passwd", "linked.jpg", "sub/../../x.jpg"}) {
    CAPTURE(name);
    for (const std::string endpoint : {"/api/image", "/api/points"}) {
      const auto result = client.Get(WithToken(server, endpoint + "?name=" + Encoded(name)));
      CHECK(Status(result) == 400);
      CHECK(Body(result).find("refused") != std::string::npos);
    }
    const auto saved = client.Post(WithToken(server, "/api/save?name=" + Encoded(name)), valid, "text/plain");
    CHECK(Status(saved) == 400);
    CHECK(Body(saved).find("refused") != std::string::npos);
  }
  CHECK(Status(client.Get(WithToken(server, "/api/image?name=nothing.jpg"))) == 404);
  CHECK(Status(client.Get(WithToken(server, "/api/image"))) == 400);  // no name
  // A raw '..' in the URL path reaches no file either.
  CHECK(Status(client.Get(WithToken(server, "/../annotate_server_paths_outside/victim.pts"))) >= 400);
  CHECK(Slurp(outside + "/victim.pts") == victim_before);
  CHECK(!fs::exists(outside + "/victim.pts.orig"));
  CHECK(fs::is_symlink(dir + "/linked.pts"));
}

TEST_CASE("annotate: a too-large or malformed save is refused and the file stays as it was") {
  const std::string dir = testing::MakeAnnotationFolder("annotate_server_bad_save", 1);
  const std::string before = Slurp(dir + "/image_00.pts");
  AnnotateServer server(dir);
  httplib::Client client("127.0.0.1", server.port());
  const std::string url = WithToken(server, "/api/save?name=image_00.jpg");

  // 100 KB: above the 64 KB limit (a 68-point .pts is ~1.3 KB).
  std::string huge = PtsText(Shifted(testing::RealFace68(), 48, 1, 0));
  huge += std::string(100 * 1024, ' ');
  CHECK(Status(client.Post(url, huge, "text/plain")) == 413);

  struct Case {
    std::string body, message;
  };
  for (const Case& c : {Case{"", "no points"}, Case{"hello world", "expected two finite numbers"},
                        Case{PtsText(testing::RealFace68().topRows(60)), "60 points; the scheme has 68"},
                        Case{"version: 1\nn_points: 68\n{\n1 2\n", "missing closing '}'"},
                        Case{"{\n1 inf\n}\n", "expected two finite numbers"}}) {
    CAPTURE(c.body);
    const auto result = client.Post(url, c.body, "text/plain");
    CHECK(Status(result) == 400);
    const nlohmann::json body = nlohmann::json::parse(Body(result), nullptr, false);
    REQUIRE(body.is_object());
    CHECK(body["error"].get<std::string>().find("the uploaded image_00.pts") != std::string::npos);
    CHECK(body["error"].get<std::string>().find(c.message) != std::string::npos);
  }
  CHECK(Slurp(dir + "/image_00.pts") == before);
  CHECK(!fs::exists(dir + "/image_00.pts.orig"));
  CHECK(!fs::exists(dir + "/annotations.json"));

  // A valid save then goes through: new .pts, the original kept, the review recorded.
  const Points moved = Shifted(testing::RealFace68(), 48, 2.5, -1.25);
  const auto result = client.Post(url, PtsText(moved), "text/plain");
  REQUIRE(Status(result) == 200);
  const nlohmann::json saved = nlohmann::json::parse(Body(result));
  CHECK(saved["moved_points"] == 1);
  CHECK(saved["original_kept"] == true);
  CHECK(ReadPts(dir + "/image_00.pts", 68).isApprox(moved));
  CHECK(Slurp(dir + "/image_00.pts.orig") == before);
  CHECK(ReadReviewRecords(dir).at("image_00.jpg").moved_points == 1);
  CHECK(server.Stop(SIGTERM) == 0);
  CHECK(server.output().find("saved image_00.pts: 1 point moved from the original, 1 by this save (original kept as image_00.pts.orig)") !=
        std::string::npos);
  CHECK(server.output().find("stopped (SIGTERM); 1 saves") != std::string::npos);
}

TEST_CASE("annotate: killed (SIGKILL) during a stream of saves, the .pts is the old or a new one, never partial") {
  const std::string dir = testing::MakeAnnotationFolder("annotate_server_kill", 1);
  const std::string pts = dir + "/image_00.pts";
  const Points original = testing::RealFace68();
  // Save k moves point 48 by k/8 px: the file on disk says which save it is.
  auto content = [&](int k) { return Shifted(original, 48, k / 8.0, 0); };
  std::mt19937 random(17);
  int last_saved = 0;
  int interrupted_requests = 0;
  for (int round = 0; round < 6; ++round) {
    CAPTURE(round);
    AnnotateServer server(dir);
    std::atomic<int> sent{last_saved}, acknowledged{last_saved};
    std::atomic<bool> failed{false};
    std::thread saver([&] {
      httplib::Client client("127.0.0.1", server.port());
      for (int k = last_saved + 1;; ++k) {
        sent = k;
        const auto result = client.Post(WithToken(server, "/api/save?name=image_00.jpg"), PtsText(content(k)), "text/plain");
        if (!result || result->status != 200) {
          failed = true;
          return;
        }
        acknowledged = k;
      }
    });
    // Let some saves through, then kill at a random moment.
    while (acknowledged < last_saved + 5 && !failed) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (failed) {
      saver.join();
      FAIL("a save failed before the kill: " << server.output());
    }
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 30000)(random)));
    server.Stop(SIGKILL);
    saver.join();
    CHECK(failed);
    if (sent > acknowledged) ++interrupted_requests;

    const Points on_disk = ReadPts(pts, 68);  // throws on a partial file
    const double k = (on_disk(48, 0) - original(48, 0)) * 8.0;
    CHECK(k == doctest::Approx(std::round(k)).epsilon(1e-9));
    CHECK(k >= acknowledged);  // every acknowledged save is on disk
    CHECK(k <= sent);
    CHECK(on_disk.isApprox(content(static_cast<int>(std::round(k)))));
    CHECK(ReadPts(pts + ".orig", 68).isApprox(original));
    CHECK_NOTHROW(ReadReviewRecords(dir));
    last_saved = static_cast<int>(std::round(k));
  }
  // Most kills land inside a request (the saver always has one in flight).
  CHECK(interrupted_requests >= 3);
  // A new server removes what a killed save left behind.
  AnnotateServer server(dir);
  CHECK(server.Stop(SIGTERM) == 0);
  for (const auto& entry : fs::directory_iterator(dir))
    CHECK(entry.path().filename().string().rfind(".hemiface-save-", 0) != 0);
}
