//! One vehicle's synchronized set-based observer: Algorithms 1 and 2 of [RS].
//!
//! [`Node`] and its getters are here; the slot's jobs have one file each:
//! * `slot`, `events`: what a node is given and what it reports;
//! * `construct`: [`Node::new`] and [`Node::join`];
//! * `step`: [`Node::step`], the order of a slot's steps, prediction,
//!   measurements and reduction;
//! * `broadcast`: the broadcaster's step (step 2) and [`broadcast_bytes`];
//! * `receive`: frame checks and the receiver's step (step 3);
//! * `faults`: guarded updates, fault counts and re-acquisition;
//! * `replay`: the loss-tolerant mode's prediction, replay and log;
//! * `rate_limit`: f32 rounding and the own vehicle's rate limit;
//! * `sets`: the selectors `C^i`, `C^{i,j}` and the sound fallback sets.

mod broadcast;
mod construct;
mod events;
mod faults;
mod rate_limit;
mod receive;
mod replay;
mod sets;
mod slot;
mod step;

use ccg_core::Ccg;
use ccg_reduce::nd::NdReduceOptions;

use crate::auth::FrameAuth;
use crate::config::FleetConfig;
use crate::error::{NodeError, Result};

pub use broadcast::broadcast_bytes;
pub use events::{DesyncCause, FaultCounts, FaultSource, NodeEvent};
pub use sets::{relative_selector, selector};
pub use slot::{JoinPrior, Measurement, SlotInput, SlotOutput};

use replay::Tolerant;

/// One vehicle's observer: its estimate `X_k ⊂ ℝ^{2N}` of the whole fleet, the
/// synchronized point estimate `x̂_k`, and the formation inputs.
///
/// The node is sans-IO: it is stepped once per TDMA slot with what it measured
/// and received ([`SlotInput`]) and returns what it broadcasts and its inputs
/// ([`SlotOutput`]). It reads no clock, socket or random source.
///
/// # Order of steps within slot `k` (vehicle `i`, broadcaster `s = mod(k−1, N)`)
/// 1. **Predict** (eq. 5 with `A = I`, `B = Δt I`): `X ← X ⊕ W + Δt u_{k−1}`,
///    `x̂ ← x̂ + Δt u_{k−1}`.
/// 2. **Broadcast** if `i = s`: the polygon `ord_red(C^i X, n_transmit)` with
///    `2 n_transmit − 2` sides is encoded; `p̂^i` becomes the centre of the
///    *decoded* polygon, exactly what the receivers get.
/// 3. **Receive** if `i ≠ s` and a message arrived (cooperative variants):
///    `X ← X ∩_{C^s} X^recv`, `p̂^s = centre(X^recv)`.
/// 4. **Measure**: each measurement of the slot, in order (range–bearing through
///    `C^{i,j}` or `C^i`, GPS through `C^i`, relative position through `C^{i,j}`).
///    Relative measurements are ignored by the non-cooperative variant.
/// 5. **Reduce** if `order(X) ≥ 2 n_max`: `X ← ord_red(X, n_max)`.
/// 6. **Control**: `u_k^j` for every `j` by eq. (29) from `x̂`.
///
/// # What a slot must answer, and what can wait
/// Nothing the slot returns depends on step 5: the broadcast (2) is encoded
/// before it, and the inputs (6) come from `x̂`, not from the set. The
/// reduction is only needed by the next slot's prediction, so a node can
/// answer first and reduce in the rest of the slot (0.5 s in both paper
/// experiments): [`Node::respond`] runs steps 1–4 and 6 and returns the
/// output, [`Node::settle`] runs step 5. [`Node::step`] is the two in a row,
/// and the next `respond` settles a pending reduction first, so the results
/// are the same bit for bit whichever the caller uses. Until it settles, the
/// node's set is the unreduced one, itself an outer bound (a tighter one).
///
/// Broadcasting (2) before the GPS update (4) is what makes the followers'
/// sets stay large until 2.5 s in [RS, Sec. 3.1]: vehicle 1's first broadcast
/// (`k = 1`) carries only its prior, and its next one is at `k = 5`.
///
/// # Deviations from the paper
/// * Prediction includes the disturbance set `W`; Algorithm 1 as printed
///   omits it, and without it the bound is not guaranteed.
/// * Algorithm 2's indices are read consistently: the received set through
///   `C^j`, the relative position ball through `C^{i,j}`, and the node's *own*
///   camera set through `C^i`, every slot.
///
/// # Faults
/// The intersections of a slot (steps 3 and 4) are followed by one emptiness
/// test of their combined result. If it is not shown non-empty, they are
/// re-applied one at a time, each followed by its own test; an update whose
/// result is empty (or not shown non-empty) is skipped, the previous set is
/// kept (still a sound bound), and a [`NodeEvent::Fault`] is reported.
#[derive(Debug, Clone)]
pub struct Node {
    id: usize,
    config: FleetConfig,
    /// The keys of the node's mission and configuration: every frame it
    /// sends is tagged with them, every frame it applies verified.
    auth: FrameAuth,
    set: Ccg,
    x_hat: Vec<[f64; 2]>,
    inputs: Vec<[f64; 2]>,
    k: u64,
    faults: FaultCounts,
    reduce_options: NdReduceOptions,
    /// Whether the node believes its controller state equals the fleet's.
    in_sync: bool,
    /// Whether receivers adopt this node's controller state (a joiner's is
    /// not, until it has adopted one itself or waited a full round).
    authoritative: bool,
    /// The slot the node joined at (0 for a founding node).
    joined_at: u64,
    /// Loss-tolerant mode only.
    tolerant: Option<Tolerant>,
    /// Consecutive slots with a fault involving each vehicle.
    fault_streak: Vec<usize>,
    /// The vehicles of each update skipped in the current slot.
    failed_updates: Vec<Vec<usize>>,
    /// Step 5 of the last slot, if [`Node::respond`] left it for
    /// [`Node::settle`].
    pending: Option<Pending>,
}

