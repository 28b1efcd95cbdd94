// Integration: plots and report.html of a measure folder (written by measure, rebuilt by
// `hemiface report`), with and without gnuplot.

#include <doctest/doctest.h>

#include <filesystem>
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
  CHECK(r.output.find("report:  " + dir + "/run/report.html (4 plots, 4 thumbnails)") != std::string::npos);
  const std::string html = ReadTextFile(dir + "/run/report.html");
  const std::vector<std::string> links = Links(html);
  for (const char* plot : {"asymmetry_by_frame", "movement_by_frame", "movement_left_right", "asymmetry_vs_movement"}) {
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
  CHECK(html.find("pearson_asymmetry_movement") != std::string::npos);
  CHECK(html.find("procrustes_asym") != std::string::npos);

  // Rebuilt from the folder alone.
  std::filesystem::remove_all(dir + "/run/plots");
  std::filesystem::remove(dir + "/run/report.html");
  r = RunHemiface("report '" + dir + "/run'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(std::filesystem::exists(dir + "/run/plots/movement_left_right.svg"));
  CHECK(ReadTextFile(dir + "/run/report.html") == html);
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

TEST_CASE("report of a folder that is not a measure folder is an input error") {
  const std::string dir = hemiface::testing::FreshDir("cli_report_bad");
  ExpectOneLineError("report '" + dir + "'", 3, "no summary.json in");
  ExpectOneLineError("report", 2, "missing DIR");
}
