//! Certificates at every finite magnitude: boxes, zonotopes, ℓ2 balls,
//! constrained zonotopes and intersections, scaled by powers of two over
//! `2⁻¹⁰⁶⁰ … 2¹⁰¹⁰` (subnormal to near overflow, coordinates of mixed
//! magnitude within one set, constraint rows of mixed magnitude) and moved far
//! from the origin, are checked against **exact** oracles: every comparison
//! the oracle makes is an exact sign of a sum of floats (a Shewchuk
//! expansion), so a certificate that is wrong by one unit in the last place
//! is caught.
//!
//! Checked: no point proved inside is outside and no point proved outside is
//! inside; no non-empty set proved empty and no empty set proved non-empty;
//! certified supports above every member and above exact closed forms;
//! interval hulls with `lo ≤ hi` that contain every member; area bounds that
//! bracket exact areas. Liveness checks make sure the answers are not
//! vacuous where the magnitudes allow a decision.
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    clippy::type_complexity,
    clippy::unwrap_used,
    unreachable_pub
)]

use std::cmp::Ordering;

use ccg_core::faer::Mat;
use ccg_core::{Block, Ccg, CcgError, Containment, Emptiness};
use proptest::prelude::*;

/// Cases per property: 24, or `CCG_PROPTEST_CASES` for a longer soak run.
fn cases() -> u32 {
    std::env::var("CCG_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24)
}

// ----------------------------------------------------------------------
// Exact arithmetic on floats (the oracle)
// ----------------------------------------------------------------------

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// An exact sum of floats: a non-overlapping expansion, smallest part first
/// (grow-expansion with zero elimination). Overflow is remembered.
#[derive(Debug, Clone, Default)]
struct Exact {
    parts: Vec<f64>,
    overflow: bool,
}

impl Exact {
    fn of(values: &[f64]) -> Exact {
        let mut e = Exact::default();
        for &v in values {
            e.add(v);
        }
        e
    }

    fn add(&mut self, b: f64) {
        if !b.is_finite() {
            self.overflow = true;
            return;
        }
        let mut q = b;
        let mut out = Vec::with_capacity(self.parts.len() + 1);
        for &e in &self.parts {
            let (s, err) = two_sum(q, e);
            if !s.is_finite() {
                self.overflow = true;
                return;
            }
            if err != 0.0 {
                out.push(err);
            }
            q = s;
        }
        if q != 0.0 {
            out.push(q);
        }
        self.parts = out;
    }

    /// Adds `a·b` exactly; `false` (and nothing added) if the product cannot
    /// be split exactly (under- or overflow).
    fn add_product(&mut self, a: f64, b: f64) -> bool {
        if a == 0.0 || b == 0.0 {
            return true;
        }
        let p = a * b;
        if !p.is_finite() {
            self.overflow = true;
            return false;
        }
        // Multiplication by ±1 is exact; TwoProduct (fma) is exact unless
        // the product is below 2⁻⁹⁶⁹.
        if a.abs() == 1.0 || b.abs() == 1.0 {
            self.add(p);
            return true;
        }
        if p.abs() < 2f64.powi(-969) {
            return false;
        }
        let e = a.mul_add(b, -p);
        self.add(p);
        self.add(e);
        true
    }

    fn add_exact(&mut self, other: &Exact) {
        self.overflow |= other.overflow;
        for &p in &other.parts {
            self.add(p);
        }
    }

    fn neg(&self) -> Exact {
        Exact {
            parts: self.parts.iter().map(|v| -v).collect(),
            overflow: self.overflow,
        }
    }

    fn abs(&self) -> Exact {
        if self.sign() == Some(Ordering::Less) {
            self.neg()
        } else {
            self.clone()
        }
    }

    /// The exact sign (`None` after an overflow).
    fn sign(&self) -> Option<Ordering> {
        if self.overflow {
            return None;
        }
        Some(match self.parts.last() {
            None => Ordering::Equal,
            Some(v) if *v > 0.0 => Ordering::Greater,
            Some(_) => Ordering::Less,
        })
    }
}

/// Exact sign of `a − b`.
fn cmp_exact(a: &Exact, b: &Exact) -> Option<Ordering> {
    let mut d = a.clone();
    d.add_exact(&b.neg());
    d.sign()
}

fn ge(a: &Exact, b: &Exact) -> bool {
    matches!(cmp_exact(a, b), Some(Ordering::Greater | Ordering::Equal))
}

// ----------------------------------------------------------------------
// Exact oracles on stored sets
// ----------------------------------------------------------------------

/// Exact `dᵀc + Σ_j |(Gᵀd)_j|` of an unconstrained ℓ∞ zonotope for `d`
/// with entries in `{−1, 0, 1}` (all products exact).
fn zonotope_support(set: &Ccg, d: &[f64]) -> Exact {
    assert!(d.iter().all(|v| [-1.0, 0.0, 1.0].contains(v)));
    let mut h = Exact::default();
    for (di, ci) in d.iter().zip(set.c()) {
        assert!(h.add_product(*di, *ci));
    }
    for j in 0..set.n_generators() {
        let mut col = Exact::default();
        for (i, di) in d.iter().enumerate() {
            assert!(col.add_product(*di, set.g()[(i, j)]));
        }
        h.add_exact(&col.abs());
    }
    h
}

/// Exact member `c + Gξ` of a set (`None` if a product is not exact).
fn member(set: &Ccg, xi: &[f64]) -> Option<Vec<Exact>> {
    (0..set.dim())
        .map(|i| {
            let mut e = Exact::of(&[set.c()[i]]);
            for (j, x) in xi.iter().enumerate() {
                if !e.add_product(set.g()[(i, j)], *x) {
                    return None;
                }
            }
            Some(e)
        })
        .collect()
}

/// The member as a float point if it is exactly representable.
fn as_point(m: &[Exact]) -> Option<Vec<f64>> {
    m.iter()
        .map(|e| {
            let v: f64 = e.parts.iter().sum();
            (!e.overflow && cmp_exact(e, &Exact::of(&[v])) == Some(Ordering::Equal)).then_some(v)
        })
        .collect()
}

/// `dᵀx` exactly for `d ∈ {−1, 0, 1}ⁿ` and an exact point.
fn dot_exact(d: &[f64], x: &[Exact]) -> Exact {
    let mut s = Exact::default();
    for (di, xi) in d.iter().zip(x) {
        if *di > 0.0 {
            s.add_exact(xi);
        } else if *di < 0.0 {
            s.add_exact(&xi.neg());
        }
    }
    s
}

/// An axis-aligned box `{x : |x_i − m_i| ≤ r_i}` with exact centre and radius.
#[derive(Debug, Clone)]
struct ExactBox {
    mid: Vec<Exact>,
    rad: Vec<Exact>,
}

impl ExactBox {
    /// The stored box of an interval-like set (each column one non-zero).
    fn of(set: &Ccg) -> ExactBox {
        let n = set.dim();
        let mut rad = vec![Exact::default(); n];
        for j in 0..set.n_generators() {
            for i in 0..n {
                let v = set.g()[(i, j)];
                if v != 0.0 {
                    rad[i].add(v.abs());
                }
            }
        }
        ExactBox {
            mid: set.c().iter().map(|&v| Exact::of(&[v])).collect(),
            rad,
        }
    }

    fn lo(&self, i: usize) -> Exact {
        let mut e = self.mid[i].clone();
        e.add_exact(&self.rad[i].neg());
        e
    }

    fn hi(&self, i: usize) -> Exact {
        let mut e = self.mid[i].clone();
        e.add_exact(&self.rad[i]);
        e
    }

    /// Exact membership (`None` on overflow).
    fn contains(&self, p: &[f64]) -> Option<bool> {
        let mut inside = true;
        for (i, &x) in p.iter().enumerate() {
            let x = Exact::of(&[x]);
            let a = cmp_exact(&x, &self.lo(i))?;
            let b = cmp_exact(&self.hi(i), &x)?;
            inside &= a != Ordering::Less && b != Ordering::Less;
        }
        Some(inside)
    }
}

/// `box1 ∩ box2` as stored by `intersect`: the second box enters through
/// the coupling offsets `b = fl(c₂ − c₁)`, so its exact centre is `c₁ + b`.
fn intersection_boxes(z: &Ccg, first: &Ccg, second: &Ccg) -> (ExactBox, ExactBox) {
    let a = ExactBox::of(first);
    let mut b = ExactBox::of(second);
    let n = z.dim();
    let nb = z.n_constraints();
    for i in 0..n {
        let mut m = Exact::of(&[z.c()[i]]);
        m.add(z.b()[nb - n + i]);
        b.mid[i] = m;
    }
    (a, b)
}

fn exact_max(a: &Exact, b: &Exact) -> Exact {
    if ge(a, b) { a.clone() } else { b.clone() }
}

fn exact_min(a: &Exact, b: &Exact) -> Exact {
    if ge(a, b) { b.clone() } else { a.clone() }
}

// ----------------------------------------------------------------------
// Sets at a magnitude
// ----------------------------------------------------------------------

fn pow2(k: i32) -> f64 {
    if k >= -1022 {
        2f64.powi(k)
    } else {
        2f64.powi(-1022) * 2f64.powi(k + 1022)
    }
}

/// `diag(2^{k_i})`.
fn diag_pow2(ks: &[i32]) -> Mat<f64> {
    Mat::from_fn(
        ks.len(),
        ks.len(),
        |i, j| if i == j { pow2(ks[i]) } else { 0.0 },
    )
}

/// Where a set is put: per-coordinate exponents and a translation.
#[derive(Debug, Clone)]
struct Placement {
    exps: Vec<i32>,
    shift: Vec<f64>,
}

impl Placement {
    fn apply(&self, set: &Ccg) -> Option<Ccg> {
        let out = set
            .linear_map(diag_pow2(&self.exps).as_ref())
            .ok()?
            .translate(&self.shift)
            .ok()?;
        let finite = out.c().iter().all(|v| v.is_finite())
            && (0..out.dim()).all(|i| (0..out.n_generators()).all(|j| out.g()[(i, j)].is_finite()));
        finite.then_some(out)
    }
}

/// A placement: base exponent `k` in `[−1060, 1010]`, per-coordinate spread
/// up to `±spread`, translation `0` or `±2^{k + t}` per coordinate.
fn arb_placement(dim: usize, spread: i32) -> impl Strategy<Value = Placement> {
    (
        -1060i32..=1010,
        proptest::collection::vec(-spread..=spread, dim),
        proptest::collection::vec((0u8..3, 0i32..=110, any::<bool>(), 1u32..1000), dim),
    )
        .prop_map(|(k, spreads, shifts)| {
            let exps: Vec<i32> = spreads.iter().map(|s| (k + s).clamp(-1062, 1012)).collect();
            let shift = exps
                .iter()
                .zip(&shifts)
                .map(|(&e, &(kind, t, neg, m))| {
                    let s = if neg { -1.0 } else { 1.0 };
                    match kind {
                        0 => 0.0,
                        _ => s * (1.0 + m as f64 / 1000.0) * pow2((e + t).min(1020)),
                    }
                })
                .collect();
            Placement { exps, shift }
        })
}

/// Points to probe a box with: the corners, the centre, and points one and
/// a few units in the last place beyond and inside each face.
fn box_probes(set: &Ccg) -> Vec<Vec<f64>> {
    let n = set.dim();
    let c = set.c().to_vec();
    let mut out = vec![c.clone()];
    for i in 0..n {
        let r: f64 = (0..set.n_generators()).map(|j| set.g()[(i, j)].abs()).sum();
        for sign in [1.0, -1.0] {
            let face = c[i] + sign * r;
            let mut p = c.clone();
            for step in 0..3 {
                let mut q = face;
                for _ in 0..step {
                    q = if sign > 0.0 {
                        q.next_up()
                    } else {
                        q.next_down()
                    };
                }
                p[i] = q;
                out.push(p.clone());
                let mut q = face;
                for _ in 0..step {
                    q = if sign > 0.0 {
                        q.next_down()
                    } else {
                        q.next_up()
                    };
                }
                p[i] = q;
                out.push(p.clone());
            }
        }
    }
    out.retain(|p| p.iter().all(|v| v.is_finite()));
    out
}

/// Directions with entries in `{−1, 0, 1}`: the axes and all-ones patterns.
fn sign_directions(n: usize) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    for i in 0..n {
        for s in [1.0, -1.0] {
            let mut d = vec![0.0; n];
            d[i] = s;
            out.push(d);
        }
    }
    for mask in 0..(1u32 << n) {
        out.push(
            (0..n)
                .map(|i| if mask >> i & 1 == 1 { 1.0 } else { -1.0 })
                .collect(),
        );
    }
    out
}

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

