//! The structural checks of `cargo xtask tidy`: which crate may depend on
//! which ([`CRATE_LAYERS`]), and how long a function may grow
//! ([`MAX_FUNCTION_LINES`], with the exceptions of [`LONG_FUNCTIONS`]).
//!
//! Both read the sources as text: manifests for the dependencies, and
//! `rustfmt`-formatted files for the functions (a body ends at the first
//! line that closes it at the indentation of its `fn`).

use std::path::Path;

/// Each crate of the repository and the repository crates it may depend on
/// (normal dependencies; dev-dependencies may reach further down for
/// tests). A crate depends only on crates below it, so the set algebra
/// never links the observer, and the observer never links a transport,
/// plotting or the experiments.
pub(crate) const CRATE_LAYERS: &[(&str, &[&str])] = &[
    ("ccg-core", &[]),
    ("ccg-reduce", &["ccg-core"]),
    ("coopnav", &["ccg-core", "ccg-reduce"]),
    ("vehicles", &[]),
    (
        "coopnav-sim",
        &["ccg-core", "ccg-reduce", "coopnav", "vehicles"],
    ),
    ("scenarios-plot", &["ccg-core", "coopnav", "scenarios"]),
    (
        "scenarios-cli",
        &[
            "ccg-core",
            "ccg-reduce",
            "coopnav",
            "vehicles",
            "scenarios",
            "scenarios-plot",
        ],
    ),
    // The transport may drive the run library, never the figures or the
    // command line (their plotting, font and terminal crates).
    (
        "scenarios",
        &[
            "ccg-core",
            "ccg-reduce",
            "coopnav",
            "coopnav-sim",
            "vehicles",
        ],
    ),
    (
        "coopnav-zenoh",
        &[
            "ccg-core",
            "ccg-reduce",
            "coopnav",
            "coopnav-sim",
            "vehicles",
            "scenarios",
        ],
    ),
    ("ccg-py", &["ccg-core", "ccg-reduce", "coopnav"]),
];

/// Longest function body, in lines, unless listed in [`LONG_FUNCTIONS`].
pub(crate) const MAX_FUNCTION_LINES: usize = 120;

/// Functions allowed over [`MAX_FUNCTION_LINES`] (`file::name`), and why.
pub(crate) const LONG_FUNCTIONS: &[(&str, &str)] = &[
    (
        "crates/ccg-core/src/solve/mod.rs::new",
        "assembles the conic program block by block in one pass; its steps share the row and cone counters",
    ),
    (
        "crates/ccg-reduce/src/nd/scott.rs::lifted_reduce",
        "one elimination loop whose pivot guard, residual bookkeeping and fallback must see the same state",
    ),
    (
        "crates/coopnav/src/config.rs::validate",
        "one check per field, in field order: long, flat and easy to read",
    ),
    (
        "crates/scenarios/src/config/validate.rs::validate",
        "one check per field of the scenario file, in file order: long, flat and easy to read",
    ),
    (
        "crates/scenarios-cli/src/campaign/spec.rs::preset",
        "the table of campaign presets, one literal each",
    ),
    (
        "crates/coopnav-zenoh/src/tools.rs::intrude",
        "the test intruder: one attempt after another (connect, subscribe, publish), each reported",
    ),
    (
        "crates/coopnav-zenoh/src/wire/tests.rs::messages_round_trip_bit_for_bit",
        "a test: one round trip per message kind",
    ),
    // Still to split by step.
    (
        "crates/coopnav-zenoh/src/launch.rs::launch",
        "not yet split: start, wait and collect of a local fleet",
    ),
];

/// The `[dependencies]` of a manifest that are repository crates.
fn repository_dependencies(manifest: &str) -> Vec<String> {
    let names: Vec<&str> = CRATE_LAYERS.iter().map(|(c, _)| *c).collect();
    let mut in_deps = false;
    let mut deps = Vec::new();
    for line in manifest.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            in_deps = t == "[dependencies]";
            continue;
        }
        if !in_deps {
            continue;
        }
        let key = t.split(['=', '.', ' ']).next().unwrap_or("");
        if names.contains(&key) {
            deps.push(key.to_string());
        }
    }
    deps
}

