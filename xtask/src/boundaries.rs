//! Two promises the architecture makes, checked from the sources:
//!
//! * **The observer is sans-IO.** `coopnav`'s library code names no clock,
//!   thread, random source, file system, network or environment
//!   ([`SANS_IO_FORBIDDEN`]), and its manifest lists no random-number crate
//!   among its normal dependencies. Time, randomness and I/O belong to the
//!   drivers (`coopnav-sim`, `coopnav-zenoh`), as in quinn-proto.
//! * **The transport links no figure or terminal code.** The Zenoh
//!   workspace's lock file holds none of [`TRANSPORT_FORBIDDEN`]: a vehicle
//!   process builds no plotting, font, progress-bar or command-line crate.

use std::path::Path;

/// Paths `coopnav`'s library code may not name (outside comments).
pub(crate) const SANS_IO_FORBIDDEN: &[&str] = &[
    "std::time",
    "Instant::",
    "SystemTime",
    "std::thread",
    "thread::spawn",
    "thread::scope",
    "rand::",
    "getrandom",
    "std::fs",
    "std::net",
    "std::env",
    "std::process",
];

/// Packages the Zenoh transport's lock file may not contain.
pub(crate) const TRANSPORT_FORBIDDEN: &[&str] = &[
    "plotters",
    "plotters-bitmap",
    "plotters-svg",
    "ab_glyph",
    "dejavu",
    "clap",
    "indicatif",
    "scenarios-plot",
    "scenarios-cli",
];

/// Findings of both checks.
pub(crate) fn check_boundaries(root: &Path) -> Vec<String> {
    let mut findings = check_sans_io(root);
    findings.extend(check_transport_lock(root));
    findings
}

fn check_sans_io(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    crate::walk::for_each_line(root, &["crates/coopnav/src"], &[".rs"], |file, n, line| {
        if let Some(name) = forbidden_in_code(line) {
            findings.push(format!(
                "{file}:{n}: `coopnav` is sans-IO, but this line names `{name}`: time, randomness and I/O belong to the driver"
            ));
        }
    });
    let manifest = root.join("crates/coopnav/Cargo.toml");
    if let Ok(text) = std::fs::read_to_string(&manifest) {
        for dep in normal_dependencies(&text) {
            if dep == "rand" || dep.starts_with("rand_") || dep == "getrandom" {
                findings.push(format!(
                    "crates/coopnav/Cargo.toml: `{dep}` is a normal dependency of the sans-IO observer"
                ));
            }
        }
    }
    findings
}

/// The first forbidden name on the code part of `line` (before any `//`).
fn forbidden_in_code(line: &str) -> Option<&'static str> {
    let code = line.split("//").next().unwrap_or("");
    SANS_IO_FORBIDDEN.iter().copied().find(|f| code.contains(f))
}

/// Dependency names of a manifest's `[dependencies]` table.
fn normal_dependencies(manifest: &str) -> Vec<String> {
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in manifest.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            in_deps = t == "[dependencies]";
            continue;
        }
        if in_deps && !t.is_empty() && !t.starts_with('#') {
            let name = t.split(['=', '.', ' ']).next().unwrap_or("");
            out.push(name.to_string());
        }
    }
    out
}

fn check_transport_lock(root: &Path) -> Vec<String> {
    let lock = root.join("crates/coopnav-zenoh/Cargo.lock");
    let Ok(text) = std::fs::read_to_string(&lock) else {
        return Vec::new();
    };
    locked_packages(&text)
        .into_iter()
        .filter(|p| TRANSPORT_FORBIDDEN.contains(&p.as_str()))
        .map(|p| {
            format!(
                "crates/coopnav-zenoh/Cargo.lock: the transport links `{p}` (figure, font or terminal code)"
            )
        })
        .collect()
}

/// Package names of a `Cargo.lock`.
fn locked_packages(lock: &str) -> Vec<String> {
    lock.lines()
        .filter_map(|l| l.strip_prefix("name = \""))
        .filter_map(|l| l.strip_suffix('"'))
        .map(str::to_string)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn code_not_comments() {
        assert_eq!(
            forbidden_in_code("let t = std::time::Instant::now();"),
            Some("std::time")
        );
        assert_eq!(forbidden_in_code("use rand::Rng;"), Some("rand::"));
        assert_eq!(forbidden_in_code("/// reads no clock (`std::time`)"), None);
        assert_eq!(forbidden_in_code("x += 1; // not std::fs"), None);
        assert_eq!(
            forbidden_in_code("threads: config.reduction.threads,"),
            None
        );
    }

    #[test]
    fn reads_dependencies_and_locks() {
        let manifest = "[package]\nname = \"coopnav\"\n[dependencies]\nrand.workspace = true\nblake3 = \"1\"\n# comment\n[dev-dependencies]\nproptest = \"1\"\n";
        assert_eq!(normal_dependencies(manifest), vec!["rand", "blake3"]);
        let lock =
            "[[package]]\nname = \"clap\"\nversion = \"4.5.0\"\n\n[[package]]\nname = \"zenoh\"\n";
        assert_eq!(locked_packages(lock), vec!["clap", "zenoh"]);
    }
}
