//! The progress of a long command on stderr: an `indicatif` bar on a
//! terminal, plain lines otherwise.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};
use scenarios::run::{Progress, Reporter, progress_line};

/// Progress on stderr: on a terminal, a bar for the run under way (redrawn
/// in place, the last slot of each run kept as a line) with the other lines
/// printed above it; otherwise (a pipe, a CI log) one plain line per slot
/// and per message.
pub struct Terminal {
    bar: Option<ProgressBar>,
}

impl Terminal {
    /// A bar if stderr is a terminal, plain lines otherwise.
    pub fn new() -> Terminal {
        Terminal {
            bar: std::io::stderr().is_terminal().then(slot_bar),
        }
    }

    /// Removes the bar (call before printing results).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl Default for Terminal {
    fn default() -> Self {
        Terminal::new()
    }
}

impl Reporter for Terminal {
    fn line(&mut self, text: &str) {
        match &self.bar {
            Some(bar) => bar.println(text),
            None => eprintln!("{text}"),
        }
    }

    fn slot(&mut self, tag: &str, p: &Progress) {
        let Some(bar) = &self.bar else {
            eprintln!("{}", progress_line(tag, p));
            return;
        };
        if p.k == 0 {
            bar.reset();
            bar.set_length(p.steps);
            bar.set_prefix(tag.to_string());
        }
        bar.set_position(p.k);
        bar.set_message(p.status());
        if p.k == p.steps {
            bar.println(progress_line(tag, p));
        }
    }
}

/// The bar of [`Terminal`]: `[auv  ] k =  12/40  [#####-----] | ccg …`.
fn slot_bar() -> ProgressBar {
    let bar = ProgressBar::new(0);
    if let Ok(style) =
        ProgressStyle::with_template("[{prefix:<5}] k = {pos:>3}/{len:<3} [{bar:20}]{msg}")
    {
        bar.set_style(style.progress_chars("#>-"));
    }
    bar
}
