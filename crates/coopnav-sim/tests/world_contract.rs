//! The world's contract (the crate docs): a driver of its own — sequential,
//! stepping its nodes with `Node::step`, queueing late frames itself, and
//! learning of restarts only as they happen (`World::node_down`,
//! `World::node_up`) — that follows the phases of a slot gives bit for bit
//! the run of the in-memory `SimFleet`, frames, sets, counters and all.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{Node, Variant};
use coopnav_sim::{
    Arrival, Delivery, FaultInjection, Link, Loss, NodeSlotReport, Restart, SimCounters, SimFleet,
    SimSetup, World,
};

/// Per slot, per observer, per live node: `(vehicle, controller bits, fleet set as JSON)`.
type Trace = Vec<Vec<(usize, usize, Vec<u64>, String)>>;

fn state(observer: usize, vehicle: usize, node: &Node) -> (usize, usize, Vec<u64>, String) {
    (
        observer,
        vehicle,
        node.controller_bits(),
        serde_json::to_string(node.fleet_set()).unwrap(),
    )
}

fn setup() -> SimSetup {
    let mut s = SimSetup::auv_paper(Variant::Ccg, 21).loss_tolerant();
    s.link = Link {
        loss: Loss::Independent(0.25),
        corrupt: 0.1,
        late: 0.15,
    };
    s.shadows = vec![Variant::ConstrainedZonotope];
    s.faults = FaultInjection {
        bad_range_at: Vec::new(),
        corrupt_message_at: vec![4],
    };
    s.restarts = vec![
        Restart {
            vehicle: 2,
            down_from: 4,
            up_at: Some(7),
            own_radius: 1.0,
            area: ([0.0, 0.0], 40.0),
        },
        Restart {
            vehicle: 3,
            down_from: 1,
            up_at: Some(5),
            own_radius: 2.0,
            area: ([0.0, 0.0], 40.0),
        },
    ];
    s.threads = 2;
    s
}

fn in_memory(setup: SimSetup, steps: u64) -> (Trace, SimCounters) {
    let mut fleet = SimFleet::new(setup).unwrap();
    let trace = (0..steps)
        .map(|_| {
            fleet.step().unwrap();
            (0..fleet.n_observers())
                .flat_map(|o| {
                    let live: Vec<_> = fleet.live_nodes(o).collect();
                    live.into_iter().map(move |(i, node)| state(o, i, node))
                })
                .collect()
        })
        .collect();
    (trace, fleet.counters())
}

