//! The compact message: its documented layout and size, the exact proof
//! that the decoded polygon contains the sent one, the fallback to a wider
//! precision, and a fuzzed decoder that never panics.
#![allow(clippy::unwrap_used, unreachable_pub)]

#[path = "planar_fixtures/mod.rs"]
mod fixtures;

use std::cmp::Ordering;

use ccg_reduce::MessageError;
use ccg_reduce::message::{
    COMPACT_FIXED_BYTES, MAGIC, Precision, VERSION, decode, encode, encoded_len, message_bytes,
    sides_per_message,
};
use ccg_reduce::planar::{Polygon, enclosing_polygon};
use proptest::prelude::*;

/// Exact arithmetic on sums of products of f64, by Shewchuk's expansions:
/// a value is a list of f64 whose exact sum it is. Exact as long as no
/// product underflows or overflows, which the magnitudes used here rule out.
#[derive(Clone, Debug)]
struct Exact(Vec<f64>);

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

impl Exact {
    fn of(v: f64) -> Exact {
        Exact(vec![v])
    }
    fn add(&self, o: &Exact) -> Exact {
        Exact(self.0.iter().chain(&o.0).copied().collect())
    }
    fn neg(&self) -> Exact {
        Exact(self.0.iter().map(|v| -v).collect())
    }
    fn sub(&self, o: &Exact) -> Exact {
        self.add(&o.neg())
    }
    /// Every pairwise product, each split exactly into product and error
    /// (`fma`), then compressed.
    fn mul(&self, o: &Exact) -> Exact {
        let mut out = Vec::with_capacity(2 * self.0.len() * o.0.len());
        for &a in &self.0 {
            for &b in &o.0 {
                let p = a * b;
                out.push(p);
                out.push(a.mul_add(b, -p));
            }
        }
        Exact(out).compressed()
    }
    /// The same value as a non-overlapping expansion without zeros
    /// (Shewchuk's GROW-EXPANSION, term by term).
    fn compressed(&self) -> Exact {
        let mut e: Vec<f64> = Vec::new();
        for &t in &self.0 {
            let mut q = t;
            let mut h = Vec::with_capacity(e.len() + 1);
            for &x in &e {
                let (s, err) = two_sum(q, x);
                if err != 0.0 {
                    h.push(err);
                }
                q = s;
            }
            if q != 0.0 {
                h.push(q);
            }
            e = h;
        }
        Exact(e)
    }
    /// The exact sign: that of the largest component of the expansion.
    fn sign(&self) -> Ordering {
        match self.compressed().0.last() {
            None => Ordering::Equal,
            Some(v) => v.partial_cmp(&0.0).unwrap(),
        }
    }
}

/// `sign(det)·(det·(dᵀ(x_ij − c') − o))` for the vertex `x_ij` where the
/// lines of sides `i` and `j` of `p` meet and the half-plane
/// `dᵀ(x − c') ≤ o`: `≤ 0` exactly when `x_ij` satisfies it. With
/// `y = x_ij − c`, `det·dᵀy = o_i·(d × n_j) + o_j·(n_i × d)`, so no
/// division is needed. `None` for parallel sides.
fn side_of(p: &Polygon, i: usize, j: usize, d: [f64; 2], c2: [f64; 2], o: f64) -> Option<Ordering> {
    let e = Exact::of;
    let (ni, nj) = (p.normals()[i], p.normals()[j]);
    let (oi, oj) = (p.offsets()[i], p.offsets()[j]);
    let cross = |a: [f64; 2], b: [f64; 2]| e(a[0]).mul(&e(b[1])).sub(&e(a[1]).mul(&e(b[0])));
    let det = cross(ni, nj);
    let s = det.sign();
    if s == Ordering::Equal {
        return None;
    }
    let c = p.center();
    let shift = e(d[0])
        .mul(&e(c[0]).sub(&e(c2[0])))
        .add(&e(d[1]).mul(&e(c[1]).sub(&e(c2[1]))));
    let value = e(oi)
        .mul(&cross(d, nj))
        .add(&e(oj).mul(&cross(ni, d)))
        .add(&det.mul(&shift.sub(&e(o))));
    Some(if s == Ordering::Less {
        value.neg().sign()
    } else {
        value.sign()
    })
}

