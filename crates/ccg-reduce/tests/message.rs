//! The broadcast message: sizes and rates, the documented byte layout,
//! lossless f64 and outward-rounded f32 round trips, rejection of corrupt or
//! truncated messages, and a fuzz-style property (`decode` never panics).
#![allow(clippy::unwrap_used, unreachable_pub)]

#[path = "planar_fixtures/mod.rs"]
mod fixtures;

use ccg_reduce::MessageError;
use ccg_reduce::message::{
    FRAME_BYTES, MAGIC, Precision, VERSION, bits_per_second, decode, encode, message_bits,
    message_bytes, numbers_per_message, sides_per_message,
};
use ccg_reduce::planar::{Polygon, enclosing_polygon};
use proptest::prelude::*;

/// CRC-32 (IEEE 802.3), written independently of the crate's.
fn crc32(bytes: &[u8]) -> u32 {
    let table: Vec<u32> = (0..256u32)
        .map(|n| {
            (0..8).fold(n, |c, _| {
                if c & 1 == 1 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                }
            })
        })
        .collect();
    !bytes.iter().fold(!0u32, |c, &b| {
        table[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8)
    })
}

/// A message built by hand from the documented layout (f64), with a valid CRC.
fn handmade(center: [f64; 2], normals: &[[f64; 2]], offsets: &[f64]) -> Vec<u8> {
    let mut out = vec![MAGIC, VERSION, 8, 0];
    out.extend_from_slice(&(normals.len() as u16).to_le_bytes());
    for v in center.iter().chain(normals.iter().flatten()).chain(offsets) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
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

/// The decoded polygon contains the sent one: every vertex of `sent` satisfies
/// every half-plane of `got` (up to the rounding of the vertex computation).
fn assert_contains(got: &Polygon, sent: &Polygon) {
    let c = got.center();
    let scale = 1.0 + c[0].abs() + c[1].abs();
    for v in sent.vertices() {
        for (n, o) in got.normals().iter().zip(got.offsets()) {
            let s = n[0] * (v[0] - c[0]) + n[1] * (v[1] - c[1]);
            assert!(s <= o + 1e-12 * scale, "vertex {v:?} outside by {}", s - o);
        }
    }
    assert!(got.area() >= sent.area() * (1.0 - 1e-12));
}

#[test]
fn sizes_and_rates() {
    // n_transmit = 4: a hexagon, 20 numbers; 160 B (f64) / 80 B (f32) of payload.
    assert_eq!(numbers_per_message(4), 20);
    assert_eq!(sides_per_message(4), 6);
    assert_eq!(numbers_per_message(4) * 8, 160);
    assert_eq!(numbers_per_message(4) * 4, 80);
    assert_eq!(FRAME_BYTES, 10);
    assert_eq!(message_bytes(4, Precision::F64), 170);
    assert_eq!(message_bytes(4, Precision::F32), 90);
    assert_eq!(message_bits(4, Precision::F64), 1360);
    assert_eq!(message_bits(4, Precision::F32), 720);
    // One message per 0.5 s slot, as in [RS].
    assert_eq!(bits_per_second(4, Precision::F64, 0.5), 2720.0);
    assert_eq!(bits_per_second(4, Precision::F32, 0.5), 1440.0);
    for n in 2..20 {
        assert_eq!(numbers_per_message(n), 3 * sides_per_message(n) + 2);
        let p = regular([1.0, 2.0], sides_per_message(n).max(3), 1.0, 0.1);
        if p.sides() == sides_per_message(n) {
            for prec in [Precision::F64, Precision::F32] {
                assert_eq!(encode(&p, prec).len(), message_bytes(n, prec));
                assert_eq!(encode(&p, prec).len() * 8, message_bits(n, prec));
            }
        }
    }
}

#[test]
fn layout_matches_the_documentation() {
    let p = regular([10.5, -3.25], 6, 2.0, 0.3);
    let bytes = encode(&p, Precision::F64);
    let again = handmade(p.center(), p.normals(), p.offsets());
    assert_eq!(bytes, again);
    assert_eq!(&bytes[..6], &[0xCC, 1, 8, 0, 6, 0]);
    assert_eq!(f64::from_le_bytes(bytes[6..14].try_into().unwrap()), 10.5);
    let f = encode(&p, Precision::F32);
    assert_eq!(&f[..6], &[0xCC, 1, 4, 0, 6, 0]);
    assert_eq!(f32::from_le_bytes(f[6..10].try_into().unwrap()), 10.5);
    let n = f.len();
    assert_eq!(
        u32::from_le_bytes(f[n - 4..].try_into().unwrap()),
        crc32(&f[..n - 4])
    );
}

#[test]
fn f64_round_trip_is_exact() {
    let sliver = fixtures::auv_sliver(45f64.to_radians())
        .translate(&[1234.5, -987.25])
        .unwrap();
    let hexagon = enclosing_polygon(&sliver, 6).unwrap();
    let got = decode(&encode(&hexagon, Precision::F64)).unwrap();
    assert_eq!(got, hexagon);
    assert_eq!(got.center(), hexagon.center());
}

#[test]
fn f32_round_trip_contains_the_sent_polygon() {
    // The AUV sliver far from the origin, where f32 rounding of the centre is
    // about 6e-5 m.
    let sliver = fixtures::auv_sliver(45f64.to_radians())
        .translate(&[1234.5, -987.25])
        .unwrap();
    let hexagon = enclosing_polygon(&sliver, 6).unwrap();
    let bytes = encode(&hexagon, Precision::F32);
    assert_eq!(bytes.len(), 90);
    let got = decode(&bytes).unwrap();
    assert_eq!(got.sides(), 6);
    let c = hexagon.center();
    // The centre is the f32-rounded centre, identical at sender and receiver.
    assert_eq!(
        got.center(),
        [f64::from(c[0] as f32), f64::from(c[1] as f32)]
    );
    assert_contains(&got, &hexagon);
    let growth = got.area() / hexagon.area() - 1.0;
    println!(
        "f32 message: area {:.6} → {:.6} m² (+{:.2e})",
        hexagon.area(),
        got.area(),
        growth
    );
    assert!(growth < 1e-3, "growth {growth}");
    // Re-encoding the decoded polygon in f32 is lossless.
    assert_eq!(decode(&encode(&got, Precision::F32)).unwrap(), got);
}

#[test]
fn f32_falls_back_to_f64_when_out_of_range() {
    let huge = regular([1e39, 0.0], 6, 1.0, 0.0);
    let bytes = encode(&huge, Precision::F32);
    assert_eq!(bytes[2], 8);
    assert_eq!(decode(&bytes).unwrap(), huge);
}

#[test]
fn truncated_and_padded_messages_are_rejected() {
    let bytes = encode(&regular([0.0, 0.0], 6, 1.0, 0.0), Precision::F32);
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
            expected: 90,
            got: 91
        })
    ));
}

