// DIR/report.html of `hemiface batch`: the rows, per-subject plots and study.json's
// statistics on one page; its images PNGs, its links to the rows' reports resolving, the
// manifest's texts escaped, and what is missing said on the page.

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/test_support.h"

using hemiface::testing::ReadTextFile;
using hemiface::testing::RunHemiface;
using hemiface::testing::Quote;
namespace fs = std::filesystem;

namespace {

// A clip of the demo video: `seconds` long from `start` (as tests/cli/batch_command_test.cc cuts them).
void CutDemo(const std::string& path, double start, double seconds) {
  const std::string command = "ffmpeg -nostdin -y -loglevel error -ss " + std::to_string(start) + " -i " +
                              Quote(hemiface::testing::DemoVideo()) + " -t " + std::to_string(seconds) +
                              " -c:v libx264 -preset ultrafast " + Quote(path);
  REQUIRE(std::system(command.c_str()) == 0);
}

// The values of every `attribute="..."` in `html`, in order.
std::vector<std::string> Attributes(const std::string& html, const std::string& attribute) {
  std::vector<std::string> values;
  const std::string key = attribute + "=\"";
  for (size_t at = html.find(key); at != std::string::npos; at = html.find(key, at + 1)) {
    const size_t start = at + key.size();
    values.push_back(html.substr(start, html.find('"', start) - start));
  }
  return values;
}

std::string PercentDecoded(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%' && i + 2 < text.size()) {
      out += static_cast<char>(std::stoi(text.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

bool IsPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in && std::string(magic, 8) == "\x89PNG\r\n\x1a\n";
}

}  // namespace

TEST_CASE("the study report: rows, per-subject plots, statistics; its images and links resolve, the manifest's texts escaped") {
  const std::string dir = hemiface::testing::FreshDir("study_report");
  for (int k = 0; k < 4; ++k) CutDemo(dir + "/" + std::to_string(k) + ".mp4", 2.0 * k, 1.0);
  std::ofstream(dir + "/not_a_video.mp4") << "not a video";
  // A subject name with HTML's special characters, a condition with a comma and a space (both
  // in the folder names the page links to), and a row that fails.
  std::ofstream(dir + "/m.csv") << "subject,session,condition,video\n"
                                   "s1,1,rest,0.mp4\n"
                                   "s1,1,\"funny, loud\",1.mp4\n"
                                   "<b>&,1,rest,2.mp4\n"
                                   "<b>&,1,\"funny, loud\",3.mp4\n"
                                   "s3,1,rest,not_a_video.mp4\n";
  const std::string out = dir + "/study";
  const std::string batch = "batch " + Quote(dir + "/m.csv") + " --out " + Quote(out) + " --jobs 2 -m procrustes,movement";
  const auto run = RunHemiface(batch);
  INFO(run.output);
  CHECK(run.exit_code == 9);  // the failed row
  CHECK(run.output.find("report:  " + out + "/report.html (3 plots)") != std::string::npos);

  const std::string html = ReadTextFile(out + "/report.html");
  CHECK(html.find("<td>s1</td>") != std::string::npos);
  CHECK(html.find("<td>&lt;b&gt;&amp;</td>") != std::string::npos);
  CHECK(html.find("<h3>&lt;b&gt;&amp;</h3>") != std::string::npos);
  CHECK(html.find("<b>&") == std::string::npos);
  CHECK(html.find("funny, loud") != std::string::npos);
  CHECK(html.find("5 rows, 4 complete, 1 failed") != std::string::npos);
  // The failed row: in the table with its reason, and not plotted.
  CHECK(html.find("<td>failed: cannot decode") != std::string::npos);
  CHECK(html.find("<h3>s3</h3>\n<p><em>No plot: no complete video") != std::string::npos);
  CHECK(html.find("Not plotted: session 1, rest: failed (cannot decode") != std::string::npos);
  // study.json's statistics.
  for (const char* text : {"<h3>Procrustes ANOVA of object symmetry</h3>", "<th>effect</th><th>SS</th><th>df</th>",
                           "<td>individual</td>", "<td>side</td>", "<td>individual_x_side</td>", "<td>error</td>",
                           "<td>fluctuating_asymmetry</td>", "<h3>Directional asymmetry per subject</h3>", "Sign test across",
                           "<h3>Condition contrasts</h3>", "<th>Cohen's dz</th>", "serially correlated"})
    CHECK_MESSAGE(html.find(text) != std::string::npos, text);

  // Every image is a PNG file beside the page: a plot per subject with a video, and the conditions'.
  const std::vector<std::string> images = Attributes(html, "src");
  CHECK(images.size() == 3);
  for (const std::string& src : images) CHECK_MESSAGE(IsPng(out + "/" + src), src);
  // Every link to a row's report resolves (percent-encoded folder names).
  int row_reports = 0;
  for (const std::string& href : Attributes(html, "href")) {
    CHECK_MESSAGE(fs::exists(out + "/" + PercentDecoded(href)), href);
    const bool row_report = href.size() > 12 && href.compare(href.size() - 12, 12, "/report.html") == 0;
    row_reports += row_report;
    // A row's report is written while the worker tracks its next row; the row is recorded
    // complete once it is there, plots and all.
    if (row_report) {
      const std::string row_dir = out + "/" + PercentDecoded(href.substr(0, href.size() - 12));
      CHECK_MESSAGE(IsPng(row_dir + "/plots/asymmetry_by_frame.png"), row_dir);
      CHECK_MESSAGE(ReadTextFile(row_dir + "/batch_row.json").find("\"state\": \"complete\"") != std::string::npos, row_dir);
    }
  }
  CHECK(row_reports == 4);
  CHECK(html.find("href=\"%3Cb%3E%26/1_funny%2C%20loud/report.html\"") != std::string::npos);

  // Without gnuplot (a rerun: every row done before), the page says so instead of the plots.
  const auto again = RunHemiface(batch, "HEMIFACE_GNUPLOT=/nonexistent/gnuplot");
  CHECK(again.exit_code == 9);
  CHECK(again.output.find("report:  " + out + "/report.html (0 plots)") != std::string::npos);
  CHECK(again.output.find("hemiface: report: gnuplot not found") != std::string::npos);
  const std::string without = ReadTextFile(out + "/report.html");
  CHECK(Attributes(without, "src").empty());
  CHECK(without.find("<p><em>No plot: gnuplot not found") != std::string::npos);
  CHECK(without.find("<td>individual_x_side</td>") != std::string::npos);
}
