//! Scott-style reduction: constraint elimination [Scott16, §4.2, eqs. (27)–(29)]
//! followed by generator reduction of the lifted zonotope [Scott16, §4.3]
//! with the sorts of \[Girard05\] or \[Combastel03\].

use ccg_core::faer::Mat;
use ccg_core::{Block, Ccg};

use super::simplify::{eliminate_if_clean, exact_rounds_limited};
use super::work::{Kind, Work};
use super::{EliminationOrder, GeneratorSort};
use crate::error::{ReduceError, Result};

/// Counters of one Scott-style reduction.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct ScottStats {
    pub exact_eliminations: usize,
    pub heuristic_eliminations: usize,
    pub boxed_blocks: usize,
    pub absorbed_generators: usize,
}

/// Eliminates constraints (exactly when provable, else by Scott's heuristic)
/// until at most `max_rows` constraints or at most `max_cols` generators are
/// left, or nothing more can be eliminated.
///
/// Heuristic order: see [`EliminationOrder`]. Columns whose row-implied
/// range is unbounded are never eliminated (the set could become unbounded).
pub(crate) fn eliminate_constraints(
    w: &mut Work,
    max_rows: usize,
    max_cols: usize,
    order: EliminationOrder,
    stats: &mut ScottStats,
) -> Result<()> {
    loop {
        // One light exact round per pass (the caller ran full rounds first).
        stats.exact_eliminations += exact_rounds_limited(w, 1, 4)?.eliminated;
        let m = w.n_alive_constraints();
        let ng = w.n_alive_cols();
        if m <= max_rows || ng <= max_cols {
            return Ok(());
        }
        let need = (m - max_rows).min(ng - max_cols);
        let (rlo, rhi) = w.row_implied(&w.lo, &w.hi);
        let col_rows = w.column_rows();
        let counts: Vec<usize> = col_rows.iter().map(Vec::len).collect();
        let mut cands: Vec<(f64, usize)> = Vec::new();
        for j in 0..w.ncols() {
            if !w.col_alive[j] || counts[j] == 0 {
                continue;
            }
            let r = match w.kind[j] {
                Kind::Box => (rhi[j] - w.hi[j]).max(w.lo[j] - rlo[j]).max(0.0),
                Kind::NonNeg => (-rlo[j]).max(0.0),
                _ => continue,
            };
            if !r.is_finite() {
                continue;
            }
            let cost = match order {
                EliminationOrder::OldestFirst => j as f64,
                EliminationOrder::ScottProxy => {
                    let g2: f64 = (0..w.n).map(|i| w.m[i][j] * w.m[i][j]).sum();
                    r * r * (g2 + 1.0)
                }
            };
            cands.push((cost, j));
        }
        if cands.is_empty() {
            // Box an ℓ2/ℓ1 block that still appears in a constraint.
            let group = (0..w.ncols()).find_map(|j| match w.kind[j] {
                Kind::L2(g) | Kind::L1(g) if w.col_alive[j] && counts[j] > 0 => Some(g),
                _ => None,
            });
            match group {
                Some(g) => {
                    w.box_group(g);
                    stats.boxed_blocks += 1;
                    continue;
                }
                None => return Ok(()),
            }
        }
        cands.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut dirty = vec![false; w.m.len()];
        let mut done = 0;
        for &(_, j) in &cands {
            if done >= need {
                break;
            }
            if eliminate_if_clean(w, j, &col_rows[j], &mut dirty) {
                done += 1;
            }
        }
        stats.heuristic_eliminations += done;
        if done == 0 {
            return Ok(());
        }
    }
}

/// A unit of the lifted zonotope: one box column, or a whole ℓ2/ℓ1 block.
struct Unit {
    cols: Vec<usize>,
    kind: Kind,
}

