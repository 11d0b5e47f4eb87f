//! The figure writer produces non-empty, valid SVG/PNG files (and CSVs), and
//! `reproduce` writes the folder `cargo xtask reproduce-figures` checks.
#![allow(clippy::unwrap_used, unreachable_pub)]

// The integration tests of `scenarios` and of this crate share one helper file.
#[path = "../../scenarios/tests/common/mod.rs"]
mod common;

use std::path::Path;

use scenarios::config::Kind;
use scenarios_cli::reproduce::{ReproduceOptions, expected_figures, reproduce};
use scenarios_plot::figures::{MeasurementFigureConfig, experiment_figures, measurement_figures};

fn assert_valid(dir: &Path, rel: &Path) {
    let path = dir.join(rel);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(!bytes.is_empty(), "{} is empty", path.display());
    match rel.extension().and_then(|e| e.to_str()) {
        Some("png") => {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
            assert!(
                bytes.len() > 2000,
                "{}: {} bytes",
                path.display(),
                bytes.len()
            );
        }
        Some("svg") => {
            let text = String::from_utf8(bytes).expect("utf-8 svg");
            let head = text.trim_start();
            assert!(
                head.starts_with("<svg") || head.starts_with("<?xml"),
                "{head:.40}"
            );
            assert!(text.trim_end().ends_with("</svg>"));
            assert!(text.contains("[m"), "axis labels with units");
        }
        Some("csv") => {
            let text = String::from_utf8(bytes).expect("utf-8 csv");
            let mut lines = text.lines();
            let header = lines.next().expect("header");
            let cols = header.split(',').count();
            let mut rows = 0;
            for l in lines {
                assert_eq!(l.split(',').count(), cols, "{}: {l}", path.display());
                rows += 1;
            }
            assert!(rows > 0, "{} has no data", path.display());
        }
        _ => {}
    }
}

#[test]
fn measurement_and_experiment_figures_are_valid_files() {
    let dir = common::temp_dir("figures");
    let files = measurement_figures(&dir, &MeasurementFigureConfig::builtin().unwrap()).unwrap();
    assert_eq!(files.len(), 9);
    let cfg = common::short(Kind::Drone, 3);
    let r = common::run_with(&cfg, 2);
    let more = experiment_figures(&dir, &r).unwrap();
    assert_eq!(more.len(), 12);
    for f in files.iter().chain(&more) {
        assert_valid(&dir, f);
    }
    let svg = std::fs::read_to_string(dir.join("fig09_drone_sets_k10.svg")).unwrap();
    for label in ["CCG estimate", "CZ estimate", "non-coop. estimate", "fire"] {
        assert!(svg.contains(label), "legend entry {label}");
    }
    let csv = std::fs::read_to_string(dir.join("fig10_drone_area_agent1.csv")).unwrap();
    assert!(csv.starts_with("time [s],CCG inner [m²],CCG outer [m²],CZ inner"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn reproduce_writes_the_checked_folder() {
    let dir = common::temp_dir("reproduce");
    let write = |kind: Kind, steps: u64| {
        let mut cfg = common::short(kind, steps);
        cfg.quick_steps = steps;
        let path = dir.join(format!("{kind:?}.toml"));
        std::fs::write(&path, cfg.to_toml_string().unwrap()).unwrap();
        path
    };
    let opts = ReproduceOptions {
        out: dir.join("out"),
        quick: true,
        auv: Some(write(Kind::Auv, 2)),
        drone: Some(write(Kind::Drone, 2)),
        threads: Some(2),
    };
    let mut lines = Vec::new();
    let report = reproduce(&opts, &mut |l: &str| lines.push(l.to_string())).unwrap();
    assert!(
        lines.iter().any(|l| l.contains("k =   2/2")),
        "progress: {lines:?}"
    );
    let out = &report.out;
    let manifest = std::fs::read_to_string(out.join("manifest.txt")).unwrap();
    let listed: Vec<&str> = manifest.lines().collect();
    let stems: Vec<&str> = expected_figures().collect();
    assert!(stems.contains(&"fig13_auv_area_under_loss"), "{stems:?}");
    for stem in stems {
        for ext in ["svg", "png", "csv"] {
            let f = format!("{stem}.{ext}");
            assert!(listed.contains(&f.as_str()), "{f} not in manifest");
        }
    }
    for f in &listed {
        assert_valid(out, Path::new(f));
    }
    // summary.json holds the same figures as data.
    assert!(
        listed.contains(&"summary.json"),
        "summary.json not in manifest"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let experiments = json["experiments"].as_array().unwrap();
    assert_eq!(experiments.len(), 2);
    assert_eq!(experiments[0]["kind"], "auv");
    assert_eq!(experiments[1]["observers"].as_array().unwrap().len(), 3);
    for e in experiments {
        for o in e["observers"].as_array().unwrap() {
            assert!(o["containment"]["checks"].as_u64().unwrap() > 0);
            assert_eq!(o["containment"]["failures"], 0, "{o}");
            let agents = o["agents"].as_array().unwrap();
            assert_eq!(agents.len() as u64, e["n_vehicles"].as_u64().unwrap());
            assert!(
                agents
                    .iter()
                    .all(|a| a["mean_area"].as_f64().unwrap() > 0.0)
            );
        }
        assert!(e["ccg_over_cz"].as_f64().unwrap() > 0.0);
    }
    assert!(!json["loss_study"].as_array().unwrap().is_empty());
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    let containment: Vec<&str> = summary
        .lines()
        .filter(|l| l.starts_with("Containment:"))
        .collect();
    assert_eq!(
        containment.len(),
        6,
        "2 AUV + 3 drone observers + the loss study"
    );
    assert!(
        containment.iter().all(|l| l.contains("100%")),
        "{containment:?}"
    );
    for needle in [
        "CCG/CZ",
        "non-coop./CCG",
        "Tracking error",
        "Faults",
        "Wall time",
        "bits per broadcast",
        "Link: perfect, paper mode",
        "Own-set area under message loss",
    ] {
        assert!(summary.contains(needle), "summary lacks {needle}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
