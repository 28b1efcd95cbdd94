// report.html of a measure run in a real browser: Debian's chromium, headless, driven by
// tests/cli/report_browser.js (Node, no npm package; the DevTools part is shared with the
// annotate test). The page must show every image (naturalWidth > 0) with no failed request,
// console error or page error. The screenshot of the whole page stays in
// build/test_output/report_browser/report.png. The same driver must fail on a report whose
// plot was deleted and on one whose script throws, naming what broke.
//
// The run is the demo video's first 3 s with every measure (all five plots, three
// thumbnails), so that the test stays cheap in the sanitizer build too, where `hemiface`
// runs instrumented (chromium is not).

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tests/cli/browser_test_support.h"
#include "tests/support/test_support.h"

using namespace hemiface;
namespace fs = std::filesystem;

namespace {

// A measure folder of the demo's first 3 s (-m all), made once per process.
const std::string& MeasuredRun() {
  static const std::string run = [] {
    const std::string dir = testing::FreshDir("report_browser_run");
    const std::string clip = dir + "/demo_3s.mp4";
    const std::string cut = "ffmpeg -nostdin -loglevel error -y -i " + testing::Quote(testing::DemoVideo()) +
                            " -t 3 -c copy " + testing::Quote(clip);
    REQUIRE_MESSAGE(std::system(cut.c_str()) == 0, cut);
    const testing::CommandResult r = testing::RunHemiface("measure " + testing::Quote(clip) + " -m all -q --out " +
                                                          testing::Quote(dir + "/run"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    return dir + "/run";
  }();
  return run;
}

// The run copied to test_output/NAME/run, for a test that damages it.
std::string CopyOfRun(const std::string& name) {
  const std::string copy = testing::FreshDir(name) + "/run";
  fs::copy(MeasuredRun(), copy, fs::copy_options::recursive);
  return copy;
}

testing::CommandResult OpenReport(const std::string& run, const std::string& out) {
  return testing::RunBrowserDriver("report_browser.js",
                                   "--url " + testing::Quote("file://" + run + "/report.html") + " --out " + testing::Quote(out));
}

}  // namespace

TEST_CASE("report.html in chromium: every image decoded, no failed request, no console or page error; a screenshot") {
  testing::ChromiumOrSkip();
  const std::string run = MeasuredRun();
  const std::string out = testing::FreshDir("report_browser");
  const testing::CommandResult browser = OpenReport(run, out);
  INFO(browser.output);
  CHECK(browser.exit_code == 0);
  CHECK(browser.output.find("report ok: every image decoded") != std::string::npos);

  const nlohmann::json result = testing::ReadJsonFile(out + "/result.json");
  CHECK(result["problems"].empty());
  int plots = 0, thumbnails = 0;
  for (const auto& image : result["images"]) {
    CAPTURE(image.dump());
    CHECK(image["width"].get<int>() > 100);
    CHECK(image["height"].get<int>() > 100);
    const std::string src = image["src"];
    plots += src.rfind("plots/", 0) == 0;
    thumbnails += src.rfind("thumbnails/", 0) == 0;
  }
  CHECK(plots == 5);
  CHECK(thumbnails >= 2);
  const std::string screenshot = testing::ReadTextFile(out + "/report.png");
  CHECK(screenshot.size() > 50000);
  CHECK(screenshot.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
}

TEST_CASE("a report whose plot was deleted fails, naming the image and the failed request") {
  testing::ChromiumOrSkip();
  const std::string run = CopyOfRun("report_browser_broken_image");
  fs::remove(run + "/plots/movement_by_frame.png");
  const testing::CommandResult browser = OpenReport(run, fs::path(run).parent_path().string() + "/browser");
  INFO(browser.output);
  CHECK(browser.exit_code == 1);
  CHECK(browser.output.find("broken image: plots/movement_by_frame.png (naturalWidth 0)") != std::string::npos);
  CHECK(browser.output.find("failed request: net::ERR_FILE_NOT_FOUND file://" + run + "/plots/movement_by_frame.png") !=
        std::string::npos);
  // Only that one.
  CHECK(browser.output.find("broken image: plots/asymmetry_by_frame.png") == std::string::npos);
}

TEST_CASE("a report whose page logs an error or throws fails, naming both") {
  testing::ChromiumOrSkip();
  const std::string run = CopyOfRun("report_browser_script_error");
  std::ofstream(run + "/report.html", std::ios::app)
      << "<script>console.error('injected by the test'); window.notAFunction();</script>\n";
  const testing::CommandResult browser = OpenReport(run, fs::path(run).parent_path().string() + "/browser");
  INFO(browser.output);
  CHECK(browser.exit_code == 1);
  CHECK(browser.output.find("console error: injected by the test") != std::string::npos);
  CHECK(browser.output.find("page error: TypeError: window.notAFunction is not a function") != std::string::npos);
}
