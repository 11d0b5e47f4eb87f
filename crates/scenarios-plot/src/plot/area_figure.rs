//! [`AreaFigure`]: set area against time, with optional certified bounds.

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::legend::{self, Entry, LegendPosition, Obstacles, Placement, Symbol};
use super::{Chart, PlotError, Render, Rgb, backend_err, check_finite, format_tick, style};

/// Scale of the y axis of an [`AreaFigure`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum YScale {
    /// Logarithmic when every curve value is positive and max/min > 100,
    /// linear otherwise.
    #[default]
    Auto,
    /// Linear axis.
    Linear,
    /// Base-10 logarithmic axis (curve values must be positive; band lower
    /// bounds ≤ 0 are clipped to the bottom of the axis).
    Log,
}

/// One named curve, optionally with a band of certified bounds.
#[derive(Clone, Debug)]
struct Curve {
    label: String,
    color: Rgb,
    /// The drawn line (the upper bound when `band` is set).
    line: Vec<(f64, f64)>,
    /// `(t, lower, upper)` samples of the shaded band.
    band: Option<Vec<(f64, f64, f64)>>,
}

/// A time-series figure of set areas, as in the paper's Figs. 6–8 and 10–12:
/// x axis `"time [s]"`, y axis `"area [m²]"`, one line per estimator, optionally
/// a light band between certified lower and upper area bounds with the upper
/// bound drawn as the line.
#[derive(Clone, Debug)]
pub struct AreaFigure {
    title: String,
    x_label: String,
    y_label: String,
    curves: Vec<Curve>,
    scale: YScale,
    size: (u32, u32),
    legend: LegendPosition,
}

impl AreaFigure {
    /// An empty figure titled `title`, axes `"time [s]"` and `"area [m²]"`,
    /// automatic y scale, [`style::FIGURE_SIZE`] pixels.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: "time [s]".into(),
            y_label: "area [m²]".into(),
            curves: Vec::new(),
            scale: YScale::Auto,
            size: style::FIGURE_SIZE,
            legend: LegendPosition::Best,
        }
    }

    /// Set the axis descriptions (include the unit).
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

    /// Choose the y-axis scale (default [`YScale::Auto`]).
    pub fn y_scale(&mut self, scale: YScale) -> &mut Self {
        self.scale = scale;
        self
    }

    /// Add a curve of `(time, area)` samples, drawn as a line of width
    /// [`style::CURVE_WIDTH`].
    pub fn curve(&mut self, label: &str, color: Rgb, points: Vec<(f64, f64)>) -> &mut Self {
        self.curves.push(Curve {
            label: label.to_owned(),
            color,
            line: points,
            band: None,
        });
        self
    }

    /// Add a curve from certified `(time, lower, upper)` area bounds: the band
    /// between the bounds is shaded with [`style::BAND_ALPHA`] and the upper
    /// bound is drawn as the line.
    pub fn curve_with_bounds(
        &mut self,
        label: &str,
        color: Rgb,
        bounds: Vec<(f64, f64, f64)>,
    ) -> &mut Self {
        self.curves.push(Curve {
            label: label.to_owned(),
            color,
            line: bounds.iter().map(|&(t, _, hi)| (t, hi)).collect(),
            band: Some(bounds),
        });
        self
    }

    /// Whether the y axis will be logarithmic (resolves [`YScale::Auto`]).
    pub fn is_log_scale(&self) -> bool {
        match self.scale {
            YScale::Linear => false,
            YScale::Log => true,
            YScale::Auto => {
                let mut lo = f64::INFINITY;
                let mut hi = f64::NEG_INFINITY;
                for &(_, y) in self.curves.iter().flat_map(|c| c.line.iter()) {
                    lo = lo.min(y);
                    hi = hi.max(y);
                }
                lo > 0.0 && hi.is_finite() && hi / lo > 100.0
            }
        }
    }

    /// Write `<stem>.svg` and `<stem>.png`, creating the parent directory if
    /// needed, and return both paths.
    ///
    /// # Errors
    /// [`PlotError::Empty`] without curves or with an empty curve,
    /// [`PlotError::NonFinite`] on NaN/infinite samples,
    /// [`PlotError::InvalidData`] if a lower bound exceeds its upper bound or
    /// a logarithmic axis gets a non-positive curve value, and
    /// [`PlotError::Io`] / [`PlotError::Backend`] if writing fails.
    pub fn write_svg_png(&self, path_stem: &Path) -> Result<(PathBuf, PathBuf), PlotError> {
        super::write_both(self, path_stem)
    }

    /// `(x range, y range)` in plotted units (log10 of the area on a log axis).
    fn ranges(&self, log: bool) -> (Range<f64>, Range<f64>) {
        let mut t0 = f64::INFINITY;
        let mut t1 = f64::NEG_INFINITY;
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut note = |y: f64| {
            if !log || y > 0.0 {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        };
        for c in &self.curves {
            for &(t, y) in &c.line {
                t0 = t0.min(t);
                t1 = t1.max(t);
                note(y);
            }
            for &(t, l, u) in c.band.iter().flatten() {
                t0 = t0.min(t);
                t1 = t1.max(t);
                note(l);
                note(u);
            }
        }
        if t1 <= t0 {
            (t0, t1) = (t0 - 0.5, t0 + 0.5);
        }
        let ys = if log {
            let (mut a, mut b) = (lo.log10(), hi.log10());
            if b - a < 1e-9 {
                (a, b) = (a - 0.5, b + 0.5);
            }
            let pad = 0.04 * (b - a);
            a - pad..b + pad
        } else {
            let (mut a, mut b) = (lo, hi);
            if b - a <= 0.0 {
                let d = if a == 0.0 { 1.0 } else { 0.1 * a.abs() };
                (a, b) = (a - d, b + d);
            }
            let pad = 0.05 * (b - a);
            let a = if a >= 0.0 { 0.0 } else { a - pad };
            a..b + pad
        };
        (t0..t1, ys)
    }
}

