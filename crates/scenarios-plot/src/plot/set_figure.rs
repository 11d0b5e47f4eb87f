//! [`SetFigure`]: planar sets, trajectories and markers on equal axes.

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::legend::{self, Entry, LegendPosition, Obstacles, Placement, Symbol};
use super::marker::{MarkerShape, draw_marker};
use super::{Chart, PlotError, Render, Rgb, backend_err, check_finite, format_tick, style};

/// One drawing layer; layers are drawn in insertion order.
#[derive(Clone, Debug)]
enum Layer {
    Polygon {
        vertices: Vec<[f64; 2]>,
        color: Rgb,
        fill_alpha: f64,
        width: u32,
        label: Option<String>,
    },
    Polyline {
        points: Vec<[f64; 2]>,
        color: Rgb,
        width: u32,
        label: Option<String>,
    },
    Markers {
        points: Vec<[f64; 2]>,
        shape: MarkerShape,
        color: Rgb,
        label: Option<String>,
    },
    Text {
        at: [f64; 2],
        text: String,
        color: Rgb,
    },
}

impl Layer {
    fn points(&self) -> &[[f64; 2]] {
        match self {
            Layer::Polygon { vertices, .. } => vertices,
            Layer::Polyline { points, .. } | Layer::Markers { points, .. } => points,
            Layer::Text { at, .. } => std::slice::from_ref(at),
        }
    }

    fn describe(&self, index: usize) -> String {
        let (kind, label) = match self {
            Layer::Polygon { label, .. } => ("polygon", label.as_deref()),
            Layer::Polyline { label, .. } => ("polyline", label.as_deref()),
            Layer::Markers { label, .. } => ("markers", label.as_deref()),
            Layer::Text { text, .. } => ("text", Some(text.as_str())),
        };
        match label {
            Some(l) => format!("{kind} layer {index} ({l:?})"),
            None => format!("{kind} layer {index}"),
        }
    }
}

/// A figure of sets in the plane with an **equal axis scale** (1 m spans the
/// same number of pixels on both axes), as in the paper's Figs. 1–3, 5 and 9.
///
/// Layers (filled polygons, polylines, markers, text) are drawn in the order
/// they are added; the axis ranges are the padded bounding box of all layers,
/// widened on one axis to match the pixel aspect ratio. Layers with the same
/// legend label share one legend row, so one label can be used for the sets
/// of every vehicle.
#[derive(Clone, Debug)]
pub struct SetFigure {
    title: String,
    x_label: String,
    y_label: String,
    layers: Vec<Layer>,
    size: (u32, u32),
    legend: LegendPosition,
    padding: f64,
}

