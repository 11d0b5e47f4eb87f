//! Certified planar geometry: outer and inner areas and outer vertices from
//! certified support lines and certified member points, with every rounding
//! error bounded (error model of `crate::rounding`).
//!
//! All computations run relative to a reference point `o` near the set, so
//! the errors scale with the size of the set, not with its distance from the
//! origin; shifting the lines to `o` is itself rounded outward.
//!
//! * **Lines.** Sample `k` certifies `d_kᵀx ≤ h_k` for the rounded direction
//!   `d_k = fl(cos θ_k, sin θ_k)` the query used. Relative to `o` the offset
//!   is `h'_k ≥ h_k − d_kᵀo` (rounded up), so `P' = ⋂_k {x : d_kᵀx ≤ h'_k}`
//!   contains `Z − o`.
//! * **Vertices.** The intersection of lines `a`, `b` is computed by
//!   Cramer's rule with an error radius per coordinate from the error bounds
//!   of its numerator `N` and of `D = det(d_a, d_b)` (which must be certified
//!   positive: consecutive directions less than `π` apart):
//!   `ρ ≤ e_N/D_lo + |N̂| e_D / D_lo² + u|v̂| + η₀`, with `D_lo = D̂ − e_D`.
//!   Radii are kept per coordinate: a set far thinner in one direction than
//!   in the other would otherwise pay the large coordinate's error in the
//!   small one.
//! * **Outer area.** A line whose edge length `τ_kᵀ(v_k − v_{k−1})` is not
//!   certified non-negative may be redundant; it is dropped (which only
//!   enlarges `P'`) until every edge is. The polygon of the exact vertices is
//!   then convex and equals `P'`; its shoelace area exceeds the computed one
//!   by at most `½Σ_k (|δ_k × (v̂_{k+1} − v̂_{k−1})| + |δ_k × δ_{k+1}|)` with
//!   `|δ × w| ≤ ρ_x|w_y| + ρ_y|w_x|`, plus the rounding of the sum. When
//!   convexity cannot be certified (a degenerate set), the smallest box
//!   around the vertices aligned with one of the lines bounds the area: the
//!   intersection lies in the convex hull of the consecutive vertices.
//! * **Outer vertices.** For a polygon to *contain* the set, the lines are
//!   first moved outward by `s ≥ ρ_x + ρ_y + 4u|vertex|`: the convex hull of the
//!   consecutive intersections of lines with gaps below `π` contains their
//!   intersection, and moving its vertices by less than `s` keeps it
//!   containing the set before the shift.
//! * **Inner area.** From certified members `y_k` (within `ρ_k` of the
//!   computed points) and a certified member `x_c` inside, the fan of
//!   triangles `(x_c, y_k, y_{k+1})` with certified positive orientation and
//!   total angle `2π` is a star-shaped polygon with member vertices, so it
//!   lies in the (convex) set; each triangle's area is bounded below. Points
//!   that break the orientation are dropped.

use crate::rounding::{
    ETA, U, add_up, div_up, dot_error, dot_with_error, exponent, ldexp, mul_up, sub_down,
};

/// A line `dᵀx ≤ h` relative to the reference point.
#[derive(Debug, Clone, Copy)]
pub(super) struct Line {
    pub d: [f64; 2],
    pub h: f64,
}

/// The lines of certified samples `(direction, upper)` relative to `o`, with
/// offsets rounded up (`+∞` stays `+∞`).
pub(super) fn relative_lines(samples: &[([f64; 2], f64)], o: [f64; 2]) -> Vec<Line> {
    samples
        .iter()
        .map(|&(d, h)| {
            let (dot, err) = dot_with_error(&d, &o);
            Line {
                d,
                h: add_up(add_up(h, -dot), err),
            }
        })
        .collect()
}

/// A vertex with its error radius per coordinate.
#[derive(Debug, Clone, Copy)]
struct Vertex {
    v: [f64; 2],
    rho: [f64; 2],
}

/// The certified determinant `det(d_a, d_b)` and its error bound.
fn det(a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
    let p = a[0] * b[1];
    let q = a[1] * b[0];
    (p - q, dot_error(2, p.abs() + q.abs()))
}

