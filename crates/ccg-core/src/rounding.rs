//! Floating-point error bounds: the helpers behind every certificate, one
//! implementation of the crate's rounding error model (crate docs,
//! *Rounding error model*) for any solver or query to reuse.
//!
//! The bounds are themselves evaluated in floating point, from the computed
//! magnitude `M̃ = fl(Σ|x_i y_i|)` (which may fall short of the exact one by
//! `γ_n M + nη₀`). [`dot_error`] therefore returns `γ̂_{2n} M̃ + (2n + 2) η₀`
//! with `γ̂_k = 1.01·γ_k`: the doubled index absorbs the error of `M̃`, the
//! 1 % margin and the extra `η₀` the rounding of the bound's own evaluation.
//! Upper bounds of sums of bounds are accumulated with [`add_up`], which is
//! exact whenever the rounded sum already lies above the exact one; products
//! and quotients of bounds go up by one ulp ([`mul_up`], [`div_up`]); norms
//! scale by powers of two before squaring ([`norm2_up`]), so that neither
//! `10⁻³⁰⁰` nor `10³⁰⁰` loses its square.
//!
//! Overflow and invalid operations fail closed: an intermediate `±∞` or NaN
//! makes an upper bound `+∞` and a certificate check fail, so a magnitude near
//! `f64::MAX` can cost an answer but never make one wrong.

/// Unit roundoff `u = 2⁻⁵³` of binary64.
pub(crate) const U: f64 = f64::EPSILON / 2.0;

/// `η₀ = 2⁻¹⁰⁷⁴`, the smallest positive subnormal: the absolute error bound
/// of a product or quotient that underflows.
pub(crate) const ETA: f64 = f64::from_bits(1);

/// `γ̂_n ≥ γ_n = n u / (1 − n u)`, with a 1 % margin for the rounding of its
/// own evaluation; `+∞` when `n u ≥ 1/2`.
pub(crate) fn gamma(n: usize) -> f64 {
    let nu = n as f64 * U;
    if nu >= 0.5 {
        f64::INFINITY
    } else {
        1.01 * nu / (1.0 - nu)
    }
}

/// Upper bound of `|fl(Σ_{i≤n} x_i y_i) − Σ x_i y_i|` given the computed
/// magnitude `magnitude = fl(Σ|x_i y_i|)` (see the module's error model).
/// `0` when `n = 0`; `+∞` when the magnitude is not finite.
pub(crate) fn dot_error(n: usize, magnitude: f64) -> f64 {
    if n == 0 {
        return 0.0;
    }
    if !magnitude.is_finite() {
        return f64::INFINITY;
    }
    gamma(2 * n) * magnitude + (2 * n + 2) as f64 * ETA
}

/// `(s, e)` with `s = fl(a + b)` and `a + b = s + e` exactly (Knuth's TwoSum;
/// `e` is NaN if `s` overflowed).
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// An upper bound of the exact `a + b`: `fl(a + b)` when that is already
/// above it, else the next float up. NaN (`∞ − ∞`) gives `+∞`.
pub(crate) fn add_up(a: f64, b: f64) -> f64 {
    let (s, e) = two_sum(a, b);
    if s.is_nan() {
        f64::INFINITY
    } else if s.is_infinite() || e <= 0.0 {
        s
    } else {
        s.next_up()
    }
}

/// A lower bound of the exact `a − b` (NaN gives `−∞`).
pub(crate) fn sub_down(a: f64, b: f64) -> f64 {
    let v = -add_up(-a, b);
    if v.is_nan() { f64::NEG_INFINITY } else { v }
}

/// An upper bound of the exact sum of `values` (`+∞` on NaN).
pub(crate) fn sum_up<'a>(values: impl IntoIterator<Item = &'a f64>) -> f64 {
    values.into_iter().fold(0.0, |acc, &v| add_up(acc, v))
}

