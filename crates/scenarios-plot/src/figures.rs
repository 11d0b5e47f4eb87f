//! The paper's figures as SVG + PNG + CSV: Figs. 1–3 (the measurement set and
//! its enclosures), Fig. 5 / Fig. 9 (own-position sets with trajectories) and
//! Figs. 6–8 / 10–12 (own-set areas over time with certified bounds), and
//! Figs. 13–14 (own-set areas under message loss, [`loss_figure`]).
//!
//! Colours follow the paper: CCG red, CZ blue, non-cooperative green,
//! trajectories black (see [`crate::plot::style`]). Every writer returns the
//! paths it wrote, relative to the output folder, for the manifest.

use std::path::{Path, PathBuf};

use ccg_core::measure::{
    RangeBearing, RangeBearingNoise, SectorBounds, SetFamily, annular_sector_polygon,
    range_bearing_set, sector_hull_area, tangent_polygon_area,
};
use coopnav::Variant;
use serde::{Deserialize, Serialize};

use scenarios::config::Kind;
use scenarios::error::{Result, ScenarioError};
use scenarios::loss_study::follower_mean_area;
use scenarios::run::RunResult;
use scenarios::summary::variant_title;

use crate::plot::{AreaFigure, LegendPosition, MarkerShape, Rgb, SetFigure, style, write_csv};

/// The measurement drawn in Figs. 1–3 (`configs/measurement.toml`).
pub const MEASUREMENT_TOML: &str = include_str!("../configs/measurement.toml");

/// The range–bearing measurement of Figs. 1–3 and its noise bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementFigureConfig {
    /// Measured range `y^r` `[m]`.
    pub range: f64,
    /// Measured bearing `y^b` `[deg]`.
    pub bearing_deg: f64,
    /// Range noise bound `|v^r| ≤ range_noise` `[m]`.
    pub range_noise: f64,
    /// Bearing noise bound `|v^b| ≤ bearing_noise_deg` `[deg]`.
    pub bearing_noise_deg: f64,
    /// Points per arc of the exact annular sector.
    pub arc_points: usize,
    /// Support directions of the enclosures' outer polygons.
    pub polygon_directions: usize,
}

impl MeasurementFigureConfig {
    /// Parses and checks a TOML document (`origin` names it in errors).
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] / [`ScenarioError::Config`] naming the field.
    pub fn from_toml_str(text: &str, origin: impl AsRef<Path>) -> Result<Self> {
        let cfg: Self = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: origin.as_ref().to_path_buf(),
            message: e.to_string(),
        })?;
        cfg.validate()
            .map_err(|e| e.in_file(origin.as_ref().to_path_buf()))?;
        Ok(cfg)
    }

    /// The built-in measurement of the figures.
    ///
    /// # Errors
    /// Only if the embedded file is broken.
    pub fn builtin() -> Result<Self> {
        Self::from_toml_str(MEASUREMENT_TOML, "<built-in configs/measurement.toml>")
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`ScenarioError::Config`] naming the first invalid field.
    pub fn validate(&self) -> Result<()> {
        if !(self.range.is_finite() && self.range > 0.0) {
            return Err(ScenarioError::config(
                "range",
                "must be positive and finite",
            ));
        }
        if !self.bearing_deg.is_finite() {
            return Err(ScenarioError::config("bearing_deg", "must be finite"));
        }
        if !(self.range_noise.is_finite() && self.range_noise >= 0.0) {
            return Err(ScenarioError::config(
                "range_noise",
                "must be non-negative and finite",
            ));
        }
        if !(self.bearing_noise_deg.is_finite()
            && self.bearing_noise_deg > 0.0
            && self.bearing_noise_deg < 90.0)
        {
            return Err(ScenarioError::config(
                "bearing_noise_deg",
                "must be in (0, 90) degrees for a readable figure",
            ));
        }
        if !(2..=10_000).contains(&self.arc_points) {
            return Err(ScenarioError::config("arc_points", "must be in 2..=10000"));
        }
        if !(8..=4096).contains(&self.polygon_directions) {
            return Err(ScenarioError::config(
                "polygon_directions",
                "must be in 8..=4096",
            ));
        }
        Ok(())
    }

    fn measurement(&self) -> (RangeBearing, RangeBearingNoise) {
        (
            RangeBearing {
                range: self.range,
                bearing: self.bearing_deg.to_radians(),
            },
            RangeBearingNoise::symmetric(self.range_noise, self.bearing_noise_deg.to_radians()),
        )
    }
}

