//! Behavioural tests of the Medusa model and its velocity tracker.

use std::f64::consts::{FRAC_PI_2, PI};

use rand::SeedableRng;
use rand::rngs::StdRng;

use super::*;
use crate::{max_course_change, measure_tracking_error, simulate};

const DT: f64 = 0.5;

fn rng() -> StdRng {
    StdRng::seed_from_u64(2024)
}

fn polar(angle: f64, speed: f64) -> [f64; 2] {
    [speed * angle.cos(), speed * angle.sin()]
}

/// Runs `n` periods of a constant command.
fn run_constant(auv: &mut Medusa, u: [f64; 2], n: usize) {
    let mut rng = rng();
    for _ in 0..n {
        auv.step(u, DT, &mut rng).unwrap();
    }
}

#[test]
fn steady_state_surge_speed_equals_commanded_speed() {
    for (speed, course) in [(0.2, 0.0), (0.5, 1.0), (1.0, -2.5)] {
        // From rest, heading already on course: pure surge acceleration.
        let mut auv = Medusa::with_defaults(MedusaState::at_rest([0.0, 0.0], course)).unwrap();
        run_constant(&mut auv, polar(course, speed), 160); // 80 s
        let s = auv.state();
        assert!((s.u - speed).abs() < 1e-6, "speed {speed}: u = {}", s.u);
        assert!(s.v.abs() < 1e-9 && s.r.abs() < 1e-9, "{s:?}");
        let vel = s.inertial_velocity();
        let want = polar(course, speed);
        assert!((vel[0] - want[0]).abs() < 1e-6 && (vel[1] - want[1]).abs() < 1e-6);
    }
}

#[test]
fn surge_from_rest_matches_closed_form() {
    // With d_u = 0: m_u u̇ = d_uu (s² − u²)  ⇒  u(t) = s tanh(k s t), x(t) = ln cosh(k s t) / k,
    // k = d_uu / m_u.
    let p = MedusaParams::default();
    let s = 0.5;
    let k = p.d_uu / p.m_u;
    let mut auv = Medusa::with_defaults(MedusaState::at_rest([0.0, 0.0], 0.0)).unwrap();
    let mut rng = rng();
    for n in 1..=20 {
        auv.step([s, 0.0], DT, &mut rng).unwrap();
        let t = n as f64 * DT;
        assert!((auv.state().u - s * (k * s * t).tanh()).abs() < 1e-10);
        assert!((auv.state().x - (k * s * t).cosh().ln() / k).abs() < 1e-10);
    }
}

#[test]
fn command_beyond_thrust_limit_settles_at_sustainable_speed() {
    let mut auv = Medusa::with_defaults(MedusaState::at_rest([0.0, 0.0], 0.0)).unwrap();
    run_constant(&mut auv, [1.5, 0.0], 120);
    let sustainable = auv.tracker().max_sustainable_speed(auv.params());
    assert!(
        (auv.state().u - sustainable).abs() < 1e-6,
        "{}",
        auv.state().u
    );
    assert_eq!(auv.last_surge_force(), 30.0);
    assert!(sustainable < 1.5);
}

#[test]
fn heading_converges_to_commanded_course() {
    for (start, course) in [(0.0, FRAC_PI_2), (0.0, -2.5), (1.0, -1.0), (2.0, 3.1)] {
        let mut auv = Medusa::with_defaults(MedusaState::at_rest([0.0, 0.0], start)).unwrap();
        run_constant(&mut auv, polar(course, 0.5), 80); // 40 s
        let s = auv.state();
        let err = wrap_angle(course - s.heading);
        assert!(
            err.abs() < 1e-4,
            "start {start} course {course}: error {err}"
        );
        assert!(s.heading > -PI && s.heading <= PI);
        assert!(s.r.abs() < 1e-4);
        let vel = s.inertial_velocity();
        let want = polar(course, 0.5);
        assert!((vel[0] - want[0]).abs() < 1e-4 && (vel[1] - want[1]).abs() < 1e-4);
    }
}

