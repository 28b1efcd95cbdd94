#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan into build-fuzz/ and runs
# each for a bounded time: bash scripts/fuzz.sh [SECONDS_PER_TARGET, default 60] [TARGET ...]
# Not part of CI. Each target starts from a working copy of fuzz/corpus/<target>/ (plus the
# generated tiny valid models) under build-fuzz/corpus/, so new corpus entries never land in
# git-tracked folders. Any crash-*, timeout-* or oom-* input is copied to
# fuzz/regressions/<target>/ (replayed by the test suite as fuzz/<target>) and the script
# exits 1. Installs clang and libclang-rt-14-dev with apt-get only when they are missing.
set -euo pipefail

cd "$(dirname "$0")/.."
SECONDS_PER_TARGET="${1:-60}"
shift || true
ALL_TARGETS=(pts_fuzz replay_csv_fuzz scheme_fuzz phantom_script_fuzz aam_model_fuzz asm_model_fuzz dlib_predictor_fuzz)
if [ $# -gt 0 ]; then TARGETS=("$@"); else TARGETS=("${ALL_TARGETS[@]}"); fi
BUILD=build-fuzz

bash scripts/setup.sh clang libclang-rt-14-dev

CC=clang CXX=clang++ cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DHEMIFACE_FUZZ=ON \
  -DHEMIFACE_BUILD_TESTS=OFF -DHEMIFACE_BUILD_BENCH=OFF -DHEMIFACE_BUILD_EXAMPLES=OFF >/dev/null
cmake --build "$BUILD" -j "${HEMIFACE_JOBS:-1}" --target hemiface_fuzz

CORPUS="$BUILD/corpus"
"$BUILD/fuzz/make_model_seeds" "$CORPUS"
found=0
for target in "${TARGETS[@]}"; do
  work="$CORPUS/$target"
  artifacts="$BUILD/artifacts/$target"
  mkdir -p "$work" "$artifacts"
  cp -n fuzz/corpus/"$target"/* "$work"/ 2>/dev/null || true
  echo "fuzz: $target for ${SECONDS_PER_TARGET}s" >&2
  log="$BUILD/artifacts/$target.log"
  set +e
  "$BUILD/fuzz/$target" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$work" >"$log" 2>&1
  rc=$?
  set -e
  grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 >&2 || tail -1 "$log" >&2
  shopt -s nullglob
  crashers=("$artifacts"/crash-* "$artifacts"/timeout-* "$artifacts"/oom-* "$artifacts"/leak-* "$artifacts"/slow-unit-*)
  shopt -u nullglob
  if [ ${#crashers[@]} -gt 0 ] || [ $rc -ne 0 ]; then
    found=1
    mkdir -p fuzz/regressions/"$target"
    for f in "${crashers[@]}"; do
      cp "$f" fuzz/regressions/"$target"/
      rm "$f"
    done
    echo "fuzz: $target FAILED (exit $rc; ${#crashers[@]} input(s) copied to fuzz/regressions/$target/; log $log)" >&2
  fi
done
if [ $found -ne 0 ]; then
  echo "fuzz: findings; reproduce with $BUILD/fuzz/TARGET FILE, then fix and keep the file" >&2
  exit 1
fi
echo "fuzz: no findings" >&2
