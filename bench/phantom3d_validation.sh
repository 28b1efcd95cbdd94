#!/usr/bin/env bash
# The 3-D phantom (issue 16's acceptance): the default 3-D script (`hemiface phantom --render
# 3d`: the head turns to +-30 deg of yaw and +-15 of pitch; a left smile and a right brow raise
# at 0 and at 20 deg of yaw; a left eye closing at -20 deg) on the Grace Hopper photo, measured
#   truth     its ground-truth landmarks replayed (the pose step fits them; landmarks.csv also
#             holds the true pose, which the replay compares with the fit)
#   dlib      the pretrained dlib model
#   personal  a dlib model trained on 20 evenly spaced frames annotated with the truth
#   personal_augmented  the same frames, trained with --augment asymmetric --augment-count 6
#             (their mirrors and 6 one-sided 3-D deformations of each, with blendshapes the
#             phantom does not use; needs ../shared/data/face3d)
#             (select-frames --rule even --annotate replay, then train --tracker dlib)
# each with the default pose step (pose-corrected procrustes_asym) and on the 51 inner points;
# then the same script on the near-frontal faces68 photos of bench/phantom_validation.sh (from
# their annotated landmarks), truth and pretrained dlib only.
# Prints per row: frames with a face, the pose's mean absolute error against the truth (deg:
# pitch, yaw, roll), Pearson r and slope of procrustes_asym (corrected) and of
# procrustes_asym_image against injected_asym, and over the neutral frames of the turns (no
# expression injected) the range (max - min) of both. Then the renderer's speed
# (hemiface_phantom3d_bench). Asserts nothing.
# usage: bench/phantom3d_validation.sh [OUT_DIR]
# env:   BUILD_DIR  build folder with cli/hemiface (default: build in the project root)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup phantom3d_validation "${1:-}"
inner=brows,eyes,nose,mouth
ph="$out/grace_hopper_3d"
"$hemiface" phantom --render 3d --out "$ph" --overwrite >/dev/null

# measured NAME ARGS...: measure the phantom (all points) into NAME and, replaying those
# landmarks, the 51 inner points into NAME_inner.
measured() {
  local name=$1
  shift
  "$hemiface" measure "$ph/video.avi" "$@" --out "$ph/$name" --quiet --no-report --overwrite >/dev/null || true
  "$hemiface" measure "$ph/video.avi" --tracker replay --landmarks "$ph/$name/frames.csv" --procrustes-regions "$inner" \
    --out "$ph/${name}_inner" --quiet --no-report --overwrite >/dev/null || true
}
measured truth --tracker replay --landmarks "$ph/landmarks.csv"
measured dlib
"$hemiface" select-frames "$ph/video.avi" --rule even --count 20 --annotate replay --landmarks "$ph/landmarks.csv" \
  --out "$ph/personal_keys" --overwrite >/dev/null
"$hemiface" train --tracker dlib --images "$ph/personal_keys" --out "$ph/personal.dat" --overwrite >/dev/null
measured personal --model "$ph/personal.dat"
"$hemiface" train --tracker dlib --images "$ph/personal_keys" --out "$ph/personal_augmented.dat" --augment asymmetric \
  --augment-count 6 --face3d "$data/face3d" --overwrite >/dev/null
measured personal_augmented --model "$ph/personal_augmented.dat"

report() {
python3 - "$@" <<'PY'
import csv, math, sys
ph = sys.argv[1]
names = sys.argv[2:]
truth = list(csv.DictReader(open(ph + "/truth.csv")))
true_pose = list(csv.DictReader(open(ph + "/landmarks.csv")))

def number(text):
    return float(text) if text not in ("", None) else math.nan

def pearson_slope(x, y):
    pairs = [(a, b) for a, b in zip(x, y) if not math.isnan(b)]
    n = len(pairs)
    mx, my = sum(a for a, _ in pairs) / n, sum(b for _, b in pairs) / n
    sxy = sum((a - mx) * (b - my) for a, b in pairs)
    sxx, syy = sum((a - mx) ** 2 for a, _ in pairs), sum((b - my) ** 2 for _, b in pairs)
    return sxy / math.sqrt(sxx * syy), sxy / sxx

injected = [float(r["injected_asym"]) for r in truth]
neutral = [k for k, r in enumerate(truth) if r["expression"] in ("neutral", "turn")]
for name in names:
    label = ph.rsplit("/", 1)[-1] + " " + name
    try:
        rows = list(csv.DictReader(open("%s/%s/frames.csv" % (ph, name))))
    except OSError:
        print("%-34s (no results)" % label)
        continue
    face = sum(1 for r in rows if r["success"] == "1") / len(truth)
    errors = []
    for axis in ("pose_Rx", "pose_Ry", "pose_Rz"):
        d = [abs(number(r[axis]) - float(t[axis])) * 180 / math.pi for r, t in zip(rows, true_pose) if r.get(axis)]
        errors.append(sum(d) / len(d) if d else math.nan)
    corrected = [number(r.get("procrustes_asym")) for r in rows]
    image = [number(r.get("procrustes_asym_image")) for r in rows]
    rc, sc = pearson_slope(injected, corrected)
    ri, si = pearson_slope(injected, image)
    def spread(values):
        v = [values[k] for k in neutral if not math.isnan(values[k])]
        return max(v) - min(v)
    print("%-34s %6.1f%% %-20s %-15s %-15s %-12s %-12s" % (label, 100 * face, "%.2f / %.2f / %.2f" % tuple(errors),
          "%.3f / %.2f" % (rc, sc), "%.3f / %.2f" % (ri, si), "%.4f" % spread(corrected), "%.4f" % spread(image)))
PY
}
printf '%-34s %7s %-20s %-15s %-15s %-12s %-12s\n' "phantom, landmarks" "face" "pose MAE p/y/r deg" "corrected r/slope" \
  "image r/slope" "neutral corr" "neutral image"
report "$ph" truth truth_inner dlib dlib_inner personal personal_inner personal_augmented personal_augmented_inner
# Near-frontal, closed-mouth faces68 photos (cli_bench.sh's phantom_photos).
if [ -d "$data/faces68/train" ]; then
  for photo in "${phantom_photos[@]}"; do
    ph="$out/$photo"
    "$hemiface" phantom --render 3d --image "$data/faces68/train/$photo.jpg" --landmarks "$data/faces68/train/$photo.pts" \
      --out "$ph" --overwrite >/dev/null || { echo "$photo: the 3-D phantom could not be made"; continue; }
    measured truth --tracker replay --landmarks "$ph/landmarks.csv"
    measured dlib
    report "$ph" truth truth_inner dlib dlib_inner
  done
else
  echo "SKIPPED the faces68 phantoms: $data/faces68/train is absent"
fi
bench_bin=${BUILD_DIR:-$root/build}/bench/hemiface_phantom3d_bench
if [ -x "$bench_bin" ]; then
  "$bench_bin" --frames 200 | grep -E "fps|fit to the photo"
else
  echo "($bench_bin not built: no speed)"
fi