/// Areas of one measurement's sets `[m²]`.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementAreas {
    /// What the row describes.
    pub case: String,
    /// The exact (non-convex) annular sector.
    pub sector: f64,
    /// The CCG enclosure `conv(sector)` (closed form).
    pub ccg: f64,
    /// The CZ enclosure (closed form).
    pub cz: f64,
}

/// Closed-form areas of the measurement sets for range `range` `[m]`,
/// range noise `±r` `[m]` and bearing noise `±b_deg` `[deg]`.
pub fn measurement_areas(case: &str, range: f64, r: f64, b_deg: f64) -> MeasurementAreas {
    let (r0, r1, width) = ((range - r).max(0.0), range + r, 2.0 * b_deg.to_radians());
    MeasurementAreas {
        case: case.to_string(),
        sector: 0.5 * width * (r1 * r1 - r0 * r0),
        ccg: sector_hull_area(r0, r1, width),
        cz: tangent_polygon_area(r0, r1, width),
    }
}

fn plot_err(figure: &str) -> impl Fn(crate::plot::PlotError) -> ScenarioError + '_ {
    move |source| ScenarioError::Plot {
        figure: figure.to_string(),
        source: Box::new(source),
    }
}

fn set_err(what: &str) -> impl Fn(ccg_core::CcgError) -> ScenarioError + '_ {
    move |source| ScenarioError::set(what, source)
}

/// Writes `<stem>.svg`, `<stem>.png` and `<stem>.csv`; returns the three
/// relative paths.
fn write_figure_files(
    out: &Path,
    stem: &str,
    draw: impl FnOnce(&Path) -> std::result::Result<(PathBuf, PathBuf), crate::plot::PlotError>,
    header: &[&str],
    rows: Vec<Vec<f64>>,
) -> Result<Vec<PathBuf>> {
    let base = out.join(stem);
    draw(&base).map_err(plot_err(stem))?;
    let csv = out.join(format!("{stem}.csv"));
    write_csv(&csv, header, rows).map_err(plot_err(stem))?;
    Ok(["svg", "png", "csv"]
        .iter()
        .map(|e| PathBuf::from(format!("{stem}.{e}")))
        .collect())
}

fn polygon_rows(layer: f64, poly: &[[f64; 2]]) -> impl Iterator<Item = Vec<f64>> + '_ {
    poly.iter()
        .enumerate()
        .map(move |(j, p)| vec![layer, j as f64, p[0], p[1]])
}

/// Figs. 1–3: the exact measurement region (annular sector, with the five
/// points of Sec. 2.1.3), its CZ enclosure (the trapezoid of Fig. 2) and its
/// CCG enclosure (eq. 10, Fig. 3), each with the exact region overlaid.
/// Returns the relative paths written.
///
/// # Errors
/// Set or plotting failures.
pub fn measurement_figures(out: &Path, m: &MeasurementFigureConfig) -> Result<Vec<PathBuf>> {
    m.validate()?;
    let (y, noise) = m.measurement();
    let sector = annular_sector_polygon(&y, &noise, m.arc_points)
        .map_err(set_err("annular sector polygon"))?;
    let bounds = SectorBounds::new(&y, &noise).map_err(set_err("sector bounds"))?;
    let points = bounds.points();
    let cz = range_bearing_set(&y, &noise, SetFamily::ConstrainedZonotope)
        .map_err(set_err("CZ measurement set"))?
        .outer_polygon(m.polygon_directions)
        .map_err(set_err("CZ measurement polygon"))?;
    let ccg = range_bearing_set(&y, &noise, SetFamily::Ccg)
        .map_err(set_err("CCG measurement set"))?
        .outer_polygon(m.polygon_directions)
        .map_err(set_err("CCG measurement polygon"))?;
    let caption = format!(
        "y = ({} m, {}°), r = ±{} m, b = ±{}°",
        m.range, m.bearing_deg, m.range_noise, m.bearing_noise_deg
    );
    let exact_label = "exact set (annular sector)";
    let add_points = |fig: &mut SetFigure| {
        fig.markers(
            points.to_vec(),
            MarkerShape::Circle,
            style::TRAJECTORY,
            None,
        );
        for (j, p) in points.iter().enumerate() {
            fig.text(*p, format!("{}", j + 1), style::TRAJECTORY);
        }
    };
    let mut files = Vec::new();

    // Fig. 1.
    let mut fig = SetFigure::new("Fig. 1: set of possible positions given a measurement");
    fig.axis_labels(format!("x [m]      ({caption})"), "y [m]");
    fig.polygon(sector.clone(), style::MEASUREMENT, Some(exact_label));
    add_points(&mut fig);
    fig.legend(LegendPosition::Best);
    let mut rows: Vec<Vec<f64>> = polygon_rows(0.0, &sector).collect();
    rows.extend(polygon_rows(1.0, &points));
    files.extend(write_figure_files(
        out,
        "fig01_measurement_region",
        |p| fig.write_svg_png(p),
        &[
            "layer (0 = annular sector; 1 = points 1-5)",
            "vertex",
            "x [m]",
            "y [m]",
        ],
        rows,
    )?);

    // Figs. 2 and 3.
    for (stem, title, poly, colour, label) in [
        (
            "fig02_measurement_cz",
            "Fig. 2: CZ enclosure of the measurement set",
            &cz,
            style::CZ,
            "CZ enclosure (trapezoid)",
        ),
        (
            "fig03_measurement_ccg",
            "Fig. 3: CCG enclosure of the measurement set",
            &ccg,
            style::CCG,
            "CCG enclosure (eq. 10)",
        ),
    ] {
        let mut fig = SetFigure::new(title);
        fig.axis_labels(format!("x [m]      ({caption})"), "y [m]");
        fig.polygon(poly.clone(), colour, Some(label));
        fig.polygon_styled(sector.clone(), style::EXACT, 0.3, 1, Some(exact_label));
        add_points(&mut fig);
        let mut rows: Vec<Vec<f64>> = polygon_rows(0.0, &sector).collect();
        rows.extend(polygon_rows(1.0, poly));
        let layer = if colour == style::CZ {
            "layer (0 = annular sector; 1 = CZ enclosure)"
        } else {
            "layer (0 = annular sector; 1 = CCG enclosure)"
        };
        files.extend(write_figure_files(
            out,
            stem,
            |p| fig.write_svg_png(p),
            &[layer, "vertex", "x [m]", "y [m]"],
            rows,
        )?);
    }
    Ok(files)
}

