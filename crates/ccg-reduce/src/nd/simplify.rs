//! Exact simplifications: they never enlarge the set (up to the rounding
//! discussed in [`crate::nd`], *Soundness*).

use super::work::{IMPLIED_TOL, Kind, Work};
use crate::error::Result;

/// Jacobi sweeps of interval propagation per simplification round.
pub(crate) const SWEEPS: usize = 12;
/// Simplification rounds (propagate → rescale → eliminate) at most.
const ROUNDS: usize = 12;

/// Counters of what the simplifications did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct ExactStats {
    pub rescaled: usize,
    pub eliminated: usize,
}

/// Runs exact simplification rounds on `w` until nothing changes:
/// drop trivial rows/columns, interval propagation, exact rescaling, and
/// exact constraint elimination of columns whose bound is implied.
///
/// # Errors
/// `EmptySet` when propagation proves the set empty.
pub(crate) fn exact_rounds(w: &mut Work) -> Result<ExactStats> {
    exact_rounds_limited(w, ROUNDS, SWEEPS)
}

/// [`exact_rounds`] with at most `rounds` rounds of `sweeps` sweeps each.
pub(crate) fn exact_rounds_limited(
    w: &mut Work,
    rounds: usize,
    sweeps: usize,
) -> Result<ExactStats> {
    let mut stats = ExactStats::default();
    for _ in 0..rounds {
        w.drop_trivial()?;
        if w.n_alive_constraints() == 0 {
            break;
        }
        let (ilo, ihi) = w.propagate(sweeps)?;
        let rescaled = w.rescale(&ilo, &ihi);
        let eliminated = exact_eliminations(w);
        stats.rescaled += rescaled;
        stats.eliminated += eliminated;
        if eliminated == 0 && rescaled == 0 {
            break;
        }
    }
    w.drop_trivial()?;
    Ok(stats)
}

/// Number of alive constraint rows containing each column.
pub(crate) fn column_counts(w: &Work) -> Vec<usize> {
    let mut counts = vec![0usize; w.ncols()];
    for k in w.n..w.m.len() {
        if !w.row_alive[k] {
            continue;
        }
        for (j, &v) in w.m[k].iter().enumerate() {
            if v != 0.0 && w.col_alive[j] {
                counts[j] += 1;
            }
        }
    }
    counts
}

/// Pivot row for column `j`: the alive row with the largest `|a_ij|`.
pub(crate) fn pivot_row(w: &Work, rows: &[usize], j: usize) -> Option<usize> {
    rows.iter()
        .copied()
        .max_by(|&a, &b| w.m[a][j].abs().total_cmp(&w.m[b][j].abs()))
}

/// One pass of exact eliminations. A box (or non-negative) column `j` whose
/// row-implied range `R_j` — computed from the *explicit* bounds of the other
/// columns only, so the argument is not circular — lies in its own bound has
/// an inactive bound: dropping it and eliminating a row by `ξ_j` is exact
/// [Scott16, §4.2]. After an elimination the rows it touched are stale, so
/// columns in them wait for the next pass.
fn exact_eliminations(w: &mut Work) -> usize {
    let (rlo, rhi) = w.row_implied(&w.lo, &w.hi);
    let counts = column_counts(w);
    let mut cands: Vec<usize> = (0..w.ncols())
        .filter(|&j| {
            if !w.col_alive[j] || counts[j] == 0 {
                return false;
            }
            match w.kind[j] {
                Kind::Box => {
                    let tol = IMPLIED_TOL * (w.hi[j] - w.lo[j]);
                    rlo[j] >= w.lo[j] - tol && rhi[j] <= w.hi[j] + tol
                }
                Kind::NonNeg => rlo[j] >= -IMPLIED_TOL,
                _ => false,
            }
        })
        .collect();
    // Fewest rows first (least fill-in), pure constraint columns first.
    cands.sort_by_key(|&j| (counts[j], (0..w.n).any(|i| w.m[i][j] != 0.0)));
    let mut dirty = vec![false; w.m.len()];
    let mut done = 0;
    for j in cands {
        let rows = w.rows_of(j);
        if rows.is_empty() || rows.iter().any(|&k| dirty[k]) {
            continue;
        }
        let Some(i) = pivot_row(w, &rows, j) else {
            continue;
        };
        w.eliminate(i, j);
        for &k in &rows {
            dirty[k] = true;
        }
        done += 1;
    }
    done
}
