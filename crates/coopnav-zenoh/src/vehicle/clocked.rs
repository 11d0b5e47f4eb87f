//! The vehicle loop on a [`SlotClock`]: per slot, the reading of its
//! [`SensorSource`], the frames of its radio, the input to its
//! [`ActuatorSink`].
//!
//! [`Clocked`] is a [`SlotSource`] and a [`SlotSink`], so [`super::drive`]
//! runs it as it runs the world's ticks. Slot `k` (see [`super::clock`] for
//! the windows):
//!
//! 1. the clock yields the slot (a wall clock waits for `s_k`);
//! 2. the reading of slot `k`: the first one that names this vehicle and
//!    slot `k`, is in hand by the end of the sensing window and is stamped
//!    inside it ([`reading_in_window`]); readings of later slots are kept
//!    for their slot, of earlier slots dropped. None: the slot runs with no
//!    measurement;
//! 3. a receiver waits (until the end of the frame window) for an
//!    authentic frame of slot `k` from the slot's broadcaster; the
//!    simulated link's draw, when the reading carries one, is applied to
//!    it (lost, one slot late, a byte flipped). Frames of later slots are
//!    kept for their slot; anything on the frame keys that is not this
//!    fleet's goes to the node, which rejects it;
//! 4. the node answers; the frame goes out; the node settles; the input
//!    goes to the actuators, then the report out.
//!
//! # Soundness
//! Every item dropped (a missing, late, early, mis-stamped or wrong-slot
//! reading; a frame that is late or lost) removes a measurement or a
//! message from the node's update, and the node's set then is its
//! prediction intersected with fewer constraints: a superset of the set
//! with them, which contains the truth whenever the prior did. What the
//! node uses is what the configuration's noise bounds describe: a reading
//! of slot `k` stamped within the window (a real driver must choose noise
//! bounds that cover the vehicle's motion over the window `SENSE_FRACTION
//! · Δt + τ`; the simulated world's readings are of the slot's truth
//! exactly).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use coopnav::FleetConfig;
use coopnav::auth::{Credentials, FrameAuth};
use coopnav::frame::RejectReason;

use super::clock::{ManualTime, SlotClock, SlotTiming, reading_in_window};
use super::sensing::{ActuatorCommand, ActuatorSink, LinkDraw, SensorReading, SensorSource};
use super::{SlotSink, SlotSource};
use crate::error::{Error, Result};
use crate::wire::{SlotTick, VehicleReport};

/// Raw frames as they arrive: `(the sender of the key, bytes)`.
pub trait FrameRx {
    /// The next frame that arrives by UNIX time `until_us` (`None`: what
    /// has arrived already, without waiting).
    ///
    /// # Errors
    /// A transport failure, [`Error::Stopped`].
    fn recv(&mut self, until_us: Option<i64>) -> Result<Option<(Option<usize>, Vec<u8>)>>;
}

/// What happened to a vehicle's readings and frames, slot by slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ClockedStats {
    /// Slots run.
    pub slots: u64,
    /// Readings used.
    pub readings: u64,
    /// Slots that ran without a reading.
    pub without_reading: u64,
    /// Readings of an earlier slot (or of another vehicle) dropped.
    pub wrong_slot: u64,
    /// Readings of the slot stamped outside its window (clock offset
    /// beyond the tolerance) dropped.
    pub out_of_window: u64,
    /// Slots (as a receiver) whose broadcaster frame did not arrive within
    /// the frame window.
    pub frames_missed: u64,
    /// Broadcaster frames dropped by the simulated link's draw.
    pub frames_lost_by_draw: u64,
}

/// One fleet's frames at one vehicle, slot by slot.
pub struct SlotFrames<F: FrameRx> {
    config: FleetConfig,
    auth: FrameAuth,
    vehicle: usize,
    rx: F,
    /// Frames of slots not yet run.
    pending: Vec<(Option<usize>, Vec<u8>)>,
    /// The frame the link delivers one slot late.
    late: Vec<Vec<u8>>,
}

impl<F: FrameRx> SlotFrames<F> {
    /// The frames of `config`'s fleet at `vehicle`, from `rx`.
    pub fn new(config: FleetConfig, credentials: &Credentials, vehicle: usize, rx: F) -> Self {
        SlotFrames {
            auth: FrameAuth::new(credentials, &config),
            config,
            vehicle,
            rx,
            pending: Vec::new(),
            late: Vec::new(),
        }
    }

    /// Where the frames come from.
    pub fn source(&self) -> &F {
        &self.rx
    }

