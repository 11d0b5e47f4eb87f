//! The loss campaign of `docs/results.md`: both experiments (single
//! integrators), both set families, the paper's mode and the loss-tolerant
//! mode over independent and bursty loss, several seeds. Prints a markdown
//! table: containment, unreported desynchronizations, mean own-set area
//! against the lossless paper-mode run, the longest and mean stretch of
//! unsynchronized slots, frames lost, and the frame size.
//!
//! `cargo run --release -p coopnav-sim --example loss_sweep -- [seeds] [auv_steps] [drone_steps] [paper]`
//! (`paper`: only the paper-mode rows).
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{Variant, broadcast_bytes};
use coopnav_sim::{GilbertElliott, Link, Loss, SimFleet, SimSetup};
use std::time::Instant;

struct Row {
    failures: usize,
    checks: usize,
    unreported: usize,
    area: f64,
    samples: usize,
    longest: u64,
    stretches: Vec<u64>,
    lost: usize,
    delivered: usize,
    bytes: usize,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let auv_steps: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(40);
    let drone_steps: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(20);
    let bursts = Loss::Bursts(GilbertElliott {
        good_to_bad: 0.1,
        bad_to_good: 0.3,
        loss_good: 0.02,
        loss_bad: 0.8,
    });
    let only_paper = args.get(4).is_some_and(|a| a == "paper");
    let mut links: Vec<(&str, bool, Loss)> = vec![
        ("paper, p = 0", false, Loss::None),
        (
            "paper, p = 0.1 (its assumption broken)",
            false,
            Loss::Independent(0.1),
        ),
        (
            "paper, p = 0.3 (its assumption broken)",
            false,
            Loss::Independent(0.3),
        ),
        ("tolerant, p = 0", true, Loss::None),
        ("tolerant, p = 0.05", true, Loss::Independent(0.05)),
        ("tolerant, p = 0.2", true, Loss::Independent(0.2)),
        ("tolerant, p = 0.5", true, Loss::Independent(0.5)),
        ("tolerant, bursts", true, bursts),
    ];
    if only_paper {
        links.retain(|(_, tolerant, _)| !tolerant);
    }
    println!(
        "| experiment | family | link | containment failures / checks | unreported desync | mean own area [m²] | vs paper p = 0 | longest unsynced stretch [slots] | mean stretch | frames lost / sent | bytes per frame |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let t0 = Instant::now();
    for (experiment, steps) in [("auv", auv_steps), ("drone", drone_steps)] {
        for variant in [Variant::Ccg, Variant::ConstrainedZonotope] {
            let mut reference = None;
            for (label, tolerant, loss) in &links {
                let mut row = Row {
                    failures: 0,
                    checks: 0,
                    unreported: 0,
                    area: 0.0,
                    samples: 0,
                    longest: 0,
                    stretches: Vec::new(),
                    lost: 0,
                    delivered: 0,
                    bytes: 0,
                };
                for seed in 0..seeds {
                    let mut setup = match experiment {
                        "drone" => SimSetup::drone_paper(variant, 100 + seed),
                        _ => SimSetup::auv_paper(variant, 100 + seed),
                    };
                    if *tolerant {
                        setup = setup.loss_tolerant();
                    }
                    setup.link = Link {
                        loss: *loss,
                        ..Link::default()
                    };
                    row.bytes = broadcast_bytes(&setup.config);
                    let mut fleet = SimFleet::new(setup)?;
                    let mut stretch = 0u64;
                    for _ in 0..steps {
                        fleet.step()?;
                        row.checks += 1;
                        if !fleet.all_contain_truth()? {
                            row.failures += 1;
                        }
                        if fleet.synchronized() {
                            if stretch > 0 {
                                row.stretches.push(stretch);
                            }
                            stretch = 0;
                        } else {
                            stretch += 1;
                            row.longest = row.longest.max(stretch);
                        }
                        if fleet.slot() >= 4 && fleet.slot() % 2 == 0 {
                            for (i, node) in fleet.live_nodes(0) {
                                row.area += node.position_set(i)?.area_bounds(0.03, 48)?.outer;
                                row.samples += 1;
                            }
                        }
                    }
                    if stretch > 0 {
                        row.stretches.push(stretch);
                    }
                    let c = fleet.counters();
                    row.unreported += c.unreported_desync;
                    row.lost += c.lost_messages;
                    row.delivered += c.delivered_messages;
                }
                let mean = row.area / row.samples.max(1) as f64;
                let reference = *reference.get_or_insert(mean);
                let mean_stretch = if row.stretches.is_empty() {
                    0.0
                } else {
                    row.stretches.iter().sum::<u64>() as f64 / row.stretches.len() as f64
                };
                println!(
                    "| {experiment} | {} | {label} | {} / {} | {} | {mean:.4} | {:+.1} % | {} | {mean_stretch:.1} | {} / {} | {} |",
                    variant.label(),
                    row.failures,
                    row.checks,
                    row.unreported,
                    100.0 * (mean / reference - 1.0),
                    row.longest,
                    row.lost,
                    row.lost + row.delivered,
                    row.bytes,
                );
            }
        }
    }
    eprintln!("campaign: {:.0} s", t0.elapsed().as_secs_f64());
    Ok(())
}