/// An upper bound of the exact product `a·b` of two non-negative numbers
/// (`+∞` on NaN).
pub(crate) fn mul_up(a: f64, b: f64) -> f64 {
    let p = a * b;
    if p.is_nan() {
        f64::INFINITY
    } else if p == 0.0 && a != 0.0 && b != 0.0 {
        ETA
    } else if p.is_infinite() {
        p
    } else {
        // |fl(ab) − ab| ≤ u|fl(ab)| + η₀ ≤ ulp(fl(ab)) (and η₀ when subnormal).
        p.next_up()
    }
}

/// An upper bound of the exact quotient `a / b` of `a ≥ 0` by `b > 0`.
pub(crate) fn div_up(a: f64, b: f64) -> f64 {
    let q = a / b;
    if q.is_nan() {
        f64::INFINITY
    } else if q == 0.0 && a != 0.0 {
        ETA
    } else if q.is_infinite() {
        q
    } else {
        q.next_up()
    }
}

/// The power of two `2^e` with `2^e ≤ |x| < 2^{e+1}` for finite non-zero `x`
/// (also for subnormal `x`); `1` for zero or non-finite `x`.
pub(crate) fn pow2_floor(x: f64) -> f64 {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() {
        return 1.0;
    }
    if a >= f64::MIN_POSITIVE {
        f64::from_bits(a.to_bits() & 0x7FF0_0000_0000_0000)
    } else {
        // Subnormal: the leading bit of the mantissa.
        let bits = a.to_bits();
        f64::from_bits(1u64 << (63 - bits.leading_zeros()))
    }
}

/// `x·2^k`, in two steps when `2^k` itself is not a normal float (exact
/// unless the result under- or overflows).
pub(crate) fn ldexp(x: f64, k: i32) -> f64 {
    if (-1022..=1023).contains(&k) {
        x * 2f64.powi(k)
    } else {
        let h = k / 2;
        (x * 2f64.powi(h)) * 2f64.powi(k - h)
    }
}

/// The exponent `e` of [`pow2_floor`] (`2^e ≤ |x| < 2^{e+1}`; `0` for zero or
/// non-finite `x`).
pub(crate) fn exponent(x: f64) -> i32 {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() {
        0
    } else if a >= f64::MIN_POSITIVE {
        ((a.to_bits() >> 52) as i32) - 1023
    } else {
        -1011 - (a.to_bits().leading_zeros() as i32)
    }
}

/// An upper bound of the exact Euclidean norm `‖v‖₂`, robust to underflow
/// and overflow of the squares: the entries are first scaled by the power of
/// two of the largest one (exact, up to `η₀` per entry that lands in the
/// subnormal range), squared and summed with the `γ` bound, and the root is
/// rounded up. `+∞` on a NaN or infinite entry.
pub(crate) fn norm2_up(v: &[f64]) -> f64 {
    let mut m = 0.0_f64;
    for x in v {
        let a = x.abs();
        if a.is_nan() {
            return f64::INFINITY;
        }
        m = m.max(a);
    }
    if m == 0.0 {
        return 0.0;
    }
    if !m.is_finite() {
        return f64::INFINITY;
    }
    // `s ≥ 2⁻¹⁰²²` keeps `1/s` finite; the scaled entries are at most 2.
    let s = pow2_floor(m).max(f64::MIN_POSITIVE);
    let inv = 1.0 / s;
    let mut sq = 0.0_f64;
    for &x in v {
        if x == 0.0 {
            continue;
        }
        let w = (x * inv).abs();
        // A scaled entry in the subnormal range may have lost up to η₀.
        let w = if w < f64::MIN_POSITIVE { w + ETA } else { w };
        sq += w * w;
    }
    // Σ w² ≥ 1 (the largest entry scales to [1, 2), or to ≥ 2⁻⁵² when all are
    // subnormal): the squares' own underflow (≤ k η₀) is covered by the γ term.
    let padded = sq * (1.0 + gamma(v.len() + 4)) + v.len() as f64 * ETA;
    let r = s * padded.sqrt().next_up();
    // `s·r` is exact unless it lands in the subnormal range (`s = 2⁻¹⁰²²`).
    if r < f64::MIN_POSITIVE { r + ETA } else { r }
}

