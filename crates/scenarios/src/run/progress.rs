//! What is reported after every slot.

use std::fmt::Write as _;
use std::time::Duration;

use super::record::VariantRun;

/// A snapshot reported after every slot.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// The slot just completed (0 = initial sets).
    pub k: u64,
    /// The run length.
    pub steps: u64,
    /// Time since the run started.
    pub elapsed: Duration,
    /// Per variant: label and mean outer own-set area over the vehicles
    /// (`None` if not computed this slot).
    pub mean_areas: Vec<(&'static str, Option<f64>)>,
    /// Faults so far, all variants.
    pub faults: usize,
    /// Largest fleet-set generator count so far.
    pub generators: usize,
}

impl Progress {
    /// The snapshot after slot `k` of a run of `steps` slots, from the
    /// records so far.
    pub(super) fn of(k: u64, steps: u64, elapsed: Duration, records: &[VariantRun]) -> Progress {
        Progress {
            k,
            steps,
            elapsed,
            mean_areas: records
                .iter()
                .map(|rec| {
                    let mean =
                        rec.areas.last().and_then(|a| a.as_ref()).map(|a| {
                            a.iter().map(|s| s.outer).sum::<f64>() / a.len().max(1) as f64
                        });
                    (rec.variant.label(), mean)
                })
                .collect(),
            faults: records.iter().map(|rec| rec.faults.len()).sum(),
            generators: records
                .iter()
                .map(|rec| rec.max_generators)
                .max()
                .unwrap_or(0),
        }
    }

    /// The per-observer part of [`progress_line`]: mean own-set area per
    /// observer, faults, generators and time.
    pub fn status(&self) -> String {
        let mut line = String::new();
        for (label, mean) in &self.mean_areas {
            match mean {
                Some(a) => {
                    let _ = write!(line, " | {label} {a:>8.3} m²");
                }
                None => {
                    let _ = write!(line, " | {label}        – ");
                }
            }
        }
        let _ = write!(
            line,
            " | faults {} | n_g {:>4} | {:>6.1} s",
            self.faults,
            self.generators,
            self.elapsed.as_secs_f64()
        );
        line
    }
}

/// One progress line: slot, time, mean own-set area per observer, faults.
pub fn progress_line(tag: &str, p: &Progress) -> String {
    format!("[{tag:<5}] k = {:>3}/{:<3}{}", p.k, p.steps, p.status())
}

/// Where a long command reports: lines of text, and the snapshot after each
/// slot of each run. Every `FnMut(&str)` is one: it receives the slots as
/// [`progress_line`]s.
pub trait Reporter {
    /// A line of text.
    fn line(&mut self, text: &str);

    /// Slot `p.k` of the run tagged `tag` (`auv`, `drone`) is done.
    fn slot(&mut self, tag: &str, p: &Progress) {
        self.line(&progress_line(tag, p));
    }
}

impl<F: FnMut(&str)> Reporter for F {
    fn line(&mut self, text: &str) {
        self(text);
    }
}