impl SetFigure {
    /// An empty figure titled `title`, axes `"x [m]"` and `"y [m]"`,
    /// [`style::FIGURE_SIZE`] pixels, legend at the best corner.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: "x [m]".into(),
            y_label: "y [m]".into(),
            layers: Vec::new(),
            size: style::FIGURE_SIZE,
            legend: LegendPosition::Best,
            padding: 0.06,
        }
    }

    /// Set the axis descriptions (include the unit, e.g. `"x [m]"`).
    pub fn axis_labels(&mut self, x: impl Into<String>, y: impl Into<String>) -> &mut Self {
        self.x_label = x.into();
        self.y_label = y.into();
        self
    }

    /// Set the image size in pixels (both outputs).
    pub fn size(&mut self, width: u32, height: u32) -> &mut Self {
        self.size = (width, height);
        self
    }

    /// Set where the legend goes ([`LegendPosition::Hidden`] for none).
    pub fn legend(&mut self, position: LegendPosition) -> &mut Self {
        self.legend = position;
        self
    }

    /// Set the margin around the data as a fraction of the larger data span
    /// (default 0.06), applied on all four sides before equalising the scale.
    pub fn padding(&mut self, fraction: f64) -> &mut Self {
        self.padding = fraction;
        self
    }

    /// Add a filled polygon (closed implicitly; convex or not) with
    /// [`style::FILL_ALPHA`] fill and an opaque [`style::OUTLINE_WIDTH`]
    /// outline in `color`.
    pub fn polygon(
        &mut self,
        vertices: Vec<[f64; 2]>,
        color: Rgb,
        label: Option<&str>,
    ) -> &mut Self {
        self.polygon_styled(
            vertices,
            color,
            style::FILL_ALPHA,
            style::OUTLINE_WIDTH,
            label,
        )
    }

    /// Add a polygon with explicit fill opacity (`0.0` = outline only) and
    /// outline width in pixels (`0` = no outline).
    pub fn polygon_styled(
        &mut self,
        vertices: Vec<[f64; 2]>,
        color: Rgb,
        fill_alpha: f64,
        outline_width: u32,
        label: Option<&str>,
    ) -> &mut Self {
        self.layers.push(Layer::Polygon {
            vertices,
            color,
            fill_alpha,
            width: outline_width,
            label: label.map(str::to_owned),
        });
        self
    }

    /// Add an open polyline (e.g. a trajectory) of width
    /// [`style::TRAJECTORY_WIDTH`].
    pub fn polyline(
        &mut self,
        points: Vec<[f64; 2]>,
        color: Rgb,
        label: Option<&str>,
    ) -> &mut Self {
        self.layers.push(Layer::Polyline {
            points,
            color,
            width: style::TRAJECTORY_WIDTH,
            label: label.map(str::to_owned),
        });
        self
    }

    /// Add one marker (e.g. a vehicle position or the fire source).
    pub fn marker(
        &mut self,
        at: [f64; 2],
        shape: MarkerShape,
        color: Rgb,
        label: Option<&str>,
    ) -> &mut Self {
        self.markers(vec![at], shape, color, label)
    }

    /// Add several markers sharing one style and one legend row.
    pub fn markers(
        &mut self,
        points: Vec<[f64; 2]>,
        shape: MarkerShape,
        color: Rgb,
        label: Option<&str>,
    ) -> &mut Self {
        self.layers.push(Layer::Markers {
            points,
            shape,
            color,
            label: label.map(str::to_owned),
        });
        self
    }

    /// Add a text annotation with its lower-left corner slightly up-right
    /// of `at` (e.g. the point numbers 1–4 of Fig. 1, or vehicle names).
    pub fn text(&mut self, at: [f64; 2], text: impl Into<String>, color: Rgb) -> &mut Self {
        self.layers.push(Layer::Text {
            at,
            text: text.into(),
            color,
        });
        self
    }

    /// Write `<stem>.svg` and `<stem>.png`, creating the parent directory if
    /// needed, and return both paths.
    ///
    /// # Errors
    /// [`PlotError::Empty`] if there is no layer or a layer has no points,
    /// [`PlotError::NonFinite`] on NaN/infinite coordinates,
    /// [`PlotError::InvalidData`] on an unusable size or padding, and
    /// [`PlotError::Io`] / [`PlotError::Backend`] if writing fails.
    pub fn write_svg_png(&self, path_stem: &Path) -> Result<(PathBuf, PathBuf), PlotError> {
        super::write_both(self, path_stem)
    }

    fn data_bounds(&self) -> Bounds {
        Bounds::from_points(self.layers.iter().flat_map(|l| l.points().iter().copied()))
    }

    fn legend_entries(&self) -> Vec<Entry> {
        let mut entries = Vec::new();
        for layer in &self.layers {
            let (label, symbol) = match layer {
                Layer::Polygon {
                    color,
                    fill_alpha,
                    label,
                    ..
                } => (
                    label,
                    Symbol::Fill {
                        color: *color,
                        alpha: *fill_alpha,
                    },
                ),
                Layer::Polyline {
                    color,
                    width,
                    label,
                    ..
                } => (
                    label,
                    Symbol::Line {
                        color: *color,
                        width: *width,
                    },
                ),
                Layer::Markers {
                    shape,
                    color,
                    label,
                    ..
                } => (
                    label,
                    Symbol::Marker {
                        shape: *shape,
                        color: *color,
                    },
                ),
                Layer::Text { .. } => continue,
            };
            if let Some(label) = label {
                legend::push_unique(
                    &mut entries,
                    Entry {
                        label: label.clone(),
                        symbol,
                    },
                );
            }
        }
        entries
    }
}

