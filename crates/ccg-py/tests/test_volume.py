"""Certified n-D volume bounds bracket known volumes."""

import math

import numpy as np
import pytest

import ccg_coopnav as cc


def test_boxes_simplices_and_zonotopes_in_3_to_5_dimensions(rng):
    for n in (3, 4, 5):
        lo = rng.uniform(-1.0, 0.0, n)
        hi = lo + rng.uniform(0.5, 2.0, n)
        v = cc.Ccg.interval(lo, hi).volume_bounds()
        exact = float(np.prod(hi - lo))
        assert v.inner <= exact <= v.outer, (n, v)
        # At the default budget: a box is found whole up to 4-D; 5-D stops
        # at its 160 directions a few per cent short.
        assert v.relative_gap < (1e-2 if n <= 4 else 0.1), (n, v)
    # The simplex {x ≥ 0, Σx ≤ 1} in 3-D has volume 1/6.
    h = np.vstack([-np.eye(3), np.ones((1, 3))])
    simplex = cc.Ccg.from_halfspaces(h, [0.0, 0.0, 0.0, 1.0])
    v = simplex.volume_bounds()
    assert v.inner <= 1 / 6 <= v.outer and v.relative_gap < 0.05, v
    # A zonotope's volume: for n generators in R^n, |det G|·2^n.
    g = rng.normal(size=(3, 3))
    v = cc.Ccg.zonotope(g, [1.0, 2.0, 3.0]).volume_bounds()
    exact = abs(np.linalg.det(g)) * 8
    assert v.inner <= exact <= v.outer and v.relative_gap < 0.05, v
    assert v.inner_points > 0 and v.directions > 0


def test_the_unit_ball_in_3_d():
    v = cc.Ccg.ball_l2([0.0, 0.0, 0.0], 1.0).volume_bounds(rel_gap=1e-2)
    exact = 4.0 / 3.0 * math.pi
    assert v.inner <= exact <= v.outer and v.relative_gap < 0.3
    assert not v.converged  # a curved set is never found whole


def test_volume_errors_and_empty_sets():
    with pytest.raises(cc.InvalidArgumentError, match="dimension must be"):
        cc.Ccg.ball_l2([0.0] * 9, 1.0).volume_bounds()
    with pytest.raises(cc.InvalidArgumentError, match="relative gap"):
        cc.Ccg.ball_l2([0.0] * 3, 1.0).volume_bounds(rel_gap=math.nan)
    cone = cc.Ccg(np.eye(2), [0.0, 0.0], blocks=[("second_order_cone", 2)])
    with pytest.raises(cc.UnboundedError):
        cone.volume_bounds()
    empty = cc.Ccg.ball_l2([0.0] * 3, 1.0) & cc.Ccg.ball_l2([3.0, 0.0, 0.0], 1.0)
    v = empty.volume_bounds()
    assert v.inner == 0.0 == v.outer
