"""Reductions (outer bounds of their input) and the message codec (round
trips, outward f32 rounding, rejection of damaged bytes)."""

import math

import numpy as np
import pytest

import ccg_coopnav as cc
from samplers import directions, random_cz


def hexagon(center=(10.0, -3.0)):
    normals = [[math.cos(k * math.pi / 3), math.sin(k * math.pi / 3)] for k in range(6)]
    return cc.Polygon(center, normals, [1.0] * 6)


def observer_like(rng, n=4, rounds=12):
    """A box cut by many half-spaces and grown by disturbances (order grows)."""
    x = cc.Ccg.interval([-1.0] * n, [1.0] * n)
    w = cc.Ccg.ball_linf([0.0] * n, 0.05)
    for _ in range(rounds):
        h = rng.normal(size=n)
        x = (x + w).intersect_halfspace(h / np.linalg.norm(h), 0.8)
    return x


def test_enclosing_polygon_contains_the_set(rng):
    z, pts, _ = random_cz(rng, 2, 10, 4)
    poly, report = cc.enclosing_polygon(z, 6, report=True)
    assert poly.sides == 6 and set(report) == {"directions", "outer_area", "inner_area"}
    assert report["inner_area"] <= report["outer_area"] <= poly.area() + 1e-9
    for d in directions(rng, 2, 16):
        assert poly.support(d) >= z.support(d).upper - 1e-9
        assert poly.support(d) >= (pts @ d).max()
    assert all(poly.contains(p) for p in pts)
    assert poly.vertices().shape == (6, 2)
    # The constrained zonotope of the polygon contains the polygon.
    cz = poly.to_ccg()
    assert cz.is_constrained_zonotope
    for v in poly.vertices():
        assert not cz.contains_point(v).is_outside
    g = cc.enclosing_polygon(z, 6, selection="greedy")
    assert g.area() >= poly.area() - 1e-9  # the optimal selection is the smallest


def test_reduce_planar_order_and_soundness(rng):
    cap = cc.Ccg.ball_l2([0.0, 0.0], 1.0) & cc.Ccg.interval([-0.8, -0.8], [0.8, 0.8])
    r = cc.reduce_planar(cap, 4)
    assert (r.n_generators, r.n_constraints, r.order) == (8, 6, 4)
    for d in directions(rng, 2, 16):
        assert r.support(d).upper >= cap.support(d).upper - 1e-9


@pytest.mark.parametrize("method", ["combined", "scott_girard", "scott_combastel", "template_polytope"])
def test_reduce_outer_is_an_outer_bound(rng, method):
    x = observer_like(rng)
    assert x.order > 3
    y, report = cc.reduce_outer(x, 3, method=method, report=True)
    assert y.order <= 3 and isinstance(report, dict) and "support_queries" in report
    for d in directions(rng, 4, 16):
        assert y.support(d).upper >= x.support(d).estimate - 1e-7


def test_reduce_outer_with_template_directions(rng):
    x = observer_like(rng)
    t = np.eye(4)[:2] + np.eye(4)[1:3]
    y = cc.reduce_outer(x, 3, template_directions=t)
    assert y.order <= 3
    with pytest.raises(cc.DimensionError):
        cc.reduce_outer(x, 3, template_directions=np.ones((2, 3)))


def test_simplify_exact_keeps_the_set(rng):
    sq = cc.Ccg.interval([-1.0, -1.0], [1.0, 1.0])
    cut = sq.intersect_halfspace([1.0, 0.0], 5.0)  # a redundant half-space
    s = cc.simplify_exact(cut)
    assert (s.n_generators, s.n_constraints) == (2, 0)
    x = observer_like(rng, rounds=6)
    s = cc.simplify_exact(x)
    for d in directions(rng, 4, 12):
        assert s.support(d).upper >= x.support(d).estimate - 1e-7
        assert s.support(d).estimate <= x.support(d).upper + 1e-6


def test_message_round_trip_f64_is_lossless():
    p = hexagon()
    data = cc.encode_message(p, "f64")
    assert isinstance(data, bytes) and len(data) == cc.message_bytes(4, "f64") == 170
    assert cc.decode_message(data) == p
    assert cc.numbers_per_message(4) == 20 and cc.message_bits(4, "f32") == 720


def test_message_f32_contains_the_sent_polygon(rng):
    z, _, _ = random_cz(rng, 2, 12, 5)
    p = cc.enclosing_polygon(z, 6)
    data = cc.encode_message(p, "f32")
    assert len(data) == cc.message_bytes(4, "f32") == 90
    q = cc.decode_message(data)
    for v in p.vertices():
        assert q.contains(v)
    for d in directions(rng, 2, 32):
        assert q.support(d) >= p.support(d) - 1e-12 * (1 + abs(p.support(d)))


def test_compact_message_contains_the_sent_polygon(rng):
    z, _, _ = random_cz(rng, 2, 12, 5)
    p = cc.enclosing_polygon(z, 6)
    data = cc.encode_message(p, "compact")
    assert len(data) == cc.message_bytes(4, "compact") < cc.message_bytes(4, "f32")
    q = cc.decode_message(data)
    for v in p.vertices():
        assert q.contains(v)
    for d in directions(rng, 2, 32):
        assert q.support(d) >= p.support(d) - 1e-12 * (1 + abs(p.support(d)))
    with pytest.raises(cc.InvalidArgumentError, match="unknown precision"):
        cc.encode_message(p, "f16")


def test_damaged_messages_are_rejected():
    data = bytearray(cc.encode_message(hexagon()))
    with pytest.raises(cc.MessageError, match="truncated"):
        cc.decode_message(bytes(data[:20]))
    with pytest.raises(cc.MessageError, match="trailing bytes"):
        cc.decode_message(bytes(data) + b"\x00")
    flipped = bytearray(data)
    flipped[30] ^= 0x01
    with pytest.raises(cc.MessageError, match="checksum mismatch"):
        cc.decode_message(bytes(flipped))
    with pytest.raises(cc.MessageError, match="bad header"):
        cc.decode_message(bytes(64))


def test_polygon_checks_its_data():
    with pytest.raises(cc.UnboundedError):
        cc.Polygon([0, 0], [[1, 0], [0, 1], [-1, 0]], [1, 1, 1])
    with pytest.raises(cc.EmptySetError):
        cc.Polygon([0, 0], [[1, 0], [0, 1], [-1, -1]], [-1, -1, -1])
    with pytest.raises(cc.InvalidArgumentError):
        cc.Polygon([0, 0], [[1, 0], [0, 1]], [1, 1])
    sq = cc.Polygon([3, 4], [[1, 0], [0, 1], [-1, 0], [0, -1]], [1, 1, 1, 1])
    assert sq.area() == pytest.approx(4.0) and sq.contains([3.5, 4.9]) and not sq.contains([4.5, 4])
    np.testing.assert_allclose(sq.centroid(), [3.0, 4.0])
