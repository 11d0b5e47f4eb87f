//! Recovery after a broken assumption, over seeds: the
//! paper's drones on single integrators, a true disturbance of `0.3` against
//! the assumed `0.1` in slots 1–8, then within the bound. For each seed, the
//! last slot after the bad stretch in which some node's set misses the truth
//! (`–`: none), with and without a recovery policy, and the re-acquisitions.
//!
//! `cargo run --release -p coopnav-sim --example recovery_sweep -- [seeds] [slots]`
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{NodeEvent, Recovery, Variant};
use coopnav_sim::{SimFleet, SimSetup};

const BAD_UNTIL: u64 = 8;

fn run(
    recovery: Option<Recovery>,
    seed: u64,
    slots: u64,
) -> Result<(Option<u64>, usize, u64), Box<dyn std::error::Error>> {
    let mut setup = SimSetup::drone_paper(Variant::Ccg, seed);
    setup.config.recovery = recovery;
    setup.disturbance = 0.3;
    let mut fleet = SimFleet::new(setup)?;
    let (mut last_miss, mut reacquired, mut misses) = (None, 0, 0);
    for k in 1..=slots {
        if k == BAD_UNTIL + 1 {
            for v in fleet.vehicles_mut() {
                v.set_w_max(0.1)?;
            }
        }
        let report = fleet.step()?;
        reacquired += report
            .observer(0)
            .flat_map(|r| &r.output.events)
            .filter(|e| matches!(e, NodeEvent::Reacquired { .. }))
            .count();
        if k > BAD_UNTIL && !fleet.all_contain_truth()? {
            last_miss = Some(k);
            misses += 1;
        }
    }
    Ok((last_miss, reacquired, misses))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let slots: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(40);
    let policy = Recovery {
        after_faults: 2,
        area: ([0.0, 0.0], 30.0),
        whole_fleet: true,
    };
    println!(
        "bad data in slots 1–{BAD_UNTIL}, {slots} slots; slots after {BAD_UNTIL} with a miss / the last one"
    );
    println!();
    println!("| seed | without recovery | with recovery | re-acquisitions |");
    println!("|---|---|---|---|");
    let (mut back_with, mut back_without) = (Vec::new(), Vec::new());
    for seed in 1..=seeds {
        let (a, _, na) = run(None, seed, slots)?;
        let (b, r, nb) = run(Some(policy), seed, slots)?;
        let show = |last: Option<u64>, n: u64| {
            last.map_or("–".to_string(), |k| format!("{n} / k = {k}"))
        };
        println!("| {seed} | {} | {} | {r} |", show(a, na), show(b, nb));
        back_without.push(a.map_or(0, |k| k - BAD_UNTIL));
        back_with.push(b.map_or(0, |k| k - BAD_UNTIL));
    }
    let summary = |v: &mut Vec<u64>| {
        v.sort_unstable();
        (v[v.len() / 2], v[v.len() - 1])
    };
    let (m0, x0) = summary(&mut back_without);
    let (m1, x1) = summary(&mut back_with);
    println!();
    println!(
        "slots until the last miss after the bad stretch (0: none), median / max: without {m0} / {x0}, with {m1} / {x1}"
    );
    Ok(())
}
