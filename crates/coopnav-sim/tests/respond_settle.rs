//! `Node::respond` + `Node::settle` against `Node::step`: a node
//! may answer its slot first and reduce in the rest of it, or leave the
//! reduction to the next `respond`, and every output, event and set is the
//! same bit for bit.
//!
//! Two fleets of nodes run on the same truth, measurements and link: fleet A
//! calls `step`; fleet B calls `respond`, and then `settle` or not, as a
//! random policy says per node and slot. Small `n_max` makes reductions come
//! every few slots; the loss-tolerant mode adds frame loss and the replay log,
//! whose record of a slot depends on whether the slot reduced.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{Node, NodeEvent, SlotInput, Variant, broadcaster};
use coopnav_sim::{MeasurementModel, SimSetup, draw_measurements};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// The bits of what a node holds after a slot.
fn node_bits(node: &Node) -> (Vec<u64>, String, (usize, usize)) {
    let set = node.fleet_set();
    (
        node.controller_bits(),
        serde_json::to_string(set).unwrap(),
        (set.n_generators(), set.n_constraints()),
    )
}

/// Runs `steps` slots; `settle_now(k, i)` says whether fleet B settles node
/// `i` right after its `respond` in slot `k`. Returns the number of
/// reductions seen.
fn compare(
    setup: &SimSetup,
    steps: u64,
    loss: f64,
    settle_now: impl Fn(u64, usize) -> bool,
) -> usize {
    let config = setup.config.clone();
    let n = config.n_vehicles;
    let mut a: Vec<Node> = (0..n)
        .map(|i| {
            Node::new(
                i,
                config.clone(),
                &coopnav::auth::Credentials::for_simulation(0),
            )
            .unwrap()
        })
        .collect();
    let mut b = a.clone();
    let model = MeasurementModel::of(setup);
    let mut rng = StdRng::seed_from_u64(setup.seed);
    let mut truth = setup.truth.clone();
    let mut inputs: Vec<[f64; 2]> = a[0].inputs().to_vec();
    let mut events_a: Vec<Vec<NodeEvent>> = vec![Vec::new(); n];
    let mut events_b: Vec<Vec<NodeEvent>> = vec![Vec::new(); n];
    let mut reductions = 0;
    for k in 1..=steps {
        for (p, u) in truth.iter_mut().zip(&inputs) {
            for axis in 0..2 {
                let w = setup.disturbance * (2.0 * rng.random_range(0.0..1.0) - 1.0);
                p[axis] += config.dt * u[axis] + w;
            }
        }
        let s = broadcaster(k, n);
        let measurements = draw_measurements(&truth, s, &model, false, &mut rng);
        let lost: Vec<bool> = (0..n).map(|_| rng.random_range(0.0..1.0) < loss).collect();
        let input = |i: usize, frame: &Option<Vec<u8>>| SlotInput {
            k,
            received: match frame {
                Some(f) if i != s && !lost[i] => vec![f.clone()],
                _ => Vec::new(),
            },
            measurements: measurements[i].clone(),
            applied_inputs: None,
        };
        let out_a = a[s].step(input(s, &None)).unwrap();
        let out_b = b[s].respond(input(s, &None)).unwrap();
        assert_eq!(
            out_a.broadcast, out_b.broadcast,
            "k = {k}: broadcast differs"
        );
        let frame = out_a.broadcast.clone();
        let mut outs = vec![None; n];
        outs[s] = Some((out_a, out_b));
        for i in (0..n).filter(|&i| i != s) {
            let oa = a[i].step(input(i, &frame)).unwrap();
            let ob = b[i].respond(input(i, &frame)).unwrap();
            outs[i] = Some((oa, ob));
        }
        for (i, out) in outs.into_iter().enumerate() {
            let (mut oa, mut ob) = out.unwrap();
            assert_eq!(oa.inputs, ob.inputs, "k = {k}, node {i}: inputs differ");
            assert_eq!(
                oa.broadcast, ob.broadcast,
                "k = {k}, node {i}: broadcast differs"
            );
            reductions += oa
                .events
                .iter()
                .filter(|e| matches!(e, NodeEvent::Reduced { .. }))
                .count();
            events_a[i].append(&mut oa.events);
            events_b[i].append(&mut ob.events);
            if settle_now(k, i) {
                events_b[i].extend(b[i].settle());
                assert!(!b[i].has_pending_settle());
                assert_eq!(
                    node_bits(&a[i]),
                    node_bits(&b[i]),
                    "k = {k}, node {i}: state differs"
                );
            } else {
                // Not settled yet: the unreduced set, or the same set when
                // nothing was due.
                assert_eq!(a[i].controller_bits(), b[i].controller_bits());
            }
        }
        inputs = (0..n).map(|i| a[i].inputs()[i]).collect();
    }
    for i in 0..n {
        events_b[i].extend(b[i].settle());
        assert_eq!(
            node_bits(&a[i]),
            node_bits(&b[i]),
            "end, node {i}: state differs"
        );
        assert_eq!(events_a[i], events_b[i], "node {i}: event streams differ");
    }
    reductions
}

fn small(mut setup: SimSetup) -> SimSetup {
    setup.config.n_max = 4;
    setup
}

#[test]
fn settling_at_once_is_step() {
    let setup = small(SimSetup::auv_paper(Variant::Ccg, 3));
    let reductions = compare(&setup, 24, 0.0, |_, _| true);
    assert!(
        reductions >= 8,
        "only {reductions} reductions: the test must reduce"
    );
}

#[test]
fn leaving_every_reduction_to_the_next_respond_is_step() {
    let setup = small(SimSetup::drone_paper(Variant::Ccg, 5));
    let reductions = compare(&setup, 20, 0.0, |_, _| false);
    assert!(
        reductions >= 4,
        "only {reductions} reductions: the test must reduce"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, ..ProptestConfig::default() })]

    /// Any settle policy, paper or loss-tolerant mode, with frame loss.
    #[test]
    fn any_settle_policy_is_step(
        seed in 0u64..1000,
        tolerant in any::<bool>(),
        loss in prop_oneof![Just(0.0), 0.1f64..0.5],
        policy in any::<u64>(),
    ) {
        let mut setup = small(SimSetup::auv_paper(Variant::Ccg, seed));
        if tolerant {
            setup = setup.loss_tolerant();
        }
        let loss = if tolerant { loss } else { 0.0 };
        let reductions = compare(&setup, 16, loss, |k, i| (policy >> ((k as usize * 4 + i) % 64)) & 1 == 1);
        prop_assert!(reductions > 0);
    }
}
