//! No document or comment cites the project's issue tracker by number.
//!
//! "Fixed in issue 12" tells a reader of the repository nothing: the tracker
//! is not part of it, and numbers are reused when a tracker moves. A doc
//! says what was measured or found, and when. Links to other projects'
//! trackers (`eclipse-zenoh/zenoh#2557`, a full `https://…/issues/N` URL)
//! name their project and stay allowed.

use std::path::Path;

/// Directories and files whose text is read.
const SCANNED: &[&str] = &["crates", "docs", "xtask", "README.md", "scripts"];

/// Extensions of the files read.
const EXTENSIONS: &[&str] = &[".rs", ".md", ".toml", ".py", ".sh", ".txt", ".pyi"];

/// Findings: every `issue N` / `issues N` / `issue #N` (any case) in the
/// scanned files, one line each with file and line.
pub(crate) fn check_tracker_refs(root: &Path) -> Vec<String> {
    let mut findings = Vec::new();
    crate::walk::for_each_line(root, SCANNED, EXTENSIONS, |file, n, line| {
        if file == "xtask/src/tracker_refs.rs" {
            return;
        }
        if let Some(cited) = tracker_ref(line) {
            findings.push(format!(
                "{file}:{n}: cites the issue tracker (`{cited}`): say what was measured or found, and when"
            ));
        }
    });
    findings
}

/// The first `issue N`-like citation of our own tracker in `line`.
fn tracker_ref(line: &str) -> Option<String> {
    let lower = line.to_ascii_lowercase();
    let bytes = lower.as_bytes();
    let mut from = 0;
    while let Some(at) = lower[from..].find("issue") {
        let start = from + at;
        from = start + 5;
        // A word of its own: not `reissue`, and not a URL path `/issues/`.
        if start > 0 && (bytes[start - 1].is_ascii_alphanumeric() || bytes[start - 1] == b'/') {
            continue;
        }
        let mut j = start + 5;
        if bytes.get(j) == Some(&b's') {
            j += 1;
        }
        let gap = j;
        while matches!(bytes.get(j), Some(b' ' | b'-' | b'#')) {
            j += 1;
        }
        if j > gap && bytes.get(j).is_some_and(u8::is_ascii_digit) {
            let end = (j..bytes.len())
                .find(|&e| !bytes[e].is_ascii_digit())
                .unwrap_or(bytes.len());
            return Some(line[start..end].to_string());
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::tracker_ref;

    #[test]
    fn finds_our_tracker_numbers() {
        assert_eq!(
            tracker_ref("## Long missions (issue 10)").as_deref(),
            Some("issue 10")
        );
        assert_eq!(
            tracker_ref("//! Issue 12, defect 1").as_deref(),
            Some("Issue 12")
        );
        assert_eq!(
            tracker_ref("see issues 10 and 12").as_deref(),
            Some("issues 10")
        );
        assert_eq!(
            tracker_ref("fixed in issue #7").as_deref(),
            Some("issue #7")
        );
        assert_eq!(
            tracker_ref("issue-3 regression").as_deref(),
            Some("issue-3")
        );
    }

    #[test]
    fn leaves_other_projects_and_plain_words() {
        assert_eq!(tracker_ref("(eclipse-zenoh/zenoh#2557)"), None);
        assert_eq!(tracker_ref("https://github.com/a/b/issues/12"), None);
        assert_eq!(tracker_ref("the issue is that 3 frames"), None);
        assert_eq!(tracker_ref("an issue; 12 slots later"), None);
        assert_eq!(tracker_ref("reissue 4 keys"), None);
    }
}
