// Integration: plots and report.html of a measure folder (written by measure, rebuilt by
// `hemiface report`), with and without gnuplot.

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/videoio.hpp>
#include <regex>

#include "tests/support/test_support.h"

using hemiface::testing::ExpectOneLineError;
using hemiface::testing::ReadTextFile;
using hemiface::testing::RunHemiface;

namespace {

std::string Demo() { return "'" + hemiface::testing::DemoVideo() + "'"; }

// Every src="..." and href="..." of the report.
std::vector<std::string> Links(const std::string& html) {
  std::vector<std::string> links;
  const std::regex link("(src|href)=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator(); ++it)
    links.push_back((*it)[2].str());
  return links;
}

}  // namespace

TEST_CASE("measure writes the plots and a report whose every file exists; report rebuilds them") {
  const std::string dir = hemiface::testing::FreshDir("cli_report");
  auto r = RunHemiface("measure " + Demo() + " -m all -q --out '" + dir + "/run'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("report:  " + dir + "/run/report.html (5 plots, 4 thumbnails)") != std::string::npos);
  const std::string html = ReadTextFile(dir + "/run/report.html");
  CHECK(html.find("<h2>Head pose</h2>") != std::string::npos);
  CHECK(html.find("measures the face as seen from the front") != std::string::npos);
  CHECK(html.find("removed (<code>--tracker-bias</code>)</td><td>dlib68 (measured on ") !=
        std::string::npos);
  const std::vector<std::string> links = Links(html);
  for (const char* plot : {"asymmetry_by_frame", "movement_by_frame", "movement_left_right", "asymmetry_vs_movement",
                           "head_pose_by_frame"}) {
    CAPTURE(plot);
    CHECK(std::find(links.begin(), links.end(), std::string("plots/") + plot + ".png") != links.end());
    CHECK(std::find(links.begin(), links.end(), std::string("plots/") + plot + ".svg") != links.end());
    CHECK(std::filesystem::file_size(dir + "/run/plots/" + plot + ".png") > 1000);
  }
  int thumbnails = 0;
  for (const std::string& link : links) {
    CAPTURE(link);
    CHECK(std::filesystem::exists(dir + "/run/" + link));
    thumbnails += link.rfind("thumbnails/", 0) == 0;
  }
  CHECK(thumbnails == 4);
  // The plots are drawn in one gnuplot process; each must be what its script draws alone
  // (a y2 axis and a square aspect ratio once carried over into the plots after theirs).
  const std::string alone = dir + "/plots_alone";
  std::filesystem::copy(dir + "/run/plots", alone);
  for (const std::string plot : {"asymmetry_by_frame", "movement_by_frame", "movement_left_right", "asymmetry_vs_movement",
                                 "head_pose_by_frame"}) {
    CAPTURE(plot);
    const std::string command = "cd '" + alone + "' && gnuplot " + plot + ".gp";
    REQUIRE(std::system(command.c_str()) == 0);
    CHECK(ReadTextFile(alone + "/" + plot + ".png") == ReadTextFile(dir + "/run/plots/" + plot + ".png"));
  }
  CHECK(html.find("pearson_asymmetry_movement") != std::string::npos);
  CHECK(html.find("procrustes_asym") != std::string::npos);

  // Rebuilt from the folder alone, the thumbnails from the input decoded again: the same as
  // those measure cut from the frames as they went by.
  std::map<std::string, std::string> thumbnail_files;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/run/thumbnails"))
    thumbnail_files[entry.path().filename().string()] = ReadTextFile(entry.path().string());
  CHECK(thumbnail_files.size() == 4);
  std::filesystem::remove_all(dir + "/run/plots");
  std::filesystem::remove_all(dir + "/run/thumbnails");
  std::filesystem::remove(dir + "/run/report.html");
  r = RunHemiface("report '" + dir + "/run'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(std::filesystem::exists(dir + "/run/plots/movement_left_right.svg"));
  CHECK(ReadTextFile(dir + "/run/report.html") == html);
  for (const auto& [name, bytes] : thumbnail_files) {
    CAPTURE(name);
    CHECK(ReadTextFile(dir + "/run/thumbnails/" + name) == bytes);
  }
}

TEST_CASE("without gnuplot the report says so and names no plot") {
  const std::string dir = hemiface::testing::FreshDir("cli_report_no_gnuplot");
  auto r = RunHemiface("measure " + Demo() + " -q --no-report --out '" + dir + "/run'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK_FALSE(std::filesystem::exists(dir + "/run/report.html"));
  r = RunHemiface("report '" + dir + "/run'", "HEMIFACE_GNUPLOT=/nonexistent/gnuplot");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("hemiface: report: gnuplot not found (install gnuplot-nox, or set HEMIFACE_GNUPLOT): no plots") !=
        std::string::npos);
  const std::string html = ReadTextFile(dir + "/run/report.html");
  CHECK(html.find("gnuplot not found") != std::string::npos);
  for (const std::string& link : Links(html)) CHECK(link.rfind("plots/", 0) != 0);
  CHECK_FALSE(std::filesystem::exists(dir + "/run/plots/asymmetry_by_frame.png"));
}

TEST_CASE("--overlay writes the input with landmarks coloured by side") {
  const std::string dir = hemiface::testing::FreshDir("cli_overlay");
  auto r = RunHemiface("measure " + Demo() + " -q --no-report --overlay '" + dir + "/overlay.mp4' --out '" + dir + "/run'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("overlay: " + dir + "/overlay.mp4 (250 frames)") != std::string::npos);
  const std::vector<hemiface::Points> landmarks = hemiface::testing::ReadFrameLandmarks(dir + "/run/frames.csv");
  cv::VideoCapture video(dir + "/overlay.mp4", cv::CAP_FFMPEG);
  REQUIRE(video.isOpened());
  cv::Mat image;
  int frames = 0, blue_left = 0, orange_right = 0, checked = 0;
  while (video.read(image)) {
    if (frames % 25 == 0 && landmarks[static_cast<size_t>(frames)].rows() == 68) {
      // Point 45 is on the subject's left (blue dot), 36 on the right (orange dot).
      const hemiface::Points& p = landmarks[static_cast<size_t>(frames)];
      const cv::Vec3b left = image.at<cv::Vec3b>(static_cast<int>(std::lround(p(45, 1))), static_cast<int>(std::lround(p(45, 0))));
      const cv::Vec3b right = image.at<cv::Vec3b>(static_cast<int>(std::lround(p(36, 1))), static_cast<int>(std::lround(p(36, 0))));
      blue_left += left[0] > left[2] + 60;
      orange_right += right[2] > right[0] + 60;
      ++checked;
    }
    ++frames;
  }
  CHECK(frames == 250);
  CHECK(checked == 10);
  CHECK(blue_left == checked);
  CHECK(orange_right == checked);
  ExpectOneLineError("measure " + Demo() + " -q --overlay '" + dir + "/absent/o.mp4' --out '" + dir + "/run2'", 5,
                     "--overlay: folder");
}

TEST_CASE("report of a folder that is not a measure folder is an input error") {
  const std::string dir = hemiface::testing::FreshDir("cli_report_bad");
  ExpectOneLineError("report '" + dir + "'", 3, "no summary.json in");
  ExpectOneLineError("report", 2, "missing DIR");
}

TEST_CASE("a plot gnuplot fails on is named; the others are drawn (all in one gnuplot run, then one by one)") {
  const std::string dir = hemiface::testing::FreshDir("cli_report_failing_plot");
  auto r = RunHemiface("measure " + Demo() + " -q --no-report -m procrustes,movement --out '" + dir + "/run'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  // A gnuplot that refuses one script and runs the real one on the rest.
  const std::string wrapper = dir + "/gnuplot";
  {
    std::ofstream out(wrapper);
    out << "#!/bin/sh\nfor a; do [ \"$a\" = movement_by_frame.gp ] && exit 1; done\nexec gnuplot \"$@\"\n";
  }
  std::filesystem::permissions(wrapper, std::filesystem::perms::owner_all);
  r = RunHemiface("report '" + dir + "/run'", "HEMIFACE_GNUPLOT='" + wrapper + "'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("gnuplot failed on movement_by_frame.gp (see ") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/run/plots/movement_by_frame.png"));
  CHECK(std::filesystem::exists(dir + "/run/plots/movement_by_frame.log"));
  for (const char* drawn : {"asymmetry_by_frame", "movement_left_right", "head_pose_by_frame"}) {
    CHECK(std::filesystem::exists(dir + "/run/plots/" + std::string(drawn) + ".png"));
    CHECK(std::filesystem::exists(dir + "/run/plots/" + std::string(drawn) + ".svg"));
    CHECK_FALSE(std::filesystem::exists(dir + "/run/plots/" + std::string(drawn) + ".log"));
  }
  CHECK_FALSE(std::filesystem::exists(dir + "/run/plots/gnuplot.log"));
}
