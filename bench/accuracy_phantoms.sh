#!/usr/bin/env bash
# Accuracy against ground truth on many 3-D phantoms (issue 43, item 1, first step): for each of
# N judging faces of ../shared/data/faces68/train and each script of bench/accuracy_scripts/
#   (a) onesided_held  one-sided expressions of 0.3, 0.6 and 1.0 held at yaw -25, 0, +25 and
#                      at pitch +-12, neutral turns between
#   (b) turning        one-sided smiles at each 10-degree step of a turn from -30 to +30
#   (c) bilateral      bilateral smiles, brow raises, jaw opening and blinks, frontal and turned,
#                      with one one-sided smile and wink for reference
# a 3-D phantom (`hemiface phantom --render 3d --image FACE.jpg --landmarks FACE.pts`), measured
# twice with the default options: its true landmarks replayed (truth) and the default tracker
# (default). bench/accuracy_phantoms.py prints per face x script x measurement the Pearson r
# of procrustes_asym with injected_asym, the gain relative to the truth replay's, the CV of
# the per-segment gain and the neutral/peak ratio (their definitions: the .py's header), then
# per script x measurement the median and the worst. Asserts nothing.
#
# The faces: faces68's images with a .pts, sorted by name, every 5th (index % 5 == 4) is the
# judging part (bench/faces68_split.h's held-out part); of those the near-frontal, closed-mouth
# ones that scripts/derive_pose_bias.py selects (nose within 0.03 IOD of the eyes' midpoint
# along the eye line, roll < 0.1 rad, IOD >= 90 px, inner lips within 0.05 IOD; less the six
# photos of the phantom validations, cli_bench.sh's phantom_photos, looked at while tuning):
# 26 faces; N of them evenly spaced. (The pretrained dlib model's tracker bias was derived from
# the neutral turns of all of derive_pose_bias.py's photos, these included.)
#
# usage: bench/accuracy_phantoms.sh [N_FACES [OUT_DIR]]
# env:   FACES         N_FACES when not given (default 20)
#        SCRIPTS       script names of bench/accuracy_scripts (default: onesided_held turning bilateral)
#        JOBS          faces made and measured at once (default 2)
#        KEEP_VIDEOS   1 keeps each phantom's video.avi (default: deleted once measured)
#        BUILD_DIR     build folder with cli/hemiface (default: build in the project root)
#        HEMIFACE_DATA data folder (default: ../shared/data from the project root)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
count=${1:-${FACES:-20}}
cli_bench_setup accuracy_phantoms "${2:-}"
scripts_dir=$root/bench/accuracy_scripts
read -r -a scripts <<< "${SCRIPTS:-onesided_held turning bilateral}"
faces_dir=$data/faces68/train
[ -d "$faces_dir" ] || { echo "SKIPPED: $faces_dir is absent (the shared faces68 data)"; exit 0; }
for s in "${scripts[@]}"; do [ -f "$scripts_dir/$s.txt" ] || { echo "accuracy_phantoms: no script $scripts_dir/$s.txt" >&2; exit 2; }; done

echo "binary: $hemiface ($("$hemiface" --version 2>&1 | head -1), built $(date -u -r "$hemiface" +%Y-%m-%dT%H:%MZ))"
mapfile -t faces < <(python3 "$root/bench/accuracy_phantoms.py" select "$faces_dir" "$count")
echo "faces: ${#faces[@]} of faces68's judging part (index % 5 == 4), near-frontal, closed mouth: ${faces[*]}"
echo "scripts: ${scripts[*]} (bench/accuracy_scripts); measurements: truth (replay of the true landmarks), default (the default tracker); default options otherwise"

# one_face FACE: makes the face's phantoms and measures each twice; a failure is logged in
# OUT/FACE/SCRIPT/failed and the table marks that row.
one_face() {
  local face=$1 s dir
  for s in "${scripts[@]}"; do
    dir=$out/$face/$s
    mkdir -p "$dir"
    rm -f "$dir/failed"
    "$hemiface" phantom --render 3d --image "$faces_dir/$face.jpg" --landmarks "$faces_dir/$face.pts" \
      --script "$scripts_dir/$s.txt" --out "$dir" --overwrite >"$dir/phantom.log" 2>&1 || { echo phantom >>"$dir/failed"; continue; }
    "$hemiface" measure "$dir/video.avi" --tracker replay --landmarks "$dir/landmarks.csv" --no-report --quiet \
      --out "$dir/truth" --overwrite >"$dir/truth.log" 2>&1 || echo truth >>"$dir/failed"
    # The tracker exits 8 when it finds no face in any frame; the table counts frames without one.
    "$hemiface" measure "$dir/video.avi" --no-report --quiet --out "$dir/default" --overwrite >"$dir/default.log" 2>&1 ||
      echo default >>"$dir/failed"
    [ "${KEEP_VIDEOS:-0}" = 1 ] || rm -f "$dir/video.avi"
  done
}
export -f one_face
export hemiface out faces_dir scripts_dir KEEP_VIDEOS
export scripts_list="${scripts[*]}"
start=$(date +%s)
printf '%s\n' "${faces[@]}" |
  xargs -P "${JOBS:-2}" -I{} bash -c 'read -r -a scripts <<< "$scripts_list"; one_face "$1"' _ {}
echo "made and measured in $(($(date +%s) - start)) s (JOBS=${JOBS:-2})"
python3 "$root/bench/accuracy_phantoms.py" table "$out" "$scripts_dir" "${scripts[*]}" "${faces[@]}"
