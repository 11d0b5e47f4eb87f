//! The stored oracle suite with a ratchet.
//!
//! `tests/oracle/cases/*.json` hold sets in the JSON layout of
//! [`ccg_core::json`] with answers computed independently of this crate, in
//! exact rational arithmetic, by `tests/oracle/make_oracle.py` (each case says
//! how in its `how` field; see the script's docstring). Checked here:
//!
//! * **support**: the certified value `upper` is `≥ hi`, the smallest float
//!   above the exact `h(d)` (a float `≥ h(d)` is `≥ hi`), and within
//!   `TOL · (1 + |hi|)` of it;
//! * **emptiness**: `Empty` exactly for the empty cases, `NonEmpty` for the
//!   others (`Undecided` is a failure);
//! * **containment**: `Inside`/`Outside` as the oracle says.
//!
//! `tests/oracle/known_failures.txt` lists the checks known to fail, as
//! `case:check` lines. The list may only shrink: the test fails on a failure
//! that is not listed, and on a listed check that now passes (remove it).
//! Needs the `serde` feature (like `json_layout.rs`): `cargo test -p ccg-core --all-features`.
#![cfg(feature = "serde")]
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::collections::BTreeSet;
use std::path::Path;

use ccg_core::{Ccg, Containment, Emptiness};
use serde_json::Value;

/// Largest accepted overestimation of a certified support value, relative.
const TOL: f64 = 1e-6;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Runs every check of one case and returns the names of the failed ones.
fn check_case(name: &str, case: &Value) -> Vec<String> {
    let mut failed = Vec::new();
    let set: Ccg = serde_json::from_value(case["set"].clone()).unwrap();
    for (idx, s) in case["support"].as_array().unwrap().iter().enumerate() {
        let d = floats(&s["d"]);
        let hi = s["hi"].as_f64().unwrap();
        let ok = match set.support(&d) {
            Ok(b) => b.upper >= hi && b.upper <= hi + TOL * (1.0 + hi.abs()),
            Err(_) => false,
        };
        if !ok {
            failed.push(format!("{name}:support{idx}"));
        }
    }
    let empty = case["empty"].as_bool().unwrap();
    let ok = match set.emptiness() {
        Ok(Emptiness::Empty) => empty,
        Ok(Emptiness::NonEmpty { .. }) => !empty,
        _ => false,
    };
    if !ok {
        failed.push(format!("{name}:emptiness"));
    }
    for (idx, p) in case["points"].as_array().unwrap().iter().enumerate() {
        let x = floats(&p["p"]);
        let inside = p["inside"].as_bool().unwrap();
        let ok = match set.contains_point(&x) {
            Ok(Containment::Inside { .. }) => inside,
            Ok(Containment::Outside) => !inside,
            _ => false,
        };
        if !ok {
            failed.push(format!("{name}:point{idx}"));
        }
    }
    failed
}

#[test]
fn oracle_suite_with_ratchet() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/oracle");
    let mut entries: Vec<_> = std::fs::read_dir(root.join("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    entries.sort();
    assert!(entries.len() >= 10, "the oracle suite is missing");
    let mut failed = BTreeSet::new();
    let mut checks = 0;
    for path in &entries {
        let text = std::fs::read_to_string(path).unwrap();
        let case: Value = serde_json::from_str(&text).unwrap();
        let name = case["name"].as_str().unwrap().to_string();
        assert!(
            case["how"].as_str().is_some_and(|h| !h.is_empty()),
            "{name}: every case says how its answers were computed"
        );
        checks += 1
            + case["support"].as_array().unwrap().len()
            + case["points"].as_array().unwrap().len();
        failed.extend(check_case(&name, &case));
    }
    let known: BTreeSet<String> = std::fs::read_to_string(root.join("known_failures.txt"))
        .unwrap()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(String::from)
        .collect();
    let new: Vec<_> = failed.difference(&known).collect();
    let fixed: Vec<_> = known.difference(&failed).collect();
    eprintln!(
        "oracle suite: {} cases, {checks} checks, {} known failures",
        entries.len(),
        known.len()
    );
    assert!(new.is_empty(), "new oracle failures: {new:?}");
    assert!(
        fixed.is_empty(),
        "these known failures pass now, remove them from known_failures.txt: {fixed:?}"
    );
}
