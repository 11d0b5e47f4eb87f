"""Sets with known points, for the soundness tests.

Every sampler returns points that are in the set in exact arithmetic (up to
numpy's own rounding when it evaluates ``G ξ + c``), so the certified answers
of the library can be checked against them.
"""

import numpy as np

import ccg_coopnav as cc


def sample_ball(rng, kind, size, count):
    """Points of the unit ball of `kind` (`linf`, `l2`, `l1`), boundary included."""
    if kind == "linf":
        x = rng.uniform(-1.0, 1.0, (count, size))
        # A third of them on faces and corners: coordinates pushed to ±1.
        m = count // 3
        x[:m] = np.where(rng.uniform(size=(m, size)) < 0.5, np.sign(x[:m]), x[:m])
        return x
    g = rng.normal(size=(count, size))
    if kind == "l2":
        g /= np.linalg.norm(g, axis=1, keepdims=True)
    elif kind == "l1":
        g /= np.abs(g).sum(axis=1, keepdims=True)
    else:
        raise ValueError(kind)
    r = rng.uniform(size=(count, 1)) ** (1.0 / size)
    r[: count // 3] = 1.0
    return g * r


def sample_unconstrained(rng, z, count):
    """Points of a set without constraints: ξ sampled block by block."""
    assert z.n_constraints == 0
    xis = []
    for blk, start, stop in z.block_ranges():
        xis.append(sample_ball(rng, blk.kind, stop - start, count))
    xi = np.hstack(xis) if xis else np.zeros((count, 0))
    return xi @ z.G.T + z.c


def random_cz(rng, n, ng, nc):
    """A random non-empty constrained zonotope with a known feasible ξ0
    (``b = A ξ0``, ``‖ξ0‖∞ ≤ 0.9``), and feasible points along null-space
    directions of ``A`` (each scaled to stay in the unit box)."""
    g = rng.uniform(-1.0, 1.0, (n, ng))
    c = rng.uniform(-2.0, 2.0, n)
    a = rng.uniform(-1.0, 1.0, (nc, ng))
    xi0 = rng.uniform(-0.9, 0.9, ng)
    b = a @ xi0
    z = cc.Ccg.constrained_zonotope(g, c, a, b)
    _, _, vt = np.linalg.svd(a)
    null = vt[nc:]
    pts = []
    for _ in range(200):
        v = rng.normal(size=null.shape[0]) @ null
        # largest s with |xi0 + s v|∞ ≤ 1
        with np.errstate(divide="ignore"):
            lim = np.where(v > 0, (1 - xi0) / v, np.where(v < 0, (-1 - xi0) / v, np.inf))
        s = rng.uniform(0.0, 1.0) * lim.min()
        pts.append(g @ (xi0 + s * v) + c)
    return z, np.array(pts), g @ xi0 + c


def directions(rng, n, count):
    d = rng.normal(size=(count, n))
    return d / np.linalg.norm(d, axis=1, keepdims=True)
