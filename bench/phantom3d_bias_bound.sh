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

# with_bias DIR SCALE OUT_CSV [jitter]: DIR/landmarks.csv plus SCALE times dlib's mean error
# over the 5 expression-free frames nearest in pose; with "jitter", also each frame's error
# less its 7-frame moving mean (frames dlib did not track are left out).
with_bias() {
  python3 - "$1" "$2" "$3" "${4:-}" <<'EOF'
import csv, sys
folder, scale, out, jitter = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4] == "jitter"
truth_rows = list(csv.DictReader(open(folder + "/truth.csv")))
truth = list(csv.DictReader(open(folder + "/landmarks.csv")))
tracked = list(csv.DictReader(open(folder + "/dlib/frames.csv")))
coordinates = [f"{a}_{i}" for a in "xy" for i in range(68)]
pose = [tuple(float(t[k]) for k in ("pitch_deg", "yaw_deg", "roll_deg")) for t in truth_rows]
errors = [{c: float(r[c]) - float(t[c]) for c in coordinates} if r["success"] == "1" else None
          for t, r in zip(truth, tracked)]
neutral = [k for k, t in enumerate(truth_rows)
           if float(t["amount_left"]) == 0 and float(t["amount_right"]) == 0 and errors[k] is not None]
if len(neutral) < 5:
    sys.exit(f"{folder}: dlib tracked fewer than 5 expression-free frames")
writer = csv.DictWriter(open(out, "w", newline=""), fieldnames=list(truth[0].keys()))
writer.writeheader()
for k, t in enumerate(truth):
    row = dict(t)
    if jitter and errors[k] is None:
        row["success"] = "0"
        writer.writerow(row)
        continue
    nearest = sorted(neutral, key=lambda j: sum((a - b) ** 2 for a, b in zip(pose[j], pose[k])))[:5]
    near = [e for e in errors[max(0, k - 3):k + 4] if e is not None]
    for c in coordinates:
        bias = sum(errors[j][c] for j in nearest) / len(nearest)
        shake = errors[k][c] - sum(e[c] for e in near) / len(near) if jitter else 0.0
        row[c] = f"{float(t[c]) + scale * bias + shake:.4f}"
    writer.writerow(row)
EOF
}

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
