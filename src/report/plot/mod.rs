//! Plots as SVG, shared by every plot of vib (`simulate --plot` and
//! `--phase-plot`, the sweep and Campbell plot, the Bode diagram, the
//! nonlinear response and backbone, the stability map, the histograms and
//! the Strutt chart): [`figure`] lays out stacked panels with plotters
//! drawing the frames, [`axes`] picks the ranges and tick labels, and
//! [`curve`] is the one way data reaches pixels: an unrounded [`curve::Frame`]
//! mapping and [`curve::coordinate`]'s two decimals, with the curves,
//! markers, cells and legends written over plotters' whole-pixel frame.

pub mod axes;
pub mod curve;
pub mod figure;
pub mod simulation;

pub use axes::PlotError;
pub use figure::{Figure, Layout, Panel, figure};

use plotters::style::RGBColor;

/// Series colours, in order (Tableau 10: distinct, colour-blind friendlier).
pub const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of the `index`th series.
pub fn colour(index: usize) -> RGBColor {
    COLOURS[index % COLOURS.len()]
}

/// One named line of a plot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Name shown in the legend.
    pub name: String,
    /// Points (x, y) joined in order; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
}