impl Render for SetFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn validate(&self) -> Result<(), PlotError> {
        if self.size.0 < 200 || self.size.1 < 150 {
            return Err(PlotError::InvalidData(format!(
                "figure size {:?} is too small (at least 200×150 px)",
                self.size
            )));
        }
        if !(self.padding.is_finite() && (0.0..=1.0).contains(&self.padding)) {
            return Err(PlotError::InvalidData(format!(
                "padding {} is not in [0, 1]",
                self.padding
            )));
        }
        if !self.layers.iter().any(|l| !matches!(l, Layer::Text { .. })) {
            return Err(PlotError::Empty(format!(
                "set figure {:?} has no polygon, polyline or marker layer",
                self.title
            )));
        }
        for (i, layer) in self.layers.iter().enumerate() {
            let pts = layer.points();
            if pts.is_empty() {
                return Err(PlotError::Empty(format!(
                    "{} has no points",
                    layer.describe(i)
                )));
            }
            check_finite(&layer.describe(i), pts.iter().flatten().copied())?;
            if let Layer::Polygon { fill_alpha, .. } = layer
                && !(0.0..=1.0).contains(fill_alpha)
            {
                return Err(PlotError::InvalidData(format!(
                    "{}: fill alpha {fill_alpha} is not in [0, 1]",
                    layer.describe(i)
                )));
            }
        }
        Ok(())
    }

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(backend_err)?;
        let title_font = (style::FONT_FAMILY, style::TITLE_FONT).into_font();
        let area = root
            .margin(8, 0, 0, 0)
            .titled(&self.title, title_font)
            .map_err(backend_err)?;
        let entries = self.legend_entries();
        let lbox = legend::measure(root, &entries, self.legend)?;

        let (mut chart, mut px) = self.build_chart(&area, 0)?;
        let mut placement = None;
        if let Some(b) = &lbox {
            let range = chart.plotting_area().get_pixel_range();
            let mut p = legend::place(self.legend, b, &range, &self.obstacles(&chart));
            if p == Placement::Outside {
                (chart, px) = self.build_chart(&area, legend::outside_margin(b))?;
                p = Placement::Inside(legend::outside_origin(
                    &chart.plotting_area().get_pixel_range(),
                ));
            }
            placement = Some(p);
        }

        let fmt = |v: &f64| format_tick(*v);
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_labels((px.0 / 80).max(3) as usize)
            .y_labels((px.1 / 80).max(3) as usize)
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .label_style((style::FONT_FAMILY, style::TICK_FONT))
            .axis_desc_style((style::FONT_FAMILY, style::LABEL_FONT))
            .bold_line_style(RGBColor(215, 215, 215))
            .max_light_lines(0)
            .draw()
            .map_err(backend_err)?;

        let pa = chart.plotting_area();
        let to_px = |p: &[f64; 2]| chart.backend_coord(&(p[0], p[1]));
        for layer in &self.layers {
            match layer {
                Layer::Polygon {
                    vertices,
                    color,
                    fill_alpha,
                    width,
                    ..
                } => {
                    let c = color.to_plotters();
                    let pts: Vec<(f64, f64)> = vertices.iter().map(|p| (p[0], p[1])).collect();
                    if *fill_alpha > 0.0 && pts.len() >= 3 {
                        pa.draw(&Polygon::new(pts.clone(), c.mix(*fill_alpha).filled()))
                            .map_err(backend_err)?;
                    }
                    if *width > 0 {
                        let mut closed = pts.clone();
                        closed.push(pts[0]);
                        pa.draw(&PathElement::new(closed, c.stroke_width(*width)))
                            .map_err(backend_err)?;
                    }
                }
                Layer::Polyline {
                    points,
                    color,
                    width,
                    ..
                } => {
                    let pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1])).collect();
                    pa.draw(&PathElement::new(
                        pts,
                        color.to_plotters().stroke_width(*width),
                    ))
                    .map_err(backend_err)?;
                }
                Layer::Markers {
                    points,
                    shape,
                    color,
                    ..
                } => {
                    for p in points {
                        draw_marker(root, *shape, *color, to_px(p), style::MARKER_SIZE as i32)?;
                    }
                }
                Layer::Text { at, text, color } => {
                    let col = color.to_plotters();
                    let font =
                        TextStyle::from((style::FONT_FAMILY, style::LEGEND_FONT).into_font())
                            .color(&col)
                            .pos(Pos::new(HPos::Left, VPos::Bottom));
                    let (x, y) = to_px(at);
                    root.draw_text(text, &font, (x + 5, y - 3))
                        .map_err(backend_err)?;
                }
            }
        }
        if let (Some(b), Some(Placement::Inside(origin))) = (&lbox, placement) {
            legend::draw(root, b, &entries, origin)?;
        }
        Ok(())
    }
}

