# Sourced by the benchmark scripts that drive the hemiface CLI (box_ensemble.sh,
# phantom_validation.sh). cli_bench_setup NAME [OUT_DIR] sets root (the project), hemiface
# (the built CLI: $BUILD_DIR, default build/), data ($HEMIFACE_DATA, default ../shared/data)
# and out (OUT_DIR, default a fresh /tmp/hemiface_NAME.XXXXXX), exits 2 with one line when
# the CLI is not built, and prints the run's header line: date, commit, CPU, cpus, out.
# The helpers after it: phantom_photos, cli_bench_need_videos, cli_bench_video_or_demo,
# cli_bench_median, cli_bench_seconds, cli_bench_median_seconds.
cli_bench_setup() {
  local name=$1
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  hemiface=${BUILD_DIR:-$root/build}/cli/hemiface
  data=${HEMIFACE_DATA:-$(dirname "$root")/shared/data}
  out=${2:-$(mktemp -d "/tmp/hemiface_$name.XXXXXX")}
  [ -x "$hemiface" ] || { echo "$name: $hemiface not built (scripts/build.sh)" >&2; exit 2; }
  mkdir -p "$out"
  echo "$name: $(date -u +%Y-%m-%dT%H:%MZ), commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)," \
    "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cpus; results in $out"
}

# The faces68 photos of the phantom validations (bench/phantom_validation.sh and the scripts
# that follow it): near-frontal (nose within 3% of the IOD of the eyes' midpoint, roll < 0.1
# rad), IOD >= 90 px, inner lips within 5% of the IOD; every 26th of the 159 such photos.
# (bench/asymmetric_refine_bench.cc keeps the same list, kPhantomPhotos.)
phantom_photos=(helen_107288942_1 helen_1422700214_1 helen_212409770_1 lfpw_image_0017 lfpw_image_0327 lfpw_image_0568)

# cli_bench_need_videos NAME...: exits 0 with a SKIPPED line unless every $data/videos/NAME exists.
cli_bench_need_videos() {
  local v
  for v in "$@"; do
    [ -f "$data/videos/$v" ] || { echo "SKIPPED: $data/videos/$v is absent"; exit 0; }
  done
}

# cli_bench_video_or_demo NAME: sets video to $data/videos/NAME, else to the demo video; exits 0
# with a SKIPPED line when neither exists.
cli_bench_video_or_demo() {
  video=$data/videos/$1
  [ -f "$video" ] || video=$root/build/demo/demo.mp4
  [ -f "$video" ] || { echo "SKIPPED: neither $data/videos/$1 nor the demo video (scripts/make_demo_video.sh) exists"; exit 0; }
}

# cli_bench_median: the median of the numbers on stdin, one a line, to 3 decimals.
cli_bench_median() { sort -g | awk '{ v[NR] = $1 } END { printf "%.3f", v[int((NR + 1) / 2)] }'; }

# cli_bench_seconds COMMAND...: the wall time of one run of COMMAND (its output discarded);
# exits 1 with a line on stderr when it fails.
cli_bench_seconds() {
  local start end
  start=$(date +%s.%N)
  "$@" >/dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
  end=$(date +%s.%N)
  echo "$end - $start" | bc
}

# cli_bench_median_seconds N COMMAND...: the median wall time of N runs of COMMAND.
cli_bench_median_seconds() {
  local n=$1
  shift
  for _ in $(seq "$n"); do cli_bench_seconds "$@"; done | cli_bench_median
}

# pearson_slope TRUTH_CSV FRAMES_CSV: "pearson slope" of procrustes_asym on injected_asym over
# the frames with a value, followed by "(N without a face)" when some have none.
pearson_slope() {
  paste -d, "$1" "$2" | awk -F, '
    NR == 1 { for (i = 1; i <= NF; ++i) { if ($i == "injected_asym" && !x) x = i; if ($i == "procrustes_asym") y = i } next }
    $y == "" { missing++; next }
    { n++; sx += $x; sy += $y; sxx += $x * $x; syy += $y * $y; sxy += $x * $y }
    END {
      cov = sxy - sx * sy / n; vx = sxx - sx * sx / n; vy = syy - sy * sy / n
      printf "%.3f %.3f", cov / sqrt(vx * vy), cov / vx
      if (missing) printf " (%d without a face)", missing
    }'
}
