// The page of `hemiface annotate` in a real browser: Debian's chromium, headless, driven over
// the DevTools protocol by tests/cli/annotate_browser.js (Node, no npm package). It drags
// point 48 (the subject's right mouth corner) of the first image by (6, -4) image pixels and
// saves; here the .pts on disk must have moved by that (+-0.5 px) and nothing else changed.
// The screenshot it takes stays in build/test_output/annotate_browser/annotate.png (the
// README's and docs/annotate.md's docs/images/annotate.png is a copy of it).

#include <doctest/doctest.h>

#include <signal.h>

#include <filesystem>

#include "framework/io/pts_io.h"
#include "framework/training/annotation_folder.h"
#include "tests/cli/annotate_test_support.h"
#include "tests/cli/browser_test_support.h"
#include "tests/support/test_support.h"

using namespace hemiface;
namespace fs = std::filesystem;

TEST_CASE("annotate in chromium: drag point 48 by (6, -4) px, save; the .pts on disk moved by that, nothing else") {
  testing::ChromiumOrSkip();
  const std::string dir = testing::MakeAnnotationFolder("annotate_browser_images", 2);
  const std::string out = testing::FreshDir("annotate_browser");
  const Points first_before = ReadPts(dir + "/image_00.pts", 68);
  const std::string second_before = testing::ReadTextFile(dir + "/image_01.pts");

  testing::AnnotateServer server(dir);
  const testing::CommandResult browser = testing::RunBrowserDriver(
      "annotate_browser.js", "--url " + testing::Quote(server.url()) + " --out " + testing::Quote(out) +
                                 " --point 48 --dx 6 --dy -4 --check-unload");
  INFO(browser.output);
  CHECK(browser.exit_code == 0);
  CHECK(server.Stop(SIGTERM) == 0);
  INFO(server.output());

  const Points first_after = ReadPts(dir + "/image_00.pts", 68);
  CHECK(std::abs(first_after(48, 0) - first_before(48, 0) - 6) <= 0.5);
  CHECK(std::abs(first_after(48, 1) - first_before(48, 1) + 4) <= 0.5);
  for (int i = 0; i < 68; ++i) {
    if (i == 48) continue;
    CAPTURE(i);
    CHECK(std::abs(first_after(i, 0) - first_before(i, 0)) < 1e-9);
    CHECK(std::abs(first_after(i, 1) - first_before(i, 1)) < 1e-9);
  }
  CHECK(ReadPts(dir + "/image_00.pts.orig", 68).isApprox(first_before));
  const auto records = ReadReviewRecords(dir);
  REQUIRE(records.count("image_00.jpg") == 1);
  CHECK(records.at("image_00.jpg").moved_points == 1);
  CHECK(records.at("image_00.jpg").saves == 1);
  // The second image was changed in the page but not saved: its file is as it was.
  CHECK(testing::ReadTextFile(dir + "/image_01.pts") == second_before);
  CHECK(records.count("image_01.jpg") == 0);
  CHECK(server.output().find("saved image_00.pts: 1 point moved from the original") != std::string::npos);

  const std::string screenshot = testing::ReadTextFile(out + "/annotate.png");
  CHECK(screenshot.size() > 10000);
  CHECK(screenshot.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
}
