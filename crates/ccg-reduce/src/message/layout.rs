//! The byte layout of a message: its constants, the number format, the
//! sizes that follow from them, and the checksum (see the
//! [module documentation](super) for the table).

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
