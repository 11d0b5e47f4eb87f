//! The frames one fleet's node of a vehicle receives: those on the fleet's
//! frame keys, held until the world's verdict names them.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use coopnav::FleetConfig;
use coopnav::auth::{Credentials, FrameAuth};
use coopnav::frame::RejectReason;
use coopnav_sim::Arrival;

use crate::error::{Error, Result};
use crate::keys;
use crate::transport::Received;
use crate::wire::{Delivery, FrameVerdict};

/// Is `bytes` an authentic frame of this fleet, mission and configuration
/// (so that only the link verdict may deliver it), as far as the node's own
/// checks tell? Anything else (not a frame, or a tag that does not verify)
/// goes to the node at once, which rejects it.
fn of_this_fleet(auth: &FrameAuth, config: &FleetConfig, k: u64, bytes: &[u8]) -> bool {
    !matches!(
        coopnav::frame::decode(auth, config, k, bytes),
        Err(RejectReason::Length(_) | RejectReason::Header(_) | RejectReason::Authentication)
    )
}

/// One observer fleet's frames at one vehicle.
pub(super) struct FrameInbox {
    config: FleetConfig,
    /// The fleet's frame keys (this mission, this configuration).
    auth: FrameAuth,
    vehicle: usize,
    rx: mpsc::Receiver<Received>,
    /// Frames received and not used yet: `(sender key, bytes)`.
    pending: Vec<(Option<usize>, Vec<u8>)>,
    /// Frames the link delivers one slot late.
    late: Vec<Vec<u8>>,
    /// CRCs of the frames this vehicle published (its own come back).
    own_crcs: Vec<u32>,
}

impl FrameInbox {
    pub(super) fn new(
        config: FleetConfig,
        credentials: &Credentials,
        vehicle: usize,
        rx: mpsc::Receiver<Received>,
    ) -> FrameInbox {
        FrameInbox {
            auth: FrameAuth::new(credentials, &config),
            config,
            vehicle,
            rx,
            pending: Vec::new(),
            late: Vec::new(),
            own_crcs: Vec::new(),
        }
    }

    /// Remembers the CRC of a frame this vehicle publishes.
    pub(super) fn published(&mut self, frame: &[u8]) {
        if let Some(c) = crate::wire::frame_crc(frame) {
            self.own_crcs.push(c);
            if self.own_crcs.len() > 64 {
                self.own_crcs.remove(0);
            }
        }
    }

    /// Moves every frame that arrived into `pending`, waiting at most until
    /// `until` for the first.
    fn take_frames(&mut self, until: Option<Instant>) -> Result<()> {
        if let Some(until) = until {
            crate::stop::check()?;
            // In steps, so that a signal is seen within one.
            let wait = until
                .saturating_duration_since(Instant::now())
                .min(crate::stop::POLL);
            match self.rx.recv_timeout(wait) {
                Ok(f) => self.keep(f),
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Zenoh("frame subscriber closed".into()));
                }
            }
        }
        while let Ok(f) = self.rx.try_recv() {
            self.keep(f);
        }
        Ok(())
    }

    fn keep(&mut self, f: Received) {
        let own = crate::wire::frame_crc(&f.bytes).is_some_and(|c| self.own_crcs.contains(&c));
        if !own {
            self.pending.push((keys::vehicle_of(&f.key), f.bytes));
        }
    }

    /// The frames of slot `k` for the node: those the link delivers late
    /// from the last slot, the broadcaster's per `verdict`, and anything on
    /// the fleet's keys that is not this fleet's.
    pub(super) fn frames_for(
        &mut self,
        k: u64,
        verdict: Option<FrameVerdict>,
        frame_timeout: Duration,
    ) -> Result<Vec<Vec<u8>>> {
        let mut received = std::mem::take(&mut self.late);
        if coopnav::broadcaster(k, self.config.n_vehicles) == self.vehicle {
            // As the harness: a frame late into the slot its receiver
            // broadcasts in is not delivered.
            received.clear();
        }
        self.take_frames(None)?;
        if let Some(v) = verdict.filter(|v| v.delivery != Delivery::Lost) {
            let deadline = Instant::now() + frame_timeout;
            // The broadcaster's frame the verdict names, and an authentic
            // one: a forged frame that copies the genuine one's last bytes
            // never takes its place (it goes to the node, which rejects it).
            loop {
                let (auth, config) = (&self.auth, &self.config);
                let found = self.pending.iter().position(|(from, b)| {
                    *from == Some(v.sender)
                        && crate::wire::frame_crc(b) == Some(v.crc)
                        && of_this_fleet(auth, config, k, b)
                });
                if let Some(pos) = found {
                    let (_, bytes) = self.pending.remove(pos);
                    // The one rule of what a verdict does to a frame.
                    match v.delivery.apply(&bytes) {
                        Arrival::Now(bytes) => received.push(bytes),
                        Arrival::NextSlot(bytes) => self.late.push(bytes),
                        Arrival::Never => {}
                    }
                    break;
                }
                if Instant::now() >= deadline {
                    crate::err!(
                        "vehicle {}: slot {k}: --frame-timeout {:?} elapsed: the frame of vehicle {} did not arrive",
                        self.vehicle,
                        frame_timeout,
                        v.sender
                    );
                    break;
                }
                self.take_frames(Some(deadline))?;
            }
        }
        // Not this fleet's: to the node, which rejects it. This fleet's
        // frames of this or earlier slots the link did not deliver: dropped.
        let (auth, config) = (&self.auth, &self.config);
        let mut keep = Vec::new();
        for (from, bytes) in std::mem::take(&mut self.pending) {
            if !of_this_fleet(auth, config, k, &bytes) {
                received.push(bytes);
            } else if matches!(
                coopnav::frame::decode(auth, config, k, &bytes),
                Err(RejectReason::Future { .. })
            ) {
                keep.push((from, bytes));
            }
        }
        self.pending = keep;
        Ok(received)
    }
}
