#!/usr/bin/env python3
"""Derives hemiface's 3-D face mesh file (framework/pose/data/face3d_mesh.txt), which the 3-D
phantoms render, from ../shared/data/face3d (ICT-FaceKit, MIT licence).

What it keeps (ICT's head frame: x toward the subject's left, y up, z toward the viewer;
lengths in integer units of 0.1 mm):
  vertices      the narrow-face mesh's 6,706 vertices (neutral face)
  quads         its 6,560 quads (0-based vertex numbers)
  mirror        each vertex's mirror partner (the vertex nearest its reflection x -> -x;
                the mesh is symmetric to 0.05 mm)
  landmarks     the 68 iBUG points' vertices (ICT's Multi-PIE list)
  strip         for each jaw landmark but the chin, the vertices of its cross-section (as the
                contour circles of derive_face_model.py choose them): where a tracker would
                put the point on the visible outline, for the phantom's ground truth
  expression    the blendshapes the pose step fits (head_pose_fitter's defaults), each as
                the vertices it moves (by at least 0.05 mm after rounding) and their
                displacement at weight 1; vertex numbers as gaps from the previous one
The identity modes are not kept: the phantom shapes the mesh to its photo from the
landmark model's fit.

Pure standard library, deterministic: the same face3d folder gives the same bytes.
usage: derive_face_mesh.py --face3d DIR --out FILE
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import derive_face_model as model  # noqa: E402  (read_landmarks, read_mesh, the section's rules)

EXPRESSIONS = ["mouthSmile_L", "mouthSmile_R", "mouthStretch_L", "mouthStretch_R", "browInnerUp_L", "browInnerUp_R",
               "browOuterUp_L", "browOuterUp_R", "eyeBlink_L", "eyeBlink_R", "jawOpen"]
UNIT = 0.01  # cm per stored unit (0.1 mm)


def quantise(v):
    return [int(round(c / UNIT)) for c in v]


def mirror_partners(vertices):
    """Each vertex's partner: the nearest vertex to its reflection (a grid of 1 cm cells)."""
    grid = {}
    for j, v in enumerate(vertices):
        grid.setdefault(tuple(int(c // 1.0) for c in v), []).append(j)
    partners = []
    for v in vertices:
        r = [-v[0], v[1], v[2]]
        cell = [int(c // 1.0) for c in r]
        best, best_d = -1, 1e9
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for j in grid.get((cell[0] + dx, cell[1] + dy, cell[2] + dz), []):
                        d = sum((a - b) ** 2 for a, b in zip(vertices[j], r))
                        if d < best_d:
                            best, best_d = j, d
        if best_d > 0.01 ** 2:
            sys.exit("derive_face_mesh: a vertex has no mirror partner within 0.1 mm")
        partners.append(best)
    return partners


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--face3d", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()

    landmarks, vertex_of = model.read_landmarks(args.face3d)
    neutral = landmarks["neutral"][1]
    mesh, faces = model.read_mesh(os.path.join(args.face3d, "face_mesh.obj"))
    if any(len(face) != 4 for face in faces):
        sys.exit("derive_face_mesh: face_mesh.obj has a polygon that is not a quad")
    normals = model.vertex_normals(mesh, faces)
    strips = [(i, model.section_vertices(mesh, normals, neutral, i)) for i in model.JAW]

    out = ["hemiface-face3d-mesh 1",
           "# Derived by scripts/derive_face_mesh.py from ICT-FaceKit (USC ICT, MIT licence: LICENSE.face3d",
           "# beside this file). Units of 0.1 mm, ICT's head frame: x toward the subject's left, y up, z toward the viewer.",
           "vertices %d" % len(mesh)]
    out.extend("%d %d %d" % tuple(quantise(v)) for v in mesh)
    out.append("quads %d" % len(faces))
    out.extend("%d %d %d %d" % tuple(face) for face in faces)
    partners = mirror_partners(mesh)
    out.append("mirror")
    out.extend(" ".join(str(p) for p in partners[k:k + 20]) for k in range(0, len(partners), 20))
    out.append("landmarks " + " ".join(str(v) for v in vertex_of))
    for i, vertices in strips:
        out.append("strip %d %s" % (i, " ".join(str(v) for v in vertices)))
    for name in EXPRESSIONS:
        d = model.read_displacements(os.path.join(args.face3d, "face_mesh_shapes", name + ".txt"), len(mesh))
        moved = [(k, quantise(v)) for k, v in enumerate(d) if any(quantise(v))]
        out.append("expression %s %d" % (name, len(moved)))
        previous = -1
        for k, q in moved:
            out.append("%d %d %d %d" % (k - previous, q[0], q[1], q[2]))
            previous = k
    with open(args.out, "w") as f:
        f.write("\n".join(out) + "\n")
    print("derive_face_mesh: %d vertices, %d quads, %d strips, %d expressions -> %s"
          % (len(mesh), len(faces), len(strips), len(EXPRESSIONS), args.out), file=sys.stderr)


if __name__ == "__main__":
    main()
