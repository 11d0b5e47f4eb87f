//! One resolution of the shared dependencies: `crates/coopnav-zenoh` is a
//! Cargo workspace of its own, with its own `Cargo.lock`. The packages the
//! root's crates pull into that build (everything reachable from the
//! repository crates other than `coopnav-zenoh` itself) must be resolved
//! to versions the root lock also resolves, so that the multi-process run
//! computes with the same code as `scenarios run` of the root workspace.
//! A package only the transport uses (a second major version that Zenoh
//! needs, say) is not compared.
//!
//! Reads both lock files as text: `[[package]]` entries with `name`,
//! `version`, `source` (absent for a path crate) and `dependencies`
//! (`"name"`, or `"name version"` / `"name version (source)"` where the
//! name alone is ambiguous).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One `[[package]]` entry of a lock file.
#[derive(Debug, Default, Clone)]
struct Package {
    name: String,
    version: String,
    /// A path crate of the repository (no `source`).
    local: bool,
    /// As written: `name` or `name version [(source)]`.
    dependencies: Vec<String>,
}

/// The value of a `key = "value"` line.
fn quoted(line: &str) -> Option<&str> {
    let (_, v) = line.split_once('=')?;
    Some(v.trim().trim_matches('"'))
}

/// The packages of a lock file.
fn parse(lock: &str) -> Vec<Package> {
    let mut out: Vec<Package> = Vec::new();
    let mut in_deps = false;
    for line in lock.lines() {
        let t = line.trim();
        if t == "[[package]]" {
            out.push(Package {
                local: true,
                ..Package::default()
            });
            in_deps = false;
            continue;
        }
        let Some(p) = out.last_mut() else { continue };
        if in_deps {
            if t.starts_with(']') {
                in_deps = false;
            } else if let Some(d) = t.trim_end_matches(',').strip_prefix('"') {
                p.dependencies.push(d.trim_end_matches('"').to_string());
            }
        } else if t.starts_with("name =") {
            p.name = quoted(t).unwrap_or_default().to_string();
        } else if t.starts_with("version =") {
            p.version = quoted(t).unwrap_or_default().to_string();
        } else if t.starts_with("source =") {
            p.local = false;
        } else if t.starts_with("dependencies = [") {
            in_deps = !t.ends_with(']');
        }
    }
    out
}

/// The packages reachable from the local crates other than `skip`, as
/// `(name, version)`.
fn reachable(packages: &[Package], skip: &str) -> BTreeSet<(String, String)> {
    let mut by_name: BTreeMap<&str, Vec<&Package>> = BTreeMap::new();
    for p in packages {
        by_name.entry(&p.name).or_default().push(p);
    }
    let resolve = |dep: &str| -> Option<&Package> {
        let mut parts = dep.split(' ');
        let name = parts.next()?;
        let candidates = by_name.get(name)?;
        match parts.next() {
            Some(v) => candidates.iter().copied().find(|p| p.version == v),
            None => candidates.first().copied(),
        }
    };
    let mut seen = BTreeSet::new();
    let mut stack: Vec<&Package> = packages
        .iter()
        .filter(|p| p.local && p.name != skip)
        .collect();
    while let Some(p) = stack.pop() {
        if seen.insert((p.name.clone(), p.version.clone())) {
            stack.extend(p.dependencies.iter().filter_map(|d| resolve(d)));
        }
    }
    seen
}

/// Findings: every package the root's crates pull into the `sub` lock
/// (whose own crate is `skip`) under a name the `root` lock also has, at a
/// version the root lock does not have.
pub(crate) fn compare_locks(root: &str, sub: &str, skip: &str, sub_path: &str) -> Vec<String> {
    let mut root_versions: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for p in parse(root) {
        root_versions.entry(p.name).or_default().insert(p.version);
    }
    reachable(&parse(sub), skip)
        .into_iter()
        .filter_map(|(name, version)| {
            let theirs = root_versions.get(&name)?;
            (!theirs.contains(&version)).then(|| {
                let list: Vec<&str> = theirs.iter().map(String::as_str).collect();
                format!(
                    "{sub_path}: {name} {version}, which the root's crates use there, is {} in Cargo.lock \
                     (seed the lock from the root's: copy Cargo.lock and run `cargo update --workspace` there)",
                    list.join(", ")
                )
            })
        })
        .collect()
}

/// The check on the repository's two lock files.
pub(crate) fn check_zenoh_lock(root: &Path) -> Vec<String> {
    let sub_path = "crates/coopnav-zenoh/Cargo.lock";
    let (Ok(root_lock), Ok(sub)) = (
        std::fs::read_to_string(root.join("Cargo.lock")),
        std::fs::read_to_string(root.join(sub_path)),
    ) else {
        return Vec::new();
    };
    compare_locks(&root_lock, &sub, "coopnav-zenoh", sub_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROOT: &str = r#"
[[package]]
name = "core"
version = "0.1.0"
dependencies = [
 "itertools 0.13.0",
 "rand",
]

[[package]]
name = "itertools"
version = "0.13.0"
source = "registry+https://github.com/rust-lang/crates.io-index"

[[package]]
name = "rand"
version = "0.10.5"
source = "registry+https://github.com/rust-lang/crates.io-index"
"#;

    fn sub(core_itertools: &str) -> String {
        format!(
            r#"
[[package]]
name = "core"
version = "0.1.0"
dependencies = [
 "itertools {core_itertools}",
 "rand 0.10.5",
]

[[package]]
name = "itertools"
version = "{core_itertools}"
source = "registry+https://github.com/rust-lang/crates.io-index"

[[package]]
name = "rand"
version = "0.10.5"
source = "registry+https://github.com/rust-lang/crates.io-index"

[[package]]
name = "rand"
version = "0.8.8"
source = "registry+https://github.com/rust-lang/crates.io-index"

[[package]]
name = "transport"
version = "0.1.0"
dependencies = [
 "core",
 "rand 0.8.8",
]
"#
        )
    }

    #[test]
    fn the_same_versions_pass_and_a_version_only_the_transport_uses_is_not_compared() {
        assert!(compare_locks(ROOT, &sub("0.13.0"), "transport", "sub.lock").is_empty());
    }

    #[test]
    fn a_shared_package_at_another_version_is_a_finding() {
        let findings = compare_locks(ROOT, &sub("0.14.0"), "transport", "sub.lock");
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert!(findings[0].contains("itertools 0.14.0") && findings[0].contains("0.13.0"));
    }

    #[test]
    fn the_repository_locks_agree() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert!(check_zenoh_lock(&root).is_empty());
    }
}
