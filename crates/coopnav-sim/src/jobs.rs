//! The node steps of a slot on worker threads: every job is stepped by
//! exactly one thread, and the results come back in job order, so they do
//! not depend on the number of threads.

use std::sync::Mutex;
use std::time::Instant;

use coopnav::{Node, NodeError, SlotInput, SlotOutput};

use crate::{NodeSlotReport, SimError};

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
/// wall times.
pub(crate) struct StepJob<'a> {
    pub(crate) observer: usize,
    pub(crate) vehicle: usize,
    pub(crate) target: &'a mut Node,
    pub(crate) input: Option<SlotInput>,
    out: Option<Result<SlotOutput, NodeError>>,
    respond_seconds: f64,
    settle_seconds: f64,
}

impl<'a> StepJob<'a> {
    /// A job stepping `target`, `vehicle`'s node of `observer`, with `input`.
    pub(crate) fn new(
        observer: usize,
        vehicle: usize,
        target: &'a mut Node,
        input: SlotInput,
    ) -> StepJob<'a> {
        StepJob {
            observer,
            vehicle,
            target,
            input: Some(input),
            out: None,
            respond_seconds: 0.0,
            settle_seconds: 0.0,
        }
    }
}

/// Steps every job's node on up to `threads` threads ([`Node::respond`],
/// then [`Node::settle`], timed apart, their events in one output) and
/// returns their reports, in job order.
pub(crate) fn run_jobs(
    mut jobs: Vec<StepJob<'_>>,
    threads: usize,
    k: u64,
) -> Result<Vec<NodeSlotReport>, SimError> {
    par_for_each(&mut jobs, threads, |job| {
        if let Some(input) = job.input.take() {
            let t0 = Instant::now();
            let out = job.target.respond(input);
            job.respond_seconds = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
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
                    observer: job.observer,
                    vehicle: job.vehicle,
                    k,
                    source,
                })?;
            Ok(NodeSlotReport::of(
                job.observer,
                job.vehicle,
                job.target,
                out,
                job.respond_seconds,
                job.settle_seconds,
            ))
        })
        .collect()
}
