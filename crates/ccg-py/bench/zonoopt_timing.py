#!/usr/bin/env python3
"""ccg_coopnav beside ZonoOpt's Python API, timed from Python on the same
constrained zonotopes.

Both libraries are called as a Python user calls them: numpy arrays in
(scipy.sparse for ZonoOpt's matrices, as its API asks), one call per
operation, wall time per call with ``time.perf_counter``.

Sets: the constrained zonotopes of the Rust-side support comparison
(``scripts/zonoopt/``): the dense random ``cz_n{2,8}_g{20,100,400}_c{10,50,200}``
and the observer sets ``obs_cz_k{40,200}``, read from the JSON files that
``cargo run --release -p coopnav-sim --example support_compare`` writes to
``target/support-compare/sets`` (with its ``directions.json``). Without that
directory the dense sets are drawn here with the same recipe (``G`` uniform
in ``±s``, ``s = 10^U(−1, 1)``, ``c`` in ``±5``, ``A`` in ``±1``, ``b = A ξ0``,
``ξ0`` in ``±0.9``) from numpy's generator, so they are sets of the same
kind, not the same sets, and the observer sets are left out.

Operations, each with one untimed call first, then repeated until
``--seconds`` are spent (median reported):

* ``build``: ``Ccg.constrained_zonotope(G, c, A, b)`` / ``ConZono(G, c, A, b)``;
* ``linear map``: ``R @ Z`` / ``affine_map(Z, R)``, ``R`` a random ``n × n``;
* ``Minkowski sum``: ``Z + Z`` / ``minkowski_sum(Z, Z)``;
* ``intersection``: ``Z & Z`` / ``intersection(Z, Z)``;
* ``support``: 16 fixed directions, one call each (ours certified: the
  weak-duality bound at Clarabel's multipliers; ZonoOpt's ADMM value at its
  default settings); ``support, batched`` is ours on one assembled solver
  (``support_values``), per direction;
* ``interval hull``: ``interval_hull()`` / ``bounding_box()``;
* ``emptiness``: ``emptiness()`` / ``is_empty()``;
* ``contains point``: ``contains_point(p)`` / ``contains_point(p)`` for
  ``p`` our ``center()`` of the set (inside).

    python crates/ccg-py/bench/zonoopt_timing.py [--sets DIR] [--seconds S] [--markdown FILE]

Needs ``ccg_coopnav`` (the wheel), ``numpy``, ``scipy`` and ``zonoopt``.
"""

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import ccg_coopnav as cc

REPO = Path(__file__).resolve().parents[3]
DENSE = [(2, 20, 10), (2, 100, 50), (2, 400, 200), (8, 20, 10), (8, 100, 50), (8, 400, 200)]


def fmt(s):
    if s is None:
        return "–"
    if s < 1e-3:
        return f"{1e6 * s:.1f} µs" if s < 1e-5 else f"{1e6 * s:.0f} µs"
    if s < 1.0:
        return f"{1e3 * s:.2f} ms"
    return f"{s:.2f} s"


def timed(fn, seconds):
    """Median wall time of one call of `fn`, after one untimed call."""
    fn()
    times = []
    while not times or sum(times) < seconds:
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), len(times)


def dense_set(n, ng, nc, seed):
    rng = np.random.default_rng(seed)
    s = 10.0 ** rng.uniform(-1.0, 1.0)
    g = rng.uniform(-1.0, 1.0, (n, ng)) * s
    c = rng.uniform(-5.0, 5.0, n)
    a = rng.uniform(-1.0, 1.0, (nc, ng))
    b = a @ rng.uniform(-0.9, 0.9, ng)
    return {"dim": n, "generators": g.tolist(), "center": c.tolist(),
            "constraints": a.tolist(), "offsets": b.tolist(),
            "blocks": [{"kind": "linf", "size": ng}]}


def load_sets(sets_dir):
    """(name, JSON dict) of every constrained zonotope, and the directions."""
    sets, dirs = [], None
    if sets_dir.is_dir():
        for name in [f"cz_n{n}_g{g}_c{c}" for n, g, c in DENSE] + ["obs_cz_k40", "obs_cz_k200"]:
            f = sets_dir / f"{name}.json"
            if f.exists():
                sets.append((name, json.loads(f.read_text())))
        d = sets_dir.parent / "directions.json"
        if d.exists():
            dirs = {int(k): np.array(v) for k, v in json.loads(d.read_text()).items()}
    if not sets:
        print(f"{sets_dir} has no sets: drawing the dense sets here (numpy)", file=sys.stderr)
        sets = [(f"cz_n{n}_g{g}_c{c}", dense_set(n, g, c, n * 10**6 + g * 10**3 + c))
                for n, g, c in DENSE]
    if dirs is None:
        rng = np.random.default_rng(99)
        dirs = {}
        for n in sorted({s["dim"] for _, s in sets}):
            d = rng.uniform(-1.0, 1.0, (16, n))
            dirs[n] = d / np.linalg.norm(d, axis=1, keepdims=True)
    return sets, dirs


