#!/usr/bin/env bash
# README command 1: set up, build, make the demo video from the packaged real photo and
# measure its per-frame facial asymmetry with the dlib tracker.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/build.sh" >/dev/null
video=$build/demo/demo.mp4
out=$build/demo/out
"$root/scripts/make_demo_video.sh" "$video"
echo "demo video: $video (10 s, 640x360, the face pans, zooms and rolls; its expression does not change)"
"$build/cli/hemiface" measure "$video" --out "$out" --overwrite
