//! Pure-Rust figure writing for the paper's plots (SVG and PNG).
//!
//! Two figure kinds cover every plot of the paper:
//!
//! * [`SetFigure`]: sets in the plane with an **equal axis scale** (Figs. 1–3,
//!   5 and 9): filled polygons (CCG / CZ / non-cooperative estimates, exact
//!   measurement regions), polylines (trajectories), markers (vehicles, the
//!   fire source) and text annotations.
//! * [`AreaFigure`]: time series of set areas (Figs. 6–8 and 10–12), with an
//!   optional shaded band between certified lower and upper area bounds and a
//!   logarithmic y axis chosen automatically when the data spans more than two
//!   decades.
//!
//! Both write `<stem>.svg` and `<stem>.png` with [`SetFigure::write_svg_png`]
//! / [`AreaFigure::write_svg_png`]; [`write_csv`] stores the data behind a
//! figure. The module takes plain numbers only (no set types) and embeds its
//! font (DejaVu Sans), so it renders identically on machines without system
//! fonts.
//!
//! ```no_run
//! use std::path::Path;
//! use scenarios_plot::plot::{style, AreaFigure, MarkerShape, SetFigure};
//! # fn main() -> Result<(), scenarios_plot::plot::PlotError> {
//! let mut sets = SetFigure::new("Results of the observer at iteration k = 40");
//! sets.polygon(vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]], style::CZ, Some("CZ"))
//!     .polygon(vec![[0.2, 0.1], [1.8, 0.1], [1.0, 0.9]], style::CCG, Some("CCG"))
//!     .polyline(vec![[-3.0, -1.0], [0.0, 0.0], [1.0, 0.5]], style::TRAJECTORY, Some("trajectory"))
//!     .marker([1.0, 0.5], MarkerShape::Circle, style::TRAJECTORY, None);
//! sets.write_svg_png(Path::new("out/fig5"))?; // out/fig5.svg, out/fig5.png
//!
//! let mut areas = AreaFigure::new("Evolution of the area of the state estimate set on agent 2");
//! areas.curve_with_bounds("CCG", style::CCG, vec![(0.0, 900.0, 1000.0), (3.0, 1.5, 2.0)])
//!     .curve("CZ", style::CZ, vec![(0.0, 2000.0), (3.0, 4.0)]);
//! areas.write_svg_png(Path::new("out/fig6"))?; // log y axis: max/min > 100
//! # Ok(()) }
//! ```

mod area_figure;
mod csv;
mod legend;
mod marker;
mod set_figure;
pub mod style;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

pub use area_figure::{AreaFigure, YScale};
pub use csv::write_csv;
pub use legend::LegendPosition;
pub use marker::MarkerShape;
pub use set_figure::SetFigure;

/// An opaque 8-bit sRGB colour, e.g. `Rgb(214, 39, 40)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub(crate) fn to_plotters(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// Errors raised while validating figure data or writing figure files.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Creating a directory or writing a file failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// The plotting backend (rasteriser, SVG writer, PNG encoder, fonts) failed.
    #[error("drawing backend error: {0}")]
    Backend(String),
    /// A figure, layer or curve has no data; the message names it.
    #[error("empty data: {0}")]
    Empty(String),
    /// A coordinate is NaN or infinite; the message names where.
    #[error("non-finite data: {0}")]
    NonFinite(String),
    /// Data that is finite but unusable, e.g. a CSV row of the wrong length or
    /// a non-positive value on a logarithmic axis.
    #[error("invalid data: {0}")]
    InvalidData(String),
}

/// The chart type of both figure kinds (f64 × f64 cartesian; a log y axis
/// is drawn as log10 values on a linear axis).
pub(crate) type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Convert any displayable backend error into [`PlotError::Backend`].
pub(crate) fn backend_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Backend(e.to_string())
}

/// Register the embedded DejaVu fonts as plotters' `sans-serif` family once
/// per process (plotters' `ab_glyph` text renderer has no system fonts).
pub(crate) fn ensure_fonts() -> Result<(), PlotError> {
    static FONTS: OnceLock<bool> = OnceLock::new();
    let ok = *FONTS.get_or_init(|| {
        let regular = plotters::style::register_font(
            style::FONT_FAMILY,
            FontStyle::Normal,
            dejavu::sans::regular(),
        )
        .is_ok();
        let bold = plotters::style::register_font(
            style::FONT_FAMILY,
            FontStyle::Bold,
            dejavu::sans::bold(),
        )
        .is_ok();
        regular && bold
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Backend(
            "could not register the embedded DejaVu Sans font".into(),
        ))
    }
}

