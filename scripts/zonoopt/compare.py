#!/usr/bin/env python3
"""Our certified support function beside ZonoOpt's (docs/support-comparison.md).

Runs the Rust example `support_compare` (which exports the sets in our JSON
layout, the directions and our timings), then times ZonoOpt's
`ConZono.support` at default settings on the same constrained zonotopes and
directions, in the same run, and prints a markdown table.

    python3 scripts/zonoopt/compare.py [--out DIR] [--skip-cargo] [--regen]
                                       [--seconds S] [--markdown FILE]
                                       [--tight EPS] [--highs]

`--skip-cargo` reads an existing DIR instead of running cargo. Two optional
extras, printed as a second table: `--tight EPS` also runs ZonoOpt with
`eps_prim = eps_dual = EPS` (and `k_max_admm = 100000`), one call per
direction, to show what ZonoOpt's accuracy costs; `--highs` solves each
support LP with SciPy's HiGHS as an independent reference value. Without
zonoopt (or numpy/scipy) installed, the table has our columns only and the
script exits 0. See scripts/zonoopt/README.md.
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def run_cargo(out, regen, seconds):
    cmd = [
        "cargo", "run", "--release", "-p", "coopnav",
        "--example", "support_compare", "--", str(out),
        "--seconds", str(seconds),
    ]
    if regen:
        cmd.append("--regen")
    print("$", " ".join(cmd), file=sys.stderr, flush=True)
    subprocess.run(cmd, cwd=REPO, check=True, stdout=subprocess.DEVNULL)


def fmt_time(s):
    if s is None or (isinstance(s, float) and math.isnan(s)):
        return "–"
    if s < 1e-3:
        return f"{1e6 * s:.0f} µs"
    if s < 1.0:
        return f"{1e3 * s:.2f} ms"
    return f"{s:.2f} s"


def load_zonoopt():
    try:
        import numpy as np
        import scipy.sparse as sp
        import zonoopt as zo
    except ImportError as e:
        return None, str(e)
    return (np, sp, zo), None


def zonoopt_set(mods, data):
    np, sp, zo = mods
    g = sp.csc_matrix(np.array(data["generators"], dtype=float).reshape(data["dim"], -1))
    n_g = g.shape[1]
    a = sp.csc_matrix(np.array(data["constraints"], dtype=float).reshape(-1, n_g))
    # Our `linf` generators are ξ ∈ [-1, 1]: ZonoOpt's canonical form
    # (zero_one_form=False), so G, c, A, b carry over unchanged.
    return zo.ConZono(g, np.array(data["center"], dtype=float), a,
                      np.array(data["offsets"], dtype=float), False)


def time_zonoopt(mods, z, dirs, seconds):
    """Per-call wall times of `z.support(d)` (default settings), one untimed
    round first, all directions in turn until `seconds` are spent; plus the
    process CPU time over the timed calls (to see threading)."""
    np = mods[0]
    ds = [np.array(d, dtype=float) for d in dirs]
    for d in ds:
        z.support(d)
    times = []
    cpu0 = time.process_time()
    while not times or sum(times) < seconds:
        for d in ds:
            t0 = time.perf_counter()
            z.support(d)
            times.append(time.perf_counter() - t0)
    cpu = time.process_time() - cpu0
    return times, cpu


def zonoopt_values(mods, z, dirs):
    """Values and solver diagnostics, one (untimed) call per direction."""
    np, _, zo = mods
    out = []
    for d in dirs:
        sol = zo.OptSolution()
        v = z.support(np.array(d, dtype=float), solution=sol)
        out.append({
            "value": float(v),
            "iter": int(sol.iter),
            "converged": bool(sol.converged),
            "infeasible": bool(sol.infeasible),
            "primal_residual": float(sol.primal_residual),
            "dual_residual": float(sol.dual_residual),
            "startup_time": float(sol.startup_time),
            "run_time": float(sol.run_time),
        })
    return out


def tight_zonoopt(mods, z, dirs, eps):
    """One call per direction with tightened tolerances: times and values."""
    np, _, zo = mods
    st = zo.OptSettings()
    st.eps_prim = eps
    st.eps_dual = eps
    st.k_max_admm = 100000
    times, out = [], []
    for d in dirs:
        sol = zo.OptSolution()
        t0 = time.perf_counter()
        v = z.support(np.array(d, dtype=float), settings=st, solution=sol)
        times.append(time.perf_counter() - t0)
        out.append({"value": float(v), "iter": int(sol.iter),
                    "converged": bool(sol.converged)})
    return times, out


def highs_values(mods, data, dirs):
    """Reference values: each support LP max (Gᵀd)ᵀξ, Aξ = b, ξ ∈ [-1, 1]ⁿᵍ
    solved by SciPy's HiGHS (not certified either, but a simplex/IPM with
    1e-7 tolerances and crossover: an independent check of the values)."""
    np = mods[0]
    from scipy.optimize import linprog
    g = np.array(data["generators"], dtype=float).reshape(data["dim"], -1)
    a = np.array(data["constraints"], dtype=float).reshape(-1, g.shape[1])
    c = np.array(data["center"], dtype=float)
    b = np.array(data["offsets"], dtype=float)
    out, times = [], []
    for d in dirs:
        d = np.array(d, dtype=float)
        t0 = time.perf_counter()
        r = linprog(-(g.T @ d), A_eq=a, b_eq=b, bounds=(-1, 1), method="highs")
        times.append(time.perf_counter() - t0)
        out.append({"value": float(-r.fun + d @ c) if r.status == 0 else math.nan})
    return times, out


def compare_values(ours, theirs):
    """Largest |ZonoOpt − upper| / |upper|, and the signed extremes of
    (ZonoOpt − upper) / scale (scale = 1 + Σ|dᵢcᵢ| + Σ|dᵢGᵢⱼ|)."""
    rel, lo, hi = 0.0, math.inf, -math.inf
    for o, t in zip(ours, theirs):
        diff = t["value"] - o["upper"]
        rel = max(rel, abs(diff) / max(abs(o["upper"]), 1e-300))
        lo = min(lo, diff / o["scale"])
        hi = max(hi, diff / o["scale"])
    return rel, lo, hi


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(REPO / "target" / "support-compare"))
    ap.add_argument("--skip-cargo", action="store_true")
    ap.add_argument("--regen", action="store_true",
                    help="rebuild the cached observer sets (minutes)")
    ap.add_argument("--seconds", type=float, default=1.5,
                    help="time spent per set and mode, each side")
    ap.add_argument("--markdown", help="also write the table(s) to this file")
    ap.add_argument("--tight", type=float, metavar="EPS",
                    help="also run ZonoOpt with eps_prim = eps_dual = EPS")
    ap.add_argument("--only", metavar="NAME",
                    help="ZonoOpt only on the sets whose name contains NAME")
    ap.add_argument("--highs", action="store_true",
                    help="also solve each LP with SciPy's HiGHS (reference values)")
    args = ap.parse_args()
    out = Path(args.out).resolve()

    if not args.skip_cargo:
        run_cargo(out, args.regen, args.seconds)
    ours = json.loads((out / "ours.json").read_text())
    dirs = json.loads((out / "directions.json").read_text())

    mods, why = load_zonoopt()
    if mods is None:
        print(f"zonoopt not available ({why}): our numbers only "
              f"(pip install -r scripts/zonoopt/requirements.txt)", file=sys.stderr)
    else:
        from importlib.metadata import version
        zo = mods[2]
        print(f"zonoopt {version('zonoopt')}, default solver: "
              f"{zo.get_default_solver_settings().solver_name()}", file=sys.stderr)

    rows, results, extra = [], [], []
    for s in ours["sets"]:
        d = dirs[s["directions"]]
        fresh, reused = s["fresh"]["median_s"], s["reused"]["median_s"]
        r = {"set": s["name"], "dim": s["dim"], "n_g": s["n_g"], "n_c": s["n_c"],
             "ours_fresh_s": fresh, "ours_reused_s": reused,
             "certificates": sorted({v["certificate"] for v in s["values"]})}
        zo_cell = ratio = diff_cell = iters = "–"
        if mods is None:
            zo_cell = "not installed"
        elif not s["constrained_zonotope"]:
            zo_cell = "n/a (ℓ2 blocks)"
        elif args.only and args.only not in s["name"]:
            zo_cell = "skipped"
        else:
            data = json.loads((out / s["file"]).read_text())
            t0 = time.perf_counter()
            z = zonoopt_set(mods, data)
            build = time.perf_counter() - t0
            times, cpu = time_zonoopt(mods, z, d, args.seconds)
            vals = zonoopt_values(mods, z, d)
            med = statistics.median(times)
            rel, lo, hi = compare_values(s["values"], vals)
            it = [v["iter"] for v in vals]
            conv = sum(v["converged"] for v in vals)
            r.update({"zonoopt_s": med, "zonoopt_build_s": build,
                      "zonoopt_cpu_over_wall": cpu / sum(times),
                      "zonoopt_calls": len(times), "zonoopt": vals,
                      "max_rel_diff": rel, "diff_over_scale": [lo, hi]})
            zo_cell = fmt_time(med)
            ratio = f"{med / fresh:.2f} / {med / reused:.2f}"
            diff_cell = f"{rel:.1e} ({lo:+.1e} … {hi:+.1e})"
            iters = f"{int(statistics.median(it))} ({min(it)}–{max(it)}), {conv}/{len(vals)}"
            cells = []
            if args.tight is not None:
                tt, tv = tight_zonoopt(mods, z, d, args.tight)
                trel = compare_values(s["values"], tv)[0]
                tmed = statistics.median(tt)
                r.update({"zonoopt_tight_s": tmed, "zonoopt_tight": tv})
                cells += [fmt_time(tmed), f"{tmed / fresh:.1f} / {tmed / reused:.1f}",
                          f"{trel:.1e}",
                          str(int(statistics.median(v["iter"] for v in tv)))]
            if args.highs:
                ht, hv = highs_values(mods, data, d)
                hrel = compare_values(s["values"], hv)[0]
                r.update({"highs_s": statistics.median(ht), "highs": hv})
                cells += [fmt_time(statistics.median(ht)), f"{hrel:.1e}"]
            if cells:
                extra.append(f"| {s['name']} | " + " | ".join(cells) + " |")
        results.append(r)
        rows.append(f"| {s['name']} | {s['dim']} | {s['n_g']}/{s['n_c']} | "
                    f"{fmt_time(fresh)} | {fmt_time(reused)} | {zo_cell} | {ratio} | "
                    f"{diff_cell} | {iters} |")

    head = ("| set | n | n_g/n_c | ours, fresh (median) | ours, reused (median) | "
            "ZonoOpt (median) | ZonoOpt ÷ ours (fresh / reused) | "
            "max rel. diff to ours (signed diff ÷ scale: min … max) | "
            "ZonoOpt ADMM iterations, median (range), converged |\n"
            "|---|---|---|---|---|---|---|---|---|")
    table = head + "\n" + "\n".join(rows) + "\n"
    if extra:
        cols = []
        if args.tight is not None:
            cols += [f"ZonoOpt, eps {args.tight:g} (median)", "÷ ours (fresh / reused)",
                     "max rel. diff", "ADMM iterations (median)"]
        if args.highs:
            cols += ["HiGHS (median)", "max rel. diff HiGHS − ours"]
        table += ("\n| set | " + " | ".join(cols) + " |\n|---|" + "---|" * len(cols)
                  + "\n" + "\n".join(extra) + "\n")
    print(table)
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    if load:
        print(f"load average after the run: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    (out / "compare.json").write_text(json.dumps({"rows": results}, indent=1))
    if args.markdown:
        Path(args.markdown).write_text(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