    /// The frames for the node in slot `k` (see the module docs); the
    /// bool says whether the broadcaster's frame arrived in time.
    ///
    /// # Errors
    /// As [`FrameRx::recv`].
    pub fn frames_for(
        &mut self,
        k: u64,
        draw: Option<LinkDraw>,
        until_us: Option<i64>,
    ) -> Result<(Vec<Vec<u8>>, bool)> {
        let s = coopnav::broadcaster(k, self.config.n_vehicles);
        let mut received = std::mem::take(&mut self.late);
        if s == self.vehicle {
            // As the harness: nothing late into the own slot.
            received.clear();
        }
        while let Some(f) = self.rx.recv(None)? {
            self.pending.push(f);
        }
        let mut found = s == self.vehicle;
        loop {
            let mut keep = Vec::new();
            for (from, mut bytes) in std::mem::take(&mut self.pending) {
                match coopnav::frame::decode(&self.auth, &self.config, k, &bytes) {
                    Ok(frame) if !found && frame.sender == s && from == Some(s) => {
                        found = true;
                        match draw {
                            None | Some(LinkDraw::OnTime) => received.push(bytes),
                            Some(LinkDraw::Lost) => {}
                            Some(LinkDraw::Late) => self.late.push(bytes),
                            Some(LinkDraw::Corrupted { at, mask }) => {
                                if !bytes.is_empty() {
                                    let i = usize::try_from(at % bytes.len() as u64).unwrap_or(0);
                                    bytes[i] ^= mask;
                                }
                                received.push(bytes);
                            }
                        }
                    }
                    Err(RejectReason::Future { .. }) => keep.push((from, bytes)),
                    // Not this fleet's: the node rejects it (and counts it).
                    Err(
                        RejectReason::Length(_)
                        | RejectReason::Header(_)
                        | RejectReason::Authentication,
                    ) => received.push(bytes),
                    // This fleet's, but not for this slot (stale, a
                    // duplicate, its own frame coming back): dropped.
                    _ => {}
                }
            }
            self.pending = keep;
            if found {
                break;
            }
            match self.rx.recv(Some(until_us.unwrap_or(i64::MAX)))? {
                Some(f) => self.pending.push(f),
                None => break,
            }
        }
        Ok((received, found))
    }
}

/// The outbound side of a clocked vehicle: frames and reports out
/// ([`SlotSink`]), and whether the mission was ended early.
pub trait Outbound: SlotSink {
    /// Whether the mission has been ended (without waiting).
    ///
    /// # Errors
    /// A transport failure.
    fn ended(&mut self) -> Result<bool> {
        Ok(false)
    }
}

/// The vehicle on a clock (see the module docs): one node, the driving
/// observer.
pub struct Clocked<C, S, A, F: FrameRx, O> {
    /// The clock.
    pub clock: C,
    /// The sensors.
    pub sensors: S,
    /// The actuators.
    pub actuators: A,
    /// The frames in.
    pub frames: SlotFrames<F>,
    /// Frames and reports out.
    pub out: O,
    vehicle: usize,
    next_k: u64,
    /// Readings of later slots, kept for their slot.
    ahead: BTreeMap<u64, SensorReading>,
    /// Everyone's inputs over slot 0 → 1 (a launch at the reference velocity).
    launch: Option<Vec<[f64; 2]>>,
    /// What happened so far.
    pub stats: ClockedStats,
    /// Whether the outbound side said the mission was ended
    /// ([`Outbound::ended`]) before the clock's last slot.
    pub ended: bool,
}

/// Whether a reading that arrived at `at_us` (the vehicle's clock) with
/// the stamp `stamp_us` (its producer's) was stamped no later than `τ`
/// after its arrival: a stamp further ahead says the producer's clock leads
/// the vehicle's by more than the tolerance (see [`super::clock`]).
fn stamped_in_time(t: &SlotTiming, at_us: i64, stamp_us: i64) -> bool {
    t.start_us.is_none() || stamp_us <= at_us.saturating_add(t.tolerance_us)
}

/// Readings kept ahead of their slot, at most (a flood of future slots
/// cannot grow the memory).
const AHEAD_SLOTS: u64 = 4;

impl<C: SlotClock, S: SensorSource, A: ActuatorSink, F: FrameRx, O: Outbound>
    Clocked<C, S, A, F, O>
{
    /// Vehicle `vehicle`, whose next slot is `first_k` (1 at the start, the
    /// slot after a join prior's), with the launch inputs `launch` (used in
    /// slot 1 only).
    pub fn new(
        vehicle: usize,
        first_k: u64,
        launch: Option<Vec<[f64; 2]>>,
        clock: C,
        sensors: S,
        actuators: A,
        frames: SlotFrames<F>,
        out: O,
    ) -> Self {
        Clocked {
            clock,
            sensors,
            actuators,
            frames,
            out,
            vehicle,
            next_k: first_k.max(1),
            ahead: BTreeMap::new(),
            launch,
            stats: ClockedStats::default(),
            ended: false,
        }
    }

    /// The reading of slot `t.k`, if one qualifies (module docs, step 2).
    fn reading(&mut self, t: &SlotTiming) -> Result<Option<SensorReading>> {
        let k = t.k;
        // Kept from earlier slots: this slot's, and drop the stale ones.
        let kept = self.ahead.remove(&k);
        let stale = self.ahead.range(..k).count() as u64;
        self.stats.wrong_slot += stale;
        self.ahead = self.ahead.split_off(&k);
        let mut next = kept;
        loop {
            let r = match next.take() {
                Some(r) => r,
                None => match self.sensors.poll(t.sense_by_us)? {
                    Some((at, r)) => {
                        if !stamped_in_time(t, at, r.stamp_us) {
                            self.stats.out_of_window += 1;
                            continue;
                        }
                        r
                    }
                    None => return Ok(None),
                },
            };
            if r.vehicle != self.vehicle || r.k < k {
                self.stats.wrong_slot += 1;
            } else if r.k > k {
                if r.k <= k + AHEAD_SLOTS {
                    self.ahead.insert(r.k, r);
                } else {
                    self.stats.wrong_slot += 1;
                }
            } else if reading_in_window(t, r.stamp_us) {
                return Ok(Some(r));
            } else {
                self.stats.out_of_window += 1;
            }
        }
    }
}

