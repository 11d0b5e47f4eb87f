//! Steady-state cost of a long mission: every node's slot
//! of a CCG fleet timed over `steps` slots, reported per window of 40 slots
//! as a markdown table. A node's slot is timed in two parts: what the slot
//! waits for (`Node::respond`: the broadcast and the inputs) and the
//! reduction run after it (`Node::settle`); the table gives both and their
//! sum, the node's CPU in the slot.
//!
//! `cargo run --release -p coopnav-sim --example long_mission -- [n] [steps] [seed] [settings…]`
//!
//! Settings, applied in order: `real-time` ([`coopnav::FleetConfig::real_time`]),
//! `order=K` (the working order of [`coopnav::Reduction`]; default `n_max`),
//! `template=F` (its template share), `threads=T` (its threads),
//! `window=K` (its coupling window), `full` (no coupling window),
//! `polygon=K0,TOL` (the broadcast polygon's initial directions and
//! refinement tolerance), `area=S` (slots between area samples, default 20).
//!
//! `n = 4` is the paper's AUV configuration (`SimSetup::auv_paper`), any other
//! `n` is `SimSetup::circle(n, …)`. The fleet harness (`coopnav_sim`) steps
//! the nodes on one thread, on a perfect link, and times each
//! `Node::respond` and `Node::settle` (`NodeSlotReport::respond_seconds`,
//! `NodeSlotReport::settle_seconds`).
//! The own-set areas (`position_set(i)?.area_bounds(0.05, 32)?.outer`, mean
//! over the nodes) are computed every 20 slots, outside the timed steps.
//! Rows are printed as soon as their window is complete; a progress line per
//! slot goes to stderr.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{NodeEvent, Variant};
use coopnav_sim::{SimFleet, SimSetup};
use std::time::Instant;

const WINDOW: u64 = 40;
const AREA_EVERY: u64 = 20;

/// One slot's measurements.
struct Slot {
    /// Broadcaster's `respond` [s].
    broadcast: f64,
    /// Receivers' `respond` [s].
    receive: Vec<f64>,
    /// `settle` of the nodes of this slot with a `Reduced` event [s each].
    reduced: Vec<f64>,
    /// `respond + settle` of every node of this slot [s each].
    node_cpu: Vec<f64>,
    /// Sum of all nodes' `respond + settle` of this slot [s].
    total: f64,
    /// Largest fleet set among the nodes after the slot (n_g, n_c).
    size: (usize, usize),
    /// Skipped updates (`Fault` events) of this slot.
    faults: usize,
    /// Mean own-set area after the slot, if measured.
    area: Option<f64>,
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NAN, f64::max)
}

fn ms(x: f64) -> String {
    if x.is_nan() {
        "–".into()
    } else if x < 0.01 {
        format!("{:.2}", 1e3 * x)
    } else {
        format!("{:.0}", 1e3 * x)
    }
}

