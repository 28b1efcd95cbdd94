// Integration: `hemiface eval` on photos with ground truth: the real photo (its .pts is the
// dlib tracker's own output, so dlib scores near 0), a photo without a face (a miss), and the
// replay of the ground truth itself (exactly 0).

#include <doctest/doctest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "framework/io/pts_io.h"
#include "tests/support/test_support.h"

using hemiface::testing::ExpectOneLineError;
using hemiface::testing::ReadCsvColumn;
using hemiface::testing::ReadJsonFile;
using hemiface::testing::RunHemiface;

namespace {

// photo_a.jpg and photo_b.jpg (the real photo) and blank.png (grey), each with a .pts.
std::string AnnotatedFolder(const std::string& dir) {
  const std::string images = dir + "/images";
  std::filesystem::create_directories(images);
  for (const char* name : {"photo_a", "photo_b"}) {
    std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), images + "/" + name + ".jpg");
    hemiface::WritePts(images + "/" + name + ".pts", hemiface::testing::RealFace68());
  }
  cv::imwrite(images + "/blank.png", cv::Mat(300, 300, CV_8UC3, cv::Scalar(128, 128, 128)));
  hemiface::WritePts(images + "/blank.pts", hemiface::testing::RealFace68() * 0.5);
  cv::imwrite(images + "/unannotated.png", cv::Mat(50, 50, CV_8UC3, cv::Scalar(0, 0, 0)));
  return images;
}

}  // namespace

TEST_CASE("eval scores a tracker's landmarks against .pts ground truth") {
  const std::string dir = hemiface::testing::FreshDir("cli_eval");
  const std::string images = AnnotatedFolder(dir);
  auto r = RunHemiface("eval --tracker dlib --images '" + images + "' --out '" + dir + "/dlib'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("dlib on 3 annotated photos (1 without .pts skipped): 2 scored, 1 without a face") != std::string::npos);
  const nlohmann::json s = ReadJsonFile(dir + "/dlib/summary.json");
  CHECK(s["scored"] == 2);
  CHECK(s["misses"] == 1);
  CHECK(s["nme"]["mean"].get<double>() < 0.01);
  CHECK(s["failure_rate"].get<double>() == 0.0);
  CHECK(s["regions"].size() == 5);
  CHECK(s["convention"].get<std::string>().find("points 36 and 45") != std::string::npos);
  const std::vector<double> nme = ReadCsvColumn(dir + "/dlib/eval.csv", "nme");
  REQUIRE(nme.size() == 3);
  CHECK(std::isnan(nme[0]));  // blank.png, first by name: no face
  CHECK(nme[1] < 0.01);
  // The cumulative curve rises to 1 at the largest error.
  const std::vector<double> share = ReadCsvColumn(dir + "/dlib/curve.csv", "share_of_scored_faces");
  CHECK(share.back() == 1.0);
  CHECK(std::is_sorted(share.begin(), share.end()));
  CHECK(std::filesystem::exists(dir + "/dlib/plots/cumulative_error.png"));

  // Replaying the ground truth scores exactly 0, the blank photo included.
  r = RunHemiface("eval --tracker replay --landmarks '" + images + "' --images '" + images + "' --out '" + dir + "/replay'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const nlohmann::json replay = ReadJsonFile(dir + "/replay/summary.json");
  CHECK(replay["scored"] == 3);
  CHECK(replay["nme"]["max"].get<double>() == doctest::Approx(0.0).epsilon(1e-12));
}

TEST_CASE("eval refuses bad requests with one line and its exit code") {
  const std::string dir = hemiface::testing::FreshDir("cli_eval_bad");
  ExpectOneLineError("eval --out '" + dir + "/o'", 2, "missing --images");
  ExpectOneLineError("eval --images '" + dir + "/absent' --out '" + dir + "/o'", 3, "is not a folder");
  ExpectOneLineError("eval --images '" + dir + "' --out '" + dir + "/o'", 6, "has no photo with a .pts file");
  ExpectOneLineError("eval --images '" + dir + "' -m texture --out '" + dir + "/o'", 2, "unknown option '-m'");
  ExpectOneLineError("eval --images '" + dir + "' --texture-no-equalise --out '" + dir + "/o'", 2, "applies to measure 'texture'");
  const std::string images = AnnotatedFolder(dir);
  auto r = RunHemiface("eval --images '" + images + "' --out '" + dir + "/o'");
  REQUIRE(r.exit_code == 0);
  ExpectOneLineError("eval --images '" + images + "' --out '" + dir + "/o'", 5, "pass --overwrite");
}
