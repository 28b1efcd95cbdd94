#include "tests/cli/browser_test_support.h"

#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace hemiface::testing {
namespace {

std::string Chromium() {
  const char* env = std::getenv("HEMIFACE_CHROMIUM");
  return env && *env ? env : "/usr/bin/chromium";
}

CommandResult RunShell(const std::string& command) {
  CommandResult result;
  std::FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer;
  for (size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0;) result.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace

std::string ChromiumOrSkip() {
  const std::string chromium = Chromium();
  if (::access(chromium.c_str(), X_OK) != 0) {
    std::cout << "SKIPPED: this test needs chromium at '" << chromium
              << "' (scripts/setup.sh installs it; or set HEMIFACE_CHROMIUM)\n";
    std::exit(77);
  }
  REQUIRE_MESSAGE(RunShell("node --version").exit_code == 0, "node is missing (scripts/setup.sh installs nodejs)");
  return chromium;
}

CommandResult RunBrowserDriver(const std::string& script, const std::string& args) {
  return RunShell("node " + Quote(SourceDir() + "/tests/cli/" + script) + " " + args + " --chromium " + Quote(Chromium()));
}

}  // namespace hemiface::testing