/// Intersection of two lines, or `None` unless `det(d_a, d_b)` is certified
/// positive (the gap from `a` to `b` is in `(0, π)`).
fn vertex(a: &Line, b: &Line) -> Option<Vertex> {
    let (dh, de) = det(a.d, b.d);
    let d_lo = sub_down(dh, de);
    if !(d_lo > 0.0) || !a.h.is_finite() || !b.h.is_finite() {
        return None;
    }
    let coord = |p: f64, q: f64| {
        // N = p − q, a two-term dot product.
        let n = p - q;
        let en = dot_error(2, p.abs() + q.abs());
        let v = n / dh;
        let rho = add_up(
            add_up(
                div_up(en, d_lo),
                div_up(div_up(mul_up(n.abs(), de), d_lo), d_lo),
            ),
            add_up(mul_up(v.abs(), U), ETA),
        );
        (v, rho)
    };
    let (x, rx) = coord(a.h * b.d[1], b.h * a.d[1]);
    let (y, ry) = coord(a.d[0] * b.h, b.d[0] * a.h);
    let ok = x.is_finite() && y.is_finite() && rx.is_finite() && ry.is_finite();
    ok.then_some(Vertex {
        v: [x, y],
        rho: [rx, ry],
    })
}

/// Consecutive vertices `v_k = lines[k] ∩ lines[k+1]` (cyclic), or `None` if
/// some pair is not certified to meet properly.
fn vertices(lines: &[Line]) -> Option<Vec<Vertex>> {
    let n = lines.len();
    (0..n)
        .map(|k| vertex(&lines[k], &lines[(k + 1) % n]))
        .collect()
}

/// A certified lower bound of the edge length of line `k` (from `prev` to
/// `next`) along the line's tangent `(−d_1, d_0)`.
fn edge_slack(line: &Line, prev: &Vertex, next: &Vertex) -> f64 {
    let tx = -line.d[1];
    let ty = line.d[0];
    let dx = next.v[0] - prev.v[0];
    let dy = next.v[1] - prev.v[1];
    let p = tx * dx;
    let q = ty * dy;
    let len = p + q;
    // Errors: the two differences (rounding and vertex radii), then the dot.
    let ex = add_up(add_up(prev.rho[0], next.rho[0]), mul_up(dx.abs(), U));
    let ey = add_up(add_up(prev.rho[1], next.rho[1]), mul_up(dy.abs(), U));
    let err = add_up(
        add_up(mul_up(tx.abs(), ex), mul_up(ty.abs(), ey)),
        dot_error(2, p.abs() + q.abs()),
    );
    sub_down(len, err)
}

/// Scales the offsets by a power of two `2⁻ᵉ` so that the largest is in
/// `[1, 2)` (rounded up where a tiny offset lands in the subnormal range),
/// and returns `e`: areas then scale by `2^{2e}`, and nothing in between
/// under- or overflows.
fn normalise(lines: &mut [Line]) -> i32 {
    let big = lines.iter().fold(0.0_f64, |m, l| m.max(l.h.abs()));
    if big == 0.0 || !big.is_finite() {
        return 0;
    }
    let e = exponent(big);
    for l in lines.iter_mut() {
        let v = ldexp(l.h, -e);
        l.h = if v.abs() < f64::MIN_POSITIVE && l.h != 0.0 {
            v + ETA
        } else {
            v
        };
    }
    e
}

/// `a·2^{2e}` rounded up (`a ≥ 0`).
fn unscale_up(a: f64, e: i32) -> f64 {
    let v = ldexp(a, 2 * e);
    if a > 0.0 && v < f64::MIN_POSITIVE {
        v + ETA
    } else {
        v
    }
}

/// `a·2^{2e}` rounded down (`a ≥ 0`).
fn unscale_down(a: f64, e: i32) -> f64 {
    let v = ldexp(a, 2 * e);
    if v < f64::MIN_POSITIVE {
        (v - ETA).max(0.0)
    } else {
        v
    }
}