/// Exactly: every vertex of `sent` satisfies every half-plane of `got`.
/// The vertices are found among the intersections of any two sides' lines
/// as those that satisfy every half-plane of `sent` (also exactly); a
/// bounded polygon is the hull of its vertices, so this proves
/// `sent ⊆ got`. Returns the number of vertices checked.
fn assert_contains_exactly(got: &Polygon, sent: &Polygon) -> usize {
    let m = sent.sides();
    let mut vertices = 0;
    for i in 0..m {
        for j in i + 1..m {
            let inside = (0..m).all(|k| {
                side_of(
                    sent,
                    i,
                    j,
                    sent.normals()[k],
                    sent.center(),
                    sent.offsets()[k],
                )
                .is_some_and(|s| s != Ordering::Greater)
            });
            if !inside {
                continue;
            }
            vertices += 1;
            for (l, (d, &o)) in got.normals().iter().zip(got.offsets()).enumerate() {
                let s = side_of(sent, i, j, *d, got.center(), o).unwrap();
                assert_ne!(
                    s,
                    Ordering::Greater,
                    "the vertex of sides {i}, {j} is outside decoded side {l}"
                );
            }
        }
    }
    assert!(vertices >= 3, "found only {vertices} vertices");
    vertices
}

fn regular(center: [f64; 2], sides: usize, radius: f64, phase: f64) -> Polygon {
    let normals = (0..sides)
        .map(|k| {
            let a = phase + k as f64 * std::f64::consts::TAU / sides as f64;
            [a.cos(), a.sin()]
        })
        .collect();
    Polygon::new(center, normals, vec![radius; sides]).unwrap()
}

#[test]
fn exact_arithmetic_sees_below_rounding() {
    // 1 + 2⁻⁶⁰ − 1 is lost in f64, not here.
    let tiny = 2f64.powi(-60);
    let v = Exact::of(1.0).add(&Exact::of(tiny)).sub(&Exact::of(1.0));
    assert_eq!(v.sign(), Ordering::Greater);
    let third = 1.0 / 3.0;
    // 3·fl(1/3) < 1 exactly.
    assert_eq!(
        Exact::of(3.0)
            .mul(&Exact::of(third))
            .sub(&Exact::of(1.0))
            .sign(),
        Ordering::Less
    );
}

#[test]
fn the_exact_check_catches_a_one_ulp_violation() {
    let sq = |o: [f64; 4]| {
        Polygon::new(
            [0.25, -0.5],
            vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
            o.to_vec(),
        )
        .unwrap()
    };
    let sent = sq([1.0; 4]);
    assert_eq!(assert_contains_exactly(&sent, &sent), 4);
    let shrunk = sq([1.0, 1.0, 1.0f64.next_down(), 1.0]);
    let caught = std::panic::catch_unwind(|| assert_contains_exactly(&shrunk, &sent));
    assert!(caught.is_err(), "a vertex one ulp outside went unnoticed");
}

#[test]
fn layout_and_size_match_the_documentation() {
    let p = regular([10.5, -3.25], 6, 2.0, 0.3);
    let bytes = encode(&p, Precision::Compact);
    assert_eq!(bytes.len(), 37);
    assert_eq!(bytes.len(), message_bytes(4, Precision::Compact));
    assert_eq!(bytes.len(), COMPACT_FIXED_BYTES + 4 * 6);
    assert_eq!(&bytes[..4], &[MAGIC, VERSION, 2, 6]);
    assert_eq!(f32::from_le_bytes(bytes[5..9].try_into().unwrap()), 10.5);
    assert_eq!(f32::from_le_bytes(bytes[9..13].try_into().unwrap()), -3.25);
    // Every normal is an integer pair with max(|a|, |b|) = 127.
    for k in 0..6 {
        let (a, b) = (bytes[13 + 2 * k] as i8, bytes[14 + 2 * k] as i8);
        assert_eq!(a.unsigned_abs().max(b.unsigned_abs()), 127, "side {k}");
    }
    // The decoded numbers are the documented ones.
    let got = decode(&bytes).unwrap();
    let e = i32::from(bytes[4] as i8);
    let mut offsets: Vec<f64> = (0..6)
        .map(|k| {
            f64::from(u16::from_le_bytes([bytes[25 + 2 * k], bytes[26 + 2 * k]])) * 2f64.powi(e)
        })
        .collect();
    let mut decoded = got.offsets().to_vec();
    offsets.sort_by(f64::total_cmp);
    decoded.sort_by(f64::total_cmp);
    assert_eq!(offsets, decoded);
    // The largest count uses the top bit: the exponent is the smallest.
    let top = (0..6)
        .map(|k| u16::from_le_bytes([bytes[25 + 2 * k], bytes[26 + 2 * k]]))
        .max()
        .unwrap();
    assert!(top >= 1 << 15, "largest count {top}");
    assert_eq!(encoded_len(&bytes), Ok(37));
    for n in 3..40 {
        assert_eq!(
            message_bytes(n, Precision::Compact),
            13 + 4 * sides_per_message(n)
        );
    }
}

