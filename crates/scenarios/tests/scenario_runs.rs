//! Shortened runs of both experiments meet the soundness and
//! synchronization checks.
#![allow(clippy::unwrap_used, unreachable_pub)]

mod common;

use coopnav::Variant;
use scenarios::config::Kind;
use scenarios::summary::{agent_areas, containment_percent};

#[test]
fn auv_short_run_is_sound_synchronized_and_tracks_within_w_max() {
    let cfg = common::short(Kind::Auv, 8);
    let r = common::run_with(&cfg, 2);
    assert_eq!(r.variants.len(), 2);
    assert_eq!(r.truth.len(), 9);
    for v in &r.variants {
        let label = v.variant.label();
        assert!(v.failures.is_empty(), "{label}: {:?}", v.failures);
        assert_eq!(containment_percent(v), "100%");
        // Two checks per node and slot, k = 0..=8.
        assert_eq!(v.checks, 2 * 4 * 9, "{label}");
        assert!(v.synchronized, "{label}: x̂ differs at {:?}", v.first_desync);
        assert!(v.faults.is_empty(), "{label}: {:?}", v.faults);
        assert_eq!(v.areas.len(), 9);
        // Vehicle 1's first useful broadcast (after its GPS fix) is at k = 5:
        // the followers' own sets shrink sharply there (Sec. 3.1, "2.5 s").
        for i in 1..4 {
            let a4 = v.areas[4].as_ref().unwrap()[i].outer;
            let a5 = v.areas[5].as_ref().unwrap()[i].outer;
            assert!(a5 < 0.5 * a4, "{label} agent {}: {a4} -> {a5}", i + 1);
        }
        assert!(
            v.sets
                .as_ref()
                .is_some_and(|s| s.k == 8 && s.polygons.len() == 4)
        );
    }
    // The Medusa tracks its references within the observer's w_max.
    assert!(r.max_tracking_error() <= r.w_max, "{:?}", r.tracking);
    assert!(r.max_tracking_error() > 0.0);
    // The CCG observer is never worse than the CZ one on the followers.
    let ccg = r.variant(Variant::Ccg).unwrap();
    let cz = r.variant(Variant::ConstrainedZonotope).unwrap();
    for i in 1..4 {
        let a = agent_areas(ccg, i, 4).unwrap();
        let b = agent_areas(cz, i, 4).unwrap();
        assert!(
            a.mean <= b.mean * 1.02,
            "agent {}: {} vs {}",
            i + 1,
            a.mean,
            b.mean
        );
    }
}

#[test]
fn drone_short_run_is_sound_and_cooperation_pays() {
    let cfg = common::short(Kind::Drone, 6);
    let r = common::run_with(&cfg, 2);
    assert_eq!(r.variants.len(), 3);
    for v in &r.variants {
        let label = v.variant.label();
        assert_eq!(containment_percent(v), "100%", "{label}: {:?}", v.failures);
        assert!(v.synchronized, "{label}");
        assert!(v.faults.is_empty(), "{label}: {:?}", v.faults);
    }
    assert!(r.max_tracking_error() <= r.w_max + 1e-12);
    let ccg = r.variant(Variant::Ccg).unwrap();
    let nc = r.variant(Variant::NonCooperative).unwrap();
    assert_eq!(
        nc.message_bytes, None,
        "the non-cooperative fleet never broadcasts"
    );
    assert!(ccg.message_bytes.is_some());
    for i in 0..3 {
        let a = agent_areas(ccg, i, 3).unwrap();
        let b = agent_areas(nc, i, 3).unwrap();
        assert!(
            b.mean > a.mean,
            "agent {}: coop {} vs non-coop {}",
            i + 1,
            a.mean,
            b.mean
        );
    }
}

