#!/usr/bin/env bash
# Writes the outputs a refactoring must leave byte for byte as they were, with one hemiface
# binary, into a folder; run it with the binary before and after, then `diff -r` the folders
# (summary.json differs in its timings and paths only, so it is left out):
#   the demo video measured with every measure, the default 3-D phantom (its video, landmarks
#   and truth), that phantom measured with dlib and every measure, and replayed from its true
#   landmarks.
# usage: scripts/same_outputs.sh HEMIFACE_BINARY DEMO_VIDEO OUT_DIR
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: $0 HEMIFACE_BINARY DEMO_VIDEO OUT_DIR" >&2; exit 2; }
hemiface=$1 video=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$hemiface" measure "$video" -m all --no-report --out "$work/demo" --quiet >/dev/null
"$hemiface" phantom --render 3d --out "$work/phantom" >/dev/null
"$hemiface" measure "$work/phantom/video.avi" -m all --no-report --out "$work/phantom_dlib" --quiet >/dev/null
"$hemiface" measure "$work/phantom/video.avi" --tracker replay --landmarks "$work/phantom/landmarks.csv" -m all \
  --no-report --out "$work/phantom_replay" --quiet >/dev/null
cp "$work/demo/frames.csv" "$out/demo_frames.csv"
for f in video.avi landmarks.csv truth.csv; do cp "$work/phantom/$f" "$out/phantom_$f"; done
cp "$work/phantom_dlib/frames.csv" "$out/phantom_dlib_frames.csv"
cp "$work/phantom_replay/frames.csv" "$out/phantom_replay_frames.csv"
ls -l "$out"
