#!/usr/bin/env bash
# docs/measure.md's before/after picture of the pose step (docs/images/pose_before_after.png):
# per frame of a real video (default ../shared/data/videos/talking_face.mp4, the default dlib
# tracker and pose step), procrustes_asym in the image plane (procrustes_asym_image) and
# corrected (procrustes_asym) against |pose_Ry|, and the same for the 51 inner points, drawn
# by gnuplot; prints Pearson r with |pose_Ry| of each. Asserts nothing.
# usage: bench/pose_before_after.sh [VIDEO [OUT.png]]
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup pose_before_after ""
video=${1:-$data/videos/talking_face.mp4}
png=${2:-$root/docs/images/pose_before_after.png}
[ -f "$video" ] || { echo "SKIPPED: $video is absent"; exit 0; }
"$hemiface" measure "$video" --out "$out/all" --quiet --no-report --overwrite >/dev/null
"$hemiface" measure "$video" --tracker replay --landmarks "$out/all/frames.csv" --procrustes-regions brows,eyes,nose,mouth \
  --out "$out/inner" --quiet --no-report --overwrite >/dev/null
# yaw_deg image corrected, per frame with values (columns found by name).
columns() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
    $c["procrustes_asym"] != "" { y = $c["pose_Ry"] * 57.29578; if (y < 0) y = -y; print y, $c["procrustes_asym_image"], $c["procrustes_asym"] }' "$1"
}
columns "$out/all/frames.csv" > "$out/all.dat"
columns "$out/inner/frames.csv" > "$out/inner.dat"
for name in all inner; do
  awk -v name="$name" '{ n++; x += $1; xx += $1 * $1; for (k = 2; k <= 3; ++k) { y[k] += $k; yy[k] += $k * $k; xy[k] += $1 * $k } }
    END { for (k = 2; k <= 3; ++k) { r = (xy[k] - x * y[k] / n) / sqrt((xx - x * x / n) * (yy[k] - y[k] * y[k] / n));
          printf "%s points, %s: r(|pose_Ry|) %.3f, mean %.4f (%d frames)\n", name, k == 2 ? "image plane" : "corrected", r, y[k] / n, n } }' \
    "$out/$name.dat"
done
gnuplot <<GP
set terminal pngcairo noenhanced size 900,360 font ",10"
set output "$png"
set multiplot layout 1,2 title "$(basename "$video"): shape asymmetry against the head's turn, per frame"
set xlabel "|pose_Ry| (degrees)"
set ylabel "procrustes_asym (inter-ocular distances)"
set yrange [0:*]
set key top left
set title "all 68 points"
plot "$out/all.dat" using 1:2 with points pt 7 ps 0.15 lc rgb "#d62728" title "image plane (--pose-correction none)", \
     "" using 1:3 with points pt 7 ps 0.15 lc rgb "#1f77b4" title "from the front (default)"
set title "51 inner points (no jaw)"
plot "$out/inner.dat" using 1:2 with points pt 7 ps 0.15 lc rgb "#d62728" title "image plane", \
     "" using 1:3 with points pt 7 ps 0.15 lc rgb "#1f77b4" title "from the front"
unset multiplot
GP
echo "wrote $png"