/// `10` with a superscript exponent, e.g. `10⁻³`.
fn pow10_label(k: i64) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if k < 0 {
        s.push('⁻');
    }
    for d in k.unsigned_abs().to_string().bytes() {
        s.push(SUP[usize::from(d - b'0')]);
    }
    s
}

/// Tick label on a log axis whose plotted value is `v = log10(area)`.
fn log_tick(v: f64) -> String {
    let k = v.round();
    if (v - k).abs() < 1e-6 {
        pow10_label(k as i64)
    } else {
        format_tick(10f64.powf(v))
    }
}

impl Render for AreaFigure {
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
        if self.curves.is_empty() {
            return Err(PlotError::Empty(format!(
                "area figure {:?} has no curve",
                self.title
            )));
        }
        let log = self.is_log_scale();
        for c in &self.curves {
            let name = format!("curve {:?}", c.label);
            if c.line.is_empty() {
                return Err(PlotError::Empty(format!("{name} has no samples")));
            }
            check_finite(&name, c.line.iter().flat_map(|&(t, y)| [t, y]))?;
            for &(t, l, u) in c.band.iter().flatten() {
                check_finite(&name, [t, l, u])?;
                if l > u + 1e-9 * u.abs().max(1.0) {
                    return Err(PlotError::InvalidData(format!(
                        "{name}: lower bound {l} exceeds upper bound {u} at t = {t}"
                    )));
                }
            }
            if log && c.line.iter().any(|&(_, y)| y <= 0.0) {
                return Err(PlotError::InvalidData(format!(
                    "{name} has a non-positive value on a logarithmic axis"
                )));
            }
        }
        Ok(())
    }

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(backend_err)?;
        let log = self.is_log_scale();
        let (xs, ys) = self.ranges(log);
        let (bands, lines) = self.plotted(log, ys.start);

        let area = root
            .margin(8, 0, 0, 0)
            .titled(
                &self.title,
                (style::FONT_FAMILY, style::TITLE_FONT).into_font(),
            )
            .map_err(backend_err)?;
        let build = |extra_right: u32| -> Result<Chart<'_, DB>, PlotError> {
            ChartBuilder::on(&area)
                .margin(12)
                .margin_right(28 + extra_right)
                .x_label_area_size(55)
                .y_label_area_size(85)
                .build_cartesian_2d(xs.clone(), ys.clone())
                .map_err(backend_err)
        };
        let obstacles = |chart: &Chart<'_, DB>| {
            let abs = |p: &(f64, f64)| {
                let (x, y) = chart.backend_coord(p);
                (f64::from(x), f64::from(y))
            };
            let half = f64::from(style::CURVE_WIDTH) / 2.0;
            Obstacles {
                polygons: bands.iter().map(|b| b.iter().map(abs).collect()).collect(),
                lines: lines
                    .iter()
                    .map(|l| (l.iter().map(abs).collect(), half))
                    .collect(),
                points: Vec::new(),
            }
        };

        let entries = self.legend_entries();
        let lbox = legend::measure(root, &entries, self.legend)?;
        let mut chart = build(0)?;
        let mut placement = None;
        if let Some(b) = &lbox {
            let range = chart.plotting_area().get_pixel_range();
            let mut p = legend::place(self.legend, b, &range, &obstacles(&chart));
            if p == Placement::Outside {
                chart = build(legend::outside_margin(b))?;
                p = Placement::Inside(legend::outside_origin(
                    &chart.plotting_area().get_pixel_range(),
                ));
            }
            placement = Some(p);
        }

        self.draw_mesh(&mut chart, log, ys.end - ys.start)?;
        let pa = chart.plotting_area();
        if log && ys.end - ys.start <= 10.0 {
            minor_log_grid(pa, &xs, &ys)?;
        }
        self.draw_series(pa, &bands, &lines)?;
        if let (Some(b), Some(Placement::Inside(origin))) = (&lbox, placement) {
            legend::draw(root, b, &entries, origin)?;
        }
        Ok(())
    }
}