fn row(first: u64, slots: &[Slot]) {
    let last = first + slots.len() as u64 - 1;
    let mut b: Vec<f64> = slots.iter().map(|s| s.broadcast).collect();
    let mut r: Vec<f64> = slots.iter().flat_map(|s| s.receive.clone()).collect();
    let red: Vec<f64> = slots.iter().flat_map(|s| s.reduced.clone()).collect();
    let total: f64 = slots.iter().map(|s| s.total).sum();
    // `+ 0.0`: an empty float sum is −0.
    let red_sum: f64 = red.iter().sum::<f64>() + 0.0;
    let (ng_lo, ng_hi) = slots.iter().fold((usize::MAX, 0), |(lo, hi), s| {
        (lo.min(s.size.0), hi.max(s.size.0))
    });
    let nc_hi = slots.iter().map(|s| s.size.1).max().unwrap_or(0);
    let areas: Vec<f64> = slots.iter().filter_map(|s| s.area).collect();
    let area = if areas.is_empty() {
        "–".to_string()
    } else {
        format!("{:.3}", areas.iter().sum::<f64>() / areas.len() as f64)
    };
    let faults: usize = slots.iter().map(|s| s.faults).sum();
    let (bmax, rmax) = (max(&b), max(&r));
    let cpu: Vec<f64> = slots.iter().flat_map(|s| s.node_cpu.clone()).collect();
    let mut red_sorted = red.clone();
    println!(
        "| {first}–{last} | {ng_lo}–{ng_hi} / ≤ {nc_hi} | {} / {} | {} / {} | {} | {:.0} % | {} / {} | {} | {area} | {faults} |",
        ms(median(&mut b)),
        ms(bmax),
        ms(median(&mut r)),
        ms(rmax),
        red.len(),
        100.0 * red_sum / total.max(f64::MIN_POSITIVE),
        ms(median(&mut red_sorted)),
        ms(max(&red)),
        ms(max(&cpu)),
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(4);
    let steps: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(400);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut setup = if n == 4 {
        SimSetup::auv_paper(Variant::Ccg, seed)
    } else {
        SimSetup::circle(n, Variant::Ccg, seed)
    };
    let mut area_every = AREA_EVERY;
    for arg in args.iter().skip(4) {
        let (key, value) = arg.split_once('=').unwrap_or((arg.as_str(), ""));
        let c = &mut setup.config;
        let bad = || format!("cannot read `{arg}`");
        match key {
            "real-time" => *c = c.clone().real_time(),
            "order" => c.reduction.working_order = Some(value.parse().map_err(|_| bad())?),
            "template" => c.reduction.template_fraction = value.parse().map_err(|_| bad())?,
            "threads" => c.reduction.threads = value.parse().map_err(|_| bad())?,
            "window" => c.reduction.window = Some(value.parse().map_err(|_| bad())?),
            "full" => c.reduction.window = None,
            "polygon" => {
                let (k0, tol) = value.split_once(',').ok_or_else(bad)?;
                c.polygon.initial_directions = k0.parse().map_err(|_| bad())?;
                c.polygon.refine_tolerance = tol.parse().map_err(|_| bad())?;
            }
            "area" => area_every = value.parse().map_err(|_| bad())?,
            _ => return Err(format!("unknown argument `{arg}`").into()),
        }
    }
    setup.threads = 1;
    let config = setup.config.clone();
    let mut fleet = SimFleet::new(setup)?;

    println!(
        "N = {n}, {steps} slots, seed {seed}, n_max = {}, working order {}, template share {}, \
         polygon {}→{} directions to {}, reduction threads {}, n_transmit = {}; step times in ms",
        config.n_max,
        config.reduction_order(),
        config.reduction.template_fraction,
        config.polygon.initial_directions,
        config.polygon.max_directions,
        config.polygon.refine_tolerance,
        config.reduction.threads,
        config.n_transmit
    );
    println!();
    println!(
        "| slots | fleet set n_g / n_c | broadcaster's respond, median / max | receivers' respond, median / max | reductions | reduction share of CPU | reduction (settle), median / max | slowest node slot (respond + settle) | mean own-set area [m²] | faults |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut window: Vec<Slot> = Vec::new();
    let mut first = 1;
    let run = Instant::now();
    for k in 1..=steps {
        // The harness steps the broadcaster, then every receiver, one thread,
        // and times each Node::respond and Node::settle.
        let report = fleet.step()?;
        let s = coopnav::broadcaster(k, n);
        let mut slot = Slot {
            broadcast: 0.0,
            receive: Vec::with_capacity(n - 1),
            reduced: Vec::new(),
            node_cpu: Vec::with_capacity(n),
            total: 0.0,
            size: (0, 0),
            faults: 0,
            area: None,
        };
        for r in report.observer(0) {
            let (out, t, settle) = (&r.output, r.respond_seconds, r.settle_seconds);
            if r.vehicle == s {
                slot.broadcast = t;
            } else {
                slot.receive.push(t);
            }
            slot.total += t + settle;
            slot.node_cpu.push(t + settle);
            if out
                .events
                .iter()
                .any(|e| matches!(e, NodeEvent::Reduced { .. }))
            {
                slot.reduced.push(settle);
            }
            for e in &out.events {
                if matches!(e, NodeEvent::Fault { .. } | NodeEvent::Fallback { .. }) {
                    eprintln!("  vehicle {}: {e:?}", r.vehicle);
                }
            }
            slot.faults += out
                .events
                .iter()
                .filter(|e| matches!(e, NodeEvent::Fault { .. }))
                .count();
        }
        for (_, node) in fleet.live_nodes(0) {
            let set = node.fleet_set();
            slot.size.0 = slot.size.0.max(set.n_generators());
            slot.size.1 = slot.size.1.max(set.n_constraints());
        }
        if k % area_every == 0 {
            let mut sum = 0.0;
            for (i, node) in fleet.live_nodes(0) {
                sum += node.position_set(i)?.area_bounds(0.05, 32)?.outer;
            }
            slot.area = Some(sum / n as f64);
        }
        eprintln!(
            "k = {k:4}: n_g = {:5}, n_c = {:5}, broadcaster {:8.1} ms, slowest receiver {:8.1} ms{}{}  [{:.0} s]",
            slot.size.0,
            slot.size.1,
            1e3 * slot.broadcast,
            1e3 * max(&slot.receive),
            if slot.reduced.is_empty() {
                String::new()
            } else {
                format!(
                    ", {} reduced (slowest {:.1} ms)",
                    slot.reduced.len(),
                    1e3 * max(&slot.reduced)
                )
            },
            slot.area
                .map_or(String::new(), |a| format!(", area {a:.3}")),
            run.elapsed().as_secs_f64(),
        );
        window.push(slot);
        if k % WINDOW == 0 || k == steps {
            row(first, &window);
            window.clear();
            first = k + 1;
        }
    }
    Ok(())
}
