"""Construction, data and the exact operations of Ccg, checked on the data
they must produce and on sampled points."""

import pickle

import numpy as np
import pytest

import ccg_coopnav as cc
from samplers import directions, sample_unconstrained


def test_constructor_data_round_trip():
    g = np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 2.0]])
    a = np.array([[1.0, 1.0, 0.0]])
    z = cc.Ccg(g, [1.0, -1.0], a, [0.5], blocks=[("linf", 2), cc.Block.l2(1)])
    assert (z.dim, z.n_generators, z.n_constraints, z.order) == (2, 3, 1, 2)
    np.testing.assert_array_equal(z.G, g)
    np.testing.assert_array_equal(z.c, [1.0, -1.0])
    np.testing.assert_array_equal(z.A, a)
    np.testing.assert_array_equal(z.b, [0.5])
    assert z.blocks == [cc.Block("linf", 2), cc.Block("l2", 1)]
    assert [(b.kind, s, e) for b, s, e in z.block_ranges()] == [("linf", 0, 2), ("l2", 2, 3)]
    assert not z.is_constrained_zonotope and z.has_bounded_generators
    # Outputs are copies: the set is immutable.
    z.G[0, 0] = 99.0
    assert z.G[0, 0] == 1.0


def test_default_block_is_one_linf_block_and_lists_are_accepted():
    z = cc.Ccg([[1, 0], [0, 1]], [0, 0])
    assert z.blocks == [cc.Block.linf(2)] and z.is_constrained_zonotope
    assert z.G.dtype == np.float64  # integer lists become float64


def test_adjacent_linf_blocks_merge_and_balls_do_not():
    g = np.eye(2, 4)
    z = cc.Ccg(g, [0, 0], blocks=[("linf", 1), ("linf", 1), ("l2", 1), ("l2", 1)])
    assert [(b.kind, b.size) for b in z.blocks] == [("linf", 2), ("l2", 1), ("l2", 1)]


def test_interval_and_balls():
    box = cc.Ccg.interval([0.0, 1.0], [2.0, 1.0])
    assert box.n_generators == 1  # the zero-width coordinate has none
    h = box.interval_hull()
    assert h.lo[0] <= 0.0 and h.hi[0] >= 2.0 and h.lo[1] <= 1.0 <= h.hi[1]
    for ctor in (cc.Ccg.ball_l2, cc.Ccg.ball_l1, cc.Ccg.ball_linf):
        assert ctor([1.0, 2.0, 3.0], 0.0).n_generators == 0  # a point
        b = ctor([1.0, 2.0, 3.0], 0.5)
        assert b.dim == 3 and b.support([1, 0, 0]).upper >= 1.5


def test_linear_map_matches_the_map_of_sampled_points(rng):
    z = cc.Ccg.ball_l2([1.0, 0.0], 1.0) + cc.Ccg.zonotope([[1, 2], [0, 1]], [0, 1])
    r = rng.normal(size=(3, 2))
    mapped = r @ z
    assert mapped == z.linear_map(r) and mapped.dim == 3
    np.testing.assert_allclose(mapped.G, r @ z.G)
    pts = sample_unconstrained(rng, z, 300) @ r.T
    for d in directions(rng, 3, 8):
        assert mapped.support(d).upper >= (pts @ d).max() - 1e-12


def test_minkowski_sum_and_translation(rng):
    a = cc.Ccg.ball_l1([0.0, 0.0], 1.0)
    b = cc.Ccg.ball_l2([2.0, 1.0], 0.5)
    s = a + b
    assert s == a.minkowski_sum(b)
    np.testing.assert_array_equal(s.c, [2.0, 1.0])
    # Support of a sum is the sum of supports (closed form: no constraints).
    for d in directions(rng, 2, 8):
        assert s.support(d).upper >= a.support(d).upper + b.support(d).upper - 1e-12
        assert s.support(d).upper <= a.support(d).upper + b.support(d).upper + 1e-12
    t = np.array([1.0, -3.0])
    np.testing.assert_array_equal((a + t).c, t)
    np.testing.assert_array_equal((t + a).c, t)
    np.testing.assert_array_equal(a.translate(t).c, t)


