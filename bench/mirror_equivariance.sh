#!/usr/bin/env bash
# How much of a video's asymmetry and side comes from the tracker rather than the face: the
# video and its mirror image (ffmpeg hflip; both re-encoded alike, x264 crf 12) measured with
# the dlib tracker, as it is and with --dlib-mirror (mirror averaging). For a tracker that
# treats both sides alike, the mirrored video reads the same asymmetry frame by frame and the
# opposite laterality and yaw. Per variant it prints, over the frames tracked in both videos:
#   - procrustes_asym (pose-corrected), procrustes_asym_image, procrustes_asym_mouth: the
#     mean, and the mean and RMS of (video - mirrored) frame by frame;
#   - movement_laterality and pose_Ry: the mean and sd of (video + mirrored) / 2 (0 if the
#     tracker favours neither side), and the share of frames > 0 in each (sum 1 if so);
#   - on the video, issue 15's pose check: Pearson r of |pose_Ry| and procrustes_asym, and
#     the mean procrustes_asym of the most-turned quarter of frames over the least-turned's.
# Prints numbers only; the "Mirror averaging" table of docs/trackers.md comes from it.
# usage: bench/mirror_equivariance.sh [OUT_DIR]       (about 2 minutes on 2 cores)
# env:   BUILD_DIR, HEMIFACE_DATA (see bench/cli_bench.sh); VIDEO (default talking_face.mp4)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/cli_bench.sh"
cli_bench_setup mirror_equivariance "${1:-}"
name=${VIDEO:-talking_face.mp4}
cli_bench_need_videos "$name"
ffmpeg -loglevel error -y -i "$data/videos/$name" -c:v libx264 -crf 12 "$out/video.mp4"
ffmpeg -loglevel error -y -i "$data/videos/$name" -vf hflip -c:v libx264 -crf 12 "$out/mirrored.mp4"
echo "video: $name"
for variant in single mirror; do
  flags=() label="one prediction per frame"
  [ "$variant" = single ] || { flags=(--dlib-mirror); label="mirror-averaged (--dlib-mirror)"; }
  for side in video mirrored; do
    "$hemiface" measure "$out/$side.mp4" -m all --neutral-frame 0 "${flags[@]}" --out "$out/$variant-$side" \
      --overwrite --no-report --quiet >/dev/null
  done
  echo "== dlib tracker, $label"
  python3 - "$out/$variant-video/frames.csv" "$out/$variant-mirrored/frames.csv" <<'EOF'
import csv, math, sys

def frames(path):
    return {int(r["frame"]): r for r in csv.DictReader(open(path)) if r["success"] == "1"}

a, b = frames(sys.argv[1]), frames(sys.argv[2])
both = sorted(set(a) & set(b))
print(f"  frames tracked in both: {len(both)}")

def pairs(column):
    out = []
    for k in both:
        x, y = a[k].get(column, ""), b[k].get(column, "")
        if x not in ("", "nan") and y not in ("", "nan"):
            out.append((float(x), float(y)))
    return out

for column in ("procrustes_asym", "procrustes_asym_image", "procrustes_asym_mouth"):
    p = pairs(column)
    d = [x - y for x, y in p]
    print(f"  {column}: mean {sum(x for x, _ in p) / len(p):.4f}; video - mirrored: mean {sum(d) / len(d):+.5f}, "
          f"RMS {math.sqrt(sum(v * v for v in d) / len(d)):.5f}")
for column in ("movement_laterality", "pose_Ry"):
    p = pairs(column)
    s = [(x + y) / 2 for x, y in p]
    mean = sum(s) / len(s)
    sd = math.sqrt(sum((v - mean) ** 2 for v in s) / len(s))
    up_a = sum(x > 0 for x, _ in p) / len(p)
    up_b = sum(y > 0 for _, y in p) / len(p)
    print(f"  {column}: mean |video| {sum(abs(x) for x, _ in p) / len(p):.4f}; (video + mirrored) / 2: mean {mean:+.4f}, "
          f"sd {sd:.4f}; share > 0: video {up_a:.3f}, mirrored {up_b:.3f} (sum {up_a + up_b:.3f})")
turn = [(abs(float(a[k]["pose_Ry"])), float(a[k]["procrustes_asym"])) for k in both
        if a[k].get("pose_Ry", "") not in ("", "nan") and a[k].get("procrustes_asym", "") not in ("", "nan")]
n = len(turn)
mx, my = sum(x for x, _ in turn) / n, sum(y for _, y in turn) / n
r = sum((x - mx) * (y - my) for x, y in turn) / math.sqrt(sum((x - mx) ** 2 for x, _ in turn) * sum((y - my) ** 2 for _, y in turn))
by_turn = [y for _, y in sorted(turn)]
quarter = n // 4
ratio = (sum(by_turn[-quarter:]) / quarter) / (sum(by_turn[:quarter]) / quarter)
print(f"  video: r(|pose_Ry|, procrustes_asym) {r:+.3f}; most- / least-turned quarter {ratio:.2f}")
EOF
done
