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
        w.record_implied(&ilo, &ihi);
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

/// Eliminates column `j` by its pivot row unless one of its rows (as listed
/// in the possibly stale `rows_before`) is dirty; marks its rows dirty.
/// A stale list suffices for the check: a row that gained `j` by fill-in was
/// touched by an earlier pivot whose own (dirty) row contained `j`.
pub(crate) fn eliminate_if_clean(
    w: &mut Work,
    j: usize,
    rows_before: &[usize],
    dirty: &mut [bool],
) -> bool {
    if rows_before.is_empty() || rows_before.iter().any(|&k| dirty[k]) {
        return false;
    }
    let rows = w.rows_of(j);
    if rows.is_empty() || rows.iter().any(|&k| dirty[k]) {
        return false;
    }
    let Some(i) = pivot_row(w, &rows, j) else {
        return false;
    };
    if w.eliminate(i, j).is_none() {
        // A rounding error would meet a coordinate without a finite bound:
        // leaving the column alone is sound (and exact).
        return false;
    }
    for &k in &rows {
        dirty[k] = true;
    }
    true
}

/// Smallest share of its row's largest scaled entry `|a_il| β_l` that a
/// pivot `|a_ij| β_j` must have. Substituting `ξ_j` from row `i` multiplies
/// the scaled entries of every other row by at most `1 / PIVOT_SHARE`; without
/// this threshold a chain of eliminations through small pivots grew entries
/// to `10¹⁶` and row ranges to `10⁸⁰` on an observer set (sound, but the
/// certified supports of the result were useless).
pub(crate) const PIVOT_SHARE: f64 = 1e-3;

/// Pivot row for column `j`: among the alive rows where the pivot holds at
/// least [`PIVOT_SHARE`] of the row's largest scaled entry, the one with the
/// largest `|a_ij|`; `None` if there is none (the column is then left alone,
/// which is always sound).
pub(crate) fn pivot_row(w: &Work, rows: &[usize], j: usize) -> Option<usize> {
    // Unbounded columns (β = ∞) have no scale: compare plain entries then.
    let scale = |l: usize| {
        let b = w.beta(l);
        if b.is_finite() && b > 0.0 { b } else { 1.0 }
    };
    let beta_j = scale(j);
    rows.iter()
        .copied()
        .filter(|&i| {
            let row_max = (0..w.ncols())
                .filter(|&l| w.col_alive[l] && w.m[i][l] != 0.0)
                .map(|l| w.m[i][l].abs() * scale(l))
                .fold(0.0_f64, f64::max);
            let piv = w.m[i][j].abs() * beta_j;
            piv > 0.0 && piv >= PIVOT_SHARE * row_max
        })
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
    let col_rows = w.column_rows();
    let counts: Vec<usize> = col_rows.iter().map(Vec::len).collect();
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
        if eliminate_if_clean(w, j, &col_rows[j], &mut dirty) {
            done += 1;
        }
    }
    done
}