/// Points of a plotted polygon or line.
type Points = Vec<(f64, f64)>;

impl AreaFigure {
    /// The bands (closed polygons) and lines in plotted coordinates: `y`, or
    /// `log10 y` on a log axis, clipped to the bottom `y_bottom`.
    fn plotted(&self, log: bool, y_bottom: f64) -> (Vec<Points>, Vec<Points>) {
        // Plotted y: log10 of the area on a log axis, clipped to the bottom.
        let ty = |y: f64| match (log, y > 0.0) {
            (false, _) => y,
            (true, true) => y.log10().max(y_bottom),
            (true, false) => y_bottom,
        };
        let bands: Vec<Vec<(f64, f64)>> = self
            .curves
            .iter()
            .filter_map(|c| c.band.as_ref())
            .map(|band| {
                let mut poly: Vec<(f64, f64)> = band.iter().map(|&(t, _, u)| (t, ty(u))).collect();
                poly.extend(band.iter().rev().map(|&(t, l, _)| (t, ty(l))));
                poly
            })
            .collect();
        let lines: Vec<Vec<(f64, f64)>> = self
            .curves
            .iter()
            .map(|c| c.line.iter().map(|&(t, y)| (t, ty(y))).collect())
            .collect();
        (bands, lines)
    }

    /// Axes, labels and grid; on a log axis (`decades` tall) only the
    /// powers of ten are labelled when there are at least two.
    fn draw_mesh<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        log: bool,
        decades: f64,
    ) -> Result<(), PlotError> {
        let x_fmt = |v: &f64| format_tick(*v);
        let y_fmt_lin = |v: &f64| format_tick(*v);
        let y_fmt_log = |v: &f64| log_tick(*v);
        let grid = RGBColor(215, 215, 215);
        let light = RGBColor(240, 240, 240);
        {
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(self.x_label.as_str())
                .y_desc(self.y_label.as_str())
                .x_labels(10)
                .x_label_formatter(&x_fmt)
                .label_style((style::FONT_FAMILY, style::TICK_FONT))
                .axis_desc_style((style::FONT_FAMILY, style::LABEL_FONT))
                .bold_line_style(grid)
                .light_line_style(light)
                .max_light_lines(1);
            if log {
                // Integer key points only (10^k) when there are ≥ 2 decades.
                let n = if decades >= 2.0 {
                    decades.floor() as usize + 1
                } else {
                    6
                };
                mesh.y_labels(n.min(12))
                    .y_label_formatter(&y_fmt_log)
                    .y_max_light_lines(0);
            } else {
                mesh.y_labels(8).y_label_formatter(&y_fmt_lin);
            }
            mesh.draw().map_err(backend_err)?;
        }
        Ok(())
    }

    /// The bands, then every line on top of every band.
    fn draw_series<DB: DrawingBackend>(
        &self,
        pa: &DrawingArea<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        bands: &[Vec<(f64, f64)>],
        lines: &[Vec<(f64, f64)>],
    ) -> Result<(), PlotError> {
        let band_colors = self
            .curves
            .iter()
            .filter(|c| c.band.is_some())
            .map(|c| c.color);
        for (poly, color) in bands.iter().zip(band_colors) {
            pa.draw(&Polygon::new(
                poly.clone(),
                color.to_plotters().mix(style::BAND_ALPHA).filled(),
            ))
            .map_err(backend_err)?;
        }
        for (pts, c) in lines.iter().zip(&self.curves) {
            pa.draw(&PathElement::new(
                pts.clone(),
                c.color.to_plotters().stroke_width(style::CURVE_WIDTH),
            ))
            .map_err(backend_err)?;
        }
        Ok(())
    }
}

