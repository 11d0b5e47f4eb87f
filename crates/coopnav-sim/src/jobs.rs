//! The node steps of a slot on worker threads: every job is stepped by
//! exactly one thread, and the results come back in job order, so they do
//! not depend on the number of threads.

use std::sync::Mutex;

use super::SimError;
use coopnav::NodeError;
use coopnav::{Node, SlotInput, SlotOutput};

/// Runs `work` on every item, on up to `threads` scoped threads (each item
/// is taken by exactly one thread; results do not depend on the count).
pub fn par_for_each<T: Send>(items: &mut [T], threads: usize, work: impl Fn(&mut T) + Sync) {
    if threads <= 1 || items.len() <= 1 {
        items.iter_mut().for_each(work);
        return;
    }
    let workers = threads.min(items.len());
    let queue = Mutex::new(items.iter_mut());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let next = match queue.lock() {
                        Ok(mut q) => q.next(),
                        Err(_) => None,
                    };
                    match next {
                        Some(item) => work(item),
                        None => break,
                    }
                }
            });
        }
    });
}

/// One node to step: which, with what, and (once stepped) its output and
/// wall time.
pub(super) struct StepJob<'a> {
    pub(super) fleet: usize,
    pub(super) node: usize,
    pub(super) target: &'a mut Node,
    pub(super) input: Option<SlotInput>,
    pub(super) out: Option<Result<SlotOutput, NodeError>>,
    pub(super) seconds: f64,
    pub(super) settle_seconds: f64,
}

/// One stepped job: `(fleet, node, output, seconds of Node::respond, seconds
/// of Node::settle)`.
pub(super) type Stepped = (usize, usize, SlotOutput, f64, f64);

/// Steps every job's node on up to `threads` threads ([`Node::respond`],
/// then [`Node::settle`], timed apart, their events in one output) and
/// returns what [`Stepped`] lists, in job order.
pub(super) fn run_jobs<E: std::error::Error + 'static>(
    mut jobs: Vec<StepJob<'_>>,
    threads: usize,
    k: u64,
) -> Result<Vec<Stepped>, SimError<E>> {
    par_for_each(&mut jobs, threads, |job| {
        if let Some(input) = job.input.take() {
            let t0 = std::time::Instant::now();
            let out = job.target.respond(input);
            job.seconds = t0.elapsed().as_secs_f64();
            let t1 = std::time::Instant::now();
            job.out = Some(out.map(|mut o| {
                o.events.extend(job.target.settle());
                o
            }));
            job.settle_seconds = t1.elapsed().as_secs_f64();
        }
    });
    jobs.into_iter()
        .map(|job| {
            let out = job
                .out
                .unwrap_or_else(|| Err(NodeError::Input("node was not stepped".into())))
                .map_err(|source| SimError::Node {
                    fleet: job.fleet,
                    node: job.node,
                    k,
                    source,
                })?;
            Ok((job.fleet, job.node, out, job.seconds, job.settle_seconds))
        })
        .collect()
}
