//! The frame a node broadcasts in its TDMA slot, and the checks a receiver
//! makes before anything in it is applied.
//!
//! A frame wraps the compact polygon message of [`ccg_reduce::message`]
//! (the paper's `6 n_transmit − 4` numbers, unchanged) with what the receivers
//! need to know that the frame is meant for them, the synchronization data of
//! the fleet's [`SyncMode`], and a 64-bit tag ([`crate::auth`]) that binds all
//! of it to the fleet key, the mission and the configuration:
//!
//! * **paper mode** ([`SyncMode::Lossless`]): a 4-byte digest of the sender's
//!   controller state `(x̂_k, u_{k−1})`. Every receiver compares it with its
//!   own; a mismatch shows, within one TDMA round, that the lossless
//!   assumption of [RS, Sec. 2.3] has been broken somewhere.
//! * **loss-tolerant mode** ([`SyncMode::LossTolerant`]): the sender's
//!   controller state `(x̂_k, u_k)` in f32 (fixed point in compact frames,
//!   [`ControlGrid`]), which every receiver adopts (so all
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
//! | 1 | 1 | frame version `2` ([`FRAME_VERSION`]) |
//! | 2 | 1 | mode: `0` paper, `1` loss-tolerant |
//! | 3 | 1 | sender (0-based vehicle index) |
//! | 4 | 4 | slot `k` (`u32`) |
//! | 8 | 2 | polygon message length `L` (`u16`) |
//! | 10 | L | polygon message ([`ccg_reduce::message`], with its own CRC) |
//! | 10 + L | … | sync section (below) |
//! | end − 8 | 8 | tag ([`crate::auth::FrameAuth::tag`], [`Domain::Frame`]) of every preceding byte |
//!
//! Sync section, paper mode: the digest (`u32`). Loss-tolerant mode: `N`
//! (`u8`), flags (`u8`, bit 0: authoritative), `x̂_k` as `2N` f32, `u_k` as `2N` f32, the history length `h`
//! (`u8`), then the sender's own applied inputs at slots `k − h, …, k − 1`,
//! `2h` f32.
//!
//! A configuration of [`Precision::Compact`] writes and reads **version 3**
//! instead (`compact` below; 55 B in the paper mode and 116 B loss-tolerant at
//! `N = 4`, `n_transmit = 4`): the low 16 bits of the slot in the clear and
//! the whole slot as associated data of the tag ([`full_slot`]), the compact
//! polygon message (no CRC of its own, no length field), and the controller
//! state in fixed point ([`ControlGrid`]). Authentication and the order of
//! the checks are those of version 2.
//!
//! # What a receiver checks, and in which order
//! 1. **Length** against the largest frame the configuration allows
//!    ([`max_frame_bytes`]), before a single byte is hashed: a frame of any
//!    other size costs one comparison.
//! 2. **Magic and version**.
//! 3. **The tag**, in constant time. Nothing of a frame whose tag fails counts
//!    for anything, so a forged frame never displaces the genuine one.
//! 4. **Mode, slot and sender**: the slot must be the receiver's (a replay of
//!    an earlier slot of the same mission is stale) and the sender its
//!    broadcaster.
//! 5. **Content against the configuration** ([`ContentLimits`]): precision
//!    and side count of the polygon, `N`, history length, every value finite
//!    and within the limiter's and the operating bounds.
//!
//! A frame that passes them all is what a holder of the fleet key sent in
//! this slot of this mission, and describes nothing the configuration rules
//! out.

use ccg_reduce::message::{self, Precision};
use ccg_reduce::planar::Polygon;
use thiserror::Error;

use crate::auth::{Domain, FrameAuth, TAG_BYTES};
use crate::config::{FleetConfig, SyncMode};

mod compact;
mod grid;
mod limits;

pub use compact::{COMPACT_FRAME_HEADER_BYTES, COMPACT_FRAME_VERSION, full_slot};
pub use grid::{ControlGrid, INPUT_COUNT_MAX, POSITION_COUNT_MAX, POSITION_STEP};
pub use limits::ContentLimits;