/// Containment verdict checked against exact truth (`None`: unknown).
fn check_containment(
    set: &Ccg,
    p: &[f64],
    truth: Option<bool>,
) -> Result<Containment, TestCaseError> {
    let v = match set.contains_point(p) {
        Ok(v) => v,
        Err(CcgError::SolveFailed { .. }) => {
            return Ok(Containment::Undecided { margin: f64::NAN });
        }
        Err(e) => return Err(fail(format!("contains_point error {e}"))),
    };
    match (truth, v) {
        (Some(false), Containment::Inside { .. }) => Err(fail(format!(
            "outside point {p:?} certified inside {set:?}"
        ))),
        (Some(true), Containment::Outside) => Err(fail(format!(
            "inside point {p:?} certified outside {set:?}"
        ))),
        _ => Ok(v),
    }
}

/// Support checks: above every exact member, above an exact value when known.
fn check_support(
    set: &Ccg,
    d: &[f64],
    members: &[Vec<Exact>],
    exact: Option<&Exact>,
) -> Result<Option<f64>, TestCaseError> {
    let upper = match set.support(d) {
        Ok(s) => s.upper,
        Err(CcgError::EmptySet { .. }) => {
            if members.is_empty() {
                return Ok(None);
            }
            return Err(fail(format!("non-empty set proved empty by support {d:?}")));
        }
        Err(e) => return Err(fail(format!("support error {e}"))),
    };
    if upper.is_nan() {
        return Err(fail(format!("support {d:?} is NaN")));
    }
    if upper == f64::INFINITY {
        return Ok(Some(upper));
    }
    let u = Exact::of(&[upper]);
    for m in members {
        let v = dot_exact(d, m);
        if cmp_exact(&u, &v) == Some(Ordering::Less) {
            return Err(fail(format!("support {upper:e} below a member in {d:?}")));
        }
    }
    if let Some(h) = exact
        && cmp_exact(&u, h) == Some(Ordering::Less)
    {
        return Err(fail(format!(
            "support {upper:e} below the exact {:e} in {d:?}",
            h.parts.iter().sum::<f64>()
        )));
    }
    Ok(Some(upper))
}

