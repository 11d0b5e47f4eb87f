//! What a run records: per observer ([`VariantRun`]), per vehicle
//! ([`TrackingSummary`]) and for the whole run ([`RunResult`]).

use coopnav::Variant;
use coopnav_sim::SimCounters;
use serde::Serialize;

use super::timing::{NodeTimes, Timing};
use crate::config::{Kind, LinkSection};

/// Certified area bounds of one own-position set `[m²]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AreaSample {
    /// Lower bound (inner polygon).
    pub inner: f64,
    /// Guaranteed upper bound (outer polygon).
    pub outer: f64,
    /// Support directions used.
    pub directions: usize,
}

/// A failed containment check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContainmentFailure {
    /// The slot.
    pub k: u64,
    /// The node (1-based).
    pub node: usize,
    /// `true`: the own position left the own-position set; `false`: the fleet
    /// state left the node's fleet set.
    pub own_position: bool,
}

/// A skipped update reported by a node (an assumption was broken).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultRecord {
    /// The slot.
    pub k: u64,
    /// The node (1-based).
    pub node: usize,
    /// `message`, `range_bearing` or `position`.
    pub source: &'static str,
    /// Whether emptiness was certified (`false`: only undecided).
    pub certified: bool,
}

/// What the link did to one observer's frames, and how its nodes kept (or
/// regained) synchronization; counted from the nodes' events and states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct LinkStats {
    /// Receiver-slots in which the broadcaster's frame arrived and was applied.
    pub delivered: usize,
    /// Receiver-slots in which no valid frame of the broadcaster arrived
    /// (lost, rejected or late: `MessageMissing`).
    pub missing: usize,
    /// Frames rejected (checksum, stale slot, …: `FrameRejected`).
    pub rejected: usize,
    /// Slots `k ≥ 1` after which all nodes held bit-identical `x̂` and inputs.
    pub synchronized_slots: usize,
    /// Slots in which the nodes' controller states differed while every node
    /// claimed to be synchronized (must stay 0).
    pub unreported_desync: usize,
    /// `Desynchronized` events (a node noticed it may be out of step).
    pub desync_events: usize,
    /// `Resynchronized` events (loss-tolerant mode: a node adopted a frame's
    /// state and is bit-identical with its sender again).
    pub resync_events: usize,
    /// `Replayed` events (loss-tolerant mode: logged slots re-run with
    /// confirmed inputs).
    pub replays: usize,
    /// Slots re-run by those replays.
    pub replayed_slots: usize,
    /// Frames broadcast.
    pub frames_sent: usize,
    /// Bytes of all frames broadcast.
    pub bytes_sent: usize,
}

impl LinkStats {
    /// Mean bytes per frame broadcast (`None` without frames).
    pub fn mean_frame_bytes(&self) -> Option<f64> {
        (self.frames_sent > 0).then(|| self.bytes_sent as f64 / self.frames_sent as f64)
    }
}

/// The world's counters of the driving observer ([`SimCounters`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct HarnessCounters {
    /// Frames delivered intact and on time (receiver-slots).
    pub delivered: usize,
    /// Frames lost by the link.
    pub lost: usize,
    /// Frames a receiver rejected (corrupted, late, …).
    pub rejected: usize,
    /// Slots where every node of the driving observer held the same state.
    pub synchronized_slots: usize,
    /// Slot-node pairs where the states differed while every node claimed to
    /// be synchronized (must stay 0).
    pub unreported_desync: usize,
}

impl From<SimCounters> for HarnessCounters {
    fn from(c: SimCounters) -> Self {
        HarnessCounters {
            delivered: c.delivered_messages,
            lost: c.lost_messages,
            rejected: c.rejected_messages,
            synchronized_slots: c.synchronized_slots,
            unreported_desync: c.unreported_desync,
        }
    }
}

/// The own-position sets of every node at one slot, as outer polygons.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordedSets {
    /// The slot.
    pub k: u64,
    /// One counter-clockwise polygon per vehicle (its own set on its own node).
    pub polygons: Vec<Vec<[f64; 2]>>,
}

/// Everything recorded for one observer variant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VariantRun {
    /// The variant.
    #[serde(serialize_with = "ser_variant")]
    pub variant: Variant,
    /// Whether this observer's inputs drove the vehicles.
    pub drives: bool,
    /// `areas[k][i]`: own-position set of vehicle `i` on node `i` after slot
    /// `k` (`k = 0` is `X_0`); `None` for slots skipped by `area.stride`.
    pub areas: Vec<Option<Vec<AreaSample>>>,
    /// Containment checks made.
    pub checks: usize,
    /// Checks that came out `Outside`.
    pub failures: Vec<ContainmentFailure>,
    /// Checks that came out `Undecided` (a point on the boundary; passed).
    pub undecided: usize,
    /// Whether `x̂` and the inputs were bit-identical on all nodes at every slot.
    pub synchronized: bool,
    /// Frames, synchronization and replays of this fleet.
    pub link: LinkStats,
    /// The first slot where they were not.
    pub first_desync: Option<u64>,
    /// Skipped updates.
    pub faults: Vec<FaultRecord>,
    /// Fleet-set reductions (`ord_red`) over all nodes.
    pub reductions: usize,
    /// Operations that failed and were replaced by a cruder sound step
    /// (`NodeEvent::Fallback`), over all nodes.
    pub fallbacks: usize,
    /// Vehicles re-acquired after repeated faults (`NodeEvent::Reacquired`).
    pub reacquisitions: usize,
    /// Largest fleet-set size seen on any node: generators.
    pub max_generators: usize,
    /// Largest fleet-set size seen on any node: constraints.
    pub max_constraints: usize,
    /// Bytes of the largest frame broadcast (`None` without communication);
    /// every frame has this size in the paper's mode.
    pub message_bytes: Option<usize>,
    /// The own-position polygons at the set figure's slot.
    pub sets: Option<RecordedSets>,
}

