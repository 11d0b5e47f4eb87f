//! Regression tests of a soundness defect found by the `soak-fleet` campaign
//! of 2026-12-15 and fixed the same day (`docs/loss-tolerance.md`, last
//! section; `docs/results.md`).
//!
//! The loss-tolerant mode bounds every unconfirmed input of another vehicle
//! by its limiter intervals: `|u_t − u_{t−1}| ≤ δ'` per axis
//! (`coopnav::tolerant`). A node that missed frames and then adopted a
//! sender's controller state applied the sender's input for its own vehicle,
//! which the sender had limited against *its* view of that vehicle's previous
//! input, not against what the vehicle really applied. The applied input
//! could then jump by more than `δ'` (up to 0.18 m/s against 0.05 here), the
//! intervals of the others no longer held, and their sets could lose the
//! truth: drones, bearing ±2°, range ±0.01 m, disturbance 0.25 m, 20 % loss,
//! vehicle 2 pushed (+, +): 4 of 60 seeds, e.g. seed 39 in slot 7. Now the
//! adopting node moves its own input towards the adopted one by at most the
//! limit.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::measure::RangeBearingNoise;
use coopnav::Variant;
use coopnav_sim::{Link, NoiseMode, SimFleet, SimSetup};

fn setup(seed: u64) -> SimSetup {
    let mut setup = SimSetup::drone_paper(Variant::Ccg, seed);
    setup.config = setup.config.loss_tolerant();
    setup.link = Link::lossy(0.2);
    setup.config.bounds.disturbance = 0.25;
    setup.disturbance = 0.25;
    setup.config.bounds.range_bearing = RangeBearingNoise::symmetric(0.01, 2f64.to_radians());
    setup.noise = setup.config.bounds.range_bearing;
    setup.noise_mode = NoiseMode::Push {
        vehicle: 1,
        signs: [1, 1],
    };
    setup
}

#[test]
fn applied_inputs_respect_the_rate_limit_the_intervals_assume() {
    for seed in 1..=10 {
        let s = setup(seed);
        let limit = s.config.max_speed_change;
        let mut fleet = SimFleet::new(s).unwrap();
        let mut prev: Option<Vec<[f64; 2]>> = None;
        for k in 1..=10 {
            let report = fleet.step().unwrap();
            if let Some(p) = &prev {
                for (i, (a, b)) in p.iter().zip(&report.applied).enumerate() {
                    let jump = (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
                    assert!(
                        jump <= limit * (1.0 + 1e-6),
                        "seed {seed}, slot {k}, vehicle {i}: input changed by {jump} > {limit}"
                    );
                }
            }
            prev = Some(report.applied.clone());
        }
    }
}

#[test]
fn the_pushed_lossy_fleet_keeps_the_truth() {
    let mut fleet = SimFleet::new(setup(39)).unwrap();
    for k in 1..=10 {
        fleet.step().unwrap();
        assert!(fleet.all_contain_truth().unwrap(), "slot {k}");
    }
}
