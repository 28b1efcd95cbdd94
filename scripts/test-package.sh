#!/usr/bin/env bash
# hemiface as an outsider gets it, from the Release build of scripts/test.sh (run by CI after it):
#   1. `cmake --install` to a temporary prefix; the installed binary measures the demo and
#      writes its report (the thumbnails through lib/hemiface/libhemiface_opencv_io.so);
#   2. examples/custom_measure built outside the tree against the prefix (find_package), run on
#      the demo: its column in frames.csv, each value checked against the row's landmarks;
#   3. the Python module imported from the prefix: measure() on the demo equals the CLI's
#      frames.csv to 1e-9 (tests/python/module_test.py), and reads a photo folder;
#   4. `cpack -G DEB`, `apt-get install ./hemiface_<version>_amd64.deb`, /usr/bin/hemiface
#      measures the demo, `man hemiface`, find_package(hemiface) finds /usr/lib/cmake/hemiface,
#      `python3 -c "import hemiface"` from dist-packages;
#      the package is removed again at the end (also on failure).
# Needs root (or sudo) for step 4.
# usage: scripts/test-package.sh   (env BUILD_DIR, default: build)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
python=/usr/bin/python3  # Debian's, with python3-numpy and python3-pytest (scripts/setup.sh)
step() { echo "test-package: [$((SECONDS - start)) s] $*" >&2; }
start=$SECONDS
fail() { echo "test-package: FAIL: $*" >&2; exit 1; }

[ -x "$build/cli/hemiface" ] && [ -f "$build/CPackConfig.cmake" ] ||
  fail "no Release build in '$build' (run scripts/test.sh or scripts/build.sh first)"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
dpkg-query -W -f='${Status}' hemiface 2>/dev/null | grep -q "install ok installed" &&
  fail "a hemiface package is already installed; remove it first (apt-get remove hemiface)"

work=$(mktemp -d /tmp/hemiface-package.XXXXXX)
installed_deb=0
cleanup() {
  if [ "$installed_deb" = 1 ]; then
    step "removing the package"
    $SUDO apt-get remove -y -qq -o DPkg::Lock::Timeout=600 hemiface >/dev/null || echo "test-package: could not remove the hemiface package" >&2
  fi
  rm -rf "$work"
}
trap cleanup EXIT
export HEMIFACE_CACHE_DIR=$work/cache
demo=$build/demo/demo.mp4
[ -f "$demo" ] || "$root/scripts/make_demo_video.sh" "$demo"

step "1. cmake --install to $work/prefix"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
py_dir=$prefix/lib/python3/dist-packages
# framework's sub-libraries but core (headers only); hemiface::framework is an interface
# target over the nine.
for sub in util geometry stats io pose pipeline phantom training; do
  [ -e "$prefix/lib/libhemiface_$sub.a" ] || fail "the install lacks lib/libhemiface_$sub.a"
done
for file in bin/hemiface lib/libhemiface_backends.a lib/libhemiface_measures.a \
            lib/libhemiface_cli.a lib/cmake/hemiface/hemifaceConfig.cmake lib/cmake/hemiface/hemifaceConfigVersion.cmake \
            lib/cmake/hemiface/hemifaceTargets.cmake include/hemiface/framework/core/measure.h \
            include/hemiface/measures/builtin_measures.h include/hemiface/backends/builtin_trackers.h \
            include/hemiface/cli/measure_video.h share/man/man1/hemiface.1 lib/python3/dist-packages/hemiface/__init__.py \
            lib/hemiface/libhemiface_opencv_io.so; do
  [ -e "$prefix/$file" ] || fail "the install lacks $file"
done
ls "$py_dir"/hemiface/_hemiface.cpython-*.so >/dev/null || fail "the install lacks the Python extension module"
[ ! -e "$prefix/include/hemiface/backends/dlib/flat_shape_predictor.h" ] || fail "a header with dlib types is installed"
# Nothing may be read from the source or build tree: no path into them in the binaries, and
# the installed binary runs from an unrelated folder.
for binary in "$prefix/bin/hemiface" "$py_dir"/hemiface/_hemiface.cpython-*.so; do
  ! grep -qaF -e "$root" -e "$build" "$binary" || fail "$binary names the source or build tree"
done
(cd "$work" && "$prefix/bin/hemiface" measure "$demo" --out "$work/prefix-run" --quiet --no-report >/dev/null) ||
  fail "the installed binary could not measure the demo"
grep -q '"status": "complete"' "$work/prefix-run/summary.json" || fail "the installed binary's run is not complete"
# The report's thumbnails are written through the module of image and video files
# (framework/io/opencv_io.h), which the binary finds in ../lib/hemiface.
(cd "$work" && "$prefix/bin/hemiface" report "$work/prefix-run" >/dev/null) || fail "the installed binary could not write the report"
ls "$work/prefix-run/thumbnails/"*.jpg >/dev/null || fail "the installed binary's report has no thumbnails"

