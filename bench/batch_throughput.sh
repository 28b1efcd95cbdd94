#!/usr/bin/env bash
# hemiface batch on 12 short clips (4 s each, cut from ../shared/data/videos: talking_face,
# webcam_move, onesided_grimaces, 4 clips each), in one run: --jobs 1 against --jobs 2
# (throughput ratio; the issue's goal >= 1.7x on 2 cores) and the per-video overhead, the
# batch's wall time less the rows' tracking time over the rows (goal <= 0.1 s): tracking is
# the main pass (summary.json wall_time_s) and the pre-pass over the first 3 s for the pose
# step's identity (pre_pass.seconds) and the identity's fit on them
# (pre_pass.identity_fit_seconds; the overhead is also printed with it counted as overhead).
# With and without the per-video report (gnuplot plots). Also each run's CPU time, and the
# ratio two cores would allow at --jobs 2's CPU time (2 x --jobs 1's wall time / --jobs 2's
# CPU time): --jobs 1 already keeps more than one core busy.
# Warm model cache.
# Asserts nothing.
# usage: bench/batch_throughput.sh
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup batch_throughput ""
videos=(talking_face.mp4 webcam_move.mp4 onesided_grimaces.mp4)
cli_bench_need_videos "${videos[@]}"
manifest=$out/manifest.csv
echo "subject,session,condition,video" > "$manifest"
for v in "${videos[@]}"; do
  for k in 0 1 2 3; do
    clip=$out/${v%.*}_$k.mp4
    ffmpeg -loglevel error -y -ss $((k * 5)) -i "$data/videos/$v" -t 4 -c:v libx264 -preset fast "$clip"
    echo "${v%.*},1,clip$k,$(basename "$clip")" >> "$manifest"
  done
done
export HEMIFACE_CACHE_DIR=$out/cache
"$hemiface" measure "$out/${videos[0]%.*}_0.mp4" --out "$out/warm" --quiet --no-report >/dev/null  # fills the cache

# run NAME ARGS...: one batch into $out/NAME; prints its wall time, its CPU time (user and
# system, all threads and child processes), the rows' pipeline seconds and frames.
run() {
  local name=$1
  shift
  python3 - "$out/$name" "$hemiface" batch "$manifest" --out "$out/$name" --quiet "$@" <<'PY'
import json, pathlib, resource, subprocess, sys, time
folder, command = pathlib.Path(sys.argv[1]), sys.argv[2:]
start = time.monotonic()
subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
wall = time.monotonic() - start
usage = resource.getrusage(resource.RUSAGE_CHILDREN)
rows = [json.loads(p.read_text()) for p in folder.glob("*/*/summary.json")]
pipeline = sum(r["wall_time_s"] + r.get("pre_pass", {}).get("seconds", 0) for r in rows)
identity = sum(r.get("pre_pass", {}).get("identity_fit_seconds", 0) for r in rows)
frames = sum(r["frames"]["total"] for r in rows)
print(f"{wall:.3f} {usage.ru_utime + usage.ru_stime:.3f} {pipeline:.3f} {identity:.3f} {frames} {len(rows)}")
PY
}
for report in no-report report; do
  extra=()
  [ "$report" = no-report ] && extra=(--no-report)
  read -r wall1 cpu1 pipe1 identity1 frames rows < <(run "j1_$report" --jobs 1 "${extra[@]}")
  read -r wall2 cpu2 _ _ _ _ < <(run "j2_$report" --jobs 2 "${extra[@]}")
  label="with reports"
  [ "$report" = no-report ] && label="without reports"
  echo "-- $rows clips, $frames frames, $label --"
  printf "  --jobs 1: %.3f s (%.1f fps)   --jobs 2: %.3f s (%.1f fps)   throughput ratio %.2fx (goal >= 1.7x)\n" \
    "$wall1" "$(echo "$frames / $wall1" | bc -l)" "$wall2" "$(echo "$frames / $wall2" | bc -l)" "$(echo "$wall1 / $wall2" | bc -l)"
  # Two cores give --jobs 2 at most twice a core's time: its wall time is at least half its
  # CPU time, and the ratio at most 2 x (--jobs 1's wall) / (--jobs 2's CPU). --jobs 1 runs
  # on more than one core already (the decoding thread, the deferred reports).
  printf "  CPU time: --jobs 1 %.3f s (%.2f cores busy), --jobs 2 %.3f s (%.2f cores busy); the ratio two cores allow at that CPU time: %.2fx\n" \
    "$cpu1" "$(echo "$cpu1 / $wall1" | bc -l)" "$cpu2" "$(echo "$cpu2 / $wall2" | bc -l)" "$(echo "2 * $wall1 / $cpu2" | bc -l)"
  printf "  per-video overhead at --jobs 1: (%.3f s - %.3f s tracking - %.3f s the pose step's identity fits) / %d = %.3f s (goal <= 0.1 s); counting the identity fits as overhead: %.3f s\n" \
    "$wall1" "$pipe1" "$identity1" "$rows" "$(echo "($wall1 - $pipe1 - $identity1) / $rows" | bc -l)" "$(echo "($wall1 - $pipe1) / $rows" | bc -l)"
done
