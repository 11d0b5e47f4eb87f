//! Bad configuration files give clear errors that name the field.

use scenarios::config::{AUV_TOML, DRONE_TOML, Kind, ScenarioConfig, VariantName};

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
    assert!(VariantName::parse("cz").is_ok());
    let e = VariantName::parse("kalman").unwrap_err().to_string();
    assert!(e.contains("kalman") && e.contains("noncoop"), "{e}");
}

#[test]
fn missing_file_names_the_path() {
    let e = ScenarioConfig::from_file(std::path::Path::new("/nonexistent/auv.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/auv.toml"), "{e}");
}