#[test]
fn the_auv_sliver_grows_little() {
    let sliver = fixtures::auv_sliver(45f64.to_radians())
        .translate(&[1234.5, -987.25])
        .unwrap();
    let hexagon = enclosing_polygon(&sliver, 6).unwrap();
    let got = decode(&encode(&hexagon, Precision::Compact)).unwrap();
    assert_eq!(got.sides(), 6);
    let c = hexagon.center();
    assert_eq!(
        got.center(),
        [f64::from(c[0] as f32), f64::from(c[1] as f32)]
    );
    assert!(assert_contains_exactly(&got, &hexagon) >= 6);
    let growth = got.area() / hexagon.area() - 1.0;
    println!(
        "compact message: area {:.6} → {:.6} m² (+{:.3} %)",
        hexagon.area(),
        got.area(),
        100.0 * growth
    );
    assert!(growth < 0.05, "growth {growth}");
}

#[test]
fn falls_back_to_a_wider_precision() {
    // A centre beyond f32: f64, as f32 would.
    let huge = regular([1e39, 0.0], 6, 1.0, 0.0);
    let bytes = encode(&huge, Precision::Compact);
    assert_eq!(bytes[2], 8);
    assert_eq!(decode(&bytes).unwrap(), huge);
    // More sides than a u8 counts: f32.
    let many = regular([1.0, 2.0], 300, 1.0, 0.0);
    let bytes = encode(&many, Precision::Compact);
    assert_eq!(bytes[2], 4);
    // (The exact check of 300 sides is slow: a 12-gon inside them instead.)
    assert_contains_exactly(&decode(&bytes).unwrap(), &regular([1.0, 2.0], 12, 0.9, 0.0));
    // Offsets beyond 65535·2¹²⁷, and so beyond f32: f64.
    let wide = regular([0.0, 0.0], 6, 1e50, 0.0);
    assert_eq!(encode(&wide, Precision::Compact)[2], 8);
    // Offsets within it but beyond f32 stay compact.
    let big = regular([0.0, 0.0], 6, 1e40, 0.0);
    assert_eq!(encode(&big, Precision::Compact)[2], 2);
    // A thin triangle whose rotated normals would leave it unbounded falls
    // back too; either way the result contains the sent polygon.
    let t = 0.001_f64;
    let thin = Polygon::new(
        [0.0, 0.0],
        vec![[0.0, 1.0], [t.sin(), -t.cos()], [-t.sin(), -t.cos()]],
        vec![1.0, 1.0, 1.0],
    )
    .unwrap();
    let bytes = encode(&thin, Precision::Compact);
    assert_eq!(bytes[2], 4);
    assert_contains_exactly(&decode(&bytes).unwrap(), &thin);
}

