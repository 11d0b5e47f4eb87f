//! The compact frame (version 3), written for configurations of
//! [`Precision::Compact`](ccg_reduce::message::Precision::Compact): the
//! slot's low 16 bits in the clear and the whole slot under the tag, the
//! compact polygon message without a length field, and the controller
//! state in fixed point ([`ControlGrid`]). Layout in `docs/frame.md`.
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 1 | magic `0xCF` |
//! | 1 | 1 | frame version `3` ([`COMPACT_FRAME_VERSION`]) |
//! | 2 | 1 | mode: `0` paper, `1` loss-tolerant |
//! | 3 | 1 | sender |
//! | 4 | 2 | `k mod 2¹⁶` (`u16`) |
//! | 6 | L | compact polygon message (its length follows from its header) |
//! | 6 + L | … | sync section |
//! | end − 8 | 8 | tag of every preceding byte followed by `k` as a `u64` |
//!
//! Sync section, paper mode: the digest (`u32`). Loss-tolerant mode: `N`
//! (`u8`), flags (`u8`), `x̂_k` of every vehicle but the sender as `2(N − 1)`
//! 24-bit counts of 2⁻⁷ m relative to the polygon's centre (the sender's own
//! `x̂` *is* that centre), `u_k` as `2N` `i16` counts of the input step, the
//! history length `h` (`u8`) and the history as `2h` `i16` counts.
//!
//! # The slot under the tag
//! A receiver in slot `now` takes the frame's slot to be the `k ≡ k mod 2¹⁶`
//! nearest to `now` ([`full_slot`]) and checks the tag over the frame with
//! that `k` appended. A frame of slot `k` is therefore read as slot `k`
//! whenever `|k − now| < 2¹⁵` (and then rejected as stale or future unless
//! `k = now`), and fails the tag otherwise: replays of any earlier slot stay
//! rejected, with 4 bytes fewer on the air than version 2.

use ccg_reduce::message;

use super::grid::{self, ControlGrid};
use super::{
    ContentLimits, FRAME_MAGIC, Frame, Reader, RejectReason, SyncData, check_route, finish,
    history_len, read_polygon, state_head,
};
use crate::auth::{Domain, FrameAuth};
use crate::config::{FleetConfig, SyncMode};

/// The frame layout written for compact configurations (the table of
/// `docs/frame.md`, "Compact frames").
pub const COMPACT_FRAME_VERSION: u8 = 3;
/// Bytes before the polygon message in a compact frame.
pub const COMPACT_FRAME_HEADER_BYTES: usize = 6;

/// The slot `k ≡ low (mod 2¹⁶)` nearest to `now` (the earlier one of two
/// at equal distance; never below 0): how a receiver reads the 16 bits of
/// slot a compact frame carries. The tag covers the whole slot, so a frame
/// of slot `k` verifies only when read as `k`, which happens whenever
/// `|k − now| < 2¹⁵` (and it is then rejected as stale or future unless
/// `k = now`); older replays fail the tag.
pub fn full_slot(now: u64, low: u16) -> u64 {
    // now − k mod 2¹⁶, as a signed distance in [−2¹⁵, 2¹⁵).
    let back = i64::from((now as u16).wrapping_sub(low) as i16);
    if back == i64::from(i16::MIN) || back > 0 {
        // Earlier by `|back|`, unless that is before slot 0.
        let back = back.unsigned_abs();
        now.checked_sub(back).unwrap_or(now + (1 << 16) - back)
    } else {
        now + back.unsigned_abs()
    }
}

/// The bytes the tag covers: the frame before its tag, then `k` (`u64`).
fn tagged(body: &[u8], k: u64) -> Vec<u8> {
    let mut m = Vec::with_capacity(body.len() + 8);
    m.extend_from_slice(body);
    m.extend_from_slice(&k.to_le_bytes());
    m
}

fn push_count(out: &mut Vec<u8>, q: i32, width: usize) {
    out.extend_from_slice(&q.to_le_bytes()[..width]);
}

