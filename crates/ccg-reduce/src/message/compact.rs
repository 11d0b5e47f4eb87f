//! The compact form of a message (see the [module documentation](super),
//! "The compact form"): the centre in f32, each normal as a pair of small
//! integers, each offset as a `u16` count of a power-of-two step.

use super::layout::{COMPACT_FIXED_BYTES, COMPACT_HEADER_BYTES, COMPACT_MAX_SIDES};
use super::layout::{MAGIC, Precision, VERSION};
use crate::error::MessageError;
use crate::planar::{Normals, Polygon};

/// Largest `|a|`, `|b|` the encoder writes for a normal `(a, b)`.
pub(super) const NORMAL_STEPS: f64 = 127.0;
/// Smallest and largest offset exponent (an `i8`).
const EXP_MIN: i32 = i8::MIN as i32;
const EXP_MAX: i32 = i8::MAX as i32;
/// Largest offset count (a `u16`).
const COUNT_MAX: f64 = u16::MAX as f64;

/// `2^e` for `−1022 ≤ e ≤ 1023`, exactly.
fn pow2(e: i32) -> f64 {
    debug_assert!((-1022..=1023).contains(&e));
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// The unit normal of the integer pair `(a, b)`, as every decoder computes
/// it: `(a/h, b/h)` with `h = √(a² + b²)`. `a² + b²` is exact, and IEEE-754
/// square root and division are correctly rounded, so every machine gets
/// the same bits; the norm is `1` within a few `ε`, well inside
/// [`NORMAL_TOL`](crate::planar::NORMAL_TOL). `None` for `(0, 0)`.
pub(super) fn unit_normal(a: i8, b: i8) -> Option<[f64; 2]> {
    let (a, b) = (f64::from(a), f64::from(b));
    let h2 = a * a + b * b;
    if h2 == 0.0 {
        return None;
    }
    let h = h2.sqrt();
    Some([a / h, b / h])
}

/// The integer pair nearest in direction to the unit vector `n` with
/// `max(|a|, |b|) = 127`: within `0.5/127` rad of `n`.
fn integer_direction(n: [f64; 2]) -> Option<(i8, i8)> {
    let big = n[0].abs().max(n[1].abs());
    if !(big.is_finite() && big > 0.0) {
        return None;
    }
    let r = NORMAL_STEPS / big;
    let q = |v: f64| (v * r).round().clamp(-NORMAL_STEPS, NORMAL_STEPS) as i8;
    Some((q(n[0]), q(n[1])))
}

/// The least `q ≥ 0` with `q·2^e ≥ o` (`o ≥ 0`), if it fits a `u16`.
/// `o·2^{−e}` is exact in the normal range; the final comparison, exact as
/// well (`q·2^e` has at most 16 significant bits), catches an underflow.
fn count_up(o: f64, e: i32) -> Option<u16> {
    let mut q = (o * pow2(-e)).ceil().max(0.0);
    if q * pow2(e) < o {
        q += 1.0;
    }
    (q <= COUNT_MAX).then_some(q as u16)
}

/// The smallest exponent `e` in `[−128, 127]` whose step holds `max` in a
/// `u16` count (`None` if none does).
fn offset_exponent(max: f64) -> Option<i32> {
    if !max.is_finite() {
        return None;
    }
    let fits = |e: i32| count_up(max, e).is_some();
    // A first guess from the logarithm, then exact steps either way.
    let guess = if max > 0.0 {
        (max / COUNT_MAX).log2().ceil()
    } else {
        f64::from(EXP_MIN)
    };
    let mut e = guess.clamp(f64::from(EXP_MIN), f64::from(EXP_MAX)) as i32;
    while !fits(e) {
        if e == EXP_MAX {
            return None;
        }
        e += 1;
    }
    while e > EXP_MIN && fits(e - 1) {
        e -= 1;
    }
    Some(e)
}

/// The numbers of a compact message.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct CompactForm {
    center: [f32; 2],
    exponent: i8,
    normals: Vec<(i8, i8)>,
    counts: Vec<u16>,
}

impl CompactForm {
    /// The outward-rounded compact form of `polygon`, or `None` if it
    /// cannot be represented soundly (more than 255 sides, a centre beyond
    /// f32, offsets beyond `65535·2¹²⁷`, or rounded normals that leave the
    /// polygon unbounded).
    ///
    /// # Soundness
    /// Every offset is a certified upper bound of the support of `polygon`
    /// in the decoded normal about the decoded centre
    /// ([`super::encode::shifted_support`]), rounded up to the step, so the
    /// decoded polygon contains `polygon`.
    pub(super) fn round(polygon: &Polygon) -> Option<CompactForm> {
        if polygon.sides() > COMPACT_MAX_SIDES {
            return None;
        }
        let c = polygon.center();
        let center = [c[0] as f32, c[1] as f32];
        if !center.iter().all(|v| v.is_finite()) {
            return None;
        }
        let dc = [c[0] - f64::from(center[0]), c[1] - f64::from(center[1])];
        let mut normals = Vec::with_capacity(polygon.sides());
        let mut bounds = Vec::with_capacity(polygon.sides());
        for n in polygon.normals() {
            let (a, b) = integer_direction(*n)?;
            let d = unit_normal(a, b)?;
            // An offset below 0 (a centre outside the polygon) is raised to
            // 0: looser, still an upper bound.
            bounds.push(super::encode::shifted_support(polygon, d, dc).max(0.0));
            normals.push((a, b));
        }
        let e = offset_exponent(bounds.iter().copied().fold(0.0, f64::max))?;
        let counts = bounds
            .iter()
            .map(|&o| count_up(o, e))
            .collect::<Option<Vec<u16>>>()?;
        let form = CompactForm {
            center,
            exponent: e as i8,
            normals,
            counts,
        };
        // The rounded polygon must itself be valid (bounded, non-empty).
        form.polygon().ok().map(|_| form)
    }