/// Hull checks: `lo ≤ hi` and every exact member inside.
fn check_hull(
    set: &Ccg,
    members: &[Vec<Exact>],
) -> Result<Option<(Vec<f64>, Vec<f64>)>, TestCaseError> {
    let hull = match set.interval_hull() {
        Ok(h) => h,
        Err(CcgError::EmptySet { .. }) if members.is_empty() => return Ok(None),
        Err(e) => return Err(fail(format!("interval_hull error {e}"))),
    };
    for i in 0..set.dim() {
        if !(hull.lo[i] <= hull.hi[i]) {
            return Err(fail(format!(
                "hull lo {:e} > hi {:e}",
                hull.lo[i], hull.hi[i]
            )));
        }
        for m in members {
            let x = &m[i];
            if hull.lo[i] > f64::NEG_INFINITY
                && cmp_exact(x, &Exact::of(&[hull.lo[i]])) == Some(Ordering::Less)
            {
                return Err(fail(format!("member below hull lo {:e}", hull.lo[i])));
            }
            if hull.hi[i] < f64::INFINITY
                && cmp_exact(&Exact::of(&[hull.hi[i]]), x) == Some(Ordering::Less)
            {
                return Err(fail(format!("member above hull hi {:e}", hull.hi[i])));
            }
        }
    }
    Ok(Some((hull.lo, hull.hi)))
}

fn check_emptiness(set: &Ccg, nonempty: bool) -> Result<Emptiness, TestCaseError> {
    let v = match set.emptiness() {
        Ok(v) => v,
        Err(CcgError::SolveFailed { .. }) => return Ok(Emptiness::Undecided { margin: f64::NAN }),
        Err(e) => return Err(fail(format!("emptiness error {e}"))),
    };
    match (nonempty, v) {
        (true, Emptiness::Empty) => Err(fail(format!("non-empty set proved empty {set:?}"))),
        (false, Emptiness::NonEmpty { .. }) => {
            Err(fail(format!("empty set proved non-empty {set:?}")))
        }
        _ => Ok(v),
    }
}

// ----------------------------------------------------------------------
// Base sets (small integers and dyadic fractions: scaling by powers of two
// is exact)
// ----------------------------------------------------------------------

/// A box with integer corners, widths `≥ 1`.
fn arb_box(dim: usize) -> impl Strategy<Value = Ccg> {
    proptest::collection::vec((-8i32..8, 1i32..8), dim).prop_map(|v| {
        let lo: Vec<f64> = v.iter().map(|(a, _)| *a as f64).collect();
        let hi: Vec<f64> = v.iter().map(|(a, w)| (*a + *w) as f64).collect();
        Ccg::interval(&lo, &hi).unwrap()
    })
}

