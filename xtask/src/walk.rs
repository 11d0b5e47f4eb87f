//! The files the checks read: one walk of the tree, shared by every check
//! (so no check module needs another to find its files).

use std::path::{Path, PathBuf};

/// Every source and document file the checks read, relative to `root`.
pub(crate) fn files(root: &Path, dirs: &[&str], exts: &[&str]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack: Vec<PathBuf> = dirs.iter().map(|d| root.join(d)).collect();
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            if dir.is_file() {
                out.push(dir);
            }
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name();
            let name = name.to_string_lossy();
            if path.is_dir() {
                if name != "target" && !name.starts_with('.') {
                    stack.push(path);
                }
            } else if exts.iter().any(|e| name.ends_with(e)) {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// Calls `visit(file, line_number, line)` for every line of the files of
/// [`files`] (1-based line numbers, `file` relative to `root`); unreadable
/// files are skipped.
pub(crate) fn for_each_line(
    root: &Path,
    dirs: &[&str],
    exts: &[&str],
    mut visit: impl FnMut(&str, usize, &str),
) {
    for path in files(root, dirs, exts) {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let rel = path
            .strip_prefix(root)
            .unwrap_or(&path)
            .display()
            .to_string();
        for (i, line) in text.lines().enumerate() {
            visit(&rel, i + 1, line);
        }
    }
}