/// A driver that plays every restart of `setup` as a run-time event.
fn own_driver(mut setup: SimSetup, steps: u64) -> (Trace, SimCounters) {
    let restarts = std::mem::take(&mut setup.restarts);
    let n = setup.config.n_vehicles;
    let configs: Vec<_> = (0..setup.n_observers())
        .map(|o| setup.observer_config(o).unwrap())
        .collect();
    let credentials = setup.credentials.clone();
    let mut world = World::new(setup).unwrap();
    let mut nodes: Vec<Vec<Option<Node>>> = configs
        .iter()
        .map(|c| {
            (0..n)
                .map(|i| Some(Node::new(i, c.clone(), &credentials).unwrap()))
                .collect()
        })
        .collect();
    let mut late: Vec<Vec<Vec<u8>>> = vec![Vec::new(); n];
    let mut trace = Trace::new();
    for k in 1..=steps {
        for r in &restarts {
            if k == r.down_from.max(1) {
                world.node_down(r.vehicle).unwrap();
                nodes.iter_mut().for_each(|o| o[r.vehicle] = None);
            }
            if r.up_at == Some(k) {
                let prior = world.node_up(r.vehicle, r.own_radius, r.area).unwrap();
                for (o, c) in configs.iter().enumerate() {
                    nodes[o][r.vehicle] =
                        Some(Node::join(r.vehicle, c.clone(), &credentials, &prior).unwrap());
                }
            }
        }
        let start = world.begin_slot().unwrap();
        assert!(start.went_down.is_empty() && start.joining.is_empty());
        let s = start.broadcaster;
        let mut reports = Vec::new();
        let mut frames = vec![None; configs.len()];
        for (o, observer) in nodes.iter_mut().enumerate() {
            if let Some(node) = observer[s].as_mut() {
                let out = node.step(start.input(o, s).unwrap()).unwrap();
                frames[o] = out.broadcast.clone().map(|b| start.in_transit(b));
                reports.push(NodeSlotReport::of(o, s, node, out, 0.0, 0.0));
            }
        }
        let late_prev = std::mem::replace(&mut late, vec![Vec::new(); n]);
        for (o, observer) in nodes.iter_mut().enumerate() {
            for (i, slot) in observer.iter_mut().enumerate() {
                let Some(node) = slot.as_mut().filter(|_| i != s) else {
                    continue;
                };
                let mut input = start.input(o, i).unwrap();
                if o == 0 {
                    input.received.extend(late_prev[i].iter().cloned());
                }
                if let Some(frame) = &frames[o] {
                    match start.delivery(o, i).unwrap().apply(frame) {
                        Arrival::Now(bytes) => input.received.push(bytes),
                        Arrival::NextSlot(bytes) => late[i].push(bytes),
                        Arrival::Never => {}
                    }
                }
                let out = node.step(input).unwrap();
                reports.push(NodeSlotReport::of(o, i, node, out, 0.0, 0.0));
            }
        }
        world.end_slot(&reports).unwrap();
        trace.push(
            nodes
                .iter()
                .enumerate()
                .flat_map(|(o, observer)| {
                    observer
                        .iter()
                        .enumerate()
                        .filter_map(move |(i, node)| node.as_ref().map(|node| state(o, i, node)))
                })
                .collect(),
        );
    }
    (trace, world.counters())
}

#[test]
fn a_driver_of_its_own_with_run_time_restarts_gives_the_in_memory_run() {
    let steps = 12;
    let (expected, counters) = in_memory(setup(), steps);
    let (got, got_counters) = own_driver(setup(), steps);
    assert_eq!(got.len(), expected.len());
    for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
        assert_eq!(a, b, "slot {}", k + 1);
    }
    assert_eq!(got_counters, counters);
    // The run exercised what it claims to: losses, rejections and restarts.
    assert!(counters.lost_messages > 0 && counters.rejected_messages > 0);
    assert_eq!(expected[0].iter().filter(|s| s.0 == 0).count(), 3);
    assert_eq!(
        expected[steps as usize - 1]
            .iter()
            .filter(|s| s.0 == 0)
            .count(),
        4
    );
}

#[test]
fn the_world_refuses_calls_out_of_turn() {
    let mut world = World::new(SimSetup::drone_paper(Variant::Ccg, 1)).unwrap();
    assert!(world.end_slot(&[]).is_err());
    assert!(world.node_down(3).is_err());
    world.begin_slot().unwrap();
    assert!(world.begin_slot().is_err());
    world.end_slot(&[]).unwrap();
    assert_eq!(world.slot(), 1);
}

#[test]
fn a_delivery_applies_to_a_frames_bytes_in_one_place() {
    let frame = vec![1u8, 2, 3, 4];
    assert_eq!(Delivery::OnTime.apply(&frame), Arrival::Now(frame.clone()));
    assert_eq!(Delivery::Lost.apply(&frame), Arrival::Never);
    assert_eq!(
        Delivery::Late.apply(&frame),
        Arrival::NextSlot(frame.clone())
    );
    // Byte `at % len` XOR mask, every other byte unchanged.
    assert_eq!(
        Delivery::Corrupted(6, 0x80).apply(&frame),
        Arrival::Now(vec![1, 2, 3 ^ 0x80, 4])
    );
    assert_eq!(
        Delivery::Corrupted(6, 0x80).apply(&[]),
        Arrival::Now(Vec::new())
    );
    // A late frame is lost to the shadow observers, the rest is as drawn.
    assert_eq!(Delivery::Late.for_observer(0), Delivery::Late);
    assert_eq!(Delivery::Late.for_observer(1), Delivery::Lost);
    assert_eq!(
        Delivery::Corrupted(1, 2).for_observer(2),
        Delivery::Corrupted(1, 2)
    );
}
