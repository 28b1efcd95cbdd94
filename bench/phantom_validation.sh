#!/usr/bin/env bash
# The dlib tracker against phantoms with known asymmetry (issue 3's validation, beyond the
# one phantom of the test suite): the default script on the Grace Hopper photo and on
# near-frontal, closed-mouth photos of ../shared/data/faces68 (warped from their annotated
# landmarks), each measured with the pretrained model at 1 and 7 boxes and mirror-averaged
# (--dlib-mirror, 1 box), and with a
# person-specific model ("personal"): `hemiface train --tracker dlib` on 20 evenly spaced
# frames of that phantom annotated with their true landmarks (the report's protocol, ~20
# hand-annotated frames of the subject). Prints, per phantom and tracker, the Pearson
# correlation and least-squares slope of procrustes_asym against injected_asym, on all 68
# points and on the 51 inner ones (--procrustes-regions brows,eyes,nose,mouth), and the
# ground truth's. Then, on Grace Hopper, the person-specific model trained on 10 and 40
# frames, and on the 20 frames less those of the left smile and the brow raise (an
# expression the annotated frames do not show). dlib was trained on the 300-W images faces68
# holds, so the pretrained model's values on those photos are optimistic.
# usage: bench/phantom_validation.sh [OUT_DIR]
# env:   BUILD_DIR      build folder with cli/hemiface (default: build in the project root)
#        HEMIFACE_DATA  data folder (default: ../shared/data from the project root)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup phantom_validation "${1:-}"
inner=brows,eyes,nose,mouth

# measured PHANTOM_DIR NAME MEASURE_ARGS...: measures the phantom's video with MEASURE_ARGS into
# PHANTOM_DIR/NAME, and the 51 inner points of those landmarks, replayed, into NAME_inner. It
# stops the script when a run fails; trackers are called as `measured ... || true`, since one
# that finds no face on any frame exits 8 and print_row reports the frames without one.
measured() {
  local dir=$1 name=$2
  shift 2
  "$hemiface" measure "$dir/video.avi" "$@" --pose-correction none --out "$dir/$name" --quiet --no-report --overwrite >/dev/null
  "$hemiface" measure "$dir/video.avi" --tracker replay --landmarks "$dir/$name/frames.csv" --procrustes-regions "$inner" \
    --pose-correction none --out "$dir/${name}_inner" --quiet --no-report --overwrite >/dev/null
}

# personal PHANTOM_DIR NAME COUNT [SEGMENTS_LEFT_OUT]: trains a dlib model on COUNT evenly
# spaced frames of the phantom with their true landmarks, less the frames of the given
# segments (comma-separated numbers of truth.csv's segment column), and measures the phantom
# with it into PHANTOM_DIR/NAME (and NAME_inner).
personal() {
  local dir=$1 name=$2 count=$3 leave_out=${4:-}
  "$hemiface" select-frames "$dir/video.avi" --rule even --count "$count" --annotate replay --landmarks "$dir/landmarks.csv" \
    --out "$dir/${name}_keys" --overwrite >/dev/null
  if [ -n "$leave_out" ]; then
    awk -F, -v out="$leave_out" 'BEGIN { n = split(out, s, ","); for (i = 1; i <= n; ++i) skip[s[i]] = 1 }
      NR > 1 && ($3 in skip) { printf "frame_%06d.pts\n", $1 }' "$dir/truth.csv" |
      while read -r pts; do rm -f "$dir/${name}_keys/$pts"; done
  fi
  "$hemiface" train --tracker dlib --images "$dir/${name}_keys" --out "$dir/$name.dat" --overwrite >/dev/null
  measured "$dir" "$name" --model "$dir/$name.dat" || true
}

# print_row NAME LABEL PHANTOM_DIR RESULTS: one row of the table.
print_row() {
  printf '%-22s %-16s %-30s %s\n' "$1" "$2" "$(pearson_slope "$3/truth.csv" "$3/$4/frames.csv")" \
    "$(pearson_slope "$3/truth.csv" "$3/${4}_inner/frames.csv")"
}

# row NAME PHANTOM_DIR: measures the phantom and prints its rows.
row() {
  local name=$1 dir=$2
  measured "$dir" truth --tracker replay --landmarks "$dir/landmarks.csv"
  print_row "$name" "truth" "$dir" truth
  for boxes in 1 7; do
    measured "$dir" "dlib$boxes" --dlib-box-samples "$boxes" || true
    print_row "$name" "dlib $boxes box" "$dir" "dlib$boxes"
  done
  measured "$dir" dlib1_mirror --dlib-mirror || true
  print_row "$name" "dlib 1, mirror" "$dir" dlib1_mirror
  personal "$dir" personal20 20
  print_row "$name" "personal, 20" "$dir" personal20
}

printf '%-22s %-16s %-30s %s\n' "phantom" "landmarks" "all 68: pearson slope" "inner 51: pearson slope"
"$hemiface" phantom --out "$out/grace_hopper" --overwrite >/dev/null
row grace_hopper "$out/grace_hopper"
# The person-specific model with fewer and more annotated frames, and without the frames of
# the left smile (segment 2) and the brow raise (segment 4).
gh="$out/grace_hopper"
personal "$gh" personal10 10
print_row grace_hopper "personal, 10" "$gh" personal10
personal "$gh" personal40 40
print_row grace_hopper "personal, 40" "$gh" personal40
personal "$gh" personal20_out 20 2,4
print_row grace_hopper "personal, 20-5" "$gh" personal20_out
echo "(personal, 20-5: the 20 frames less the $(( 20 - $(ls "$gh/personal20_out_keys" | grep -c '\.pts$') )) of the left smile and the brow raise)"
if [ ! -d "$data/faces68/train" ]; then
  echo "SKIPPED the faces68 phantoms: $data/faces68/train is absent"
  exit 0
fi
for photo in "${phantom_photos[@]}"; do
  "$hemiface" phantom --image "$data/faces68/train/$photo.jpg" --landmarks "$data/faces68/train/$photo.pts" \
    --out "$out/$photo" --overwrite >/dev/null
  row "$photo" "$out/$photo"
done
