//! `cargo xtask tidy`: the checks that keep the codebase as the style anchors
//! ask. Each check returns findings, one line each, with
//! the file and line; no finding means the check passed.
//!
//! * **Citations.** Every citation key in the sources and the documents
//!   (`[Scott16]`, `[RS, Alg. 1]`, `\[Girard05\]`) is listed in
//!   `docs/references.md`, every entry there has a DOI, an arXiv id or a
//!   stated reason, and nothing cites a path outside the repository
//!   ("math notes", `../shared/…`).
//! * **Soundness sections.** Every public function of `ccg-core` and
//!   `ccg-reduce` whose name says it approximates (supports, hulls, areas,
//!   polygons, reductions, emptiness and membership, outward encodings) has a
//!   `# Soundness` section in its doc comment.
//! * **One list of figures.** `crates/scenarios-cli/figures.txt` is the list; the
//!   figure test and xtask read it, and xtask names no figure itself.
//! * **Layering.** `ccg-reduce` names no vehicle, fleet or slot
//!   ([`FLEET_WORDS`]).
//! * **Crate layers.** Each crate depends only on the repository crates its
//!   layer allows (`structure::CRATE_LAYERS`).
//! * **No module circles.** Within a crate, no two sibling modules import
//!   each other, directly or around a circle (`modules`).
//! * **Boundaries.** `coopnav` names no clock, thread, random source or
//!   I/O, and the Zenoh transport's lock file holds no figure or terminal
//!   crate (`boundaries`).
//! * **No tracker numbers.** No document or comment cites an issue by its
//!   number (`tracker_refs`): it says what was measured or found, and when.
//! * **One resolution.** The packages the root's crates pull into the
//!   Zenoh transport's build (`crates/coopnav-zenoh/Cargo.lock`) are at
//!   versions the root `Cargo.lock` resolves (`locks`).
//! * **Function length.** No library function is over 120 lines, except
//!   those of `structure::LONG_FUNCTIONS`, each with its reason.
//! * **File length.** No library source file is over [`MAX_LINES`] lines,
//!   except the files of [`LONG_FILES`], each with its reason.
//! * **Maths.** Crates with ```` ```math ```` blocks carry the KaTeX header
//!   and the docs.rs metadata that uses it.
//! * **Docs.** `cargo doc --workspace --no-deps` with warnings denied and
//!   the KaTeX header (the full run only: it builds the docs, which the
//!   `#[test]` does not). The result is in `target/doc`, maths rendered.
//!
//! The static checks also run as a test of this crate, so that `cargo test`
//! fails on the same findings as CI.

use std::path::{Path, PathBuf};

use crate::walk::files;

/// Longest library source file, in lines, unless listed in [`LONG_FILES`].
pub(crate) const MAX_LINES: usize = 800;

/// Library files allowed over [`MAX_LINES`], and why one job needs them.
pub(crate) const LONG_FILES: &[(&str, &str)] = &[(
    "crates/ccg-core/src/testkit.rs",
    "test-only generators of random sets behind the `testkit` feature: one job, many shapes",
)];

/// Name fragments of public functions that return approximations.
const APPROXIMATING: &[&str] = &[
    "support",
    "hull",
    "area",
    "polygon",
    "reduce",
    "emptiness",
    "contains",
    "encode",
    "outer",
    "inner",
    "bounds",
];

/// Keys cited without an author–year form.
const PLAIN_KEYS: &[&str] = &["RS", "DSOR", "Clarabel"];

fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

/// The keys defined in `docs/references.md` (`- **[Key]** …`) and the
/// entries without a DOI, an arXiv id or a stated reason.
fn reference_keys(root: &Path, findings: &mut Vec<String>) -> Vec<String> {
    let path = root.join("docs/references.md");
    let Ok(text) = std::fs::read_to_string(&path) else {
        findings.push("docs/references.md is missing".into());
        return Vec::new();
    };
    let mut keys = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let Some(rest) = line.strip_prefix("- **[") else {
            continue;
        };
        let Some(end) = rest.find("]**") else {
            continue;
        };
        keys.push(rest[..end].to_string());
        let lower = line.to_lowercase();
        if !(lower.contains("doi:") || lower.contains("arxiv:") || lower.contains("no doi")) {
            findings.push(format!(
                "docs/references.md:{}: [{}] has no DOI, arXiv id or \"no DOI\" reason",
                i + 1,
                &rest[..end]
            ));
        }
    }
    keys
}

/// Whether `key` has the shape of a citation key.
fn looks_like_key(key: &str) -> bool {
    if PLAIN_KEYS.contains(&key) {
        return true;
    }
    let b = key.as_bytes();
    b.len() >= 4
        && b[0].is_ascii_uppercase()
        && b[..b.len() - 2].iter().all(u8::is_ascii_alphabetic)
        && b[b.len() - 2..].iter().all(u8::is_ascii_digit)
}