def measure(name, data, dirs, seconds, zo, sp):
    n = data["dim"]
    g = np.array(data["generators"], dtype=float).reshape(n, -1)
    ng = g.shape[1]
    a = np.array(data["constraints"], dtype=float).reshape(-1, ng)
    c = np.array(data["center"], dtype=float)
    b = np.array(data["offsets"], dtype=float)
    gs, as_ = sp.csc_matrix(g), sp.csc_matrix(a)
    ours = cc.Ccg.constrained_zonotope(g, c, a, b)
    theirs = zo.ConZono(gs, c, as_, b, False)
    r = np.random.default_rng(5).normal(size=(n, n))
    rs = sp.csc_matrix(r)
    p = ours.center()
    it = {"k": 0}

    def cycle(f):
        def call():
            f(dirs[it["k"] % len(dirs)])
            it["k"] += 1
        return call

    rows = [
        ("build", lambda: cc.Ccg.constrained_zonotope(g, c, a, b),
         lambda: zo.ConZono(gs, c, as_, b, False)),
        ("linear map", lambda: r @ ours, lambda: zo.affine_map(theirs, rs)),
        ("Minkowski sum", lambda: ours + ours, lambda: zo.minkowski_sum(theirs, theirs)),
        ("intersection", lambda: ours & ours, lambda: zo.intersection(theirs, theirs)),
        ("support", cycle(ours.support), cycle(theirs.support)),
        ("support, batched", None, None),
        ("interval hull", ours.interval_hull, theirs.bounding_box),
        ("emptiness", ours.emptiness, theirs.is_empty),
        ("contains point", lambda: ours.contains_point(p), lambda: theirs.contains_point(p)),
    ]
    out = {"set": name, "n": n, "n_g": ng, "n_c": a.shape[0], "ops": {}}
    for op, f_ours, f_theirs in rows:
        if op == "support, batched":
            t, calls = timed(lambda: ours.support_values(dirs), seconds)
            out["ops"][op] = {"ours": t / len(dirs), "zonoopt": None, "calls": calls}
            continue
        t_o, _ = timed(f_ours, seconds)
        t_z, _ = timed(f_theirs, seconds)
        out["ops"][op] = {"ours": t_o, "zonoopt": t_z}
    # What the two answered (not timed).
    ub = np.array([s.upper for s in ours.supports(dirs)])
    zv = np.array([theirs.support(d) for d in dirs])
    out["support_max_rel_diff"] = float(np.max(np.abs(zv - ub) / np.maximum(np.abs(ub), 1e-300)))
    # ZonoOpt's box against points of the set: the solver's maximizers of
    # ±x_i (feasible to 1e-8). A positive cut means ZonoOpt's box leaves
    # out part of the set, by that share of the box's width.
    box = theirs.bounding_box()
    lo, hi = np.asarray(box.lower()), np.asarray(box.upper())
    eye = np.eye(n)
    far_hi = np.array([s.estimate for s in ours.supports(eye)])
    far_lo = -np.array([s.estimate for s in ours.supports(-eye)])
    h = ours.interval_hull()
    width = h.hi - h.lo
    out["zonoopt_box_cut"] = float(np.max(np.maximum(far_hi - hi, lo - far_lo) / width))
    out["hull_width_ratio"] = [float(np.min((hi - lo) / width)), float(np.max((hi - lo) / width))]
    out["emptiness"] = [ours.emptiness().status, bool(theirs.is_empty())]
    out["contains"] = [ours.contains_point(p).status, bool(theirs.contains_point(p))]
    return out


def table(results):
    ops = list(results[0]["ops"])
    head = "| operation | " + " | ".join(
        f"{r['set']} (n {r['n']}, {r['n_g']}/{r['n_c']})" for r in results) + " |"
    lines = [head, "|---|" + "---|" * len(results)]
    for op in ops:
        cells = []
        for r in results:
            o = r["ops"][op]
            if o["zonoopt"] is None:
                cells.append(f"{fmt(o['ours'])} / –")
            else:
                cells.append(f"{fmt(o['ours'])} / {fmt(o['zonoopt'])}")
        lines.append(f"| {op} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", default=str(REPO / "target" / "support-compare" / "sets"))
    ap.add_argument("--seconds", type=float, default=0.3, help="per operation and library")
    ap.add_argument("--markdown", help="also write the table to this file")
    ap.add_argument("--json", help="also write every number to this file")
    args = ap.parse_args()
    try:
        import scipy.sparse as sp
        import zonoopt as zo
    except ImportError as e:
        print(f"needs scipy and zonoopt ({e}): pip install zonoopt scipy", file=sys.stderr)
        return 1
    from importlib.metadata import version
    print(f"ccg_coopnav {cc.__version__}, zonoopt {version('zonoopt')}, numpy {np.__version__}",
          file=sys.stderr)
    sets, dirs = load_sets(Path(args.sets))
    results = []
    for name, data in sets:
        r = measure(name, data, dirs[data["dim"]], args.seconds, zo, sp)
        lo, hi = r["hull_width_ratio"]
        print(f"{name}: support max rel. diff {r['support_max_rel_diff']:.1e}, "
              f"ZonoOpt box width / our hull width {lo:.4f}–{hi:.4f}, "
              f"ZonoOpt box cuts the set by {max(r['zonoopt_box_cut'], 0.0):.1e} of its width, "
              f"emptiness {r['emptiness']}, contains {r['contains']}", file=sys.stderr)
        results.append(r)
    # Two tables (dense, observer) keep the columns readable.
    text = ""
    for group in (
        [r for r in results if r["set"].startswith("cz_n2")],
        [r for r in results if r["set"].startswith("cz_n8")],
        [r for r in results if r["set"].startswith("obs")],
    ):
        if group:
            text += table(group) + "\n"
    print("ours / ZonoOpt, median wall time of one call\n")
    print(text)
    if hasattr(os, "getloadavg"):
        print("load average after the run: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    if args.markdown:
        Path(args.markdown).write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
