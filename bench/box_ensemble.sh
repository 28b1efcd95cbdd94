#!/usr/bin/env bash
# The dlib tracker's box ensemble (--dlib-box-samples 1, 5, 7) and mirror averaging
# (--dlib-mirror, with 1 and 7 boxes): landmark accuracy on the
# annotated photos of ../shared/data/faces68/train (hemiface eval), and on
# ../shared/data/videos/talking_face.mp4 the frame-to-frame steadiness of the landmarks and
# of procrustes_asym, the asymmetry's mean and sd over the video, and measure's fps.
# Prints numbers only; the "Box ensemble" and "Mirror averaging" tables of docs/trackers.md
# come from it.
# usage: bench/box_ensemble.sh [OUT_DIR]
# env:   BUILD_DIR      build folder with cli/hemiface (default: build in the project root)
#        HEMIFACE_DATA  data folder (default: ../shared/data from the project root)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup box_ensemble "${1:-}"

# parse_variant VARIANT: a box count, with "m" after it mirror-averaged (1m: 1 box and
# --dlib-mirror); sets boxes, mirror (the extra arguments) and label.
parse_variant() {
  boxes=${1%m}
  mirror=() label=""
  [ "$1" = "$boxes" ] || { mirror=(--dlib-mirror); label=", mirror-averaged"; }
}

faces=$data/faces68/train
if [ -d "$faces" ]; then
  for variant in 1 5 7 1m 7m; do
    parse_variant "$variant"
    echo "== faces68/train, $boxes box(es)$label: $("$hemiface" eval --images "$faces" --dlib-box-samples "$boxes" "${mirror[@]}" \
      --out "$out/eval$variant" --overwrite | sed -n 2p)"
  done
else
  echo "SKIPPED faces68: $faces is absent"
fi

# steadiness FRAMES_CSV: over the tracked frames, the RMS change of procrustes_asym from one
# frame to the next, the RMS second difference of the landmarks (p[k+1] - 2 p[k] + p[k-1])
# over the inter-ocular distance |p45 - p36|, and procrustes_asym's mean and sd.
steadiness() {
  awk -F, '
    NR == 1 { for (i = 1; i <= NF; ++i) { col[$i] = i } next }
    $col["success"] != 1 { n_prev = 0; next }
    {
      a = $col["procrustes_asym"]; n++; sa += a; saa += a * a
      if (n_prev >= 1) { d = a - prev_a; sdd += d * d; nd++ }
      dx = $col["x_45"] - $col["x_36"]; dy = $col["y_45"] - $col["y_36"]; iod = sqrt(dx * dx + dy * dy)
      for (i = 0; i < 68; ++i) {
        x = $col["x_" i]; y = $col["y_" i]
        if (n_prev >= 2) { ax = x - 2 * px[i] + ppx[i]; ay = y - 2 * py[i] + ppy[i]; acc += (ax * ax + ay * ay) / (iod * iod); nacc++ }
        ppx[i] = px[i]; ppy[i] = py[i]; px[i] = x; py[i] = y
      }
      prev_a = a; n_prev++
    }
    END {
      m = sa / n
      printf "RMS frame-to-frame change of procrustes_asym %.5f, RMS landmark second difference / IOD %.4f, procrustes_asym mean %.4f sd %.4f", sqrt(sdd / nd), sqrt(acc / nacc), m, sqrt(saa / n - m * m)
    }' "$1"
}

video=$data/videos/talking_face.mp4
if [ -f "$video" ]; then
  for variant in 1 7 1m; do
    parse_variant "$variant"
    fps=$("$hemiface" measure "$video" --dlib-box-samples "$boxes" "${mirror[@]}" --pose-correction none --out "$out/talking_face$variant" \
      --overwrite --no-report --quiet | sed -n 's/.*without a face), \([0-9.]*\) fps.*/\1/p')
    echo "== talking_face.mp4, $boxes box(es)$label: $(steadiness "$out/talking_face$variant/frames.csv"); $fps fps"
  done
else
  echo "SKIPPED talking_face: $video is absent"
fi
