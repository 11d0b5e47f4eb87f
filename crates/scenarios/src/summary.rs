//! The `summary.md` report: per experiment, the areas of each agent's own
//! set per observer, the CCG/CZ ratio, the cooperative gain, containment,
//! synchronization, the link (frames delivered, lost and rejected,
//! resynchronizations, replays), faults, tracking error, message size and
//! wall time.
//!
//! Means are taken over the slots `k = N+1 … K`, i.e. after the first full
//! TDMA round (before it, the followers' sets still carry the prior: the
//! "before 2.5 s" of [RS, Sec. 3.1]); all areas are certified **outer**
//! bounds.
//!
//! Every containment line starts with `Containment:` and reads `100%` only
//! when no check failed (the `cargo xtask reproduce-figures` gate).

use std::fmt::Write as _;

use coopnav::Variant;

use crate::run::{RunResult, VariantRun};

/// Mean and final outer own-set area of one agent under one variant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentAreas {
    /// Mean over `k = N+1 … K` (or all slots of a shorter run) `[m²]`.
    pub mean: f64,
    /// At the last slot `[m²]`.
    pub last: f64,
}

/// Mean and final outer area of vehicle `i` in `run` (`None` without areas).
pub fn agent_areas(run: &VariantRun, i: usize, n_vehicles: usize) -> Option<AgentAreas> {
    let samples: Vec<(usize, f64)> = run
        .areas
        .iter()
        .enumerate()
        .filter_map(|(k, a)| Some((k, a.as_ref()?.get(i)?.outer)))
        .collect();
    let last = samples.last()?.1;
    let after: Vec<f64> = samples
        .iter()
        .filter(|(k, _)| *k > n_vehicles)
        .map(|(_, a)| *a)
        .collect();
    let pool: Vec<f64> = if after.is_empty() {
        samples.iter().map(|(_, a)| *a).collect()
    } else {
        after
    };
    let mean = pool.iter().sum::<f64>() / pool.len() as f64;
    Some(AgentAreas { mean, last })
}

/// The containment percentage as printed: `100%` only if every check passed,
/// otherwise rounded *down* to 0.1 % (so 99.96 % never prints as 100 %).
pub fn containment_percent(run: &VariantRun) -> String {
    if run.failures.is_empty() {
        "100%".into()
    } else {
        let p = (run.containment_rate() * 1000.0).floor() / 10.0;
        format!("{:.1}%", p.min(99.9))
    }
}

/// A variant's display name.
pub fn variant_title(v: Variant) -> &'static str {
    match v {
        Variant::Ccg => "CCG",
        Variant::ConstrainedZonotope => "CZ",
        Variant::NonCooperative => "non-coop.",
    }
}

pub(crate) fn fmt_area(a: f64) -> String {
    if a >= 100.0 {
        format!("{a:.1}")
    } else if a >= 1.0 {
        format!("{a:.3}")
    } else {
        format!("{a:.4}")
    }
}

fn ratio(num: Option<AgentAreas>, den: Option<AgentAreas>) -> String {
    match (num, den) {
        (Some(a), Some(b)) if b.mean > 0.0 => format!("{:.2}", a.mean / b.mean),
        _ => "–".into(),
    }
}

/// Extra facts about how a run was made, printed under its heading.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunContext {
    /// The configuration file (or built-in name).
    pub config: String,
    /// Whether this was a `--quick` run.
    pub quick: bool,
}

/// `a/b (x.y%)`, or `a/b` when `b = 0`.
pub(crate) fn fraction(a: usize, b: usize) -> String {
    if b == 0 {
        format!("{a}/{b}")
    } else {
        format!("{a}/{b} ({:.1}%)", 100.0 * a as f64 / b as f64)
    }
}