step "2. examples/custom_measure built outside the tree against the prefix"
cmake -S "$root/examples/custom_measure" -B "$work/example" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
grep -q "hemiface_DIR:PATH=$prefix/lib/cmake/hemiface" "$work/example/CMakeCache.txt" ||
  fail "find_package(hemiface) did not find the prefix's package"
nice -n 10 cmake --build "$work/example" -j2 >/dev/null
$python "$root/tests/examples/custom_measure_test.py" "$work/example/custom_measure" "$demo" "$work/custom"

step "3. the Python module from the prefix (PYTHONPATH) against the installed CLI"
(cd "$work" && PYTHONPATH=$py_dir $python -c "import hemiface, sys; sys.exit(0 if hemiface.__file__.startswith('$py_dir') else 1)") ||
  fail "import hemiface does not come from $py_dir"
PYTHONPATH=$py_dir HEMIFACE_EXECUTABLE=$prefix/bin/hemiface HEMIFACE_DEMO_VIDEO=$demo HEMIFACE_SOURCE_DIR=$root \
  HEMIFACE_TEST_DIR=$work/pytest HEMIFACE_EXPECT_MODULE_DIR=$py_dir \
  $python -m pytest -q -p no:cacheprovider "$root/tests/python/module_test.py" \
  -k "imported_from_the_expected_place or equals_the_cli or errors_carry_the_cli_message"
# An image folder, read in the Python process through the module of image and video files,
# which the extension module finds in ../../../hemiface (PREFIX/lib/hemiface).
mkdir -p "$work/photo"
cp /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg "$work/photo/"
(cd "$work" && PYTHONPATH=$py_dir $python -c "
import hemiface
table, summary = hemiface.measure('$work/photo', stills=True, pose_correction='none', as_dataframe=False)
assert summary['frames']['success'] == 1, summary['frames']
") || fail "the Python module from the prefix could not read a photo"

step "4. cpack -G DEB, apt-get install, /usr/bin/hemiface, man hemiface, import hemiface"
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/deb" >/dev/null)
version=$("$build/cli/hemiface" --version | cut -d' ' -f2)
deb=$work/deb/hemiface_${version}_amd64.deb
[ -f "$deb" ] || fail "cpack made no $deb: $(ls "$work/deb")"
depends=$(dpkg-deb -f "$deb" Depends)
for want in libdlib-data libdlib libopencv libboost-program-options python3-numpy; do
  grep -q "$want" <<<"$depends" || fail "Depends lacks $want: $depends"
done
cp "$deb" "$work/install.deb"
installed_deb=1
# Depends only: the Recommends (pandas, ...) would pull dozens of packages the removal leaves.
(cd "$work" && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq -o DPkg::Lock::Timeout=600 --no-install-recommends ./install.deb >/dev/null)
[ "$(command -v hemiface)" = /usr/bin/hemiface ] || fail "hemiface on PATH is '$(command -v hemiface)', not /usr/bin/hemiface"
(cd "$work" && /usr/bin/hemiface measure "$demo" --out "$work/deb-run" --quiet >/dev/null) ||
  fail "/usr/bin/hemiface could not measure the demo"
grep -q '"status": "complete"' "$work/deb-run/summary.json" || fail "/usr/bin/hemiface's run is not complete"
[ -f "$work/deb-run/report.html" ] || fail "/usr/bin/hemiface wrote no report.html"
cmp -s "$work/deb-run/frames.csv" "$work/prefix-run/frames.csv" ||
  fail "the .deb's binary and the prefix's measure the demo differently"
MANWIDTH=100 man hemiface 2>/dev/null | grep -q "COMMAND MEASURE" || fail "man hemiface does not show the page"
cmake -S "$root/examples/custom_measure" -B "$work/example-deb" >/dev/null
grep -q "hemiface_DIR:PATH=/usr/lib/cmake/hemiface" "$work/example-deb/CMakeCache.txt" ||
  fail "find_package(hemiface) does not find the package's /usr/lib/cmake/hemiface"
(cd / && $python -c "
import hemiface, sys
assert hemiface.__file__.startswith('/usr/lib/python3/dist-packages/hemiface/'), hemiface.__file__
table, summary = hemiface.measure('$demo', as_dataframe=False)
assert summary['status'] == 'complete' and table['success'].sum() > 200, summary['frames']
") || fail "python3 -c 'import hemiface' from the package"
step "ok: install, custom_measure, Python from the prefix, $(basename "$deb") ($(du -h "$deb" | cut -f1))"
