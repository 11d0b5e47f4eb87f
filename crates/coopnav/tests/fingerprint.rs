//! The configuration fingerprint of configurations that set every optional
//! part (recovery, loss-tolerant synchronization, a reduction budget),
//! pinned: nodes of two builds must agree on it, or they reject each
//! other's frames. (The paper's configurations are pinned in
//! `scenarios/tests/fingerprint.rs`.)
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::auth::config_fingerprint;
use coopnav::{FleetConfig, Recovery, ReferenceVelocity};

fn every_part() -> FleetConfig {
    let mut c = FleetConfig::default().loss_tolerant().real_time();
    c.recovery = Some(Recovery {
        after_faults: 3,
        area: ([1.0, -2.0], 50.0),
        whole_fleet: true,
    });
    c.reference = ReferenceVelocity::Turning {
        speed: 0.5,
        course: 0.25,
        turn_rate: 0.01,
    };
    c.fleet_id = 9;
    c
}

/// Measured on 2026-12-18, before `FleetConfig::canonical_words` became an
/// exhaustive destructuring.
#[test]
fn fingerprints_are_pinned() {
    assert_eq!(
        config_fingerprint(&FleetConfig::default()),
        0x59cd_a010_b080_3206
    );
    assert_eq!(config_fingerprint(&every_part()), 0x4871_2f94_691d_99c2);
    let mut c = every_part();
    c.reference = ReferenceVelocity::Constant {
        velocity: [0.1, 0.2],
    };
    assert_eq!(config_fingerprint(&c), 0xbb67_c10e_1fa0_85ec);
}

/// The worker threads of a reduction change no result, so they are not
/// part of the fingerprint: nodes with different core counts still agree.
#[test]
fn the_thread_count_is_not_fingerprinted() {
    let mut c = every_part();
    c.reduction.threads = 7;
    assert_eq!(config_fingerprint(&c), config_fingerprint(&every_part()));
}

/// The coupling window changes the sets, so the window in effect is
/// fingerprinted; one that covers the fleet (`N − 1` or more) changes no
/// set and hashes as no window, as configurations did before it existed.
#[test]
fn the_coupling_window_in_effect_is_fingerprinted() {
    let mut c = FleetConfig::default();
    assert_eq!(c.n_vehicles, 4);
    let none = config_fingerprint(&c);
    assert_eq!(none, 0x59cd_a010_b080_3206);
    c.reduction.window = Some(3);
    assert_eq!(config_fingerprint(&c), none);
    c.reduction.window = Some(2);
    let two = config_fingerprint(&c);
    assert_ne!(two, none);
    c.reduction.window = Some(1);
    assert_ne!(config_fingerprint(&c), two);
}