def test_cartesian_product_and_projection(rng):
    a = cc.Ccg.ball_l2([1.0, 2.0], 1.0)
    b = cc.Ccg.interval([-1.0], [3.0])
    p = a.cartesian_product(b)
    assert p.dim == 3
    h = p.interval_hull()
    assert h.lo[2] <= -1.0 and h.hi[2] >= 3.0 and h.hi[2] < 3.0 + 1e-9
    back = p.project([0, 1])
    for d in directions(rng, 2, 6):
        assert abs(back.support(d).upper - a.support(d).upper) < 1e-9


def test_intersection_is_exact_on_sampled_points(rng):
    disc = cc.Ccg.ball_l2([0.0, 0.0], 1.0)
    square = cc.Ccg.interval([-0.5, -2.0], [2.0, 2.0])
    cap = disc & square
    assert cap == disc.intersect(square)
    pts = rng.uniform(-1.0, 1.0, (2000, 2))
    inside = pts[(np.hypot(pts[:, 0], pts[:, 1]) <= 1.0) & (pts[:, 0] >= -0.5)]
    for d in directions(rng, 2, 12):
        s = cap.support(d)
        assert s.upper >= (inside @ d).max() - 1e-12
        # and tight: the true support is the max over the (dense) samples
        assert s.upper <= (inside @ d).max() + 0.05


def test_intersect_mapped_is_the_preimage_intersection(rng):
    # Z = unit box in R^2; Y = {y : |y| <= 0.5} with R = [1 1]: |x1 + x2| <= 0.5.
    z = cc.Ccg.interval([-1.0, -1.0], [1.0, 1.0])
    y = cc.Ccg.interval([-0.5], [0.5])
    w = z.intersect_mapped([[1.0, 1.0]], y)
    assert w.dim == 2
    assert w.support([1.0, 1.0]).upper == pytest.approx(0.5, abs=1e-6)
    assert w.support([1.0, 0.0]).upper == pytest.approx(1.0, abs=1e-6)
    assert w.contains_point([0.9, -0.9]).is_inside
    assert w.contains_point([0.5, 0.5]).is_outside


def test_halfspace_and_from_halfspaces():
    tri = cc.Ccg.from_halfspaces([[-1, 0], [0, -1], [1, 1]], [0, 0, 1])
    a = tri.area_bounds(1e-4, 256)
    assert a.inner <= 0.5 + 1e-6 and a.outer >= 0.5 - 1e-9 and a.outer < 0.5 + 1e-3
    boxed = cc.Ccg.from_halfspaces([[1.0, 1.0]], [0.0], bounding_box=([-1, -1], [1, 1]))
    assert boxed.area_bounds(1e-4, 256).outer == pytest.approx(2.0, rel=1e-3)
    half = cc.Ccg.interval([-1, -1], [1, 1]).intersect_halfspace([1.0, 1.0], 0.0)
    assert half.support([1.0, 0.0]).upper == pytest.approx(1.0, abs=1e-6)


def test_serialization_round_trips_bit_for_bit():
    z = (cc.Ccg.ball_l2([0.1, 0.2], 0.3) & cc.Ccg.interval([0.0, 0.0], [1.0, 1.0])).translate(
        [1e-17, -3.0]
    )
    assert cc.Ccg.from_json(z.to_json()) == z
    assert cc.Ccg.from_dict(z.to_dict()) == z
    assert pickle.loads(pickle.dumps(z)) == z
    d = z.to_dict()
    assert set(d) == {"dim", "generators", "center", "constraints", "offsets", "blocks"}
    assert d["blocks"][0] == {"kind": "l2", "size": 2}


def test_block_objects():
    b = cc.Block.second_order_cone(3)
    assert (b.kind, b.size, b.is_ball) == ("second_order_cone", 3, False)
    assert cc.Block("l2", 2) == cc.Block.l2(2) and hash(cc.Block.l2(2)) == hash(cc.Block("l2", 2))
    assert cc.Block.l2(2).support([3.0, -4.0]) >= 5.0
    assert cc.Block.linf(2).support([3.0, -4.0]) >= 7.0
    assert cc.Block.non_negative(2).support([-1.0, 1e-30]) == float("inf")
    assert pickle.loads(pickle.dumps(b)) == b
    assert repr(b) == "Block('second_order_cone', 3)"


def test_numpy_defers_matmul_and_add_to_the_set():
    z = cc.Ccg.ball_l2([0.0, 0.0], 1.0)
    r = np.array([[2.0, 0.0], [0.0, 3.0]])
    assert isinstance(r @ z, cc.Ccg)
    assert isinstance(np.array([1.0, 1.0]) + z, cc.Ccg)