/// The colour of a variant.
pub fn variant_colour(v: Variant) -> Rgb {
    match v {
        Variant::Ccg => style::CCG,
        Variant::ConstrainedZonotope => style::CZ,
        Variant::NonCooperative => style::NON_COOPERATIVE,
    }
}

fn variant_code(v: Variant) -> f64 {
    match v {
        Variant::Ccg => 1.0,
        Variant::ConstrainedZonotope => 2.0,
        Variant::NonCooperative => 3.0,
    }
}

/// Draw order: largest sets first so the smaller ones stay visible.
fn draw_order(run: &RunResult) -> Vec<usize> {
    let rank = |v: Variant| match v {
        Variant::NonCooperative => 0,
        Variant::ConstrainedZonotope => 1,
        Variant::Ccg => 2,
    };
    let mut idx: Vec<usize> = (0..run.variants.len()).collect();
    idx.sort_by_key(|&i| rank(run.variants[i].variant));
    idx
}

/// Fig. 5 / Fig. 9: every vehicle's own-position set on its own node at the
/// recorded slot, one colour per observer, with the true trajectories up to
/// that slot (black) and, for the drones, the fire at the origin.
///
/// # Errors
/// [`ScenarioError::Config`] if the run recorded no sets; plotting failures.
pub fn set_figure(out: &Path, stem: &str, title: &str, run: &RunResult) -> Result<Vec<PathBuf>> {
    let k = run
        .variants
        .iter()
        .find_map(|v| v.sets.as_ref().map(|s| s.k))
        .ok_or_else(|| ScenarioError::config("figure.set_step", "no sets were recorded"))?;
    let noun = match run.kind {
        Kind::Auv => "vehicle",
        Kind::Drone => "drone",
    };
    let mut fig = SetFigure::new(format!("{title} (k = {k}, t = {} s)", k as f64 * run.dt));
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for &vi in &draw_order(run) {
        let v = &run.variants[vi];
        let Some(sets) = &v.sets else { continue };
        let label = format!("{} estimate", variant_title(v.variant));
        for (i, poly) in sets.polygons.iter().enumerate() {
            if poly.len() < 3 {
                continue;
            }
            // The CCG sets sit inside the larger ones: a denser fill keeps
            // them red rather than purple where they overlap.
            let alpha = if v.variant == Variant::Ccg {
                0.45
            } else {
                style::FILL_ALPHA
            };
            fig.polygon_styled(
                poly.clone(),
                variant_colour(v.variant),
                alpha,
                style::OUTLINE_WIDTH,
                Some(&label),
            );
            rows.extend(poly.iter().enumerate().map(|(j, p)| {
                vec![
                    variant_code(v.variant),
                    (i + 1) as f64,
                    j as f64,
                    p[0],
                    p[1],
                ]
            }));
        }
    }
    let upto = (k as usize).min(run.truth.len().saturating_sub(1));
    for i in 0..run.n_vehicles {
        let path: Vec<[f64; 2]> = run.truth[..=upto].iter().map(|row| row[i]).collect();
        rows.extend(
            path.iter()
                .enumerate()
                .map(|(j, p)| vec![0.0, (i + 1) as f64, j as f64, p[0], p[1]]),
        );
        fig.polyline(path, style::TRAJECTORY, Some("true trajectory"));
    }
    let now: Vec<[f64; 2]> = run.truth[upto].clone();
    fig.markers(
        now.clone(),
        MarkerShape::Cross,
        style::TRAJECTORY,
        Some("true position"),
    );
    for (i, p) in now.iter().enumerate() {
        fig.text(*p, format!("{}", i + 1), style::TRAJECTORY);
    }
    if run.kind == Kind::Drone {
        fig.marker([0.0, 0.0], MarkerShape::Star, style::FIRE, Some("fire"));
    }
    fig.legend(LegendPosition::Best);
    write_figure_files(
        out,
        stem,
        |p| fig.write_svg_png(p),
        &[
            "layer (0 = true trajectory; 1 = CCG set; 2 = CZ set; 3 = non-cooperative set)",
            noun,
            "index (slot k for trajectories; vertex for sets)",
            "x [m]",
            "y [m]",
        ],
        rows,
    )
}

