#!/usr/bin/env python3
"""Builds the stored oracle suite of ccg-core.

Every case is a set in the JSON layout of `ccg_core::json` plus answers
computed here, independently of ccg-core, in exact rational arithmetic
(`fractions.Fraction` on the exact binary values of the stored floats):

* support values h(d) = max { d.x : x in X }:
  - sets with only linf blocks (boxes, zonotopes, constrained zonotopes):
    the linear programme over xi in [-1, 1]^ng, A xi = b, solved exactly by
    enumerating its basic solutions (every choice of n_c basic columns with
    the others at -1 or +1; a bounded non-empty polytope attains its maximum
    at a vertex, and every vertex is such a basic solution);
  - one l2 block with no constraints (discs, ellipses): h(d) = d.c + ||G^T d||_2,
    bracketed with integer square roots;
  - the unit disc written as a second-order cone (once a +inf support): h(d) = ||d||.
  Stored as [lo, hi], the largest float <= h(d) and the smallest float >= h(d).
* emptiness (linf sets): non-empty iff some basic solution is feasible.
* point containment (linf sets): p in X iff {G xi = p - c, A xi = b} has a
  basic solution in the box; points are placed clearly inside or outside.

Standard library only (Python >= 3.8, see requirements.txt); deterministic
(seeded `random`). Run from this folder: `python3 make_oracle.py`.
"""
import itertools
import json
import math
import random
from fractions import Fraction as F

OUT = "cases"


def fl_down(q):
    """Largest float <= q."""
    x = float(q)
    if F(x) > q:
        x = math.nextafter(x, -math.inf)
    return x


def fl_up(q):
    x = float(q)
    if F(x) < q:
        x = math.nextafter(x, math.inf)
    return x


def solve(m, rhs):
    """Exact Gaussian elimination; None if singular."""
    n = len(m)
    a = [row[:] + [r] for row, r in zip(m, rhs)]
    for col in range(n):
        piv = next((r for r in range(col, n) if a[r][col] != 0), None)
        if piv is None:
            return None
        a[col], a[piv] = a[piv], a[col]
        for r in range(n):
            if r != col and a[r][col] != 0:
                f = a[r][col] / a[col][col]
                a[r] = [x - f * y for x, y in zip(a[r], a[col])]
    return [a[i][n] / a[i][i] for i in range(n)]


def rank(m):
    a = [row[:] for row in m]
    r = 0
    for col in range(len(a[0]) if a else 0):
        piv = next((i for i in range(r, len(a)) if a[i][col] != 0), None)
        if piv is None:
            continue
        a[r], a[piv] = a[piv], a[r]
        for i in range(len(a)):
            if i != r and a[i][col] != 0:
                f = a[i][col] / a[r][col]
                a[i] = [x - f * y for x, y in zip(a[i], a[r])]
        r += 1
    return r


def basic_solutions(A, b, ng):
    """All xi in [-1,1]^ng with A xi = b that are basic solutions."""
    nc = len(A)
    out = []
    if nc == 0:
        for signs in itertools.product([-1, 1], repeat=ng):
            out.append([F(s) for s in signs])
        return out
    for basis in itertools.combinations(range(ng), nc):
        rest = [j for j in range(ng) if j not in basis]
        for signs in itertools.product([-1, 1], repeat=len(rest)):
            rhs = [b[i] - sum(A[i][j] * s for j, s in zip(rest, signs)) for i in range(nc)]
            sub = [[A[i][j] for j in basis] for i in range(nc)]
            sol = solve(sub, rhs)
            if sol is None or any(abs(v) > 1 for v in sol):
                continue
            xi = [F(0)] * ng
            for j, s in zip(rest, signs):
                xi[j] = F(s)
            for j, v in zip(basis, sol):
                xi[j] = v
            out.append(xi)
    return out


def exact(v):
    return [F(x) for x in v]


def linf_case(name, G, c, A, b, dirs, points, how):
    n, ng = len(G), len(G[0])
    Gq = [exact(r) for r in G]
    cq, Aq, bq = exact(c), [exact(r) for r in A], exact(b)
    # Full row rank, so that every vertex is a basic solution.
    assert rank(Aq) == len(Aq), name
    verts = basic_solutions(Aq, bq, ng)
    empty = not verts
    sup = []
    if not empty:
        for d in dirs:
            dq = exact(d)
            best = max(
                sum(dq[i] * (cq[i] + sum(Gq[i][j] * xi[j] for j in range(ng))) for i in range(n))
                for xi in verts
            )
            sup.append({"d": d, "lo": fl_down(best), "hi": fl_up(best)})
    pts = []
    for p in points:
        pq = exact(p)
        # G xi = p - c and A xi = b together.
        M = Gq + Aq
        r = [pq[i] - cq[i] for i in range(n)] + bq
        if rank(M) < len(M):
            continue  # no exact verdict from basic solutions: leave it out
        inside = bool(basic_solutions(M, r, ng))
        pts.append({"p": p, "inside": inside})
    write(name, {"dim": n, "generators": G, "center": c, "constraints": A, "offsets": b,
                 "blocks": [{"kind": "linf", "size": ng}]}, sup, empty, pts, how)