/// A zonotope with integer generators (every column non-zero) and centre.
fn arb_zonotope(dim: usize) -> impl Strategy<Value = Ccg> {
    (
        proptest::collection::vec(-4i32..=4, dim * (dim + 2)),
        proptest::collection::vec(-8i32..=8, dim),
    )
        .prop_map(move |(g, c)| {
            let ng = dim + 2;
            let mut g = Mat::from_fn(dim, ng, |i, j| g[i * ng + j] as f64);
            for j in 0..ng {
                if (0..dim).all(|i| g[(i, j)] == 0.0) {
                    g[(j % dim, j)] = 1.0;
                }
            }
            let c: Vec<f64> = c.iter().map(|v| *v as f64).collect();
            Ccg::zonotope(g.as_ref(), &c).unwrap()
        })
}

/// A constrained zonotope with a witness `ξ_w` (entries in `±½`, multiples
/// of `1/16`, so `b = Aξ_w` is exact), or its empty twin (first offset
/// beyond `Σ_j |A_1j|`).
#[derive(Debug, Clone)]
struct Witnessed {
    set: Ccg,
    witness: Option<Vec<f64>>,
}

fn arb_constrained(dim: usize) -> impl Strategy<Value = Witnessed> {
    (1usize..=3, any::<bool>()).prop_flat_map(move |(nc, empty)| {
        let ng = dim + nc + 1;
        (
            proptest::collection::vec(-4i32..=4, dim * ng),
            proptest::collection::vec(-8i32..=8, dim),
            proptest::collection::vec(-3i32..=3, nc * ng),
            proptest::collection::vec(-8i32..=8, ng),
            proptest::collection::vec(-1000i32..=1000, nc),
        )
            .prop_map(move |(g, c, a, xi, row_exp)| {
                let g = Mat::from_fn(dim, ng, |i, j| g[i * ng + j] as f64);
                let c: Vec<f64> = c.iter().map(|v| *v as f64).collect();
                let mut a = Mat::from_fn(nc, ng, |i, j| a[i * ng + j] as f64);
                for i in 0..nc {
                    if (0..ng).all(|j| a[(i, j)] == 0.0) {
                        a[(i, i)] = 1.0;
                    }
                }
                let xi: Vec<f64> = xi.iter().map(|v| *v as f64 / 16.0).collect();
                let mut b: Vec<f64> = (0..nc)
                    .map(|i| (0..ng).map(|j| a[(i, j)] * xi[j]).sum())
                    .collect();
                if empty {
                    b[0] = (0..ng).map(|j| a[(0, j)].abs()).sum::<f64>() + 1.0;
                }
                // Rows scaled by powers of two: the same set, exactly.
                for i in 0..nc {
                    let s = pow2(row_exp[i]);
                    b[i] *= s;
                    for j in 0..ng {
                        a[(i, j)] *= s;
                    }
                }
                let set = Ccg::constrained_zonotope(g.as_ref(), &c, a.as_ref(), &b).unwrap();
                Witnessed {
                    set,
                    witness: (!empty).then_some(xi),
                }
            })
    })
}