/// Figs. 6–8 / 10–12: the area of `agent`'s (0-based) own-position set on
/// its own node over time, one curve per observer with the band between the
/// certified inner and outer bounds; the CSV has `t` and, per observer,
/// inner and outer bounds.
///
/// # Errors
/// Plotting failures.
pub fn area_figure(
    out: &Path,
    stem: &str,
    title: &str,
    run: &RunResult,
    agent: usize,
) -> Result<Vec<PathBuf>> {
    let mut fig = AreaFigure::new(title.to_string());
    let mut header: Vec<String> = vec!["time [s]".into()];
    let series: Vec<Vec<(f64, f64, f64)>> = run
        .variants
        .iter()
        .map(|v| v.area_series(agent, run.dt))
        .collect();
    for &vi in draw_order(run).iter() {
        let v = &run.variants[vi];
        let label = match v.variant {
            Variant::Ccg => "CCG",
            Variant::ConstrainedZonotope => "CZ",
            Variant::NonCooperative => "non-cooperative",
        };
        fig.curve_with_bounds(label, variant_colour(v.variant), series[vi].clone());
    }
    for v in &run.variants {
        let t = variant_title(v.variant);
        header.push(format!("{t} inner [m²]"));
        header.push(format!("{t} outer [m²]"));
    }
    let times: Vec<f64> = series
        .first()
        .map(|s| s.iter().map(|p| p.0).collect())
        .unwrap_or_default();
    let rows: Vec<Vec<f64>> = times
        .iter()
        .enumerate()
        .map(|(j, &t)| {
            let mut row = vec![t];
            for s in &series {
                let (lo, hi) = s.get(j).map(|p| (p.1, p.2)).unwrap_or((f64::NAN, f64::NAN));
                row.push(lo);
                row.push(hi);
            }
            row
        })
        .collect();
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    write_figure_files(out, stem, |p| fig.write_svg_png(p), &header_refs, rows)
}

/// The figures of one experiment with the paper's numbering: Figs. 5–8 for
/// the AUVs (agents 2–4), Figs. 9–12 for the drones (agents 1–3).
///
/// # Errors
/// As [`set_figure`] and [`area_figure`].
pub fn experiment_figures(out: &Path, run: &RunResult) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    match run.kind {
        Kind::Auv => {
            files.extend(set_figure(
                out,
                "fig05_auv_sets_k40",
                "Fig. 5: results of the observer",
                run,
            )?);
            for (fig, agent) in [(6, 2), (7, 3), (8, 4)] {
                if agent > run.n_vehicles {
                    continue;
                }
                files.extend(area_figure(
                    out,
                    &format!("fig{fig:02}_auv_area_agent{agent}"),
                    &format!(
                        "Fig. {fig}: evolution of the area of the state estimate set on agent {agent}"
                    ),
                    run,
                    agent - 1,
                )?);
            }
        }
        Kind::Drone => {
            files.extend(set_figure(
                out,
                "fig09_drone_sets_k10",
                "Fig. 9: results of the observer for fire detection",
                run,
            )?);
            for (fig, agent) in [(10, 1), (11, 2), (12, 3)] {
                if agent > run.n_vehicles {
                    continue;
                }
                files.extend(area_figure(
                    out,
                    &format!("fig{fig:02}_drone_area_agent{agent}"),
                    &format!(
                        "Fig. {fig}: evolution of the area of the state estimate set on agent {agent}"
                    ),
                    run,
                    agent - 1,
                )?);
            }
        }
    }
    Ok(files)
}