/// Writes and tags a compact frame (see [`super::encode`]).
pub(super) fn encode(
    auth: &FrameAuth,
    config: &FleetConfig,
    sender: usize,
    k: u64,
    polygon_bytes: &[u8],
    sync: &SyncData,
) -> Vec<u8> {
    let grid = ControlGrid::of(config);
    let mut out = Vec::with_capacity(COMPACT_FRAME_HEADER_BYTES + polygon_bytes.len() + 128);
    out.push(FRAME_MAGIC);
    out.push(COMPACT_FRAME_VERSION);
    out.push(match config.sync {
        SyncMode::Lossless => 0,
        SyncMode::LossTolerant { .. } => 1,
    });
    out.push(sender.min(255) as u8);
    out.extend_from_slice(&(k as u16).to_le_bytes());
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
            let reference = x_hat.get(sender).copied().unwrap_or([0.0; 2]);
            for (j, p) in x_hat.iter().enumerate() {
                if j != sender {
                    for a in 0..2 {
                        push_count(&mut out, grid::position_count(p[a], reference[a]), 3);
                    }
                }
            }
            for v in inputs.iter().flatten() {
                push_count(&mut out, grid.input_count(*v), 2);
            }
            out.push(history.len().min(255) as u8);
            for v in history.iter().flatten() {
                push_count(&mut out, grid.input_count(*v), 2);
            }
        }
    }
    let tag = auth.tag(Domain::Frame, &tagged(&out, k));
    out.extend_from_slice(&tag);
    out
}

/// Steps 3–5 for a compact frame whose length, magic and version passed.
pub(super) fn decode_body(
    auth: &FrameAuth,
    config: &FleetConfig,
    now: u64,
    body: &[u8],
    tag: &[u8],
) -> Result<Frame, RejectReason> {
    // The header is within `body`: the length check asked for it.
    let low = u16::from_le_bytes([body[4], body[5]]);
    let k = full_slot(now, low);
    if !auth.verify(Domain::Frame, &tagged(body, k), tag) {
        return Err(RejectReason::Authentication);
    }
    let mut r = Reader { bytes: body, at: 2 };
    let mode = r.u8()?;
    let sender = usize::from(r.u8()?);
    r.u16()?;
    check_route(config, now, mode, sender, k)?;
    let limits = ContentLimits::of(config);
    let rest = &body[r.at..];
    let len = message::encoded_len(rest).map_err(|e| RejectReason::Malformed(e.to_string()))?;
    let polygon = read_polygon(&limits, r.take(len)?)?;
    let n = config.n_vehicles;
    let grid = ControlGrid::of(config);
    let inputs_of = |q: Vec<[i32; 2]>| -> Vec<[f64; 2]> {
        q.iter()
            .map(|p| [grid.input_of_count(p[0]), grid.input_of_count(p[1])])
            .collect()
    };
    let sync = match state_head(&mut r, config)? {
        None => SyncData::Digest(r.u32()?),
        Some(authoritative) => {
            let c = polygon.center();
            let mut others = r.int_pairs(n - 1, 3)?.into_iter();
            // Every vehicle but the sender (which `check_route` put in 0..N).
            let x_hat = (0..n)
                .map(|j| {
                    if j == sender {
                        return c;
                    }
                    others.next().map_or(c, |q| {
                        [
                            grid::position_of_count(q[0], c[0]),
                            grid::position_of_count(q[1], c[1]),
                        ]
                    })
                })
                .collect();
            let inputs = inputs_of(r.int_pairs(n, 2)?);
            let h = history_len(&mut r, &limits)?;
            let history = inputs_of(r.int_pairs(h, 2)?);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_are_the_nearest_with_the_low_bits() {
        for now in [0u64, 5, 40_000, 65_535, 65_536, 1 << 40] {
            for k in now.saturating_sub(32_767)..=now + 32_767 {
                if k % 997 == 0 || k.abs_diff(now) < 3 || k.abs_diff(now) > 32_764 {
                    assert_eq!(full_slot(now, k as u16), k, "now {now}, k {k}");
                }
            }
        }
        // Half way, the earlier slot; never before 0.
        assert_eq!(
            full_slot(40_000, (40_000u64 - 32_768) as u16),
            40_000 - 32_768
        );
        assert_eq!(full_slot(3, 65_535), 65_535);
    }
}