// ----------------------------------------------------------------------
// Properties
// ----------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    /// Boxes: exact containment of probes one ulp around every face, exact
    /// supports, exact hulls; decided wherever the point is representable
    /// relative to the box.
    #[test]
    fn prop_boxes_at_every_magnitude(
        (base, place) in (1usize..=3).prop_flat_map(|n| (arb_box(n), arb_placement(n, 40)))
    ) {
        let Some(set) = place.apply(&base) else { return Ok(()); };
        let truth = ExactBox::of(&set);
        let mut members = Vec::new();
        for p in box_probes(&set) {
            let inside = truth.contains(&p);
            let v = check_containment(&set, &p, inside)?;
            if inside == Some(true) {
                members.push(p.iter().map(|&x| Exact::of(&[x])).collect::<Vec<_>>());
            }
            // Liveness: the centre of a box is decided inside.
            if p == set.c() && set.n_generators() == set.dim() {
                prop_assert!(matches!(v, Containment::Inside { .. }), "centre {v:?} of {set:?}");
            }
        }
        for d in sign_directions(set.dim()) {
            let h = zonotope_support(&set, &d);
            check_support(&set, &d, &members, Some(&h))?;
        }
        if let Some((lo, hi)) = check_hull(&set, &members)? {
            for i in 0..set.dim() {
                if lo[i].is_finite() {
                    prop_assert!(ge(&truth.lo(i), &Exact::of(&[lo[i]])), "hull lo above box");
                }
                if hi[i].is_finite() {
                    prop_assert!(ge(&Exact::of(&[hi[i]]), &truth.hi(i)), "hull hi below box");
                }
            }
        }
    }

    /// Zonotopes: exact supports in sign directions, members `c + Gξ` at the
    /// vertices of `ξ`, points just beyond an exact support line.
    #[test]
    fn prop_zonotopes_at_every_magnitude(
        (base, place, xi) in (1usize..=3).prop_flat_map(|n| (
            arb_zonotope(n),
            arb_placement(n, 30),
            proptest::collection::vec(prop_oneof![Just(-1.0), Just(-0.5), Just(0.0), Just(0.5), Just(1.0)], n + 2),
        ))
    ) {
        let Some(set) = place.apply(&base) else { return Ok(()); };
        let m = member(&set, &xi);
        let members: Vec<Vec<Exact>> = m.iter().cloned().collect();
        if let Some(p) = m.as_deref().and_then(as_point) {
            check_containment(&set, &p, Some(true))?;
        }
        for d in sign_directions(set.dim()) {
            let h = zonotope_support(&set, &d);
            check_support(&set, &d, &members, Some(&h))?;
            // A point one ulp beyond the support line along an axis.
            if let Some(i) = d.iter().position(|v| *v != 0.0)
                && d.iter().filter(|v| **v != 0.0).count() == 1
            {
                let hv: f64 = h.parts.iter().sum();
                let mut p = set.c().to_vec();
                let mut q = d[i] * hv;
                for _ in 0..4 {
                    let mut dp = Exact::of(&[d[i] * q]);
                        for (k, ck) in set.c().iter().enumerate() {
                        if k != i {
                            assert!(dp.add_product(d[k], *ck));
                        }
                    }
                    if cmp_exact(&dp, &h) == Some(Ordering::Greater) {
                        break;
                    }
                    q = if d[i] > 0.0 { q.next_up() } else { q.next_down() };
                }
                p[i] = q;
                let mut dp = Exact::default();
                for (dk, pk) in d.iter().zip(&p) {
                    assert!(dp.add_product(*dk, *pk));
                }
                if p.iter().all(|v| v.is_finite()) && cmp_exact(&dp, &h) == Some(Ordering::Greater) {
                    check_containment(&set, &p, Some(false))?;
                }
            }
        }
        check_hull(&set, &members)?;
    }

    /// ℓ2 balls: points on the axes through the centre, one ulp inside and
    /// outside the sphere, and exact axis supports `c_i ± r`.
    #[test]
    fn prop_balls_at_every_magnitude(
        (n, r, place) in (1usize..=3).prop_flat_map(|n| (Just(n), 1i32..16, arb_placement(n, 0)))
    ) {
        let base = Ccg::ball_l2(&vec![0.0; n], r as f64).unwrap();
        let Some(set) = place.apply(&base) else { return Ok(()); };
        let rad = set.g()[(0, 0)].abs();
        let mut members = vec![set.c().iter().map(|&v| Exact::of(&[v])).collect::<Vec<_>>()];
        for i in 0..n {
            for sign in [1.0, -1.0] {
                let mut p = set.c().to_vec();
                let face = set.c()[i] + sign * rad;
                for q in [face, face.next_up(), face.next_down(), face.next_up().next_up(), face.next_down().next_down()] {
                    p[i] = q;
                    if !q.is_finite() {
                        continue;
                    }
                    let mut off = Exact::of(&[q]);
                    off.add(-set.c()[i]);
                    let inside = ge(&Exact::of(&[rad]), &off.abs());
                    check_containment(&set, &p, Some(inside))?;
                    if inside {
                        members.push(p.iter().map(|&x| Exact::of(&[x])).collect());
                    }
                }
                let mut d = vec![0.0; n];
                d[i] = sign;
                let mut h = Exact::of(&[sign * set.c()[i]]);
                h.add(rad);
                check_support(&set, &d, &members, Some(&h))?;
            }
        }
        check_hull(&set, &members)?;
        check_emptiness(&set, true)?;
    }

    /// Constrained zonotopes with rows of mixed magnitude: witnesses are
    /// members, empty twins are never non-empty and contain nothing.
    #[test]
    fn prop_constrained_at_every_magnitude(
        (w, place) in (1usize..=3).prop_flat_map(|n| (arb_constrained(n), arb_placement(n, 20)))
    ) {
        let Some(set) = place.apply(&w.set) else { return Ok(()); };
        let members: Vec<Vec<Exact>> = w.witness.as_ref().and_then(|xi| member(&set, xi)).into_iter().collect();
        let verdict = check_emptiness(&set, w.witness.is_some())?;
        if w.witness.is_none() {
            check_containment(&set, set.c(), Some(false))?;
        } else if let Some(p) = members.first().and_then(|m| as_point(m)) {
            check_containment(&set, &p, Some(true))?;
        }
        for d in sign_directions(set.dim()).into_iter().take(6) {
            check_support(&set, &d, &members, None)?;
        }
        let _ = verdict;
        check_hull(&set, &members)?;
    }

    /// Intersections of boxes, overlapping, touching or a few ulps apart:
    /// exact emptiness, containment, supports and hulls of the stored set.
    #[test]
    fn prop_box_intersections_at_every_magnitude(
        (a, gap, place) in (1usize..=3).prop_flat_map(|n| (arb_box(n), -3i32..=3, arb_placement(n, 30)))
    ) {
        let Some(first) = place.apply(&a) else { return Ok(()); };
        // The second box: the first moved along coordinate 0 by its width
        // plus `gap` ulps of its upper face (overlap, touch or gap).
        let n = first.dim();
        let lo: Vec<f64> = (0..n).map(|i| first.c()[i] - first.g()[(i, i.min(first.n_generators() - 1))].abs()).collect();
        let hi: Vec<f64> = (0..n).map(|i| first.c()[i] + first.g()[(i, i.min(first.n_generators() - 1))].abs()).collect();
        let mut lo2 = lo.clone();
        let mut hi2 = hi.clone();
        let mut start = hi[0];
        for _ in 0..gap.abs() {
            start = if gap > 0 { start.next_up() } else { start.next_down() };
        }
        lo2[0] = start;
        hi2[0] = start + (hi[0] - lo[0]);
        if !(lo2.iter().chain(&hi2).all(|v| v.is_finite())) || first.n_generators() != n {
            return Ok(());
        }
        let second = Ccg::interval(&lo2, &hi2).unwrap();
        let z = first.intersect(&second).unwrap();
        let (ba, bb) = intersection_boxes(&z, &first, &second);
        let lo_x: Vec<Exact> = (0..n).map(|i| exact_max(&ba.lo(i), &bb.lo(i))).collect();
        let hi_x: Vec<Exact> = (0..n).map(|i| exact_min(&ba.hi(i), &bb.hi(i))).collect();
        let nonempty = (0..n).all(|i| ge(&hi_x[i], &lo_x[i]));
        check_emptiness(&z, nonempty)?;
        let mut members = Vec::new();
        for p in box_probes(&first).into_iter().chain(box_probes(&second)) {
            let inside = match (ba.contains(&p), bb.contains(&p)) {
                (Some(x), Some(y)) => Some(x && y),
                _ => None,
            };
            check_containment(&z, &p, inside)?;
            if inside == Some(true) {
                members.push(p.iter().map(|&x| Exact::of(&[x])).collect::<Vec<_>>());
            }
        }
        for d in sign_directions(n) {
            let exact = nonempty.then(|| {
                let mut h = Exact::default();
                for i in 0..n {
                    if d[i] > 0.0 {
                        h.add_exact(&hi_x[i]);
                    } else if d[i] < 0.0 {
                        h.add_exact(&lo_x[i].neg());
                    }
                }
                h
            });
            check_support(&z, &d, &members, exact.as_ref())?;
        }
        if nonempty {
            check_hull(&z, &members)?;
        } else if let Ok(h) = z.interval_hull() {
            for i in 0..n {
                prop_assert!(h.lo[i] <= h.hi[i], "hull of an empty set with lo > hi");
            }
        }
    }

    /// Planar boxes and discs: area bounds bracket the exact area. (Areas
    /// scale with the square of the set: exponents in −440…480 keep them
    /// representable; the translation reaches 2⁶⁰ times the size, where the
    /// points of the set are barely resolved.)
    #[test]
    fn prop_area_bounds_at_magnitude(
        (disc, w, h, k, spread, t0, t1, signs) in (
            any::<bool>(), 1i32..8, 1i32..8, -440i32..=480, -20i32..=20,
            0i32..=60, 0i32..=60, any::<(bool, bool)>(),
        )
    ) {
        let exps = vec![k, if disc { k } else { k + spread }];
        let sign = |b: bool| if b { -1.0 } else { 1.0 };
        let place = Placement {
            shift: vec![
                sign(signs.0) * 1.37 * pow2(k + t0),
                sign(signs.1) * 1.11 * pow2(exps[1] + t1),
            ],
            exps,
        };
        let base = if disc {
            Ccg::ball_l2(&[0.0, 0.0], w as f64).unwrap()
        } else {
            Ccg::interval(&[0.0, 0.0], &[w as f64, h as f64]).unwrap()
        };
        let Some(set) = place.apply(&base) else { return Ok(()); };
        let ab = match set.area_bounds(1e-2, 64) {
            Ok(ab) => ab,
            Err(e) => return Err(fail(format!("area_bounds error {e}"))),
        };
        prop_assert!(ab.inner >= 0.0 && ab.inner <= ab.outer, "{ab:?}");
        // Exact area: 4·g₀·g₁ for the box, π r² bracketed for the disc.
        let (g0, g1) = (set.g()[(0, 0)].abs(), set.g()[(1, 1)].abs());
        let (lo_area, hi_area) = if disc {
            let mut lo = Exact::default();
            let mut hi = Exact::default();
            let pi_lo = std::f64::consts::PI;
            let pi_hi = pi_lo.next_up();
            for (acc, pi) in [(&mut lo, pi_lo), (&mut hi, pi_hi)] {
                let p = pi * g0;
                let e = pi.mul_add(g0, -p);
                prop_assert!(acc.add_product(p, g0) && acc.add_product(e, g0));
            }
            (lo, hi)
        } else {
            let mut a = Exact::default();
            prop_assert!(a.add_product(4.0 * g0, g1));
            (a.clone(), a)
        };
        prop_assert!(ge(&Exact::of(&[ab.outer]), &hi_area), "outer {:e} below the area", ab.outer);
        prop_assert!(ge(&lo_area, &Exact::of(&[ab.inner])), "inner {:e} above the area", ab.inner);
        // Liveness where the box is well resolved relative to its position.
        if set.c()[0].abs() < g0 * 2f64.powi(30) && set.c()[1].abs() < g1 * 2f64.powi(30) {
            let area: f64 = hi_area.parts.iter().sum();
            prop_assert!(ab.outer < 1.2 * area && ab.inner > 0.8 * area, "{ab:?} vs {area:e}");
        }
    }
}

