//! The paper's palette and the line widths, alphas and font sizes shared by
//! all figures, so every plot of the reproduction looks alike.
//!
//! Font sizes are plotters sizes: glyphs are drawn at size / 1.24 pixels.
//!
//! Colours follow the paper's figure text: CCG estimates are red, CZ
//! estimates blue, non-cooperative estimates green, trajectories black.

use super::Rgb;

/// Constrained convex generator (CCG) estimates (the proposed method): red.
pub const CCG: Rgb = Rgb(214, 39, 40);
/// Constrained zonotope (CZ) estimates (the baseline): blue.
pub const CZ: Rgb = Rgb(31, 119, 180);
/// Non-cooperative estimates (vehicles do not communicate, Fig. 9): green.
pub const NON_COOPERATIVE: Rgb = Rgb(44, 160, 44);
/// Vehicle trajectories and current positions: black.
pub const TRAJECTORY: Rgb = Rgb(0, 0, 0);
/// Exact sets, e.g. the true range-and-bearing measurement region (Fig. 1): grey.
pub const EXACT: Rgb = Rgb(120, 120, 120);
/// A light blue for measurement regions when grey is already taken.
pub const MEASUREMENT: Rgb = Rgb(107, 174, 214);
/// The fire source of the drone scenario: orange.
pub const FIRE: Rgb = Rgb(255, 127, 14);

/// Fill opacity of set polygons (outlines are opaque).
pub const FILL_ALPHA: f64 = 0.25;
/// Fill opacity of the band between certified lower and upper area bounds.
pub const BAND_ALPHA: f64 = 0.18;
/// Outline width of set polygons, pixels.
pub const OUTLINE_WIDTH: u32 = 2;
/// Width of trajectories and other polylines, pixels.
pub const TRAJECTORY_WIDTH: u32 = 2;
/// Width of area curves, pixels.
pub const CURVE_WIDTH: u32 = 2;
/// Marker radius (half size), pixels.
pub const MARKER_SIZE: u32 = 6;

/// Default figure size, pixels (width, height).
pub const FIGURE_SIZE: (u32, u32) = (900, 700);

/// Font family name under which the embedded DejaVu Sans is registered.
pub const FONT_FAMILY: &str = "sans-serif";
/// Title font size, pixels.
pub const TITLE_FONT: u32 = 27;
/// Axis-description font size, pixels.
pub const LABEL_FONT: u32 = 23;
/// Tick-label font size, pixels.
pub const TICK_FONT: u32 = 19;
/// Legend font size, pixels.
pub const LEGEND_FONT: u32 = 19;
