//! The byte layout of a message: its constants, the number format, the
//! sizes that follow from them, and the checksum (see the
//! [module documentation](super) for the table).

use crate::error::MessageError;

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
/// Bytes before the centre in the compact form: magic, version, precision,
/// sides (`u8`) and the offset exponent (`i8`). It has no checksum.
pub const COMPACT_HEADER_BYTES: usize = 5;
/// Bytes of a compact message besides its `4m` bytes of normals and
/// offsets: the header and the centre (two f32).
pub const COMPACT_FIXED_BYTES: usize = COMPACT_HEADER_BYTES + 8;
/// Most sides a compact message holds (its side count is a `u8`).
pub const COMPACT_MAX_SIDES: usize = u8::MAX as usize;

/// Number format of the payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Precision {
    /// IEEE-754 binary64: lossless.
    F64,
    /// IEEE-754 binary32 with outward rounding (the decoded polygon contains the sent one).
    F32,
    /// The centre in f32, each normal as a pair of `i8`, each offset as a
    /// `u16` count of a power-of-two step, all rounded outward (the decoded
    /// polygon contains the sent one), and no checksum: for links where
    /// every byte is airtime, **inside an authenticated frame only** (see
    /// the [module documentation](super), "The compact form").
    Compact,
}

impl Precision {
    /// The precision byte of the header: the bytes per number for
    /// [`F64`](Precision::F64) and [`F32`](Precision::F32) (8, 4), and 2 for
    /// [`Compact`](Precision::Compact) (the bytes of an offset, and of a
    /// normal's two components together).
    pub fn bytes(self) -> usize {
        match self {
            Precision::F64 => 8,
            Precision::F32 => 4,
            Precision::Compact => 2,
        }
    }

    /// The precision a header byte names (`None` for any other byte).
    pub fn from_byte(byte: u8) -> Option<Precision> {
        match byte {
            8 => Some(Precision::F64),
            4 => Some(Precision::F32),
            2 => Some(Precision::Compact),
            _ => None,
        }
    }

    /// Its name: `"f64"`, `"f32"` or `"compact"`.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
            Precision::Compact => "compact",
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

/// Bytes of a whole message for `n_transmit`, header and checksum included:
/// `10 + (6n − 4)·w` for `w`-byte numbers, and `13 + 4(2n − 2)` for the
/// compact form (which has no checksum).
///
/// # Examples
/// ```
/// use ccg_reduce::message::{Precision, message_bytes};
/// assert_eq!(message_bytes(4, Precision::Compact), 37);
/// ```
pub fn message_bytes(n_transmit: usize, precision: Precision) -> usize {
    match precision {
        Precision::Compact => COMPACT_FIXED_BYTES + 4 * sides_per_message(n_transmit),
        _ => FRAME_BYTES + numbers_per_message(n_transmit) * precision.bytes(),
    }
}

/// The length a message announces in its header, so that a message can be
/// cut out of a longer buffer (a frame) without a length field. Reads the
/// header only: the message itself may still be ill-formed.
///
/// # Soundness
/// Exact: the length follows from the header's precision and side count
/// as [`decode`](fn@super::decode) computes it.
///
/// # Errors
/// [`MessageError::Truncated`] when `bytes` is shorter than the header;
/// [`MessageError::BadHeader`] for a wrong magic byte, version or precision.
///
/// # Examples
/// ```
/// use ccg_reduce::message::{Precision, encode, encoded_len};
/// use ccg_reduce::planar::Polygon;
/// let square = Polygon::new(
///     [0.0, 0.0],
///     vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
///     vec![1.0; 4],
/// )
/// .unwrap();
/// let mut bytes = encode(&square, Precision::Compact);
/// let len = bytes.len();
/// bytes.extend_from_slice(b"what follows");
/// assert_eq!(encoded_len(&bytes), Ok(len));
/// ```
pub fn encoded_len(bytes: &[u8]) -> Result<usize, MessageError> {
    let truncated = |needed| MessageError::Truncated {
        needed,
        got: bytes.len(),
    };
    let head = bytes.get(..3).ok_or_else(|| truncated(3))?;
    check_magic_and_version(head[0], head[1])?;
    match Precision::from_byte(head[2]) {
        Some(Precision::Compact) => {
            let m = *bytes.get(3).ok_or_else(|| truncated(4))?;
            Ok(COMPACT_FIXED_BYTES + 4 * usize::from(m))
        }
        Some(p) => {
            let m = bytes.get(4..6).ok_or_else(|| truncated(HEADER_BYTES))?;
            let m = usize::from(u16::from_le_bytes([m[0], m[1]]));
            Ok(FRAME_BYTES + (3 * m + 2) * p.bytes())
        }
        None => Err(bad_precision(head[2])),
    }
}

/// The header's first two bytes are this layout's.
pub(super) fn check_magic_and_version(magic: u8, version: u8) -> Result<(), MessageError> {
    if magic != MAGIC {
        return Err(MessageError::BadHeader(format!(
            "magic byte {magic:#04x}, expected {MAGIC:#04x}"
        )));
    }
    if version != VERSION {
        return Err(MessageError::BadHeader(format!(
            "version {version}, this decoder reads version {VERSION}"
        )));
    }
    Ok(())
}

/// The error of an unknown precision byte.
pub(super) fn bad_precision(byte: u8) -> MessageError {
    MessageError::BadHeader(format!(
        "precision byte {byte}, expected 8 (f64), 4 (f32) or 2 (compact)"
    ))
}

/// Bits of a whole message for `n_transmit`, header and checksum included
/// (`8·(10 + (6n − 4)·w)`; `8·(13 + 4(2n − 2))` compact).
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

/// Bit rate of one message every `period_seconds` (the schedule belongs to
/// the caller; \[RS\] sends one every 0.5 s).
///
/// # Examples
/// ```
/// use ccg_reduce::message::{Precision, bits_per_second};
/// assert_eq!(bits_per_second(4, Precision::F32, 0.5), 1440.0);
/// ```
pub fn bits_per_second(n_transmit: usize, precision: Precision, period_seconds: f64) -> f64 {
    message_bits(n_transmit, precision) as f64 / period_seconds
}

/// CRC-32 (IEEE 802.3, reflected, polynomial `0xEDB88320`).
pub(super) fn crc32(bytes: &[u8]) -> u32 {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }
}
