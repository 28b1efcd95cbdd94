#!/usr/bin/env bash
# Where a hemiface process's start goes (issue 19: the batch's and one video's fixed cost).
# Builds one trivial program (it makes a cv::Mat and exits) five times, each linked against
# more of the shared libraries hemiface links (--no-as-needed, so each is loaded), and times
# each start against `hemiface list`, which does nothing else:
#   core          opencv_core, opencv_imgproc
#   + imgcodecs   and opencv_imgcodecs (Debian's brings GDAL, GDCM, OpenEXR, poppler, ...)
#   + videoio     and opencv_videoio (GStreamer, libdc1394, libgphoto2, ...)
#   rest          core and the other libraries hemiface links (FFmpeg, dlib, BLAS, LAPACK,
#                 OpenSSL, Boost.Program_options), without imgcodecs and videoio
#   all           all of them, as hemiface links them
# Prints for each the shared libraries loaded (ldd) and the median wall time of 20 starts.
# Asserts nothing.
# usage: bench/process_start.sh [OUT_DIR]
# env:   BUILD_DIR (see bench/cli_bench.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup process_start "${1:-}"
cat >"$out/start.cc" <<'EOF'
#include <opencv2/core.hpp>
int main() { cv::Mat m(2, 2, CV_8U); return m.rows - 2; }
EOF
rest=(-lavformat -lavcodec -lavutil -lswscale -ldlib -lblas -llapack -lcrypto -lboost_program_options)
declare -A libs=(
  [core]="-lopencv_core -lopencv_imgproc"
  [+imgcodecs]="-lopencv_core -lopencv_imgproc -lopencv_imgcodecs"
  [+videoio]="-lopencv_core -lopencv_imgproc -lopencv_imgcodecs -lopencv_videoio"
  [rest]="-lopencv_core -lopencv_imgproc ${rest[*]}"
  [all]="-lopencv_core -lopencv_imgproc -lopencv_imgcodecs -lopencv_videoio ${rest[*]}"
)
names=(core +imgcodecs +videoio rest all)
for name in "${names[@]}"; do
  # shellcheck disable=SC2046,SC2086  # the flags split into words on purpose
  g++ -O2 $(pkg-config --cflags opencv4) "$out/start.cc" -o "$out/start_$name" -Wl,--no-as-needed ${libs[$name]}
done

printf '%-14s %-18s %s\n' program "shared libraries" "start (median of 20)"
for name in "${names[@]}"; do
  printf '%-14s %-18s %s s\n' "$name" "$(ldd "$out/start_$name" | wc -l)" "$(cli_bench_median_seconds 20 "$out/start_$name")"
done
printf '%-14s %-18s %s s\n' "hemiface list" "$(ldd "$hemiface" | wc -l)" "$(cli_bench_median_seconds 20 "$hemiface" list)"