/// Every crate under `crates/` is listed in [`CRATE_LAYERS`] and depends on
/// no repository crate its entry does not allow.
pub(crate) fn check_crate_layers(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    let Ok(entries) = std::fs::read_dir(root.join("crates")) else {
        return findings;
    };
    let mut dirs: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    dirs.sort();
    for dir in dirs {
        let Ok(manifest) = std::fs::read_to_string(dir.join("Cargo.toml")) else {
            continue;
        };
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let Some((_, allowed)) = CRATE_LAYERS.iter().find(|(c, _)| *c == name) else {
            findings.push(format!(
                "crates/{name}: not in CRATE_LAYERS (xtask/src/structure.rs): say which crates it may depend on"
            ));
            continue;
        };
        for dep in repository_dependencies(&manifest) {
            if !allowed.contains(&dep.as_str()) {
                findings.push(format!(
                    "crates/{name}/Cargo.toml: depends on `{dep}`, which its layer does not allow ({allowed:?})"
                ));
            }
        }
    }
    findings
}

/// The name of the function a line declares, if it declares one with a body.
fn declared_function(line: &str) -> Option<&str> {
    let mut t = line.trim_start();
    for prefix in ["pub(crate) ", "pub(super) ", "pub(in ", "pub "] {
        if let Some(rest) = t.strip_prefix(prefix) {
            t = rest;
            if prefix == "pub(in " {
                t = t.split_once(") ").map_or(t, |(_, r)| r);
            }
            break;
        }
    }
    for qualifier in ["const ", "async ", "unsafe ", "extern \"C\" "] {
        t = t.strip_prefix(qualifier).unwrap_or(t);
    }
    let rest = t.strip_prefix("fn ")?;
    if line.trim_end().ends_with(';') {
        return None;
    }
    let end = rest.find(['(', '<']).unwrap_or(rest.len());
    Some(&rest[..end])
}

/// Functions of the library sources (`crates/*/src`) over
/// [`MAX_FUNCTION_LINES`] lines that [`LONG_FUNCTIONS`] does not list.
pub(crate) fn check_function_lengths(root: &Path, files: &[std::path::PathBuf]) -> Vec<String> {
    let mut findings = Vec::new();
    for path in files {
        let name = path
            .strip_prefix(root)
            .unwrap_or(path)
            .to_string_lossy()
            .replace('\\', "/");
        if !name.contains("/src/") {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let Some(fn_name) = declared_function(line) else {
                continue;
            };
            let indent = line.len() - line.trim_start().len();
            let close = format!("{}}}", " ".repeat(indent));
            let Some(end) = lines[i + 1..].iter().position(|l| *l == close) else {
                continue;
            };
            let length = end + 2;
            let key = format!("{name}::{fn_name}");
            if length > MAX_FUNCTION_LINES && !LONG_FUNCTIONS.iter().any(|(f, _)| *f == key) {
                findings.push(format!(
                    "{name}:{}: fn `{fn_name}` is {length} lines (over {MAX_FUNCTION_LINES}); split it by step or list it in LONG_FUNCTIONS with the reason",
                    i + 1
                ));
            }
        }
    }
    findings
}

