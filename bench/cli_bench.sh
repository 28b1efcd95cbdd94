# Sourced by the benchmark scripts that drive the hemiface CLI (box_ensemble.sh,
# phantom_validation.sh). cli_bench_setup NAME [OUT_DIR] sets root (the project), hemiface
# (the built CLI: $BUILD_DIR, default build/), data ($HEMIFACE_DATA, default ../shared/data)
# and out (OUT_DIR, default a fresh /tmp/hemiface_NAME.XXXXXX), exits 2 with one line when
# the CLI is not built, and prints the run's header line: date, commit, CPU, cpus, out.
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
