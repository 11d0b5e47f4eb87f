//! Point markers: their shapes and how one is drawn, shared by the set
//! figures (vehicles, the fire) and the legend that explains them.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{PlotError, Rgb, backend_err};

/// Shape of a point marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerShape {
    /// Filled disc (e.g. current vehicle positions).
    Circle,
    /// Filled square.
    Square,
    /// Filled upward triangle.
    Triangle,
    /// Filled diamond.
    Diamond,
    /// Filled five-pointed star (e.g. the fire source).
    Star,
    /// Diagonal cross (e.g. true positions).
    Cross,
}

/// Draw a marker glyph centred at `c` (pixels of `area`) with half size `r`.
pub(crate) fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    shape: MarkerShape,
    color: Rgb,
    c: (i32, i32),
    r: i32,
) -> Result<(), PlotError> {
    let col = color.to_plotters();
    let fill = col.filled();
    let edge = BLACK.stroke_width(1);
    let (x, y) = c;
    let poly = |pts: Vec<(i32, i32)>| -> Result<(), PlotError> {
        let mut closed = pts.clone();
        closed.push(pts[0]);
        area.draw(&Polygon::new(pts, fill)).map_err(backend_err)?;
        area.draw(&PathElement::new(closed, edge))
            .map_err(backend_err)
    };
    match shape {
        MarkerShape::Circle => {
            area.draw(&Circle::new(c, r, fill)).map_err(backend_err)?;
            area.draw(&Circle::new(c, r, edge)).map_err(backend_err)
        }
        MarkerShape::Square => poly(vec![
            (x - r, y - r),
            (x + r, y - r),
            (x + r, y + r),
            (x - r, y + r),
        ]),
        MarkerShape::Diamond => {
            let d = r + r / 3;
            poly(vec![(x, y - d), (x + d, y), (x, y + d), (x - d, y)])
        }
        MarkerShape::Triangle => {
            let h = r + r / 3;
            poly(vec![(x, y - h), (x + h, y + r), (x - h, y + r)])
        }
        MarkerShape::Star => {
            let outer = f64::from(r) * 1.6;
            let inner = outer * 0.42;
            let pts = (0..10)
                .map(|k| {
                    let rad = if k % 2 == 0 { outer } else { inner };
                    let a = std::f64::consts::FRAC_PI_2 + f64::from(k) * std::f64::consts::PI / 5.0;
                    (
                        x + (rad * a.cos()).round() as i32,
                        y - (rad * a.sin()).round() as i32,
                    )
                })
                .collect();
            poly(pts)
        }
        MarkerShape::Cross => {
            let s = col.stroke_width(2);
            area.draw(&PathElement::new(vec![(x - r, y - r), (x + r, y + r)], s))
                .map_err(backend_err)?;
            area.draw(&PathElement::new(vec![(x - r, y + r), (x + r, y - r)], s))
                .map_err(backend_err)
        }
    }
}
