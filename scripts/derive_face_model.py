#!/usr/bin/env python3
"""Derives hemiface's 3-D face model file (framework/pose/data/face3d_ibug68.txt) from
../shared/data/face3d (ICT-FaceKit, MIT licence).

What it keeps (positions in cm, ICT's head frame: x toward the subject's left, y up, z
toward the viewer):
  points        the iBUG 68 landmarks (ICT's Multi-PIE vertex list)
  contour       for each jaw landmark but the chin (0-7, 9-16), a circle fitted to the face's
                cross-section through it: the neutral mesh's vertices within BAND cm across the
                contour, at most INWARD cm inside it, with normals within MAX_TURN degrees of
                the outward direction, in the plane of that direction and z. A 2-D tracker
                puts a jaw point on the visible outline, which slides over this section as
                the head turns; the pose fit finds the outline on the circle.
Shapes: neutral (positions), then identity modes 0..IDENTITY_MODES-1 and the expression
blendshapes that move a landmark by at least MIN_EXPRESSION cm (displacements at weight 1).

Pure standard library, deterministic: the same face3d folder gives the same bytes.
usage: derive_face_model.py --face3d DIR --out FILE
"""
import argparse
import csv
import math
import os
import sys

IDENTITY_MODES = 100     # all of ICT's; weights ~N(0, 1)
BAND = 0.6               # cm, half-width of the cross-section band
MAX_TURN = 60.0          # degrees
MIN_EXPRESSION = 0.05    # cm
INWARD = 1.5             # cm: candidates lie at most this far inside the landmark (in x-y)
JAW = [i for i in range(17) if i != 8]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unit(a):
    n = math.sqrt(dot(a, a))
    return [a[0] / n, a[1] / n, a[2] / n]


def read_mesh(path):
    vertices, faces = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vertices.append([float(p) for p in parts[1:4]])
            elif parts[0] == "f":
                faces.append([int(p.split("/")[0]) - 1 for p in parts[1:]])
    return vertices, faces


def vertex_normals(vertices, faces):
    normals = [[0.0, 0.0, 0.0] for _ in vertices]
    for face in faces:
        for k in range(len(face)):
            a, b, c = face[k - 1], face[k], face[(k + 1) % len(face)]
            n = cross(sub(vertices[c], vertices[b]), sub(vertices[a], vertices[b]))
            for j in range(3):
                normals[b][j] += n[j]
    return [unit(n) if dot(n, n) > 0 else n for n in normals]


def section_axes(neutral, i):
    """Jaw landmark i's contour tangent and outward direction (unit, in the x-y plane)."""
    prev, nxt = neutral[max(i - 1, 0)], neutral[min(i + 1, 16)]
    tangent = unit([nxt[0] - prev[0], nxt[1] - prev[1], 0.0])
    outward = [tangent[1], -tangent[0], 0.0]
    centre = [sum(p[0] for p in neutral) / 68, sum(p[1] for p in neutral) / 68]
    p = neutral[i]
    if outward[0] * (p[0] - centre[0]) + outward[1] * (p[1] - centre[1]) < 0:
        outward = [-outward[0], -outward[1], 0.0]
    return tangent, outward


def section_vertices(mesh, normals, neutral, i):
    """Jaw landmark i's cross-section: the mesh vertices of a band BAND cm wide across the
    contour, at most INWARD cm inside it, whose normals turn at most MAX_TURN degrees from the
    outward direction."""
    tangent, outward = section_axes(neutral, i)
    p = neutral[i]
    chosen = []
    for v, (q, n) in enumerate(zip(mesh, normals)):
        if abs(dot(sub(q, p), tangent)) > BAND or dot(sub(q, p), outward) < -INWARD:
            continue
        along = dot(n, outward)
        if along <= 0 or abs(math.degrees(math.atan2(n[2], along))) > MAX_TURN:
            continue
        chosen.append(v)
    return chosen


def fit_circle(points):
    """Least-squares (Kasa) circle through 2-D points: centre a, b, radius, RMS distance."""
    # Normal equations of a^2 + b^2 + D a + E b + F = 0 in (D, E, F).
    m = [[0.0] * 4 for _ in range(3)]
    for a, b in points:
        row, rhs = [a, b, 1.0], -(a * a + b * b)
        for r in range(3):
            for c in range(3):
                m[r][c] += row[r] * row[c]
            m[r][3] += row[r] * rhs
    for col in range(3):  # Gauss-Jordan with partial pivoting
        piv = max(range(col, 3), key=lambda r: abs(m[r][col]))
        m[col], m[piv] = m[piv], m[col]
        for r in range(3):
            if r != col:
                f = m[r][col] / m[col][col]
                m[r] = [x - f * y for x, y in zip(m[r], m[col])]
    d, e, f = (m[r][3] / m[r][r] for r in range(3))
    ca, cb = -d / 2, -e / 2
    radius = math.sqrt(ca * ca + cb * cb - f)
    rms = math.sqrt(sum((math.hypot(a - ca, b - cb) - radius) ** 2 for a, b in points) / len(points))
    return ca, cb, radius, rms


