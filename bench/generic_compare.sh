#!/usr/bin/env bash
# Generic (many-person) AAM and ASM against the pretrained dlib tracker on a real video:
# `hemiface train --tracker aam|asm` on the training part of ../shared/data/faces68/train (the
# split of hemiface_generic_models_bench: the sorted names, every 5th held out), then
# `hemiface compare VIDEO --trackers dlib,aam,asm` and, for each pair, the frames both
# tracked and their landmark disagreement (mean NME over the IOD), from agreement.json; the
# same with --init dlib (the models refining dlib's landmarks). Asserts nothing.
# usage: bench/generic_compare.sh [VIDEO]   (default: talking_face.mp4 of the shared data)
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh); AAM_TRAIN, ASM_TRAIN: train's options
#        (default: --augment mirror for both, the AAM of gradient orientations with 60% of the
#        texture variance, the ASM's learnt search); COMPARE: compare's (default: the AAM's
#        regression fitter, the better of its two on the held-out photos)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup generic_compare ""
video=${1:-$data/videos/talking_face.mp4}
[ -f "$video" ] || { echo "SKIPPED: $video is absent"; exit 0; }
faces=$data/faces68/train
[ -d "$faces" ] || { echo "SKIPPED: $faces is absent"; exit 0; }

# The training part: every image whose index in the sorted .pts list is not 4 mod 5.
mkdir -p "$out/train"
index=0
for pts in $(ls "$faces"/*.pts | sort); do
  if [ $((index % 5)) -ne 4 ]; then
    stem=${pts%.pts}
    ln -s "$pts" "$out/train/"
    ln -s "$stem.jpg" "$out/train/"
  fi
  index=$((index + 1))
done
aam_train=${AAM_TRAIN:---augment mirror --aam-features igo --aam-texture-variance 0.6}
compare_options=${COMPARE:---aam-fitter regression}
asm_train=${ASM_TRAIN:---augment mirror --asm-fitter regression}
for tracker in aam asm; do
  start=$(date +%s.%N)
  options=$aam_train
  [ "$tracker" = asm ] && options=$asm_train
  # shellcheck disable=SC2086  # the options are words
  "$hemiface" train --tracker "$tracker" $options --images "$out/train" --out "$out/generic.$tracker" >/dev/null 2>&1
  printf "trained the generic %s (%s) on %d images in %.1f s\n" "$tracker" "$options" "$(ls "$out/train"/*.pts | wc -l)" \
    "$(echo "$(date +%s.%N) - $start" | bc)"
done

for init in box dlib; do
  # shellcheck disable=SC2086  # the options are words
  "$hemiface" compare "$video" --trackers dlib,aam,asm --model-aam "$out/generic.aam" --model-asm "$out/generic.asm" \
    --init "$init" $compare_options --no-report -q --out "$out/compare_$init" >/dev/null
  echo "-- compare options: --init $init $compare_options"
  echo "-- $(basename "$video"), aam and asm started from: $init"
  python3 - "$out/compare_$init" <<'PY'
import json, pathlib, sys
folder = pathlib.Path(sys.argv[1])
agreement = json.loads((folder / "agreement.json").read_text())
for t in ("dlib", "aam", "asm"):
    s = json.loads((folder / t / "summary.json").read_text())
    print(f"  {t:5s} tracked {s['frames']['success']} of {s['frames']['total']} frames")
for pair in agreement["pairs"]:
    print(f"  {pair['tracker_a']} - {pair['tracker_b']}: {pair['frames']['both']} frames both tracked, "
          f"landmark NME mean {pair['landmarks']['mean_nme']:.4f}")
PY
done