fn ser_variant<S: serde::Serializer>(v: &Variant, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(v.label())
}

impl VariantRun {
    /// An empty record of `variant` for a run of `steps` slots.
    pub fn new(variant: Variant, drives: bool, steps: u64) -> VariantRun {
        VariantRun {
            variant,
            drives,
            areas: Vec::with_capacity(steps as usize + 1),
            checks: 0,
            failures: Vec::new(),
            undecided: 0,
            synchronized: true,
            link: LinkStats::default(),
            first_desync: None,
            faults: Vec::new(),
            reductions: 0,
            fallbacks: 0,
            reacquisitions: 0,
            max_generators: 0,
            max_constraints: 0,
            message_bytes: None,
            sets: None,
        }
    }

    /// Records node `i`'s two containment checks of slot `k`: the true fleet
    /// state in its fleet set, and its own position in its own set.
    pub fn record_checks(
        &mut self,
        k: u64,
        i: usize,
        fleet_inside: ccg_core::Containment,
        own_inside: ccg_core::Containment,
    ) {
        for (inside, own_position) in [(fleet_inside, false), (own_inside, true)] {
            self.checks += 1;
            match inside {
                ccg_core::Containment::Outside => self.failures.push(ContainmentFailure {
                    k,
                    node: i + 1,
                    own_position,
                }),
                ccg_core::Containment::Undecided { .. } => self.undecided += 1,
                _ => {}
            }
        }
    }

    /// Containment as a fraction of checks passed (1 with no checks).
    pub fn containment_rate(&self) -> f64 {
        if self.checks == 0 {
            1.0
        } else {
            1.0 - self.failures.len() as f64 / self.checks as f64
        }
    }

    /// `(t, inner, outer)` of vehicle `i`'s own set, for slots with areas.
    pub fn area_series(&self, i: usize, dt: f64) -> Vec<(f64, f64, f64)> {
        self.areas
            .iter()
            .enumerate()
            .filter_map(|(k, a)| {
                let s = a.as_ref()?.get(i)?;
                Some((k as f64 * dt, s.inner, s.outer))
            })
            .collect()
    }
}

/// Tracking error of one vehicle against the observer's model (eq. 12).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackingSummary {
    /// `max_k ‖p_{k+1} − p_k − Δt u_k‖∞` `[m]`.
    pub max: f64,
    /// Mean of the same `[m]`.
    pub mean: f64,
    /// Slot `k` of the maximum.
    pub argmax: Option<usize>,
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    /// The experiment.
    pub kind: Kind,
    /// Its title.
    pub name: String,
    /// The seed used.
    pub seed: u64,
    /// Slots run.
    pub steps: u64,
    /// `Δt` `[s]`.
    pub dt: f64,
    /// Number of vehicles.
    pub n_vehicles: usize,
    /// The observer's disturbance bound `w_max` `[m]`.
    pub w_max: f64,
    /// `truth[k][i]`: true position of vehicle `i` at slot `k = 0..=steps`.
    pub truth: Vec<Vec<[f64; 2]>>,
    /// `inputs[k][i]`: input `u_k^i` applied over slot `k → k+1`.
    pub inputs: Vec<Vec<[f64; 2]>>,
    /// Per observer variant, the driving one first.
    pub variants: Vec<VariantRun>,
    /// Per vehicle.
    pub tracking: Vec<TrackingSummary>,
    /// The link model of the run.
    pub link: LinkSection,
    /// Whether the nodes ran the loss-tolerant mode (else the paper's).
    pub loss_tolerant: bool,
    /// The rate limit the controllers applied `[m/s per slot]` (`inf`: none).
    pub rate_limit: f64,
    /// The harness's counters of the driving fleet.
    pub counters: HarnessCounters,
    /// Timing.
    pub timing: Timing,
    /// The driving fleet's `respond` and `settle` times per slot (not
    /// serialized: wall times of this machine).
    #[serde(skip)]
    pub node_times: NodeTimes,
}

impl RunResult {
    /// The record of `variant`, if it ran.
    pub fn variant(&self, variant: Variant) -> Option<&VariantRun> {
        self.variants.iter().find(|v| v.variant == variant)
    }

    /// The largest tracking error of any vehicle `[m]`.
    pub fn max_tracking_error(&self) -> f64 {
        self.tracking.iter().map(|t| t.max).fold(0.0, f64::max)
    }
}
