//! Rounding residuals absorbed by inflating box columns, without new
//! generators.
//!
//! [`Work`] carries a rigorous bound `r_k` on the rounding residual of every
//! lifted row (see [`super::work`]): for every point of the original set,
//! `(x, 0) = z + Mη + e` with `η` in the blocks and `|e_k| ≤ r_k`. Padding
//! each such row with a box generator `r_k e_k` is sound but costs one
//! generator per row: measured on the random polygons of CORA's reduction
//! test written by [Scott16, Thm. 1], the two padded rows of `G` forced two
//! extra heuristic eliminations at every order, and the support excess of
//! `ScottGirard` at the largest order below the input's grew from `2·10⁻⁸`
//! to `8·10⁻²`.
//!
//! Here the residual box is absorbed by the set itself. Let `J` be a set of
//! `L` box columns whose lifted block `Q = M_{R,J}` (`R` the `L` lifted rows
//! these columns or the residuals touch) is non-singular, and `Q'` the
//! columns inflated by a factor `1 + s` (rounded). If
//!
//! ```math
//! \big\| Q'^{-1} [\,Q \;\; \operatorname{diag}(r_R)\,] \big\|_\infty \le 1
//! ```
//!
//! then every `Q η_J + e` with `|η_J| ≤ 1`, `|e| ≤ r` equals `Q' ζ` with
//! `|ζ| ≤ 1`, so replacing `Q` by `Q'` (and dropping the residuals) gives a
//! set that contains the original one: the other columns keep their values
//! and their blocks. The condition is checked rigorously with an approximate
//! inverse `P ≈ Q'^{-1}`: with `T = P Q'`, `α ≥ ‖I − T‖_∞` and
//! `ω ≥ ‖P[Q, diag(r)]‖_∞` (every matrix product bounded by its
//! floating-point error `γ_L |P||Q|`), `Q'^{-1} = T^{-1} P` and
//! `‖T^{-1}‖_∞ ≤ 1/(1 − α)`, so `ω ≤ 1 − α` suffices.

use super::work::{Kind, Work};

/// Largest relative inflation `s` tried; beyond it the rows are padded with
/// generators instead.
const MAX_INFLATION: f64 = 1e-6;
/// `ε = 2u`.
const EPS: f64 = f64::EPSILON;

/// New values of the inflated columns.
#[derive(Debug, Clone)]
pub(crate) struct Absorption {
    /// Lifted rows `R`, in order.
    pub rows: Vec<usize>,
    /// `(j, values)`: column `j` takes `values[t]` in row `rows[t]`.
    pub cols: Vec<(usize, Vec<f64>)>,
}

/// An absorption of all residuals of `w`, or `None` (no spanning set of box
/// columns, or a conditioning too poor for `s ≤ 10⁻⁶`). `Some` with no
/// columns when there is nothing to absorb.
pub(crate) fn absorb(w: &Work) -> Option<Absorption> {
    let alive_rows: Vec<usize> = (0..w.m.len()).filter(|&k| w.row_alive[k]).collect();
    if alive_rows.iter().all(|&k| w.res[k] == 0.0) {
        return Some(Absorption {
            rows: Vec::new(),
            cols: Vec::new(),
        });
    }
    if alive_rows.iter().any(|&k| !w.res[k].is_finite()) {
        return None;
    }
    let cand: Vec<usize> = (0..w.ncols())
        .filter(|&j| w.col_alive[j] && w.kind[j] == Kind::Box)
        .collect();
    // Rows the candidate columns or the residuals touch; the others keep
    // their values (the inflation keeps zeros) and need nothing.
    let rows: Vec<usize> = alive_rows
        .into_iter()
        .filter(|&k| w.res[k] != 0.0 || cand.iter().any(|&j| w.m[k][j] != 0.0))
        .collect();
    let l = rows.len();
    if cand.len() < l {
        return None;
    }
    let chosen = spanning_columns(w, &rows, &cand)?;
    let q: Vec<Vec<f64>> = rows
        .iter()
        .map(|&k| chosen.iter().map(|&j| w.m[k][j]).collect())
        .collect();
    let r: Vec<f64> = rows.iter().map(|&k| w.res[k]).collect();
    let p0 = inverse(&q)?;
    // First guess of the inflation: the residuals seen through Q⁻¹, plus the
    // conditioning of the check itself.
    let through: f64 = p0
        .iter()
        .map(|row| row.iter().zip(&r).map(|(a, b)| a.abs() * b).sum::<f64>())
        .fold(0.0, f64::max);
    let cond: f64 = norm_inf(&p0) * norm_inf(&q);
    let mut s = (4.0 * through + 8.0 * (l as f64 + 2.0) * EPS * cond).max(4.0 * EPS);
    while s <= MAX_INFLATION {
        let factor = 1.0 + s;
        let qp: Vec<Vec<f64>> = q
            .iter()
            .map(|row| row.iter().map(|v| v * factor).collect())
            .collect();
        if let Some(p) = inverse(&qp)
            && certified(&p, &qp, &q, &r)
        {
            let cols = chosen
                .iter()
                .enumerate()
                .map(|(c, &j)| (j, qp.iter().map(|row| row[c]).collect()))
                .collect();
            return Some(Absorption { rows, cols });
        }
        s *= 16.0;
    }
    None
}

