//! Legend box drawing and placement ("best" corner = the one covering the
//! least data, like matplotlib's `loc="best"`), plus the marker glyphs the
//! legend shares with [`super::SetFigure`].

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::marker::{MarkerShape, draw_marker};
use super::{PlotError, Rgb, backend_err, style};

/// Where a figure's legend box is drawn, inside the plotting area.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LegendPosition {
    /// The first corner (upper right, upper left, lower left, lower right)
    /// where the box covers no data; [`LegendPosition::Outside`] if every
    /// corner would cover some.
    #[default]
    Best,
    /// Upper-right corner.
    UpperRight,
    /// Upper-left corner.
    UpperLeft,
    /// Lower-left corner.
    LowerLeft,
    /// Lower-right corner.
    LowerRight,
    /// Right of the plotting area (which is narrowed to make room).
    Outside,
    /// No legend.
    Hidden,
}

/// The small glyph left of a legend label.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Symbol {
    /// A filled, outlined rectangle (set polygons).
    Fill { color: Rgb, alpha: f64 },
    /// A horizontal line (trajectories, curves).
    Line { color: Rgb, width: u32 },
    /// A line over a light band (curve with certified bounds).
    LineBand { color: Rgb, width: u32, alpha: f64 },
    /// A marker glyph.
    Marker { shape: MarkerShape, color: Rgb },
}

/// One legend row.
#[derive(Clone, Debug)]
pub(crate) struct Entry {
    pub label: String,
    pub symbol: Symbol,
}

/// Push `entry` unless an entry with the same label exists (several sets
/// drawn with one label, e.g. one CCG per vehicle, get one row).
pub(crate) fn push_unique(entries: &mut Vec<Entry>, entry: Entry) {
    if !entries.iter().any(|e| e.label == entry.label) {
        entries.push(entry);
    }
}

/// Drawn data in absolute backend pixels, used to score legend positions.
#[derive(Default, Debug)]
pub(crate) struct Obstacles {
    /// Filled regions (even-odd rule).
    pub polygons: Vec<Vec<(f64, f64)>>,
    /// Polylines with their half width.
    pub lines: Vec<(Vec<(f64, f64)>, f64)>,
    /// Points with their radius.
    pub points: Vec<((f64, f64), f64)>,
}

impl Obstacles {
    /// Number of sample points (a grid with `step` px spacing) inside the
    /// rectangle `[x0, x1] × [y0, y1]` that touch some drawn data.
    fn covered_samples(&self, x0: f64, y0: f64, x1: f64, y1: f64, step: f64) -> usize {
        const TOL: f64 = 3.0;
        let overlaps = |bb: (f64, f64, f64, f64)| {
            bb.0 <= x1 + TOL && bb.2 >= x0 - TOL && bb.1 <= y1 + TOL && bb.3 >= y0 - TOL
        };
        let polys: Vec<&Vec<(f64, f64)>> =
            self.polygons.iter().filter(|p| overlaps(bbox(p))).collect();
        let lines: Vec<(&Vec<(f64, f64)>, f64)> = self
            .lines
            .iter()
            .filter(|(l, w)| {
                let b = bbox(l);
                overlaps((b.0 - w, b.1 - w, b.2 + w, b.3 + w))
            })
            .map(|(l, w)| (l, *w))
            .collect();
        let points: Vec<&((f64, f64), f64)> = self
            .points
            .iter()
            .filter(|((x, y), r)| overlaps((x - r, y - r, x + r, y + r)))
            .collect();
        let mut count = 0;
        let mut y = y0;
        while y <= y1 {
            let mut x = x0;
            while x <= x1 {
                let p = (x, y);
                let hit = polys
                    .iter()
                    .any(|poly| point_in_polygon(p, poly) || near_polyline(p, poly, TOL, true))
                    || lines
                        .iter()
                        .any(|(l, w)| near_polyline(p, l, w + TOL, false))
                    || points
                        .iter()
                        .any(|((cx, cy), r)| (cx - x).hypot(cy - y) <= r + TOL);
                if hit {
                    count += 1;
                }
                x += step;
            }
            y += step;
        }
        count
    }
}

