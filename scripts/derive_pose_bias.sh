#!/usr/bin/env bash
# Derives framework/pose/data/dlib68_pose_bias.txt (framework/pose/tracker_pose_bias.h): a 3-D phantom
# (`hemiface phantom --render 3d`) of each near-frontal, closed-mouth photo of
# ../shared/data/faces68/train but the six that bench/phantom3d_validation.sh validates on
# (151 photos), turning from 0 to +30, -30 and back to 0 deg of yaw with no expression, is
# tracked by the pretrained dlib model (`hemiface measure`; a photo on whose phantom it finds
# no face is left out); hemiface_pose_bench refits each
# with the pose step and no bias removed and dumps the frontal points; scripts/derive_pose_bias.py
# fits the table. Deterministic: the same build gives the same file. About 20-30 minutes.
# usage: scripts/derive_pose_bias.sh OUT_FILE [WORK_DIR]
#   then: diff OUT_FILE framework/pose/data/dlib68_pose_bias.txt
# env:   BUILD_DIR (default build), HEMIFACE_DATA (default ../shared/data)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
data=${HEMIFACE_DATA:-$root/../shared/data}
out=${1:?usage: scripts/derive_pose_bias.sh OUT_FILE [WORK_DIR]}
work=${2:-$(mktemp -d /tmp/hemiface_pose_bias.XXXXXX)}
hemiface=$build/cli/hemiface
pose_bench=$build/bench/hemiface_pose_bench
model=/usr/share/dlib/shape_predictor_68_face_landmarks.dat
for f in "$hemiface" "$pose_bench"; do [ -x "$f" ] || { echo "derive_pose_bias: $f is not built" >&2; exit 2; }; done
[ -d "$data/faces68/train" ] || { echo "derive_pose_bias: $data/faces68/train is absent (set HEMIFACE_DATA)" >&2; exit 2; }
[ -f "$model" ] || { echo "derive_pose_bias: $model is absent (Debian's libdlib-data)" >&2; exit 2; }
mkdir -p "$work"
printf 'fps 25\n0.4 neutral\n2.0 turn yaw=30\n4.0 turn yaw=-30\n2.0 turn yaw=0\n' > "$work/turn.txt"
python3 "$root/scripts/derive_pose_bias.py" select "$data/faces68/train" > "$work/photos.txt"
dumps=()
n=0
total=$(wc -l < "$work/photos.txt")
while read -r photo; do
  n=$((n + 1))
  dir=$work/$photo
  if [ ! -f "$dir.dump" ] && [ ! -f "$dir.none" ]; then
    "$hemiface" phantom --render 3d --script "$work/turn.txt" --image "$data/faces68/train/$photo.jpg" \
      --landmarks "$data/faces68/train/$photo.pts" --out "$dir" --overwrite >/dev/null
    # dlib may find no face in any frame (exit 8), or too few to fit: that photo is left out.
    if "$hemiface" measure "$dir/video.avi" --out "$dir/dlib" --quiet --no-report --overwrite >/dev/null 2>&1 &&
       "$pose_bench" "$dir/dlib" --tracker-bias none --dump "$dir.dump.part" >/dev/null 2>&1; then
      mv "$dir.dump.part" "$dir.dump"
    else
      rm -f "$dir.dump.part"
      touch "$dir.none"
    fi
  fi
  if [ -f "$dir.dump" ]; then
    dumps+=("$dir.dump")
    echo "derive_pose_bias: $n/$total $photo" >&2
  else
    echo "derive_pose_bias: $n/$total $photo: no face tracked, left out" >&2
  fi
done < "$work/photos.txt"
python3 "$root/scripts/derive_pose_bias.py" fit --sha256 "$(sha256sum "$model" | cut -d' ' -f1)" "${dumps[@]}" > "$out"
echo "derive_pose_bias: wrote $out ($work holds the phantoms)" >&2