/// A slot's input intervals and accepted updates `(R, Y)`, kept for the
/// replay log until the slot settles (loss-tolerant mode).
type SlotLog = (
    Vec<crate::tolerant::InputBox>,
    Vec<(ccg_core::faer::Mat<f64>, Ccg)>,
);

/// What [`Node::respond`] leaves for [`Node::settle`]: the slot's reduction
/// and, in the loss-tolerant mode, its record in the replay log (which
/// depends on whether the set was reduced).
#[derive(Debug, Clone)]
struct Pending {
    k: u64,
    /// The input intervals and accepted updates of the slot, for the replay
    /// log (loss-tolerant mode only).
    record: Option<SlotLog>,
    /// Whether the slot re-acquired a vehicle (the log then restarts).
    reacquired: bool,
}

impl Node {
    /// The vehicle this node runs on (0-based).
    pub fn id(&self) -> usize {
        self.id
    }
    /// The fleet configuration.
    pub fn config(&self) -> &FleetConfig {
        &self.config
    }
    /// The last completed slot.
    pub fn slot(&self) -> u64 {
        self.k
    }
    /// The fleet set `X_k ⊂ ℝ^{2N}`.
    pub fn fleet_set(&self) -> &Ccg {
        &self.set
    }
    /// The projection `C^j X_k`: this node's set for vehicle `j`.
    ///
    /// # Errors
    /// [`NodeError::Input`] if `j ≥ N`.
    pub fn position_set(&self, j: usize) -> Result<Ccg> {
        self.check_vehicle(j)?;
        Ok(self.set.project(&[2 * j, 2 * j + 1])?)
    }
    /// The synchronized estimate `x̂_k` (one point per vehicle).
    pub fn x_hat(&self) -> &[[f64; 2]] {
        &self.x_hat
    }
    /// The inputs `u_k` computed in the last slot (for every vehicle).
    pub fn inputs(&self) -> &[[f64; 2]] {
        &self.inputs
    }
    /// The controller state `(x̂, u)` as raw bits: two nodes are synchronized
    /// exactly when these are equal.
    pub fn controller_bits(&self) -> Vec<u64> {
        self.x_hat
            .iter()
            .chain(&self.inputs)
            .flatten()
            .map(|v| v.to_bits())
            .collect()
    }
    /// Skipped updates so far.
    pub fn faults(&self) -> FaultCounts {
        self.faults
    }
    /// Whether the node believes its controller state is the fleet's (it has
    /// missed no frame since it last adopted or checked one).
    pub fn in_sync(&self) -> bool {
        self.in_sync
    }
    /// Whether the last slot's reduction (step 5) still waits for
    /// [`Node::settle`].
    pub fn has_pending_settle(&self) -> bool {
        self.pending.is_some()
    }
    /// Loss-tolerant mode: the checkpoint slot and the number of logged slots
    /// after it (`None` in the paper mode).
    pub fn replay_window(&self) -> Option<(u64, usize)> {
        self.tolerant
            .as_ref()
            .map(|t| (t.log.base_k, t.log.slots.len()))
    }

    fn check_vehicle(&self, j: usize) -> Result<()> {
        if j < self.config.n_vehicles {
            Ok(())
        } else {
            Err(NodeError::Input(format!(
                "vehicle {j} does not exist in a fleet of {}",
                self.config.n_vehicles
            )))
        }
    }
}