fn bbox(pts: &[(f64, f64)]) -> (f64, f64, f64, f64) {
    pts.iter().fold(
        (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ),
        |b, &(x, y)| (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y)),
    )
}

fn point_in_polygon((x, y): (f64, f64), poly: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let mut j = n - 1;
    for i in 0..n {
        let (xi, yi) = poly[i];
        let (xj, yj) = poly[j];
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            inside = !inside;
        }
        j = i;
    }
    inside
}

fn near_polyline(p: (f64, f64), pts: &[(f64, f64)], tol: f64, closed: bool) -> bool {
    let seg_dist = |a: (f64, f64), b: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
    };
    match pts {
        [] => false,
        [a] => seg_dist(*a, *a) <= tol,
        _ => {
            pts.windows(2).any(|w| seg_dist(w[0], w[1]) <= tol)
                || (closed && seg_dist(pts[pts.len() - 1], pts[0]) <= tol)
        }
    }
}

/// Inner padding, symbol width and symbol–text gap of the legend box, px.
const PAD: i32 = 8;
const SYM_W: i32 = 30;
const GAP: i32 = 8;
/// Distance between the legend box and the plotting-area border, px.
pub(crate) const INSET: i32 = 10;

/// A measured legend box (size only; the origin is chosen by [`place`]).
pub(crate) struct LegendBox {
    pub w: i32,
    pub h: i32,
    row_h: i32,
    font: TextStyle<'static>,
}

/// Measure the legend box for `entries`; `None` when nothing is to be drawn.
pub(crate) fn measure<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    pos: LegendPosition,
) -> Result<Option<LegendBox>, PlotError> {
    if entries.is_empty() || pos == LegendPosition::Hidden {
        return Ok(None);
    }
    let font = TextStyle::from((style::FONT_FAMILY, style::LEGEND_FONT).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let mut text_w = 0i32;
    let mut text_h = 0i32;
    for e in entries {
        let (w, h) = area
            .estimate_text_size(&e.label, &font)
            .map_err(backend_err)?;
        text_w = text_w.max(w as i32);
        text_h = text_h.max(h as i32);
    }
    let row_h = text_h.max(14) + 8;
    let n = entries.len() as i32;
    Ok(Some(LegendBox {
        w: PAD + SYM_W + GAP + text_w + PAD,
        h: PAD + n * row_h + PAD - 4,
        row_h,
        font,
    }))
}

/// Where a measured legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Placement {
    /// Upper-left corner of the box in absolute backend pixels.
    Inside((i32, i32)),
    /// Right of the plotting area (the chart must be rebuilt narrower).
    Outside,
}

/// Choose the box origin inside the plotting area `plot` (absolute pixel
/// ranges). [`LegendPosition::Best`] takes the corner covering the least
/// data, or [`Placement::Outside`] when every corner covers some.
pub(crate) fn place(
    pos: LegendPosition,
    b: &LegendBox,
    plot: &(std::ops::Range<i32>, std::ops::Range<i32>),
    obstacles: &Obstacles,
) -> Placement {
    let (xr, yr) = plot;
    let corner = |p: LegendPosition| -> (i32, i32) {
        let left = xr.start + INSET;
        let right = xr.end - INSET - b.w;
        let top = yr.start + INSET;
        let bottom = yr.end - INSET - b.h;
        match p {
            LegendPosition::UpperLeft => (left, top),
            LegendPosition::LowerLeft => (left, bottom),
            LegendPosition::LowerRight => (right, bottom),
            _ => (right, top),
        }
    };
    match pos {
        LegendPosition::Best => {
            let order = [
                LegendPosition::UpperRight,
                LegendPosition::UpperLeft,
                LegendPosition::LowerLeft,
                LegendPosition::LowerRight,
            ];
            for p in order {
                let (x, y) = corner(p);
                let (x, y) = (f64::from(x), f64::from(y));
                let (x1, y1) = (x + f64::from(b.w), y + f64::from(b.h));
                if obstacles.covered_samples(x, y, x1, y1, 5.0) == 0 {
                    return Placement::Inside(corner(p));
                }
            }
            Placement::Outside
        }
        LegendPosition::Outside => Placement::Outside,
        p => Placement::Inside(corner(p)),
    }
}