/// `L` of the candidate columns whose block on `rows` is non-singular, by
/// Gaussian elimination of the rows with the largest remaining entry of each
/// row as pivot; `None` if the columns do not span the rows.
fn spanning_columns(w: &Work, rows: &[usize], cand: &[usize]) -> Option<Vec<usize>> {
    let mut c: Vec<Vec<f64>> = rows
        .iter()
        .map(|&k| cand.iter().map(|&j| w.m[k][j]).collect())
        .collect();
    let scale: f64 = c
        .iter()
        .flat_map(|row| row.iter())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return None;
    }
    let mut used = vec![false; cand.len()];
    let mut chosen = Vec::with_capacity(rows.len());
    for i in 0..c.len() {
        let (best, val) = (0..cand.len())
            .filter(|&t| !used[t])
            .map(|t| (t, c[i][t].abs()))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        if val.is_nan() || val <= 1e-12 * scale {
            return None;
        }
        used[best] = true;
        chosen.push(cand[best]);
        let piv = c[i][best];
        let pivot_row = c[i].clone();
        for row in c.iter_mut().skip(i + 1) {
            let f = row[best] / piv;
            if f != 0.0 {
                for (x, p) in row.iter_mut().zip(&pivot_row) {
                    *x -= f * p;
                }
            }
        }
    }
    Some(chosen)
}

/// Approximate inverse by Gauss–Jordan elimination with partial pivoting
/// (its accuracy is not relied upon: [`certified`] checks the result).
fn inverse(q: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let l = q.len();
    let mut a: Vec<Vec<f64>> = q.to_vec();
    let mut inv: Vec<Vec<f64>> = (0..l)
        .map(|i| (0..l).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    for col in 0..l {
        let piv = (col..l).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[piv][col] == 0.0 || !a[piv][col].is_finite() {
            return None;
        }
        a.swap(col, piv);
        inv.swap(col, piv);
        let d = a[col][col];
        for v in a[col].iter_mut() {
            *v /= d;
        }
        for v in inv[col].iter_mut() {
            *v /= d;
        }
        let (arow, irow) = (a[col].clone(), inv[col].clone());
        for r in 0..l {
            if r == col {
                continue;
            }
            let f = a[r][col];
            if f != 0.0 {
                for (x, p) in a[r].iter_mut().zip(&arow) {
                    *x -= f * p;
                }
                for (x, p) in inv[r].iter_mut().zip(&irow) {
                    *x -= f * p;
                }
            }
        }
    }
    inv.iter()
        .all(|row| row.iter().all(|v| v.is_finite()))
        .then_some(inv)
}

fn norm_inf(m: &[Vec<f64>]) -> f64 {
    m.iter()
        .map(|row| row.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The rigorous check `‖P[Q, diag(r)]‖_∞ ≤ 1 − ‖I − P Q'‖_∞` (module docs),
/// every computed sum of `L` products bounded by `γ = (L + 2)ε` times the sum
/// of the absolute products, and every sum of non-negative terms rounded up.
fn certified(p: &[Vec<f64>], qp: &[Vec<f64>], q: &[Vec<f64>], r: &[f64]) -> bool {
    let l = p.len();
    let gamma = (l as f64 + 2.0) * EPS;
    let up = |x: f64| x * (1.0 + gamma) + f64::MIN_POSITIVE;
    let mut alpha: f64 = 0.0;
    let mut omega: f64 = 0.0;
    for i in 0..l {
        let (mut a_row, mut w_row) = (0.0_f64, 0.0_f64);
        for j in 0..l {
            let (mut t, mut t_abs, mut v, mut v_abs) = (0.0, 0.0, 0.0, 0.0);
            for k in 0..l {
                let (x, y) = (p[i][k] * qp[k][j], p[i][k] * q[k][j]);
                t += x;
                t_abs += x.abs();
                v += y;
                v_abs += y.abs();
            }
            let delta = if i == j { 1.0 } else { 0.0 };
            // |δ − T_ij| ≤ |δ − t| + err(t); |(PQ)_ij| ≤ |v| + err(v).
            a_row += (delta - t).abs() * (1.0 + EPS) + gamma * t_abs;
            w_row += v.abs() + gamma * v_abs;
        }
        let pr: f64 = p[i].iter().zip(r).map(|(a, b)| a.abs() * b).sum();
        w_row += pr;
        alpha = alpha.max(up(a_row));
        omega = omega.max(up(w_row));
    }
    alpha.is_finite() && omega.is_finite() && alpha < 1.0 && omega <= (1.0 - alpha) * (1.0 - EPS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn certified_check_accepts_an_inflation_and_rejects_none() {
        let q = vec![vec![2.0, 1.0], vec![0.5, 3.0]];
        let r = [1e-14, 2e-14];
        let qp: Vec<Vec<f64>> = q
            .iter()
            .map(|row| row.iter().map(|v| v * (1.0 + 1e-12)).collect())
            .collect();
        let p = inverse(&qp).unwrap();
        assert!(certified(&p, &qp, &q, &r));
        // Without inflation the residual box cannot fit.
        let p = inverse(&q).unwrap();
        assert!(!certified(&p, &q, &q, &r));
    }
}
