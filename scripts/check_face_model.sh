#!/usr/bin/env bash
# Checks that the shipped 3-D face model (framework/pose/data/face3d_ibug68.txt) and face mesh
# (framework/pose/data/face3d_mesh.txt) are exactly what scripts/derive_face_model.py and
# scripts/derive_face_mesh.py derive from ../shared/data/face3d (or $HEMIFACE_DATA/face3d),
# and that ICT-FaceKit's licence beside it is the data's. Exit 77 (CTest: skipped) when the
# data are absent.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
data=${HEMIFACE_DATA:-$root/../shared/data}
if [ ! -f "$data/face3d/landmarks68.csv" ]; then
  echo "SKIPPED: $data/face3d is absent (set HEMIFACE_DATA); the shipped face model was not checked"
  exit 77
fi
derived=$(mktemp)
trap 'rm -f "$derived"' EXIT
python3 "$root/scripts/derive_face_model.py" --face3d "$data/face3d" --out "$derived" 2>/dev/null
cmp "$derived" "$root/framework/pose/data/face3d_ibug68.txt"
python3 "$root/scripts/derive_face_mesh.py" --face3d "$data/face3d" --out "$derived" 2>/dev/null
cmp "$derived" "$root/framework/pose/data/face3d_mesh.txt"
cmp "$data/face3d/LICENSE" "$root/framework/pose/data/LICENSE.face3d"
echo "face model and mesh: framework/pose/data/face3d_ibug68.txt and face3d_mesh.txt are what scripts/derive_face_model.py and derive_face_mesh.py derive from $data/face3d"
