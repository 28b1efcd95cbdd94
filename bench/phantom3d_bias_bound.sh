#!/usr/bin/env bash
# Issue 18: bench/phantom_bias_bound.sh's bounds on the default 3-D phantoms, the ones the
# issue's acceptance names (`hemiface phantom --render 3d`: the head turns to +-30 deg of yaw
# and +-15 of pitch; a left smile and a right brow raise at 0 and at 20 deg of yaw, a left eye
# closing at -20), on Grace Hopper and on the six faces68 photos of bench/cli_bench.sh, each
# measured with the default pose step (pose-corrected procrustes_asym, as the acceptance
# reads them). The head turns, so the pretrained model's error on the neutral face is not one
# constant: for each frame the bound adds the pretrained model's mean error (dlib's landmarks
# less the truth, in the image) over the 5 expression-free frames nearest to it in pose (the
# true pitch, yaw and roll; the neutral segment and the turns), at its size and at half of
# it, to the frame's true landmarks, and the result is replayed. That is a tracker that keeps
# the pretrained model's error on this face at each pose and follows every expression
# exactly. A third set adds dlib's frame-to-frame jitter too: each frame's error less the mean
# error of the 7 frames about it. Prints per phantom the Pearson correlation and
# least-squares slope of procrustes_asym on injected_asym for the truth, dlib and the three
# bounds, with the slope as a share of the truth's. Asserts nothing.
# usage: bench/phantom3d_bias_bound.sh [OUT_DIR]      (about 10 minutes on 2 cores)
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
source "$(dirname "${BASH_SOURCE[0]}")/bias_bound_rows.sh"
cli_bench_setup phantom3d_bias_bound "${1:-}"

bias_bound_neutral=nearest_pose  # bench/bias_bound_rows.sh's with_bias

# measured DIR NAME ARGS...: the phantom's video measured with ARGS (default pose step) into DIR/NAME.
measured() {
  local dir=$1 name=$2
  shift 2
  "$hemiface" measure "$dir/video.avi" "$@" --out "$dir/$name" --quiet --no-report --overwrite >/dev/null
}

echo "Default 3-D phantoms, default pose step. Pearson, slope (share of the truth's) of procrustes_asym on injected_asym;"
echo "the bounds are the truth plus: neutral error: dlib's mean error over the 5 expression-free frames nearest in pose;"
echo "half: half of it; + jitter: also dlib's frame-to-frame jitter"
bias_bound_header
"$hemiface" phantom --render 3d --out "$out/grace_hopper" --overwrite >/dev/null
bias_bound_row grace_hopper "$out/grace_hopper"
if [ -d "$data/faces68/train" ]; then
  for photo in "${phantom_photos[@]}"; do
    "$hemiface" phantom --render 3d --image "$data/faces68/train/$photo.jpg" --landmarks "$data/faces68/train/$photo.pts" \
      --out "$out/$photo" --overwrite >/dev/null
    bias_bound_row "$photo" "$out/$photo"
  done
else
  echo "SKIPPED the faces68 phantoms: $data/faces68/train is absent"
fi