// ----------------------------------------------------------------------
// Named regressions and sweeps
// ----------------------------------------------------------------------

fn ulp(x: f64) -> f64 {
    x.next_up() - x
}

/// `interval([−1, −1, −1, c − w], [1, 1, 1, c + w])` with `w = 2·ulp(c)`.
fn thin_far_box(c: f64) -> Ccg {
    let w = 2.0 * ulp(c);
    Ccg::interval(&[-1.0, -1.0, -1.0, c - w], &[1.0, 1.0, 1.0, c + w]).unwrap()
}

/// Regression: a point 10²⁵ away from a box around `c = 1e25` was certified
/// inside with margin 1 (the solver's `t* = 0` was taken on its word).
#[test]
fn regression_far_point_not_inside_box_at_1e25() {
    let set = thin_far_box(1e25);
    let v = set.contains_point(&[0.0; 4]).unwrap();
    assert_eq!(v, Containment::Outside, "{v:?}");
    // The centre is inside, a point one ulp beyond the face is outside.
    assert!(matches!(
        set.contains_point(&[0.0, 0.0, 0.0, 1e25]).unwrap(),
        Containment::Inside { .. }
    ));
    let face = 1e25 + 2.0 * ulp(1e25);
    assert_eq!(
        set.contains_point(&[0.0, 0.0, 0.0, face.next_up()])
            .unwrap(),
        Containment::Outside
    );
}

