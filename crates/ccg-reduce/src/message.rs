//! The bandwidth-limited broadcast message of [RS, Sec. 2.5.2]: a polygon of
//! `m = 2n_transmit − 2` sides as `6n_transmit − 4` numbers.
//!
//! \[RS\] lists the transmitted set as "matrices `G ∈ ℝ^{2×2n}`, `c ∈ ℝ²`,
//! `A ∈ ℝ^{2(n−1)×2}`, and `b ∈ ℝ^{2(n−1)}`", and counts `6n − 4` numbers. The
//! four listed sizes add up to `10n − 4`, so the listing is not literal; the count
//! is met exactly by the **H-representation** of the reduced polygon
//! `X^send = ord_red(C^i X, n)` (`docs/results.md`, interpretation 6):
//!
//! * `2m = 4n − 4` numbers: the unit normals `n_k` (the paper's "`A ∈ ℝ^{2(n−1)×2}`"),
//! * `m = 2n − 2` numbers: the offsets `o_k` (the paper's "`b`"),
//! * `2` numbers: the centre `c`, which is also the synchronized point estimate
//!   `p̂ = centre(X^send)` of [RS, Alg. 1] at the sender and every receiver.
//!
//! The receiver rebuilds `P = {x : n_kᵀ(x − c) ≤ o_k}` and its constrained
//! zonotope with [Scott16, Thm. 1] ([`Polygon::to_ccg`]: `G ∈ ℝ^{2×2n}`, the
//! paper's `G`).
//!
//! # Byte layout (version 1, little-endian)
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 1 | magic byte `0xCC` ([`MAGIC`]) |
//! | 1 | 1 | version, `1` ([`VERSION`]) |
//! | 2 | 1 | precision: bytes per number, `8` (f64) or `4` (f32) |
//! | 3 | 1 | reserved, `0` |
//! | 4 | 2 | number of sides `m`, `u16`, `3 ≤ m` |
//! | 6 | 2w | centre `c_x, c_y` |
//! | 6 + 2w | 2mw | normals `n_{0,x}, n_{0,y}, n_{1,x}, …` (counter-clockwise) |
//! | 6 + (2m+2)w | mw | offsets `o_0, …, o_{m−1}` |
//! | 6 + (3m+2)w | 4 | CRC-32 (IEEE 802.3) of all preceding bytes, `u32` |
//!
//! with `w = 8` or `4` bytes per IEEE-754 number. The header and checksum take
//! [`FRAME_BYTES`] = 10 bytes; the payload is `(6n − 4)·w` bytes.
//!
//! # Size and rate (one message per 0.5 s slot)
//!
//! | `n_transmit` | sides | numbers | precision | payload | message | bits/message | bit/s |
//! |---|---|---|---|---|---|---|---|
//! | 4 | 6 | 20 | f64 | 160 B | 170 B | 1360 | 2720 |
//! | 4 | 6 | 20 | f32 | 80 B | 90 B | 720 | 1440 |
//!
//! (payload alone: 1280 / 640 bits, i.e. 2560 / 1280 bit/s), within the
//! 40–15 000 bit/s of the acoustic modems quoted in \[RS\]. See
//! [`message_bits`] and [`bits_per_second`].
//!
//! # Outward rounding in f32
//! The f32 form must still contain the sent polygon `P`, and sender and
//! receivers must hold the *same* centre. The encoder therefore
//! 1. rounds the centre to the nearest f32, `c̃`, **before** anything else; the
//!    sender adopts the decoded polygon (whose centre is `c̃`) as `X^send`;
//! 2. rounds each normal to the nearest f32 pair `ñ_k` (any direction near the
//!    original is fine, and `‖ñ_k‖ = 1 ± 10⁻⁷`);
//! 3. recomputes each offset as a certified upper bound of the support of the
//!    **original** polygon in the rounded direction,
//!    `õ_k ≥ max_{x ∈ P} ñ_kᵀ(x − c̃)` ([`Polygon::support`] by weak duality,
//!    every rounding bounded), and rounds it **up** to f32.
//!
//! Hence `P ⊆ P̃ = {x : ñ_kᵀ(x − c̃) ≤ õ_k}` exactly. If the f32 form cannot hold
//! the polygon (a value beyond the f32 range, or a rounded normal that would
//! make the polygon unbounded), [`encode`] falls back to f64, which the header
//! announces. The f64 form is lossless (`decode(encode(P)) == P`).
//!
//! # Errors
//! [`decode`] never panics; a truncated, padded, corrupted (checksum) or
//! ill-formed message is a [`MessageError`].

