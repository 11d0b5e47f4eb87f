//! The compute of the loss-tolerant mode's replay: total time of the node
//! steps (all nodes, no area queries) of a run in the paper's mode and in the
//! loss-tolerant mode at p = 0 and p = 0.2, and the replayed slots per step.
//!
//! `cargo run --release -p coopnav-sim --example step_cost -- [steps] [seeds]`
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{NodeEvent, Variant};
use coopnav_sim::{Link, SimFleet, SimSetup};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let steps: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(40);
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    println!("| experiment | mode | step time per node [ms] | replayed slots per node step |");
    println!("|---|---|---|---|");
    for experiment in ["auv", "drone"] {
        for (label, tolerant, p) in [
            ("paper", false, 0.0),
            ("tolerant, p = 0", true, 0.0),
            ("tolerant, p = 0.2", true, 0.2),
        ] {
            let mut time = 0.0;
            let mut node_steps = 0usize;
            let mut replayed = 0usize;
            for seed in 0..seeds {
                let mut setup = if experiment == "drone" {
                    SimSetup::drone_paper(Variant::Ccg, seed)
                } else {
                    SimSetup::auv_paper(Variant::Ccg, seed)
                };
                if tolerant {
                    setup = setup.loss_tolerant();
                }
                setup.link = Link::lossy(p);
                let mut fleet = SimFleet::new(setup)?;
                for _ in 0..steps {
                    let t0 = Instant::now();
                    let report = fleet.step()?;
                    time += t0.elapsed().as_secs_f64();
                    for out in report.observer(0).map(|r| &r.output) {
                        node_steps += 1;
                        for e in &out.events {
                            if let NodeEvent::Replayed { slots, .. } = e {
                                replayed += slots;
                            }
                        }
                    }
                }
            }
            println!(
                "| {experiment} | {label} | {:.2} | {:.2} |",
                1e3 * time / node_steps.max(1) as f64,
                replayed as f64 / node_steps.max(1) as f64
            );
        }
    }
    Ok(())
}