/// Regression: at `c = 1e30`, the box intersected with the unit box was
/// said non-empty, and its interval hull came back with `lo > hi`.
#[test]
fn regression_far_box_meets_unit_box_at_1e30() {
    for c in [1e25, 1e30] {
        let unit = Ccg::interval(&[-1.0; 4], &[1.0; 4]).unwrap();
        let z = thin_far_box(c).intersect(&unit).unwrap();
        let e = z.emptiness().unwrap();
        assert!(!matches!(e, Emptiness::NonEmpty { .. }), "{c:e}: {e:?}");
        match z.interval_hull() {
            Err(CcgError::EmptySet { .. }) => {}
            Ok(h) => assert!(h.lo.iter().zip(&h.hi).all(|(l, u)| l <= u), "{c:e}: {h:?}"),
            Err(other) => panic!("{c:e}: {other}"),
        }
        // A far box that does meet its neighbour is certified non-empty.
        let w = 2.0 * ulp(c);
        let near = Ccg::interval(&[-1.0, -1.0, -1.0, c - 4.0 * w], &[1.0, 1.0, 1.0, c]).unwrap();
        let y = thin_far_box(c).intersect(&near).unwrap();
        assert!(
            matches!(y.emptiness().unwrap(), Emptiness::NonEmpty { .. }),
            "{c:e}"
        );
        let h = y.interval_hull().unwrap();
        assert!(h.lo[3] <= c - w && h.hi[3] >= c, "{c:e}: {h:?}");
    }
}

/// Regression: a set with an exactly feasible point whose blocks all have
/// norm ≤ 0.48 came out `Undecided` (margin −0.62). Nearly dependent rows
/// (`cond(A)` about 10⁶–10⁷) made the solve stall, and the primal check
/// formed the Gram matrix `AAᵀ` (condition squared, pivots below its 1e-14
/// threshold), so the returned point could not be certified. The check now
/// uses a QR right inverse and projects the point onto `Aξ = b` first.
#[test]
fn regression_clearly_nonempty_with_nearly_dependent_rows() {
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    let mut undecided = Vec::new();
    for seed in 0..40u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let ng = rng.random_range(8..=30usize);
        let nc = rng.random_range(3..ng - 2);
        let mut blocks = Vec::new();
        let mut left = ng;
        while left > 0 {
            let k = rng.random_range(1..=left.min(4));
            blocks.push(match rng.random_range(0..3) {
                0 => Block::Linf(k),
                1 => Block::L2(k),
                _ => Block::L1(k),
            });
            left -= k;
        }
        // ξ with every block norm ≤ 0.48.
        let mut xi = Vec::new();
        for b in &blocks {
            let v: Vec<f64> = (0..b.size()).map(|_| rng.random_range(-1.0..1.0)).collect();
            let norm = match b {
                Block::Linf(_) => v.iter().fold(0.0_f64, |m, x| m.max(x.abs())),
                Block::L2(_) => v.iter().map(|x| x * x).sum::<f64>().sqrt(),
                _ => v.iter().map(|x| x.abs()).sum(),
            };
            xi.extend(v.iter().map(|x| x * 0.48 / norm));
        }
        // Rows 2.. are combinations of rows 0 and 1 plus a 1e-6 perturbation.
        let a0 = Mat::from_fn(nc, ng, |_, _| rng.random_range(-1.0..1.0));
        let eps = 10f64.powi(-rng.random_range(5..=7));
        let a = Mat::from_fn(nc, ng, |i, j| {
            if i < 2 {
                a0[(i, j)]
            } else {
                a0[(0, j)] * i as f64 + a0[(1, j)] + eps * a0[(i, j)]
            }
        });
        let b: Vec<f64> = (0..nc)
            .map(|i| (0..ng).map(|j| a[(i, j)] * xi[j]).sum())
            .collect();
        let g = Mat::from_fn(2, ng, |_, _| rng.random_range(-1.0..1.0));
        let set = Ccg::new(g.as_ref(), &[0.0, 0.0], a.as_ref(), &b, &blocks).unwrap();
        match set.emptiness().unwrap() {
            // The certified margin of the point the (possibly stalled)
            // solve returned.
            Emptiness::NonEmpty { margin } => assert!(margin > 0.0 && margin < 1.0, "{margin}"),
            Emptiness::Empty => panic!("seed {seed}: non-empty set proved empty"),
            other => undecided.push((seed, other)),
        }
    }
    assert!(undecided.is_empty(), "{undecided:?}");
}

/// Sweep: the unit box moved to `±2^e` for every `e` up to 1023 and scaled
/// to every binade from subnormal to near overflow; centre inside, points
/// one ulp beyond each face outside, and the hull ordered.
#[test]
fn sweep_boxes_over_all_binades() {
    for e in (-1074..=1020).step_by(7) {
        let r = pow2(e);
        for shift_exp in [-1, 0, 20, 52, 60, 200] {
            let t = if shift_exp < 0 {
                0.0
            } else {
                pow2((e + shift_exp).min(1022)) * 1.5
            };
            let Ok(set) = Ccg::ball_linf(&[t, -t], r) else {
                continue;
            };
            if !set.c().iter().all(|v| v.is_finite()) {
                continue;
            }
            let truth = ExactBox::of(&set);
            for p in box_probes(&set) {
                let inside = truth.contains(&p);
                let v = set.contains_point(&p).unwrap();
                match (inside, v) {
                    (Some(false), Containment::Inside { .. }) => {
                        panic!("e {e}, shift {shift_exp}: {p:?} inside")
                    }
                    (Some(true), Containment::Outside) => {
                        panic!("e {e}, shift {shift_exp}: {p:?} outside")
                    }
                    _ => {}
                }
                if p == set.c() {
                    assert!(
                        matches!(v, Containment::Inside { .. }),
                        "e {e}: centre {v:?}"
                    );
                }
            }
            let h = set.interval_hull().unwrap();
            for i in 0..2 {
                assert!(h.lo[i] <= h.hi[i]);
                assert!(ge(&truth.lo(i), &Exact::of(&[h.lo[i]])) || h.lo[i] == f64::NEG_INFINITY);
                assert!(ge(&Exact::of(&[h.hi[i]]), &truth.hi(i)) || h.hi[i] == f64::INFINITY);
            }
        }
    }
}

