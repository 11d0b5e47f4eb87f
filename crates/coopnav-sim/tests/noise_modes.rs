//! The harness's noise modes: noise at its extremes and a
//! sign pattern that pushes one vehicle the same way every slot. Each stays
//! inside the stated bounds, so the observers must contain the truth.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::Variant;
use coopnav_sim::{DisturbancePattern, NoiseMode, SimFleet, SimSetup};
use rand::SeedableRng;
use rand::rngs::StdRng;

#[test]
fn disturbance_patterns_stay_in_their_box() {
    let mut rng = StdRng::seed_from_u64(7);
    for pattern in [
        DisturbancePattern::Uniform,
        DisturbancePattern::Corners,
        DisturbancePattern::Fixed([1, -1]),
    ] {
        for _ in 0..200 {
            let w = pattern.draw(&mut rng, 0.25).unwrap();
            assert!(w.iter().all(|v| v.abs() <= 0.25), "{pattern:?}: {w:?}");
            if pattern != DisturbancePattern::Uniform {
                assert!(w.iter().all(|v| v.abs() > 0.2499), "{pattern:?}: {w:?}");
            }
            if let DisturbancePattern::Fixed(_) = pattern {
                assert!(w[0] > 0.0 && w[1] < 0.0);
            }
        }
    }
}

#[test]
fn a_pushed_vehicle_moves_by_the_corner_every_slot() {
    let mut setup = SimSetup::drone_paper(Variant::Ccg, 3);
    setup.noise_mode = NoiseMode::Push {
        vehicle: 1,
        signs: [-1, 1],
    };
    let mut fleet = SimFleet::new(setup.clone()).unwrap();
    let w = setup.disturbance;
    for _ in 0..6 {
        let before = fleet.truth();
        let report = fleet.step().unwrap();
        let after = fleet.truth();
        let dt = setup.config.dt;
        let u = &report.applied[1];
        for a in 0..2 {
            let moved = after[1][a] - before[1][a] - dt * u[a];
            let expected = if a == 0 { -w } else { w };
            assert!(
                (moved - expected).abs() < 1e-6 * w.max(1.0),
                "axis {a}: {moved}"
            );
        }
        assert!(fleet.all_contain_truth().unwrap());
    }
}

#[test]
fn observers_contain_the_truth_under_every_mode() {
    for mode in [
        NoiseMode::Extremes,
        NoiseMode::Push {
            vehicle: 0,
            signs: [1, 1],
        },
        NoiseMode::Push {
            vehicle: 2,
            signs: [-1, 1],
        },
    ] {
        for variant in [Variant::Ccg, Variant::ConstrainedZonotope] {
            let mut setup = SimSetup::drone_paper(variant, 11);
            setup.noise_mode = mode;
            let mut fleet = SimFleet::new(setup).unwrap();
            for k in 1..=8 {
                fleet.step().unwrap();
                assert!(
                    fleet.all_contain_truth().unwrap(),
                    "{mode:?} {variant:?} k = {k}"
                );
            }
        }
    }
}
