#!/usr/bin/env bash
# docs/images/study_report.png, the top of a study's report.html: a batch of 3 subjects x 2
# conditions, 3 s clips cut from ../shared/data/videos (talking_face, webcam_move,
# onesided_grimaces; each video stands for a subject, its clips from 0 s and 10 s for the
# conditions "rest" and "task"), -m procrustes,movement, then chromium headless on the page
# (1200 x 1600 px). Asserts nothing.
# usage: bench/study_report_screenshot.sh [OUT.png]
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup study_report_screenshot ""
png=${1:-$root/docs/images/study_report.png}
videos=(talking_face.mp4 webcam_move.mp4 onesided_grimaces.mp4)
cli_bench_need_videos "${videos[@]}"
manifest=$out/manifest.csv
echo "subject,session,condition,video" > "$manifest"
for v in "${videos[@]}"; do
  for condition in rest task; do
    clip=$out/${v%.*}_$condition.mp4
    start=$([ $condition = rest ] && echo 0 || echo 10)
    ffmpeg -nostdin -loglevel error -y -ss "$start" -i "$data/videos/$v" -t 3 -c:v libx264 -preset fast "$clip"
    echo "${v%.*},1,$condition,$(basename "$clip")" >> "$manifest"
  done
done
"$hemiface" batch "$manifest" --out "$out/study" --jobs 2 -m procrustes,movement --quiet || true
profile=$(mktemp -d)
chromium --headless=new --no-sandbox --user-data-dir="$profile" --hide-scrollbars --screenshot="$png" \
  --window-size=1200,1600 "file://$out/study/report.html" 2>/dev/null
rm -rf "$profile"
echo "wrote $png ($(stat -c %s "$png") bytes)"
