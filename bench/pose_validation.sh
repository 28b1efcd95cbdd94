#!/usr/bin/env bash
# The pose step on real video: `hemiface measure` (default dlib tracker, default pose step) on
# talking_face.mp4 and webcam_move.mp4 from ../shared/data/videos (or $HEMIFACE_DATA), then
# hemiface_pose_bench on each result: how far procrustes_asym still follows the head's turn
# (Pearson r with |pose_Ry| and with the 2-D nose-offset proxy, the asymmetry of the most-turned
# quarter of frames over the least-turned quarter), image plane against pose-corrected, all 68
# and the 51 inner points, and the pose step's time per frame. Also the default phantom's
# ground truth replayed with the pose step, against its injected asymmetry (a flat photo: see
# docs/pose.md). Asserts nothing; about 1 minute.
# usage: bench/pose_validation.sh [OUT_DIR]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup pose_validation "${1:-}"
pose_bench=$(dirname "$hemiface")/../bench/hemiface_pose_bench
[ -x "$pose_bench" ] || { echo "pose_validation: $pose_bench not built" >&2; exit 2; }
for video in talking_face.mp4 webcam_move.mp4; do
  [ -f "$data/videos/$video" ] || { echo "pose_validation: $data/videos/$video is absent (set HEMIFACE_DATA)" >&2; exit 2; }
  echo "== $video"
  "$hemiface" measure "$data/videos/$video" --out "$out/${video%.*}" --quiet --no-report --overwrite >/dev/null
  "$pose_bench" "$out/${video%.*}" | tail -n +4
done
echo "== default phantom, ground truth replayed (a 2-D warp of a photo)"
"$hemiface" phantom --out "$out/phantom" --overwrite >/dev/null
"$hemiface" measure "$out/phantom/video.avi" --tracker replay --landmarks "$out/phantom/landmarks.csv" --out "$out/phantom/truth" \
  --quiet --no-report --overwrite >/dev/null
"$pose_bench" "$out/phantom/truth" --truth "$out/phantom/truth.csv" | grep -E "injected|yaw deg"