/// The citation keys in one line: `[Key]`, `[Key, …]` and `\[Key\]`.
fn cited_keys(line: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(open) = rest.find('[') {
        rest = &rest[open + 1..];
        let end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric()))
            .unwrap_or(rest.len());
        let key = &rest[..end];
        let after = &rest[end..];
        let closes = after.starts_with(']') || after.starts_with(',') || after.starts_with("\\]");
        if closes && looks_like_key(key) {
            out.push(key);
        }
    }
    out
}

/// Citations and paths outside the repository.
pub(crate) fn check_citations(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    let keys = reference_keys(root, &mut findings);
    let sources = files(
        root,
        &["crates", "xtask/src", "docs", "README.md"],
        &[".rs", ".md", ".toml"],
    );
    let outside = [
        "math notes",
        "math-notes",
        "../shared",
        "shared/papers",
        "shared/notes",
    ];
    for path in sources {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let name = rel(root, &path);
        if name == "xtask/src/tidy.rs" {
            continue;
        }
        for (i, line) in text.lines().enumerate() {
            for key in cited_keys(line) {
                if !keys.iter().any(|k| k == key) {
                    findings.push(format!(
                        "{name}:{}: [{key}] is not in docs/references.md",
                        i + 1
                    ));
                }
            }
            let lower = line.to_lowercase();
            for o in outside {
                if lower.contains(o) {
                    findings.push(format!(
                        "{name}:{}: cites `{o}`, which is outside the repository",
                        i + 1
                    ));
                }
            }
        }
    }
    findings
}

/// `# Soundness` sections of approximating public functions.
pub(crate) fn check_soundness_sections(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    for path in files(
        root,
        &["crates/ccg-core/src", "crates/ccg-reduce/src"],
        &[".rs"],
    ) {
        let name = rel(root, &path);
        if name.ends_with("testkit.rs") {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let lines: Vec<&str> = text.lines().collect();
        let mut in_tests = false;
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            if t.starts_with("#[cfg(test)]") {
                in_tests = true;
            }
            if in_tests {
                continue;
            }
            let Some(sig) = t.strip_prefix("pub fn ") else {
                continue;
            };
            let fname: String = sig
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !APPROXIMATING.iter().any(|f| fname.contains(f)) {
                continue;
            }
            // The doc comment above, skipping attributes.
            let mut j = i;
            let mut doc = Vec::new();
            while j > 0 {
                j -= 1;
                let above = lines[j].trim_start();
                if above.starts_with("///") {
                    doc.push(above);
                } else if above.starts_with("#[") || above.is_empty() && doc.is_empty() {
                    continue;
                } else {
                    break;
                }
            }
            if !doc.iter().any(|l| l.contains("# Soundness")) {
                findings.push(format!(
                    "{name}:{}: `pub fn {fname}` approximates but has no `# Soundness` section",
                    i + 1
                ));
            }
        }
    }
    findings
}

/// One list of figures.
pub(crate) fn check_figure_list(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    let list = root.join("crates/scenarios-cli/figures.txt");
    let Ok(text) = std::fs::read_to_string(&list) else {
        return vec!["crates/scenarios-cli/figures.txt is missing".into()];
    };
    let stems: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    // The figure test checks every stem of the list (and may look into a
    // few of them by name); xtask names none.
    for (reader, may_name) in [
        ("crates/scenarios-cli/tests/figures.rs", true),
        ("xtask/src/main.rs", false),
    ] {
        let Ok(src) = std::fs::read_to_string(root.join(reader)) else {
            findings.push(format!("{reader} is missing"));
            continue;
        };
        if !src.contains("figures.txt") && !src.contains("expected_figures(") {
            findings.push(format!(
                "{reader} does not read crates/scenarios-cli/figures.txt"
            ));
        }
        for stem in stems.iter().filter(|_| !may_name) {
            if src.contains(&format!("\"{stem}")) {
                findings.push(format!("{reader} names the figure `{stem}` itself"));
            }
        }
    }
    findings
}