/// Certified upper bound of the area of `⋂_k {x : d_kᵀx ≤ h_k}` for lines in
/// angular order (`+∞` when it cannot be bounded): the smaller of the
/// convex-polygon bound (after dropping possibly redundant lines one at a
/// time, the one with the least certified edge first, as long as its
/// neighbours still meet) and the smallest oriented box around the
/// consecutive vertices, which needs no convexity (the intersection lies in
/// their convex hull).
pub(super) fn outer_area(mut lines: Vec<Line>) -> f64 {
    if lines.len() < 3 || lines.iter().any(|l| !l.h.is_finite()) {
        return f64::INFINITY;
    }
    let e = normalise(&mut lines);
    // Nearly parallel neighbours (det not certified positive): drop the
    // looser one; a gap of π or more leaves the polygon unbounded.
    loop {
        let n = lines.len();
        if n < 3 {
            return f64::INFINITY;
        }
        let Some(k) = (0..n).find(|&k| vertex(&lines[k], &lines[(k + 1) % n]).is_none()) else {
            break;
        };
        let (a, b) = (lines[k], lines[(k + 1) % n]);
        if a.d[0] * b.d[0] + a.d[1] * b.d[1] <= 0.0 {
            return f64::INFINITY;
        }
        lines.remove(if a.h >= b.h { k } else { (k + 1) % n });
    }
    let Some(first) = vertices(&lines) else {
        return f64::INFINITY;
    };
    let boxed = box_area_up(&lines, &first);
    let mut vs = first;
    loop {
        let n = lines.len();
        // The least certified edge whose line can go.
        let mut worst: Option<(usize, f64)> = None;
        for k in 0..n {
            let slack = edge_slack(&lines[k], &vs[(k + n - 1) % n], &vs[k]);
            if slack >= 0.0 {
                continue;
            }
            let removable = n > 3 && vertex(&lines[(k + n - 1) % n], &lines[(k + 1) % n]).is_some();
            if removable && worst.is_none_or(|(_, s)| slack < s) {
                worst = Some((k, slack));
            }
        }
        let all_certified =
            (0..n).all(|k| edge_slack(&lines[k], &vs[(k + n - 1) % n], &vs[k]) >= 0.0);
        if all_certified {
            return unscale_up(polygon_area_up(&vs).min(boxed), e);
        }
        let Some((k, _)) = worst else {
            return unscale_up(boxed, e);
        };
        lines.remove(k);
        match vertices(&lines) {
            Some(v) => vs = v,
            None => return unscale_up(boxed, e),
        }
    }
}

/// Upper bound of the area of the convex hull of the exact vertices: the
/// smallest product of widths along a line's direction `d` and its normal
/// `d⊥` (both of norm `‖d‖`, so the product over-counts by `‖d‖² ≥ 1 − 4u`).
fn box_area_up(lines: &[Line], vs: &[Vertex]) -> f64 {
    let mut best = f64::INFINITY;
    for l in lines {
        let axes = [l.d, [-l.d[1], l.d[0]]];
        let mut area = 1.0 + 8.0 * U;
        for u in axes {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for v in vs {
                let (p, err) = dot_with_error(&u, &v.v);
                let r = add_up(
                    err,
                    add_up(mul_up(v.rho[0], u[0].abs()), mul_up(v.rho[1], u[1].abs())),
                );
                hi = hi.max(add_up(p, r));
                lo = lo.min(sub_down(p, r));
            }
            area = mul_up(area, -sub_down(lo, hi));
        }
        best = best.min(area);
    }
    best
}

/// Upper bound of the area of the convex polygon of the exact vertices.
fn polygon_area_up(vs: &[Vertex]) -> f64 {
    let n = vs.len();
    let mut s = 0.0_f64;
    let mut mag = 0.0_f64;
    let mut perturb = 0.0_f64;
    for k in 0..n {
        let (a, b) = (vs[k].v, vs[(k + 1) % n].v);
        let p = a[0] * b[1];
        let q = b[0] * a[1];
        s += p - q;
        mag += p.abs() + q.abs();
        // |δ_k × (v_{k+1} − v_{k−1})| ≤ ρ_x|w_y| + ρ_y|w_x|, |w| ≤ |prev| + |next|.
        let (prev, next) = (vs[(k + n - 1) % n].v, vs[(k + 1) % n].v);
        let (r, r1) = (vs[k].rho, vs[(k + 1) % n].rho);
        let wx = prev[0].abs() + next[0].abs();
        let wy = prev[1].abs() + next[1].abs();
        perturb = add_up(perturb, mul_up(r[0], wy));
        perturb = add_up(perturb, mul_up(r[1], wx));
        perturb = add_up(perturb, mul_up(r[0], r1[1]));
        perturb = add_up(perturb, mul_up(r[1], r1[0]));
    }
    if !(s > 0.0) || !s.is_finite() {
        return f64::INFINITY;
    }
    // Area = ½ (Σ + error), halving exact.
    0.5 * add_up(add_up(s, dot_error(2 * n, mag)), perturb)
}

