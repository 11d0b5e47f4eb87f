//! The frame a node broadcasts in its TDMA slot, and the checks a receiver
//! makes before anything in it is applied.
//!
//! A frame wraps the compact polygon message of [`ccg_reduce::message`]
//! (the paper's `6 n_transmit − 4` numbers, unchanged) with what the receivers
//! need to know that the frame is meant for them, and with the
//! synchronization data of the fleet's [`SyncMode`]:
//!
//! * **paper mode** ([`SyncMode::Lossless`]): a 4-byte digest of the sender's
//!   controller state `(x̂_k, u_{k−1})`. Every receiver compares it with its
//!   own; a mismatch shows, within one TDMA round, that the lossless
//!   assumption of [RS, Sec. 2.3] has been broken somewhere.
//! * **loss-tolerant mode** ([`SyncMode::LossTolerant`]): the sender's
//!   controller state `(x̂_k, u_k)` in f32, which every receiver adopts (so all
//!   receivers of a frame leave the slot bit-identical with its sender), and the
//!   inputs the sender's own vehicle applied in the last slots, which turn the
//!   receivers' input intervals for that vehicle back into points.
//!
//! The byte layout is documented in `docs/frame.md`; every multi-byte field
//! is little-endian.
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 1 | magic `0xCF` ([`FRAME_MAGIC`]) |
//! | 1 | 1 | frame version `1` ([`FRAME_VERSION`]) |
//! | 2 | 1 | mode: `0` paper, `1` loss-tolerant |
//! | 3 | 1 | sender (0-based vehicle index) |
//! | 4 | 4 | slot `k` (`u32`) |
//! | 8 | 4 | fleet fingerprint (`u32`, [`fingerprint`]) |
//! | 12 | 2 | polygon message length `L` (`u16`) |
//! | 14 | L | polygon message ([`ccg_reduce::message`], with its own CRC) |
//! | 14 + L | … | sync section (below) |
//! | end − 4 | 4 | CRC-32 (IEEE) of every preceding byte |
//!
//! Sync section, paper mode: the digest (`u32`). Loss-tolerant mode: `N`
//! (`u8`), flags (`u8`, bit 0: authoritative), `x̂_k` as `2N` f32, `u_k` as `2N` f32, the history length `h`
//! (`u8`), then the sender's own applied inputs at slots `k − h, …, k − 1`,
//! `2h` f32.

use ccg_reduce::message;
use ccg_reduce::planar::Polygon;
use thiserror::Error;

use crate::config::{FleetConfig, SyncMode};

/// First byte of every frame.
pub const FRAME_MAGIC: u8 = 0xCF;
/// The frame layout this module writes and reads.
pub const FRAME_VERSION: u8 = 1;
/// Bytes before the polygon message.
pub const FRAME_HEADER_BYTES: usize = 14;
/// Bytes of the trailing CRC-32.
pub const FRAME_CRC_BYTES: usize = 4;

/// Why a received frame was not applied. Nothing of a rejected frame reaches
/// the node's sets or its controller.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum RejectReason {
    /// Fewer bytes than the layout needs, or more than it describes.
    #[error("frame has a wrong length: {0}")]
    Length(String),
    /// Not a frame of this layout (magic byte or version).
    #[error("not a frame of this layout: {0}")]
    Header(String),
    /// The CRC-32 does not match: corrupted in transit.
    #[error("checksum mismatch: computed {computed:#010x}, carried {carried:#010x}")]
    Checksum {
        /// CRC-32 of the received bytes.
        computed: u32,
        /// CRC-32 the frame carried.
        carried: u32,
    },
    /// The fingerprint is not this fleet's: another fleet, or another
    /// configuration of this one.
    #[error("frame of another fleet or configuration (fingerprint {got:#010x}, ours {ours:#010x})")]
    OtherFleet {
        /// This node's fingerprint.
        ours: u32,
        /// The frame's.
        got: u32,
    },
    /// The frame is of the other synchronization mode.
    #[error("frame of the other synchronization mode")]
    Mode,
    /// The sender does not own the slot the frame claims.
    #[error("vehicle {got} sent in the slot of vehicle {expected}")]
    WrongSender {
        /// The slot's broadcaster.
        expected: usize,
        /// The frame's sender.
        got: usize,
    },
    /// The frame is from an earlier slot (a late or replayed frame).
    #[error("stale frame of slot {got} in slot {now}")]
    Stale {
        /// The frame's slot.
        got: u64,
        /// The receiver's slot.
        now: u64,
    },
    /// The frame claims a slot that has not started.
    #[error("frame of future slot {got} in slot {now}")]
    Future {
        /// The frame's slot.
        got: u64,
        /// The receiver's slot.
        now: u64,
    },
    /// The polygon message or the sync section is ill-formed.
    #[error("malformed content: {0}")]
    Malformed(String),
}