/// Library files over [`MAX_LINES`] lines that [`LONG_FILES`] does not list.
pub(crate) fn check_file_lengths(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    for path in files(root, &["crates"], &[".rs"]) {
        let name = rel(root, &path);
        if !name.contains("/src/") {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let n = text.lines().count();
        if n > MAX_LINES && !LONG_FILES.iter().any(|(f, _)| *f == name) {
            findings.push(format!(
                "{name}: {n} lines (over {MAX_LINES}); split it by job or list it in LONG_FILES with the reason"
            ));
        }
    }
    findings
}

/// Words of the fleet that `ccg-reduce`'s sources may not use: the crate is
/// set algebra and a message codec, and what its coordinates mean is its
/// callers' business.
pub(crate) const FLEET_WORDS: &[&str] =
    &["vehicle", "fleet", "slot", "tdma", "coopnav", "scenarios"];

/// `ccg-reduce` knows no vehicles, fleets or slots: none of [`FLEET_WORDS`]
/// in its library sources, code or comments (case-insensitive).
pub(crate) fn check_layering(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    for path in files(root, &["crates/ccg-reduce/src"], &[".rs"]) {
        let name = rel(root, &path);
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        for (i, line) in text.lines().enumerate() {
            let lower = line.to_lowercase();
            if let Some(w) = FLEET_WORDS.iter().find(|w| lower.contains(*w)) {
                findings.push(format!(
                    "{name}:{}: `{w}`: ccg-reduce knows nothing of fleets (say it in the caller's terms)",
                    i + 1
                ));
            }
        }
    }
    findings
}

/// Crates whose doc comments hold ```math blocks carry the KaTeX header
/// (`docs/katex-header.html`, copied into the crate so that docs.rs finds it)
/// and the docs.rs metadata that passes it to rustdoc.
pub(crate) fn check_katex(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    let Ok(header) = std::fs::read_to_string(root.join("docs/katex-header.html")) else {
        return vec!["docs/katex-header.html is missing".into()];
    };
    let Ok(crates) = std::fs::read_dir(root.join("crates")) else {
        return findings;
    };
    let mut dirs: Vec<PathBuf> = crates.flatten().map(|e| e.path()).collect();
    dirs.sort();
    for dir in dirs {
        let uses_math = files(&dir, &["src"], &[".rs"])
            .iter()
            .any(|f| std::fs::read_to_string(f).is_ok_and(|t| t.contains("```math")));
        if !uses_math {
            continue;
        }
        let name = rel(root, &dir);
        match std::fs::read_to_string(dir.join("katex-header.html")) {
            Ok(copy) if copy == header => {}
            Ok(_) => findings.push(format!(
                "{name}/katex-header.html differs from docs/katex-header.html"
            )),
            Err(_) => findings.push(format!("{name}/katex-header.html is missing")),
        }
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap_or_default();
        if !(manifest.contains("[package.metadata.docs.rs]")
            && manifest.contains("\"--html-in-header\", \"katex-header.html\""))
        {
            findings.push(format!(
                "{name}/Cargo.toml does not pass katex-header.html to rustdoc on docs.rs"
            ));
        }
    }
    findings
}

/// Every static check (no build).
pub(crate) fn static_checks(root: &Path) -> Vec<String> {
    let mut all = check_citations(root);
    all.extend(check_katex(root));
    all.extend(check_soundness_sections(root));
    all.extend(check_figure_list(root));
    all.extend(check_file_lengths(root));
    all.extend(check_layering(root));
    all.extend(crate::structure::check_crate_layers(root));
    all.extend(crate::modules::check_module_circles(root));
    all.extend(crate::structure::check_zenoh_policy(root));
    all.extend(crate::locks::check_zenoh_lock(root));
    all.extend(crate::tracker_refs::check_tracker_refs(root));
    all.extend(crate::boundaries::check_boundaries(root));
    all.extend(crate::structure::check_function_lengths(
        root,
        &files(root, &["crates"], &[".rs"]),
    ));
    all
}

/// `cargo doc --workspace --no-deps` with warnings denied, with the KaTeX
/// header (so the result renders the maths, as on docs.rs).
pub(crate) fn check_docs(root: &Path) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let header = root.join("docs/katex-header.html");
    let status = std::process::Command::new(cargo)
        .current_dir(root)
        .env(
            "RUSTDOCFLAGS",
            format!("-D warnings --html-in-header {}", header.display()),
        )
        .args([
            "doc",
            "--workspace",
            "--no-deps",
            "--all-features",
            "--quiet",
        ])
        .status();
    match status {
        Ok(s) if s.success() => Vec::new(),
        Ok(s) => vec![format!("cargo doc with warnings denied failed ({s})")],
        Err(e) => vec![format!("could not run cargo doc: {e}")],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_recognised() {
        assert_eq!(
            cited_keys("see [Scott16, Thm. 1] and \\[Girard05\\]"),
            ["Scott16", "Girard05"]
        );
        assert_eq!(cited_keys("[RS, Alg. 1] [`Ccg`] [Ccg] [a, b]"), ["RS"]);
        assert!(cited_keys("x[i] = v[2 * i]").is_empty());
    }

    #[test]
    fn the_layering_check_sees_a_fleet_word() {
        let root = std::env::temp_dir().join(format!("tidy-layering-{}", std::process::id()));
        let src = root.join("crates/ccg-reduce/src");
        std::fs::create_dir_all(&src).unwrap();
        std::fs::write(
            src.join("lib.rs"),
            "//! Sets.\n/// The Vehicle's set.\npub fn f() {}\n",
        )
        .unwrap();
        let findings = check_layering(&root);
        std::fs::remove_dir_all(&root).unwrap();
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert!(
            findings[0].starts_with("crates/ccg-reduce/src/lib.rs:2: `vehicle`"),
            "{findings:?}"
        );
    }

    #[test]
    fn the_repository_passes_the_static_checks() {
        let root = crate::project_root();
        let findings = static_checks(&root);
        assert!(
            findings.is_empty(),
            "cargo xtask tidy:\n{}",
            findings.join("\n")
        );
    }
}
