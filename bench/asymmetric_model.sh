#!/usr/bin/env bash
# Issue 18, a first small-scale experiment: does training a generic dlib shape predictor on
# mirrored and one-sidedly deformed faces (hemiface train --augment) make it read one-sided
# expressions more faithfully, and at what cost in accuracy? Trains on a subset of
# ../shared/data/faces68/train (sorted by name; every 5th image, index % 5 == 4, held out as in
# bench/generic_models_bench.cc; the six photos of bench/phantom_validation.sh's phantoms left
# out too; then COUNT of the rest, evenly spaced): without augmentation, with mirrors
# only and with mirrors plus one-sided deformations. Measures those models and the pretrained
# one on the default 2-D phantom (Grace Hopper, not in faces68) with --pose-correction none:
# Pearson and least-squares slope of procrustes_asym on injected_asym (all 68 points), as
# bench/phantom_validation.sh computes them; and on the held-out photos: hemiface eval's
# mean NME, failure rate (NME > 0.08) and ms per photo. Prints numbers, asserts nothing.
# The pretrained model was trained on the 300-W images faces68 holds (held-out ones
# included), so its NME there is optimistic.
# usage: bench/asymmetric_model.sh [OUT_DIR]
# env:   BUILD_DIR, HEMIFACE_DATA (cli_bench.sh); COUNT (training photos, default 200);
#        AUGMENT_COUNT (deformations per photo, default 2); SEED (default 1);
#        AUGMENT_ARGS (more options for the asymmetric model: --augment-shapes, weights...);
#        TRAIN_ARGS (dlib options for every trained model, default below);
#        MODELS (which to train, default "none mirror asymmetric");
#        REUSE (non-empty: a model whose .dat and .dat.json are in OUT_DIR is not trained again);
#        PHANTOMS (grace_hopper, the default: Grace Hopper's 2-D phantom; all: Grace Hopper and
#        the six photos of cli_bench.sh's phantom_photos, each 2-D and 3-D)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup asymmetric_model "${1:-}"
count=${COUNT:-200}
augment_count=${AUGMENT_COUNT:-2}
seed=${SEED:-1}
train_args=${TRAIN_ARGS:---dlib-cascade-depth 10 --dlib-trees 100 --dlib-boxes 4 --dlib-oversampling 10}
models=${MODELS:-none mirror asymmetric}
pretrained=/usr/share/dlib/shape_predictor_68_face_landmarks.dat
faces=$data/faces68/train
[ -d "$faces" ] || { echo "SKIPPED: $faces is absent"; exit 0; }
[ -d "$data/face3d" ] || { echo "SKIPPED: $data/face3d is absent"; exit 0; }
phantom_list=" ${phantom_photos[*]} "

# The split: links to the photos and their .pts files.
mkdir -p "$out/train" "$out/held_out"
mapfile -t all < <(cd "$faces" && ls -- *.jpg | LC_ALL=C sort)
pool=()
for i in "${!all[@]}"; do
  stem=${all[$i]%.jpg}
  if (( i % 5 == 4 )); then
    ln -sf "$faces/$stem.jpg" "$faces/$stem.pts" "$out/held_out/"
  elif [[ $phantom_list != *" $stem "* ]]; then
    pool+=("$stem")
  fi