#[test]
fn every_single_bit_flip_is_detected() {
    let bytes = encode(&regular([3.0, 4.0], 6, 1.0, 0.2), Precision::F64);
    for i in 0..bytes.len() * 8 {
        let mut b = bytes.clone();
        b[i / 8] ^= 1 << (i % 8);
        assert!(decode(&b).is_err(), "flip of bit {i} went unnoticed");
    }
    let mut b = bytes.clone();
    b[20] ^= 0x10;
    assert!(matches!(decode(&b), Err(MessageError::Checksum { .. })));
}

#[test]
fn bad_headers_are_rejected() {
    let good = encode(&regular([0.0, 0.0], 4, 1.0, 0.0), Precision::F64);
    let fix_crc = |mut b: Vec<u8>| {
        let n = b.len();
        let crc = crc32(&b[..n - 4]);
        b[n - 4..].copy_from_slice(&crc.to_le_bytes());
        b
    };
    for (at, value) in [(0, 0xCD), (1, 2), (2, 3), (3, 1)] {
        let mut b = good.clone();
        b[at] = value;
        assert!(
            matches!(decode(&fix_crc(b)), Err(MessageError::BadHeader(_))),
            "byte {at} = {value}"
        );
    }
    let mut b = good.clone();
    b[4] = 2;
    assert!(matches!(decode(&b), Err(MessageError::BadHeader(_))));
}

