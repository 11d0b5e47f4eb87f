#!/usr/bin/env python3
"""Fig. 3 of Rego & Silvestre, "Cooperative navigation using constrained
convex generators", from Python, and one slot of the paper's AUV observer.

1. The set of positions consistent with a range-and-bearing measurement
   (the annular sector of Fig. 1), its constrained-zonotope enclosure (the
   tangent trapezoid of Fig. 2) and its CCG enclosure (eq. 10, Fig. 3): the
   certified area bounds of both sets beside their closed forms, for the
   drawn measurement and for the paper's two noise cases. With matplotlib
   installed, the figure is drawn to ``--out`` (default ``fig3.png``).
2. Slot k = 1 of the paper's AUV fleet (N = 4, CCG observer): vehicle 1
   broadcasts its frame and takes a GPS fix, the others receive the frame and
   measure range and bearing to vehicle 1; every node's set of its own
   position is printed, and checked to contain the truth.

    python examples/fig3.py [--out fig3.png] [--no-plot]
"""

import argparse
import math

import numpy as np

import ccg_coopnav as cc


def measurement_sets(range_m, bearing_deg, range_noise, bearing_noise_deg):
    y = cc.RangeBearing(range_m, math.radians(bearing_deg))
    noise = cc.RangeBearingNoise.symmetric(range_noise, math.radians(bearing_noise_deg))
    return y, noise, cc.range_bearing_set(y, noise, "ccg"), cc.range_bearing_set(y, noise, "cz")


def print_areas(label, y, noise, ccg, cz):
    rho0, rho1, a0, a1 = cc.sector_bounds(y, noise)
    width = a1 - a0
    exact = 0.5 * width * (rho1**2 - rho0**2)  # the annular sector itself
    hull = cc.sector_hull_area(rho0, rho1, width)
    tangent = cc.tangent_polygon_area(rho0, rho1, width)
    a_ccg = ccg.area_bounds(1e-4, 1024)
    a_cz = cz.area_bounds(1e-4, 1024)
    print(f"{label}")
    print(f"  annular sector (exact set)        {exact:10.4f} m²")
    print(f"  CCG set, eq. (10), Fig. 3         {a_ccg.inner:10.4f} ≤ area ≤ {a_ccg.outer:.4f} m²"
          f"   (closed form {hull:.4f}; {ccg.n_generators} generators, {ccg.n_constraints} constraints)")
    print(f"  CZ set, Fig. 2                    {a_cz.inner:10.4f} ≤ area ≤ {a_cz.outer:.4f} m²"
          f"   (closed form {tangent:.4f}; {cz.n_generators} generators, {cz.n_constraints} constraints)")
    print(f"  CZ / CCG                          {a_cz.outer / a_ccg.outer:10.3f}")


def draw(path, y, noise, ccg, cz):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure (pip install matplotlib)")
        return
    sector = cc.annular_sector_polygon(y, noise, 200)
    rho0, rho1, a0, a1 = cc.sector_bounds(y, noise)
    am = 0.5 * (a0 + a1)
    points = np.array([
        [rho1 * math.cos(a0), rho1 * math.sin(a0)],
        [rho0 * math.cos(a0), rho0 * math.sin(a0)],
        [rho1 * math.cos(a1), rho1 * math.sin(a1)],
        [rho0 * math.cos(a1), rho0 * math.sin(a1)],
        [rho1 * math.cos(am), rho1 * math.sin(am)],
    ])
    fig, axes = plt.subplots(1, 2, figsize=(11, 5), sharex=True, sharey=True)
    for ax, z, colour, title in (
        (axes[0], cz, "tab:red", "Fig. 2: CZ enclosure of the measurement set"),
        (axes[1], ccg, "tab:blue", "Fig. 3: CCG enclosure of the measurement set"),
    ):
        outer = z.outer_polygon(256)
        ax.fill(*outer.T, color=colour, alpha=0.5, label="enclosure (certified outer polygon)")
        ax.fill(*sector.T, facecolor="none", edgecolor="black", label="exact set (annular sector)")
        ax.plot(*points.T, "ko", ms=4)
        for j, p in enumerate(points):
            ax.annotate(str(j + 1), p, textcoords="offset points", xytext=(4, 4))
        ax.set_title(title)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal")
        ax.legend(loc="lower left", fontsize=8)
    axes[0].set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"figure written to {path}")


def one_observer_slot():
    cfg = cc.FleetConfig.auv_paper("ccg")
    n = cfg.n_vehicles
    # The frames are tagged with the fleet key and the mission id; a real
    # fleet draws both at random (cc.FleetKey.from_bytes(secrets.token_bytes(32))).
    creds = cc.Credentials.for_simulation(1)
    nodes = [cc.Node(i, cfg, creds) for i in range(n)]
    # The truth: the nominal formation (p^1 − p^j = d_1j), moved by u_0.
    offsets = np.array(cfg.to_dict()["offsets"])
    truth0 = -offsets
    truth = truth0 + cfg.dt * nodes[0].inputs
    k = 1  # broadcaster: vehicle mod(k − 1, N) = 0
    out = nodes[0].step(k, measurements=[cc.Measurement.position(truth[0])])
    frame = out["broadcast"]
    print(f"\nslot k = {k}: vehicle 1 broadcast a frame of {len(frame)} bytes")
    for i in range(1, n):
        y = cc.RangeBearing.of_position(truth[i] - truth[0])
        res = nodes[i].step(k, [cc.Measurement.range_bearing_to(0, y)], [frame])
        bad = [e for e in res["events"] if e["kind"] in ("fault", "frame_rejected", "message_missing")]
        assert not bad, bad
    for i, node in enumerate(nodes):
        own = node.position_set(i)
        area = own.area_bounds(1e-3, 256)
        inside = node.fleet_set.contains_point(truth.ravel())
        assert not inside.is_outside
        print(f"  vehicle {i + 1}: own-position set {area.inner:.3f} ≤ area ≤ {area.outer:.3f} m²,"
              f" truth {inside.status} the fleet set, order {node.fleet_set.order}")
    same = all(node.controller_bits() == nodes[0].controller_bits() for node in nodes)
    print(f"  inputs u_1 identical on every node: {same}")
    print("  (vehicle 1 broadcasts before its GPS update, so the followers' sets stay"
          " their prior boxes\n   until its next frame at k = 5, as in the paper's Sec. 3.1)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="fig3.png", help="where to draw the figure")
    ap.add_argument("--no-plot", action="store_true", help="print only")
    args = ap.parse_args()
    # The drawn measurement (crates/scenarios/configs/measurement.toml): the
    # paper's own ±0.01 m would make the sector a 2 cm arc.
    drawn = measurement_sets(7.07, 45.0, 1.0, 30.0)
    print_areas("drawn measurement: y = (7.07 m, 45°), r = ±1 m, b = ±30°", *drawn)
    rho = math.hypot(5.0, 5.0)
    print_areas("paper, AUVs: y = (7.07 m, 45°), r = ±0.01 m, b = ±10°",
                *measurement_sets(rho, 45.0, 0.01, 10.0))
    print_areas("paper, drones: y = (7.07 m, 45°), r = ±0.01 m, b = ±30°",
                *measurement_sets(rho, 45.0, 0.01, 30.0))
    if not args.no_plot:
        draw(args.out, *drawn)
    one_observer_slot()


if __name__ == "__main__":
    main()
