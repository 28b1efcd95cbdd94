#!/usr/bin/env bash
# Builds hemiface_throughput_bench (Release) and runs it on the demo video and, when present,
# on the real talking-face clip of ../shared/data.
# usage: bench/run_throughput.sh
# env:   BUILD_DIR      build folder (default: build-bench in the project root)
#        HEMIFACE_DATA  data folder (default: ../shared/data from the project root)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build-bench}
data=${HEMIFACE_DATA:-$(dirname "$root")/shared/data}
# The naive loop is slow (a few fps); 1200 frames (50 s at 24 fps) keep the run in minutes.
talking_face_frames=1200

# dlib is compiled in our translation units and runs 3-4x slower unoptimised: always Release.
# A fresh build folder skips the tests, which the benchmark does not need; an existing one
# keeps its other settings.
configure=(-DCMAKE_BUILD_TYPE=Release)
[ -f "$build/CMakeCache.txt" ] || configure+=(-DHEMIFACE_BUILD_TESTS=OFF)
cmake -S "$root" -B "$build" "${configure[@]}" >/dev/null
cmake --build "$build" -j1 --target hemiface_throughput_bench hemiface_stage_bench hemiface_shape_predictor_bench >/dev/null
bench=$build/bench/hemiface_throughput_bench

# The demo video's motion for 60 s instead of 10: start-up (the first full-frame detection,
# cold caches) would otherwise weigh on a run of under a second.
demo=$build/demo/demo_60s.mp4
[ -f "$demo" ] || "$root/scripts/make_demo_video.sh" "$demo" "" 60

echo "== demo video, 60 s (scripts/make_demo_video.sh) =="
"$bench" "$demo"
echo
"$build/bench/hemiface_stage_bench" "$demo"
echo
"$build/bench/hemiface_shape_predictor_bench"

talking_face=$data/videos/talking_face.mp4
echo
echo "== talking_face.mp4 (first $talking_face_frames frames) =="
if [ -f "$talking_face" ]; then
  "$bench" "$talking_face" --frames "$talking_face_frames"
else
  echo "SKIPPED: '$talking_face' does not exist (the real data lives in ../shared/data; set HEMIFACE_DATA to its folder)"
fi