#[test]
fn runs_are_reproducible_and_independent_of_the_thread_count() {
    let cfg = common::short(Kind::Drone, 3);
    let a = common::run_with(&cfg, 1);
    let b = common::run_with(&cfg, 3);
    assert_eq!(a.truth, b.truth);
    assert_eq!(a.inputs, b.inputs);
    for (va, vb) in a.variants.iter().zip(&b.variants) {
        assert_eq!(va.areas, vb.areas);
        assert_eq!(va.sets, vb.sets);
    }
    // A different seed gives a different trajectory.
    let mut other = cfg.clone();
    other.seed += 1;
    let c = common::run_with(&other, 2);
    assert_ne!(a.truth, c.truth);
}

#[test]
fn lossy_run_is_sound_and_reports_its_synchronization() {
    // `scenarios run --config drone --quick --loss 0.3`, shortened.
    let mut cfg = common::short(Kind::Drone, 6);
    cfg.variants = vec![coopnav::Variant::Ccg];
    cfg.link = scenarios::config::LinkSection::independent(0.3);
    let r = common::run_with(&cfg, 2);
    assert!(r.loss_tolerant);
    let v = &r.variants[0];
    assert_eq!(containment_percent(v), "100%", "{:?}", v.failures);
    assert_eq!(v.link.unreported_desync, 0);
    assert_eq!(r.counters.unreported_desync, 0);
    // Frames were lost, and every receiver-slot is accounted for.
    assert!(r.counters.lost > 0, "{:?}", r.counters);
    assert_eq!(
        r.counters.delivered + r.counters.lost + r.counters.rejected,
        6 * 2,
        "{:?}",
        r.counters
    );
    assert_eq!(v.link.delivered + v.link.missing, 6 * 2);
    assert_eq!(v.link.delivered, r.counters.delivered);
    assert_eq!(v.link.synchronized_slots, r.counters.synchronized_slots);
    let text = scenarios::summary::run_section(&r, &Default::default());
    assert!(
        text.contains("Link: independent loss p = 0.3, loss-tolerant mode"),
        "{text}"
    );
    assert!(
        !text.contains("CCG yes"),
        "a lossy run reports a fraction: {text}"
    );
    assert!(text.contains("slots after which"), "{text}");
    assert!(
        text.contains("0 desynchronizations left unreported"),
        "{text}"
    );

    // The AUVs too (USBL, GPS, the Medusa model).
    let mut cfg = common::short(Kind::Auv, 5);
    cfg.variants = vec![coopnav::Variant::Ccg];
    cfg.link = scenarios::config::LinkSection::independent(0.3);
    let r = common::run_with(&cfg, 2);
    let v = &r.variants[0];
    assert_eq!(containment_percent(v), "100%", "{:?}", v.failures);
    assert_eq!(v.link.unreported_desync, 0);
    assert!(r.counters.lost > 0, "{:?}", r.counters);
}

#[test]
fn paper_mode_run_reports_a_perfect_synchronized_link() {
    let cfg = common::short(Kind::Drone, 4);
    let r = common::run_with(&cfg, 2);
    assert!(!r.loss_tolerant);
    assert_eq!(r.counters.lost + r.counters.rejected, 0);
    assert_eq!(r.counters.delivered, 4 * 2);
    assert_eq!(r.counters.synchronized_slots, 4);
    for v in &r.variants {
        assert_eq!(v.link.synchronized_slots, 4, "{}", v.variant.label());
        assert_eq!(v.link.desync_events + v.link.resync_events, 0);
        assert_eq!(v.link.replays, 0);
    }
    let text = scenarios::summary::run_section(&r, &Default::default());
    assert!(text.contains("CCG yes, CZ yes, non-coop. yes"), "{text}");
    assert!(text.contains("Link: perfect, paper mode"), "{text}");
    // Every slot's driving nodes are timed, the broadcaster marked, and the
    // summary has one row per window.
    assert_eq!(r.node_times.slots.len(), 4);
    for (k, slot) in (1u64..).zip(&r.node_times.slots) {
        assert_eq!(slot.len(), 3);
        let s = coopnav::broadcaster(k, 3);
        for t in slot {
            assert_eq!(t.broadcaster, t.node == s);
            assert!(t.respond > 0.0 && t.settle >= 0.0);
        }
    }
    assert!(text.contains("| 1–4 |"), "{text}");
}