#[test]
fn heading_turns_the_short_way_across_pi() {
    // From θ = 3.0 to the course −3.0: the short way is +0.28 rad through π; the long way
    // would sweep through 0.
    let mut auv = Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], polar(3.0, 0.5))).unwrap();
    let mut rng = rng();
    let mut min_abs = f64::INFINITY;
    for _ in 0..60 {
        auv.step(polar(-3.0, 0.5), DT, &mut rng).unwrap();
        min_abs = min_abs.min(auv.state().heading.abs());
    }
    assert!(min_abs > 2.5, "went the long way: min |θ| = {min_abs}");
    assert!(wrap_angle(auv.state().heading + 3.0).abs() < 1e-4);
}

#[test]
fn heading_reference_is_held_when_commanded_speed_is_zero() {
    let mut auv = Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], [0.0, 0.5])).unwrap();
    let mut rng = rng();
    auv.step([0.0, 0.5], DT, &mut rng).unwrap();
    assert_eq!(auv.heading_reference(), Some(FRAC_PI_2));
    // Tiny commands in another direction: the reference does not jump to their angle.
    for _ in 0..40 {
        auv.step([-1e-4, 0.0], DT, &mut rng).unwrap();
    }
    assert_eq!(auv.heading_reference(), Some(FRAC_PI_2));
    assert!((auv.state().heading - FRAC_PI_2).abs() < 1e-6);
    // Without any previous reference, the current heading is held.
    let mut fresh = Medusa::with_defaults(MedusaState::at_rest([0.0, 0.0], 0.7)).unwrap();
    fresh.step([0.0, 0.0], DT, &mut rng).unwrap();
    assert_eq!(fresh.heading_reference(), Some(0.7));
    assert_eq!(fresh.state().heading, 0.7);
    assert_eq!(fresh.position(), [0.0, 0.0]);
}

#[test]
fn drag_stops_an_unpowered_vehicle() {
    let p = MedusaParams::default();
    let start = MedusaState {
        u: 1.0,
        v: 0.3,
        r: 0.5,
        ..MedusaState::default()
    };
    let mut auv = Medusa::with_defaults(start).unwrap();
    let mut energy = start.kinetic_energy(&p);
    for _ in 0..240 {
        auv.step_open_loop(0.0, 0.0, DT).unwrap();
        let e = auv.state().kinetic_energy(&p);
        assert!(e < energy, "energy must decrease: {e} >= {energy}");
        energy = e;
    }
    let s = auv.state();
    // Linear drag kills sway and yaw exponentially; with d_u = 0 the surge only decays
    // like 1/(1 + d_uu u₀ t / m_u), about 0.015 m/s after 120 s, and never reverses.
    assert!(s.v.abs() < 1e-6 && s.r.abs() < 1e-6, "{s:?}");
    assert!(s.u > 0.0 && s.u < 0.02, "{s:?}");
    assert!(energy < 1e-3 * start.kinetic_energy(&p));
}

#[test]
fn unpowered_surge_decay_matches_closed_form() {
    // m_u u̇ = −d_uu u²  ⇒  u(t) = u₀ / (1 + k u₀ t), x(t) = ln(1 + k u₀ t) / k, k = d_uu/m_u.
    let p = MedusaParams::default();
    let k = p.d_uu / p.m_u;
    let u0 = 0.8;
    let start = MedusaState {
        u: u0,
        ..MedusaState::default()
    };
    let mut auv = Medusa::with_defaults(start).unwrap();
    auv.step_open_loop(0.0, 0.0, 10.0).unwrap();
    assert!((auv.state().u - u0 / (1.0 + k * u0 * 10.0)).abs() < 1e-10);
    assert!((auv.state().x - (1.0 + k * u0 * 10.0).ln() / k).abs() < 1e-10);
}