def isqrt_bounds(q, scale=10**30):
    """Rational lo <= sqrt(q) <= hi for q >= 0."""
    num = q.numerator * scale * scale
    den = q.denominator
    s = math.isqrt(num // den)
    return F(s, scale), F(s + 2, scale)


def l2_case(name, G, c, dirs, how):
    n, ng = len(G), len(G[0])
    Gq, cq = [exact(r) for r in G], exact(c)
    sup = []
    for d in dirs:
        dq = exact(d)
        dc = sum(x * y for x, y in zip(dq, cq))
        gtd = [sum(dq[i] * Gq[i][j] for i in range(n)) for j in range(ng)]
        lo, hi = isqrt_bounds(sum(v * v for v in gtd))
        sup.append({"d": d, "lo": fl_down(dc + lo), "hi": fl_up(dc + hi)})
    write(name, {"dim": n, "generators": G, "center": c, "constraints": [], "offsets": [],
                 "blocks": [{"kind": "l2", "size": ng}]}, sup, False, [], how)


def write(name, s, sup, empty, pts, how):
    with open(f"{OUT}/{name}.json", "w") as f:
        json.dump({"name": name, "how": how, "set": s, "support": sup, "empty": empty,
                   "points": pts}, f, indent=1)
        f.write("\n")


def rdirs(rng, n, k):
    out = []
    for _ in range(k):
        out.append([rng.randint(-8, 8) / 4 for _ in range(n)])
    return [d for d in out if any(d)]


def main():
    rng = random.Random(12)
    # Boxes and zonotopes (closed forms, also covered by the enumeration).
    for t in range(4):
        n = 2 + t % 3
        ng = n + t
        G = [[rng.randint(-6, 6) / 4 for _ in range(ng)] for _ in range(n)]
        c = [rng.randint(-10, 10) / 2 for _ in range(n)]
        linf_case(f"zonotope-{t}", G, c, [], [], rdirs(rng, n, 6), [], 
                  "zonotope: h(d) = d.c + sum_j |g_j.d|, exact rationals (vertex enumeration)")
    # Constrained zonotopes, some empty, with points.
    for t in range(8):
        n, ng, nc = 2, 4 + t % 3, 1 + t % 2
        G = [[rng.randint(-4, 4) / 2 for _ in range(ng)] for _ in range(n)]
        A = [[rng.randint(-4, 4) / 2 for _ in range(ng)] for _ in range(nc)]
        c = [rng.randint(-4, 4) / 2 for _ in range(n)]
        # Offsets: a point of the box (non-empty) or far outside (empty).
        xi = [rng.randint(-3, 3) / 4 for _ in range(ng)]
        b = [sum(a * x for a, x in zip(row, xi)) for row in A]
        if t % 4 == 3:
            b = [v + sum(abs(a) for a in row) + 1.0 for v, row in zip(b, A)]
        x0 = [c[i] + sum(G[i][j] * xi[j] for j in range(ng)) for i in range(n)]
        far = [x0[0] + 100.0, x0[1]]
        linf_case(f"cz-{t}", G, c, A, b, rdirs(rng, n, 6), [x0, far],
                  "constrained zonotope: exact rational LP by enumeration of basic solutions")
    # A thin tilted parallelogram (a sliver, like the drone's own sets).
    linf_case("sliver", [[3.0, 0.01], [1.5, -0.02]], [7.0, 1.0], [], [],
              [[1, 0], [0, 1], [-1, 2], [0.5, -1], [2, -4.25]], [[7.0, 1.0], [7.0, 1.2]],
              "parallelogram: exact rationals (vertex enumeration)")
    # Discs and ellipses (l2 blocks).
    for t in range(3):
        G = [[rng.randint(1, 8) / 4, rng.randint(-4, 4) / 4], [0.0, rng.randint(1, 8) / 4]]
        c = [rng.randint(-10, 10) / 2, rng.randint(-10, 10) / 2]
        l2_case(f"ellipse-{t}", G, c, rdirs(rng, 2, 6),
                "ellipse: h(d) = d.c + ||G^T d||_2, integer square-root brackets")
    # The unit disc written as a second-order cone (once a +inf support).
    dirs = rdirs(rng, 2, 6)
    sup = []
    for d in dirs:
        lo, hi = isqrt_bounds(sum(F(x) ** 2 for x in d))
        sup.append({"d": d, "lo": fl_down(lo), "hi": fl_up(hi)})
    write("disc-as-cone", {"dim": 2, "generators": [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                           "center": [0.0, 0.0], "constraints": [[1.0, 0.0, 0.0]],
                           "offsets": [1.0], "blocks": [{"kind": "second_order_cone", "size": 3}]},
          sup, False, [], "unit disc as a cone (t = 1): h(d) = ||d||_2, integer square-root brackets")


if __name__ == "__main__":
    main()
