#!/usr/bin/env python3
"""scripts/derive_pose_bias.py on inputs with a known answer: `fit` on dumps of symmetric faces
with their own constant asymmetry, a known mirror-consistent slope per point and noise, over
an uneven range of yaw, recovers the slope; `select` keeps a near-frontal closed-mouth photo and
drops a rolled one, an open mouth, a small face and the validation photos. Exit 0 on success."""
import math
import os
import random
import subprocess
import sys
import tempfile

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
script = os.path.join(root, "scripts", "derive_pose_bias.py")
sys.path.insert(0, os.path.join(root, "scripts"))
from derive_pose_bias import PARTNER  # noqa: E402

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAILED: " + what)


rng = random.Random(7)
# A known slope, mirror-consistent: x the partner's, y the partner's negative.
slope = [[0.0, 0.0] for _ in range(68)]
for i in range(68):
    p = PARTNER[i]
    if p < i:
        continue
    x, y = rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)
    slope[i] = [x, y]
    slope[p] = [x, -y if p != i else 0.0]
    if p == i:
        slope[i][1] = 0.0
work = tempfile.mkdtemp(prefix="hemiface_pose_bias_test.")
dumps = []
for face in range(4):
    base = [(rng.uniform(-1, 1), rng.uniform(-1, 1)) for _ in range(68)]
    own = [(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)) for _ in range(68)]  # the face's own asymmetry
    path = os.path.join(work, "face%d.dump" % face)
    with open(path, "w") as out:
        for frame in range(150):
            t = rng.uniform(-0.3, 0.5)  # more frames turned one way than the other
            fields = [str(frame), "%.6f" % t]
            for i in range(68):
                q = base[PARTNER[i]]
                sym = ((base[i][0] - q[0]) / 2, (base[i][1] + q[1]) / 2)  # a symmetric shape
                x = sym[0] + own[i][0] + slope[i][0] * t + rng.gauss(0, 0.002)
                y = sym[1] + own[i][1] + slope[i][1] * t + rng.gauss(0, 0.002)
                fields += ["%.6f" % x, "%.6f" % y]
            fields += ["0.01", "-0.02"]
            out.write(" ".join(fields) + "\n")
    dumps.append(path)
result = subprocess.run([sys.executable, script, "fit", "--sha256", "abc"] + dumps, capture_output=True, text=True)
check(result.returncode == 0, "fit exits 0 (stderr: %s)" % result.stderr.strip())
lines = result.stdout.splitlines()
check(lines[:1] == ["hemiface-tracker-bias 1"], "the header")
check("faces 4" in lines and "model_sha256 abc" in lines and "points 68" in lines, "faces, hash and points lines")
rows = [l.split() for l in lines if l and l[0].isdigit()]
check(len(rows) == 68, "68 point lines, got %d" % len(rows))
worst = 0.0
for i, row in enumerate(rows):
    worst = max(worst, abs(float(row[1]) - slope[i][0]), abs(float(row[2]) - slope[i][1]))
print("largest slope error: %.5f per radian" % worst)
check(worst < 0.003, "the known slopes are recovered (largest error %.5f)" % worst)
bad = subprocess.run([sys.executable, script, "fit", "--sha256", "abc", os.path.join(work, "none.dump")],
                     capture_output=True, text=True)
check(bad.returncode != 0, "a missing dump fails")
with open(os.path.join(work, "short.dump"), "w") as out:
    out.write("0 0.1 0.5 0.5\n")
bad = subprocess.run([sys.executable, script, "fit", "--sha256", "abc", os.path.join(work, "short.dump")],
                     capture_output=True, text=True)
check(bad.returncode != 0 and "expected 140 fields" in bad.stderr, "a malformed dump is refused with a message")

# select: a frontal, closed-mouth face of IOD 100 px; the same rolled, with the mouth open,
# small, and under a validation photo's name.
photos = os.path.join(work, "faces68")
os.makedirs(photos)


def face(scale, roll, mouth):
    points = []
    for i in range(68):
        x, y = 0.0, 0.0
        if i == 36:
            x = -50
        elif i == 45:
            x = 50
        elif i == 30:
            y = 40
        elif i in (61, 62, 63):
            y = 80
        elif i in (65, 66, 67):
            y = 80 + mouth
        else:
            x, y = rng.uniform(-60, 60), rng.uniform(-60, 100)
        c, s = math.cos(roll), math.sin(roll)
        points.append((300 + scale * (c * x - s * y), 300 + scale * (s * x + c * y)))
    return "version: 1\nn_points: 68\n{\n" + "".join("%.2f %.2f\n" % p for p in points) + "}\n"


for name, text in (("a_frontal", face(1, 0, 1)), ("b_rolled", face(1, 0.2, 1)), ("c_open", face(1, 0, 20)),
                   ("d_small", face(0.5, 0, 0.5)), ("lfpw_image_0017", face(1, 0, 1))):
    with open(os.path.join(photos, name + ".pts"), "w") as out:
        out.write(text)
chosen = subprocess.run([sys.executable, script, "select", photos], capture_output=True, text=True).stdout.split()
check(chosen == ["a_frontal"], "select keeps only the frontal closed-mouth face, got %s" % chosen)
print("derive_pose_bias_test: %s" % ("FAILED" if failures else "passed"))
sys.exit(1 if failures else 0)