#[test]
fn closed_loop_zero_command_also_stops() {
    let mut auv = Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], [0.5, 0.0])).unwrap();
    run_constant(&mut auv, [0.5, 0.0], 4);
    run_constant(&mut auv, [0.0, 0.0], 200);
    let s = auv.state();
    assert_eq!(auv.last_surge_force(), 0.0);
    assert!(s.u > 0.0 && s.u < 0.02 && s.heading.abs() < 1e-9, "{s:?}");
}

#[test]
fn invalid_parameters_and_inputs_are_errors() {
    let p = MedusaParams::default();
    let t = VelocityTracker::default();
    let s = MedusaState::default();
    assert!(Medusa::new(MedusaParams { m_u: -50.0, ..p }, t, s).is_err());
    assert!(
        Medusa::new(
            MedusaParams {
                d_vv: f64::NAN,
                ..p
            },
            t,
            s
        )
        .is_err()
    );
    assert!(Medusa::new(p, VelocityTracker { k_r: -5.0, ..t }, s).is_err());
    assert!(
        Medusa::new(
            p,
            t,
            MedusaState {
                heading: f64::NAN,
                ..s
            }
        )
        .is_err()
    );
    let auv = Medusa::new(p, t, s).unwrap();
    assert!(auv.clone().with_rk4_step(0.0).is_err());
    assert!(auv.clone().with_rk4_step(f64::NAN).is_err());
    assert!(auv.clone().with_rk4_step(-0.01).is_err());
    assert!(
        auv.clone()
            .with_current(OceanCurrent {
                mean: [0.0, 0.0],
                gust: -1.0
            })
            .is_err()
    );

    let mut auv = auv;
    let before = auv.clone();
    let mut rng = rng();
    assert!(matches!(
        auv.step([f64::NAN, 0.0], DT, &mut rng),
        Err(VehicleError::NonFinite { .. })
    ));
    assert!(matches!(
        auv.step([0.5, 0.0], -DT, &mut rng),
        Err(VehicleError::InvalidParameter { name: "period", .. })
    ));
    assert!(auv.step([0.5, f64::INFINITY], DT, &mut rng).is_err());
    assert!(auv.step_open_loop(f64::NAN, 0.0, DT).is_err());
    assert!(
        auv.set_state(MedusaState {
            u: f64::INFINITY,
            ..s
        })
        .is_err()
    );
    assert_eq!(
        auv, before,
        "a failed call must leave the vehicle unchanged"
    );
}

#[test]
fn divergence_is_reported_not_committed() {
    // A huge open-loop force with a huge step blows up the quadratic drag.
    let mut auv = Medusa::with_defaults(MedusaState::default())
        .unwrap()
        .with_rk4_step(10.0)
        .unwrap();
    let before = auv.clone();
    let r = auv.step_open_loop(1e300, 0.0, 100.0);
    assert!(matches!(r, Err(VehicleError::NonFinite { .. })), "{r:?}");
    assert_eq!(auv, before);
}

/// Final state after one long period from a turning start, with RK4 step `h`.
fn turn_endpoint(h: f64) -> [f64; 6] {
    let start = MedusaState::aligned([0.0, 0.0], [0.4, 0.0]);
    let mut auv = Medusa::with_defaults(start)
        .unwrap()
        .with_rk4_step(h)
        .unwrap();
    let mut rng = rng();
    // 0.5 rad course change: τ_r = 2.5 N·m, unsaturated; r > 0 and v < 0 throughout, so the
    // |·|· drag terms stay on one smooth branch.
    auv.step(polar(0.5, 0.4), 2.0, &mut rng).unwrap();
    auv.state().to_array()
}

