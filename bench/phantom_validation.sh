#!/usr/bin/env bash
# The dlib tracker against phantoms with known asymmetry (issue 3's validation, beyond the
# one phantom of the test suite): the default script on the Grace Hopper photo and on
# near-frontal, closed-mouth photos of ../shared/data/faces68 (warped from their annotated
# landmarks), each measured with 1 and 7 boxes. Prints, per phantom and box count, the
# Pearson correlation and least-squares slope of procrustes_asym against injected_asym, on
# all 68 points and on the 51 inner ones (--procrustes-regions brows,eyes,nose,mouth), and
# the ground truth's. dlib was trained on the 300-W images faces68 holds, so its values on
# those photos are optimistic.
# usage: bench/phantom_validation.sh [OUT_DIR]
# env:   BUILD_DIR      build folder with cli/hemiface (default: build in the project root)
#        HEMIFACE_DATA  data folder (default: ../shared/data from the project root)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup phantom_validation "${1:-}"
inner=brows,eyes,nose,mouth
# Near-frontal (nose within 3% of the IOD of the eyes' midpoint, roll < 0.1 rad), IOD >= 90 px,
# inner lips within 5% of the IOD: every 26th of the 159 such faces68 photos.
photos=(helen_107288942_1 helen_1422700214_1 helen_212409770_1 lfpw_image_0017 lfpw_image_0327 lfpw_image_0568)

# pearson_slope TRUTH_CSV FRAMES_CSV: "pearson slope" of procrustes_asym on injected_asym,
# or "- -" (with the count) when a frame has no value.
pearson_slope() {
  paste -d, "$1" "$2" | awk -F, '
    NR == 1 { for (i = 1; i <= NF; ++i) { if ($i == "injected_asym" && !x) x = i; if ($i == "procrustes_asym") y = i } next }
    $y == "" { missing++; next }
    { n++; sx += $x; sy += $y; sxx += $x * $x; syy += $y * $y; sxy += $x * $y }
    END {
      if (missing) { printf "- (%d frames without a face) -", missing; exit }
      cov = sxy - sx * sy / n; vx = sxx - sx * sx / n; vy = syy - sy * sy / n
      printf "%.3f %.3f", cov / sqrt(vx * vy), cov / vx
    }'
}

# row NAME PHANTOM_DIR: measures the phantom and prints its rows.
row() {
  local name=$1 dir=$2
  "$hemiface" measure "$dir/video.avi" --tracker replay --landmarks "$dir/landmarks.csv" --out "$dir/truth_all" --quiet --no-report >/dev/null
  "$hemiface" measure "$dir/video.avi" --tracker replay --landmarks "$dir/landmarks.csv" --procrustes-regions "$inner" \
    --out "$dir/truth_inner" --quiet --no-report >/dev/null
  printf '%-22s %-12s %-30s %s\n' "$name" "truth" "$(pearson_slope "$dir/truth.csv" "$dir/truth_all/frames.csv")" \
    "$(pearson_slope "$dir/truth.csv" "$dir/truth_inner/frames.csv")"
  for boxes in 1 7; do
    "$hemiface" measure "$dir/video.avi" --dlib-box-samples "$boxes" --out "$dir/dlib$boxes" --quiet --no-report >/dev/null || true
    "$hemiface" measure "$dir/video.avi" --tracker replay --landmarks "$dir/dlib$boxes/frames.csv" --procrustes-regions "$inner" \
      --out "$dir/dlib${boxes}_inner" --quiet --no-report >/dev/null || true
    printf '%-22s %-12s %-30s %s\n' "$name" "dlib $boxes box" "$(pearson_slope "$dir/truth.csv" "$dir/dlib$boxes/frames.csv")" \
      "$(pearson_slope "$dir/truth.csv" "$dir/dlib${boxes}_inner/frames.csv")"
  done
}

printf '%-22s %-12s %-30s %s\n' "phantom" "landmarks" "all 68: pearson slope" "inner 51: pearson slope"
"$hemiface" phantom --out "$out/grace_hopper" --overwrite >/dev/null
row grace_hopper "$out/grace_hopper"
if [ ! -d "$data/faces68/train" ]; then
  echo "SKIPPED the faces68 phantoms: $data/faces68/train is absent"
  exit 0
fi
for photo in "${photos[@]}"; do
  "$hemiface" phantom --image "$data/faces68/train/$photo.jpg" --landmarks "$data/faces68/train/$photo.pts" \
    --out "$out/$photo" --overwrite >/dev/null
  row "$photo" "$out/$photo"
done
