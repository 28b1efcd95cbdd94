# Sourced by bench/phantom_bias_bound.sh and bench/phantom3d_bias_bound.sh, after
# bench/cli_bench.sh. Each script defines how a phantom is measured,
#   measured DIR NAME ARGS...   the phantom DIR/video.avi measured with ARGS into DIR/NAME,
# and sets bias_bound_neutral (how dlib's error on the neutral face is taken, below); this
# makes the bounds and prints their table.

# with_bias DIR SCALE OUT_CSV [jitter]: DIR/landmarks.csv plus SCALE times dlib's error on the
# neutral face, taken as $bias_bound_neutral says:
#   segment0      its mean over the neutral segment (segment 0), the same for every frame;
#   nearest_pose  for each frame, its mean over the 5 expression-free frames (no amount on
#                 either side) nearest to it in true pitch, yaw and roll.
# With "jitter", also each frame's error less its 7-frame moving mean (frames dlib did not
# track are left out).
with_bias() {
  python3 - "$1" "$2" "$3" "${4:-}" "${bias_bound_neutral:?set by the script that sources this file}" <<'PY'
import csv, sys
folder, scale, out, jitter, neutral_mode = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4] == "jitter", sys.argv[5]
truth_rows = list(csv.DictReader(open(folder + "/truth.csv")))
truth = list(csv.DictReader(open(folder + "/landmarks.csv")))
tracked = list(csv.DictReader(open(folder + "/dlib/frames.csv")))
coordinates = [f"{a}_{i}" for a in "xy" for i in range(68)]
errors = [{c: float(r[c]) - float(t[c]) for c in coordinates} if r["success"] == "1" else None
          for t, r in zip(truth, tracked)]
def mean_error(frames):
    return {c: sum(errors[j][c] for j in frames) / len(frames) for c in coordinates}
if neutral_mode == "segment0":
    neutral = [k for k, t in enumerate(truth_rows) if t["segment"] == "0" and errors[k] is not None]
    if not neutral:
        sys.exit(f"{folder}: dlib found no face on the neutral segment")
    constant = mean_error(neutral)
    bias_of = lambda k: constant
elif neutral_mode == "nearest_pose":
    pose = [tuple(float(t[k]) for k in ("pitch_deg", "yaw_deg", "roll_deg")) for t in truth_rows]
    neutral = [k for k, t in enumerate(truth_rows)
               if float(t["amount_left"]) == 0 and float(t["amount_right"]) == 0 and errors[k] is not None]
    if len(neutral) < 5:
        sys.exit(f"{folder}: dlib tracked fewer than 5 expression-free frames")
    bias_of = lambda k: mean_error(sorted(neutral, key=lambda j: sum((a - b) ** 2 for a, b in zip(pose[j], pose[k])))[:5])
else:
    sys.exit(f"unknown bias_bound_neutral '{neutral_mode}'")
writer = csv.DictWriter(open(out, "w", newline=""), fieldnames=list(truth[0].keys()))
writer.writeheader()
for k, t in enumerate(truth):
    row = dict(t)
    if jitter and errors[k] is None:
        row["success"] = "0"
        writer.writerow(row)
        continue
    bias = bias_of(k)
    near = [e for e in errors[max(0, k - 3):k + 4] if e is not None]
    for c in coordinates:
        shake = errors[k][c] - sum(e[c] for e in near) / len(near) if jitter else 0.0
        row[c] = f"{float(t[c]) + scale * bias[c] + shake:.4f}"
    writer.writerow(row)
PY
}

# bias_bound_share DIR NAME TRUTH_FIT: "pearson slope (share%)" of DIR/NAME against TRUTH_FIT's slope.
bias_bound_share() {
  local fit
  fit=$(pearson_slope "$1/truth.csv" "$1/$2/frames.csv")
  awk -v fit="$fit" -v truth="$3" 'BEGIN { split(fit, f, " "); split(truth, t, " "); printf "%s (%.0f%%)", fit, 100 * f[2] / t[2] }'
}

# bias_bound_header: the table's header line.
bias_bound_header() { printf '%-20s %-14s %-40s %-22s %-22s %s\n' phantom truth dlib "neutral error" half "+ jitter"; }

# bias_bound_row NAME DIR: the truth, dlib and the three bounds measured on the phantom in DIR,
# and the table's line for them.
bias_bound_row() {
  local name=$1 dir=$2
  measured "$dir" truth --tracker replay --landmarks "$dir/landmarks.csv"
  measured "$dir" dlib || true
  for scale in 1 0.5; do
    with_bias "$dir" "$scale" "$dir/bias_$scale.csv"
    measured "$dir" "bias_$scale" --tracker replay --landmarks "$dir/bias_$scale.csv"
  done
  with_bias "$dir" 1 "$dir/jitter.csv" jitter
  measured "$dir" jitter --tracker replay --landmarks "$dir/jitter.csv"
  local truth
  truth=$(pearson_slope "$dir/truth.csv" "$dir/truth/frames.csv")
  printf '%-20s %-14s %-40s %-22s %-22s %s\n' "$name" "$truth" "$(bias_bound_share "$dir" dlib "$truth")" \
    "$(bias_bound_share "$dir" bias_1 "$truth")" "$(bias_bound_share "$dir" bias_0.5 "$truth")" \
    "$(bias_bound_share "$dir" jitter "$truth")"
}
