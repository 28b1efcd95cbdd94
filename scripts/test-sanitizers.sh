#!/usr/bin/env bash
# The test suite built with AddressSanitizer and UndefinedBehaviorSanitizer (asserts on,
# -O1) into build-asan/, all but the tests on ../shared/data (label shared-data). Any
# sanitizer report fails the test that triggered it: ASan and UBSan stop the process at the
# first finding with a nonzero exit code, in the tests and in every hemiface process they
# start. Run by CI after scripts/test.sh.
# usage: scripts/test-sanitizers.sh   (env BUILD_DIR, default: build-asan)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build-asan}
"$root/scripts/setup.sh"
# No Python module and no man page here: an ASan-built extension cannot be loaded by the
# uninstrumented python3 without preloading libasan (whose leak checker then reports the
# interpreter's own allocations), and the man page is the Release build's (scripts/test.sh,
# scripts/test-package.sh). The module's C++ is the library code this suite checks.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHEMIFACE_SANITIZE=ON -DHEMIFACE_BUILD_BENCH=OFF \
  -DHEMIFACE_BUILD_PYTHON=OFF -DHEMIFACE_BUILD_MAN=OFF >/dev/null
cmake --build "$build" -j2
export ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
cd "$build"
# Sanitized code runs several times slower: a longer per-test limit than CTest's default.
# The shared-data tests are scripts/test.sh's only: they run the code the other tests run,
# on 24,000 real frames, which under the sanitizers took 13 minutes of CI's 60 (2026-12-17).
ctest --output-on-failure -j2 --timeout 3000 -LE shared-data
