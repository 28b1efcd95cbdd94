#!/usr/bin/env bash
# What the dlib tracker's periodic face confirmation (backends/common/face_detector.cc,
# FaceDetector::Confirm) costs, whole processes, in one run: `measure` on webcam_move.mp4
# (the demo video without ../shared/data) with a confirmation on every frame
# (--verify-interval 1) and with almost none (--verify-interval 100000); the difference in
# user CPU time over the difference in confirmations is the CPU time of one confirmation.
# Given BASELINE (another build's hemiface, e.g. main's before a change), the same for it,
# interleaved, with each one's confirmation counts and failures (the verdicts). Median of 3.
# Asserts nothing.
# usage: bench/confirmation_cost.sh [BASELINE]
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup confirmation_cost ""
cli_bench_video_or_demo webcam_move.mp4
baseline=${1:-}
[ -z "$baseline" ] || [ -x "$baseline" ] || { echo "confirmation_cost: BASELINE '$baseline' is not an executable" >&2; exit 2; }
export HEMIFACE_CACHE_DIR=$out/cache

# user_seconds BINARY INTERVAL: user CPU seconds of one measure run; leaves its summary.json.
user_seconds() {
  rm -rf "$out/run"
  /usr/bin/time -f "%U" -o "$out/time.txt" "$1" measure "$video" --out "$out/run" --quiet --no-report \
    --verify-interval "$2" >/dev/null 2>&1 || { echo "failed: $1 measure --verify-interval $2" >&2; exit 1; }
  cat "$out/time.txt"
}
counts() {
  python3 -c 'import json, sys; c = json.load(open(sys.argv[1]))["tracker"]["settings"]["run_counts"]; print(c["verifications"], c["verifications_failed"])' "$out/run/summary.json"
}
"$hemiface" measure "$video" --out "$out/run" --quiet --no-report >/dev/null 2>&1  # fills the cache
echo "video: $(basename "$video")"
binaries=("$hemiface")
[ -z "$baseline" ] || binaries+=("$baseline")
declare -A every few verdicts
for _ in 1 2 3; do
  for b in "${binaries[@]}"; do
    every[$b]+="$(user_seconds "$b" 1)"$'\n'
    verdicts[$b]=$(counts)
    few[$b]+="$(user_seconds "$b" 100000)"$'\n'
  done
done
for b in "${binaries[@]}"; do
  label="this build"
  [ "$b" = "$hemiface" ] || label="BASELINE"
  e=$(printf "%s" "${every[$b]}" | cli_bench_median)
  f=$(printf "%s" "${few[$b]}" | cli_bench_median)
  read -r confirmations failed <<<"${verdicts[$b]}"
  printf "%-10s user CPU %s s confirming every frame, %s s almost never; %s confirmations (%s failed): %.2f ms each\n" \
    "$label" "$e" "$f" "$confirmations" "$failed" "$(echo "($e - $f) * 1000 / $confirmations" | bc -l)"
done