/// The synchronization data carried by a frame.
#[derive(Debug, Clone, PartialEq)]
pub enum SyncData {
    /// Paper mode: digest of the sender's `(x̂_k, u_{k−1})`.
    Digest(u32),
    /// Loss-tolerant mode.
    State {
        /// Whether receivers adopt the state (a node that has just joined is
        /// not authoritative until it has adopted a state itself).
        authoritative: bool,
        /// The sender's `x̂_k`, exactly as every receiver adopts it.
        x_hat: Vec<[f64; 2]>,
        /// The sender's inputs `u_k` of every vehicle (its own is what its
        /// vehicle applies next).
        inputs: Vec<[f64; 2]>,
        /// The sender's own applied inputs at slots `k − h, …, k − 1`, oldest first.
        history: Vec<[f64; 2]>,
    },
}

/// A decoded, checked frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The sender (0-based).
    pub sender: usize,
    /// The slot it was sent in.
    pub k: u64,
    /// The sender's polygon `X^send`.
    pub polygon: Polygon,
    /// Synchronization data.
    pub sync: SyncData,
}

/// CRC-32 (IEEE 802.3), the checksum every frame ends with.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut h = crc32fast::Hasher::new();
    h.update(bytes);
    h.finalize()
}

/// FNV-1a over 64-bit words, folded to 32 bits: the digest of a controller
/// state. Equal states give equal digests; any difference in any bit changes
/// the digest with probability `1 − 2⁻³²`.
fn fnv1a(words: impl Iterator<Item = u64>) -> u32 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for w in words {
        for byte in w.to_le_bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    (h ^ (h >> 32)) as u32
}

/// Digest of a controller state `(x̂, u)`, bit for bit.
pub fn state_digest(x_hat: &[[f64; 2]], inputs: &[[f64; 2]]) -> u32 {
    fnv1a(x_hat.iter().chain(inputs).flatten().map(|v| v.to_bits()))
}

/// The fleet fingerprint: a digest of every field of the configuration (and of
/// the frame version), so that nodes configured differently, or of another
/// fleet (`fleet_id`), never apply each other's frames.
pub fn fingerprint(config: &FleetConfig) -> u32 {
    let mut words: Vec<u64> = vec![u64::from(FRAME_VERSION), config.fleet_id];
    words.extend(config.canonical_words());
    fnv1a(words.into_iter())
}

fn push_f32(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&(v as f32).to_le_bytes());
}

/// Encodes a frame. Values in [`SyncData::State`] are written as f32: the
/// sender must hold them already rounded to f32 (see [`round_f32`]) for the
/// receivers to adopt exactly its state.
pub fn encode(
    config: &FleetConfig,
    sender: usize,
    k: u64,
    polygon_bytes: &[u8],
    sync: &SyncData,
) -> Vec<u8> {
    let mut out = Vec::with_capacity(FRAME_HEADER_BYTES + polygon_bytes.len() + 64);
    out.push(FRAME_MAGIC);
    out.push(FRAME_VERSION);
    out.push(match config.sync {
        SyncMode::Lossless => 0,
        SyncMode::LossTolerant { .. } => 1,
    });
    out.push(sender.min(255) as u8);
    out.extend_from_slice(&(k.min(u64::from(u32::MAX)) as u32).to_le_bytes());
    out.extend_from_slice(&fingerprint(config).to_le_bytes());
    out.extend_from_slice(&(polygon_bytes.len().min(usize::from(u16::MAX)) as u16).to_le_bytes());
    out.extend_from_slice(polygon_bytes);
    match sync {
        SyncData::Digest(d) => out.extend_from_slice(&d.to_le_bytes()),
        SyncData::State {
            authoritative,
            x_hat,
            inputs,
            history,
        } => {
            out.push(x_hat.len().min(255) as u8);
            out.push(u8::from(*authoritative));
            for v in x_hat.iter().chain(inputs.iter()).flatten() {
                push_f32(&mut out, *v);
            }
            out.push(history.len().min(255) as u8);
            for v in history.iter().flatten() {
                push_f32(&mut out, *v);
            }
        }
    }
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Rounds to the nearest f32 (the values a loss-tolerant frame carries).
pub fn round_f32(v: f64) -> f64 {
    f64::from(v as f32)
}

/// A cursor over the received bytes that never reads past the end.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], RejectReason> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| {
            RejectReason::Length(format!(
                "needs {} bytes at offset {}, has {}",
                n,
                self.at,
                self.bytes.len()
            ))
        })?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, RejectReason> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, RejectReason> {
        let b = self.take(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }
    fn u32(&mut self) -> Result<u32, RejectReason> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn f32_pairs(&mut self, n: usize) -> Result<Vec<[f64; 2]>, RejectReason> {
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let mut p = [0.0; 2];
            for v in &mut p {
                let b = self.take(4)?;
                let x = f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]));
                if !x.is_finite() {
                    return Err(RejectReason::Malformed(
                        "a NaN or infinite state value".into(),
                    ));
                }
                *v = x;
            }
            out.push(p);
        }
        Ok(out)
    }
}

