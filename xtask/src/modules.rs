//! The module-circle check of `cargo xtask tidy`: within a crate, the
//! modules that depend on each other through `crate::…`, `super::…` and
//! `self::…` paths form no circle.
//!
//! A module is a file or directory under `src/` (`src/plot/legend.rs` is
//! `plot::legend`, `src/plot/mod.rs` is `plot`); inline modules (`mod tests
//! { … }`) belong to their file. A path names the longest module prefix it
//! has (`crate::run::RunResult` depends on `run`, `crate::run::record::X` on
//! `run::record`). Dependencies are compared among siblings: an edge from
//! `a::x` to `b::y` counts as `a → b` (what `a` needs of `b` is what its
//! parts need), and an edge between a module and its own ancestor or
//! descendant (a parent re-exporting a child, a child using its parent's
//! helpers) is part of one module and does not count. A circle among
//! siblings means neither can be read, tested or moved without the other.
//!
//! The sources are read as text: comments and string literals are skipped,
//! `use` trees (`use crate::{a::X, b::{c, d}};`) are expanded, and every
//! other `crate::`/`super::` path in the code counts too.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module: its path segments below the crate root (`[]` is the root).
type Module = Vec<String>;

/// The module of `file` (relative to the crate's `src/`), or `None` for a
/// file that is not Rust.
fn module_of(rel: &Path) -> Option<Module> {
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop()?;
    let stem = last.strip_suffix(".rs")?;
    if !(parts.is_empty() && (stem == "lib" || stem == "main")) && stem != "mod" {
        parts.push(stem.to_string());
    }
    Some(parts)
}

/// `text` without comments and with string and character literals emptied,
/// so only code is left (line structure kept).
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    let mut block = 0usize;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if block > 0 {
            if c == '*' && next == Some('/') {
                block -= 1;
                i += 2;
            } else if c == '/' && next == Some('*') {
                block += 1;
                i += 2;
            } else {
                if c == '\n' {
                    out.push('\n');
                }
                i += 1;
            }
            continue;
        }
        match (c, next) {
            ('/', Some('/')) => {
                while i < chars.len() && chars[i] != '\n' {
                    i += 1;
                }
            }
            ('/', Some('*')) => {
                block = 1;
                i += 2;
            }
            ('"', _) => {
                out.push_str("\"\"");
                i += 1;
                while i < chars.len() && chars[i] != '"' {
                    if chars[i] == '\\' {
                        i += 1;
                    }
                    if chars.get(i) == Some(&'\n') {
                        out.push('\n');
                    }
                    i += 1;
                }
                i += 1;
            }
            // A character literal (`'a'`, `'\n'`, `'"'`), not a lifetime.
            ('\'', Some(n)) if chars.get(i + 2) == Some(&'\'') || n == '\\' => {
                out.push_str("' '");
                i += if n == '\\' {
                    chars[i + 2..]
                        .iter()
                        .position(|&x| x == '\'')
                        .map_or(chars.len(), |p| i + 3 + p)
                        - i
                } else {
                    3
                };
            }
            _ => {
                out.push(c);
                i += 1;
            }
        }
    }
    out
}

/// Expands a `use` tree (`crate::{a::X, b::{c, d}}`) into its paths.
fn expand_tree(tree: &str) -> Vec<String> {
    let tree: String = tree.chars().filter(|c| !c.is_whitespace()).collect();
    let Some(open) = tree.find('{') else {
        return vec![tree];
    };
    let prefix = &tree[..open];
    let Some(inner) = tree[open + 1..].strip_suffix('}') else {
        return vec![tree];
    };
    let mut parts = Vec::new();
    let mut depth = 0;
    let mut start = 0;
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.is_empty())
        .flat_map(expand_tree)
        .map(|p| format!("{prefix}{p}"))
        .collect()
}

