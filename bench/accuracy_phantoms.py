#!/usr/bin/python3
"""The faces and the table of bench/accuracy_phantoms.sh (standard library only).

  accuracy_phantoms.py select FACES_DIR N   the judging faces, one a line
  accuracy_phantoms.py table OUT_DIR SCRIPTS_DIR "SCRIPT ..." FACE...

Definitions, per face x script x measurement (OUT/FACE/SCRIPT/{truth,default}/frames.csv
against OUT/FACE/SCRIPT/truth.csv), over the frames with a procrustes_asym value:
  face      share of the frames with a value
  r         Pearson r of procrustes_asym with injected_asym
  slope     least-squares slope of procrustes_asym on injected_asym (the gain)
  gain/tr   slope / the truth replay's slope on the same phantom (1 for the truth itself)
  base      the neutral baseline: median of procrustes_asym over the neutral frames (the
            segments `neutral` and `turn` of the script, where nothing is injected)
  seg CV    coefficient of variation (sample sd / mean) of the per-segment gains of the
            one-sided segments (smile, brow, eye_close, mouth_pull with side=left|right, or a
            blend of _L or of _R shapes only): (max procrustes_asym in the segment - base) /
            max injected_asym in the segment
  neu/peak  max procrustes_asym over the neutral frames / median over the one-sided segments of
            their max procrustes_asym
  sym/peak  (max procrustes_asym over the bilateral segments - base) / median over the
            one-sided segments of (their max - base); only for scripts with bilateral segments
Summary per script x measurement: the median over the faces and the worst (r, face: the
lowest; slope, gain/tr: the farthest from 1 in ratio, a value <= 0 the farthest; base, seg CV,
neu/peak, sym/peak: the highest).
"""
import contextlib
import csv
import io
import math
import os
import statistics
import sys


