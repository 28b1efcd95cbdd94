#!/usr/bin/env bash
# README command 2: set up, build and run the whole test suite. Tests that need
# ../shared/data (or $HEMIFACE_DATA) report themselves skipped when it is absent.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/build.sh"
cd "$build"
ctest --output-on-failure -j2
