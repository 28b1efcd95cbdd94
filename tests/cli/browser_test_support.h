#pragma once
// Debian's chromium and node for the browser tests (cli/annotate_browser, cli/report_browser):
// where they are, and running one of the Node drivers in tests/cli/ (annotate_browser.js,
// report_browser.js; their shared part is chromium_devtools.js).

#include <string>

#include "tests/support/test_support.h"

namespace hemiface::testing {

// $HEMIFACE_CHROMIUM, else /usr/bin/chromium. When it is not there, prints a SKIPPED line
// naming it and exits 77 (CTest: skipped); when node is missing, the test fails (doctest
// REQUIRE): scripts/setup.sh installs both.
std::string ChromiumOrSkip();

// Runs `node tests/cli/SCRIPT ARGS --chromium CHROMIUM` (ARGS pasted as is) and returns its
// exit code and output (stdout and stderr together).
CommandResult RunBrowserDriver(const std::string& script, const std::string& args);

}  // namespace hemiface::testing
