//! Writing to standard output and error without panicking.
//!
//! `println!` panics when the reader of standard output is gone (a closed
//! pipe: `launch` stopped, `… | head`). Every line a process prints goes
//! through [`line`] or [`err_line`] instead, which drop a line that cannot
//! be written: the run's files and exit status still say what happened.

use std::io::Write;

/// Writes `s` and a newline to standard output and flushes it; a write
/// error (a closed pipe) is ignored.
pub fn line(s: &str) {
    let mut o = std::io::stdout().lock();
    // A reader that is gone cannot be told; the run goes on.
    let _ = writeln!(o, "{s}").and_then(|()| o.flush());
}

/// Writes `s` as it is (no newline added) to standard output; a write
/// error is ignored.
pub fn text(s: &str) {
    let mut o = std::io::stdout().lock();
    let _ = o.write_all(s.as_bytes()).and_then(|()| o.flush());
}

/// Writes `s` and a newline to standard error; a write error is ignored.
pub fn err_line(s: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{s}");
}

/// `println!` that never panics ([`line`]).
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::out::line(&format!($($t)*)) };
}

/// `eprintln!` that never panics ([`err_line`]).
#[macro_export]
macro_rules! err {
    ($($t:tt)*) => { $crate::out::err_line(&format!($($t)*)) };
}