def read_displacements(path, count):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            rows.append([float(p) for p in line.split()])
    if len(rows) != count:
        sys.exit("derive_face_model: %s has %d rows, expected %d" % (path, len(rows), count))
    return rows


def read_landmarks(face3d):
    """landmarks68.csv: {shape: (kind, [68 positions])} and the neutral's vertex of each point."""
    landmarks = {}
    vertex_of = [0] * 68
    with open(os.path.join(face3d, "landmarks68.csv")) as f:
        for row in csv.DictReader(f):
            kind, positions = landmarks.setdefault(row["shape"], (row["kind"], [None] * 68))
            point = int(row["point"])
            positions[point] = [float(row["x"]), float(row["y"]), float(row["z"])]
            if row["shape"] == "neutral":
                vertex_of[point] = int(row["vertex"])
    return landmarks, vertex_of


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--face3d", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()

    landmarks, vertex_of = read_landmarks(args.face3d)
    neutral = landmarks["neutral"][1]

    mesh, faces = read_mesh(os.path.join(args.face3d, "face_mesh.obj"))
    normals = vertex_normals(mesh, faces)

    # Each jaw landmark's cross-section: the mesh vertices of a band BAND cm wide across the
    # contour, at most INWARD cm inside it, whose normals turn at most MAX_TURN degrees from
    # the outward direction, fitted by a circle in the plane of the outward direction and z.
    contour = []  # (landmark, tangent, outward, centre, radius, rms, count)
    for i in JAW:
        tangent, outward = section_axes(neutral, i)
        p = neutral[i]
        section = [(dot(sub(mesh[v], p), outward), mesh[v][2] - p[2]) for v in section_vertices(mesh, normals, neutral, i)]
        a0, b0, radius, rms = fit_circle(section)
        centre3 = [p[k] + a0 * outward[k] for k in range(3)]
        centre3[2] = p[2] + b0
        contour.append((i, tangent, outward, centre3, radius, rms, len(section)))

    def shape_rows(name):
        """Displacements at weight 1 of the 68 points, checked against the mesh's where it has the shape."""
        at_landmarks = [sub(pos, neutral[k]) for k, pos in enumerate(landmarks[name][1])]
        path = os.path.join(args.face3d, "face_mesh_shapes", name + ".txt")
        if not os.path.exists(path):
            return at_landmarks
        d = read_displacements(path, len(mesh))
        for k in range(68):
            err = max(abs(a - b) for a, b in zip(d[vertex_of[k]], at_landmarks[k]))
            if err > 2e-4:
                sys.exit("derive_face_model: %s: mesh and landmarks68.csv differ by %g cm at point %d" % (name, err, k))
        return at_landmarks

    expressions = sorted(n for n, (kind, _) in landmarks.items() if kind == "expression")
    kept = []
    for name in expressions:
        pos = landmarks[name][1]
        if max(math.sqrt(dot(sub(pos[k], neutral[k]), sub(pos[k], neutral[k]))) for k in range(68)) >= MIN_EXPRESSION:
            kept.append(name)

    out = []
    out.append("hemiface-face3d 1")
    out.append("# Derived by scripts/derive_face_model.py from ICT-FaceKit (USC ICT, MIT licence: LICENSE.face3d")
    out.append("# beside this file). cm, ICT's head frame: x toward the subject's left, y up, z toward the viewer.")
    out.append("rows 68")
    out.append("# contour POINT  tangent_x tangent_y  outward_x outward_y  centre_x centre_y centre_z  radius:")
    out.append("# the jaw point's cross-section (plane of outward and z) as a circle, neutral face, cm")
    for i, tangent, outward, c, radius, rms, count in contour:
        out.append("contour %d %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f" % (
            i, tangent[0], tangent[1], outward[0], outward[1], c[0], c[1], c[2], radius))
        print("contour %d: %d vertices, radius %.2f cm, rms %.3f cm" % (i, count, radius, rms), file=sys.stderr)
    fmt = lambda v: "%.4f %.4f %.4f" % (v[0] + 0.0, v[1] + 0.0, v[2] + 0.0)
    out.append("shape neutral neutral")
    out.extend(fmt(p) for p in neutral)
    for m in range(IDENTITY_MODES):
        name = "identity%03d" % m
        out.append("shape %s identity" % name)
        out.extend(fmt(d) for d in shape_rows(name))
    for name in kept:
        out.append("shape %s expression" % name)
        out.extend(fmt(d) for d in shape_rows(name))
    text = "\n".join(out).replace("-0.0000", "0.0000") + "\n"
    with open(args.out, "w") as f:
        f.write(text)
    print("derive_face_model: %d points, %d contour circles, %d identity modes, %d of %d expressions -> %s"
          % (68, len(contour), IDENTITY_MODES, len(kept), len(expressions), args.out), file=sys.stderr)


if __name__ == "__main__":
    main()