/// Decodes and checks a frame received in slot `now` by a node of `config`.
/// Never panics.
///
/// # Errors
/// The [`RejectReason`] of the first check that fails, in this order: length
/// and header, checksum, fleet fingerprint, mode, slot (stale or future),
/// sender (must be `broadcaster(k)`), content.
pub fn decode(config: &FleetConfig, now: u64, bytes: &[u8]) -> Result<Frame, RejectReason> {
    if bytes.len() < FRAME_HEADER_BYTES + FRAME_CRC_BYTES {
        return Err(RejectReason::Length(format!(
            "{} bytes, a frame has at least {}",
            bytes.len(),
            FRAME_HEADER_BYTES + FRAME_CRC_BYTES
        )));
    }
    if bytes[0] != FRAME_MAGIC || bytes[1] != FRAME_VERSION {
        return Err(RejectReason::Header(format!(
            "magic {:#04x} version {}, expected {FRAME_MAGIC:#04x} version {FRAME_VERSION}",
            bytes[0], bytes[1]
        )));
    }
    let (body, tail) = bytes.split_at(bytes.len() - FRAME_CRC_BYTES);
    let carried = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    let computed = crc32(body);
    if carried != computed {
        return Err(RejectReason::Checksum { computed, carried });
    }
    let mut r = Reader { bytes: body, at: 2 };
    let mode = r.u8()?;
    let sender = usize::from(r.u8()?);
    let k = u64::from(r.u32()?);
    let got = r.u32()?;
    let ours = fingerprint(config);
    if got != ours {
        return Err(RejectReason::OtherFleet { ours, got });
    }
    let lossless = matches!(config.sync, SyncMode::Lossless);
    if (mode == 0) != lossless || mode > 1 {
        return Err(RejectReason::Mode);
    }
    if k < now {
        return Err(RejectReason::Stale { got: k, now });
    }
    if k > now {
        return Err(RejectReason::Future { got: k, now });
    }
    let expected = crate::tdma::broadcaster(k, config.n_vehicles);
    if sender != expected {
        return Err(RejectReason::WrongSender {
            expected,
            got: sender,
        });
    }
    let len = usize::from(r.u16()?);
    let polygon =
        message::decode(r.take(len)?).map_err(|e| RejectReason::Malformed(e.to_string()))?;
    let n = config.n_vehicles;
    let sync = if lossless {
        SyncData::Digest(r.u32()?)
    } else {
        let count = usize::from(r.u8()?);
        if count != n {
            return Err(RejectReason::Malformed(format!(
                "state of {count} vehicles, the fleet has {n}"
            )));
        }
        let authoritative = match r.u8()? {
            0 => false,
            1 => true,
            other => return Err(RejectReason::Malformed(format!("flags byte {other}"))),
        };
        let x_hat = r.f32_pairs(n)?;
        let inputs = r.f32_pairs(n)?;
        let h = usize::from(r.u8()?);
        let history = r.f32_pairs(h)?;
        SyncData::State {
            authoritative,
            x_hat,
            inputs,
            history,
        }
    };
    if r.at != body.len() {
        return Err(RejectReason::Length(format!(
            "{} bytes after the content",
            body.len() - r.at
        )));
    }
    Ok(Frame {
        sender,
        k,
        polygon,
        sync,
    })
}

/// Bytes of a frame: header, polygon message, sync section and CRC, for a
/// polygon message of `polygon_bytes` bytes.
pub fn frame_bytes(config: &FleetConfig, polygon_bytes: usize) -> usize {
    let n = config.n_vehicles;
    let sync = match config.sync {
        SyncMode::Lossless => 4,
        SyncMode::LossTolerant { input_history, .. } => 2 + 16 * n + 1 + 8 * input_history,
    };
    FRAME_HEADER_BYTES + polygon_bytes + sync + FRAME_CRC_BYTES
}
