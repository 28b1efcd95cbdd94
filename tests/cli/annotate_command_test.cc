// `hemiface annotate`'s command line: bad input is one line with its exit code.

#include <doctest/doctest.h>

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/cli/annotate_test_support.h"
#include "tests/support/test_support.h"

using hemiface::testing::ExpectOneLineError;
using hemiface::testing::RunHemiface;

namespace {
constexpr int kUsage = 2, kInput = 3, kData = 6;
}  // namespace

TEST_CASE("annotate: a missing folder, a folder without .pts, bad options") {
  const std::string dir = hemiface::testing::FreshDir("annotate_command_bad");
  ExpectOneLineError("annotate", kUsage, "missing DIR");
  ExpectOneLineError("annotate '" + dir + "/absent'", kInput, "'" + dir + "/absent' is not a folder");
  std::ofstream(dir + "/only.png") << "an image without landmarks";
  ExpectOneLineError("annotate '" + dir + "'", kData, "has no image with a .pts file beside it (1 images without one)");
  ExpectOneLineError("annotate '" + dir + "' --port 70000", kUsage, "--port must be in [0, 65535]");
  ExpectOneLineError("annotate '" + dir + "' --port=-1", kUsage, "--port must be in [0, 65535]");
  ExpectOneLineError("annotate '" + dir + "' --prot 8000", kUsage, "did you mean '--port'?");
  const std::string folder = hemiface::testing::MakeAnnotationFolder("annotate_command_bad_record", 1);
  std::ofstream(folder + "/annotations.json") << "{not json";
  ExpectOneLineError("annotate '" + folder + "'", kData, "annotations.json' is not a valid annotations record");
}

TEST_CASE("annotate: a port in use is one line") {
  const std::string folder = hemiface::testing::MakeAnnotationFolder("annotate_command_port", 1);
  hemiface::testing::AnnotateServer first(folder);
  ExpectOneLineError("annotate '" + folder + "' --port " + std::to_string(first.port()), kUsage,
                     "cannot listen on 127.0.0.1:" + std::to_string(first.port()) + " (in use?)");
  CHECK(first.Stop(SIGTERM) == 0);
}

TEST_CASE("annotate: --open without a browser says so and serves anyway") {
  const std::string folder = hemiface::testing::MakeAnnotationFolder("annotate_command_open", 1);
  // A PATH without xdg-open.
  const std::string empty_path = hemiface::testing::FreshDir("annotate_command_open_path");
  const char* saved = std::getenv("PATH");
  const std::string saved_path = saved ? saved : "";
  setenv("PATH", empty_path.c_str(), 1);
  hemiface::testing::AnnotateServer server(folder, {"--open"});
  setenv("PATH", saved_path.c_str(), 1);
  for (int i = 0; i < 100 && server.output().find("--open:") == std::string::npos; ++i) usleep(20000);
  CHECK(server.output().find("--open: cannot run xdg-open") != std::string::npos);
  CHECK(server.Stop(SIGINT) == 0);
}

TEST_CASE("annotate --help names the options") {
  const auto result = RunHemiface("annotate --help");
  CHECK(result.exit_code == 0);
  CHECK(result.output.find("--port") != std::string::npos);
  CHECK(result.output.find("--open") != std::string::npos);
  CHECK(result.output.find("annotations.json") != std::string::npos);
}
