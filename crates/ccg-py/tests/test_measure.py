"""The range–bearing and position sets: every position consistent with a
measurement is in its set, and the areas are the paper's."""

import math

import numpy as np
import pytest

import ccg_coopnav as cc
from samplers import directions

AUV_NOISE = cc.RangeBearingNoise.symmetric(0.01, math.radians(10))


def consistent_positions(rng, y, noise, count):
    """Positions p with y = (‖p‖ + v_r, ang(p) + v_b) for noise within its
    bounds: the annular sector, corners included."""
    vr = rng.uniform(*noise.range, count)
    vb = rng.uniform(*noise.bearing, count)
    vr[:4] = [noise.range[0], noise.range[0], noise.range[1], noise.range[1]]
    vb[:4] = [noise.bearing[0], noise.bearing[1], noise.bearing[0], noise.bearing[1]]
    rho = np.maximum(y.range - vr, 0.0)
    alpha = y.bearing - vb
    return np.column_stack([rho * np.cos(alpha), rho * np.sin(alpha)])


@pytest.mark.parametrize("family", ["ccg", "cz"])
@pytest.mark.parametrize("bearing_deg", [10.0, 30.0, 100.0])
def test_range_bearing_set_holds_every_consistent_position(rng, family, bearing_deg):
    y = cc.RangeBearing.of_position([5.0, 5.0])
    noise = cc.RangeBearingNoise.symmetric(0.01, math.radians(bearing_deg))
    z = cc.range_bearing_set(y, noise, family)
    assert z.is_constrained_zonotope == (family == "cz")
    pts = consistent_positions(rng, y, noise, 500)
    for d in directions(rng, 2, 24):
        best = (pts @ d).max()
        assert z.support(d).upper >= best - 1e-12 * (1 + abs(best))
    for p in pts[:6]:
        assert not z.contains_point(p).is_outside


def test_fig3_areas():
    """Fig. 3 (AUV case): the CCG set has the area of the sector's convex
    hull, the constrained zonotope that of the tangent trapezoid."""
    y = cc.RangeBearing.of_position([5.0, 5.0])
    rho0, rho1, a0, a1 = cc.sector_bounds(y, AUV_NOISE)
    width = a1 - a0
    assert width == pytest.approx(math.radians(20))
    hull = cc.sector_hull_area(rho0, rho1, width)
    trap = cc.trapezoid_area(rho0, rho1, width)
    assert hull == pytest.approx(0.2250, abs=5e-4) and trap == pytest.approx(0.3150, abs=5e-4)
    assert cc.tangent_polygon_area(rho0, rho1, width) == trap
    a_ccg = cc.range_bearing_set(y, AUV_NOISE, "ccg").area_bounds(1e-4, 512)
    a_cz = cc.range_bearing_set(y, AUV_NOISE, "cz").area_bounds(1e-4, 512)
    assert a_ccg.inner <= hull + 1e-6 and hull <= a_ccg.outer < hull * (1 + 2e-4)
    assert a_cz.inner <= trap + 1e-6 and trap <= a_cz.outer < trap * (1 + 2e-4)
    poly = cc.annular_sector_polygon(y, AUV_NOISE, 50)
    assert poly.shape == (100, 2)
    # The exact (non-convex) sector lies inside both sets.
    z = cc.range_bearing_set(y, AUV_NOISE, "ccg")
    for d in directions(np.random.default_rng(3), 2, 12):
        assert z.support(d).upper >= (poly @ d).max() - 1e-12


def test_position_sets():
    gps = cc.position_set([10.0, -2.0], 0.1)
    assert (gps.n_generators, gps.n_constraints) == (2, 0)
    p = [10.0 + 0.06, -2.0 - 0.08]  # 0.1 m away: noise at its bound
    assert not gps.contains_point(p).is_outside
    assert gps.contains_point([10.0, -1.8]).is_outside
    box = cc.position_set([10.0, -2.0], 0.1, "cz")
    h = box.interval_hull()
    assert box.is_constrained_zonotope and 10.1 <= h.hi[0] < 10.1 + 1e-9
    assert cc.position_set([1.0, 2.0, 3.0], 0.5).dim == 3


def test_measurement_objects():
    y = cc.RangeBearing(2.0, 0.5)
    assert (y.range, y.bearing) == (2.0, 0.5)
    assert cc.RangeBearing.of_position([0.0, 2.0]).bearing == pytest.approx(math.pi / 2)
    n = cc.RangeBearingNoise.symmetric(0.01, 0.2)
    assert n.range == (-0.01, 0.01) and n.bearing == (-0.2, 0.2)
    assert cc.RangeBearingNoise((-0.01, 0.01), (-0.2, 0.2)) == n
    with pytest.raises(cc.InvalidArgumentError):
        cc.RangeBearingNoise.symmetric(-1.0, 0.1)