impl SetFigure {
    /// Build the chart on `area` with `extra_right` pixels reserved right of
    /// the plotting area, with equal-scale ranges for the resulting plotting
    /// area; returns the chart and the plotting-area size in pixels.
    fn build_chart<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        extra_right: u32,
    ) -> Result<(Chart<'a, DB>, (u32, u32)), PlotError> {
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(12)
            .margin_right(28 + extra_right)
            .x_label_area_size(55)
            .y_label_area_size(80);
        // Probe the plotting-area size (building draws nothing), then choose
        // equal-scale ranges for it.
        let probe = builder
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(backend_err)?;
        let (xr, yr) = probe.plotting_area().get_pixel_range();
        let px = (
            (xr.end - xr.start).max(1) as u32,
            (yr.end - yr.start).max(1) as u32,
        );
        let (xs, ys) = equal_aspect_ranges(self.data_bounds(), self.padding, px);
        let chart = builder.build_cartesian_2d(xs, ys).map_err(backend_err)?;
        Ok((chart, px))
    }

    /// The drawn data in absolute pixels of `chart`, for legend placement.
    fn obstacles<DB: DrawingBackend>(&self, chart: &Chart<'_, DB>) -> Obstacles {
        let abs = |p: &[f64; 2]| {
            let (x, y) = chart.backend_coord(&(p[0], p[1]));
            (f64::from(x), f64::from(y))
        };
        let mut o = Obstacles::default();
        for layer in &self.layers {
            match layer {
                Layer::Polygon { vertices, .. } => {
                    o.polygons.push(vertices.iter().map(abs).collect())
                }
                Layer::Polyline { points, width, .. } => o
                    .lines
                    .push((points.iter().map(abs).collect(), f64::from(*width) / 2.0)),
                Layer::Markers { points, .. } => o.points.extend(
                    points
                        .iter()
                        .map(|p| (abs(p), f64::from(style::MARKER_SIZE) * 1.6)),
                ),
                Layer::Text { at, .. } => {
                    let (x, y) = abs(at);
                    o.points.push(((x + 12.0, y - 10.0), 10.0));
                }
            }
        }
        o
    }
}

/// Axis-aligned bounding box of some points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bounds {
    pub x_min: f64,
    pub x_max: f64,
    pub y_min: f64,
    pub y_max: f64,
}

impl Bounds {
    /// Bounding box of `points`; an empty input gives the unit box at the
    /// origin (callers validate emptiness beforehand).
    pub(crate) fn from_points(points: impl IntoIterator<Item = [f64; 2]>) -> Self {
        let mut b = Bounds {
            x_min: f64::INFINITY,
            x_max: f64::NEG_INFINITY,
            y_min: f64::INFINITY,
            y_max: f64::NEG_INFINITY,
        };
        for [x, y] in points {
            b.x_min = b.x_min.min(x);
            b.x_max = b.x_max.max(x);
            b.y_min = b.y_min.min(y);
            b.y_max = b.y_max.max(y);
        }
        if b.x_min > b.x_max || b.y_min > b.y_max {
            return Bounds {
                x_min: 0.0,
                x_max: 1.0,
                y_min: 0.0,
                y_max: 1.0,
            };
        }
        b
    }
}