/// Outer vertices (relative to `o`) whose convex hull, translated back by
/// `o` in floating point, contains `o + P'` (see the module docs); `None`
/// if some consecutive pair is not certified to meet.
pub(super) fn outer_vertices(lines: &[Line], o: [f64; 2]) -> Option<Vec<[f64; 2]>> {
    let reach = |vs: &[Vertex]| {
        vs.iter().fold(0.0_f64, |m, v| {
            let big = (v.v[0] + o[0]).abs().max((v.v[1] + o[1]).abs());
            // ‖·‖₂ ≤ ρ_x + ρ_y, plus the translation's rounding.
            m.max(add_up(add_up(v.rho[0], v.rho[1]), mul_up(4.0 * U, big)))
        })
    };
    let base = vertices(lines)?;
    // Twice the 2-norm reach, 1 + 4u for ‖d‖ ≠ 1.
    let mut shift = mul_up(2.0, reach(&base));
    for _ in 0..4 {
        let moved: Vec<Line> = lines
            .iter()
            .map(|l| Line {
                d: l.d,
                h: add_up(l.h, shift),
            })
            .collect();
        let vs = vertices(&moved)?;
        let need = mul_up(reach(&vs), 1.0 + 4.0 * U);
        if need <= shift {
            return Some(vs.iter().map(|v| [v.v[0] + o[0], v.v[1] + o[1]]).collect());
        }
        shift = mul_up(2.0, need);
    }
    None
}

/// A computed point `p̂` within `rho` (per coordinate) of an exact member.
#[derive(Debug, Clone, Copy)]
pub(super) struct Member {
    pub p: [f64; 2],
    pub rho: [f64; 2],
}

/// Certified lower bound of the area of the set from members `ys` in
/// angular order around the member `anchor` (`0` when nothing is certified).
pub(super) fn inner_area(anchor: Member, ys: &[Member]) -> f64 {
    // Differences to the anchor with their radii (vertex and anchor error,
    // and the rounding of the subtraction). Points too close to the anchor
    // for their radius are of no use for the angle count: drop them.
    let mut arms: Vec<([f64; 2], [f64; 2])> = ys
        .iter()
        .filter_map(|y| {
            let a = [y.p[0] - anchor.p[0], y.p[1] - anchor.p[1]];
            let big = a[0].abs().max(a[1].abs());
            let r = [0, 1].map(|i| add_up(add_up(y.rho[i], anchor.rho[i]), mul_up(a[i].abs(), U)));
            let ok = a[0].is_finite() && a[1].is_finite();
            (ok && add_up(r[0], r[1]) < 1e-3 * big).then_some((a, r))
        })
        .collect();
    // Work in units of the largest arm (a power of two), so that the
    // products below neither under- nor overflow; radii rounded up, and a
    // scaled coordinate that lost bits in the subnormal range moves by at
    // most η₀.
    let big = arms
        .iter()
        .fold(0.0_f64, |m, (a, _)| m.max(a[0].abs()).max(a[1].abs()));
    let e = if big > 0.0 && big.is_finite() {
        exponent(big)
    } else {
        0
    };
    let down = |v: f64| ldexp(v, -e);
    let lost = |v: f64| {
        if v != 0.0 && down(v).abs() < f64::MIN_POSITIVE {
            ETA
        } else {
            0.0
        }
    };
    for (a, r) in arms.iter_mut() {
        *r = [0, 1].map(|i| add_up(add_up(down(r[i]), lost(r[i])), lost(a[i])));
        *a = [down(a[0]), down(a[1])];
    }
    loop {
        let n = arms.len();
        if n < 3 {
            return 0.0;
        }
        let areas: Vec<f64> = (0..n)
            .map(|k| triangle_area_down(arms[k], arms[(k + 1) % n]))
            .collect();
        if let Some(k) = areas.iter().position(|a| !(*a > 0.0)) {
            // Drop the later point of a triangle not certified positive.
            arms.remove((k + 1) % n);
            continue;
        }
        // Exactly one turn around the anchor: every exact angle is within
        // 2e-3 of the computed one (radius below 1e-3 of the arm), so with
        // at most 500 arms the sum is 2π·w ± 1 and w is read off.
        let turn: f64 = (0..n)
            .map(|k| {
                let (a, b) = (arms[k].0, arms[(k + 1) % n].0);
                (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1])
            })
            .sum();
        if n > 500 || (turn - 2.0 * std::f64::consts::PI).abs() > 1.0 {
            return 0.0;
        }
        // Σ of lower bounds, rounded down, back in the original units.
        let scaled = -areas.iter().fold(0.0, |acc, a| add_up(acc, -a));
        return unscale_down(scaled, e);
    }
}