/// First byte of every frame.
pub const FRAME_MAGIC: u8 = 0xCF;
/// The frame layout this module writes and reads.
pub const FRAME_VERSION: u8 = 2;
/// Bytes before the polygon message.
pub const FRAME_HEADER_BYTES: usize = 10;
/// Bytes of the trailing tag.
pub const FRAME_TAG_BYTES: usize = TAG_BYTES;

/// The largest position coordinate `[m]` a frame may carry when the
/// configuration names no operating area: far beyond any fleet, and far below
/// where the f32 grid (`2⁻²⁴` relative) or the set algebra lose meaning.
pub const POSITION_LIMIT: f64 = 1e9;

/// Why a received frame was not applied. Nothing of a rejected frame reaches
/// the node's sets or its controller.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum RejectReason {
    /// Fewer bytes than the layout needs, or more than it describes or the
    /// configuration allows.
    #[error("frame has a wrong length: {0}")]
    Length(String),
    /// Not a frame of this layout (magic byte or version).
    #[error("not a frame of this layout: {0}")]
    Header(String),
    /// The tag does not verify: forged, corrupted in transit, or sent under
    /// another fleet key, mission or configuration.
    #[error("tag does not verify under this fleet's key, mission and configuration")]
    Authentication,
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
    /// Well-formed content that the configuration rules out (side count,
    /// precision, a value beyond the limiter or the operating bounds).
    #[error("content outside the configuration: {0}")]
    OutOfBounds(String),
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

impl SyncData {
    /// Equal bit for bit (`PartialEq` on f64 would take `0.0 == −0.0`).
    fn same_bits(&self, other: &SyncData) -> bool {
        let bits =
            |v: &[[f64; 2]]| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        match (self, other) {
            (SyncData::Digest(a), SyncData::Digest(b)) => a == b,
            (
                SyncData::State {
                    authoritative: a0,
                    x_hat: a1,
                    inputs: a2,
                    history: a3,
                },
                SyncData::State {
                    authoritative: b0,
                    x_hat: b1,
                    inputs: b2,
                    history: b3,
                },
            ) => a0 == b0 && bits(a1) == bits(b1) && bits(a2) == bits(b2) && bits(a3) == bits(b3),
            _ => false,
        }
    }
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

/// FNV-1a over 64-bit words, folded to 32 bits: the digest of a controller
/// state. Equal states give equal digests; any difference in any bit changes
/// the digest with probability `1 − 2⁻³²`. A check of *agreement* between
/// honest nodes, not of authenticity (that is the tag's job).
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

fn push_f32(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&(v as f32).to_le_bytes());
}

/// Encodes and tags a frame. Values in [`SyncData::State`] are written as
/// f32, or on the compact grid for a configuration of
/// [`Precision::Compact`] ([`ControlGrid`]): the sender must hold them
/// already rounded so ([`ControlGrid::round_inputs`],
/// [`ControlGrid::round_positions`] against its polygon's centre, which a
/// compact frame's `x̂` of the sender must equal) for the receivers to adopt
/// exactly its state.
pub fn encode(
    auth: &FrameAuth,
    config: &FleetConfig,
    sender: usize,
    k: u64,
    polygon_bytes: &[u8],
    sync: &SyncData,
) -> Vec<u8> {
    if config.precision == Precision::Compact {
        return compact::encode(auth, config, sender, k, polygon_bytes, sync);
    }
    let mut out = Vec::with_capacity(FRAME_HEADER_BYTES + polygon_bytes.len() + 64);
    out.push(FRAME_MAGIC);
    out.push(FRAME_VERSION);
    out.push(match config.sync {
        SyncMode::Lossless => 0,
        SyncMode::LossTolerant { .. } => 1,
    });
    out.push(sender.min(255) as u8);
    out.extend_from_slice(&(k.min(u64::from(u32::MAX)) as u32).to_le_bytes());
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
    let tag = auth.tag(Domain::Frame, &out);
    out.extend_from_slice(&tag);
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
    /// Little-endian two's complement integers of `width` bytes (≤ 4), `n` pairs.
    fn int_pairs(&mut self, n: usize, width: usize) -> Result<Vec<[i32; 2]>, RejectReason> {
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let mut p = [0; 2];
            for v in &mut p {
                let b = self.take(width)?;
                let mut word = [0u8; 4];
                word[..width].copy_from_slice(b);
                // Sign-extend from the top bit of the field.
                let shift = 32 - 8 * width as u32;
                *v = (i32::from_le_bytes(word) << shift) >> shift;
            }
            out.push(p);
        }
        Ok(out)
    }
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