/// Axis ranges containing `bounds` padded by `pad_fraction` of the larger
/// data span on every side, with one range widened (about its centre) so that
/// both axes have the same data-units-per-pixel on a `pixels.0 × pixels.1`
/// plotting area. A zero-size box (a single point) gets a 1-unit span.
pub(crate) fn equal_aspect_ranges(
    bounds: Bounds,
    pad_fraction: f64,
    pixels: (u32, u32),
) -> (Range<f64>, Range<f64>) {
    let mut w = (bounds.x_max - bounds.x_min).max(0.0);
    let mut h = (bounds.y_max - bounds.y_min).max(0.0);
    if w.max(h) <= 0.0 {
        // A single point: a 1-unit square view (relative for far-away points).
        let s = 1.0_f64.max(bounds.x_max.abs().max(bounds.y_max.abs()) * 1e-3);
        (w, h) = (s, s);
    }
    let pad = pad_fraction * w.max(h);
    let (pw, ph) = (f64::from(pixels.0.max(1)), f64::from(pixels.1.max(1)));
    // Data units per pixel: the tighter axis decides (positive since w or h is).
    let scale = ((w + 2.0 * pad) / pw).max((h + 2.0 * pad) / ph);
    let (cx, cy) = (
        0.5 * (bounds.x_min + bounds.x_max),
        0.5 * (bounds.y_min + bounds.y_max),
    );
    let (hw, hh) = (0.5 * scale * pw, 0.5 * scale * ph);
    (cx - hw..cx + hw, cy - hh..cy + hh)
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{assert_figure_files, temp_dir};
    use super::*;

    fn upp(r: &Range<f64>, px: u32) -> f64 {
        (r.end - r.start) / f64::from(px)
    }

    #[test]
    fn equal_aspect_wide_box() {
        let b = Bounds {
            x_min: 0.0,
            x_max: 10.0,
            y_min: 0.0,
            y_max: 1.0,
        };
        let (xs, ys) = equal_aspect_ranges(b, 0.05, (700, 500));
        let (ux, uy) = (upp(&xs, 700), upp(&ys, 500));
        assert!((ux - uy).abs() <= 1e-12 * ux, "{ux} vs {uy}");
        // Contains the padded data, and the wide axis is the tight one.
        assert!(xs.start <= -0.5 + 1e-9 && xs.end >= 10.5 - 1e-9);
        assert!((xs.end - xs.start - 11.0).abs() < 1e-9);
        assert!(ys.start < 0.0 && ys.end > 1.0);
        assert!(((ys.start + ys.end) / 2.0 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn equal_aspect_tall_box_and_point() {
        let b = Bounds {
            x_min: -1.0,
            x_max: 1.0,
            y_min: -50.0,
            y_max: 50.0,
        };
        let (xs, ys) = equal_aspect_ranges(b, 0.0, (800, 400));
        assert!((upp(&xs, 800) - upp(&ys, 400)).abs() < 1e-12);
        assert!((ys.end - ys.start - 100.0).abs() < 1e-9);

        let p = Bounds::from_points([[3.0, 4.0]]);
        let (xs, ys) = equal_aspect_ranges(p, 0.1, (300, 300));
        assert!(xs.end > xs.start && ys.end > ys.start);
        assert!(xs.contains(&3.0) && ys.contains(&4.0));
    }

    /// An annular sector (non-convex) as in Fig. 1.
    fn sector(r0: f64, r1: f64, a0: f64, a1: f64) -> Vec<[f64; 2]> {
        let n = 40;
        let arc = |r: f64| {
            (0..=n).map(move |i| {
                let a = a0 + (a1 - a0) * f64::from(i) / f64::from(n);
                [r * a.cos(), r * a.sin()]
            })
        };
        let mut v: Vec<[f64; 2]> = arc(r1).collect();
        let inner: Vec<[f64; 2]> = arc(r0).collect();
        v.extend(inner.into_iter().rev());
        v
    }

    #[test]
    fn writes_set_figure() {
        let dir = temp_dir("set");
        let mut fig = SetFigure::new("Results of the observer at iteration k = 40");
        let cz = vec![[1.0, 1.0], [6.0, 0.5], [7.0, 4.0], [2.0, 5.0]];
        let ccg = vec![[2.0, 1.5], [5.5, 1.2], [6.0, 3.5], [2.5, 4.2]];
        fig.polygon(cz, style::CZ, Some("CZ"))
            .polygon(ccg, style::CCG, Some("CCG"))
            .polygon(
                vec![[8.0, 8.0], [9.0, 8.0], [8.5, 9.0]],
                style::CCG,
                Some("CCG"),
            )
            .polygon_styled(
                sector(3.0, 4.0, 0.9, 1.5),
                style::EXACT,
                0.3,
                1,
                Some("measurement set"),
            )
            .polyline(
                (0..50)
                    .map(|k| {
                        let t = f64::from(k) / 10.0;
                        [t * 1.6, 0.3 * t * t]
                    })
                    .collect(),
                style::TRAJECTORY,
                Some("trajectory"),
            )
            .marker(
                [8.0, 7.5],
                MarkerShape::Circle,
                style::TRAJECTORY,
                Some("vehicle"),
            )
            .marker(
                [-1.0, 6.0],
                MarkerShape::Star,
                style::FIRE,
                Some("fire source"),
            )
            .text([8.0, 7.5], "2", style::TRAJECTORY);
        let (svg, png) = fig
            .write_svg_png(&dir.join("set_fig"))
            .expect("write set figure");
        assert_eq!(svg, dir.join("set_fig.svg"));
        assert_eq!(png, dir.join("set_fig.png"));
        assert_figure_files(
            &svg,
            &png,
            &[
                "CZ",
                "CCG",
                "measurement set",
                "trajectory",
                "vehicle",
                "fire source",
                "x [m]",
                "y [m]",
            ],
        );
        // One legend row per label even with two CCG polygons.
        assert_eq!(fig.legend_entries().len(), 6);
        let text = std::fs::read_to_string(&svg).expect("svg");
        let texts = super::super::test_util::svg_texts(&text);
        assert_eq!(texts.iter().filter(|t| *t == "CCG").count(), 1);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn rejects_empty_and_non_finite() {
        let dir = temp_dir("set-err");
        let stem = dir.join("bad");
        let fig = SetFigure::new("empty");
        assert!(matches!(fig.write_svg_png(&stem), Err(PlotError::Empty(_))));

        let mut fig = SetFigure::new("text only");
        fig.text([0.0, 0.0], "a", style::TRAJECTORY);
        assert!(matches!(fig.write_svg_png(&stem), Err(PlotError::Empty(_))));

        let mut fig = SetFigure::new("empty polygon");
        fig.polygon(vec![], style::CCG, Some("CCG"));
        assert!(matches!(fig.write_svg_png(&stem), Err(PlotError::Empty(_))));

        let mut fig = SetFigure::new("nan");
        fig.polygon(
            vec![[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]],
            style::CCG,
            None,
        );
        assert!(matches!(
            fig.write_svg_png(&stem),
            Err(PlotError::NonFinite(_))
        ));

        let mut fig = SetFigure::new("inf");
        fig.marker([f64::INFINITY, 0.0], MarkerShape::Cross, style::CZ, None);
        assert!(matches!(
            fig.write_svg_png(&stem),
            Err(PlotError::NonFinite(_))
        ));

        assert!(!dir.join("bad.svg").exists() && !dir.join("bad.png").exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn degenerate_sets_still_draw() {
        let dir = temp_dir("set-degenerate");
        let mut fig = SetFigure::new("point and segment");
        fig.polygon(vec![[1.0, 1.0]], style::CCG, Some("point"))
            .polygon(vec![[1.0, 1.0], [1.0, 1.0]], style::CZ, Some("segment"));
        let (svg, png) = fig.write_svg_png(&dir.join("deg")).expect("write");
        assert_figure_files(&svg, &png, &["point", "segment"]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
