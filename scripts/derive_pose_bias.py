#!/usr/bin/env python3
"""The tracker pose bias (framework/pose/tracker_pose_bias.h) from 3-D phantoms.

  derive_pose_bias.py select FACES68_DIR
      the near-frontal, closed-mouth photos of faces68 (nose tip within 3% of the inter-ocular
      distance (IOD) of the eyes' midpoint along the eye line, roll < 0.1 rad, IOD >= 90 px,
      inner lips within 5% of the IOD), less the six that bench/phantom3d_validation.sh
      validates on, one name per line
  derive_pose_bias.py fit --sha256 HEX DUMP...
      the table, on stdout, from hemiface_pose_bench --dump files of symmetric faces turning
      (one per face)

Each dump line is: frame, pose_Ry (radians), the 68 frontal points over their IOD, pitch,
roll. The face is symmetric and shows no expression, so what its frontal view does with the
yaw is the tracker's. Each frame p is compared with its mirror image m(p) (x -> -x, points
relabelled by the iBUG mirror pairs): for a symmetric shape plus a mirror-consistent slope a
(a partner's x slope equals its own, its y slope is the negative), p_i - m(p)_i = 2 a_i t plus
a constant (what the face, or the tracker at 0 deg, holds of asymmetry). Per point and axis,
the least-squares slope on the yaw t with a constant per face, pooled over the faces:
    a_i = sum_faces sum_t (t - mean t) (d_i - mean d_i) / (2 sum_faces sum_t (t - mean t)^2),
    d_i = p_i - m(p)_i,
so no frontal reference frame is needed, and the table is mirror-consistent by construction
(0 for y on the midline).
"""
import glob
import math
import os
import sys

PAIRS = [(0, 16), (1, 15), (2, 14), (3, 13), (4, 12), (5, 11), (6, 10), (7, 9), (17, 26), (18, 25), (19, 24),
         (20, 23), (21, 22), (36, 45), (37, 44), (38, 43), (39, 42), (40, 47), (41, 46), (31, 35), (32, 34),
         (48, 54), (49, 53), (50, 52), (60, 64), (61, 63), (59, 55), (58, 56), (67, 65)]
PARTNER = list(range(68))
for a, b in PAIRS:
    PARTNER[a], PARTNER[b] = b, a
VALIDATION = {"helen_107288942_1", "helen_1422700214_1", "helen_212409770_1", "lfpw_image_0017", "lfpw_image_0327",
              "lfpw_image_0568"}


def read_pts(path):
    text = open(path).read()
    values = [float(v) for v in text.split("{")[1].split("}")[0].split()]
    return [(values[2 * i], values[2 * i + 1]) for i in range(len(values) // 2)]


def select(directory):
    for path in sorted(glob.glob(os.path.join(directory, "*.pts"))):
        p = read_pts(path)
        if len(p) != 68:
            continue
        a, b = p[36], p[45]
        iod = math.hypot(b[0] - a[0], b[1] - a[1])
        ex, ey = (b[0] - a[0]) / iod, (b[1] - a[1]) / iod
        mx, my = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
        nose = ((p[30][0] - mx) * ex + (p[30][1] - my) * ey) / iod
        roll = math.atan2(b[1] - a[1], b[0] - a[0])
        lips = max(math.hypot(p[61 + k][0] - p[67 - k][0], p[61 + k][1] - p[67 - k][1]) for k in range(3)) / iod
        name = os.path.basename(path)[:-4]
        if abs(nose) < 0.03 and abs(roll) < 0.1 and iod >= 90 and lips < 0.05 and name not in VALIDATION:
            print(name)


def read_dump(path):
    frames = []
    for line in open(path):
        v = line.split()
        if len(v) != 2 + 2 * 68 + 2:
            sys.exit("derive_pose_bias: %s: expected %d fields per line, got %d" % (path, 2 + 2 * 68 + 2, len(v)))
        p = [(float(v[2 + 2 * i]), float(v[3 + 2 * i])) for i in range(68)]
        # The frame less its mirror image, per point: twice the slope times the yaw, plus a constant.
        frames.append((float(v[1]), [(p[i][0] + p[PARTNER[i]][0], p[i][1] - p[PARTNER[i]][1]) for i in range(68)]))
    return frames


def fit(sha256, dumps):
    numerator = [[0.0, 0.0] for _ in range(68)]
    denominator = 0.0
    count = 0
    faces = 0
    for path in dumps:
        if not os.path.isfile(path):
            sys.exit("derive_pose_bias: no dump '%s'" % path)
        frames = read_dump(path)
        if not frames:
            continue
        n = len(frames)
        mean_t = sum(t for t, _ in frames) / n
        mean_d = [[sum(d[i][k] for _, d in frames) / n for k in (0, 1)] for i in range(68)]
        for t, d in frames:
            for i in range(68):
                for k in (0, 1):
                    numerator[i][k] += (t - mean_t) * (d[i][k] - mean_d[i][k])
            denominator += 2 * (t - mean_t) ** 2
        count += n
        faces += 1
    if faces == 0 or denominator <= 0:
        sys.exit("derive_pose_bias: no turning frames in the dumps")
    print("hemiface-tracker-bias 1")
    print("# Derived by scripts/derive_pose_bias.sh: the pretrained dlib model on 3-D phantoms (hemiface phantom")
    print("# --render 3d) of %d near-frontal faces68 photos turning from 0 to +-30 deg of yaw, %d frames." % (faces, count))
    print("name dlib68")
    print("tracker dlib")
    print("model_sha256 %s" % sha256)
    print("scheme ibug68")
    print("normalisation 36 45")
    print("faces %d" % faces)
    print("points 68")
    print("# point, frontal displacement per radian of pose_Ry over the inter-ocular distance: x, y")
    for i in range(68):
        x, y = (numerator[i][k] / denominator for k in (0, 1))
        print("%d %.5f %.5f" % (i, x + 0.0, y + 0.0))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "select":
        select(sys.argv[2])
    elif len(sys.argv) >= 5 and sys.argv[1] == "fit" and sys.argv[2] == "--sha256":
        fit(sys.argv[3], sys.argv[4:])
    else:
        sys.exit(__doc__)