/// The synchronization and link lines of a run's section.
///
/// On a perfect link, synchronization is a yes/no per observer (the paper's
/// claim). On a lossy link it is the fraction of slots after which the nodes
/// were bit-identical: a lossy run never claims "synchronized" for a run
/// that was not synchronized at every slot.
pub fn sync_lines(run: &RunResult) -> String {
    let mut s = String::new();
    let steps = run.steps as usize;
    if run.link.is_perfect() {
        let sync: Vec<String> = run
            .variants
            .iter()
            .map(|v| {
                format!(
                    "{} {}",
                    variant_title(v.variant),
                    match v.first_desync {
                        None => "yes".to_string(),
                        Some(k) => format!("NO (first at k = {k})"),
                    }
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "Synchronization (x̂ and inputs bit-identical on all nodes at every slot): {}.\n",
            sync.join(", ")
        );
    } else {
        let sync: Vec<String> = run
            .variants
            .iter()
            .map(|v| {
                format!(
                    "{} {}",
                    variant_title(v.variant),
                    fraction(v.link.synchronized_slots, steps)
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "Synchronization (slots after which x̂ and inputs were bit-identical on all nodes; \
             the link loses frames): {}.\n",
            sync.join(", ")
        );
    }
    let mode = if run.loss_tolerant {
        if run.rate_limit.is_finite() {
            format!(
                "loss-tolerant mode (input intervals from the rate limit {} m/s per slot)",
                run.rate_limit
            )
        } else {
            "loss-tolerant mode".to_string()
        }
    } else {
        "paper mode (lossless links assumed, checked by the frame digest)".to_string()
    };
    let c = &run.counters;
    let _ = writeln!(
        s,
        "Link: {}, {mode}. Frames to the driving fleet's receivers (harness counters): \
         {} delivered, {} lost, {} rejected; {} slots synchronized; \
         {} desynchronizations left unreported.\n",
        run.link.describe(),
        c.delivered,
        c.lost,
        c.rejected,
        fraction(c.synchronized_slots, steps),
        c.unreported_desync
    );
    let events: Vec<String> = run
        .variants
        .iter()
        .filter(|v| v.variant.cooperative())
        .map(|v| {
            let l = &v.link;
            format!(
                "{} {} missing, {} rejected, {} desynchronized / {} resynchronized events, \
                 {} replays ({} slots re-run), {} unreported desynchronizations",
                variant_title(v.variant),
                l.missing,
                l.rejected,
                l.desync_events,
                l.resync_events,
                l.replays,
                l.replayed_slots,
                l.unreported_desync
            )
        })
        .collect();
    if !events.is_empty() {
        let _ = writeln!(
            s,
            "Link events (receiver-slots, all nodes): {}.\n",
            events.join("; ")
        );
    }
    s
}

/// The markdown section of one run: its header, the area table, the
/// containment, synchronization, fault, tracking, message and size lines,
/// the wall time and the node times.
pub fn run_section(run: &RunResult, ctx: &RunContext) -> String {
    let mut s = String::new();
    write_header(&mut s, run, ctx);
    write_area_table(&mut s, run);
    write_containment(&mut s, run);
    s.push_str(&sync_lines(run));
    write_faults(&mut s, run);
    write_tracking(&mut s, run);
    write_messages(&mut s, run);
    write_sizes_and_time(&mut s, run);
    s.push_str(&node_time_table(run));
    s
}

/// The title of a run's section and the paragraph saying what was run.
fn write_header(s: &mut String, run: &RunResult, ctx: &RunContext) {
    let n = run.n_vehicles;
    let _ = writeln!(s, "## {}\n", run.name);
    let drivers: Vec<String> = run
        .variants
        .iter()
        .map(|v| {
            format!(
                "{}{}",
                v.variant.label(),
                if v.drives {
                    " (drives the vehicles)"
                } else {
                    " (shadow)"
                }
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "Config `{}`{}, seed {}, {} slots ({} s), observers: {}. \
         Areas are certified outer bounds of each agent's own-position set on its own node, \
         in m²; means over k = {}…{} (after the first TDMA round).\n",
        ctx.config,
        if ctx.quick { " (--quick)" } else { "" },
        run.seed,
        run.steps,
        run.steps as f64 * run.dt,
        drivers.join(", "),
        (n + 1).min(run.steps as usize),
        run.steps
    );
}

/// Per agent and observer the mean and final own-set areas, the area
/// ratios between observers, and their averages over the agents.
fn write_area_table(s: &mut String, run: &RunResult) {
    let n = run.n_vehicles;
    let ccg = run.variant(Variant::Ccg);
    let cz = run.variant(Variant::ConstrainedZonotope);
    let nc = run.variant(Variant::NonCooperative);
    let mut header = String::from("| agent |");
    let mut rule = String::from("|---|");
    for v in &run.variants {
        let t = variant_title(v.variant);
        let _ = write!(header, " {t} mean | {t} final |");
        rule.push_str("---:|---:|");
    }
    if ccg.is_some() && cz.is_some() {
        header.push_str(" CCG/CZ |");
        rule.push_str("---:|");
    }
    if nc.is_some() && ccg.is_some() {
        header.push_str(" gain non-coop./CCG |");
        rule.push_str("---:|");
    }
    if nc.is_some() && cz.is_some() {
        header.push_str(" gain non-coop./CZ |");
        rule.push_str("---:|");
    }
    let _ = writeln!(s, "{header}\n{rule}");
    let mut sums: Vec<(f64, usize)> = vec![(0.0, 0); 3];
    for i in 0..n {
        let mut row = format!("| {} |", i + 1);
        for v in &run.variants {
            match agent_areas(v, i, n) {
                Some(a) => {
                    let _ = write!(row, " {} | {} |", fmt_area(a.mean), fmt_area(a.last));
                }
                None => row.push_str(" – | – |"),
            }
        }
        let get = |v: Option<&VariantRun>| v.and_then(|v| agent_areas(v, i, n));
        let mut push_ratio = |slot: usize, text: String| {
            if let Ok(x) = text.parse::<f64>() {
                sums[slot].0 += x;
                sums[slot].1 += 1;
            }
            let _ = write!(row, " {text} |");
        };
        if ccg.is_some() && cz.is_some() {
            push_ratio(0, ratio(get(ccg), get(cz)));
        }
        if nc.is_some() && ccg.is_some() {
            push_ratio(1, ratio(get(nc), get(ccg)));
        }
        if nc.is_some() && cz.is_some() {
            push_ratio(2, ratio(get(nc), get(cz)));
        }
        let _ = writeln!(s, "{row}");
    }
    s.push('\n');
    let avg = |slot: usize| {
        let (t, c) = sums[slot];
        if c > 0 { Some(t / c as f64) } else { None }
    };
    if let Some(r) = avg(0) {
        let _ = writeln!(
            s,
            "CCG/CZ mean-area ratio, averaged over the agents: {r:.2} (below 1: the CCG sets are smaller).\n"
        );
    }
    let gains: Vec<String> = [(avg(1), "CCG"), (avg(2), "CZ")]
        .iter()
        .filter_map(|(g, name)| g.map(|g| format!("{g:.2} with {name}")))
        .collect();
    if !gains.is_empty() {
        let _ = writeln!(
            s,
            "Cooperative gain (non-cooperative / cooperative mean area), averaged over the agents: \
             {}.\n",
            gains.join(", ")
        );
    }
}

/// One containment line per observer, with its first failure if any.
fn write_containment(s: &mut String, run: &RunResult) {
    for v in &run.variants {
        let _ = writeln!(
            s,
            "Containment: {} ({}/{} checks: true fleet state in every node's set and own position in \
             its own set, every slot; {} on the boundary) — {}, {}\n",
            containment_percent(v),
            v.checks - v.failures.len(),
            v.checks,
            v.undecided,
            run.name,
            variant_title(v.variant)
        );
        if let Some(f) = v.failures.first() {
            let _ = writeln!(
                s,
                "  first failure: k = {}, node {}, {}\n",
                f.k,
                f.node,
                if f.own_position {
                    "own position"
                } else {
                    "fleet state"
                }
            );
        }
    }
}

/// The faults per observer and source.
fn write_faults(s: &mut String, run: &RunResult) {
    let faults: Vec<String> = run
        .variants
        .iter()
        .map(|v| {
            let count = |src: &str| v.faults.iter().filter(|f| f.source == src).count();
            format!(
                "{} {} (message {}, range–bearing {}, position {})",
                variant_title(v.variant),
                v.faults.len(),
                count("message"),
                count("range_bearing"),
                count("position")
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "Faults (updates skipped because an intersection came out empty): {}.\n",
        faults.join("; ")
    );
}

/// The vehicles' worst tracking error against the observer's model.
fn write_tracking(s: &mut String, run: &RunResult) {
    let (worst, which) = run
        .tracking
        .iter()
        .enumerate()
        .fold((0.0, None), |(m, w), (i, t)| {
            if t.max > m {
                (t.max, Some((i, t.argmax)))
            } else {
                (m, w)
            }
        });
    let per_vehicle: Vec<String> = run
        .tracking
        .iter()
        .enumerate()
        .map(|(i, t)| format!("{}: {:.4}", i + 1, t.max))
        .collect();
    let _ = writeln!(
        s,
        "Tracking error of the real vehicles against the observer's model, max_k ‖p_(k+1) − p_k − Δt u_k‖∞: \
         {:.4} m{} vs w_max = {} m: {} (per vehicle: {}).\n",
        worst,
        which
            .map(|(i, k)| format!(
                " (vehicle {}, k = {})",
                i + 1,
                k.map(|k| k.to_string()).unwrap_or_default()
            ))
            .unwrap_or_default(),
        run.w_max,
        if worst <= run.w_max {
            "within the bound"
        } else {
            "BOUND EXCEEDED"
        },
        per_vehicle.join(", ")
    );
}

/// The broadcast size and rate (of the first observer that broadcasts).
fn write_messages(s: &mut String, run: &RunResult) {
    if let Some(v) = run.variants.iter().find(|v| v.message_bytes.is_some()) {
        let bytes = v.message_bytes.unwrap_or(0);
        let mean = v.link.mean_frame_bytes().unwrap_or(bytes as f64);
        if (mean - bytes as f64).abs() < 1e-9 {
            let _ = writeln!(
                s,
                "Messages: {} bytes = {} bits per broadcast ({:.0} bit/s at one broadcast per {} s slot).\n",
                bytes,
                8 * bytes,
                8.0 * bytes as f64 / run.dt,
                run.dt
            );
        } else {
            let _ = writeln!(
                s,
                "Messages ({}): up to {} bytes = {} bits per broadcast, mean {:.1} bytes \
                 ({:.0} bit/s at one broadcast per {} s slot; {:.0} bit/s at the largest).\n",
                variant_title(v.variant),
                bytes,
                8 * bytes,
                mean,
                8.0 * mean / run.dt,
                run.dt,
                8.0 * bytes as f64 / run.dt
            );
        }
    }
}

/// The fleet-set sizes and the run's wall time.
fn write_sizes_and_time(s: &mut String, run: &RunResult) {
    let sizes: Vec<String> = run
        .variants
        .iter()
        .map(|v| {
            format!(
                "{} n_g ≤ {}, n_c ≤ {}, {} reductions",
                variant_title(v.variant),
                v.max_generators,
                v.max_constraints,
                v.reductions
            )
        })
        .collect();
    let _ = writeln!(s, "Fleet-set size (any node): {}.\n", sizes.join("; "));
    let t = &run.timing;
    let _ = writeln!(
        s,
        "Wall time: {:.1} s (observers {:.1} s, areas and checks {:.1} s, vehicles {:.2} s; {} threads{}).\n",
        t.total,
        t.observers,
        t.queries,
        t.vehicles,
        t.threads,
        t.cpu
            .map(|c| format!("; CPU time {c:.1} s"))
            .unwrap_or_default()
    );
}

/// Slots per window of [`node_time_table`].
pub const NODE_TIME_WINDOW: usize = 40;

/// The driving fleet's node times per window of [`NODE_TIME_WINDOW`] slots
/// (answer first, reduce after): what each slot waited for (`Node::respond`) and the
/// reductions run after it (`Node::settle`), in ms. Empty when the run
/// recorded no times.
pub fn node_time_table(run: &RunResult) -> String {
    let windows = run.node_times.windows(NODE_TIME_WINDOW);
    if windows.is_empty() {
        return String::new();
    }
    let ms = |x: f64| {
        if x < 0.01 {
            format!("{:.2}", 1e3 * x)
        } else {
            format!("{:.1}", 1e3 * x)
        }
    };
    let pair = |p: Option<(f64, f64)>| {
        p.map_or("–".to_string(), |(a, b)| format!("{} / {}", ms(a), ms(b)))
    };
    let mut s = format!(
        "Node time per slot [ms], {} observer ({} worker thread{}{}): `respond` is what the slot waits for \
         (the broadcast and the inputs), `settle` the reduction run after it.\n\n\
         | slots | broadcaster's respond, median / max | receivers' respond, median / max | reductions | settle, median / max | slowest node slot |\n\
         |---|---|---|---|---|---|\n",
        run.variants
            .first()
            .map_or("the driving", |v| variant_title(v.variant)),
        run.timing.threads,
        if run.timing.threads == 1 { "" } else { "s" },
        if run.timing.threads > 1 {
            ", nodes of a slot sharing the cores"
        } else {
            ""
        }
    );
    for w in &windows {
        let _ = writeln!(
            s,
            "| {}–{} | {} | {} | {} | {} | {} |",
            w.slots.0,
            w.slots.1,
            pair(w.broadcaster),
            pair(w.receivers),
            w.reductions,
            pair(w.settle),
            ms(w.slowest)
        );
    }
    s.push('\n');
    s
}
