#!/usr/bin/env bash
# Start-up and one video's speed of the CLI, whole processes, in one run (issue 19):
#  - `measure` on a 1-frame video with the pretrained dlib model: with the model cache off
#    (HEMIFACE_CACHE_DIR=off: the model parsed and hashed, dlib's face detector decoded, as
#    every run did before the cache) and with a warm cache (backends/common/model_cache.h), beside
#    `hemiface list` (the process's own start: loading the libraries);
#  - `measure` on webcam_move.mp4 looped 3x (4,011 frames, 400x300) against single-thread
#    FFmpeg decoding of the same file (the decode-only floor), as a ratio: this build with
#    its pipeline in one thread (HEMIFACE_PIPELINE_THREADS=1) and in two stages (the
#    default: the tracker a frame ahead of the pose step, measures and writers), and, given
#    BASELINE (another build's hemiface, e.g. main's), that one: all interleaved 3 times
#    (the machine drifts), and whether they wrote the same frames.csv.
# Median of 5 runs each for start-up, of 3 for the looped video (--no-report: the plots are
# gnuplot's time). Asserts nothing.
# usage: bench/startup_speed.sh [BASELINE]
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup startup_speed ""
cli_bench_video_or_demo webcam_move.mp4
ffmpeg -loglevel error -y -i "$video" -frames:v 1 -c:v libx264 "$out/one_frame.mp4"
ffmpeg -loglevel error -y -stream_loop 2 -i "$video" -c copy "$out/looped3.mp4"
frames=$(ffprobe -v error -count_frames -select_streams v -show_entries stream=nb_read_frames -of csv=p=0 "$out/looped3.mp4")
cache=$out/cache

measure_into() {
  rm -rf "$out/run"
  "$hemiface" measure "$@" --out "$out/run" --quiet --no-report
}
HEMIFACE_CACHE_DIR=$cache measure_into "$out/one_frame.mp4" >/dev/null  # fills the cache
echo "video: $(basename "$video"), 1 frame; looped 3x: $frames frames"
printf "%-62s %s s\n" "hemiface list" "$(cli_bench_median_seconds 5 "$hemiface" list)"
printf "%-62s %s s\n" "measure, 1 frame, cache off (as before the cache)" \
  "$(HEMIFACE_CACHE_DIR=off cli_bench_median_seconds 5 measure_into "$out/one_frame.mp4")"
printf "%-62s %s s\n" "measure, 1 frame, warm cache" "$(HEMIFACE_CACHE_DIR=$cache cli_bench_median_seconds 5 measure_into "$out/one_frame.mp4")"
# The looped video: decode-only, BASELINE, one thread and two stages, interleaved, 3 rounds.
baseline=${1:-}
[ -z "$baseline" ] || [ -x "$baseline" ] || { echo "startup_speed: BASELINE '$baseline' is not an executable" >&2; exit 2; }
decode_runs="" base_runs="" one_runs="" two_runs=""
for _ in 1 2 3; do
  decode_runs+="$(cli_bench_seconds ffmpeg -loglevel error -threads 1 -i "$out/looped3.mp4" -f null -)"$'\n'
  if [ -n "$baseline" ]; then
    rm -rf "$out/run"
    base_runs+="$(HEMIFACE_CACHE_DIR=$cache cli_bench_seconds "$baseline" measure "$out/looped3.mp4" --out "$out/run" --quiet --no-report)"$'\n'
    cp "$out/run/frames.csv" "$out/frames_baseline.csv"
  fi
  one_runs+="$(HEMIFACE_CACHE_DIR=$cache HEMIFACE_PIPELINE_THREADS=1 cli_bench_seconds measure_into "$out/looped3.mp4")"$'\n'
  cp "$out/run/frames.csv" "$out/frames_one_thread.csv"
  two_runs+="$(HEMIFACE_CACHE_DIR=$cache HEMIFACE_PIPELINE_THREADS=2 cli_bench_seconds measure_into "$out/looped3.mp4")"$'\n'
done
decode=$(printf "%s" "$decode_runs" | cli_bench_median)
one=$(printf "%s" "$one_runs" | cli_bench_median)
two=$(printf "%s" "$two_runs" | cli_bench_median)
printf "%-62s %s s\n" "decode-only (ffmpeg -threads 1), looped 3x" "$decode"
if [ -n "$baseline" ]; then
  base=$(printf "%s" "$base_runs" | cli_bench_median)
  printf "%-62s %s s\n" "measure, looped 3x, BASELINE" "$base"
  printf "measure / decode-only speed, BASELINE: %.3fx\n" "$(echo "$decode / $base" | bc -l)"
fi
printf "%-62s %s s\n" "measure, looped 3x, one thread (HEMIFACE_PIPELINE_THREADS=1)" "$one"
printf "%-62s %s s\n" "measure, looped 3x, two stages (default)" "$two"
printf "measure / decode-only speed, one thread: %.3fx\n" "$(echo "$decode / $one" | bc -l)"
printf "measure / decode-only speed, two stages: %.3fx (goal >= 0.3x)\n" "$(echo "$decode / $two" | bc -l)"
printf "two stages / one thread speed-up: %.2fx\n" "$(echo "$one / $two" | bc -l)"
[ -z "$baseline" ] || printf "two stages / BASELINE speed-up: %.2fx\n" "$(echo "$base / $two" | bc -l)"
for other in one_thread ${baseline:+baseline}; do
  if cmp -s "$out/frames_$other.csv" "$out/run/frames.csv"; then
    echo "frames.csv: two stages identical to ${other/_/ }"
  else
    echo "frames.csv: two stages DIFFER from ${other/_/ }"
  fi
done