/// Decodes and checks a frame received in slot `now` by a node of `config`
/// holding `auth`. Never panics; the work is bounded by
/// [`max_frame_bytes`] whatever arrives.
///
/// # Errors
/// The [`RejectReason`] of the first check that fails, in the order of the
/// [module documentation](self).
pub fn decode(
    auth: &FrameAuth,
    config: &FleetConfig,
    now: u64,
    bytes: &[u8],
) -> Result<Frame, RejectReason> {
    let compact = config.precision == Precision::Compact;
    let (version, header) = if compact {
        (COMPACT_FRAME_VERSION, COMPACT_FRAME_HEADER_BYTES)
    } else {
        (FRAME_VERSION, FRAME_HEADER_BYTES)
    };
    let min = header + FRAME_TAG_BYTES;
    let max = max_frame_bytes(config);
    if bytes.len() < min || bytes.len() > max {
        return Err(RejectReason::Length(format!(
            "{} bytes, a frame of this configuration has {min} to {max}",
            bytes.len(),
        )));
    }
    if bytes[0] != FRAME_MAGIC || bytes[1] != version {
        return Err(RejectReason::Header(format!(
            "magic {:#04x} version {}, expected {FRAME_MAGIC:#04x} version {version}",
            bytes[0], bytes[1]
        )));
    }
    let (body, tag) = bytes.split_at(bytes.len() - FRAME_TAG_BYTES);
    if compact {
        return compact::decode_body(auth, config, now, body, tag);
    }
    if !auth.verify(Domain::Frame, body, tag) {
        return Err(RejectReason::Authentication);
    }
    let mut r = Reader { bytes: body, at: 2 };
    let mode = r.u8()?;
    let sender = usize::from(r.u8()?);
    let k = u64::from(r.u32()?);
    check_route(config, now, mode, sender, k)?;
    let limits = ContentLimits::of(config);
    let len = usize::from(r.u16()?);
    let polygon = read_polygon(&limits, r.take(len)?)?;
    let n = config.n_vehicles;
    let sync = match state_head(&mut r, config)? {
        None => SyncData::Digest(r.u32()?),
        Some(authoritative) => {
            let x_hat = r.f32_pairs(n)?;
            let inputs = r.f32_pairs(n)?;
            let h = history_len(&mut r, &limits)?;
            let history = r.f32_pairs(h)?;
            SyncData::State {
                authoritative,
                x_hat,
                inputs,
                history,
            }
        }
    };
    finish(&r, &limits, sender, k, polygon, sync)
}

/// Step 4 once the tag has verified: the mode, the slot and the sender.
fn check_route(
    config: &FleetConfig,
    now: u64,
    mode: u8,
    sender: usize,
    k: u64,
) -> Result<(), RejectReason> {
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
    Ok(())
}

/// The polygon message: the configured precision, then its own checks, then
/// the content limits.
fn read_polygon(limits: &ContentLimits, polygon_bytes: &[u8]) -> Result<Polygon, RejectReason> {
    if let Some(&p) = polygon_bytes.get(2)
        && usize::from(p) != limits.precision_bytes
    {
        return Err(RejectReason::OutOfBounds(format!(
            "a polygon of precision byte {p}, the configuration sends precision byte {}",
            limits.precision_bytes
        )));
    }
    let polygon =
        message::decode(polygon_bytes).map_err(|e| RejectReason::Malformed(e.to_string()))?;
    limits.check_polygon(&polygon)?;
    Ok(polygon)
}

/// The start of the sync section: `None` in the paper mode; the fleet size
/// (checked) and the authoritative flag in the loss-tolerant mode.
fn state_head(r: &mut Reader<'_>, config: &FleetConfig) -> Result<Option<bool>, RejectReason> {
    if matches!(config.sync, SyncMode::Lossless) {
        return Ok(None);
    }
    let n = config.n_vehicles;
    let count = usize::from(r.u8()?);
    if count != n {
        return Err(RejectReason::Malformed(format!(
            "state of {count} vehicles, the fleet has {n}"
        )));
    }
    match r.u8()? {
        0 => Ok(Some(false)),
        1 => Ok(Some(true)),
        other => Err(RejectReason::Malformed(format!("flags byte {other}"))),
    }
}