/// Origin of an outside legend: right of the plotting area, top-aligned.
pub(crate) fn outside_origin(plot: &(std::ops::Range<i32>, std::ops::Range<i32>)) -> (i32, i32) {
    (plot.0.end + INSET + 4, plot.1.start)
}

/// Extra right margin a chart needs for an outside legend box.
pub(crate) fn outside_margin(b: &LegendBox) -> u32 {
    (b.w + INSET + 8).max(0) as u32
}

/// Draw the legend box `b` for `entries` with its upper-left corner at
/// `origin` (pixels of `root`, an unshifted full-image area).
pub(crate) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    b: &LegendBox,
    entries: &[Entry],
    origin: (i32, i32),
) -> Result<(), PlotError> {
    let (x0, y0) = origin;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + b.w, y0 + b.h)],
        WHITE.mix(0.88).filled(),
    ))
    .map_err(backend_err)?;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + b.w, y0 + b.h)],
        RGBColor(150, 150, 150).stroke_width(1),
    ))
    .map_err(backend_err)?;

    for (i, e) in entries.iter().enumerate() {
        let cy = y0 + PAD + i as i32 * b.row_h + (b.row_h - 4) / 2;
        let sx0 = x0 + PAD;
        let sx1 = sx0 + SYM_W;
        match e.symbol {
            Symbol::Fill { color, alpha } => {
                let c = color.to_plotters();
                let r = [(sx0 + 2, cy - 6), (sx1 - 2, cy + 6)];
                root.draw(&Rectangle::new(r, c.mix(alpha).filled()))
                    .map_err(backend_err)?;
                root.draw(&Rectangle::new(r, c.stroke_width(style::OUTLINE_WIDTH)))
                    .map_err(backend_err)?;
            }
            Symbol::Line { color, width } => {
                root.draw(&PathElement::new(
                    vec![(sx0, cy), (sx1, cy)],
                    color.to_plotters().stroke_width(width),
                ))
                .map_err(backend_err)?;
            }
            Symbol::LineBand {
                color,
                width,
                alpha,
            } => {
                let c = color.to_plotters();
                root.draw(&Rectangle::new(
                    [(sx0, cy - 6), (sx1, cy + 7)],
                    c.mix(alpha).filled(),
                ))
                .map_err(backend_err)?;
                root.draw(&PathElement::new(
                    vec![(sx0, cy - 6), (sx1, cy - 6)],
                    c.stroke_width(width),
                ))
                .map_err(backend_err)?;
            }
            Symbol::Marker { shape, color } => {
                draw_marker(
                    root,
                    shape,
                    color,
                    ((sx0 + sx1) / 2, cy),
                    style::MARKER_SIZE as i32,
                )?;
            }
        }
        root.draw_text(&e.label, &b.font, (sx1 + GAP, cy))
            .map_err(backend_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_helpers() {
        let sq = vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)];
        assert!(point_in_polygon((5.0, 5.0), &sq));
        assert!(!point_in_polygon((15.0, 5.0), &sq));
        assert!(near_polyline((5.0, 11.0), &sq, 2.0, true));
        assert!(near_polyline((-1.0, 5.0), &sq, 2.0, true));
        assert!(!near_polyline((-1.0, 5.0), &sq, 2.0, false));
        let obs = Obstacles {
            polygons: vec![sq],
            ..Default::default()
        };
        assert_eq!(obs.covered_samples(100.0, 100.0, 120.0, 120.0, 5.0), 0);
        assert!(obs.covered_samples(0.0, 0.0, 20.0, 20.0, 5.0) > 0);
    }
}
