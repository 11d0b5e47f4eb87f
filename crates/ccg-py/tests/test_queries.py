"""Soundness of the certified queries against points known to be in the set:
support values (with their certificate and maximizer), emptiness, point
containment, interval hulls and area bounds."""

import math

import numpy as np
import pytest

import ccg_coopnav as cc
from samplers import directions, random_cz, sample_unconstrained

# A sampled point's own rounding (numpy's G ξ + c), relative to its size.
ROUNDING = 1e-12


def mixed_sets():
    """Unconstrained sets of every bounded block kind, in 2 and 4 dimensions."""
    r = np.random.default_rng(7)
    return [
        cc.Ccg.zonotope(r.normal(size=(2, 5)), r.normal(size=2)),
        cc.Ccg.ellipsoid(r.normal(size=(3, 3)), r.normal(size=3)),
        cc.Ccg.ball_l1([1.0, 2.0, 3.0, 4.0], 0.7).linear_map(r.normal(size=(4, 4))),
        cc.Ccg.ball_l2([0.0, 0.0], 1.0) + cc.Ccg.zonotope(r.normal(size=(2, 3)), [0, 0]),
        cc.Ccg(
            r.normal(size=(4, 6)), r.normal(size=4), blocks=[("l2", 2), ("l1", 2), ("linf", 2)]
        ),
    ]


@pytest.mark.parametrize("z", mixed_sets(), ids=lambda z: repr(z))
def test_closed_form_support_bounds_every_sample(rng, z):
    pts = sample_unconstrained(rng, z, 400)
    for d in directions(rng, z.dim, 16):
        s = z.support(d)
        assert s.certificate == "closed_form"
        best = (pts @ d).max()
        assert s.upper >= best - ROUNDING * (1 + abs(best))


@pytest.mark.parametrize("shape", [(2, 8, 3), (3, 12, 5), (6, 20, 8)])
def test_certified_support_of_constrained_zonotopes(rng, shape):
    z, pts, _ = random_cz(rng, *shape)
    d = directions(rng, z.dim, 24)
    bounds = z.supports(d)
    values = z.support_values(d)
    assert values.shape == (24,)
    for di, s, v in zip(d, bounds, values):
        assert s.upper == v
        best = (pts @ di).max()
        assert s.upper >= best - ROUNDING * (1 + abs(best))
        assert s.certificate in ("dual", "fallback")
        # The certified gap: the solver's value is below the bound.
        assert s.estimate <= s.upper + 1e-9 * (1 + abs(s.upper))
        # The maximizer attains the estimate and lies in the certified hull.
        assert s.point is not None and s.point.shape == (z.dim,)
        assert float(di @ s.point) == pytest.approx(s.estimate, abs=1e-7 * (1 + abs(s.upper)))
    # One call per direction gives the same bounds as the batched solver.
    for di, s in zip(d[:4], bounds[:4]):
        assert z.support(di).upper == pytest.approx(s.upper, rel=1e-9, abs=1e-12)


def test_maximizer_is_in_the_set(rng):
    z, _, _ = random_cz(rng, 3, 10, 4)
    hull = z.interval_hull()
    for d in directions(rng, 3, 8):
        x = z.support(d).point
        assert np.all(x >= hull.lo - 1e-7) and np.all(x <= hull.hi + 1e-7)
        # Boundary point: never proved outside.
        assert not z.contains_point(x).is_outside


def test_interval_hull_contains_every_sample(rng):
    z, pts, _ = random_cz(rng, 4, 14, 6)
    h = z.interval_hull()
    assert np.all(h.lo <= pts.min(axis=0) + ROUNDING) and np.all(pts.max(axis=0) <= h.hi + ROUNDING)
    assert h.contains(np.clip(pts[0], h.lo, h.hi))
    assert not h.contains(h.hi + 1.0)


def test_emptiness_with_its_margin(rng):
    z, _, _ = random_cz(rng, 3, 9, 4)
    e = z.emptiness()
    assert e.status == "non_empty" and e.is_non_empty and 0 < e.margin <= 1
    far = cc.Ccg.ball_l2([0.0, 0.0], 1.0) & cc.Ccg.ball_l2([3.0, 0.0], 1.0)
    e = far.emptiness()
    assert e.status == "empty" and e.is_empty and math.isnan(e.margin)
    # Two unit discs touching at one point: the scaled test sits on t* = 1.
    touching = cc.Ccg.ball_l2([0.0, 0.0], 1.0) & cc.Ccg.ball_l2([2.0, 0.0], 1.0)
    e = touching.emptiness()
    assert e.status in ("undecided", "non_empty")
    if e.status == "undecided":
        assert abs(e.margin) < 1e-3


def test_containment_of_inside_and_outside_points(rng):
    z, pts, xi_point = random_cz(rng, 3, 10, 4)
    # The point of ξ0 (‖ξ0‖∞ ≤ 0.9) is inside with margin.
    c = z.contains_point(xi_point)
    assert c.status == "inside" and c.margin > 0
    # Sampled points are never proved outside.
    for p in pts[:15]:
        assert z.contains_point(p).status != "outside"
    # A point beyond the certified hull is proved outside.
    h = z.interval_hull()
    out = z.contains_point(h.hi + 0.5)
    assert out.status == "outside" and out.is_outside and math.isnan(out.margin)


def test_center_is_in_the_set(rng):
    z, _, _ = random_cz(rng, 2, 7, 3)
    p = z.center()
    assert p.shape == (2,) and not z.contains_point(p).is_outside
    np.testing.assert_array_equal(cc.Ccg.ball_l2([4.0, 5.0], 1.0).center(), [4.0, 5.0])


def test_area_bounds_bracket_known_areas():
    disc = cc.Ccg.ball_l2([0.0, 0.0], 1.0)
    a = disc.area_bounds(1e-4, 1024)
    assert a.inner <= math.pi <= a.outer and a.relative_gap <= 1e-4
    cap = disc & cc.Ccg.interval([0.0, -2.0], [2.0, 2.0])  # a half disc
    a = cap.area_bounds(1e-3, 512)
    assert a.inner <= math.pi / 2 + 1e-6 and math.pi / 2 <= a.outer
    assert a.directions >= 3


def test_outer_and_inner_polygons(rng):
    z = cc.Ccg.ball_l2([1.0, 1.0], 2.0)
    outer = z.outer_polygon(16)
    inner = z.inner_polygon(16)
    assert outer.shape == (16, 2) and inner.shape == (16, 2)
    # Every vertex of the outer 16-gon lies outside the disc, every inner one on it.
    assert np.all(np.hypot(*(outer - 1.0).T) >= 2.0 - 1e-12)
    assert np.allclose(np.hypot(*(inner - 1.0).T), 2.0, atol=1e-7)


def test_unbounded_cone_support_is_infinite():
    # The second-order cone {‖x‖ ≤ t} in the plane (t, x): unbounded along +t.
    cone = cc.Ccg(np.eye(2), [0.0, 0.0], blocks=[("second_order_cone", 2)])
    s = cone.support([1.0, 0.0])
    assert s.upper == math.inf and s.certificate == "unbounded"
    assert cone.support([-1.0, 0.0]).upper <= 1e-12
    with pytest.raises(cc.UnboundedError):
        cone.area_bounds()
