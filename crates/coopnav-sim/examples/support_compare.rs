//! Our certified support function on the sets of the ZonoOpt comparison
//! (docs/support-comparison.md): exports the sets in our JSON layout, times
//! `Ccg::support` (fresh) and a reused `SupportSolver` over fixed directions
//! and writes values and timings for `scripts/zonoopt/compare.py`.
//!
//! `cargo run --release -p coopnav-sim --example support_compare -- [DIR] [--regen] [--seconds S] [--only NAME]`
//!
//! `DIR` (default `target/support-compare`) receives
//!
//! * `sets/<name>.json`: each set in the layout of `docs/ccg-json.md`;
//! * `directions.json`: `{"2": [[..], ..], "8": [[..], ..]}`, 16 directions per
//!   dimension (entries uniform in `±1`, seed 99, as in the ccg-core benches);
//! * `ours.json`: per set its shape, the certified values (`upper`,
//!   `estimate`, certificate) in every direction and the timings;
//! * `ours.csv`: one row per set and mode with the median, minimum and
//!   90th percentile of one query in µs.
//!
//! Sets:
//!
//! * `cz_n{2,8}_g{20,100,400}_c{10,50,200}`: dense random constrained
//!   zonotopes (`linf` blocks only), drawn like
//!   `ccg_core::testkit::dense_random_ccg` but without ℓ2/ℓ1 blocks: `G`
//!   uniform in `±s` with a random scale `s ∈ [0.1, 10]`, `c` in `±5`, `A` in
//!   `±1`, `b = Aξ₀` for `ξ₀` uniform in `±0.9` (non-empty by construction);
//!   seeds `n·10⁶ + n_g·10³ + n_c` as in the benches.
//! * `obs_cz_k{40,200}`: the fleet set of node 0 of
//!   `SimSetup::auv_paper(Variant::ConstrainedZonotope, 1)` after slot k (a
//!   constrained zonotope, so ZonoOpt can take it).
//! * `obs_ccg_k{40,200}`: the same for `Variant::Ccg` (it has ℓ2 blocks;
//!   timed for information only, ZonoOpt has no such generators).
//!
//! Driving the observers to k = 200 costs minutes, so their sets are read
//! back from `DIR/sets` when present; `--regen` rebuilds them. Each mode is
//! repeated over all directions until at least `S` seconds (default 1.5)
//! have been spent on it, at least once. `--only NAME` measures only the
//! sets whose name contains `NAME` and writes no report (for profiling).
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use ccg_core::testkit::{random_direction, random_matrix, support_scale};
use ccg_core::{Block, Ccg, Certificate, SupportBound, SupportSolver};
use coopnav::Variant;
use coopnav_sim::{SimFleet, SimSetup};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde_json::{Value, json};

type Error = Box<dyn std::error::Error>;

/// `(n, n_g, n_c)` of the dense random sets.
const DENSE: [(usize, usize, usize); 6] = [
    (2, 20, 10),
    (2, 100, 50),
    (2, 400, 200),
    (8, 20, 10),
    (8, 100, 50),
    (8, 400, 200),
];

/// Slots at which the observers' fleet sets are taken.
const SLOTS: [u64; 2] = [40, 200];

/// Directions per dimension.
const N_DIRECTIONS: usize = 16;

/// A dense random non-empty constrained zonotope (one `linf` block).
fn dense_cz(n: usize, ng: usize, nc: usize, seed: u64) -> Result<Ccg, Error> {
    let mut rng = StdRng::seed_from_u64(seed);
    let scale = 10f64.powf(rng.random_range(-1.0..1.0));
    let mut g = random_matrix(&mut rng, n, ng);
    for j in 0..ng {
        for i in 0..n {
            g[(i, j)] *= scale;
        }
    }
    let c: Vec<f64> = (0..n).map(|_| rng.random_range(-5.0..5.0)).collect();
    let a = random_matrix(&mut rng, nc, ng);
    let xi0: Vec<f64> = (0..ng).map(|_| rng.random_range(-0.9..0.9)).collect();
    let b: Vec<f64> = (0..nc)
        .map(|i| (0..ng).map(|j| a[(i, j)] * xi0[j]).sum())
        .collect();
    Ok(Ccg::new(
        g.as_ref(),
        &c,
        a.as_ref(),
        &b,
        &[Block::Linf(ng)],
    )?)
}

fn directions(n: usize) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(99);
    (0..N_DIRECTIONS)
        .map(|_| random_direction(&mut rng, n))
        .collect()
}