impl<C: SlotClock, S: SensorSource, A: ActuatorSink, F: FrameRx, O: Outbound> SlotSource
    for Clocked<C, S, A, F, O>
{
    fn next_slot(&mut self) -> Result<Option<Vec<SlotTick>>> {
        if self.out.ended()? {
            self.ended = true;
            return Ok(None);
        }
        let k = self.next_k;
        let Some(t) = self.clock.next_slot(k)? else {
            return Ok(None);
        };
        if t.k != k {
            return Err(Error::Protocol(format!(
                "the clock gave slot {} for {k}",
                t.k
            )));
        }
        self.next_k += 1;
        self.stats.slots += 1;
        let reading = self.reading(&t)?;
        let (measurements, want_set, draw) = match reading {
            Some(r) => {
                self.stats.readings += 1;
                (r.measurements, r.want_set, r.link)
            }
            None => {
                self.stats.without_reading += 1;
                (Vec::new(), false, None)
            }
        };
        let (received, found) = self.frames.frames_for(k, draw, t.frames_by_us)?;
        if !found {
            self.stats.frames_missed += 1;
        } else if draw == Some(LinkDraw::Lost) {
            self.stats.frames_lost_by_draw += 1;
        }
        Ok(Some(vec![SlotTick {
            k,
            measurements,
            received,
            want_set,
            applied_inputs: if k == 1 { self.launch.clone() } else { None },
        }]))
    }
}

impl<C: SlotClock, S: SensorSource, A: ActuatorSink, F: FrameRx, O: Outbound> SlotSink
    for Clocked<C, S, A, F, O>
{
    fn publish_frame(&mut self, fleet: usize, frame: Vec<u8>) -> Result<()> {
        self.out.publish_frame(fleet, frame)
    }
    fn answered(&mut self, k: u64, frame_crcs: Vec<Option<u32>>) -> Result<()> {
        self.out.answered(k, frame_crcs)
    }
    /// The input goes to the actuators first, then the report out: a
    /// world that takes the report as the end of the vehicle's slot has
    /// the command by then (both travel in order on one link).
    fn report(&mut self, report: VehicleReport) -> Result<()> {
        if report.fleet == 0 {
            self.actuators.apply(ActuatorCommand {
                vehicle: self.vehicle,
                k: report.k,
                stamp_us: self.clock.now_us(),
                u: report.input,
            })?;
        }
        self.out.report(report)
    }
    fn settled(&mut self, node: &coopnav::Node, input: [f64; 2]) -> Result<()> {
        self.out.settled(node, input)
    }
}

/// In-process frames for tests: frames queued with the time they arrive
/// on a [`ManualTime`]. Clones share the queue.
#[derive(Debug, Clone)]
pub struct QueuedFrames {
    time: ManualTime,
    queue: Arc<Mutex<Vec<QueuedFrame>>>,
}

/// A queued frame: when it arrives, from whom, its bytes.
type QueuedFrame = (i64, Option<usize>, Vec<u8>);

impl QueuedFrames {
    /// No frames yet, on `time`.
    pub fn new(time: ManualTime) -> QueuedFrames {
        QueuedFrames {
            time,
            queue: Arc::default(),
        }
    }
    /// Queues `bytes` from `from` to arrive at `arrive_us`.
    pub fn push(&self, arrive_us: i64, from: usize, bytes: Vec<u8>) {
        if let Ok(mut q) = self.queue.lock() {
            q.push((arrive_us, Some(from), bytes));
            q.sort_by_key(|e| e.0);
        }
    }
}

impl FrameRx for QueuedFrames {
    fn recv(&mut self, until_us: Option<i64>) -> Result<Option<(Option<usize>, Vec<u8>)>> {
        use super::clock::TimeBase;
        let mut q = self
            .queue
            .lock()
            .map_err(|_| Error::Protocol("frame queue poisoned".into()))?;
        let now = self.time.now_us();
        let by = until_us.unwrap_or(now).max(now);
        match q.first() {
            Some(&(at, _, _)) if at <= by => {
                self.time.advance_to(at);
                let (_, from, bytes) = q.remove(0);
                Ok(Some((from, bytes)))
            }
            _ => {
                self.time.advance_to(by);
                Ok(None)
            }
        }
    }
}