use crate::error::MessageError;
use crate::planar::{Normals, Polygon};

/// First byte of every message.
pub const MAGIC: u8 = 0xCC;
/// The layout version this module writes and reads.
pub const VERSION: u8 = 1;
/// Bytes before the payload.
pub const HEADER_BYTES: usize = 6;
/// Bytes after the payload (the CRC-32).
pub const CHECKSUM_BYTES: usize = 4;
/// Header plus checksum.
pub const FRAME_BYTES: usize = HEADER_BYTES + CHECKSUM_BYTES;
/// The broadcast slot of the AUV scenario of \[RS\]: one message per 0.5 s.
pub const SLOT_SECONDS: f64 = 0.5;

/// Number format of the payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Precision {
    /// IEEE-754 binary64: lossless.
    F64,
    /// IEEE-754 binary32 with outward rounding (the decoded polygon contains the sent one).
    F32,
}

impl Precision {
    /// Bytes per number (8 or 4); also the precision byte of the header.
    pub fn bytes(self) -> usize {
        match self {
            Precision::F64 => 8,
            Precision::F32 => 4,
        }
    }
}

/// Numbers in the payload of a message for `n_transmit`: `6·n_transmit − 4`
/// [RS, Sec. 2.5.2] (a polygon of `2n − 2` sides: `2(2n−2)` normal components,
/// `2n − 2` offsets and the 2 centre coordinates). `0` for `n_transmit = 0`.
///
/// # Examples
/// ```
/// assert_eq!(ccg_reduce::message::numbers_per_message(4), 20);
/// ```
pub fn numbers_per_message(n_transmit: usize) -> usize {
    (6 * n_transmit).saturating_sub(4)
}

/// Sides of the transmitted polygon for `n_transmit`: `2n − 2`.
pub fn sides_per_message(n_transmit: usize) -> usize {
    (2 * n_transmit).saturating_sub(2)
}

/// Bytes of a whole message for `n_transmit`, header and checksum included.
pub fn message_bytes(n_transmit: usize, precision: Precision) -> usize {
    FRAME_BYTES + numbers_per_message(n_transmit) * precision.bytes()
}

/// Bits of a whole message for `n_transmit`, header and checksum included
/// (`8·(10 + (6n − 4)·w)`).
///
/// # Examples
/// ```
/// use ccg_reduce::message::{Precision, message_bits};
/// assert_eq!(message_bits(4, Precision::F64), 1360);
/// assert_eq!(message_bits(4, Precision::F32), 720);
/// ```
pub fn message_bits(n_transmit: usize, precision: Precision) -> usize {
    8 * message_bytes(n_transmit, precision)
}

/// Bit rate of one message per slot of `slot_seconds` ([`SLOT_SECONDS`] = 0.5 s in \[RS\]).
///
/// # Examples
/// ```
/// use ccg_reduce::message::{Precision, SLOT_SECONDS, bits_per_second};
/// assert_eq!(bits_per_second(4, Precision::F32, SLOT_SECONDS), 1440.0);
/// ```
pub fn bits_per_second(n_transmit: usize, precision: Precision, slot_seconds: f64) -> f64 {
    message_bits(n_transmit, precision) as f64 / slot_seconds
}

/// CRC-32 (IEEE 802.3, reflected, polynomial `0xEDB88320`).
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFF_u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

/// The smallest f32 not below `v` (`+∞` beyond the range).
fn f32_up(v: f64) -> f32 {
    let f = v as f32;
    if f64::from(f) < v { f.next_up() } else { f }
}

/// Centre, normals and offsets in f32.
type F32Polygon = ([f32; 2], Vec<[f32; 2]>, Vec<f32>);