/// Every module path in `code` (already [`code_only`]) that starts with
/// `crate`, `super` or `self`, with the number of inline modules (`mod x {`)
/// it sits in.
fn relative_paths(code: &str) -> Vec<(usize, Vec<String>)> {
    let mut found = Vec::new();
    // Open inline modules, as the brace depth at which each one opened.
    let mut inline: Vec<usize> = Vec::new();
    let mut depth = 0usize;
    let mut pending_mod = false;
    let bytes: Vec<char> = code.chars().collect();
    let mut i = 0;
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    while i < bytes.len() {
        let c = bytes[i];
        if c == '{' {
            depth += 1;
            if pending_mod {
                inline.push(depth);
                pending_mod = false;
            }
            i += 1;
            continue;
        }
        if c == '}' {
            if inline.last() == Some(&depth) {
                inline.pop();
            }
            depth = depth.saturating_sub(1);
            i += 1;
            continue;
        }
        if c == ';' {
            pending_mod = false;
        }
        if !is_ident(c) || (i > 0 && (is_ident(bytes[i - 1]) || bytes[i - 1] == ':')) {
            i += 1;
            continue;
        }
        let start = i;
        while i < bytes.len() && is_ident(bytes[i]) {
            i += 1;
        }
        let word: String = bytes[start..i].iter().collect();
        if word == "mod" {
            pending_mod = true;
            continue;
        }
        let is_use = word == "use";
        if !is_use && !matches!(word.as_str(), "crate" | "super" | "self") {
            continue;
        }
        let tree_start = if is_use { i } else { start };
        // A `use` runs to its `;`; another path to the first character that
        // cannot continue it.
        let mut end = tree_start;
        if is_use {
            while end < bytes.len() && bytes[end] != ';' {
                end += 1;
            }
        } else {
            while end < bytes.len() && (is_ident(bytes[end]) || bytes[end] == ':') {
                end += 1;
            }
        }
        let tree: String = bytes[tree_start..end].iter().collect();
        // `X as Y` imports `X`.
        let mut tokens = tree.split_whitespace();
        let mut tree = String::new();
        while let Some(t) = tokens.next() {
            if t == "as" {
                // The alias, and whatever punctuation follows it.
                let alias = tokens.next().unwrap_or("");
                tree.extend(alias.chars().filter(|c| !is_ident(*c)));
            } else {
                tree.push_str(t);
            }
        }
        for path in expand_tree(tree.trim_start_matches("::")) {
            let mut segs: Vec<String> = path
                .split("::")
                .map(str::to_string)
                .filter(|s| !s.is_empty() && s != "*")
                .collect();
            // In code (not a `use`), the last segment is an item: a
            // function, type or constant, even when a module has its name
            // (`crate::tracking_error(…)`, a re-exported function).
            if !is_use {
                segs.pop();
            }
            if segs
                .first()
                .is_some_and(|s| matches!(s.as_str(), "crate" | "super" | "self"))
            {
                found.push((inline.len(), segs));
            }
        }
        i = end.max(i);
    }
    found
}

