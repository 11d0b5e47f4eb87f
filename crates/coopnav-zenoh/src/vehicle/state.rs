//! What a vehicle process keeps on disk so that a restart after a crash
//! (`kill -9`, a power cycle of its computer) rejoins by itself: the
//! mission, where its fleet key is, and what its node last proved about
//! where every vehicle was.
//!
//! # The file
//! One JSON object ([`VehicleState`]), rewritten after every slot the node
//! settled: written to `PATH.tmp` (mode `0600`, created fresh), synced, and
//! renamed over `PATH`, so that a crash at any moment leaves the last
//! complete state or the one before it, never a torn file. The fleet key
//! itself is never in it: only the path of the key file it came from (a key
//! from the environment leaves `key_file` empty, and a restart needs the
//! environment again).
//!
//! # What a restart does with it
//! The restarted process takes the mission id and the key file from it when
//! its command line does not give them, and says hello. The world answers a
//! vehicle that comes back without a plan with a join prior it drew itself
//! ([`crate::wire::ToVehicle::Rejoin`]: a position fix around its own truth,
//! the operating area for the others); the vehicle intersects each box of
//! that prior with the box its saved fleet set proves, grown by the most any
//! vehicle can move in the slots since ([`VehicleState::refine`]).

use std::io::Write;
use std::path::{Path, PathBuf};

use coopnav::{FleetConfig, JoinPrior, Node};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The layout version of [`VehicleState`].
pub const STATE_FORMAT: u32 = 1;

/// A vehicle's state file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    /// [`STATE_FORMAT`].
    pub format: u32,
    /// The fleet id.
    pub fleet_id: u64,
    /// The vehicle (0-based).
    pub vehicle: usize,
    /// The mission id (hex): a state of another mission is ignored.
    pub mission: String,
    /// The key file the fleet key was read from (absolute), if it came from
    /// a file.
    pub key_file: Option<PathBuf>,
    /// The configuration fingerprints of the vehicle's observers
    /// ([`crate::vehicle::fingerprints`]): a state of another configuration
    /// is ignored.
    pub fingerprints: Vec<u64>,
    /// The last slot the driving node settled.
    pub k: u64,
    /// The input the vehicle applied over slot `k → k + 1`.
    pub input: [f64; 2],
    /// Per vehicle, a box around the driving node's fleet set at slot `k`
    /// on its two coordinates, `[[x_lo, x_hi], [y_lo, y_hi]]`, from the
    /// set's generators (an outer bound, rounded outward); `None` when a
    /// face is not finite.
    pub boxes: Vec<Option<[[f64; 2]; 2]>>,
}

/// Where a vehicle keeps its state and what it writes there besides the
/// node's.
#[derive(Debug, Clone, PartialEq)]
pub struct StateFile {
    /// The file.
    pub path: PathBuf,
    /// The mission id (hex).
    pub mission: String,
    /// The key file (absolute), if the key came from one.
    pub key_file: Option<PathBuf>,
}

impl StateFile {
    /// The state of `node` (the driving one) after slot `node.k`, which
    /// applied `input`.
    pub fn state_of(&self, node: &Node, fingerprints: &[u64], input: [f64; 2]) -> VehicleState {
        let n = node.config().n_vehicles;
        let (lo, hi) = generator_box(node.fleet_set());
        let boxes = (0..n)
            .map(|j| {
                let b = [[lo[2 * j], hi[2 * j]], [lo[2 * j + 1], hi[2 * j + 1]]];
                b.iter().flatten().all(|v| v.is_finite()).then_some(b)
            })
            .collect();
        VehicleState {
            format: STATE_FORMAT,
            fleet_id: node.config().fleet_id,
            vehicle: node.id(),
            mission: self.mission.clone(),
            key_file: self.key_file.clone(),
            fingerprints: fingerprints.to_vec(),
            k: node.slot(),
            input,
            boxes,
        }
    }
}

/// A box around `set = {c + G ξ : A ξ = b, ξ in its blocks' unit balls}`
/// from its generators alone: `|x_i − c_i| ≤ Σ_j |G_ij|`, since every
/// coordinate of a point of a unit ball (of any norm the blocks use) is at
/// most 1 in magnitude; the constraints `A ξ = b` are ignored, which only
/// makes the box larger. No solver: one pass over `G`, where the certified
/// interval hull ([`ccg_core::Ccg::interval_hull`]) costs `4N` conic
/// solves (measured: computing it every slot doubled the time of the
/// 40-slot AUV run at `n_max` 100). Infinite faces for a set with
/// unbounded generators.
///
/// # Soundness
/// Outer bound: the sums are rounded up by a relative `2 m ε` (more than
/// the error of `m` additions of non-negative terms) and the faces
/// outward by one ulp.
fn generator_box(set: &ccg_core::Ccg) -> (Vec<f64>, Vec<f64>) {
    let d = set.dim();
    if !set.has_bounded_generators() {
        return (vec![f64::NEG_INFINITY; d], vec![f64::INFINITY; d]);
    }
    let g = set.g();
    let m = set.n_generators();
    let slack = 1.0 + 2.0 * (m.max(1) as f64) * f64::EPSILON;
    let mut lo = Vec::with_capacity(d);
    let mut hi = Vec::with_capacity(d);
    for (i, &c) in set.c().iter().enumerate() {
        let sum: f64 = (0..m).map(|j| g[(i, j)].abs()).sum();
        let r = (sum * slack).next_up();
        lo.push((c - r).next_down());
        hi.push((c + r).next_up());
    }
    (lo, hi)
}