/// Lower bound of the area `½ a × b` of the triangle spanned by two arms
/// (each within its per-coordinate radius of the exact arm).
fn triangle_area_down(a: ([f64; 2], [f64; 2]), b: ([f64; 2], [f64; 2])) -> f64 {
    let ((u, ru), (v, rv)) = (a, b);
    let p = u[0] * v[1];
    let q = u[1] * v[0];
    let cross = p - q;
    // |δu × v| + |u × δv| + |δu × δv| and the rounding of the cross product.
    let terms = [
        mul_up(ru[0], v[1].abs()),
        mul_up(ru[1], v[0].abs()),
        mul_up(rv[0], u[1].abs()),
        mul_up(rv[1], u[0].abs()),
        mul_up(ru[0], rv[1]),
        mul_up(ru[1], rv[0]),
        dot_error(2, p.abs() + q.abs()),
    ];
    let err = terms.iter().fold(0.0, |acc, t| add_up(acc, *t));
    0.5 * sub_down(cross, err)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(t: f64) -> [f64; 2] {
        [t.cos(), t.sin()]
    }

    #[test]
    fn square_from_many_lines_has_its_area() {
        // 64 certified lines of the square [−1, 1]²: those through a corner
        // are redundant and dropped.
        let samples: Vec<([f64; 2], f64)> = (0..64)
            .map(|k| {
                let d = dir(2.0 * std::f64::consts::PI * k as f64 / 64.0);
                (d, d[0].abs() + d[1].abs() + 1e-15)
            })
            .collect();
        let lines = relative_lines(&samples, [0.0, 0.0]);
        let a = outer_area(lines.clone());
        assert!((4.0..4.0 + 1e-12).contains(&a), "{a}");
        let vs = outer_vertices(&lines, [0.0, 0.0]).unwrap();
        assert_eq!(vs.len(), 64);
        for c in [[1.0, 1.0], [-1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]] {
            let hull_reach = vs
                .iter()
                .map(|v| v[0] * c[0] + v[1] * c[1])
                .fold(f64::MIN, f64::max);
            assert!(hull_reach >= 2.0, "{hull_reach}");
        }
    }

    #[test]
    fn far_from_the_origin_the_area_stays_tight() {
        // The unit square around (1e12, −3e12): offsets near 1e12.
        let o = [1e12, -3e12];
        let samples: Vec<([f64; 2], f64)> = (0..16)
            .map(|k| {
                let d = dir(2.0 * std::f64::consts::PI * k as f64 / 16.0);
                let h = d[0] * o[0] + d[1] * o[1] + d[0].abs() + d[1].abs();
                (d, h + 1e-3)
            })
            .collect();
        let a = outer_area(relative_lines(&samples, [1e12 + 0.25, -3e12]));
        assert!((4.0..4.1).contains(&a), "{a}");
    }

    #[test]
    fn inner_fan_of_a_square() {
        let anchor = Member {
            p: [0.0, 0.0],
            rho: [0.0, 0.0],
        };
        let ys: Vec<Member> = [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]]
            .iter()
            .map(|&p| Member {
                p,
                rho: [1e-12, 1e-12],
            })
            .collect();
        let a = inner_area(anchor, &ys);
        assert!(a <= 4.0 && a > 4.0 - 1e-10, "{a}");
        // Twice around: no certificate.
        let twice: Vec<Member> = ys.iter().chain(&ys).copied().collect();
        assert_eq!(inner_area(anchor, &twice), 0.0);
    }
}
