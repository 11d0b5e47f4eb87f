//! Runs the single-integrator AUV fleet of [RS, Sec. 3.1] with a CZ shadow
//! fleet and prints, per slot, each follower's own-set area and the time taken.
//!
//! `cargo run --release -p coopnav-sim --example auv_sim -- [steps] [n_max]`
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::Variant;
use coopnav_sim::{SimFleet, SimSetup};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let n_max: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let mut setup = SimSetup::auv_paper(Variant::Ccg, 1);
    setup.config.n_max = n_max;
    setup.shadows = vec![Variant::ConstrainedZonotope];
    let mut fleet = SimFleet::new(setup)?;
    for _ in 0..steps {
        let t0 = Instant::now();
        fleet.step()?;
        let step_ms = t0.elapsed().as_secs_f64() * 1e3;
        let t1 = Instant::now();
        let mut line = format!("k={:3} step {:7.1} ms", fleet.slot(), step_ms);
        for i in 1..4 {
            let a = fleet
                .node(0, i)
                .ok_or("node")?
                .position_set(i)?
                .area_bounds(2e-2, 64)?;
            let b = fleet
                .node(1, i)
                .ok_or("shadow")?
                .position_set(i)?
                .area_bounds(2e-2, 64)?;
            line += &format!(" | {i}: {:8.3} / {:8.3}", a.outer, b.outer);
        }
        let n = fleet.node(0, 1).ok_or("node")?;
        line += &format!(
            " | area {:6.1} ms | ng {} nc {}",
            t1.elapsed().as_secs_f64() * 1e3,
            n.fleet_set().n_generators(),
            n.fleet_set().n_constraints()
        );
        println!("{line}");
    }
    Ok(())
}
