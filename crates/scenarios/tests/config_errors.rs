//! Bad configuration files give clear errors that name the field.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::Variant;
use scenarios::config::{AUV_TOML, DRONE_TOML, Kind, ScenarioConfig};

fn err(text: &str) -> String {
    match ScenarioConfig::from_toml_str(text, "test.toml") {
        Ok(_) => panic!("configuration was accepted"),
        Err(e) => e.to_string(),
    }
}

/// The AUV file with the first line starting with `key =` replaced by `line`.
fn auv_with(key: &str, line: &str) -> String {
    let mut done = false;
    let out: Vec<String> = AUV_TOML
        .lines()
        .map(|l| {
            if !done && l.trim_start().starts_with(&format!("{key} =")) {
                done = true;
                line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no line for {key}");
    out.join("\n")
}

#[test]
fn built_in_configs_parse_and_round_trip() {
    for (kind, text) in [(Kind::Auv, AUV_TOML), (Kind::Drone, DRONE_TOML)] {
        let cfg = ScenarioConfig::from_toml_str(text, "x.toml").unwrap();
        assert_eq!(cfg.kind, kind);
        let again =
            ScenarioConfig::from_toml_str(&cfg.to_toml_string().unwrap(), "y.toml").unwrap();
        assert_eq!(cfg, again);
    }
    let auv = ScenarioConfig::builtin(Kind::Auv).unwrap();
    assert_eq!(
        (auv.fleet.n_vehicles, auv.fleet.n_max, auv.fleet.n_transmit),
        (4, 100, 4)
    );
    assert_eq!(auv.bounds.bearing_noise_deg, 10.0);
    let drone = ScenarioConfig::builtin(Kind::Drone).unwrap();
    assert_eq!((drone.fleet.n_vehicles, drone.fleet.n_max), (3, 20));
    assert_eq!(drone.bounds.bearing_noise_deg, 30.0);
}

#[test]
fn unknown_field_is_named() {
    let text = auv_with("n_max", "n_maxx = 100");
    let e = err(&text);
    assert!(e.contains("n_maxx"), "{e}");
    assert!(e.contains("test.toml"), "{e}");
}

#[test]
fn wrong_type_is_named() {
    let e = err(&auv_with("n_transmit", "n_transmit = \"four\""));
    assert!(e.contains("n_transmit"), "{e}");
    let e = err(&auv_with("seed", "seed = -3"));
    assert!(e.contains("seed"), "{e}");
}

#[test]
fn missing_field_is_named() {
    let text: String = AUV_TOML
        .lines()
        .filter(|l| !l.starts_with("gain ="))
        .collect::<Vec<_>>()
        .join("\n");
    let e = err(&text);
    assert!(e.contains("gain"), "{e}");
}

#[test]
fn bad_values_name_their_field() {
    for (key, line, field) in [
        ("n_max", "n_max = 1", "fleet.n_max"),
        ("n_transmit", "n_transmit = 2", "fleet.n_transmit"),
        ("gain", "gain = 5.0", "fleet.gain"),
        ("dt", "dt = -0.5", "fleet.dt"),
        ("steps", "steps = 0", "steps"),
        ("gps", "gps = [5]", "sensors.gps"),
        ("radius", "radius = [2.0, 2.0]", "initial.radius"),
        (
            "radius",
            "radius = [0.1, 2.0, 2.0, 2.0]",
            "initial.positions",
        ),
        (
            "bearing_noise_deg",
            "bearing_noise_deg = 200.0",
            "bounds.bearing_noise_deg",
        ),
        ("disturbance", "disturbance = -0.1", "bounds.disturbance"),
        ("rel_gap", "rel_gap = 0.0", "area.rel_gap"),
        ("max_speed", "max_speed = 3.0", "fleet.max_speed"),
        // Checked by coopnav's FleetConfig::validate, named by their key.
        (
            "max_speed_change",
            "max_speed_change = 0.0",
            "fleet.max_speed_change",
        ),
        ("gps_radius", "gps_radius = -1.0", "bounds.gps_radius"),
        (
            "offsets",
            "offsets = [[0.0, 0.0], [nan, 0.0], [-5.0, -5.0], [-5.0, 5.0]]",
            "fleet.offsets",
        ),
        ("variants", "variants = []", "variants"),
        ("variants", "variants = [\"ccg\", \"ccg\"]", "variants"),
    ] {
        let text = auv_with(key, line);
        let e = ScenarioConfig::from_toml_str(&text, "test.toml").unwrap_err();
        assert_eq!(e.field(), Some(field), "{line}: {e}");
        let msg = e.to_string();
        assert!(
            msg.contains(field) && msg.contains("test.toml"),
            "{line}: {msg}"
        );
    }
}

#[test]
fn unknown_variant_and_model_are_named() {
    let e = err(&auv_with("variants", "variants = [\"ccg\", \"zonotope\"]"));
    assert!(e.contains("zonotope") && e.contains("variants"), "{e}");
    let e = err(&auv_with("model", "model = \"submarine\""));
    assert!(e.contains("submarine"), "{e}");
    assert!("cz".parse::<Variant>().is_ok());
    let e = "kalman".parse::<Variant>().unwrap_err().to_string();
    assert!(e.contains("kalman") && e.contains("noncoop"), "{e}");
}

#[test]
fn missing_file_names_the_path() {
    let e = ScenarioConfig::from_file(std::path::Path::new("/nonexistent/auv.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/auv.toml"), "{e}");
}

/// The AUV file with `section` appended.
fn auv_plus(section: &str) -> String {
    format!("{AUV_TOML}\n{section}\n")
}

#[test]
fn link_section_is_optional_and_parses() {
    use scenarios::config::LinkMode;
    let cfg = ScenarioConfig::builtin(Kind::Auv).unwrap();
    assert!(cfg.link.is_perfect());
    assert_eq!(cfg.link.resolved_mode(), LinkMode::Paper);
    // A perfect link is not written back (the output auv.toml is unchanged).
    assert!(!cfg.to_toml_string().unwrap().contains("[link]"));

    let text = auv_plus("[link]\nloss = 0.2\ncorrupt = 0.01\nlate = 0.05\nrate_limit = 0.1");
    let cfg = ScenarioConfig::from_toml_str(&text, "lossy.toml").unwrap();
    assert_eq!(cfg.link.loss, 0.2);
    assert!(!cfg.link.is_perfect());
    assert_eq!(
        cfg.link.resolved_mode(),
        LinkMode::Tolerant,
        "default off a perfect link"
    );
    assert_eq!(cfg.link.rate_limit, Some(0.1));
    let again = ScenarioConfig::from_toml_str(&cfg.to_toml_string().unwrap(), "y.toml").unwrap();
    assert_eq!(cfg, again);

    let text = auv_plus(
        "[link]\nmode = \"paper\"\nbursts = { good_to_bad = 0.1, bad_to_good = 0.5, loss_good = 0.0, loss_bad = 0.9 }",
    );
    let cfg = ScenarioConfig::from_toml_str(&text, "bursts.toml").unwrap();
    assert_eq!(
        cfg.link.resolved_mode(),
        LinkMode::Paper,
        "explicit mode wins"
    );
    assert!(matches!(
        cfg.link.link().loss,
        coopnav_sim::Loss::Bursts(g) if g.loss_bad == 0.9
    ));

    // The drones have no rate limit: the tolerant mode takes link.rate_limit,
    // or coopnav's default.
    let mut drone = ScenarioConfig::builtin(Kind::Drone).unwrap();
    drone.link = scenarios::config::LinkSection::independent(0.3);
    let fc = drone.run_fleet_config(coopnav::Variant::Ccg).unwrap();
    assert_eq!(fc.max_speed_change, coopnav::DEFAULT_RATE_LIMIT);
    assert!(matches!(fc.sync, coopnav::SyncMode::LossTolerant { .. }));
    drone.link.rate_limit = Some(0.2);
    let fc = drone.run_fleet_config(coopnav::Variant::Ccg).unwrap();
    assert_eq!(fc.max_speed_change, 0.2);
    // The AUVs have one: it is kept.
    let mut auv = ScenarioConfig::builtin(Kind::Auv).unwrap();
    auv.link = scenarios::config::LinkSection::independent(0.3);
    auv.link.rate_limit = Some(0.2);
    let fc = auv.run_fleet_config(coopnav::Variant::Ccg).unwrap();
    assert_eq!(fc.max_speed_change, auv.fleet.max_speed_change);
}

#[test]
fn bad_link_values_name_their_field() {
    for (section, field) in [
        ("[link]\nloss = 1.5", "link.loss"),
        ("[link]\nloss = -0.1", "link.loss"),
        ("[link]\ncorrupt = 2.0", "link.corrupt"),
        ("[link]\nlate = nan", "link.late"),
        ("[link]\nrate_limit = 0.0", "link.rate_limit"),
        ("[link]\nrate_limit = inf", "link.rate_limit"),
        (
            "[link]\nloss = 0.1\nbursts = { good_to_bad = 0.1, bad_to_good = 0.5, loss_good = 0.0, loss_bad = 0.9 }",
            "link.bursts",
        ),
        (
            "[link]\nbursts = { good_to_bad = 0.1, bad_to_good = 1.5, loss_good = 0.0, loss_bad = 0.9 }",
            "link.bursts.bad_to_good",
        ),
    ] {
        let e = ScenarioConfig::from_toml_str(&auv_plus(section), "test.toml").unwrap_err();
        assert_eq!(e.field(), Some(field), "{section}: {e}");
        let msg = e.to_string();
        assert!(msg.contains(field) && msg.contains("test.toml"), "{msg}");
    }
    // Parse errors name the key.
    for (section, key) in [
        ("[link]\nlos = 0.1", "los"),
        ("[link]\nmode = \"lossy\"", "lossy"),
        ("[link]\nloss = \"high\"", "loss"),
        (
            "[link]\nbursts = { good_to_bad = 0.1, bad_to_good = 0.5, loss_good = 0.0 }",
            "loss_bad",
        ),
    ] {
        let e = err(&auv_plus(section));
        assert!(e.contains(key), "{section}: {e}");
    }
}

#[test]
fn real_time_maps_onto_the_fleet_config() {
    let text = auv_with("n_max", "n_max = 100\nreal_time = true");
    let cfg = ScenarioConfig::from_toml_str(&text, "test.toml").unwrap();
    assert!(cfg.fleet.real_time);
    let fc = cfg.fleet_config(coopnav::Variant::Ccg).unwrap();
    assert_eq!(fc.reduction_order(), 15);
    let paper_fc = ScenarioConfig::builtin(Kind::Auv)
        .unwrap()
        .fleet_config(coopnav::Variant::Ccg)
        .unwrap();
    assert_eq!(fc, paper_fc.real_time());
    // The paper's files do not say it, and a written file keeps it out.
    let paper = ScenarioConfig::builtin(Kind::Auv).unwrap();
    assert!(!paper.fleet.real_time);
    assert_eq!(
        paper
            .fleet_config(coopnav::Variant::Ccg)
            .unwrap()
            .reduction_order(),
        100
    );
    assert!(!toml::to_string(&paper).unwrap().contains("real_time"));
}

#[test]
fn the_noise_section_parses_round_trips_and_names_bad_fields() {
    use scenarios::config::NoiseMode;
    // Without `[noise]` the mode is uniform, and it is not written back.
    let cfg = ScenarioConfig::from_toml_str(DRONE_TOML, "x.toml").unwrap();
    assert_eq!(cfg.noise_mode, NoiseMode::Uniform);
    assert!(!cfg.to_toml_string().unwrap().contains("[noise]"));
    for (section, want) in [
        ("[noise]\nmode = \"extremes\"\n", NoiseMode::Extremes),
        (
            "[noise]\nmode = \"push\"\nvehicle = 2\nsigns = [1, -1]\n",
            NoiseMode::Push {
                vehicle: 2,
                signs: [1, -1],
            },
        ),
    ] {
        let text = format!("{DRONE_TOML}\n{section}");
        let cfg = ScenarioConfig::from_toml_str(&text, "x.toml").unwrap();
        assert_eq!(cfg.noise_mode, want);
        let written = cfg.to_toml_string().unwrap();
        assert!(written.contains("[noise]"), "{written}");
        let again = ScenarioConfig::from_toml_str(&written, "y.toml").unwrap();
        assert_eq!(again, cfg);
    }
    for (section, field) in [
        (
            "[noise]\nmode = \"push\"\nvehicle = 4\nsigns = [1, 1]\n",
            "noise.vehicle",
        ),
        (
            "[noise]\nmode = \"push\"\nvehicle = 1\nsigns = [2, 1]\n",
            "noise.signs",
        ),
    ] {
        let e = err(&format!("{DRONE_TOML}\n{section}"));
        assert!(e.contains(field), "{e}");
    }
    let e = err(&format!("{DRONE_TOML}\n[noise]\nmode = \"gaussian\"\n"));
    assert!(e.contains("gaussian"), "{e}");
}

/// `--loss P`, one rule for every driver: independent loss replaces the
/// file's loss and bursts, `P > 0` runs the loss-tolerant mode, `P = 0`
/// keeps the file's mode, and a non-probability changes nothing.
#[test]
fn the_loss_override_is_one_rule() {
    use scenarios::config::{BurstSection, LinkMode, LinkSection};
    let bursty = LinkSection {
        bursts: Some(BurstSection {
            good_to_bad: 0.1,
            bad_to_good: 0.5,
            loss_good: 0.0,
            loss_bad: 0.9,
        }),
        mode: Some(LinkMode::Paper),
        ..LinkSection::default()
    };
    let mut l = bursty.clone();
    l.set_loss(0.3).unwrap();
    assert_eq!(
        (l.loss, l.bursts, l.mode),
        (0.3, None, Some(LinkMode::Tolerant))
    );
    let mut l = bursty.clone();
    l.set_loss(0.0).unwrap();
    assert_eq!(
        (l.loss, l.bursts, l.mode),
        (0.0, None, Some(LinkMode::Paper))
    );
    for p in [1.5, -0.1, f64::NAN] {
        let mut l = bursty.clone();
        let e = l.set_loss(p).unwrap_err();
        assert_eq!(e.field(), Some("link.loss"), "{e}");
        assert_eq!(l, bursty);
    }
}

/// `fleet.precision` is coopnav's `Precision` under the names `FleetConfig`
/// uses; an unknown name is a parse error naming it, and a file without the
/// key is lossless.
#[test]
fn the_precision_is_the_librarys_type_and_names() {
    use ccg_reduce::message::Precision;
    let text = |p: &str| AUV_TOML.replace("precision = \"f64\"", p);
    let cfg = ScenarioConfig::from_toml_str(&text("precision = \"compact\""), "x.toml").unwrap();
    assert_eq!(cfg.fleet.precision, Precision::Compact);
    assert!(
        cfg.to_toml_string()
            .unwrap()
            .contains("precision = \"compact\"")
    );
    let cfg = ScenarioConfig::from_toml_str(&text(""), "x.toml").unwrap();
    assert_eq!(cfg.fleet.precision, Precision::F64);
    let e = ScenarioConfig::from_toml_str(&text("precision = \"f16\""), "x.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("f16") && e.contains("compact"), "{e}");
}

/// The error of a file, as (field, message).
fn field_of(text: &str) -> (String, String) {
    let e = ScenarioConfig::from_toml_str(text, "test.toml").unwrap_err();
    let field = e.field().unwrap_or("(no field)").to_string();
    (field, e.to_string())
}

#[test]
fn fleet_budgets_are_coopnavs_types_under_fleet() {
    let text = auv_plus(
        "[fleet.reduction]\nworking_order = 30\ntemplate_fraction = 0.3\nwindow = 3\n\n\
         [fleet.polygon]\ninitial_directions = 10\nmax_directions = 24\n",
    );
    let cfg = ScenarioConfig::from_toml_str(&text, "test.toml").unwrap();
    let want_reduction = coopnav::Reduction {
        working_order: Some(30),
        template_fraction: 0.3,
        window: Some(3),
        ..coopnav::Reduction::default()
    };
    let want_polygon = coopnav::PolygonBudget {
        initial_directions: 10,
        max_directions: 24,
        ..coopnav::PolygonBudget::default()
    };
    assert_eq!(cfg.fleet.reduction, want_reduction);
    assert_eq!(cfg.fleet.polygon, want_polygon);
    let fc = cfg.fleet_config(Variant::Ccg).unwrap();
    assert_eq!((fc.reduction, fc.polygon), (want_reduction, want_polygon));
    assert_eq!(fc.reduction_order(), 30);
    // Written back as coopnav writes them, and read back to the same file.
    let written = cfg.to_toml_string().unwrap();
    assert!(written.contains("[fleet.reduction]"), "{written}");
    let again = ScenarioConfig::from_toml_str(&written, "again.toml").unwrap();
    assert_eq!(again, cfg);
    // The paper's files leave them out, and so does a written paper file.
    let paper = ScenarioConfig::builtin(Kind::Auv).unwrap();
    assert_eq!(paper.fleet.reduction, coopnav::Reduction::default());
    let written = paper.to_toml_string().unwrap();
    assert!(
        !written.contains("[fleet.reduction]") && !written.contains("[fleet.polygon]"),
        "{written}"
    );
}

#[test]
fn coopnavs_checks_name_the_files_key() {
    for (text, field) in [
        // Fields of [fleet] and its sub-tables: coopnav's path below `fleet.`.
        (
            auv_plus("[fleet.reduction]\nworking_order = 1"),
            "fleet.reduction.working_order",
        ),
        (
            auv_plus("[fleet.reduction]\nworking_order = 101"),
            "fleet.reduction.working_order",
        ),
        (
            auv_plus("[fleet.reduction]\ntemplate_fraction = 0.9"),
            "fleet.reduction.template_fraction",
        ),
        (
            auv_plus("[fleet.reduction]\nwindow = 0"),
            "fleet.reduction.window",
        ),
        (
            auv_plus("[fleet.reduction]\nthreads = 0"),
            "fleet.reduction.threads",
        ),
        (
            auv_plus("[fleet.polygon]\ninitial_directions = 40"),
            "fleet.polygon",
        ),
        (
            auv_plus("[fleet.polygon]\nrefine_tolerance = -0.1"),
            "fleet.polygon.refine_tolerance",
        ),
        (auv_with("n_vehicles", "n_vehicles = 1"), "fleet.n_vehicles"),
        (
            auv_with("centroid_gain", "centroid_gain = -0.1"),
            "fleet.centroid_gain",
        ),
        (
            auv_with("offsets", "offsets = [[0.0, 0.0], [5.0, 0.0]]"),
            "fleet.offsets",
        ),
        (
            auv_with("n_transmit", "n_transmit = 200\nprecision = \"compact\"")
                .replace("precision = \"f64\"", ""),
            "fleet.precision",
        ),
        // Fields the conversion takes from other sections: their own key.
        (
            auv_with("guess", "guess = [[0.5, -0.5], [-4.5, -0.5]]"),
            "initial.guess",
        ),
        (
            auv_with(
                "guess",
                "guess = [[nan, -0.5], [-4.5, -0.5], [5.5, 4.5], [5.5, -5.5]]",
            ),
            "initial.guess",
        ),
        (
            auv_with("radius", "radius = [2.0, 0.0, 2.0, 2.0]"),
            "initial.radius",
        ),
        (
            auv_with("relative_radius", "relative_radius = -1.0"),
            "bounds.relative_radius",
        ),
        // What only the file knows.
        (
            auv_with("positions", "positions = [[0.0, 0.0]]"),
            "initial.positions",
        ),
        (
            auv_with(
                "offsets",
                "offsets = [[1.0, 0.0], [5.0, 0.0], [-5.0, -5.0], [-5.0, 5.0]]",
            ),
            "fleet.offsets",
        ),
        (
            auv_with("n_max", "n_max = 100\nreal_time = true")
                + "\n[fleet.reduction]\nworking_order = 20\n",
            "fleet.real_time",
        ),
    ] {
        let (got, msg) = field_of(&text);
        assert_eq!(got, field, "{msg}");
        assert!(msg.contains(field) && msg.contains("test.toml"), "{msg}");
    }
}

#[test]
fn unknown_keys_below_fleet_are_named() {
    for (section, key) in [
        ("[fleet.reduction]\norder = 3", "order"),
        ("[fleet.polygon]\nsides = 8", "sides"),
    ] {
        let e = err(&auv_plus(section));
        assert!(e.contains(key) && e.contains("test.toml"), "{e}");
    }
    // Fields the file writes elsewhere are not keys of [fleet].
    for line in [
        "variant = \"cz\"",
        "initial_guess = []",
        "fleet_id = 3",
        "sync = \"lossless\"",
    ] {
        let key = line.split(' ').next().unwrap();
        let e = err(&auv_with("n_max", &format!("n_max = 100\n{line}")));
        assert!(e.contains(key), "{line}: {e}");
    }
}

#[test]
fn a_written_file_reads_back_to_the_same_configuration() {
    let rich = auv_plus(
        "[link]\nbursts = { good_to_bad = 0.05, bad_to_good = 0.3, loss_good = 0.0, loss_bad = 0.8 }\n\
         corrupt = 0.01\nrate_limit = 0.04\n\n\
         [noise]\nmode = \"push\"\nvehicle = 2\nsigns = [1, -1]\n\n\
         [fleet.reduction]\nworking_order = 40\nthreads = 2\n",
    );
    let texts = [AUV_TOML.to_string(), DRONE_TOML.to_string(), rich];
    for text in &texts {
        let cfg = ScenarioConfig::from_toml_str(text, "a.toml").unwrap();
        let written = cfg.to_toml_string().unwrap();
        let back = ScenarioConfig::from_toml_str(&written, "b.toml").unwrap();
        assert_eq!(back, cfg, "{written}");
        assert_eq!(
            back.run_fleet_config(back.variants[0]).unwrap(),
            cfg.run_fleet_config(cfg.variants[0]).unwrap()
        );
    }
}
