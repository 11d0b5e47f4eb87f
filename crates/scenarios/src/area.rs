//! Certified area bounds of a planar set that also return the support
//! samples, so the set figure (Fig. 5 / Fig. 9) reuses them as its outer
//! polygon instead of paying for a second round of support queries.
//!
//! The refinement is the one of `Ccg::area_bounds` (ccg-core): start from 8
//! uniform directions, then bisect the angular gaps whose *gap triangle*
//! (the outer vertex against the inner chord) is largest, until
//! `(outer − inner) ≤ rel_gap · outer` or `max_directions` is reached.
//! `outer` is the area of the polygon cut by certified support lines (a
//! guaranteed upper bound); `inner` the area of the convex hull of the
//! support points (a lower bound up to the solver's feasibility tolerance).

use std::f64::consts::PI;

use ccg_core::{Ccg, CcgError, PlanarSampler, SupportSample, outer_vertices, polygon_area};

use crate::run::AreaSample;

/// Smallest angular gap still bisected (closer support lines make the outer
/// vertex ill-conditioned).
const MIN_BISECT_ANGLE: f64 = 1e-6;

/// Area of the gap triangle between samples `s` and `t`.
fn gap(s: &SupportSample, t: &SupportSample) -> f64 {
    let v = outer_vertices(&[s.clone(), t.clone()])[0];
    let (p, q) = (s.point, t.point);
    0.5 * ((q[0] - p[0]) * (v[1] - p[1]) - (v[0] - p[0]) * (q[1] - p[1])).abs()
}

/// Area bounds of the planar `set` and the sorted support samples behind
/// them (their [`outer_vertices`] are an outer polygon of the set).
///
/// # Errors
/// As [`PlanarSampler::sample`] (not planar, empty or unbounded set);
/// [`CcgError::InvalidArgument`] for a gap outside `(0, 1)`.
pub fn area_with_samples(
    set: &Ccg,
    rel_gap: f64,
    max_directions: usize,
) -> Result<(AreaSample, Vec<SupportSample>), CcgError> {
    if !(rel_gap.is_finite() && rel_gap > 0.0 && rel_gap < 1.0) {
        return Err(CcgError::InvalidArgument {
            op: "area_with_samples",
            reason: format!("relative gap must be in (0, 1), got {rel_gap}"),
        });
    }
    let max_directions = max_directions.max(8);
    let mut sampler = PlanarSampler::new(set)?;
    let mut samples = sampler.uniform(8, 0.0)?;
    loop {
        let inner = polygon_area(&samples.iter().map(|s| s.point).collect::<Vec<_>>());
        let outer = polygon_area(&outer_vertices(&samples));
        let bounds = AreaSample {
            inner,
            outer,
            directions: samples.len(),
        };
        if outer - inner <= rel_gap * outer || samples.len() >= max_directions {
            return Ok((bounds, samples));
        }
        let n = samples.len();
        let mut gaps: Vec<(f64, usize)> = (0..n)
            .map(|k| (gap(&samples[k], &samples[(k + 1) % n]), k))
            .collect();
        gaps.sort_by(|a, b| b.0.total_cmp(&a.0));
        let budget = (max_directions - n).min(n.div_ceil(4)).max(1);
        let target = (outer - inner) / n as f64;
        let mut new = Vec::new();
        for &(g, k) in &gaps {
            if new.len() >= budget || (g < 0.25 * target && !new.is_empty()) {
                break;
            }
            let a = samples[k].angle;
            let mut b = samples[(k + 1) % n].angle;
            if b <= a {
                b += 2.0 * PI;
            }
            if b - a < MIN_BISECT_ANGLE {
                continue;
            }
            new.push(sampler.sample(0.5 * (a + b))?);
        }
        if new.is_empty() {
            return Ok((bounds, samples));
        }
        for mut s in new {
            s.angle = s.angle.rem_euclid(2.0 * PI);
            samples.push(s);
        }
        samples.sort_by(|a, b| a.angle.total_cmp(&b.angle));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_area_is_bracketed_and_polygon_contains_it() {
        let disc = Ccg::ball_l2(&[1.0, -2.0], 1.0).unwrap();
        let (a, samples) = area_with_samples(&disc, 1e-3, 512).unwrap();
        assert!(a.inner <= PI && PI <= a.outer, "{a:?}");
        assert!((a.outer - a.inner) <= 1e-3 * a.outer);
        assert_eq!(a.directions, samples.len());
        let poly = outer_vertices(&samples);
        assert!((polygon_area(&poly) - a.outer).abs() < 1e-12);
        // Every vertex lies outside (or on) the disc.
        for v in poly {
            assert!((v[0] - 1.0).hypot(v[1] + 2.0) >= 1.0 - 1e-9);
        }
    }

    #[test]
    fn agrees_with_ccg_core() {
        let bx = Ccg::interval(&[0.0, 0.0], &[2.0, 0.5]).unwrap();
        let (a, _) = area_with_samples(&bx, 1e-2, 64).unwrap();
        let b = bx.area_bounds(1e-2, 64).unwrap();
        assert!((a.outer - b.outer).abs() < 1e-9 && (a.inner - b.inner).abs() < 1e-9);
        assert!((a.outer - 1.0).abs() < 1e-6);
        assert!(area_with_samples(&bx, 0.0, 8).is_err());
    }
}