/// The outward-rounded f32 polygon (numbers as f32), or `None` if it cannot be
/// represented soundly.
fn round_f32(polygon: &Polygon) -> Option<F32Polygon> {
    let c = polygon.center();
    let c32 = [c[0] as f32, c[1] as f32];
    if !c32.iter().all(|v| v.is_finite()) {
        return None;
    }
    let c_t = [f64::from(c32[0]), f64::from(c32[1])];
    // c − c̃ (exact by Sterbenz' lemma in the normal range; bounded otherwise).
    let dc = [c[0] - c_t[0], c[1] - c_t[1]];
    let mut normals = Vec::with_capacity(polygon.sides());
    let mut offsets = Vec::with_capacity(polygon.sides());
    for n in polygon.normals() {
        let n32 = [n[0] as f32, n[1] as f32];
        let nt = [f64::from(n32[0]), f64::from(n32[1])];
        // max ñᵀ(x − c̃) = max ñᵀ(x − c) + ñᵀ(c − c̃).
        let s = polygon.support_relative(nt);
        let o = if dc == [0.0, 0.0] {
            // Already f32-centred (e.g. a decoded message): no shift, no rounding.
            s
        } else {
            let shift = nt[0] * dc[0] + nt[1] * dc[1];
            let err = 4.0
                * f64::EPSILON
                * (s.abs()
                    + (nt[0] * dc[0]).abs()
                    + (nt[1] * dc[1]).abs()
                    + dc[0].abs()
                    + dc[1].abs());
            (s + shift + err).next_up()
        };
        let o32 = f32_up(o);
        if !o32.is_finite() {
            return None;
        }
        normals.push(n32);
        offsets.push(o32);
    }
    // The rounded polygon must itself be valid (bounded, non-empty).
    let check = Polygon::build(
        c_t,
        normals
            .iter()
            .map(|n| [f64::from(n[0]), f64::from(n[1])])
            .collect(),
        offsets.iter().map(|&o| f64::from(o)).collect(),
        Normals::Strict,
    );
    check.ok().map(|_| (c32, normals, offsets))
}

