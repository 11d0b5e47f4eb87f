//! Encoding, with the outward rounding of the f32 form (see the
//! [module documentation](super), "Outward rounding in f32").

use super::compact::CompactForm;
use super::layout::{FRAME_BYTES, MAGIC, Precision, VERSION, crc32};
use crate::planar::{Normals, Polygon};

/// A certified upper bound of `max_{x ∈ P} dᵀ(x − c̃)`, the support of
/// `polygon` in direction `d` about a new centre `c̃ = c − dc`:
/// `max dᵀ(x − c̃) = max dᵀ(x − c) + dᵀ(c − c̃)`, every rounding bounded.
///
/// # Soundness
/// Never below the true value: the support about `c` is certified
/// ([`Polygon::support`]), and the shift and the sum are padded by `4ε` of
/// their magnitudes (and a final step up), which dominates their rounding.
pub(super) fn shifted_support(polygon: &Polygon, d: [f64; 2], dc: [f64; 2]) -> f64 {
    let s = polygon.support_relative(d);
    if dc == [0.0, 0.0] {
        // Already centred there (e.g. a decoded message): no shift, no rounding.
        return s;
    }
    let shift = d[0] * dc[0] + d[1] * dc[1];
    let err = 4.0
        * f64::EPSILON
        * (s.abs() + (d[0] * dc[0]).abs() + (d[1] * dc[1]).abs() + dc[0].abs() + dc[1].abs());
    (s + shift + err).next_up()
}

/// The smallest f32 not below `v` (`+∞` beyond the range).
fn f32_up(v: f64) -> f32 {
    let f = v as f32;
    if f64::from(f) < v { f.next_up() } else { f }
}

/// Centre, normals and offsets in f32.
type F32Polygon = ([f32; 2], Vec<[f32; 2]>, Vec<f32>);

/// The outward-rounded f32 polygon (numbers as f32), or `None` if it cannot be
/// represented soundly.
fn round_f32(polygon: &Polygon) -> Option<F32Polygon> {
    let c = polygon.center();
    let c32 = [c[0] as f32, c[1] as f32];
    if !c32.iter().all(|v| v.is_finite()) {
        return None;
    }
    let c_t = [f64::from(c32[0]), f64::from(c32[1])];
    // c − c̃ (exact by Sterbenz' lemma in the normal range; bounded otherwise).
    let dc = [c[0] - c_t[0], c[1] - c_t[1]];
    let mut normals = Vec::with_capacity(polygon.sides());
    let mut offsets = Vec::with_capacity(polygon.sides());
    for n in polygon.normals() {
        let n32 = [n[0] as f32, n[1] as f32];
        let nt = [f64::from(n32[0]), f64::from(n32[1])];
        let o = shifted_support(polygon, nt, dc);
        let o32 = f32_up(o);
        if !o32.is_finite() {
            return None;
        }
        normals.push(n32);
        offsets.push(o32);
    }
    // The rounded polygon must itself be valid (bounded, non-empty).
    let check = Polygon::build(
        c_t,
        normals
            .iter()
            .map(|n| [f64::from(n[0]), f64::from(n[1])])
            .collect(),
        offsets.iter().map(|&o| f64::from(o)).collect(),
        Normals::Strict,
    );
    check.ok().map(|_| (c32, normals, offsets))
}

/// Encodes a polygon as a message (layout in the [module documentation](super)).
///
/// For the transmitted set of [RS, Alg. 1] the polygon has `2n − 2` sides and
/// the payload exactly `6n − 4` numbers. With [`Precision::F32`] the numbers
/// are rounded outward, so the decoded polygon contains `polygon`; its centre
/// is the f32-rounded centre, and the sender should adopt
/// `decode(&encode(p, F32))` as its `X^send` and `p̂`. If the f32 form cannot
/// hold the polygon soundly, the message is written in f64 (and says so).
/// [`Precision::Compact`] rounds outward the same way on a coarser grid
/// (module documentation, "The compact form") and falls back to f32, then
/// f64, when it cannot hold the polygon; a compact message carries no
/// checksum and must travel inside an authenticated frame.
///
/// # Soundness
/// `decode(&encode(p, prec))` contains `p` for every precision; for f64 it is `p`.
///
/// # Examples
/// ```
/// use ccg_reduce::message::{Precision, decode, encode, message_bytes};
/// use ccg_reduce::planar::Polygon;
/// let hexagon = Polygon::new(
///     [10.0, -3.0],
///     (0..6).map(|k| { let a = k as f64 * std::f64::consts::PI / 3.0; [a.cos(), a.sin()] }).collect(),
///     vec![1.0; 6],
/// )
/// .unwrap();
/// let bytes = encode(&hexagon, Precision::F32);
/// assert_eq!(bytes.len(), message_bytes(4, Precision::F32)); // 90 bytes
/// let received = decode(&bytes).unwrap();
/// for v in hexagon.vertices() {
///     assert!(received.support([1.0, 0.0]) >= v[0]);
/// }
/// assert_eq!(decode(&encode(&hexagon, Precision::F64)).unwrap(), hexagon);
/// ```
pub fn encode(polygon: &Polygon, precision: Precision) -> Vec<u8> {
    if precision == Precision::Compact
        && let Some(form) = CompactForm::round(polygon)
    {
        return form.write();
    }
    let m = polygon.sides();
    let rounded = match precision {
        Precision::F32 | Precision::Compact => round_f32(polygon),
        Precision::F64 => None,
    };
    let w = if rounded.is_some() { 4 } else { 8 };
    let mut out = Vec::with_capacity(FRAME_BYTES + (3 * m + 2) * w);
    out.push(MAGIC);
    out.push(VERSION);
    out.push(w as u8);
    out.push(0);
    // Polygon guarantees m ≤ MAX_SIDES = u16::MAX.
    out.extend_from_slice(&(m.min(u16::MAX as usize) as u16).to_le_bytes());
    match rounded {
        Some((c, normals, offsets)) => {
            for v in c.iter().chain(normals.iter().flatten()).chain(&offsets) {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        None => {
            let c = polygon.center();
            for v in c
                .iter()
                .chain(polygon.normals().iter().flatten())
                .chain(polygon.offsets())
            {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_up_rounds_up() {
        let v = 0.1_f64;
        let f = f32_up(v);
        assert!(f64::from(f) >= v);
        assert!(f64::from(f.next_down()) < v);
        assert_eq!(f32_up(1.5), 1.5);
    }
}
