//! The world as one participant of a clocked mission (`--start-at`).
//!
//! Every vehicle runs its slots by its own clock ([`crate::vehicle::clock`]);
//! the world runs the same slots by its clock from the same `t₀`, and no
//! vehicle waits for it. Per slot `k` it
//!
//! 1. moves the truth with each vehicle's last command
//!    (`coopnav/<fleet>/command/<vehicle>`, an
//!    [`ActuatorCommand`] of slot `k − 1` or earlier; a vehicle it has none
//!    from holds its last input, as in lock-step);
//! 2. draws the measurements and the link as the harness does and publishes
//!    each live vehicle's reading at the slot's start
//!    (`coopnav/<fleet>/sensor/<vehicle>`, a [`SensorReading`] stamped with
//!    the world's clock, carrying the link's draw on the slot's broadcast
//!    frame for that receiver);
//! 3. collects the vehicles' reports until the slot's end and checks the
//!    sets after the run, as in its real-time mode.
//!
//! Frames travel between the vehicles directly; the draw decides what a
//! receiver does with the broadcaster's frame (lost, late, a byte
//! flipped), so the simulated radio stays reproducible from the seed while
//! the arrival times are the network's.

use std::sync::mpsc;
use std::time::Instant;

use coopnav::Measurement;

use super::{World, WorldOptions};
use crate::control::Stream;
use crate::error::{Error, Result};
use crate::keys;
use crate::options::Resolved;
use crate::pki::Member;
use crate::transport::{self, Received};
use crate::vehicle::clock::instant_of;
use crate::vehicle::sensing::{ActuatorCommand, LinkDraw, SensorReading};
use crate::wire::Delivery;

/// The world's state as a participant.
#[derive(Debug, Clone, Default)]
pub(super) struct Participant {
    /// The last command of each vehicle.
    commands: Vec<Option<ActuatorCommand>>,
    /// Commands received and used (for the summary line).
    pub(super) received: u64,
}

/// What [`Participant::setup`] gives the world: its state as a
/// participant, the start of slot 1, and its subscriptions.
type Setup = (
    Option<Participant>,
    Option<Instant>,
    Vec<zenoh::pubsub::Subscriber<()>>,
);

impl Participant {
    /// The world's participant state for `opts.start_at_ms` (none without
    /// it; with it, `opts.realtime` is set), the start `t₀` as an
    /// `Instant`, and `subs` with the commands' subscription added.
    ///
    /// # Errors
    /// [`Error::Args`] for shadow observers; a Zenoh failure.
    pub(super) fn setup(
        opts: &mut WorldOptions,
        resolved: &Resolved,
        session: &zenoh::Session,
        tx: mpsc::Sender<Received>,
        mut subs: Vec<zenoh::pubsub::Subscriber<()>>,
    ) -> Result<Setup> {
        let Some(ms) = opts.start_at_ms else {
            return Ok((None, None, subs));
        };
        opts.realtime = true;
        if resolved.n_fleets() > 1 {
            return Err(Error::Args(
                "`--start-at`: a clocked mission runs the driving observer only (no shadow variants)"
                    .into(),
            ));
        }
        let fleet = resolved.fleet.fleet_id;
        subs.push(transport::subscribe(session, &keys::commands(fleet), tx)?);
        let t0_us = i64::try_from(ms)
            .ok()
            .and_then(|ms| ms.checked_mul(1000))
            .ok_or_else(|| Error::Args(format!("`--start-at {ms}`: out of range")))?;
        let p = Participant {
            commands: vec![None; resolved.fleet.n_vehicles],
            received: 0,
        };
        Ok((Some(p), Some(instant_of(t0_us)), subs))
    }
}

fn draw_of(d: Delivery) -> LinkDraw {
    match d {
        Delivery::OnTime => LinkDraw::OnTime,
        Delivery::Lost => LinkDraw::Lost,
        Delivery::Late => LinkDraw::Late,
        Delivery::Corrupted(at, mask) => LinkDraw::Corrupted {
            at: at as u64,
            mask,
        },
    }
}

impl World {
    /// A sealed command on `key` from vehicle `from`: kept if it is the
    /// vehicle's own, of a slot already run, and no older than the last.
    pub(super) fn command_in(&mut self, from: usize, bytes: &[u8]) {
        let k_now = self.k;
        let live = self.live.get(from).copied().unwrap_or(false);
        let Some(p) = self.participant.as_mut() else {
            return;
        };
        let Some(body) = self
            .opener
            .open(Stream::Input, Member::Vehicle(from), bytes)
        else {
            return;
        };
        let Ok(c) = ActuatorCommand::decode(body) else {
            return;
        };
        let finite = c.u.iter().all(|v| v.is_finite());
        let newer = p.commands[from].is_none_or(|last| c.k >= last.k);
        if c.vehicle == from && live && finite && c.k <= k_now && newer {
            p.commands[from] = Some(c);
            p.received += 1;
        }
    }

    /// The inputs the truth moves with in slot `k`: each vehicle's last
    /// command of slot `k − 1` or earlier, else `held`.
    pub(super) fn commanded(&self, k: u64, held: &[[f64; 2]]) -> Option<Vec<[f64; 2]>> {
        let p = self.participant.as_ref()?;
        Some(
            held.iter()
                .zip(&p.commands)
                .map(|(h, c)| c.filter(|c| c.k < k).map_or(*h, |c| c.u))
                .collect(),
        )
    }

    /// Publishes every live vehicle's reading of slot `k` (broadcaster
    /// `s`), with the link's draw for the receivers.
    pub(super) fn publish_readings(
        &mut self,
        k: u64,
        s: usize,
        measurements: &mut [Vec<Measurement>],
        deliveries: &[Delivery],
        want_set: bool,
    ) -> Result<()> {
        let fleet = self.setup().config.fleet_id;
        for i in (0..self.n()).filter(|&i| self.live[i]) {
            let link = (i != s && self.live[s]).then(|| draw_of(deliveries[i]));
            if link.is_some() {
                if deliveries[i] == Delivery::Lost {
                    self.summary.frames_lost += 1;
                } else {
                    self.summary.frames_delivered += 1;
                }
            }
            let reading = SensorReading {
                vehicle: i,
                k,
                stamp_us: crate::vehicle::clock::unix_now_us(),
                measurements: std::mem::take(&mut measurements[i]),
                want_set,
                link,
            };
            let body = reading.encode()?;
            let key = keys::sensor(fleet, i);
            let to = Some(Member::Vehicle(i));
            self.summary.sense_bytes += self.out.send(&key, Stream::Sense, to, &body)? as u64;
        }
        Ok(())
    }
}