/// Encodes a polygon as a message (layout in the [module documentation](self)).
///
/// For the transmitted set of [RS, Alg. 1] the polygon has `2n − 2` sides and
/// the payload exactly `6n − 4` numbers. With [`Precision::F32`] the numbers
/// are rounded outward, so the decoded polygon contains `polygon`; its centre
/// is the f32-rounded centre, and the sender should adopt
/// `decode(&encode(p, F32))` as its `X^send` and `p̂`. If the f32 form cannot
/// hold the polygon soundly, the message is written in f64 (and says so).
///
/// # Soundness
/// `decode(&encode(p, prec))` contains `p` for both precisions; for f64 it is `p`.
///
/// # Examples
/// ```
/// use ccg_reduce::message::{Precision, decode, encode, message_bytes};
/// use ccg_reduce::planar::Polygon;
/// let hexagon = Polygon::new(
///     [10.0, -3.0],
///     (0..6).map(|k| { let a = k as f64 * std::f64::consts::PI / 3.0; [a.cos(), a.sin()] }).collect(),
///     vec![1.0; 6],
/// )
/// .unwrap();
/// let bytes = encode(&hexagon, Precision::F32);
/// assert_eq!(bytes.len(), message_bytes(4, Precision::F32)); // 90 bytes
/// let received = decode(&bytes).unwrap();
/// for v in hexagon.vertices() {
///     assert!(received.support([1.0, 0.0]) >= v[0]);
/// }
/// assert_eq!(decode(&encode(&hexagon, Precision::F64)).unwrap(), hexagon);
/// ```
pub fn encode(polygon: &Polygon, precision: Precision) -> Vec<u8> {
    let m = polygon.sides();
    let rounded = match precision {
        Precision::F32 => round_f32(polygon),
        Precision::F64 => None,
    };
    let w = if rounded.is_some() { 4 } else { 8 };
    let mut out = Vec::with_capacity(FRAME_BYTES + (3 * m + 2) * w);
    out.push(MAGIC);
    out.push(VERSION);
    out.push(w as u8);
    out.push(0);
    // Polygon guarantees m ≤ MAX_SIDES = u16::MAX.
    out.extend_from_slice(&(m.min(u16::MAX as usize) as u16).to_le_bytes());
    match rounded {
        Some((c, normals, offsets)) => {
            for v in c.iter().chain(normals.iter().flatten()).chain(&offsets) {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        None => {
            let c = polygon.center();
            for v in c
                .iter()
                .chain(polygon.normals().iter().flatten())
                .chain(polygon.offsets())
            {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Decodes a message into the polygon it describes (layout in the
/// [module documentation](self)); never panics.
///
/// # Errors
/// * [`MessageError::Truncated`]: fewer bytes than the header or the announced payload;
/// * [`MessageError::TrailingBytes`]: more bytes than announced;
/// * [`MessageError::BadHeader`]: wrong magic byte, version, precision,
///   reserved byte, or fewer than 3 sides;
/// * [`MessageError::Checksum`]: the CRC-32 does not match (a corrupted message);
/// * [`MessageError::NonFinite`]: a NaN or infinite number;
/// * [`MessageError::InvalidPolygon`]: the numbers do not describe a bounded,
///   non-empty polygon with unit normals (see [`Polygon::new`]).
///
/// # Examples
/// ```
/// use ccg_reduce::MessageError;
/// use ccg_reduce::message::decode;
/// assert!(matches!(decode(&[0xCC, 1]), Err(MessageError::Truncated { .. })));
/// assert!(matches!(decode(&[0u8; 64]), Err(MessageError::BadHeader(_))));
/// ```
pub fn decode(bytes: &[u8]) -> Result<Polygon, MessageError> {
    let header: &[u8; HEADER_BYTES] = bytes
        .get(..HEADER_BYTES)
        .and_then(|h| h.try_into().ok())
        .ok_or(MessageError::Truncated {
            needed: FRAME_BYTES,
            got: bytes.len(),
        })?;
    if header[0] != MAGIC {
        return Err(MessageError::BadHeader(format!(
            "magic byte {:#04x}, expected {MAGIC:#04x}",
            header[0]
        )));
    }
    if header[1] != VERSION {
        return Err(MessageError::BadHeader(format!(
            "version {}, this decoder reads version {VERSION}",
            header[1]
        )));
    }
    let w = match header[2] {
        8 => 8,
        4 => 4,
        other => {
            return Err(MessageError::BadHeader(format!(
                "precision byte {other}, expected 8 (f64) or 4 (f32)"
            )));
        }
    };
    if header[3] != 0 {
        return Err(MessageError::BadHeader(format!(
            "reserved byte {}, expected 0",
            header[3]
        )));
    }
    let m = usize::from(u16::from_le_bytes([header[4], header[5]]));
    if m < 3 {
        return Err(MessageError::BadHeader(format!(
            "{m} sides, a polygon needs at least 3"
        )));
    }
    let numbers = 3 * m + 2;
    let expected = FRAME_BYTES + numbers * w;
    if bytes.len() < expected {
        return Err(MessageError::Truncated {
            needed: expected,
            got: bytes.len(),
        });
    }
    if bytes.len() > expected {
        return Err(MessageError::TrailingBytes {
            expected,
            got: bytes.len(),
        });
    }
    let (body, tail) = bytes.split_at(expected - CHECKSUM_BYTES);
    let found = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    let computed = crc32(body);
    if found != computed {
        return Err(MessageError::Checksum {
            expected: computed,
            found,
        });
    }
    let payload = &body[HEADER_BYTES..];
    let mut values = Vec::with_capacity(numbers);
    for (index, chunk) in payload.chunks_exact(w).enumerate() {
        let v = if w == 8 {
            let mut b = [0u8; 8];
            b.copy_from_slice(chunk);
            f64::from_le_bytes(b)
        } else {
            let mut b = [0u8; 4];
            b.copy_from_slice(chunk);
            f64::from(f32::from_le_bytes(b))
        };
        if !v.is_finite() {
            return Err(MessageError::NonFinite { index });
        }
        values.push(v);
    }
    let center = [values[0], values[1]];
    let normals = values[2..2 + 2 * m]
        .chunks_exact(2)
        .map(|p| [p[0], p[1]])
        .collect();
    let offsets = values[2 + 2 * m..].to_vec();
    Polygon::build(center, normals, offsets, Normals::Strict).map_err(MessageError::InvalidPolygon)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn f32_up_rounds_up() {
        let v = 0.1_f64;
        let f = f32_up(v);
        assert!(f64::from(f) >= v);
        assert!(f64::from(f.next_down()) < v);
        assert_eq!(f32_up(1.5), 1.5);
    }
}
