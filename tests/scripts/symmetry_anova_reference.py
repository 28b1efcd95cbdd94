#!/usr/bin/env python3
"""Reference numbers for tests/framework/stats/symmetry_anova_test.cc ("a small example against an
independent implementation"): the Procrustes ANOVA of object symmetry of a 5-point, 3-individual,
2-replicate dataset, computed a different way from framework/stats/symmetry_anova.cc.

Independent of the C++ code: points are complex numbers, the optimal rotation of a centred
unit-size z onto the consensus m is the phase of sum(conj(z) * m) (no SVD), the GPA starts from
the first original (not from a symmetrised one), and the sums of squares are explicit loops over
cells. p-values use mpmath's regularised incomplete beta. Plain python3 + mpmath (no numpy).

Run: python3 tests/scripts/symmetry_anova_reference.py
"""
import mpmath

# Points 0/1 and 2/3 are mirror pairs, 4 is on the midline.
PARTNERS = [1, 0, 3, 2, 4]
# [individual][replicate] -> 5 (x, y) points; the same literal is in the C++ test.
DATA = [
    [[(-1.00, 0.10), (1.05, 0.00), (-0.62, 1.02), (0.60, 0.97), (0.03, -1.00)],
     [(-1.02, 0.12), (1.04, 0.01), (-0.60, 1.00), (0.61, 0.99), (0.02, -1.01)]],
    [[(-0.90, -0.05), (0.95, 0.02), (-0.70, 1.10), (0.66, 1.12), (-0.04, -0.93)],
     [(-0.92, -0.04), (0.93, 0.00), (-0.69, 1.09), (0.68, 1.10), (-0.05, -0.95)]],
    [[(-1.10, 0.00), (1.08, 0.06), (-0.55, 0.90), (0.58, 0.88), (0.00, -1.08)],
     [(-1.09, 0.02), (1.10, 0.05), (-0.56, 0.92), (0.57, 0.90), (0.01, -1.06)]],
]


def normalised(z):
    c = sum(z) / len(z)
    z = [p - c for p in z]
    size = sum(abs(p) ** 2 for p in z) ** 0.5
    return [p / size for p in z]


def mirror_copy(z):
    out = [0j] * len(z)
    for i, p in enumerate(z):
        out[PARTNERS[i]] = complex(-p.real, p.imag)
    return out


def rotated_onto(z, m):
    h = sum(a.conjugate() * b for a, b in zip(z, m))
    return [p * h / abs(h) for p in z]


def main():
    n, r, q = len(DATA), len(DATA[0]), 2 * 2 + 1 - 2
    shapes = {}
    for i in range(n):
        for j in range(r):
            z = [complex(x, y) for x, y in DATA[i][j]]
            shapes[(i, 0, j)] = normalised(z)
            shapes[(i, 1, j)] = normalised(mirror_copy(z))
    m = shapes[(0, 0, 0)]
    for _ in range(10000):
        fitted = {k: rotated_onto(z, m) for k, z in shapes.items()}
        mean = [sum(f[p] for f in fitted.values()) / len(fitted) for p in range(5)]
        mean = normalised(mean)
        change = sum(abs(a - b) ** 2 for a, b in zip(mean, m)) ** 0.5
        m = mean
        if change < 1e-15:
            break
    fitted = {k: rotated_onto(z, m) for k, z in shapes.items()}
    # Orthogonal projection into the tangent space at m (geomorph's orp).
    coords = {}
    for k, z in fitted.items():
        along = sum((a.conjugate() * b).real for a, b in zip(z, m))
        coords[k] = [a - along * b + b for a, b in zip(z, m)]

    def mean_of(keys):
        keys = list(keys)
        return [sum(coords[k][p] for k in keys) / len(keys) for p in range(5)]

    def sq(a, b):
        return sum(abs(x - y) ** 2 for x, y in zip(a, b))

    grand = mean_of(coords)
    ind = {i: mean_of(k for k in coords if k[0] == i) for i in range(n)}
    side = {s: mean_of(k for k in coords if k[1] == s) for s in range(2)}
    cell = {(i, s): mean_of(k for k in coords if k[0] == i and k[1] == s) for i in range(n) for s in range(2)}
    ss_ind = sum(sq(ind[k[0]], grand) for k in coords)
    ss_side = sum(sq(side[k[1]], grand) for k in coords)
    ss_is = sum(sum(abs(cell[k[0], k[1]][p] - ind[k[0]][p] - side[k[1]][p] + grand[p]) ** 2 for p in range(5))
                for k in coords)
    ss_err = sum(sq(coords[k], cell[k[0], k[1]]) for k in coords)
    ss_total = sum(sq(coords[k], grand) for k in coords)

    df = {"ind": (n - 1) * q, "side": q, "is": (n - 1) * q, "err": n * (r - 1) * 2 * q}
    ms = {"ind": ss_ind / df["ind"], "side": ss_side / df["side"], "is": ss_is / df["is"], "err": ss_err / df["err"]}

    def upper_f(f, d1, d2):
        return mpmath.betainc(d2 / 2, d1 / 2, 0, d2 / (d2 + d1 * f), regularized=True)

    print("ss individual     %.17g" % ss_ind)
    print("ss side           %.17g" % ss_side)
    print("ss ind x side     %.17g" % ss_is)
    print("ss error          %.17g" % ss_err)
    print("ss total          %.17g  (sum of the four %.17g)" % (ss_total, ss_ind + ss_side + ss_is + ss_err))
    for name, num, den in [("ind", "ind", "is"), ("side", "side", "is"), ("is", "is", "err")]:
        f = ms[num] / ms[den]
        print("F %-5s %.17g  p %.17g  df %d, %d" % (name, f, upper_f(f, df[num], df[den]), df[num], df[den]))
    # Variance components (framework/stats/symmetry_anova.h): the error of the asymmetric part from
    # each replicate's asymmetry a = (original - mirror copy) / 2 about the individual's mean
    # asymmetry, counted twice (once per side); likewise the symmetric part s = (original + mirror) / 2.
    def half(i, j, sign):
        return [(coords[i, 0, j][p] + sign * coords[i, 1, j][p]) / 2 for p in range(5)]

    err_sym = err_asym = 0.0
    for i in range(n):
        for sign in (1, -1):
            centre = [sum(half(i, j, sign)[p] for j in range(r)) / r for p in range(5)]
            part = 2 * sum(sq(half(i, j, sign), centre) for j in range(r))
            if sign == 1:
                err_sym += part
            else:
                err_asym += part
    e = n * (r - 1)
    print("error sym / asym  %.17g %.17g" % (err_sym, err_asym))
    print("V individual      %.17g" % ((ss_ind / (n - 1) - err_sym / e) / (2 * r)))
    print("V DA              %.17g" % ((ss_side - ss_is / (n - 1)) / (2 * n * r)))
    print("V FA              %.17g" % ((ss_is / (n - 1) - err_asym / e) / (2 * r)))
    print("V error           %.17g" % (ss_err / (2 * e)))
    print("consensus         " + " ".join("(%.12f, %.12f)" % (p.real, p.imag) for p in m))


if __name__ == "__main__":
    main()
