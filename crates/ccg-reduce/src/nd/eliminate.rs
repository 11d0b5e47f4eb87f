//! Scott's constraint elimination on the working form, with its rounding
//! residuals taken exactly where the arithmetic allows (see [`super::work`],
//! *Rounding residuals*).

use super::work::{TWO_U, Work, round_up};

impl Work {
    /// Scott's constraint elimination [Scott16, eqs. (27)–(29)] of the lifted
    /// constraint row `i` with the pivot column `j`: `ξ_j` is solved from row
    /// `i` and substituted everywhere,
    ///
    /// `c' = c + Λ_G b`, `G' = G − Λ_G A`, `A' = A − Λ_A A`, `b' = b − Λ_A b`
    /// with `Λ_G = G e_j e_iᵀ / a_ij`, `Λ_A = A e_j e_iᵀ / a_ij` — on the
    /// lifted rows this is `M_k ← M_k − (M_kj / M_ij) M_i`, `z_k ← z_k −
    /// (M_kj / M_ij) z_i` for every row `k ≠ i`. Row `i` and column `j` are
    /// deleted, so the bound of `ξ_j` is dropped: an outer bound, exact when
    /// that bound is implied by the rest. Returns the rows that changed, or
    /// `None`, leaving `self` unchanged, when the rounding residual of some
    /// row would be infinite (a rounding error met a coordinate without a
    /// finite bound): such a substitution would lose the row, and with it
    /// possibly the boundedness of the set.
    ///
    /// The rounding error of each entry is taken exactly where it can be: the
    /// product error `fl(f·p) − f·p` by a fused multiply–add and the error of
    /// the difference by Knuth's TwoSum, so an operation computed exactly
    /// adds nothing, even on a coordinate without a finite bound (the
    /// classical bound `2u(|a − fp| + |fp|)` is used where the product is so
    /// small that its error could underflow).
    pub(crate) fn eliminate(&mut self, i: usize, j: usize) -> Option<Vec<usize>> {
        debug_assert!(i >= self.n && self.row_alive[i] && self.col_alive[j]);
        let piv = self.m[i][j];
        let support: Vec<usize> = (0..self.ncols())
            .filter(|&l| l != j && self.col_alive[l] && self.m[i][l] != 0.0)
            .collect();
        let zi = self.z[i];
        let res_i = self.res[i];
        let pivot_row: Vec<f64> = support.iter().map(|&l| self.m[i][l]).collect();
        let betas: Vec<f64> = support.iter().map(|&l| self.beta(l)).collect();
        // |η_j| over the original set, also from row i itself:
        // |η_j| ≤ (|z_i| + Σ_l |M_il| β_l + res_i) / |piv|.
        let from_row = round_up(
            (zi.abs()
                + pivot_row
                    .iter()
                    .zip(&betas)
                    .map(|(p, b)| if *p == 0.0 { 0.0 } else { p.abs() * b })
                    .sum::<f64>()
                + res_i)
                / piv.abs(),
        );
        let beta_j = self.beta(j).min(round_up(from_row));
        // New values of the touched rows, committed only if every residual
        // stays finite.
        let mut updates: Vec<(usize, Vec<f64>, f64, f64)> = Vec::new();
        for k in 0..self.m.len() {
            if k == i || !self.row_alive[k] {
                continue;
            }
            let v = self.m[k][j];
            if v == 0.0 {
                continue;
            }
            let f = v / piv;
            let row = &self.m[k];
            let mut vals = Vec::with_capacity(support.len());
            // Rounding of this row operation (module docs): Σ_l err_l β_l.
            let mut err = 0.0_f64;
            for ((&l, &p), &bl) in support.iter().zip(&pivot_row).zip(&betas) {
                let (value, e) = sub_mul(row[l], f, p);
                vals.push(value);
                if e != 0.0 {
                    err += e * bl;
                }
            }
            // The pivot entry v − f·piv, set to 0: its exact remainder.
            let rem = f.mul_add(-piv, v);
            let rem = if rem.is_finite() && (f * piv).abs() >= TINY_PRODUCT {
                rem.abs()
            } else {
                0.5 * TWO_U * v.abs()
            };
            if rem != 0.0 {
                err += rem * beta_j;
            }
            let (z_new, ez) = sub_mul(self.z[k], f, zi);
            err += ez;
            let prop = if res_i == 0.0 { 0.0 } else { f.abs() * res_i };
            let res = if err == 0.0 && prop == 0.0 {
                self.res[k]
            } else {
                round_up(self.res[k] + prop + err)
            };
            if !(res.is_finite() && z_new.is_finite() && vals.iter().all(|x| x.is_finite())) {
                return None;
            }
            updates.push((k, vals, z_new, res));
        }
        let mut touched = Vec::with_capacity(updates.len());
        for (k, vals, z_new, res) in updates {
            let row = &mut self.m[k];
            for (&l, x) in support.iter().zip(vals) {
                row[l] = x;
            }
            row[j] = 0.0;
            self.z[k] = z_new;
            self.res[k] = res;
            touched.push(k);
        }
        self.row_alive[i] = false;
        self.col_alive[j] = false;
        Some(touched)
    }
}

/// Products below this magnitude may have an error that underflows, so the
/// fused multiply–add no longer gives it exactly.
const TINY_PRODUCT: f64 = 1e-290;

/// `fl(a − fl(f·p))` and a bound of its error against the exact `a − f·p`:
/// the product error exactly (fused multiply–add) plus the error of the
/// difference exactly (TwoSum), so `0` when both operations were exact; the
/// classical `2u(|result| + |product|)` for tiny products.
fn sub_mul(a: f64, f: f64, p: f64) -> (f64, f64) {
    let t = f * p;
    let value = a - t;
    if t == 0.0 {
        return (value, 0.0);
    }
    if t.abs() < TINY_PRODUCT || !value.is_finite() {
        return (value, TWO_U * (value.abs() + t.abs()));
    }
    // f·p = t + et exactly.
    let et = f.mul_add(p, -t);
    // a − t = value + es exactly (TwoSum of a and −t).
    let bb = value - a;
    let es = (a - (value - bb)) + (-t - bb);
    // Exact: a − f·p = value + es − et; both terms rounded up in the sum.
    let e = es.abs() + et.abs();
    (value, if e == 0.0 { 0.0 } else { e * (1.0 + TWO_U) })
}
