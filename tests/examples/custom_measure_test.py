#!/usr/bin/env python3
"""examples/custom_measure on a video: frames.csv gets its column, each tracked frame's value
is the mouth-corner height difference recomputed from that row's landmarks, and a bad input is
one line with hemiface's exit code. Used by CTest (the example built in the tree) and by
scripts/test-package.sh (built outside against the installed package).

usage: custom_measure_test.py CUSTOM_MEASURE_BINARY VIDEO WORK_DIR
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys


def fail(message):
    print(f"custom_measure_test: FAIL: {message}")
    sys.exit(1)


def expected_height(row):
    """The column's definition, from the row's landmarks (iBUG 68, subject's right/left)."""
    point = lambda i: (float(row[f"x_{i}"]), float(row[f"y_{i}"]))
    (rx, ry), (lx, ly) = point(36), point(45)
    (cx48, cy48), (cx54, cy54) = point(48), point(54)
    iod = math.hypot(lx - rx, ly - ry)
    down = (-(ly - ry) / iod, (lx - rx) / iod)
    return ((cx48 - cx54) * down[0] + (cy48 - cy54) * down[1]) / iod


def main():
    binary, video, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = os.path.join(work, "run")
    run = subprocess.run([binary, video, "--out", out, "--quiet", "--no-report"], capture_output=True, text=True)
    if run.returncode != 0:
        fail(f"exit code {run.returncode}: {run.stderr.strip()}")
    with open(os.path.join(out, "frames.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "mouth_corner_height" not in rows[0] or "procrustes_asym" not in rows[0]:
        fail(f"frames.csv lacks mouth_corner_height or procrustes_asym: {list(rows[0]) if rows else 'no rows'}")
    tracked = [r for r in rows if r["success"] == "1"]
    if len(tracked) < 0.9 * len(rows):
        fail(f"only {len(tracked)} of {len(rows)} frames tracked")
    worst = 0.0
    for r in rows:
        value = r["mouth_corner_height"]
        if r["success"] != "1":
            if value != "":
                fail(f"frame {r['frame']} has no face but a value {value!r}")
            continue
        # Landmarks are written to 1e-4 px: over an inter-ocular distance of ~100 px that is ~1e-6.
        difference = abs(float(value) - expected_height(r))
        worst = max(worst, difference)
        if difference > 1e-5:
            fail(f"frame {r['frame']}: mouth_corner_height {value}, from its landmarks {expected_height(r):.9f}")
        # A neutral face (the demo's photo keeps its expression): a corner higher by 10% of the
        # inter-ocular distance would be a tracking or sign error.
        if abs(float(value)) > 0.1:
            fail(f"frame {r['frame']}: mouth_corner_height {value} is not a neutral face's")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    names = [m["name"] for m in summary["measures"]]
    if names != ["procrustes", "mouth_corner_height"]:
        fail(f"summary.json measures are {names}")
    mean = summary["statistics"]["mouth_corner_height"]["mean"]

    missing = os.path.join(work, "no-such-video.mp4")
    bad = subprocess.run([binary, missing, "--out", os.path.join(work, "bad")], capture_output=True, text=True)
    lines = bad.stderr.strip().splitlines()
    if bad.returncode != 3 or len(lines) != 1 or not lines[0].startswith("custom_measure: ") or missing not in lines[0]:
        fail(f"a missing video: exit {bad.returncode}, stderr {bad.stderr!r} (want exit 3 and one line naming it)")
    print(f"custom_measure_test: ok: {len(tracked)}/{len(rows)} frames, mouth_corner_height mean {mean:.5f}, "
          f"largest difference from the landmarks {worst:.1e}")


if __name__ == "__main__":
    main()