fn max_diff(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn rk4_converges_at_fourth_order_on_the_turn() {
    let (a, b, c) = (turn_endpoint(0.2), turn_endpoint(0.1), turn_endpoint(0.05));
    let d1 = max_diff(&a, &b);
    let d2 = max_diff(&b, &c);
    assert!(d2 > 1e-11, "differences too small to measure: {d2}");
    let ratio = d1 / d2;
    assert!(
        (13.0..19.0).contains(&ratio),
        "ratio {ratio} (d1 {d1}, d2 {d2})"
    );
}

#[test]
fn rk4_converges_at_fourth_order_against_closed_form() {
    let p = MedusaParams::default();
    let (s, t) = (0.8, 4.0);
    let k = p.d_uu / p.m_u;
    let exact = (k * s * t).cosh().ln() / k;
    let err = |h: f64| {
        let mut auv = Medusa::with_defaults(MedusaState::at_rest([0.0, 0.0], 0.0))
            .unwrap()
            .with_rk4_step(h)
            .unwrap();
        auv.step([s, 0.0], t, &mut rng()).unwrap();
        (auv.state().x - exact).abs()
    };
    // Coarser steps are pre-asymptotic (h·2ks ≈ 0.7 at h = 0.8 gives a ratio of 8).
    let (e1, e2, e3) = (err(0.1), err(0.05), err(0.025));
    assert!(e3 > 1e-12, "error too small to measure: {e3}");
    for ratio in [e1 / e2, e2 / e3] {
        assert!(
            (13.0..19.0).contains(&ratio),
            "ratio {ratio} ({e1}, {e2}, {e3})"
        );
    }
}

#[test]
fn default_step_is_accurate() {
    // The default 0.01 s step agrees with a 4× finer one to well below a millimetre.
    let coarse = turn_endpoint(Medusa::DEFAULT_RK4_STEP);
    let fine = turn_endpoint(Medusa::DEFAULT_RK4_STEP / 4.0);
    assert!(max_diff(&coarse, &fine) < 1e-9);
}

#[test]
fn aligned_start_follows_the_single_integrator() {
    let inputs = vec![polar(0.3, 0.5); 40];
    let mut auv = Medusa::with_defaults(MedusaState::aligned([1.0, 2.0], inputs[0])).unwrap();
    let stats = measure_tracking_error(&mut auv, &inputs, DT, &mut rng()).unwrap();
    assert!(stats.max < 1e-12, "{}", stats.max);
}

#[test]
fn start_from_rest_violates_the_paper_bound_in_the_first_period() {
    let p = MedusaParams::default();
    let k = p.d_uu / p.m_u;
    let inputs = vec![[0.5, 0.0]; 10];
    let mut auv = Medusa::with_defaults(MedusaState::at_rest([0.0, 0.0], 0.0)).unwrap();
    let stats = measure_tracking_error(&mut auv, &inputs, DT, &mut rng()).unwrap();
    // First period: 0.25 m commanded, ln cosh(0.5 k · 0.5) / k travelled.
    let expected = 0.25 - (k * 0.5 * DT).cosh().ln() / k;
    assert!((stats.per_step[0] - expected).abs() < 1e-10);
    assert_eq!(stats.argmax, Some(0));
    assert!(!stats.keeps_bound(0.1));
    assert_eq!(stats.first_violation(0.1), Some(0));
}

/// Largest per-step error for a step change of course by `delta` at 0.5 m/s.
fn course_change_error(delta: f64) -> f64 {
    let mut inputs = vec![[0.5, 0.0]; 4];
    inputs.extend(vec![polar(delta, 0.5); 40]);
    let mut auv = Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], inputs[0])).unwrap();
    let stats = measure_tracking_error(&mut auv, &inputs, DT, &mut rng()).unwrap();
    assert!(stats.per_step[..4].iter().all(|&e| e < 1e-12));
    // The worst period is the one right after the change.
    assert_eq!(stats.argmax, Some(4));
    stats.max
}

#[test]
fn course_changes_within_the_guide_keep_the_bound() {
    let w_max = 0.1;
    let guide = max_course_change(0.5, DT, w_max);
    let below = course_change_error(0.95 * guide);
    let above = course_change_error(1.5 * guide);
    assert!(below <= w_max, "{below}");
    assert!(above > w_max, "{above}");
    // The error grows with the size of the change.
    assert!(course_change_error(0.2) < below);
    assert!(course_change_error(FRAC_PI_2) > above);
}