/// The per-slot data of a run as one CSV (`<stem>.csv`): for every slot `k`
/// and vehicle, the true position, the applied input, and per observer the
/// certified area bounds of the own-position set.
///
/// # Errors
/// Writing failures.
pub fn run_csv(out: &Path, stem: &str, run: &RunResult) -> Result<PathBuf> {
    let mut header: Vec<String> = [
        "k",
        "time [s]",
        "vehicle",
        "x [m]",
        "y [m]",
        "u_x [m/s]",
        "u_y [m/s]",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for v in &run.variants {
        let t = variant_title(v.variant);
        header.push(format!("{t} inner [m²]"));
        header.push(format!("{t} outer [m²]"));
    }
    let mut rows = Vec::new();
    for (k, row) in run.truth.iter().enumerate() {
        for (i, p) in row.iter().enumerate() {
            let u = run.inputs.get(k).map(|r| r[i]).unwrap_or([f64::NAN; 2]);
            let mut line = vec![
                k as f64,
                k as f64 * run.dt,
                (i + 1) as f64,
                p[0],
                p[1],
                u[0],
                u[1],
            ];
            for v in &run.variants {
                match v
                    .areas
                    .get(k)
                    .and_then(|a| a.as_ref())
                    .and_then(|a| a.get(i))
                {
                    Some(a) => {
                        line.push(a.inner);
                        line.push(a.outer);
                    }
                    None => {
                        line.push(f64::NAN);
                        line.push(f64::NAN);
                    }
                }
            }
            rows.push(line);
        }
    }
    let path = out.join(format!("{stem}.csv"));
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&path, &header_refs, rows).map_err(plot_err(stem))?;
    Ok(PathBuf::from(format!("{stem}.csv")))
}

/// One curve of the area-under-loss figure: a run and how to draw it.
#[derive(Debug, Clone, Copy)]
pub struct LossCurve<'a> {
    /// The run (its first variant is drawn).
    pub run: &'a RunResult,
    /// Its legend label (`paper: p = 0`, `loss-tolerant: p = 0.2`, …; no commas: it heads a CSV column).
    pub label: &'a str,
    /// Its colour.
    pub colour: Rgb,
}

/// The colour of the area-under-loss curve of loss rate `p` (`paper`: the
/// paper's mode on a perfect link, black).
pub fn loss_colour(paper: bool, p: f64) -> Rgb {
    if paper {
        style::TRAJECTORY
    } else if p <= 0.0 {
        style::CZ
    } else if p <= 0.25 {
        style::FIRE
    } else {
        style::CCG
    }
}

/// The area-under-loss figure: the followers' mean outer own-set area over
/// time, one curve per run (a paper-mode run and loss-tolerant runs at
/// several loss rates), drawn in the order given (the last on top). The CSV
/// has `t` and one column per curve (`NaN` where a run has no area at that
/// time).
///
/// # Errors
/// [`ScenarioError::Config`] without curves; plotting failures.
pub fn loss_figure(
    out: &Path,
    stem: &str,
    title: &str,
    curves: &[LossCurve<'_>],
) -> Result<Vec<PathBuf>> {
    if curves.is_empty() {
        return Err(ScenarioError::config(stem, "no runs to draw"));
    }
    let mut fig = AreaFigure::new(title.to_string());
    fig.axis_labels("time [s]", "mean follower own-set area [m²]");
    let series: Vec<Vec<(f64, f64)>> = curves.iter().map(|c| follower_mean_area(c.run)).collect();
    for (c, s) in curves.iter().zip(&series) {
        fig.curve(c.label, c.colour, s.clone());
    }
    let mut header: Vec<String> = vec!["time [s]".into()];
    header.extend(curves.iter().map(|c| format!("{} [m²]", c.label)));
    let mut times: Vec<f64> = series.iter().flatten().map(|p| p.0).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let rows: Vec<Vec<f64>> = times
        .iter()
        .map(|&t| {
            let mut row = vec![t];
            for s in &series {
                row.push(s.iter().find(|p| p.0 == t).map_or(f64::NAN, |p| p.1));
            }
            row
        })
        .collect();
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    write_figure_files(out, stem, |p| fig.write_svg_png(p), &header_refs, rows)
}
