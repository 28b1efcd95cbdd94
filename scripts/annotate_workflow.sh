#!/usr/bin/env bash
# The person-specific workflow of the README, end to end on a real video (docs/annotate.md):
#   select-frames --count 20 --annotate dlib  ->  annotate (the page in headless chromium, driven
#   by the browser test's script: point 48 of the first frame moved by (6, -4) px and saved)  ->
#   train --tracker dlib  ->  measure --model.
# The browser step stands in for the hand correction; it checks the mechanics, not the landmarks.
# Not in CI (30 s in Release on 2 cores, minutes under the sanitizers); the page itself is
# tested there by cli/annotate_browser.
# usage: scripts/annotate_workflow.sh [VIDEO] [OUT]
#   VIDEO  default ../shared/data/videos/talking_face.mp4 (or $HEMIFACE_DATA/videos/...)
#   OUT    default build/annotate_workflow (replaced)
# Exits 77 (skipped) with a message when the video is absent. Needs a build (scripts/build.sh).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
hemiface=$build/cli/hemiface
data=${HEMIFACE_DATA:-$root/../shared/data}
video=${1:-$data/videos/talking_face.mp4}
out=${2:-$build/annotate_workflow}
if [ ! -f "$video" ]; then
  echo "annotate_workflow: SKIPPED: the video '$video' is absent (../shared/data or \$HEMIFACE_DATA)" >&2
  exit 77
fi
[ -x "$hemiface" ] || { echo "annotate_workflow: no $hemiface; run scripts/build.sh first" >&2; exit 1; }
rm -rf "$out"
mkdir -p "$out"
step() { echo "== $*" >&2; }

step "select-frames: 20 keyframes, landmarks from the pretrained dlib tracker"
"$hemiface" select-frames "$video" --count 20 --annotate dlib --out "$out/frames"

step "annotate: the page in headless chromium moves point 48 of the first frame by (6, -4) px and saves"
"$hemiface" annotate "$out/frames" --port 0 > "$out/annotate.log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true' EXIT
url=""
for _ in $(seq 200); do
  url=$(sed -n 's/^open in a browser: //p' "$out/annotate.log")
  [ -n "$url" ] && break
  sleep 0.05
done
[ -n "$url" ] || { echo "annotate_workflow: the server printed no URL:" >&2; cat "$out/annotate.log" >&2; exit 1; }
node "$root/tests/cli/annotate_browser.js" --url "$url" --out "$out/browser" --point 48 --dx 6 --dy -4
kill -TERM "$server"
wait "$server"
trap - EXIT
cat "$out/annotate.log"
first=$(ls "$out/frames"/*.png | head -n 1)
first_pts=${first%.png}.pts
echo "point 48 (1-based .pts line 52) of $(basename "$first_pts"): $(sed -n 52p "$first_pts.orig") -> $(sed -n 52p "$first_pts")"

step "train: a dlib shape predictor of this person"
"$hemiface" train --tracker dlib --images "$out/frames" --out "$out/face.dat" | tee "$out/train.log"
grep -q "1 corrected" "$out/train.log" || { echo "annotate_workflow: train did not count the corrected frame" >&2; exit 1; }

step "measure: the video with the person-specific model"
"$hemiface" measure "$video" --model "$out/face.dat" --measure all -q --out "$out/measure"
echo "annotate_workflow: done; frames and .pts in $out/frames, screenshot $out/browser/annotate.png, model $out/face.dat, results $out/measure" >&2
