//! One vehicle's synchronized set-based observer: Algorithms 1 and 2 of [RS].

use ccg_core::faer::Mat;
use ccg_core::measure::{RangeBearing, position_set, range_bearing_set};
use ccg_core::{Ccg, Emptiness};
use ccg_reduce::message;
use ccg_reduce::nd::{NdReduceOptions, fleet_directions, reduce_outer};
use ccg_reduce::planar::{Polygon, enclosing_polygon};

use crate::config::FleetConfig;
use crate::error::{NodeError, Result};
use crate::formation::formation_inputs;
use crate::tdma::broadcaster;

/// A local measurement taken in one slot. Vehicle indices are 0-based.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measurement {
    /// Range and bearing of `p^i − p^j` to vehicle `other` (USBL, eqs. 16–18),
    /// used through `C^{i,j} = (e^i − e^j)ᵀ ⊗ I₂`.
    RangeBearingTo {
        /// The vehicle `j` that was measured.
        other: usize,
        /// The measurement `y^{i,j}`.
        y: RangeBearing,
    },
    /// Range and bearing of the node's own position (the drone camera to the
    /// fire, eq. 21), used through `C^i`.
    RangeBearingOwn {
        /// The measurement `y^i`.
        y: RangeBearing,
    },
    /// The node's own position (GPS, eq. 19), `‖v‖₂ ≤ gps_radius`.
    Position {
        /// The measurement `y^p`.
        y: [f64; 2],
    },
    /// `p^i − p^j + v` with `‖v‖₂ ≤ relative_radius` (eq. 20).
    RelativePosition {
        /// The vehicle `j`.
        other: usize,
        /// The measurement `y^{i,j}`.
        y: [f64; 2],
    },
}

/// What a node is given in slot `k`.
#[derive(Debug, Clone, Default)]
pub struct SlotInput {
    /// The slot index `k ≥ 1` (time `kΔt`); slots must come in order.
    pub k: u64,
    /// The decoded message of this slot's broadcaster, if one arrived (decode
    /// with [`ccg_reduce::message::decode`] at the boundary; a malformed message
    /// is the caller's error to report, and arrives here as `None`).
    pub received: Option<Polygon>,
    /// Local measurements of this slot, applied in order.
    pub measurements: Vec<Measurement>,
    /// The inputs `u_{k−1}` actually applied in the previous slot, when the node
    /// follows another controller (a shadow observer on the same trajectory);
    /// `None` uses the node's own inputs of the previous slot, as in [RS].
    pub applied_inputs: Option<Vec<[f64; 2]>>,
}

/// Which update a fault was detected in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultSource {
    /// The received set of this slot.
    Message,
    /// A range–bearing measurement.
    RangeBearing,
    /// A GPS or relative-position measurement.
    Position,
}

/// Something a node reports from a slot.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeEvent {
    /// The node broadcast its set (`numbers` values, `bytes` bytes).
    Broadcast {
        /// Bytes in the encoded message.
        bytes: usize,
    },
    /// An intersection came out empty (or could not be shown non-empty): the
    /// data broke its assumed bound. The update was skipped; the set stays sound.
    Fault {
        /// The slot.
        k: u64,
        /// The update concerned.
        source: FaultSource,
        /// `true` if emptiness was certified, `false` if only undecided.
        certified: bool,
    },
    /// The fleet set was reduced.
    Reduced {
        /// Order before.
        from: usize,
        /// Order after.
        to: usize,
    },
}

/// What a node returns from slot `k`.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotOutput {
    /// The encoded broadcast of this slot, if this node is the broadcaster.
    pub broadcast: Option<Vec<u8>>,
    /// The inputs `u_k^j` of every vehicle (the node applies its own, `u_k^i`).
    pub inputs: Vec<[f64; 2]>,
    /// Events of this slot.
    pub events: Vec<NodeEvent>,
}

/// Fault counters of a node.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FaultCounts {
    /// Skipped message updates.
    pub message: usize,
    /// Skipped range–bearing updates.
    pub range_bearing: usize,
    /// Skipped position updates.
    pub position: usize,
}

impl FaultCounts {
    /// Total skipped updates.
    pub fn total(&self) -> usize {
        self.message + self.range_bearing + self.position
    }
}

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
    set: Ccg,
    x_hat: Vec<[f64; 2]>,
    inputs: Vec<[f64; 2]>,
    k: u64,
    faults: FaultCounts,
    reduce_options: NdReduceOptions,
}

/// `C^i = e^{iᵀ} ⊗ I₂`, a `2 × 2N` selector.
pub fn selector(i: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(2, 2 * n, |r, c| if c == 2 * i + r { 1.0 } else { 0.0 })
}

