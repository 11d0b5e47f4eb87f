//! Runs the single-integrator AUV (or drone) fleet in the paper's mode and in
//! the loss-tolerant mode under independent loss, and prints containment,
//! synchronization and the mean own-set area of each.
//!
//! `cargo run --release -p coopnav --example loss_sweep -- [auv|drone] [steps] [seeds] [rate_limit]`

use coopnav::Variant;
use coopnav::sim::{Link, SimFleet, SimSetup};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let kind = args.get(1).map_or("auv", String::as_str).to_string();
    let steps: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(40);
    let seeds: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(3);
    let rate: Option<f64> = args.get(4).and_then(|s| s.parse().ok());
    let base = |seed: u64| match kind.as_str() {
        "drone" => SimSetup::drone_paper(Variant::Ccg, seed),
        _ => SimSetup::auv_paper(Variant::Ccg, seed),
    };
    for (label, tolerant, p) in [
        ("paper", false, 0.0),
        ("tolerant", true, 0.0),
        ("tolerant", true, 0.2),
        ("tolerant", true, 0.5),
    ] {
        let mut area = 0.0;
        let mut samples = 0usize;
        let mut failures = 0usize;
        let mut unreported = 0usize;
        let mut synced = 0usize;
        let t0 = Instant::now();
        for seed in 0..seeds {
            let mut setup = base(seed);
            if tolerant {
                if let Some(r) = rate {
                    setup.config.max_speed_change = r;
                }
                setup = setup.loss_tolerant();
            }
            setup.link = Link::lossy(p);
            let mut fleet = SimFleet::new(setup)?;
            for _ in 0..steps {
                fleet.step()?;
                if !fleet.all_contain_truth()? {
                    failures += 1;
                }
                let k = fleet.slot();
                if k >= 4 {
                    for (i, node) in fleet.nodes().iter().enumerate() {
                        area += node.position_set(i)?.area_bounds(0.03, 48)?.outer;
                        samples += 1;
                    }
                }
            }
            unreported += fleet.counters().unreported_desync;
            synced += fleet.counters().synchronized_slots;
        }
        println!(
            "{label:9} p={p:.2}: mean own area {:.4} m², slots failing containment {failures}, unreported desync {unreported}, synchronized slots {synced}/{}, {:.1} s",
            area / samples.max(1) as f64,
            seeds * steps,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
