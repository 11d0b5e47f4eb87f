"""Bad input raises an exception of the CcgCoopnavError hierarchy with the
Rust message; nothing panics and nothing answers silently."""

import math

import numpy as np
import pytest

import ccg_coopnav as cc


def test_the_hierarchy():
    for name in (
        "DimensionError",
        "NonFiniteError",
        "InvalidArgumentError",
        "EmptySetError",
        "UnboundedError",
        "NumericOverflowError",
        "SolveError",
        "MessageError",
        "ConfigError",
        "SlotOrderError",
        "NodeInputError",
    ):
        cls = getattr(cc, name)
        assert issubclass(cls, cc.CcgCoopnavError) and issubclass(cls, Exception)
    for name in ("DimensionError", "NonFiniteError", "InvalidArgumentError", "MessageError"):
        assert issubclass(getattr(cc, name), ValueError)


def test_mismatched_dimensions():
    a2 = cc.Ccg.ball_l2([0.0, 0.0], 1.0)
    a3 = cc.Ccg.ball_l2([0.0, 0.0, 0.0], 1.0)
    with pytest.raises(cc.DimensionError, match=r"minkowski_sum: dimension mismatch \(expected 2, found 3\)"):
        a2 + a3
    with pytest.raises(cc.DimensionError, match="intersect"):
        a2 & a3
    with pytest.raises(cc.DimensionError, match="linear_map"):
        a2.linear_map(np.eye(3))
    with pytest.raises(cc.DimensionError, match="support"):
        a2.support([1.0, 0.0, 0.0])
    with pytest.raises(cc.DimensionError, match="contains_point"):
        a2.contains_point([1.0])
    with pytest.raises(cc.DimensionError, match="intersect_mapped"):
        a2.intersect_mapped(np.eye(2), a3)
    with pytest.raises(cc.DimensionError, match="rows of G vs len of c"):
        cc.Ccg(np.eye(2), [0.0, 0.0, 0.0])
    with pytest.raises(cc.DimensionError, match="sum of block sizes"):
        cc.Ccg(np.eye(2), [0.0, 0.0], blocks=[("l2", 3)])
    with pytest.raises(cc.DimensionError, match="columns of A"):
        cc.Ccg(np.eye(2), [0.0, 0.0], [[1.0, 1.0, 1.0]], [0.0])
    # A 1-D array where a matrix is expected, and the reverse.
    with pytest.raises(cc.DimensionError, match="G: expected a 2-D array"):
        cc.Ccg.zonotope([1.0, 2.0], [0.0, 0.0])
    with pytest.raises(cc.DimensionError, match="c: expected a 1-D array"):
        cc.Ccg.zonotope(np.eye(2), np.eye(2))
    with pytest.raises(cc.DimensionError, match=r"shape \(k, 2\)"):
        a2.supports(np.ones((3, 5)))
    with pytest.raises(cc.DimensionError, match="expected 2, found 3"):
        a3.area_bounds()  # areas need a planar set


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_nan_and_infinity(bad):
    with pytest.raises(cc.NonFiniteError, match="NaN or an infinite value"):
        cc.Ccg(np.array([[1.0, bad], [0.0, 1.0]]), [0.0, 0.0])
    with pytest.raises(cc.NonFiniteError):
        cc.Ccg.ball_l2([bad, 0.0], 1.0)
    with pytest.raises(cc.NonFiniteError):
        cc.Ccg.ball_l2([0.0, 0.0], bad)
    z = cc.Ccg.ball_l2([0.0, 0.0], 1.0)
    with pytest.raises(cc.NonFiniteError, match="direction"):
        z.support([bad, 1.0])
    with pytest.raises(cc.NonFiniteError, match="point"):
        z.contains_point([bad, 1.0])
    with pytest.raises(cc.NonFiniteError):
        z.linear_map([[bad, 0.0], [0.0, 1.0]])
    with pytest.raises(cc.NonFiniteError):
        z.translate([0.0, bad])
    with pytest.raises(cc.NonFiniteError):
        cc.range_bearing_set(cc.RangeBearing(bad, 0.0), cc.RangeBearingNoise.symmetric(0.1, 0.1))


def test_overflow():
    z = cc.Ccg.ball_linf([1e308, 0.0], 1.0)
    with pytest.raises(cc.NumericOverflowError, match="overflows f64"):
        z.translate([1e308, 0.0])
    assert issubclass(cc.NumericOverflowError, OverflowError)


