//! The configuration fingerprint (`coopnav::auth::config_fingerprint`) of
//! the paper's two configurations, pinned: a refactoring of `FleetConfig` or
//! of the scenario file that changes it would split a fleet of old and new
//! nodes, which reject each other's frames.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::Variant;
use coopnav::auth::config_fingerprint;
use scenarios::config::{Kind, LinkMode, ScenarioConfig};

fn fingerprints(kind: Kind) -> Vec<(String, u64)> {
    let mut cfg = ScenarioConfig::builtin(kind).unwrap();
    let mut out = Vec::new();
    for mode in [LinkMode::Paper, LinkMode::Tolerant] {
        cfg.link.mode = Some(mode);
        for v in Variant::ALL {
            let fc = cfg.run_fleet_config(v).unwrap();
            out.push((format!("{mode:?} {v:?}"), config_fingerprint(&fc)));
        }
    }
    cfg.fleet.real_time = true;
    let fc = cfg.run_fleet_config(Variant::Ccg).unwrap();
    out.push(("Tolerant Ccg real_time".into(), config_fingerprint(&fc)));
    out
}

/// Measured on 2026-12-18, before `FleetConfig::canonical_words` became an
/// exhaustive destructuring.
#[test]
fn the_paper_configurations_keep_their_fingerprints() {
    let auv = [
        ("Paper Ccg", 0x17f5_15e2_3427_3d21),
        ("Paper ConstrainedZonotope", 0xdaf4_4b61_ac33_6c41),
        ("Paper NonCooperative", 0xa48f_ab93_3d7c_bee7),
        ("Tolerant Ccg", 0x5327_ae31_5147_447f),
        ("Tolerant ConstrainedZonotope", 0x2d86_dedb_0146_bcf3),
        ("Tolerant NonCooperative", 0x790c_1a32_89a0_dfe5),
        ("Tolerant Ccg real_time", 0x41ef_0f46_9a75_f278),
    ];
    let drone = [
        ("Paper Ccg", 0x5a0a_856c_ae62_d113),
        ("Paper ConstrainedZonotope", 0x0347_561e_7ad4_0199),
        ("Paper NonCooperative", 0xcc74_0a33_a0fb_5a55),
        ("Tolerant Ccg", 0x4cc3_ba33_c8ec_113c),
        ("Tolerant ConstrainedZonotope", 0xfaa6_3c62_6ec7_7312),
        ("Tolerant NonCooperative", 0x4557_eab8_d700_c333),
        ("Tolerant Ccg real_time", 0xa5a0_375b_1df6_71a3),
    ];
    for (kind, pinned) in [(Kind::Auv, &auv), (Kind::Drone, &drone)] {
        let got = fingerprints(kind);
        let want: Vec<(String, u64)> = pinned.iter().map(|(l, f)| (l.to_string(), *f)).collect();
        assert_eq!(got, want, "{kind:?}");
    }
}
