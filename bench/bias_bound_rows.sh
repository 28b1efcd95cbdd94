# Sourced by bench/phantom_bias_bound.sh and bench/phantom3d_bias_bound.sh, after
# bench/cli_bench.sh. Each script defines how a phantom is measured and how its bounds are
# made, and this prints the bounds' table from them:
#   measured DIR NAME ARGS...          the phantom DIR/video.avi measured with ARGS into DIR/NAME
#   with_bias DIR SCALE OUT_CSV [jitter]  DIR/landmarks.csv plus SCALE times dlib's neutral
#                                      error (and, with "jitter", its frame-to-frame jitter)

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