/// `crates/coopnav-zenoh` is a Cargo workspace of its own (its dependency
/// tree is kept apart), so it cannot inherit `[workspace.lints]` and
/// `rust-version`: its `[lints.rust]`, `[lints.clippy]` and `rust-version`
/// must equal the root's, entry for entry (comments and order aside).
pub(crate) fn check_zenoh_policy(root: &Path) -> Vec<String> {
    // The `key = value` lines of one `[section]` of a manifest, sorted.
    let entries = |manifest: &str, section: &str| {
        let mut inside = false;
        let mut out = Vec::new();
        for line in manifest.lines() {
            let t = line.split('#').next().unwrap_or("").trim();
            if t.starts_with('[') {
                inside = t == section;
            } else if inside && !t.is_empty() {
                out.push(t.split_whitespace().collect::<Vec<_>>().join(" "));
            }
        }
        out.sort();
        out
    };
    let (Ok(workspace), Ok(zenoh)) = (
        std::fs::read_to_string(root.join("Cargo.toml")),
        std::fs::read_to_string(root.join("crates/coopnav-zenoh/Cargo.toml")),
    ) else {
        return Vec::new();
    };
    let rust_version = |lines: Vec<String>| {
        lines
            .into_iter()
            .find(|l| l.starts_with("rust-version "))
            .unwrap_or_default()
    };
    let mut findings = Vec::new();
    let pairs = [
        ("[workspace.lints.rust]", "[lints.rust]"),
        ("[workspace.lints.clippy]", "[lints.clippy]"),
    ];
    for (theirs, ours) in pairs {
        let (want, have) = (entries(&workspace, theirs), entries(&zenoh, ours));
        if want != have {
            findings.push(format!(
                "crates/coopnav-zenoh/Cargo.toml: {ours} is {have:?}, the root's {theirs} is {want:?}"
            ));
        }
    }
    let want = rust_version(entries(&workspace, "[workspace.package]"));
    let have = rust_version(entries(&zenoh, "[package]"));
    if want != have {
        findings.push(format!(
            "crates/coopnav-zenoh/Cargo.toml: `{have}`, the root's [workspace.package] has `{want}`"
        ));
    }
    findings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declarations_are_recognised() {
        assert_eq!(
            declared_function("    pub(crate) fn step(&mut self) {"),
            Some("step")
        );
        assert_eq!(
            declared_function("fn draw<R: Rng>(rng: &mut R) -> u8 {"),
            Some("draw")
        );
        assert_eq!(
            declared_function("    pub const fn bytes(self) -> usize {"),
            Some("bytes")
        );
        assert_eq!(declared_function("    fn required(&self);"), None);
        assert_eq!(declared_function("    let f = fn_ptr;"), None);
    }

    #[test]
    fn a_long_function_and_a_foreign_dependency_are_found() {
        let root = std::env::temp_dir().join(format!("tidy-structure-{}", std::process::id()));
        let src = root.join("crates/coopnav/src");
        std::fs::create_dir_all(&src).unwrap();
        let body = "    let x = 1;\n".repeat(MAX_FUNCTION_LINES);
        std::fs::write(
            src.join("lib.rs"),
            format!("fn long() {{\n{body}}}\nfn short() {{\n}}\n"),
        )
        .unwrap();
        std::fs::write(
            root.join("crates/coopnav/Cargo.toml"),
            "[package]\nname = \"coopnav\"\n[dependencies]\nscenarios.workspace = true\nccg-core = { path = \"../ccg-core\" }\n[dev-dependencies]\nvehicles = \"1\"\n",
        )
        .unwrap();
        let long = check_function_lengths(&root, &[src.join("lib.rs")]);
        let layers = check_crate_layers(&root);
        std::fs::remove_dir_all(&root).ok();
        assert_eq!(long.len(), 1, "{long:?}");
        assert!(long[0].contains("`long`"), "{long:?}");
        assert_eq!(layers.len(), 1, "{layers:?}");
        assert!(layers[0].contains("`scenarios`"), "{layers:?}");
    }

    #[test]
    fn the_zenoh_workspace_must_follow_the_root_policy() {
        let root = std::env::temp_dir().join(format!("tidy-zenoh-{}", std::process::id()));
        std::fs::create_dir_all(root.join("crates/coopnav-zenoh")).unwrap();
        std::fs::write(
            root.join("Cargo.toml"),
            "[workspace.package]\nrust-version = \"1.88\"\n[workspace.lints.rust]\nunsafe_code = \"forbid\" # why\n[workspace.lints.clippy]\nunwrap_used = \"warn\"\n",
        )
        .unwrap();
        let zenoh = root.join("crates/coopnav-zenoh/Cargo.toml");
        std::fs::write(
            &zenoh,
            "[package]\nrust-version = \"1.88\"\n[lints.rust]\nunsafe_code = \"forbid\"\n\n[lints.clippy]\nunwrap_used = \"warn\"\n[workspace]\n",
        )
        .unwrap();
        let same = check_zenoh_policy(&root);
        std::fs::write(
            &zenoh,
            "[package]\nrust-version = \"1.89\"\n[lints.rust]\nunsafe_code = \"forbid\"\n[lints.clippy]\n",
        )
        .unwrap();
        let differ = check_zenoh_policy(&root);
        std::fs::remove_dir_all(&root).ok();
        assert!(same.is_empty(), "{same:?}");
        assert_eq!(differ.len(), 2, "{differ:?}");
        assert!(differ[0].contains("unwrap_used"), "{differ:?}");
        assert!(differ[1].contains("1.89"), "{differ:?}");
    }
}
