//! Wall-clock and CPU time of a run.

use coopnav_sim::NodeSlotReport;
use serde::Serialize;

/// Wall-clock time of a run, split by stage.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Timing {
    /// Whole run `[s]`.
    pub total: f64,
    /// Node updates (prediction, messages, measurements, reductions) `[s]`.
    pub observers: f64,
    /// Areas, containment checks and polygons `[s]`.
    pub queries: f64,
    /// Vehicle models `[s]`.
    pub vehicles: f64,
    /// Worker threads used.
    pub threads: usize,
    /// CPU time of the process over the run, all threads `[s]` (`None`
    /// where the platform does not report it). On a busy machine it is the
    /// better measure of the work done.
    pub cpu: Option<f64>,
}

/// CPU time (user + system, all threads) of this process so far `[s]`
/// (`clock_gettime(CLOCK_PROCESS_CPUTIME_ID)` on Unix, through `cpu-time`);
/// `None` where unavailable.
pub fn process_cpu_seconds() -> Option<f64> {
    cpu_time::ProcessTime::try_now()
        .ok()
        .map(|t| t.as_duration().as_secs_f64())
}

/// The driving observer's node times per slot: for every node, the wall
/// time of its `Node::respond` (what the slot waits for: the broadcast and
/// the inputs) and of its `Node::settle` (the reduction run after it), from
/// the nodes' reports ([`NodeSlotReport`]). With more than one worker thread the
/// nodes of a slot share the cores, so the times are comparable only between
/// runs with the same [`Timing::threads`].
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct NodeTimes {
    /// `slots[k − 1]`: `(node, respond [s], settle [s], reduced)` of every
    /// live node of slot `k`.
    pub slots: Vec<Vec<NodeTime>>,
}

/// One node's time in one slot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NodeTime {
    /// The node.
    pub node: usize,
    /// Whether it broadcast in this slot.
    pub broadcaster: bool,
    /// `Node::respond` `[s]`.
    pub respond: f64,
    /// `Node::settle` `[s]`.
    pub settle: f64,
    /// Whether the settle reduced the fleet set.
    pub reduced: bool,
}

impl NodeTimes {
    /// Records the driving observer's node times of slot `k` (broadcaster
    /// `broadcaster`) from the reports of every node of the slot (reports of
    /// the shadow observers are skipped).
    pub fn record_slot(&mut self, broadcaster: usize, reports: &[NodeSlotReport]) {
        self.slots.push(
            reports
                .iter()
                .filter(|r| r.observer == 0)
                .map(|r| NodeTime {
                    node: r.vehicle,
                    broadcaster: r.vehicle == broadcaster,
                    respond: r.respond_seconds,
                    settle: r.settle_seconds,
                    reduced: r.reduced(),
                })
                .collect(),
        );
    }
}

/// Median and maximum of a window's times (`None` when empty).
fn median_max(mut v: Vec<f64>) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    let median = if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    };
    Some((median, v[v.len() - 1]))
}

/// One window of [`NodeTimes::windows`] `[s]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeTimeWindow {
    /// First and last slot.
    pub slots: (u64, u64),
    /// The broadcaster's `respond`: median and maximum.
    pub broadcaster: Option<(f64, f64)>,
    /// The receivers' `respond`: median and maximum.
    pub receivers: Option<(f64, f64)>,
    /// Reductions in the window.
    pub reductions: usize,
    /// The reductions' `settle`: median and maximum.
    pub settle: Option<(f64, f64)>,
    /// The slowest node slot, `respond + settle`.
    pub slowest: f64,
}

impl NodeTimes {
    /// Per-window medians and maxima, windows of `width` slots.
    pub fn windows(&self, width: usize) -> Vec<NodeTimeWindow> {
        let width = width.max(1);
        self.slots
            .chunks(width)
            .enumerate()
            .map(|(w, chunk)| {
                let all = || chunk.iter().flatten();
                let pick = |f: &dyn Fn(&NodeTime) -> Option<f64>| -> Vec<f64> {
                    all().filter_map(f).collect()
                };
                let first = (w * width) as u64 + 1;
                NodeTimeWindow {
                    slots: (first, first + chunk.len() as u64 - 1),
                    broadcaster: median_max(pick(&|t| t.broadcaster.then_some(t.respond))),
                    receivers: median_max(pick(&|t| (!t.broadcaster).then_some(t.respond))),
                    reductions: all().filter(|t| t.reduced).count(),
                    settle: median_max(pick(&|t| t.reduced.then_some(t.settle))),
                    slowest: all().map(|t| t.respond + t.settle).fold(0.0, f64::max),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn t(node: usize, broadcaster: bool, respond: f64, settle: f64, reduced: bool) -> NodeTime {
        NodeTime {
            node,
            broadcaster,
            respond,
            settle,
            reduced,
        }
    }

    #[test]
    fn windows_split_respond_and_settle() {
        let times = NodeTimes {
            slots: vec![
                vec![
                    t(0, true, 0.010, 0.0, false),
                    t(1, false, 0.002, 0.050, true),
                ],
                vec![
                    t(0, false, 0.003, 0.0, false),
                    t(1, true, 0.012, 0.0, false),
                ],
                vec![
                    t(0, true, 0.020, 0.070, true),
                    t(1, false, 0.001, 0.0, false),
                ],
            ],
        };
        let w = times.windows(2);
        assert_eq!(w.len(), 2);
        assert_eq!(w[0].slots, (1, 2));
        assert_eq!(w[0].broadcaster, Some((0.011, 0.012)));
        assert_eq!(w[0].receivers, Some((0.002_5, 0.003)));
        assert_eq!((w[0].reductions, w[0].settle), (1, Some((0.050, 0.050))));
        assert!((w[0].slowest - 0.052).abs() < 1e-15);
        assert_eq!(w[1].slots, (3, 3));
        assert_eq!(w[1].settle, Some((0.070, 0.070)));
        assert!((w[1].slowest - 0.090).abs() < 1e-15);
        assert!(NodeTimes::default().windows(40).is_empty());
    }
}