done
(( count <= ${#pool[@]} )) || count=${#pool[@]}
for (( k = 0; k < count; ++k )); do
  stem=${pool[$(( k * ${#pool[@]} / count ))]}
  ln -sf "$faces/$stem.jpg" "$faces/$stem.pts" "$out/train/"
done
echo "training photos: $(ls "$out/train" | grep -c '\.pts$') (evenly spaced among ${#pool[@]}); held out: $(ls "$out/held_out" | grep -c '\.pts$')"
echo "dlib options: $train_args; deformations per photo: $augment_count; seed $seed${AUGMENT_ARGS:+; $AUGMENT_ARGS}"

# train NAME ARGS...: a model on the training photos, its time and training-image count.
train() {
  local name=$1
  shift
  if [ -n "${REUSE:-}" ] && [ -f "$out/$name.dat" ] && [ -f "$out/$name.dat.json" ]; then
    echo "reused $name: $out/$name.dat"
    return
  fi
  local start=$SECONDS
  # shellcheck disable=SC2086
  "$hemiface" train --tracker dlib --images "$out/train" $train_args "$@" --out "$out/$name.dat" --overwrite >"$out/$name.train.log"
  echo "trained $name: $(( SECONDS - start )) s, $(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); a=j['augmentation']; print(a['training_images'], 'training images,', a['mirrors'], 'mirrors,', a['deformations'], 'deformations,', a['unfitted_photos'], 'unfitted,', a['deformations_outside_image'], 'outside; augmentation', round(a['seconds'], 1), 's')" "$out/$name.dat.json")"
}

# share TRUTH_SLOPE "PEARSON SLOPE ...": the line with the slope as a share of the truth's appended.
share() { echo "$2" | awk -v t="$1" '{ printf "%s (%.0f%%)", $0, 100 * $2 / t }'; }

# The phantoms: grace_hopper_2d (the default 2-D script, --pose-correction none); with
# PHANTOMS=all also the six photos above (none of them in the training photos), and each of
# the seven as NAME_3d (the default 3-D script, the default pose step).
phantom_names=(grace_hopper_2d)
case ${PHANTOMS:-grace_hopper} in
  grace_hopper) ;;
  all)
    for photo in "${phantom_photos[@]}"; do phantom_names+=("${photo}_2d"); done
    phantom_names+=(grace_hopper_3d)
    for photo in "${phantom_photos[@]}"; do phantom_names+=("${photo}_3d"); done
    ;;
  *) echo "unknown PHANTOMS '$PHANTOMS'; known: grace_hopper, all" >&2; exit 2 ;;
esac
declare -A truth_slope
made=()
for ph in "${phantom_names[@]}"; do
  name=${ph%_*} kind=${ph##*_}
  source_args=()
  [ "$name" != grace_hopper ] && source_args=(--image "$faces/$name.jpg" --landmarks "$faces/$name.pts")
  render_args=()
  [ "$kind" = 3d ] && render_args=(--render 3d)
  if "$hemiface" phantom "${render_args[@]}" "${source_args[@]}" --out "$out/phantom/$ph" --overwrite >/dev/null; then
    made+=("$ph")
  else
    echo "$ph: the phantom could not be made"
  fi
done
phantom_names=("${made[@]}")

# pose_args PHANTOM: the pose step's option for that phantom's kind.
pose_args() { [ "${1##*_}" = 2d ] && echo "--pose-correction none"; true; }

# row NAME MODEL: each phantom's Pearson and slope (and its share of the truth's), the held-out NME.
row() {
  local name=$1 model=$2 ph
  for ph in "${phantom_names[@]}"; do
    # shellcheck disable=SC2046
    "$hemiface" measure "$out/phantom/$ph/video.avi" --model "$model" $(pose_args "$ph") --out "$out/phantom/$ph/$name" \
      --quiet --no-report --overwrite >/dev/null || true
    printf '%-12s %-30s %s\n' "$name" "$ph" "$(share "${truth_slope[$ph]}" "$(pearson_slope "$out/phantom/$ph/truth.csv" "$out/phantom/$ph/$name/frames.csv")")"
  done
  local nme
  nme=$("$hemiface" eval --tracker dlib --model "$model" --images "$out/held_out" --out "$out/eval_$name" --overwrite |
    grep -o 'NME mean [0-9.]*, median [0-9.]*; failure rate (NME > 0.08) [0-9.]*%; [0-9.]* ms per photo')
  printf '%-12s %-30s %s\n' "$name" "held-out faces68" "$nme"
}

for name in $models; do
  case $name in
    none) train none ;;
    mirror) train mirror --augment mirror ;;
    asymmetric)
      # shellcheck disable=SC2086
      train asymmetric --augment asymmetric --face3d "$data/face3d" --augment-count "$augment_count" --augment-seed "$seed" ${AUGMENT_ARGS:-}
      ;;
    *) echo "unknown model '$name' in MODELS; known: none, mirror, asymmetric" >&2; exit 2 ;;
  esac
done

echo
printf '%-12s %-30s %s\n' "model" "phantom" "pearson slope (share of the truth's)"
for ph in "${phantom_names[@]}"; do
  # shellcheck disable=SC2046
  "$hemiface" measure "$out/phantom/$ph/video.avi" --tracker replay --landmarks "$out/phantom/$ph/landmarks.csv" $(pose_args "$ph") \
    --out "$out/phantom/$ph/truth" --quiet --no-report --overwrite >/dev/null
  truth_line=$(pearson_slope "$out/phantom/$ph/truth.csv" "$out/phantom/$ph/truth/frames.csv")
  truth_slope[$ph]=$(echo "$truth_line" | awk '{ print $2 }')
  printf '%-12s %-30s %s\n' "truth" "$ph" "$(share "${truth_slope[$ph]}" "$truth_line")"
done
row pretrained "$pretrained"
for name in $models; do row "$name" "$out/$name.dat"; done