    /// The polygon these numbers describe, built exactly as the decoder
    /// does, or why they describe none.
    fn polygon(&self) -> Result<Polygon, String> {
        let step = pow2(i32::from(self.exponent));
        let mut normals = Vec::with_capacity(self.normals.len());
        for (k, &(a, b)) in self.normals.iter().enumerate() {
            let n = unit_normal(a, b).ok_or_else(|| format!("normal {k} is (0, 0)"))?;
            normals.push(n);
        }
        Polygon::build(
            [f64::from(self.center[0]), f64::from(self.center[1])],
            normals,
            self.counts.iter().map(|&q| f64::from(q) * step).collect(),
            Normals::Strict,
        )
        .map_err(|e| e.to_string())
    }

    /// The message bytes (layout in the [module documentation](super)).
    pub(super) fn write(&self) -> Vec<u8> {
        let m = self.normals.len();
        let mut out = Vec::with_capacity(COMPACT_FIXED_BYTES + 4 * m);
        out.push(MAGIC);
        out.push(VERSION);
        out.push(Precision::Compact.bytes() as u8);
        // `round` admits at most 255 sides.
        out.push(m.min(COMPACT_MAX_SIDES) as u8);
        out.push(self.exponent as u8);
        for v in self.center {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for &(a, b) in &self.normals {
            out.push(a as u8);
            out.push(b as u8);
        }
        for q in &self.counts {
            out.extend_from_slice(&q.to_le_bytes());
        }
        out
    }

    /// Decodes a compact message whose magic, version and precision bytes
    /// have been checked; never panics.
    pub(super) fn read(bytes: &[u8]) -> Result<Polygon, MessageError> {
        let m = usize::from(*bytes.get(3).ok_or(MessageError::Truncated {
            needed: COMPACT_HEADER_BYTES,
            got: bytes.len(),
        })?);
        if m < 3 {
            return Err(MessageError::BadHeader(format!(
                "{m} sides, a polygon needs at least 3"
            )));
        }
        let expected = COMPACT_FIXED_BYTES + 4 * m;
        if bytes.len() < expected {
            return Err(MessageError::Truncated {
                needed: expected,
                got: bytes.len(),
            });
        }
        if bytes.len() > expected {
            return Err(MessageError::TrailingBytes {
                expected,
                got: bytes.len(),
            });
        }
        let exponent = bytes[4] as i8;
        let f = |at: usize| {
            f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
        };
        let center = [f(COMPACT_HEADER_BYTES), f(COMPACT_HEADER_BYTES + 4)];
        if let Some(index) = center.iter().position(|v| !v.is_finite()) {
            return Err(MessageError::NonFinite { index });
        }
        let normals = bytes[COMPACT_FIXED_BYTES..COMPACT_FIXED_BYTES + 2 * m]
            .chunks_exact(2)
            .map(|p| (p[0] as i8, p[1] as i8))
            .collect();
        let counts = bytes[COMPACT_FIXED_BYTES + 2 * m..]
            .chunks_exact(2)
            .map(|q| u16::from_le_bytes([q[0], q[1]]))
            .collect();
        CompactForm {
            center,
            exponent,
            normals,
            counts,
        }
        .polygon()
        .map_err(MessageError::InvalidPolygon)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powers_of_two_are_exact() {
        assert_eq!(pow2(0), 1.0);
        assert_eq!(pow2(-128), 2f64.powi(-128));
        assert_eq!(pow2(127), 2f64.powi(127));
    }

    #[test]
    fn counts_round_up_and_exponents_are_smallest() {
        assert_eq!(count_up(1.0, 0), Some(1));
        assert_eq!(count_up(1.5, 0), Some(2));
        assert_eq!(count_up(0.0, 5), Some(0));
        assert_eq!(count_up(65536.0, 0), None);
        // A value far below the step still needs one step.
        assert_eq!(count_up(1e-300, -128), Some(1));
        let e = offset_exponent(100.0).unwrap();
        assert!(count_up(100.0, e).is_some() && count_up(100.0, e - 1).is_none());
        assert_eq!(offset_exponent(0.0), Some(EXP_MIN));
        assert_eq!(offset_exponent(1e300), None);
        assert_eq!(offset_exponent(f64::INFINITY), None);
    }

    #[test]
    fn integer_directions_are_close_and_axes_exact() {
        assert_eq!(integer_direction([1.0, 0.0]), Some((127, 0)));
        assert_eq!(unit_normal(127, 0), Some([1.0, 0.0]));
        assert_eq!(unit_normal(0, 0), None);
        for k in 0..360 {
            let t = f64::from(k).to_radians() + 0.001;
            let (a, b) = integer_direction([t.cos(), t.sin()]).unwrap();
            let n = unit_normal(a, b).unwrap();
            let angle = (n[1] * t.cos() - n[0] * t.sin()).asin().abs();
            assert!(angle <= 0.5 / 127.0 + 1e-12, "{k}°: {angle}");
            assert!((n[0].hypot(n[1]) - 1.0).abs() < 1e-15);
        }
    }
}