def select(directory, count):
    """faces68's judging part (sorted names with a .pts, index % 5 == 4, as bench/faces68_split)
    among scripts/derive_pose_bias.py's near-frontal, closed-mouth photos (which leave out the
    six of the phantom validations); `count` of them evenly spaced."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
    import derive_pose_bias
    listed = io.StringIO()
    with contextlib.redirect_stdout(listed):
        derive_pose_bias.select(directory)
    eligible = set(listed.getvalue().split())
    names = sorted(f[:-4] for f in os.listdir(directory) if f.endswith(".pts"))
    chosen = [name for index, name in enumerate(names) if index % 5 == 4 and name in eligible]
    if count >= len(chosen):
        return chosen
    return [chosen[int(k * len(chosen) / count)] for k in range(count)]


def segment_kinds(script_path):
    """Per segment of the script, in order: 'neutral', 'onesided' or 'bilateral'."""
    kinds = []
    for line in open(script_path):
        tokens = line.split("#", 1)[0].split()
        if not tokens or tokens[0] == "fps":
            continue
        expression, keys = tokens[1], dict(t.split("=", 1) for t in tokens[2:])
        if expression in ("neutral", "turn", "pan"):
            kinds.append("neutral")
        elif expression == "blend":
            sides = {name[-2:] for name in keys}
            kinds.append("onesided" if sides in ({"_L"}, {"_R"}) else "bilateral")
        else:
            kinds.append("onesided" if keys.get("side", "both") in ("left", "right") else "bilateral")
    return kinds


def pearson_slope(x, y):
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    sxx, syy = sum((a - mx) ** 2 for a in x), sum((b - my) ** 2 for b in y)
    r = sxy / math.sqrt(sxx * syy) if sxx > 0 and syy > 0 else math.nan
    return r, (sxy / sxx if sxx > 0 else math.nan)


def metrics(truth_rows, kinds, frames_path):
    measured = {}
    with open(frames_path) as f:
        for row in csv.DictReader(f):
            if row.get("procrustes_asym") not in (None, ""):
                measured[int(row["frame"])] = float(row["procrustes_asym"])
    frames = [(int(t["frame"]), int(t["segment"]), float(t["injected_asym"])) for t in truth_rows]
    valid = [(k, s, inj, measured[k]) for k, s, inj in frames if k in measured]
    m = {"face": len(valid) / len(frames)}
    if len(valid) < 3:
        return m
    m["r"], m["slope"] = pearson_slope([v[2] for v in valid], [v[3] for v in valid])
    neutral = [v[3] for v in valid if kinds[v[1]] == "neutral"]
    base = statistics.median(neutral) if neutral else math.nan
    m["base"] = base
    peaks, gains, bilateral = [], [], []
    for segment, kind in enumerate(kinds):
        seg = [v for v in valid if v[1] == segment]
        if not seg:
            continue
        if kind == "onesided":
            peak, injected = max(v[3] for v in seg), max(v[2] for v in seg)
            peaks.append(peak)
            if injected > 0:
                gains.append((peak - base) / injected)
        elif kind == "bilateral":
            bilateral.append(max(v[3] for v in seg))
    if len(gains) >= 2 and statistics.mean(gains) > 0:
        m["seg_cv"] = statistics.stdev(gains) / statistics.mean(gains)
    if peaks and neutral:
        m["neu_peak"] = max(neutral) / statistics.median(peaks)
        if bilateral:
            m["sym_peak"] = (max(bilateral) - base) / statistics.median([p - base for p in peaks])
    return m


COLUMNS = [("face", "%5.0f%%", 100), ("r", "%6.3f", 1), ("slope", "%6.2f", 1), ("gain_tr", "%7.2f", 1),
           ("base", "%7.4f", 1), ("seg_cv", "%6.3f", 1), ("neu_peak", "%8.3f", 1), ("sym_peak", "%8.3f", 1)]
HEADER = "%-22s %-13s %-8s %6s %6s %6s %7s %7s %6s %8s %8s" % (
    "face", "script", "measured", "face", "r", "slope", "gain/tr", "base", "seg CV", "neu/peak", "sym/peak")


def cells(m):
    out = []
    for key, fmt, scale in COLUMNS:
        width = len(fmt % 0.0)
        v = m.get(key)
        out.append(fmt % (v * scale) if v is not None and not math.isnan(v) else "-".rjust(width))
    return " ".join(out)


def worst(key, values):
    if key in ("face", "r"):
        return min(values)
    if key in ("slope", "gain_tr"):
        return max(values, key=lambda g: abs(math.log(g)) if g > 0 else math.inf)
    return max(values)


def table(out_dir, scripts_dir, scripts, faces):
    results = {}  # (script, measurement) -> list of metrics
    print(HEADER)
    for face in faces:
        for script in scripts:
            directory = os.path.join(out_dir, face, script)
            kinds = segment_kinds(os.path.join(scripts_dir, script + ".txt"))
            failed = open(os.path.join(directory, "failed")).read().split() if os.path.exists(os.path.join(directory, "failed")) else []
            truth_path = os.path.join(directory, "truth.csv")
            truth_rows = list(csv.DictReader(open(truth_path))) if os.path.exists(truth_path) else []
            row = {}
            for name in ("truth", "default"):
                frames = os.path.join(directory, name, "frames.csv")
                if not truth_rows or not os.path.exists(frames):
                    print("%-22s %-13s %-8s (no results: %s)" % (face, script, name, ",".join(failed) or "missing"))
                    continue
                row[name] = metrics(truth_rows, kinds, frames)
            for name, m in row.items():
                truth_slope = row.get("truth", {}).get("slope")
                if truth_slope and "slope" in m:
                    m["gain_tr"] = m["slope"] / truth_slope
                results.setdefault((script, name), []).append(m)
                print("%-22s %-13s %-8s %s" % (face, script, name, cells(m)))
    print()
    print("summary over %d faces: median / worst" % len(faces))
    print(HEADER.replace("face  ", "stat  ", 1))
    for script in scripts:
        for name in ("truth", "default"):
            ms = results.get((script, name), [])
            for stat in ("median", "worst"):
                m = {}
                for key, _, _ in COLUMNS:
                    values = [x[key] for x in ms if key in x and not math.isnan(x[key])]
                    if values:
                        m[key] = statistics.median(values) if stat == "median" else worst(key, values)
                print("%-22s %-13s %-8s %s" % ("%s (%d)" % (stat, len(ms)), script, name, cells(m)))


def main(argv):
    if len(argv) == 4 and argv[1] == "select":
        for name in select(argv[2], int(argv[3])):
            print(name)
    elif len(argv) >= 5 and argv[1] == "table":
        table(argv[2], argv[3], argv[4].split(), argv[5:])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