/// The history length `h`, within the configuration's.
fn history_len(r: &mut Reader<'_>, limits: &ContentLimits) -> Result<usize, RejectReason> {
    let h = usize::from(r.u8()?);
    if h > limits.max_history {
        return Err(RejectReason::OutOfBounds(format!(
            "a history of {h} inputs, the configuration carries at most {}",
            limits.max_history
        )));
    }
    Ok(h)
}

/// No trailing bytes, the sync content within the limits: the frame.
fn finish(
    r: &Reader<'_>,
    limits: &ContentLimits,
    sender: usize,
    k: u64,
    polygon: Polygon,
    sync: SyncData,
) -> Result<Frame, RejectReason> {
    if r.at != r.bytes.len() {
        return Err(RejectReason::Length(format!(
            "{} bytes after the content",
            r.bytes.len() - r.at
        )));
    }
    limits.check_sync(&sync)?;
    Ok(Frame {
        sender,
        k,
        polygon,
        sync,
    })
}

/// Why a sender withheld its own frame ([`check_own`]).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum SelfCheckError {
    /// The frame does not pass the receivers' checks.
    #[error("the frame would be rejected: {0}")]
    Rejected(RejectReason),
    /// The frame decodes to something other than the sender's state and set.
    #[error("the frame does not carry the sender's state bit for bit: {0}")]
    Differs(&'static str),
}

/// The sender's check of its own frame: it decodes `bytes` as a receiver of
/// slot `k` would and compares the result with what it meant to send,
/// bit for bit. A frame corrupted between the state and the radio (a flipped
/// bit in memory before the tag was computed) is caught here, since the tag
/// alone would vouch for it.
///
/// # Errors
/// [`SelfCheckError`] saying what did not match.
pub fn check_own(
    auth: &FrameAuth,
    config: &FleetConfig,
    bytes: &[u8],
    meant: &Frame,
) -> Result<(), SelfCheckError> {
    let got = decode(auth, config, meant.k, bytes).map_err(SelfCheckError::Rejected)?;
    if got.sender != meant.sender || got.k != meant.k {
        return Err(SelfCheckError::Differs("sender or slot"));
    }
    let precision = config.precision;
    if message::encode(&got.polygon, precision) != message::encode(&meant.polygon, precision) {
        return Err(SelfCheckError::Differs("polygon"));
    }
    if !got.sync.same_bits(&meant.sync) {
        return Err(SelfCheckError::Differs("synchronization data"));
    }
    Ok(())
}

/// Bytes of a frame: header, polygon message, sync section and tag, for a
/// polygon message of `polygon_bytes` bytes and the longest history:
/// `10 + L + 4 + 8` in the paper mode and `10 + L + (3 + 16N + 8h) + 8`
/// loss-tolerant; compact (version 3), `6 + L + 4 + 8` and
/// `6 + L + (3 + 6(N − 1) + 4N + 4h) + 8`.
pub fn frame_bytes(config: &FleetConfig, polygon_bytes: usize) -> usize {
    let n = config.n_vehicles;
    let compact = config.precision == Precision::Compact;
    let sync = match config.sync {
        SyncMode::Lossless => 4,
        SyncMode::LossTolerant { input_history } if compact => {
            3 + 6 * n.saturating_sub(1) + 4 * n + 4 * input_history
        }
        SyncMode::LossTolerant { input_history } => 2 + 16 * n + 1 + 8 * input_history,
    };
    let header = if compact {
        COMPACT_FRAME_HEADER_BYTES
    } else {
        FRAME_HEADER_BYTES
    };
    header + polygon_bytes + sync + FRAME_TAG_BYTES
}

/// The largest frame a node of `config` sends or accepts: a polygon of
/// `2 n_transmit − 2` sides at the configured precision and the longest
/// history. Anything longer is refused before it is hashed.
pub fn max_frame_bytes(config: &FleetConfig) -> usize {
    frame_bytes(
        config,
        message::message_bytes(config.n_transmit, config.precision),
    )
}