def test_none_in_a_list_is_nan():
    with pytest.raises(cc.NonFiniteError):
        cc.Ccg.point([1.0, None])


def test_empty_sets():
    empty = cc.Ccg.ball_l2([0.0, 0.0], 1.0) & cc.Ccg.ball_l2([3.0, 0.0], 1.0)
    assert empty.emptiness().is_empty
    with pytest.raises(cc.EmptySetError, match="the set is empty"):
        empty.interval_hull()
    with pytest.raises(cc.EmptySetError):
        empty.support([1.0, 0.0])
    with pytest.raises(cc.EmptySetError):
        empty.area_bounds()
    with pytest.raises(cc.EmptySetError):
        empty.center()
    with pytest.raises(cc.EmptySetError):
        cc.enclosing_polygon(empty, 6)
    with pytest.raises(cc.EmptySetError):
        cc.reduce_planar(empty, 4)
    # A range below its noise bound: no position is consistent.
    with pytest.raises(cc.EmptySetError):
        cc.range_bearing_set(
            cc.RangeBearing(0.0, 0.0), cc.RangeBearingNoise((0.5, 1.0), (-0.1, 0.1))
        )


def test_invalid_arguments():
    with pytest.raises(cc.InvalidArgumentError, match="radius must be non-negative"):
        cc.Ccg.ball_l2([0.0, 0.0], -1.0)
    with pytest.raises(cc.InvalidArgumentError, match=r"lo\[0\] = 2 > hi\[0\] = 1"):
        cc.Ccg.interval([2.0], [1.0])
    with pytest.raises(cc.InvalidArgumentError, match="unknown kind"):
        cc.Block("l3", 2)
    with pytest.raises(cc.InvalidArgumentError, match="size must be at least 1"):
        cc.Block("l2", 0)
    with pytest.raises(cc.InvalidArgumentError, match="give both A and b"):
        cc.Ccg(np.eye(2), [0.0, 0.0], A=np.eye(2))
    with pytest.raises(cc.InvalidArgumentError, match="unknown set family"):
        cc.position_set([0.0, 0.0], 1.0, family="box")
    with pytest.raises(cc.InvalidArgumentError, match="out of range"):
        cc.Ccg.ball_l2([0.0, 0.0], 1.0).project([0, 2])
    with pytest.raises(cc.InvalidArgumentError, match="the normal h is zero"):
        cc.Ccg.ball_l2([0.0, 0.0], 1.0).intersect_halfspace([0.0, 0.0], 1.0)
    with pytest.raises(cc.InvalidArgumentError, match="relative gap"):
        cc.Ccg.ball_l2([0.0, 0.0], 1.0).area_bounds(rel_gap=0.0)
    with pytest.raises(cc.InvalidArgumentError, match="sides must be in 3"):
        cc.enclosing_polygon(cc.Ccg.ball_l2([0.0, 0.0], 1.0), 2)
    with pytest.raises(cc.InvalidArgumentError, match="target order must be at least 1"):
        cc.reduce_outer(cc.Ccg.ball_l2([0.0, 0.0], 1.0), 0)
    with pytest.raises(cc.InvalidArgumentError, match="unknown method"):
        cc.reduce_outer(cc.Ccg.ball_l2([0.0, 0.0], 1.0), 2, method="magic")
    with pytest.raises(cc.InvalidArgumentError, match="missing field"):
        cc.Ccg.from_json('{"dim": 1}')
    with pytest.raises(cc.InvalidArgumentError, match="unknown variant"):
        cc.Ccg.from_dict(
            {"dim": 1, "generators": [[1.0]], "center": [0.0], "constraints": [],
             "offsets": [], "blocks": [{"kind": "l3", "size": 1}]}
        )
    with pytest.raises(cc.InvalidArgumentError, match="range noise bounds out of order"):
        cc.RangeBearingNoise((1.0, -1.0), (0.0, 0.1))


def test_errors_leave_sets_untouched():
    z = cc.Ccg.ball_l2([0.0, 0.0], 1.0)
    before = z.to_json()
    with pytest.raises(cc.DimensionError):
        z.minkowski_sum(cc.Ccg.point([0.0]))
    assert z.to_json() == before