impl VehicleState {
    /// Writes the state to `path` atomically (a temporary file of mode
    /// `0600` in the same directory, synced, then renamed over `path`).
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = serde_json::to_vec_pretty(self).map_err(|e| Error::Io(e.into()))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        // A stale temporary file of a crashed write goes first: `create_new`
        // then guarantees the mode of the file written.
        match std::fs::remove_file(&tmp) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e.into()),
            _ => {}
        }
        let mut open = std::fs::OpenOptions::new();
        open.write(true).create_new(true);
        #[cfg(unix)]
        std::os::unix::fs::OpenOptionsExt::mode(&mut open, 0o600);
        let mut f = open.open(&tmp)?;
        f.write_all(&json)?;
        f.sync_data()?;
        drop(f);
        std::fs::rename(&tmp, path)?;
        Ok(())
    }

    /// Reads a state file: `None` if there is none.
    ///
    /// # Errors
    /// [`Error::Args`] for a file that cannot be read or parsed (named).
    pub fn load(path: &Path) -> Result<Option<VehicleState>> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => {
                return Err(Error::Args(format!("--state-file {}: {e}", path.display())));
            }
        };
        let state: VehicleState = serde_json::from_slice(&bytes).map_err(|e| {
            Error::Args(format!(
                "--state-file {}: not a vehicle state: {e}",
                path.display()
            ))
        })?;
        Ok(Some(state))
    }

    /// Why this state cannot seed vehicle `vehicle` of fleet `fleet_id` in
    /// mission `mission` with observers `fingerprints` (`None`: it can).
    pub fn mismatch(
        &self,
        fleet_id: u64,
        vehicle: usize,
        mission: &str,
        fingerprints: &[u64],
    ) -> Option<String> {
        if self.format != STATE_FORMAT {
            Some(format!(
                "format {} (this build writes {STATE_FORMAT})",
                self.format
            ))
        } else if self.fleet_id != fleet_id || self.vehicle != vehicle {
            Some(format!(
                "it is vehicle {} of fleet {}",
                self.vehicle, self.fleet_id
            ))
        } else if !self.mission.eq_ignore_ascii_case(mission) {
            Some(format!("it is of mission {}", self.mission))
        } else if self.fingerprints != fingerprints {
            Some("it is of another configuration".into())
        } else {
            None
        }
    }

    /// The world's join `prior` for slot `prior.k`, each box intersected
    /// with this state's box of the same vehicle grown by the most it can
    /// have moved since slot [`VehicleState::k`]: `m (Δt v_max + w)` per
    /// axis over `m = prior.k − k` slots, with `v_max` the speed limit every
    /// input obeys (`‖u‖₂ ≤ max_speed`, so each component too) and `w` the
    /// disturbance bound of the observer's model (eq. 12). `None` when the
    /// state is of a later slot, or when a box does not meet the world's
    /// (one of them does not contain the truth: the world's is kept, the
    /// state is not trusted).
    ///
    /// # Soundness
    /// Outer bound under the observer's own model: the state's boxes contain
    /// the truth at slot `k` whenever the node's set did (they are outer
    /// bounds of it), and every slot moves a vehicle by at most
    /// `Δt v_max + w` per axis; the grown box is rounded outward, so it
    /// contains the truth at `prior.k`. The intersection of two boxes that
    /// both contain a point contains it, and each result is returned as the
    /// smallest square around the intersection, rounded outward.
    pub fn refine(&self, prior: &JoinPrior, config: &FleetConfig) -> Option<JoinPrior> {
        let m = prior.k.checked_sub(self.k)?;
        let step = config.dt * config.max_speed + config.bounds.disturbance;
        // Three roundings (the product, the sum, the product by `m`), each
        // at most a relative ε: a relative 4ε and one ulp cover them.
        let grow = ((m as f64) * step * (1.0 + 4.0 * f64::EPSILON)).next_up();
        if !(grow.is_finite() && grow >= 0.0) || self.boxes.len() != prior.boxes.len() {
            return None;
        }
        let mut boxes = Vec::with_capacity(prior.boxes.len());
        for (world, saved) in prior.boxes.iter().zip(&self.boxes) {
            let (c, r) = *world;
            let Some(saved) = saved else {
                boxes.push(*world);
                continue;
            };
            let mut lo = [0.0; 2];
            let mut hi = [0.0; 2];
            for a in 0..2 {
                lo[a] = (c[a] - r).next_down().max((saved[a][0] - grow).next_down());
                hi[a] = (c[a] + r).next_up().min((saved[a][1] + grow).next_up());
                if lo[a] > hi[a] {
                    return None;
                }
            }
            let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
            let radius = (0..2)
                .map(|a| (hi[a] - centre[a]).max(centre[a] - lo[a]))
                .fold(0.0_f64, f64::max)
                .next_up();
            // Never wider than the world's own box.
            boxes.push(if radius < r { (centre, radius) } else { *world });
        }
        Some(JoinPrior {
            k: prior.k,
            boxes,
            own_input: prior.own_input,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(k: u64, boxes: Vec<Option<[[f64; 2]; 2]>>) -> VehicleState {
        VehicleState {
            format: STATE_FORMAT,
            fleet_id: 0,
            vehicle: 1,
            mission: "ab".into(),
            key_file: None,
            fingerprints: vec![7],
            k,
            input: [0.1, 0.0],
            boxes,
        }
    }

    #[test]
    fn a_state_round_trips_privately_and_atomically() {
        let dir = std::env::temp_dir().join(format!("coopnav-state-{}", std::process::id()));
        let path = dir.join("sub/vehicle-1.json");
        let s = state(4, vec![Some([[0.0, 1.0], [2.0, 3.5]]), None]);
        s.save(&path).unwrap();
        s.save(&path).unwrap();
        assert_eq!(VehicleState::load(&path).unwrap(), Some(s.clone()));
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o600);
        }
        assert!(!dir.join("sub/vehicle-1.json.tmp").exists());
        assert_eq!(VehicleState::load(&dir.join("none.json")).unwrap(), None);
        std::fs::write(dir.join("bad.json"), b"{").unwrap();
        assert!(VehicleState::load(&dir.join("bad.json")).is_err());
        assert_eq!(s.mismatch(0, 1, "AB", &[7]), None);
        assert!(s.mismatch(0, 1, "cd", &[7]).is_some());
        assert!(s.mismatch(0, 2, "ab", &[7]).is_some());
        assert!(s.mismatch(0, 1, "ab", &[8]).is_some());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn refine_keeps_every_point_both_boxes_hold() {
        let mut config = FleetConfig::auv_paper(coopnav::Variant::Ccg);
        config.n_vehicles = 2;
        let step = config.dt * config.max_speed + config.bounds.disturbance;
        // Vehicle 0 was in [0, 1] × [0, 1] at slot 4; the world's prior at
        // slot 6 is the operating area for it and a fix for vehicle 1.
        let s = state(4, vec![Some([[0.0, 1.0], [0.0, 1.0]]), None]);
        let prior = JoinPrior {
            k: 6,
            boxes: vec![([0.0, 0.0], 100.0), ([5.0, 5.0], 1.0)],
            own_input: [0.0, 0.0],
        };
        let r = s.refine(&prior, &config).unwrap();
        let (c, rad) = r.boxes[0];
        // Every corner of the grown saved box is inside the result.
        for x in [-2.0 * step, 1.0 + 2.0 * step] {
            for y in [-2.0 * step, 1.0 + 2.0 * step] {
                assert!((x - c[0]).abs() <= rad && (y - c[1]).abs() <= rad);
            }
        }
        assert!(rad < 100.0);
        // No saved box: the world's, as it is.
        assert_eq!(r.boxes[1], prior.boxes[1]);
        // A state of a later slot, or boxes that do not meet: not used.
        assert!(state(7, s.boxes.clone()).refine(&prior, &config).is_none());
        let far = state(4, vec![Some([[500.0, 501.0], [0.0, 1.0]]), None]);
        assert!(far.refine(&prior, &config).is_none());
    }
}

#[cfg(test)]
mod generator_box_tests {
    use super::generator_box;
    use ccg_core::Ccg;

    #[test]
    fn the_generator_box_contains_the_certified_hull() {
        let disc = Ccg::ball_l2(&[1.0, -2.0], 0.5).unwrap();
        let square = Ccg::interval(&[0.0, 0.0], &[1.0, 3.0]).unwrap();
        let set = disc.minkowski_sum(&square).unwrap();
        let hull = set.interval_hull().unwrap();
        let (lo, hi) = generator_box(&set);
        for i in 0..2 {
            assert!(lo[i] <= hull.lo[i] && hull.hi[i] <= hi[i], "{i}");
        }
    }
}