#[test]
fn truncated_padded_and_ill_formed_messages_are_rejected() {
    let bytes = encode(&regular([0.0, 0.0], 6, 1.0, 0.0), Precision::Compact);
    for len in 0..bytes.len() {
        assert!(
            matches!(decode(&bytes[..len]), Err(MessageError::Truncated { .. })),
            "prefix of {len} bytes"
        );
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(matches!(
        decode(&longer),
        Err(MessageError::TrailingBytes {
            expected: 37,
            got: 38
        })
    ));
    let mut few = bytes.clone();
    few[3] = 2;
    assert!(matches!(decode(&few), Err(MessageError::BadHeader(_))));
    let mut nan = bytes.clone();
    nan[9..13].copy_from_slice(&f32::NAN.to_le_bytes());
    assert_eq!(decode(&nan), Err(MessageError::NonFinite { index: 1 }));
    let mut zero = bytes.clone();
    zero[13] = 0;
    zero[14] = 0;
    assert!(matches!(
        decode(&zero),
        Err(MessageError::InvalidPolygon(_))
    ));
    // Every normal within 0.4 rad of +x: unbounded.
    let mut open = bytes.clone();
    for k in 0..6 {
        open[13 + 2 * k] = 127;
        open[14 + 2 * k] = (10 * k) as u8;
    }
    assert!(matches!(
        decode(&open),
        Err(MessageError::InvalidPolygon(_))
    ));
    let mut other = bytes.clone();
    other[2] = 3;
    assert!(matches!(decode(&other), Err(MessageError::BadHeader(_))));
    assert!(matches!(
        encoded_len(&other),
        Err(MessageError::BadHeader(_))
    ));
    assert!(matches!(
        encoded_len(&bytes[..3]),
        Err(MessageError::Truncated { .. })
    ));
}

/// A random bounded polygon: sorted random normals with gaps below `π`,
/// anywhere within ±10⁶ m and of any size from 1 mm to 100 m.
fn arb_polygon() -> impl Strategy<Value = Polygon> {
    (
        3usize..11,
        any::<u64>(),
        -1e6f64..1e6,
        -1e6f64..1e6,
        -3.0f64..2.0,
    )
        .prop_map(|(m, seed, cx, cy, log_size)| {
            use rand::rngs::StdRng;
            use rand::{RngExt, SeedableRng};
            let mut rng = StdRng::seed_from_u64(seed);
            let size = 10f64.powf(log_size);
            loop {
                let mut angles: Vec<f64> = (0..m)
                    .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
                    .collect();
                angles.sort_by(f64::total_cmp);
                let normals = angles.iter().map(|a| [a.cos(), a.sin()]).collect();
                let offsets = (0..m).map(|_| size * rng.random_range(0.1..1.0)).collect();
                if let Ok(p) = Polygon::new([cx, cy], normals, offsets)
                    && p.area() > 0.0
                {
                    return p;
                }
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// Soundness: decoded ⊇ sent, exactly; and certified supports of the
    /// decoded polygon over 64 directions dominate the sent vertices.
    #[test]
    fn prop_decoded_contains_sent_exactly(p in arb_polygon()) {
        let bytes = encode(&p, Precision::Compact);
        let got = decode(&bytes).unwrap();
        if bytes[2] == 2 {
            prop_assert_eq!(bytes.len(), 13 + 4 * p.sides());
            prop_assert_eq!(got.sides(), p.sides());
        }
        assert_contains_exactly(&got, &p);
        let verts = p.vertices();
        for k in 0..64 {
            let a = f64::from(k) * std::f64::consts::TAU / 64.0;
            let d = [a.cos(), a.sin()];
            let h = verts.iter().map(|v| d[0] * v[0] + d[1] * v[1]).fold(f64::NEG_INFINITY, f64::max);
            let scale = 1.0 + p.center()[0].abs() + p.center()[1].abs();
            prop_assert!(got.support(d) >= h - 1e-12 * scale);
        }
    }

    /// Fuzz: arbitrary bytes behind a compact header never make `decode`
    /// panic, and what decodes is a valid polygon.
    #[test]
    fn prop_decode_never_panics(
        m in 0u8..16,
        payload in proptest::collection::vec(any::<u8>(), 0..120),
    ) {
        let mut bytes = vec![MAGIC, VERSION, 2, m];
        bytes.extend_from_slice(&payload);
        if let Ok(p) = decode(&bytes) {
            prop_assert!(p.sides() >= 3);
            prop_assert!(p.normals().iter().all(|n| (n[0].hypot(n[1]) - 1.0).abs() <= 1e-6));
            prop_assert!(p.area().is_finite());
            prop_assert_eq!(encoded_len(&bytes), Ok(bytes.len()));
        }
    }

    /// Fuzz by mutation: edits of a valid message decode to a valid polygon
    /// or an error, never a panic; a truncated one is always an error. (A
    /// compact message has no checksum: the authenticated frame around it
    /// rejects every altered byte, as `coopnav`'s frame tests check.)
    #[test]
    fn prop_decode_survives_mutations(
        edits in proptest::collection::vec((0usize..64, any::<u8>()), 1..6),
    ) {
        let p = regular([5.0, -7.0], 6, 0.5, 0.4);
        let mut bytes = encode(&p, Precision::Compact);
        for (at, v) in edits {
            let n = bytes.len();
            bytes[at % n] = v;
        }
        if let Ok(q) = decode(&bytes) {
            prop_assert!(q.area().is_finite());
        }
        bytes.truncate(bytes.len() / 2);
        prop_assert!(decode(&bytes).is_err());
    }
}
