#!/usr/bin/env bash
# Issue 18: how much of the phantoms' lost slope the tracker's error on the neutral face alone
# explains. For each 2-D phantom of bench/phantom_validation.sh (the default script on Grace
# Hopper and on six near-frontal faces68 photos), the pretrained dlib model's error on the
# neutral segment (segment 0: its mean, point by point, against the truth) is added to every
# frame's true landmarks, at its size and at half of it, and the result is replayed. That is
# a tracker that follows every expression exactly but keeps the pretrained model's error on
# this face. A third set adds dlib's frame-to-frame jitter too: each frame's error less the
# mean error of the 7 frames about it. What dlib loses beyond that is its slow error, which
# follows the expressions: the pull toward symmetry. Prints per phantom the Pearson
# correlation and least-squares slope of procrustes_asym on injected_asym for the truth, dlib
# and the three bounds, with the slope as a share of the truth's. Then, for dlib at the smiles'
# peaks (amount >= 0.8), how much of a smiling mouth corner's movement it finds (the projection
# of its corner's movement from its own neutral-segment mean onto the true movement, as a
# share of that) in the smile of both sides and in the one-sided smiles, and how far the still
# corner of a one-sided smile moves along the mirror image of that movement (the pull toward
# symmetry; 0 for a tracker without it). Both also for smiles of both sides, the left and the
# right rendered in 3-D on Grace Hopper (`phantom --render 3d`, frontal). Asserts nothing.
# usage: bench/phantom_bias_bound.sh [OUT_DIR]      (about 2 minutes on 2 cores)
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
source "$(dirname "${BASH_SOURCE[0]}")/bias_bound_rows.sh"
cli_bench_setup phantom_bias_bound "${1:-}"

bias_bound_neutral=segment0  # bench/bias_bound_rows.sh's with_bias

# measured DIR NAME ARGS...: the phantom's video measured with ARGS into DIR/NAME.
measured() {
  local dir=$1 name=$2
  shift 2
  "$hemiface" measure "$dir/video.avi" "$@" --pose-correction none --out "$dir/$name" --quiet --no-report --overwrite >/dev/null
}

# corners NAME DIR: the corner figures of the header for dlib.
corners() {
  python3 - "$1" "$2" <<'EOF'
import csv, sys
name, folder = sys.argv[1], sys.argv[2]
truth = list(csv.DictReader(open(folder + "/truth.csv")))
landmarks = list(csv.DictReader(open(folder + "/landmarks.csv")))
tracked = list(csv.DictReader(open(folder + "/dlib/frames.csv")))
def point(row, i):
    return float(row[f"x_{i}"]), float(row[f"y_{i}"])
neutral = [r for t, r in zip(truth, tracked) if t["segment"] == "0" and r["success"] == "1"]
if not neutral:
    sys.exit(f"{folder}: dlib found no face on the neutral segment")
reference = {i: tuple(sum(point(r, i)[a] for r in neutral) / len(neutral) for a in (0, 1)) for i in (48, 54)}
start = landmarks[0]
found = {"both": [], "one": []}
pull = []
for t, g, r in zip(truth, landmarks, tracked):
    if r["success"] != "1" or t["expression"] != "smile":
        continue
    for corner, other, amount in ((54, 48, float(t["amount_left"])), (48, 54, float(t["amount_right"]))):
        if amount < 0.8:
            continue
        tx, ty = point(g, corner)[0] - point(start, corner)[0], point(g, corner)[1] - point(start, corner)[1]
        norm = tx * tx + ty * ty
        mx, my = point(r, corner)[0] - reference[corner][0], point(r, corner)[1] - reference[corner][1]
        found["both" if t["side"] == "both" else "one"].append((mx * tx + my * ty) / norm)
        if t["side"] != "both":
            sx, sy = point(r, other)[0] - reference[other][0], point(r, other)[1] - reference[other][1]
            pull.append((-sx * tx + sy * ty) / norm)
mean = lambda v: sum(v) / len(v) if v else float("nan")
print(f"{name:<20} {mean(found['both']):<22.2f} {mean(found['one']):<22.2f} {mean(pull):+.2f}")
EOF
}

echo "Pearson, slope (share of the truth's) of procrustes_asym on injected_asym; the bounds are the truth plus:"
echo "  neutral error: dlib's mean error on the neutral segment; half: half of it; + jitter: also dlib's frame-to-frame jitter"
bias_bound_header
"$hemiface" phantom --out "$out/grace_hopper" --overwrite >/dev/null
bias_bound_row grace_hopper "$out/grace_hopper"
names=(grace_hopper)
if [ -d "$data/faces68/train" ]; then
  for photo in "${phantom_photos[@]}"; do
    "$hemiface" phantom --image "$data/faces68/train/$photo.jpg" --landmarks "$data/faces68/train/$photo.pts" \
      --out "$out/$photo" --overwrite >/dev/null
    bias_bound_row "$photo" "$out/$photo"
    names+=("$photo")
  done
else
  echo "SKIPPED the faces68 phantoms: $data/faces68/train is absent"
fi
# Smiles of both sides, the left and the right rendered in 3-D (the face mesh's mouthSmile,
# the head frontal), whose cheeks and folds move with the mouth as a real smile's do.
smiles3d="$out/grace_hopper_3d_smiles"
mkdir -p "$smiles3d"
printf 'fps 25\n1.0 neutral\n2.0 smile side=both amount=1\n2.0 smile side=left amount=1\n2.0 smile side=right amount=1\n' \
  >"$smiles3d.txt"
"$hemiface" phantom --render 3d --script "$smiles3d.txt" --out "$smiles3d" --overwrite >/dev/null
bias_bound_row grace_hopper_3d_smiles "$smiles3d"
names+=(grace_hopper_3d_smiles)
echo
echo "dlib at the smiles' peaks: share of a smiling corner's movement found; the still corner's movement toward symmetry"
printf '%-20s %-22s %-22s %s\n' phantom "found, both sides" "found, one side" "still corner"
for name in "${names[@]}"; do corners "$name" "$out/$name"; done
echo "(grace_hopper_3d_smiles: smiles of both sides, the left and the right rendered in 3-D, frontal, 7 s)"
