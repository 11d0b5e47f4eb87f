//! Determinants of small matrices with a rigorous enclosure.
//!
//! The value comes from Gaussian elimination with partial pivoting. The
//! computed factors are the exact factors of `PM + E` with
//! `|E| ≤ γ_n |L̂||Û|` (Higham, *Accuracy and Stability of Numerical
//! Algorithms*, Thm. 9.3), and the product of the pivots is rounded with a
//! relative error below `γ_n`. Perturbing the rows of `M` by vectors `e_i`
//! changes the determinant by at most `Π_i(‖m_i‖ + ‖e_i‖) − Π_i ‖m_i‖`
//! (multilinearity and Hadamard's inequality), which also covers an input
//! known only up to an entrywise radius (rounded differences).

/// `γ` for `k` rounded operations, with room to spare: `(k + 2)·ε`.
pub(crate) fn gamma(k: usize) -> f64 {
    (k as f64 + 2.0) * f64::EPSILON
}

/// An enclosure `[lo, hi]` of the determinant of the `n × n` row-major
/// matrix `m` perturbed entrywise by at most `radius` (row-major, same shape,
/// or empty for an exact input).
pub(crate) fn det_bounds(m: &[f64], radius: &[f64], n: usize) -> (f64, f64) {
    debug_assert_eq!(m.len(), n * n);
    if n == 0 {
        return (1.0, 1.0);
    }
    let mut a = m.to_vec();
    let mut perm: Vec<usize> = (0..n).collect();
    let mut sign = 1.0;
    for k in 0..n {
        let p = (k..n)
            .max_by(|&x, &y| a[x * n + k].abs().total_cmp(&a[y * n + k].abs()))
            .unwrap_or(k);
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            perm.swap(k, p);
            sign = -sign;
        }
        let piv = a[k * n + k];
        if piv == 0.0 {
            continue;
        }
        for i in k + 1..n {
            let f = a[i * n + k] / piv;
            a[i * n + k] = f;
            for j in k + 1..n {
                a[i * n + j] -= f * a[k * n + j];
            }
        }
    }
    let mut d = sign;
    for k in 0..n {
        d *= a[k * n + k];
    }
    // Row norms of |L̂||Û| (in the permuted order; the set of rows is the
    // same) and of the input.
    let g = gamma(n);
    let mut t_sum = 0.0_f64;
    let mut prod = 1.0_f64;
    let mut zero_row = false;
    for i in 0..n {
        let mut lu2 = 0.0;
        for j in 0..n {
            let mut s = 0.0;
            for k in 0..=i.min(j) {
                let l = if k == i { 1.0 } else { a[i * n + k].abs() };
                s += l * a[k * n + j].abs();
            }
            lu2 += s * s;
        }
        let row = perm[i];
        let mut m2 = 0.0;
        let mut r2 = 0.0;
        for j in 0..n {
            m2 += m[row * n + j] * m[row * n + j];
            if !radius.is_empty() {
                r2 += radius[row * n + j] * radius[row * n + j];
            }
        }
        let mi = m2.sqrt();
        let ei = g * lu2.sqrt() + r2.sqrt();
        if mi == 0.0 {
            zero_row = true;
        } else {
            t_sum += ei / mi;
            prod *= mi;
        }
        if !(ei.is_finite() && mi.is_finite()) {
            return (f64::NEG_INFINITY, f64::INFINITY);
        }
    }
    let pert = if zero_row {
        // A zero row: the determinant of the float matrix is 0 and the
        // perturbation bound is the product of the perturbed norms.
        let mut p = 1.0_f64;
        for i in 0..n {
            let row = perm[i];
            let mut m2 = 0.0;
            let mut r2 = 0.0;
            for j in 0..n {
                m2 += m[row * n + j] * m[row * n + j];
                if !radius.is_empty() {
                    r2 += radius[row * n + j] * radius[row * n + j];
                }
            }
            p *= m2.sqrt() + r2.sqrt() + f64::MIN_POSITIVE;
        }
        d = 0.0;
        p
    } else {
        // Π(1 + t_i) − 1 ≤ Σt_i·exp(Σt_i).
        prod * t_sum * t_sum.exp()
    };
    // Rounding of the norms and products themselves: relative 4nε more.
    let err = (g * d.abs() + pert) * (1.0 + 4.0 * gamma(n)) + f64::MIN_POSITIVE;
    if !err.is_finite() {
        return (f64::NEG_INFINITY, f64::INFINITY);
    }
    (d - err, d + err)
}

/// Rounded value and entrywise error radius of the differences `p − o`
/// (each rounded to nearest: error at most `u|fl(p − o)|`).
pub(crate) fn diff_with_radius(p: &[f64], o: &[f64], out: &mut Vec<f64>, rad: &mut Vec<f64>) {
    for (a, b) in p.iter().zip(o) {
        let v = a - b;
        out.push(v);
        rad.push(0.5 * f64::EPSILON * v.abs());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encloses_known_determinants() {
        let m = [2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0];
        let (lo, hi) = det_bounds(&m, &[], 3);
        assert!(lo <= 18.0 && 18.0 <= hi && hi - lo < 1e-12);
        let singular = [1.0, 2.0, 2.0, 4.0];
        let (lo, hi) = det_bounds(&singular, &[], 2);
        assert!(lo <= 0.0 && 0.0 <= hi);
        let zero_row = [0.0, 0.0, 1.0, 2.0];
        assert!(det_bounds(&zero_row, &[], 2).0 <= 0.0);
        let rad = [0.1; 4];
        let (lo, hi) = det_bounds(&[1.0, 0.0, 0.0, 1.0], &rad, 2);
        // det of [[1±.1, ±.1], [±.1, 1±.1]] ranges over [0.8, 1.22].
        assert!(lo <= 0.8 && hi >= 1.22);
    }
}