/// The module a path names, resolved from `here` inside `inline` inline
/// modules: the longest prefix that is one of `modules`.
fn resolve(
    here: &Module,
    inline: usize,
    segs: &[String],
    modules: &BTreeSet<Module>,
) -> Option<Module> {
    let mut base: Module;
    let mut rest = segs;
    match segs.first().map(String::as_str) {
        Some("crate") => {
            base = Vec::new();
            rest = &segs[1..];
        }
        Some("self") => {
            base = here.clone();
            rest = &segs[1..];
        }
        Some("super") => {
            base = here.clone();
            let mut inside = inline;
            while rest.first().map(String::as_str) == Some("super") {
                if inside > 0 {
                    inside -= 1;
                } else {
                    base.pop()?;
                }
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    for s in rest {
        let mut next = base.clone();
        next.push(s.clone());
        if !modules.contains(&next) {
            break;
        }
        base = next;
    }
    Some(base)
}

/// The sibling edge of a dependency of `from` on `to`: both cut just below
/// their longest common prefix, or `None` when one contains the other.
fn sibling_edge(from: &Module, to: &Module) -> Option<(Module, Module)> {
    let common = from.iter().zip(to).take_while(|(a, b)| a == b).count();
    if common == from.len() || common == to.len() {
        return None;
    }
    Some((from[..=common].to_vec(), to[..=common].to_vec()))
}

/// The dependency graph of one crate's modules, from `(file, text)` pairs
/// with paths relative to its `src/`.
fn module_graph(sources: &[(PathBuf, String)]) -> BTreeMap<Module, BTreeSet<Module>> {
    let mut modules: BTreeSet<Module> = BTreeSet::new();
    for (rel, _) in sources {
        if let Some(m) = module_of(rel) {
            // A directory without mod.rs (`src/a/b.rs` beside `src/a.rs`) is
            // the module `a` too.
            for n in 0..=m.len() {
                modules.insert(m[..n].to_vec());
            }
        }
    }
    let mut graph: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (rel, text) in sources {
        let Some(here) = module_of(rel) else {
            continue;
        };
        for (inline, segs) in relative_paths(&code_only(text)) {
            let Some(to) = resolve(&here, inline, &segs, &modules) else {
                continue;
            };
            if let Some((a, b)) = sibling_edge(&here, &to) {
                graph.entry(a).or_default().insert(b);
            }
        }
    }
    graph
}

/// The circles of `graph` (each once, as the modules around it, starting at
/// its smallest).
fn circles(graph: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    let mut found: BTreeSet<Vec<Module>> = BTreeSet::new();
    for start in graph.keys() {
        // Shortest way back to `start`, breadth first, through modules not
        // smaller than it (so each circle is found from its smallest).
        let mut prev: BTreeMap<&Module, &Module> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([start]);
        let mut closed = None;
        while let Some(m) = queue.pop_front() {
            for n in graph.get(m).into_iter().flatten() {
                if n == start {
                    closed = Some(m);
                    break;
                }
                if n > start && !prev.contains_key(n) {
                    prev.insert(n, m);
                    queue.push_back(n);
                }
            }
            if closed.is_some() {
                break;
            }
        }
        if let Some(mut m) = closed {
            let mut circle = vec![m.clone()];
            while m != start {
                m = prev[m];
                circle.push(m.clone());
            }
            circle.reverse();
            found.insert(circle);
        }
    }
    found.into_iter().collect()
}

fn name(m: &Module) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        m.join("::")
    }
}

/// Circles found before this check existed, not yet untangled (`crate
/// source folder: a → b → a`, as the check prints them), and why they
/// stay for now. An entry that no longer matches a circle is a finding too,
/// so the list only shrinks.
pub(crate) const KNOWN_CIRCLES: &[(&str, &str)] = &[
    (
        "crates/ccg-reduce/src: message::compact → message::encode → message::compact",
        "not yet untangled: the compact form borrows the encoder's shifted support",
    ),
    (
        "crates/ccg-reduce/src: nd::absorb → nd::work → nd::absorb",
        "not yet untangled: the work list calls the absorber that edits it",
    ),
    (
        "crates/coopnav-zenoh/src: pki → secrets → pki",
        "not yet untangled: the key files and the secrets read each other's helpers",
    ),
];

/// The circles among the modules of one crate (`label` names its source
/// folder), as `label: a → b → a`.
fn crate_circles(label: &str, sources: &[(PathBuf, String)]) -> Vec<String> {
    circles(&module_graph(sources))
        .into_iter()
        .map(|c| {
            let mut names: Vec<String> = c.iter().map(name).collect();
            names.push(name(&c[0]));
            format!("{label}: {}", names.join(" → "))
        })
        .collect()
}

/// Every crate under `crates/` and `xtask` has no circle among its modules
/// but those of [`KNOWN_CIRCLES`].
pub(crate) fn check_module_circles(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    let mut found = Vec::new();
    let mut srcs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path().join("src"))
        .collect();
    srcs.push(root.join("xtask/src"));
    srcs.sort();
    for src in srcs.into_iter().filter(|s| s.is_dir()) {
        let sources: Vec<(PathBuf, String)> = crate::walk::files(&src, &["."], &[".rs"])
            .into_iter()
            .filter_map(|p| {
                let rel = p.strip_prefix(&src).ok()?.to_path_buf();
                let rel = rel.strip_prefix(".").map_or(rel.clone(), Path::to_path_buf);
                Some((rel, std::fs::read_to_string(&p).ok()?))
            })
            .collect();
        let label = src.strip_prefix(root).unwrap_or(&src).display().to_string();
        found.extend(crate_circles(&label, &sources));
    }
    for circle in &found {
        if !KNOWN_CIRCLES.iter().any(|(c, _)| c == circle) {
            findings.push(format!("modules import each other: {circle}"));
        }
    }
    for (known, _) in KNOWN_CIRCLES {
        if !found.contains(&known.to_string()) {
            findings.push(format!(
                "KNOWN_CIRCLES lists `{known}`, which is no longer a circle: remove it"
            ));
        }
    }
    findings
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sources(files: &[(&str, &str)]) -> Vec<(PathBuf, String)> {
        files
            .iter()
            .map(|(p, t)| (PathBuf::from(p), (*t).to_string()))
            .collect()
    }

    #[test]
    fn files_name_their_modules() {
        assert_eq!(module_of(Path::new("lib.rs")), Some(vec![]));
        assert_eq!(
            module_of(Path::new("plot/mod.rs")),
            Some(vec!["plot".into()])
        );
        assert_eq!(
            module_of(Path::new("plot/legend.rs")),
            Some(vec!["plot".into(), "legend".into()])
        );
        assert_eq!(module_of(Path::new("figures.txt")), None);
    }

    #[test]
    fn use_trees_expand_and_comments_and_strings_do_not_count() {
        let code = code_only(
            "use crate::{a::X, b::{c, d as e}};\n// use crate::z;\nlet s = \"crate::y\";\n\
             /* crate::w */ f(super::q::r());\n",
        );
        let paths: Vec<String> = relative_paths(&code)
            .into_iter()
            .map(|(_, s)| s.join("::"))
            .collect();
        // In code the last segment is the item (`r`), not a module.
        assert_eq!(
            paths,
            ["crate::a::X", "crate::b::c", "crate::b::d", "super::q"]
        );
    }

    #[test]
    fn sibling_circles_are_found_and_parent_child_links_are_not() {
        // legend ↔ set_figure through `super::` and `crate::`; mod.rs
        // re-exports both and they use its helpers (not a circle).
        let files = sources(&[
            ("lib.rs", "pub mod plot;\npub mod summary;\n"),
            (
                "plot/mod.rs",
                "mod legend;\nmod set_figure;\npub use set_figure::Shape;\npub struct Rgb;\n",
            ),
            (
                "plot/legend.rs",
                "use super::set_figure::Shape;\nuse super::Rgb;\n",
            ),
            (
                "plot/set_figure.rs",
                "use crate::plot::legend::Entry;\n#[cfg(test)]\nmod tests {\n    use super::*;\n    use super::super::Rgb;\n}\n",
            ),
            ("summary.rs", "use crate::plot::Rgb;\n"),
        ]);
        let found = crate_circles("x", &files);
        assert_eq!(found, ["x: plot::legend → plot::set_figure → plot::legend"]);
        // A deeper part counts for its top module: summary → plot and
        // plot::legend → summary close a circle between plot and summary.
        let mut more = files.clone();
        more[2].1.push_str("fn f() { crate::summary::g(); }\n");
        let found = crate_circles("x", &more);
        assert!(
            found.contains(&"x: plot → summary → plot".to_string()),
            "{found:?}"
        );
        // Without the legend → set_figure import, no circle is left.
        let mut fixed = files;
        fixed[2].1 = "use super::Rgb;\n".into();
        assert!(crate_circles("x", &fixed).is_empty());
    }
}