#[test]
fn steady_current_shows_up_as_tracking_error() {
    let c = [0.05, -0.1];
    let inputs = vec![[0.5, 0.0]; 20];
    let mut auv = Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], inputs[0]))
        .unwrap()
        .with_current(OceanCurrent::steady(c))
        .unwrap();
    let stats = measure_tracking_error(&mut auv, &inputs, DT, &mut rng()).unwrap();
    for w in &stats.residuals {
        assert!((w[0] - DT * c[0]).abs() < 1e-12 && (w[1] - DT * c[1]).abs() < 1e-12);
    }
}

#[test]
fn gusty_current_is_bounded_and_reproducible() {
    let current = OceanCurrent {
        mean: [0.0, 0.02],
        gust: 0.1,
    };
    let inputs = vec![[0.0, 0.4]; 30];
    let make = || {
        Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], inputs[0]))
            .unwrap()
            .with_current(current)
            .unwrap()
    };
    let a = simulate(&mut make(), &inputs, DT, &mut rng()).unwrap();
    let b = simulate(&mut make(), &inputs, DT, &mut rng()).unwrap();
    assert_eq!(a, b, "same seed, same run");
    let c = simulate(&mut make(), &inputs, DT, &mut StdRng::seed_from_u64(1)).unwrap();
    assert_ne!(a, c, "another seed, another run");
    let stats = crate::tracking_error(&a, &inputs, DT).unwrap();
    assert!(stats.max <= DT * (0.02 + 0.1) + 1e-12, "{}", stats.max);
    assert!(stats.max > DT * 0.05, "{}", stats.max);
}

#[test]
fn fleet_of_mixed_vehicles_through_the_trait() {
    let mut fleet: Vec<Box<dyn Vehicle>> = vec![
        Box::new(Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], [0.5, 0.0])).unwrap()),
        Box::new(crate::Drone::new([5.0, 0.0], 0.1).unwrap()),
    ];
    let mut rng = rng();
    for _ in 0..4 {
        for v in &mut fleet {
            v.step([0.5, 0.0], DT, &mut rng).unwrap();
        }
    }
    assert!((fleet[0].position()[0] - 1.0).abs() < 1e-12);
    assert!((fleet[1].position()[0] - 6.0).abs() <= 0.4 + 1e-12);
}

#[test]
fn slow_turns_keep_the_bound() {
    // Reference turning at 0.1 rad/s for 60 s: the heading lags by ≈ d_r ω / k_r.
    let inputs: Vec<_> = (0..120).map(|k| polar(0.1 * k as f64 * DT, 0.5)).collect();
    let mut auv = Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], inputs[0])).unwrap();
    let stats = measure_tracking_error(&mut auv, &inputs, DT, &mut rng()).unwrap();
    assert!(stats.keeps_bound(0.1), "{}", stats.max);
    assert!(
        stats.max > 1e-3,
        "a turning reference must leave some error: {}",
        stats.max
    );
}

#[test]
fn abrupt_stop_violates_the_bound_but_a_ramp_keeps_it() {
    let stop = |ramp: f64| {
        let mut inputs = vec![[0.5, 0.0]; 4];
        let mut u = [0.5, 0.0];
        for _ in 0..60 {
            u = crate::limit_reference_change(u, [0.0, 0.0], ramp);
            inputs.push(u);
        }
        let mut auv = Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], inputs[0])).unwrap();
        measure_tracking_error(&mut auv, &inputs, DT, &mut rng()).unwrap()
    };
    // No braking: after a step to zero the vehicle coasts ≈ 0.23 m in the next period.
    let abrupt = stop(f64::INFINITY);
    assert_eq!(abrupt.first_violation(0.1), Some(4));
    assert!(stop(0.02).keeps_bound(0.1));
}