fn write_set(dir: &Path, name: &str, set: &Ccg) -> Result<(), Error> {
    fs::write(
        dir.join(format!("{name}.json")),
        serde_json::to_string(set)?,
    )?;
    Ok(())
}

fn read_set(dir: &Path, name: &str) -> Option<Ccg> {
    let text = fs::read_to_string(dir.join(format!("{name}.json"))).ok()?;
    serde_json::from_str(&text).ok()
}

/// Node 0's fleet set of `variant` after each slot of [`SLOTS`].
fn observer_sets(variant: Variant) -> Result<Vec<Ccg>, Error> {
    let mut setup = SimSetup::auv_paper(variant, 1);
    setup.threads = 1;
    let mut fleet = SimFleet::new(setup)?;
    let mut out = Vec::new();
    let started = Instant::now();
    for &k in &SLOTS {
        while fleet.slot() < k {
            fleet.step()?;
            eprint!(
                "\r{variant:?} observer: slot {} ({:.0} s)",
                fleet.slot(),
                started.elapsed().as_secs_f64()
            );
        }
        let node = fleet.node(0, 0).ok_or("node 0 is down")?;
        out.push(node.fleet_set().clone());
    }
    eprintln!();
    Ok(out)
}

/// The observers' sets, from `sets_dir` when cached there.
fn cached_observer_sets(
    sets_dir: &Path,
    variant: Variant,
    tag: &str,
    regen: bool,
) -> Result<Vec<(String, Ccg)>, Error> {
    let names: Vec<String> = SLOTS.iter().map(|k| format!("obs_{tag}_k{k}")).collect();
    if !regen {
        let cached: Option<Vec<Ccg>> = names.iter().map(|n| read_set(sets_dir, n)).collect();
        if let Some(sets) = cached {
            eprintln!("{tag} observer: sets read from {}", sets_dir.display());
            return Ok(names.into_iter().zip(sets).collect());
        }
    }
    let sets = observer_sets(variant)?;
    for (name, set) in names.iter().zip(&sets) {
        write_set(sets_dir, name, set)?;
    }
    Ok(names.into_iter().zip(sets).collect())
}

/// Per-query times of one mode, in seconds.
struct Times(Vec<f64>);

impl Times {
    fn quantile(&self, q: f64) -> f64 {
        let mut v = self.0.clone();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            return f64::NAN;
        }
        let pos = q * (v.len() - 1) as f64;
        let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
        v[lo] + (pos - lo as f64) * (v[hi] - v[lo])
    }
    fn json(&self) -> Value {
        json!({
            "calls": self.0.len(),
            "median_s": self.quantile(0.5),
            "min_s": self.quantile(0.0),
            "p90_s": self.quantile(0.9),
            "total_s": self.0.iter().sum::<f64>(),
        })
    }
}

/// Calls `query` on every direction in turn, one untimed round first, until
/// `seconds` have been spent (at least one timed round).
fn time_rounds(
    dirs: &[Vec<f64>],
    seconds: f64,
    mut query: impl FnMut(&[f64]) -> Result<SupportBound, Error>,
) -> Result<(Times, Vec<SupportBound>), Error> {
    let values = dirs
        .iter()
        .map(|d| query(d))
        .collect::<Result<Vec<_>, _>>()?;
    let mut times = Vec::new();
    let mut spent = 0.0;
    while times.is_empty() || spent < seconds {
        for d in dirs {
            let t0 = Instant::now();
            let h = query(d)?;
            let dt = t0.elapsed().as_secs_f64();
            std::hint::black_box(h);
            times.push(dt);
            spent += dt;
        }
    }
    Ok((Times(times), values))
}

fn certificate_name(c: Certificate) -> &'static str {
    match c {
        Certificate::ClosedForm => "closed_form",
        Certificate::Dual => "dual",
        Certificate::Fallback => "fallback",
        Certificate::Unbounded => "unbounded",
        _ => "other",
    }
}

fn is_cz(set: &Ccg) -> bool {
    set.blocks().iter().all(|b| matches!(b, Block::Linf(_)))
}