/// Row-wise interval radius of a unit's lifted image in lifted row `k`:
/// `σ_C(M_{k,unit})` — `|m|` for a box column, `‖·‖₂` for an ℓ2 block,
/// `‖·‖_∞` for an ℓ1 block (the dual norms).
fn row_radius(w: &Work, u: &Unit, k: usize) -> f64 {
    let row = &w.m[k];
    match u.kind {
        Kind::L2(_) => u.cols.iter().map(|&j| row[j] * row[j]).sum::<f64>().sqrt(),
        Kind::L1(_) => u.cols.iter().fold(0.0_f64, |m, &j| m.max(row[j].abs())),
        _ => u.cols.iter().map(|&j| row[j].abs()).sum(),
    }
}

/// Generator reduction of the lifted zonotope `⟨[c; −b], [G; A]⟩`
/// [Scott16, §4.3]: keep the units with the largest sort key, replace the
/// others by the box `diag(Σ_{u absorbed} σ(M_{k,u}))` in lifted space (one box
/// generator per lifted row with a non-zero radius). ℓ2/ℓ1 blocks are units of
/// their own and keep their norm when kept; when absorbed, each contributes its
/// dual-norm row radius — the interval hull of its lifted image, which is
/// tighter than boxing the block first. Cone and unbounded non-negative
/// columns are always kept.
///
/// # Soundness
/// The lifted set is the Minkowski sum of the units' lifted images; replacing
/// some summands by boxes containing them gives a lifted superset `Z⁺' ⊇ Z⁺`,
/// and `Z = {x : (x, 0) ∈ Z⁺}` ⊆ `{x : (x, 0) ∈ Z⁺'}`. Radii are rounded up.
///
/// # Errors
/// `InvalidArgument` if the kept-always columns plus one generator per
/// lifted row exceed `budget`.
pub(crate) fn lifted_reduce(
    w: &Work,
    budget: usize,
    sort: GeneratorSort,
    normalize: bool,
    stats: &mut ScottStats,
) -> Result<Ccg> {
    let n = w.n;
    let rows: Vec<usize> = (0..w.m.len()).filter(|&k| w.row_alive[k]).collect();
    let mut units: Vec<Unit> = Vec::new();
    let mut fixed: Vec<usize> = Vec::new();
    let mut seen_group = vec![false; w.ncols()];
    for j in 0..w.ncols() {
        if !w.col_alive[j] {
            continue;
        }
        match w.kind[j] {
            Kind::Box => units.push(Unit {
                cols: vec![j],
                kind: Kind::Box,
            }),
            Kind::NonNeg | Kind::Soc { .. } => fixed.push(j),
            Kind::L2(g) | Kind::L1(g) => {
                if !seen_group[g] {
                    seen_group[g] = true;
                    let cols: Vec<usize> = (j..w.ncols())
                        .filter(|&l| w.col_alive[l] && w.kind[l] == w.kind[j])
                        .collect();
                    units.push(Unit {
                        cols,
                        kind: w.kind[j],
                    });
                }
            }
        }
    }
    if fixed.len() + rows.len() > budget {
        return Err(ReduceError::InvalidArgument {
            op: "reduce_outer (lifted generator reduction)",
            reason: format!(
                "{} cone/unbounded columns plus {} lifted rows exceed the budget of {budget} generators",
                fixed.len(),
                rows.len()
            ),
        });
    }
    // σ per unit and row, row weights.
    let radii: Vec<Vec<f64>> = units
        .iter()
        .map(|u| rows.iter().map(|&k| row_radius(w, u, k)).collect())
        .collect();
    let mut weight = vec![1.0; rows.len()];
    if normalize {
        for (r, wt) in weight.iter_mut().enumerate() {
            let s: f64 = radii.iter().map(|v| v[r]).sum();
            if s > 0.0 {
                *wt = 1.0 / s;
            }
        }
    }
    let keys: Vec<f64> = radii
        .iter()
        .map(|v| {
            let scaled = v.iter().zip(&weight).map(|(a, b)| a * b);
            match sort {
                GeneratorSort::Girard => {
                    let (s, mx) = scaled.fold((0.0_f64, 0.0_f64), |(s, m), x| (s + x, m.max(x)));
                    s - mx
                }
                GeneratorSort::Combastel => scaled.map(|x| x * x).sum::<f64>().sqrt(),
            }
        })
        .collect();
    let mut order: Vec<usize> = (0..units.len()).collect();
    order.sort_by(|&a, &b| keys[b].total_cmp(&keys[a]));
    let mut room = budget - fixed.len() - rows.len();
    let mut keep = vec![false; units.len()];
    for &u in &order {
        let size = units[u].cols.len();
        if size <= room {
            keep[u] = true;
            room -= size;
        }
    }
    if (0..n).any(|k| !w.res[k].is_finite()) {
        return Err(ReduceError::Unbounded {
            op: "reduce_outer (rounding residual of an unbounded coordinate)",
            what: "the set".into(),
        });
    }
    // The box of the absorbed units, row by row.
    let mut residual = vec![0.0_f64; rows.len()];
    for (u, v) in radii.iter().enumerate() {
        if !keep[u] {
            stats.absorbed_generators += units[u].cols.len();
            for (r, x) in residual.iter_mut().zip(v) {
                *r += x;
            }
        }
    }
    // The rounding residuals of the working rows (see `work`): `|e_k| ≤
    // res_k` is one more summand of the box where the row has a box
    // generator anyway; the other rows keep them as residuals of the
    // result, which `Work::to_ccg` absorbs without new generators when it
    // can (see `absorb`).
    let mut leftover = vec![0.0_f64; rows.len()];
    for (t, &k) in rows.iter().enumerate() {
        if residual[t] > 0.0 {
            residual[t] += w.res[k];
        } else {
            leftover[t] = w.res[k];
        }
    }
    for r in residual.iter_mut() {
        if *r > 0.0 {
            *r = *r * (1.0 + 1e-12) + f64::MIN_POSITIVE;
        }
    }
    // Kept columns in their original order (blocks stay contiguous).
    let mut kept_cols: Vec<usize> = fixed.clone();
    for (u, unit) in units.iter().enumerate() {
        if keep[u] {
            kept_cols.extend(&unit.cols);
        }
    }
    kept_cols.sort_unstable();
    let res_rows: Vec<usize> = (0..rows.len()).filter(|&r| residual[r] > 0.0).collect();
    let ng = kept_cols.len() + res_rows.len();
    let cons: Vec<usize> = rows.iter().copied().filter(|&k| k >= n).collect();
    let value = |k: usize, j: usize| -> f64 {
        if j < kept_cols.len() {
            w.m[k][kept_cols[j]]
        } else {
            let r = res_rows[j - kept_cols.len()];
            if rows[r] == k { residual[r] } else { 0.0 }
        }
    };
    let g = Mat::from_fn(n, ng, value);
    let a = Mat::from_fn(cons.len(), ng, |i, j| value(cons[i], j));
    let c = w.z[..n].to_vec();
    let b: Vec<f64> = cons.iter().map(|&k| -w.z[k]).collect();
    let mut blocks = Vec::new();
    let mut idx = 0;
    while idx < kept_cols.len() {
        let kd = w.kind[kept_cols[idx]];
        let mut end = idx + 1;
        while end < kept_cols.len() {
            let other = w.kind[kept_cols[end]];
            let same = match (kd.group(), other.group()) {
                (Some(a), Some(b)) => a == b,
                (None, None) => kd == other,
                _ => false,
            };
            if !same {
                break;
            }
            end += 1;
        }
        let size = end - idx;
        blocks.push(match kd {
            Kind::Box => Block::Linf(size),
            Kind::NonNeg => Block::NonNegative(size),
            Kind::L2(_) => Block::L2(size),
            Kind::L1(_) => Block::L1(size),
            Kind::Soc { .. } => Block::SecondOrderCone(size),
        });
        idx = end;
    }
    blocks.push(Block::Linf(res_rows.len()));
    let out = Ccg::new(g.as_ref(), &c, a.as_ref(), &b, &blocks)?;
    if leftover.iter().all(|&r| r == 0.0) {
        return Ok(out);
    }
    // Rows of `out`: the `n` rows of `G`, then `cons` in order.
    let mut wo = Work::from_ccg(&out);
    let mut next = n;
    for (t, &k) in rows.iter().enumerate() {
        let row = if k < n {
            k
        } else {
            next += 1;
            next - 1
        };
        wo.res[row] = leftover[t];
    }
    wo.to_ccg()
}