/// `C^{i,j} = (e^i − e^j)ᵀ ⊗ I₂`.
pub fn relative_selector(i: usize, j: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(2, 2 * n, |r, c| {
        if c == 2 * i + r {
            1.0
        } else if c == 2 * j + r {
            -1.0
        } else {
            0.0
        }
    })
}

impl Node {
    /// A node for vehicle `id` (0-based) with the fleet-wide `config`.
    /// `X_0` is the product of the boxes `initial_guess ± initial_radius`.
    ///
    /// # Errors
    /// [`NodeError::Config`] for an invalid configuration or `id ≥ N`.
    pub fn new(id: usize, config: FleetConfig) -> Result<Node> {
        config.validate()?;
        let n = config.n_vehicles;
        if id >= n {
            return Err(NodeError::Config {
                field: "id",
                reason: format!("vehicle {id} does not exist in a fleet of {n}"),
            });
        }
        let mut lo = Vec::with_capacity(2 * n);
        let mut hi = Vec::with_capacity(2 * n);
        for (g, r) in config.initial_guess.iter().zip(&config.initial_radius) {
            for a in 0..2 {
                lo.push(g[a] - r);
                hi.push(g[a] + r);
            }
        }
        let set = Ccg::interval(&lo, &hi)?;
        let x_hat = config.initial_guess.clone();
        let zero = vec![[0.0; 2]; n];
        let inputs = formation_inputs(&config, 0, &x_hat, &zero);
        let reduce_options = NdReduceOptions {
            // Per-vehicle and pairwise-relative template directions, 4 each (used with
            // both signs): the measured recommendation of `ccg_reduce::nd`.
            template_directions: fleet_directions(n, 4, 4),
            ..NdReduceOptions::default()
        };
        Ok(Node {
            id,
            config,
            set,
            x_hat,
            inputs,
            k: 0,
            faults: FaultCounts::default(),
            reduce_options,
        })
    }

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
    /// Skipped updates so far.
    pub fn faults(&self) -> FaultCounts {
        self.faults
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

    fn validate_input(&self, input: &SlotInput) -> Result<()> {
        if input.k != self.k + 1 {
            return Err(NodeError::SlotOutOfOrder {
                expected: self.k + 1,
                got: input.k,
            });
        }
        if let Some(u) = &input.applied_inputs
            && (u.len() != self.config.n_vehicles || u.iter().flatten().any(|v| !v.is_finite()))
        {
            return Err(NodeError::Input(format!(
                "applied inputs need {} finite entries",
                self.config.n_vehicles
            )));
        }
        for m in &input.measurements {
            match m {
                Measurement::RangeBearingTo { other, .. }
                | Measurement::RelativePosition { other, .. } => {
                    self.check_vehicle(*other)?;
                    if *other == self.id {
                        return Err(NodeError::Input("a relative measurement to oneself".into()));
                    }
                }
                Measurement::RangeBearingOwn { .. } | Measurement::Position { .. } => {}
            }
        }
        Ok(())
    }

    /// Applies the slot's intersections. The common case costs one emptiness
    /// test: all updates at once. Only if that result is not shown non-empty
    /// are they applied one by one, each guarded, to find and skip the faulty
    /// ones.
    fn apply_updates(
        &mut self,
        updates: &[(Mat<f64>, Ccg, FaultSource)],
        events: &mut Vec<NodeEvent>,
    ) -> Result<()> {
        if updates.is_empty() {
            return Ok(());
        }
        let mut all = self.set.clone();
        for (r, y, _) in updates {
            all = all.intersect_mapped(r.as_ref(), y)?;
        }
        if let Emptiness::NonEmpty { .. } = all.emptiness()? {
            self.set = all;
            return Ok(());
        }
        for (r, y, source) in updates {
            self.guarded_update(r, y, *source, events)?;
        }
        Ok(())
    }

    /// Intersects with `y` through `r` unless the result is (possibly) empty,
    /// in which case the update is skipped and a fault recorded.
    fn guarded_update(
        &mut self,
        r: &Mat<f64>,
        y: &Ccg,
        source: FaultSource,
        events: &mut Vec<NodeEvent>,
    ) -> Result<()> {
        let candidate = self.set.intersect_mapped(r.as_ref(), y)?;
        let verdict = candidate.emptiness()?;
        match verdict {
            Emptiness::NonEmpty { .. } => {
                self.set = candidate;
            }
            _ => {
                let certified = verdict.is_empty();
                match source {
                    FaultSource::Message => self.faults.message += 1,
                    FaultSource::RangeBearing => self.faults.range_bearing += 1,
                    FaultSource::Position => self.faults.position += 1,
                }
                events.push(NodeEvent::Fault {
                    k: self.k + 1,
                    source,
                    certified,
                });
            }
        }
        Ok(())
    }

    /// Runs slot `k` (see the type docs for the order of steps).
    ///
    /// # Errors
    /// [`NodeError::SlotOutOfOrder`], [`NodeError::Input`] for measurements
    /// about unknown vehicles or malformed inputs (the node is unchanged), and
    /// [`NodeError::Core`]/[`NodeError::Reduce`] if the set algebra fails with
    /// no sound fallback (the node is then unchanged as well).
    pub fn step(&mut self, input: SlotInput) -> Result<SlotOutput> {
        self.validate_input(&input)?;
        let backup = (self.set.clone(), self.x_hat.clone(), self.faults);
        match self.step_inner(input) {
            Ok(out) => Ok(out),
            Err(e) => {
                (self.set, self.x_hat, self.faults) = backup;
                Err(e)
            }
        }
    }

    fn step_inner(&mut self, input: SlotInput) -> Result<SlotOutput> {
        let cfg = &self.config;
        let n = cfg.n_vehicles;
        let k = input.k;
        let dt = cfg.dt;
        let family = cfg.variant.family();
        let cooperative = cfg.variant.cooperative();
        let mut events = Vec::new();

        // 1. Predict: X ← X ⊕ W + Δt u_{k−1}.
        let u_prev = input
            .applied_inputs
            .clone()
            .unwrap_or_else(|| self.inputs.clone());
        let shift: Vec<f64> = u_prev.iter().flat_map(|u| [dt * u[0], dt * u[1]]).collect();
        let w = cfg.bounds.disturbance;
        let mut predicted = self.set.translate(&shift)?;
        if w > 0.0 {
            let zeros = vec![0.0; 2 * n];
            predicted = predicted.minkowski_sum(&Ccg::ball_linf(&zeros, w)?)?;
        }
        let mut x_hat = self.x_hat.clone();
        for (p, u) in x_hat.iter_mut().zip(&u_prev) {
            p[0] += dt * u[0];
            p[1] += dt * u[1];
        }
        self.set = predicted;
        self.x_hat = x_hat;

        // 2./3. Broadcast or receive.
        let s = broadcaster(k, n);
        let mut broadcast = None;
        let mut updates: Vec<(Mat<f64>, Ccg, FaultSource)> = Vec::new();
        if cooperative && s == self.id {
            let own = self.set.project(&[2 * s, 2 * s + 1])?;
            let polygon = enclosing_polygon(&own, self.config.broadcast_sides())?;
            let bytes = message::encode(&polygon, self.config.precision);
            // Use exactly what the receivers will decode.
            let sent = message::decode(&bytes).map_err(ccg_reduce::ReduceError::from)?;
            self.x_hat[s] = sent.center();
            events.push(NodeEvent::Broadcast { bytes: bytes.len() });
            broadcast = Some(bytes);
        } else if cooperative && let Some(polygon) = &input.received {
            updates.push((selector(s, n), polygon.to_ccg()?, FaultSource::Message));
            self.x_hat[s] = polygon.center();
        }

        // 4. Local measurements.
        let bounds = self.config.bounds;
        for m in &input.measurements {
            match *m {
                Measurement::RangeBearingTo { other, y } => {
                    if !cooperative {
                        continue;
                    }
                    let set = range_bearing_set(&y, &bounds.range_bearing, family)?;
                    let r = relative_selector(self.id, other, n);
                    updates.push((r, set, FaultSource::RangeBearing));
                }
                Measurement::RangeBearingOwn { y } => {
                    let set = range_bearing_set(&y, &bounds.range_bearing, family)?;
                    updates.push((selector(self.id, n), set, FaultSource::RangeBearing));
                }
                Measurement::Position { y } => {
                    let set = position_set(&y, bounds.gps_radius, family)?;
                    updates.push((selector(self.id, n), set, FaultSource::Position));
                }
                Measurement::RelativePosition { other, y } => {
                    if !cooperative {
                        continue;
                    }
                    let set = position_set(&y, bounds.relative_radius, family)?;
                    let r = relative_selector(self.id, other, n);
                    updates.push((r, set, FaultSource::Position));
                }
            }
        }

        self.apply_updates(&updates, &mut events)?;

        // 5. Reduce.
        let order = self.set.order();
        if order >= 2 * self.config.n_max {
            let reduced = reduce_outer(&self.set, self.config.n_max, &self.reduce_options)?;
            events.push(NodeEvent::Reduced {
                from: order,
                to: reduced.order(),
            });
            self.set = reduced;
        }

        // 6. Control.
        let inputs = formation_inputs(&self.config, k, &self.x_hat, &u_prev);
        self.inputs = inputs.clone();
        self.k = k;
        Ok(SlotOutput {
            broadcast,
            inputs,
            events,
        })
    }
}

/// Bytes of one broadcast for a configuration (header included).
pub fn broadcast_bytes(config: &FleetConfig) -> usize {
    message::message_bits(config.n_transmit, config.precision) / 8
}
