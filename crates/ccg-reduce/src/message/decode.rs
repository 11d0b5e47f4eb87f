//! Decoding: every check a received message must pass before it becomes a
//! [`Polygon`].

use super::compact::CompactForm;
use super::layout::{CHECKSUM_BYTES, FRAME_BYTES, HEADER_BYTES, Precision, crc32};
use super::layout::{bad_precision, check_magic_and_version};
use crate::error::MessageError;
use crate::planar::{Normals, Polygon};

/// Decodes a message into the polygon it describes (layout in the
/// [module documentation](super)); never panics.
///
/// # Soundness
/// Exact: every number is read bit for bit (f32 numbers widen to f64
/// exactly; a compact normal `(a, b)` becomes `(a/h, b/h)`, `h = √(a² + b²)`,
/// and a compact offset `q·2^e`, both by correctly rounded operations that
/// give the same bits on every IEEE-754 machine) and nothing is rescaled (a
/// normal that is not of unit length within
/// [`NORMAL_TOL`](crate::planar::NORMAL_TOL) is an error), so the receiver
/// holds the very polygon that [`encode`](fn@super::encode) wrote, which
/// contains the sender's. A compact message has no checksum: a corrupted one
/// may decode to another valid polygon, which only the authenticated frame
/// around it rules out.
///
/// # Errors
/// * [`MessageError::Truncated`]: fewer bytes than the header or the announced payload;
/// * [`MessageError::TrailingBytes`]: more bytes than announced;
/// * [`MessageError::BadHeader`]: wrong magic byte, version, precision,
///   reserved byte, or fewer than 3 sides;
/// * [`MessageError::Checksum`]: the CRC-32 does not match (a corrupted
///   f64 or f32 message);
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
    if let [magic, version, precision, ..] = *bytes {
        check_magic_and_version(magic, version)?;
        if Precision::from_byte(precision) == Some(Precision::Compact) {
            return CompactForm::read(bytes);
        }
    }
    let header: &[u8; HEADER_BYTES] = bytes
        .get(..HEADER_BYTES)
        .and_then(|h| h.try_into().ok())
        .ok_or(MessageError::Truncated {
            needed: FRAME_BYTES,
            got: bytes.len(),
        })?;
    check_magic_and_version(header[0], header[1])?;
    let w = match Precision::from_byte(header[2]) {
        Some(Precision::F64) => 8,
        Some(Precision::F32) => 4,
        _ => return Err(bad_precision(header[2])),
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
    Polygon::build(center, normals, offsets, Normals::Strict)
        .map_err(|e| MessageError::InvalidPolygon(e.to_string()))
}