#[test]
fn non_finite_and_invalid_payloads_are_rejected() {
    let n = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
    assert!(decode(&handmade([0.0, 0.0], &n, &[1.0; 4])).is_ok());
    let nan = handmade([0.0, f64::NAN], &n, &[1.0; 4]);
    assert_eq!(decode(&nan), Err(MessageError::NonFinite { index: 1 }));
    let inf = handmade([0.0, 0.0], &n, &[1.0, 1.0, f64::INFINITY, 1.0]);
    assert_eq!(decode(&inf), Err(MessageError::NonFinite { index: 12 }));
    // Unbounded: no normal points into the lower half-plane.
    let strip = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.6, 0.8]];
    assert!(matches!(
        decode(&handmade([0.0, 0.0], &strip, &[1.0; 4])),
        Err(MessageError::InvalidPolygon(_))
    ));
    // Empty.
    assert!(matches!(
        decode(&handmade([0.0, 0.0], &n, &[-1.0; 4])),
        Err(MessageError::InvalidPolygon(_))
    ));
    // Non-unit normals are not rescaled on reception.
    let long = [[2.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
    assert!(matches!(
        decode(&handmade([0.0, 0.0], &long, &[1.0; 4])),
        Err(MessageError::InvalidPolygon(_))
    ));
}

/// A random bounded polygon: sorted random normals with gaps below `π`.
fn arb_polygon() -> impl Strategy<Value = Polygon> {
    (
        3usize..12,
        any::<u64>(),
        -1e4f64..1e4,
        -1e4f64..1e4,
        -6.0f64..2.0,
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

    /// encode → decode contains the sent polygon (f32) or is it (f64).
    #[test]
    fn prop_round_trip_contains_sent_polygon(p in arb_polygon()) {
        let exact = decode(&encode(&p, Precision::F64)).unwrap();
        prop_assert_eq!(&exact, &p);
        let got = decode(&encode(&p, Precision::F32)).unwrap();
        prop_assert_eq!(got.sides(), p.sides());
        assert_contains(&got, &p);
        let scale = 1.0 + p.center()[0].abs() + p.center()[1].abs();
        let verts = p.vertices();
        for k in 0..16 {
            let a = k as f64 * std::f64::consts::TAU / 16.0;
            let d = [a.cos(), a.sin()];
            let h = verts.iter().map(|v| d[0] * v[0] + d[1] * v[1]).fold(f64::NEG_INFINITY, f64::max);
            prop_assert!(got.support(d) >= h - 1e-12 * scale);
            prop_assert!(p.support(d) >= h - 1e-12 * scale);
        }
    }

    /// Fuzz: arbitrary bytes never make `decode` panic.
    #[test]
    fn prop_decode_never_panics_on_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = decode(&bytes);
    }

    /// Fuzz past the checksum: a valid header and CRC around arbitrary payload
    /// bytes; decoding must not panic, and a decoded polygon must be valid.
    #[test]
    fn prop_decode_never_panics_past_the_checksum(
        m in 0u16..20,
        wide in any::<bool>(),
        payload in proptest::collection::vec(any::<u8>(), 0..700),
    ) {
        let w = if wide { 8 } else { 4 };
        let mut bytes = vec![MAGIC, VERSION, w, 0];
        bytes.extend_from_slice(&m.to_le_bytes());
        let want = (3 * usize::from(m) + 2) * usize::from(w);
        bytes.extend(payload.iter().cycle().take(want.min(payload.len().max(1) * 50)));
        let crc = crc32(&bytes);
        bytes.extend_from_slice(&crc.to_le_bytes());
        if let Ok(p) = decode(&bytes) {
            prop_assert!(p.sides() >= 3);
            prop_assert!(p.normals().iter().all(|n| (n[0].hypot(n[1]) - 1.0).abs() <= 1e-6));
            prop_assert!(p.area().is_finite());
        }
    }

    /// Fuzz by mutation: random byte edits of a valid message are rejected or
    /// decode to a valid polygon, never panic.
    #[test]
    fn prop_decode_survives_mutations(
        edits in proptest::collection::vec((0usize..200, any::<u8>()), 1..6),
        f32_form in any::<bool>(),
    ) {
        let p = regular([5.0, -7.0], 6, 0.5, 0.4);
        let mut bytes = encode(&p, if f32_form { Precision::F32 } else { Precision::F64 });
        for (at, v) in edits {
            let n = bytes.len();
            bytes[at % n] = v;
        }
        let _ = decode(&bytes);
        bytes.truncate(bytes.len() / 2);
        prop_assert!(decode(&bytes).is_err());
    }
}