/// Sweep: near `f64::MAX` every answer is either right or undecided, and
/// nothing panics or comes back NaN.
#[test]
fn sweep_near_overflow() {
    let big = f64::MAX / 4.0;
    for (c, r) in [
        (big, big),
        (f64::MAX, 1.0),
        (-f64::MAX / 2.0, f64::MAX / 2.0),
        (1e308, 1e300),
    ] {
        let Ok(set) = Ccg::ball_linf(&[c, 0.0], r) else {
            continue;
        };
        let truth = ExactBox::of(&set);
        for p in box_probes(&set)
            .into_iter()
            .chain([vec![0.0, 0.0], vec![-c, 0.0]])
        {
            let v = set.contains_point(&p).unwrap();
            match (truth.contains(&p), v) {
                (Some(false), Containment::Inside { .. }) => panic!("{c:e}: {p:?} inside"),
                (Some(true), Containment::Outside) => panic!("{c:e}: {p:?} outside"),
                _ => {}
            }
        }
        for d in sign_directions(2) {
            let s = set.support(&d).unwrap();
            assert!(!s.upper.is_nan());
            let h = zonotope_support(&set, &d);
            if s.upper.is_finite() {
                assert!(ge(&Exact::of(&[s.upper]), &h), "{c:e} {d:?}: {}", s.upper);
            }
        }
        let h = set.interval_hull().unwrap();
        assert!(h.lo.iter().zip(&h.hi).all(|(l, u)| l <= u));
        // Constrained sets and intersections there too.
        let other = Ccg::ball_linf(&[c, 0.0], r / 2.0).unwrap();
        let z = set.intersect(&other).unwrap();
        assert!(!z.emptiness().unwrap().is_empty());
        if let Ok(h) = z.interval_hull() {
            assert!(h.lo.iter().zip(&h.hi).all(|(l, u)| l <= u));
        }
    }
}

/// Sweep: a set whose coordinates live in different binades at once (10⁻³⁰⁰
/// and 10³⁰⁰ in one set) and whose constraints mix row magnitudes.
#[test]
fn sweep_mixed_magnitudes_in_one_set() {
    for (e0, e1) in [
        (-1000, 1000),
        (-1070, 0),
        (0, 1010),
        (-500, 500),
        (-1060, 1000),
    ] {
        let s = diag_pow2(&[e0, e1]);
        let base = Ccg::interval(&[-1.0, -2.0], &[3.0, 2.0]).unwrap();
        let z = base.linear_map(s.as_ref()).unwrap();
        let truth = ExactBox::of(&z);
        for p in box_probes(&z) {
            let v = z.contains_point(&p).unwrap();
            match (truth.contains(&p), v) {
                (Some(false), Containment::Inside { .. }) => panic!("{e0},{e1}: {p:?} inside"),
                (Some(true), Containment::Outside) => panic!("{e0},{e1}: {p:?} outside"),
                _ => {}
            }
        }
        assert!(
            matches!(z.contains_point(z.c()).unwrap(), Containment::Inside { .. }),
            "{e0},{e1}"
        );
        // Cut by a half-space with a row that mixes both magnitudes.
        let h = [pow2((-e0).min(1000)), pow2((-e1).min(1000))];
        let cut = z.intersect_halfspace(&h, 0.0).unwrap();
        let e = cut.emptiness().unwrap();
        assert!(!e.is_empty(), "{e0},{e1}: {e:?}");
        let hull = cut.interval_hull().unwrap();
        assert!(hull.lo.iter().zip(&hull.hi).all(|(l, u)| l <= u));
        // The corner (lo₀, lo₁) satisfies hᵀx = −1 − 2 < 0: a member.
        let corner = [z.c()[0] - z.g()[(0, 0)], z.c()[1] - z.g()[(1, 1)]];
        assert!(
            hull.lo[0] <= corner[0] && hull.lo[1] <= corner[1],
            "{e0},{e1}: {hull:?}"
        );
    }
}

/// Sweep: subnormal sets (generators of a few units of `2⁻¹⁰⁷⁴`) keep every
/// certificate sound; areas below the smallest float are bounded by a
/// positive outer and a zero inner bound.
#[test]
fn sweep_subnormal_sets() {
    let tiny = f64::from_bits(1);
    for k in [1.0, 3.0, 1000.0, 2f64.powi(40)] {
        let set = Ccg::ball_linf(&[5.0 * tiny, -7.0 * tiny], k * tiny).unwrap();
        let truth = ExactBox::of(&set);
        for p in box_probes(&set) {
            let v = set.contains_point(&p).unwrap();
            match (truth.contains(&p), v) {
                (Some(false), Containment::Inside { .. }) => panic!("{k}: {p:?} inside"),
                (Some(true), Containment::Outside) => panic!("{k}: {p:?} outside"),
                _ => {}
            }
        }
        let ab = set.area_bounds(1e-2, 32).unwrap();
        assert!(ab.outer > 0.0, "{k}: {ab:?}");
        assert!(ab.inner <= ab.outer);
        if k < 2f64.powi(20) {
            // The true area (2k·2⁻¹⁰⁷⁴)² is below every positive float.
            assert_eq!(ab.inner, 0.0, "{k}: {ab:?}");
        }
        let disc = Ccg::ball_l2(&[0.0, 0.0], k * tiny).unwrap();
        for d in sign_directions(2) {
            let s = disc.support(&d).unwrap();
            let nz = d.iter().filter(|v| **v != 0.0).count() as f64;
            // h = r·‖d‖₂ ≥ r for every non-zero sign direction.
            assert!(
                s.upper >= k * tiny * nz.sqrt().floor(),
                "{d:?}: {}",
                s.upper
            );
        }
    }
}