/// The dot product `Σ x_i y_i` rounded to nearest, with an upper bound of its
/// rounding error (see [`dot_error`]).
pub(crate) fn dot_with_error(x: &[f64], y: &[f64]) -> (f64, f64) {
    let mut s = 0.0;
    let mut mag = 0.0;
    let mut n = 0;
    for (a, b) in x.iter().zip(y) {
        if *a != 0.0 && *b != 0.0 {
            let p = a * b;
            s += p;
            mag += p.abs();
            n += 1;
        }
    }
    (s, dot_error(n, mag))
}

/// The largest absolute value (`+∞` if any entry is NaN: `f64::max` would
/// silently skip it).
pub(crate) fn max_abs_up(v: &[f64]) -> f64 {
    let mut m = 0.0_f64;
    for x in v {
        if x.is_nan() {
            return f64::INFINITY;
        }
        m = m.max(x.abs());
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_survives_underflow_and_overflow() {
        // Squares of 1e-170 underflow to zero; the norm must not.
        let tiny = [1e-170, 1e-170];
        let n = norm2_up(&tiny);
        assert!(
            (1e-170 * std::f64::consts::SQRT_2..1.5e-170).contains(&n),
            "{n}"
        );
        let huge = [1e200, 1e200];
        let n = norm2_up(&huge);
        assert!(
            (1e200 * std::f64::consts::SQRT_2..1.5e200).contains(&n),
            "{n}"
        );
        let sub = [ETA, 3.0 * ETA];
        assert!(norm2_up(&sub) >= 10f64.sqrt() * ETA);
        let five = norm2_up(&[3.0, 4.0]);
        assert!((5.0..5.0 * (1.0 + 1e-14)).contains(&five), "{five}");
        assert_eq!(norm2_up(&[f64::NAN]), f64::INFINITY);
        assert_eq!(norm2_up(&[f64::MAX, f64::MAX]), f64::INFINITY);
    }

    #[test]
    fn upward_sums_are_upper_bounds() {
        assert_eq!(add_up(1.0, 2.0), 3.0);
        let (s, e) = two_sum(1.0, 1e-20);
        assert_eq!(s, 1.0);
        assert!(e > 0.0);
        assert!(add_up(1.0, 1e-20) > 1.0);
        assert_eq!(add_up(1.0, -1e-20), 1.0);
        assert!(sub_down(1.0, 1e-20) < 1.0);
        assert_eq!(add_up(f64::INFINITY, f64::NEG_INFINITY), f64::INFINITY);
        assert_eq!(add_up(f64::MAX, f64::MAX), f64::INFINITY);
    }

    #[test]
    fn powers_of_two() {
        assert_eq!(pow2_floor(3.0), 2.0);
        assert_eq!(pow2_floor(1.0), 1.0);
        assert_eq!(pow2_floor(-0.75), 0.5);
        assert_eq!(pow2_floor(3.0 * ETA), 2.0 * ETA);
        assert_eq!(pow2_floor(f64::MAX), 2f64.powi(1023));
        assert_eq!(exponent(3.0), 1);
        assert_eq!(exponent(0.75), -1);
        assert_eq!(exponent(ETA), -1074);
        assert_eq!(exponent(f64::MIN_POSITIVE), -1022);
        assert_eq!(exponent(f64::MIN_POSITIVE / 2.0), -1023);
        assert_eq!(ldexp(1.0, -1074), ETA);
        assert_eq!(ldexp(ETA, 1074), 1.0);
        assert_eq!(ldexp(3.0, 1000), 3.0 * 2f64.powi(1000));
    }

    #[test]
    fn dot_error_covers_cancellation_and_underflow() {
        // 1e25 + 1 − 1e25 = 1 exactly; fl gives 0.
        let (s, e) = dot_with_error(&[1e25, 1.0, -1e25], &[1.0, 1.0, 1.0]);
        assert!((s - 1.0).abs() <= e, "{s} {e}");
        // Products below the subnormal range.
        let (s, e) = dot_with_error(&[1e-200], &[1e-200]);
        assert_eq!(s, 0.0);
        assert!(e > 0.0);
    }
}