/// Anything that can draw itself onto a plotters drawing area; both figure
/// kinds implement it so SVG and PNG come from one code path.
pub(crate) trait Render {
    fn size(&self) -> (u32, u32);
    fn validate(&self) -> Result<(), PlotError>;
    fn render<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), PlotError>;
}

/// Validate, then write `<stem>.svg` and `<stem>.png` (creating the parent
/// directory if needed).
pub(crate) fn write_both<F: Render>(fig: &F, stem: &Path) -> Result<(PathBuf, PathBuf), PlotError> {
    fig.validate()?;
    ensure_fonts()?;
    if let Some(parent) = stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)?;
    }
    let svg_path = with_suffix(stem, "svg");
    let png_path = with_suffix(stem, "png");
    let size = fig.size();
    {
        let root = SVGBackend::new(&svg_path, size).into_drawing_area();
        fig.render(&root)?;
        root.present().map_err(backend_err)?;
    }
    {
        let root = BitMapBackend::new(&png_path, size).into_drawing_area();
        fig.render(&root)?;
        root.present().map_err(backend_err)?;
    }
    Ok((svg_path, png_path))
}

/// `stem` with `.ext` appended (not replacing: `fig.5` gives `fig.5.svg`).
fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Fail with [`PlotError::NonFinite`] naming `what` if any value is not finite.
pub(crate) fn check_finite(
    what: &str,
    values: impl IntoIterator<Item = f64>,
) -> Result<(), PlotError> {
    if values.into_iter().all(f64::is_finite) {
        Ok(())
    } else {
        Err(PlotError::NonFinite(what.to_string()))
    }
}

/// Tick label for an f64 axis value: short, no float noise (`0.30000000004`).
pub(crate) fn format_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    // Up to 4 significant digits, trailing zeros trimmed.
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh directory under the system temp dir, unique per call.
    pub(crate) fn temp_dir(tag: &str) -> PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        let n = N.fetch_add(1, Ordering::SeqCst);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let dir = std::env::temp_dir().join(format!(
            "scenarios-plot-{tag}-{}-{nanos}-{n}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        dir
    }

    /// The trimmed contents of every `<text>` element of an SVG document.
    pub(crate) fn svg_texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|chunk| {
                let start = chunk.find('>')? + 1;
                let end = chunk.find("</text>")?;
                Some(chunk.get(start..end)?.trim().to_string())
            })
            .collect()
    }

    /// Assert that `svg` and `png` look like valid, non-empty figure files and
    /// that the SVG contains every `label` as text.
    pub(crate) fn assert_figure_files(
        svg: &std::path::Path,
        png: &std::path::Path,
        labels: &[&str],
    ) {
        let text = std::fs::read_to_string(svg).expect("read svg");
        assert!(!text.is_empty());
        let head = text.trim_start();
        assert!(
            head.starts_with("<svg") || head.starts_with("<?xml"),
            "{head:.60}"
        );
        assert!(text.contains("</svg>"));
        let texts = svg_texts(&text);
        for l in labels {
            assert!(
                texts.iter().any(|t| t == l),
                "label {l:?} missing in svg texts {texts:?}"
            );
        }
        let bytes = std::fs::read(png).expect("read png");
        assert!(bytes.len() > 1000, "png too small: {} bytes", bytes.len());
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_format_is_short() {
        assert_eq!(format_tick(0.0), "0");
        assert_eq!(format_tick(0.30000000004), "0.3");
        assert_eq!(format_tick(-12.5), "-12.5");
        assert_eq!(format_tick(2500.0), "2500");
        assert_eq!(format_tick(1.0e6), "1e6");
        assert_eq!(format_tick(2.5e-4), "2.5e-4");
    }

    #[test]
    fn suffix_appends() {
        assert_eq!(
            with_suffix(Path::new("a/fig.5"), "svg"),
            PathBuf::from("a/fig.5.svg")
        );
    }
}
