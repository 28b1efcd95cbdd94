#!/usr/bin/env bash
# Installs the Debian packages (scripts/setup.sh) and builds hemiface in Release (-O3).
# usage: scripts/build.sh   (env BUILD_DIR, default: build)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/setup.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
# dlib translation units need ~1 GB each: two at a time fit any machine of this project.
cmake --build "$build" -j2