/// The minor grid of a log axis: lines at 2…9 × 10^k.
fn minor_log_grid<DB: DrawingBackend>(
    pa: &DrawingArea<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    xs: &Range<f64>,
    ys: &Range<f64>,
) -> Result<(), PlotError> {
    let minor = RGBColor(244, 244, 244);
    let k0 = ys.start.floor() as i64;
    let k1 = ys.end.ceil() as i64;
    for k in k0..=k1 {
        for m in 2..=9 {
            let v = k as f64 + f64::from(m).log10();
            if ys.contains(&v) {
                pa.draw(&PathElement::new(
                    vec![(xs.start, v), (xs.end, v)],
                    minor.stroke_width(1),
                ))
                .map_err(backend_err)?;
            }
        }
    }
    Ok(())
}

impl AreaFigure {
    fn legend_entries(&self) -> Vec<Entry> {
        let mut entries = Vec::new();
        for c in &self.curves {
            let symbol = if c.band.is_some() {
                Symbol::LineBand {
                    color: c.color,
                    width: style::CURVE_WIDTH,
                    alpha: style::BAND_ALPHA,
                }
            } else {
                Symbol::Line {
                    color: c.color,
                    width: style::CURVE_WIDTH,
                }
            };
            legend::push_unique(
                &mut entries,
                Entry {
                    label: c.label.clone(),
                    symbol,
                },
            );
        }
        entries
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{assert_figure_files, temp_dir};
    use super::*;

    /// Area-like data: huge before 2.5 s, then small and slowly varying.
    fn series(scale: f64) -> Vec<(f64, f64, f64)> {
        (0..=40)
            .map(|k| {
                let t = f64::from(k) * 0.5;
                let hi = if t < 2.5 {
                    5.0e4 * scale
                } else {
                    scale * (2.0 + (t * 0.7).sin())
                };
                (t, 0.6 * hi, hi)
            })
            .collect()
    }

    #[test]
    fn writes_area_figure() {
        let dir = temp_dir("area");
        let mut fig = AreaFigure::new("Evolution of the area of the state estimate set on agent 2");
        fig.curve_with_bounds("CCG", style::CCG, series(1.0)).curve(
            "CZ",
            style::CZ,
            series(3.0).into_iter().map(|(t, _, u)| (t, u)).collect(),
        );
        assert!(fig.is_log_scale());
        let (svg, png) = fig
            .write_svg_png(&dir.join("area_fig"))
            .expect("write area figure");
        assert_figure_files(&svg, &png, &["CCG", "CZ", "time [s]", "area [m²]"]);
        let text = std::fs::read_to_string(&svg).expect("svg");
        assert!(text.contains("10⁴"), "log tick labels missing");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn linear_scale_and_zero_lower_bound() {
        let dir = temp_dir("area-lin");
        let mut fig = AreaFigure::new("linear");
        let b: Vec<(f64, f64, f64)> = (0..10)
            .map(|k| (f64::from(k), 0.0, 1.0 + f64::from(k)))
            .collect();
        fig.curve_with_bounds("bounds", style::NON_COOPERATIVE, b.clone());
        assert!(!fig.is_log_scale());
        let (svg, png) = fig.write_svg_png(&dir.join("lin")).expect("write");
        assert_figure_files(&svg, &png, &["bounds"]);
        // Forced log with a zero lower bound is fine (clipped to the axis).
        fig.y_scale(YScale::Log);
        let (svg, png) = fig.write_svg_png(&dir.join("log")).expect("write");
        assert_figure_files(&svg, &png, &["bounds"]);
        // A single sample still draws.
        let mut one = AreaFigure::new("one");
        one.curve("single", style::CZ, vec![(1.0, 2.0)]);
        assert!(one.write_svg_png(&dir.join("one")).is_ok());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn rejects_bad_data() {
        let dir = temp_dir("area-err");
        let stem = dir.join("bad");
        assert!(matches!(
            AreaFigure::new("none").write_svg_png(&stem),
            Err(PlotError::Empty(_))
        ));

        let mut fig = AreaFigure::new("empty curve");
        fig.curve("CCG", style::CCG, vec![]);
        assert!(matches!(fig.write_svg_png(&stem), Err(PlotError::Empty(_))));

        let mut fig = AreaFigure::new("nan");
        fig.curve("CCG", style::CCG, vec![(0.0, 1.0), (1.0, f64::NAN)]);
        assert!(matches!(
            fig.write_svg_png(&stem),
            Err(PlotError::NonFinite(_))
        ));

        let mut fig = AreaFigure::new("nan band");
        fig.curve_with_bounds("CCG", style::CCG, vec![(0.0, f64::NAN, 1.0)]);
        assert!(matches!(
            fig.write_svg_png(&stem),
            Err(PlotError::NonFinite(_))
        ));

        let mut fig = AreaFigure::new("crossed bounds");
        fig.curve_with_bounds("CCG", style::CCG, vec![(0.0, 2.0, 1.0)]);
        assert!(matches!(
            fig.write_svg_png(&stem),
            Err(PlotError::InvalidData(_))
        ));

        let mut fig = AreaFigure::new("log of zero");
        fig.curve("CCG", style::CCG, vec![(0.0, 0.0), (1.0, 1.0)])
            .y_scale(YScale::Log);
        assert!(matches!(
            fig.write_svg_png(&stem),
            Err(PlotError::InvalidData(_))
        ));
        assert!(!dir.join("bad.svg").exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn log_labels() {
        assert_eq!(pow10_label(3), "10³");
        assert_eq!(pow10_label(-12), "10⁻¹²");
        assert_eq!(log_tick(2.0000000001), "10²");
        assert_eq!(log_tick(0.0), "10⁰");
    }
}