/// Measures one set; returns its entry of `ours.json` and its CSV rows.
fn measure(
    name: &str,
    set: &Ccg,
    dirs: &[Vec<f64>],
    seconds: f64,
) -> Result<(Value, String), Error> {
    let (fresh, values) = time_rounds(dirs, seconds, |d| Ok(set.support(d)?))?;
    let t0 = Instant::now();
    let mut solver = SupportSolver::new(set)?;
    let setup_s = t0.elapsed().as_secs_f64();
    let (reused, reused_values) = time_rounds(dirs, seconds, |d| Ok(solver.support(d)?))?;
    let value_json: Vec<Value> = values
        .iter()
        .zip(&reused_values)
        .zip(dirs)
        .map(|((h, r), d)| {
            json!({
                "upper": h.upper,
                "estimate": if h.estimate.is_finite() { json!(h.estimate) } else { Value::Null },
                "certificate": certificate_name(h.certificate),
                "reused_upper": r.upper,
                "scale": support_scale(set, d),
            })
        })
        .collect();
    let worst_gap = values
        .iter()
        .zip(dirs)
        .map(|(h, d)| (h.upper - h.estimate) / support_scale(set, d))
        .fold(0.0_f64, f64::max);
    let dual = values
        .iter()
        .filter(|h| h.certificate == Certificate::Dual)
        .count();
    let blocks: Vec<Value> = set
        .blocks()
        .iter()
        .map(|b| serde_json::to_value(b).unwrap_or(Value::Null))
        .collect();
    let entry = json!({
        "name": name,
        "file": format!("sets/{name}.json"),
        "dim": set.dim(),
        "n_g": set.n_generators(),
        "n_c": set.n_constraints(),
        "constrained_zonotope": is_cz(set),
        "blocks": blocks,
        "directions": set.dim().to_string(),
        "values": value_json,
        "fresh": fresh.json(),
        "reused": reused.json(),
        "solver_setup_s": setup_s,
    });
    let mut csv = String::new();
    for (mode, t) in [("fresh", &fresh), ("reused", &reused)] {
        csv += &format!(
            "{name},{},{},{},{mode},{},{:.1},{:.1},{:.1}\n",
            set.dim(),
            set.n_generators(),
            set.n_constraints(),
            t.0.len(),
            1e6 * t.quantile(0.5),
            1e6 * t.quantile(0.0),
            1e6 * t.quantile(0.9),
        );
    }
    eprintln!(
        "{name:<22} n_g {:>4} n_c {:>4}: fresh {:>10.1} µs, reused {:>10.1} µs, \
         {dual}/{} dual certificates, largest gap/scale {worst_gap:.1e}",
        set.n_generators(),
        set.n_constraints(),
        1e6 * fresh.quantile(0.5),
        1e6 * reused.quantile(0.5),
        values.len(),
    );
    Ok((entry, csv))
}

fn main() -> Result<(), Error> {
    let mut dir = PathBuf::from("target/support-compare");
    let mut regen = false;
    let mut seconds = 1.5;
    let mut only: Option<String> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--regen" => regen = true,
            "--seconds" => {
                seconds = args
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or("--seconds needs a number")?;
            }
            "--only" => only = Some(args.next().ok_or("--only needs a name")?),
            _ if a.starts_with("--") => return Err(format!("unknown flag {a}").into()),
            _ => dir = PathBuf::from(a),
        }
    }
    let sets_dir = dir.join("sets");
    fs::create_dir_all(&sets_dir)?;

    let mut sets: Vec<(String, Ccg)> = Vec::new();
    for &(n, ng, nc) in &DENSE {
        let seed = (n * 1_000_000 + ng * 1_000 + nc) as u64;
        let name = format!("cz_n{n}_g{ng}_c{nc}");
        let set = dense_cz(n, ng, nc, seed)?;
        write_set(&sets_dir, &name, &set)?;
        sets.push((name, set));
    }
    sets.extend(cached_observer_sets(
        &sets_dir,
        Variant::ConstrainedZonotope,
        "cz",
        regen,
    )?);
    sets.extend(cached_observer_sets(&sets_dir, Variant::Ccg, "ccg", regen)?);

    let mut dims: BTreeMap<String, Vec<Vec<f64>>> = BTreeMap::new();
    for (_, set) in &sets {
        dims.entry(set.dim().to_string())
            .or_insert_with(|| directions(set.dim()));
    }
    fs::write(dir.join("directions.json"), serde_json::to_string(&dims)?)?;

    let mut entries = Vec::new();
    let mut csv = String::from("set,dim,n_g,n_c,mode,calls,median_us,min_us,p90_us\n");
    for (name, set) in &sets {
        if only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        let (entry, rows) = measure(name, set, &dims[&set.dim().to_string()], seconds)?;
        entries.push(entry);
        csv += &rows;
    }
    if only.is_some() {
        print!("{csv}");
        return Ok(());
    }
    let report = json!({
        "seconds_per_mode": seconds,
        "directions_file": "directions.json",
        "sets": entries,
    });
    fs::write(
        dir.join("ours.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    fs::write(dir.join("ours.csv"), &csv)?;
    print!("{csv}");
    eprintln!("wrote {}", dir.display());
    Ok(())
}
