//! A stability chart from sweeps stacked over a second parameter (the
//! Strutt diagram of Mathieu's equation from `vib sweep` at several ε):
//! each sweep is one row of cells coloured by the stability label of its
//! first branch, with the located transitions as dots on the boundaries.
//! Axes with ticks and units, the legend outside the data, SVG text only.

use std::fmt::Write;

use crate::analysis::Stability;
use crate::analysis::format_number;
use crate::analysis::sweep::{Sweep, TransitionKind};

/// One sweep as a row of the chart.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelRow {
    /// The second parameter's value (the row's height), declared unit.
    pub y: f64,
    /// The swept values, declared unit.
    pub values: Vec<f64>,
    /// The first branch's label at each value (`None` where there is none).
    pub labels: Vec<Option<Stability>>,
    /// The stability changes located along the row, declared unit.
    pub transitions: Vec<f64>,
}

/// The row of `sweep` at height `y`.
pub fn label_row(sweep: &Sweep, y: f64) -> LabelRow {
    LabelRow {
        y,
        values: sweep
            .rows
            .iter()
            .map(|r| sweep.in_declared_unit(r.value))
            .collect(),
        labels: sweep
            .rows
            .iter()
            .map(|r| r.points().first().map(|p| p.equilibrium.stability))
            .collect(),
        transitions: sweep
            .transitions
            .iter()
            .filter(|t| t.kind == TransitionKind::Stability && t.branch == 0)
            .map(|t| sweep.in_declared_unit(t.value))
            .collect(),
    }
}

/// The chart's captions and rows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StackedSweeps {
    /// Above the chart.
    pub title: String,
    /// The swept parameter, with its unit.
    pub x_label: String,
    /// The second parameter, with its unit.
    pub y_label: String,
    /// The rows, in any order.
    pub rows: Vec<LabelRow>,
}

const WIDTH: f64 = 800.0;
const HEIGHT: f64 = 540.0;
const LEFT: f64 = 78.0;
const RIGHT: f64 = 590.0;
const TOP: f64 = 48.0;
const BOTTOM: f64 = 470.0;

fn colour(label: Stability) -> &'static str {
    match label {
        Stability::Stable => "#cfe3f5",
        Stability::AsymptoticallyStable => "#a8dca8",
        Stability::UnstableParametric => "#e8736c",
        Stability::UnstableDivergent => "#f0a94b",
        Stability::UnstableFlutter => "#b084cc",
        Stability::Undetermined => "#bdbdbd",
    }
}

/// A round step giving about `count` ticks over `span`.
fn tick_step(span: f64, count: f64) -> f64 {
    let raw = span / count;
    let power = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * power)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * power)
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Cell edges: halfway to each neighbour, the ends mirrored.
fn edges(centres: &[f64]) -> Vec<(f64, f64)> {
    let n = centres.len();
    (0..n)
        .map(|i| {
            let before = if i > 0 {
                (centres[i - 1] + centres[i]) / 2.0
            } else if n > 1 {
                centres[0] - (centres[1] - centres[0]) / 2.0
            } else {
                centres[0] - 0.5
            };
            let after = if i + 1 < n {
                (centres[i] + centres[i + 1]) / 2.0
            } else if n > 1 {
                centres[i] + (centres[i] - centres[i - 1]) / 2.0
            } else {
                centres[0] + 0.5
            };
            (before, after)
        })
        .collect()
}

/// The SVG document of the chart.
pub fn stacked_sweeps_svg(chart: &StackedSweeps) -> String {
    let mut rows: Vec<&LabelRow> = chart.rows.iter().collect();
    rows.sort_by(|a, b| a.y.total_cmp(&b.y));
    let xs = rows.iter().flat_map(|r| r.values.iter().copied());
    let (x_lo, x_hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    let y_centres: Vec<f64> = rows.iter().map(|r| r.y).collect();
    let y_edges = edges(&y_centres);
    let (y_lo, y_hi) = match (y_edges.first(), y_edges.last()) {
        (Some(first), Some(last)) => (first.0, last.1),
        _ => (0.0, 1.0),
    };
    let (x_lo, x_hi) = if x_lo < x_hi {
        (x_lo, x_hi)
    } else {
        (0.0, 1.0)
    };
    let sx = |x: f64| LEFT + (x - x_lo) / (x_hi - x_lo) * (RIGHT - LEFT);
    let sy = |y: f64| BOTTOM - (y - y_lo) / (y_hi - y_lo) * (BOTTOM - TOP);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        svg,
        r#"<rect width="{WIDTH}" height="{HEIGHT}" fill="white"/>"#
    );
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="28" font-size="16" text-anchor="middle">{}</text>"#,
        (LEFT + RIGHT) / 2.0,
        escape(&chart.title)
    );
    let mut present: Vec<Stability> = Vec::new();
    for (row, &(y0, y1)) in rows.iter().zip(&y_edges) {
        // Runs of one label are one cell.
        let cells = edges(&row.values);
        let mut runs: Vec<(f64, f64, Stability)> = Vec::new();
        for (&(x0, x1), label) in cells.iter().zip(&row.labels) {
            let Some(label) = *label else { continue };
            match runs.last_mut() {
                Some(run) if run.2 == label && run.1 == x0 => run.1 = x1,
                _ => runs.push((x0, x1, label)),
            }
        }
        for (x0, x1, label) in runs {
            if !present.contains(&label) {
                present.push(label);
            }
            let (left, right) = (sx(x0.max(x_lo)), sx(x1.min(x_hi)));
            let (top, bottom) = (sy(y1.min(y_hi)), sy(y0.max(y_lo)));
            let _ = writeln!(
                svg,
                r#"<rect x="{left:.2}" y="{top:.2}" width="{:.2}" height="{:.2}" fill="{}"/>"#,
                (right - left).max(0.0) + 0.3,
                (bottom - top).max(0.0) + 0.3,
                colour(label)
            );
        }
    }
    for row in &rows {
        for &x in &row.transitions {
            let _ = writeln!(
                svg,
                r#"<circle cx="{:.2}" cy="{:.2}" r="1.8" fill="black"/>"#,
                sx(x),
                sy(row.y)
            );
        }
    }
    // Frame and ticks.
    let _ = writeln!(
        svg,
        r#"<rect x="{LEFT}" y="{TOP}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        RIGHT - LEFT,
        BOTTOM - TOP
    );
    for (lo, hi, horizontal) in [(x_lo, x_hi, true), (y_lo, y_hi, false)] {
        let step = tick_step(hi - lo, 7.0);
        let mut k = (lo / step).ceil();
        while k * step <= hi + 1e-9 * step && k < 1e6 {
            let v = k * step;
            let text = format_number(if v.abs() < 1e-12 * step { 0.0 } else { v });
            if horizontal {
                let x = sx(v);
                let _ = writeln!(
                    svg,
                    r#"<line x1="{x:.2}" y1="{BOTTOM}" x2="{x:.2}" y2="{}" stroke="black"/><text x="{x:.2}" y="{}" font-size="12" text-anchor="middle">{text}</text>"#,
                    BOTTOM + 5.0,
                    BOTTOM + 19.0
                );
            } else {
                let y = sy(v);
                let _ = writeln!(
                    svg,
                    r#"<line x1="{}" y1="{y:.2}" x2="{LEFT}" y2="{y:.2}" stroke="black"/><text x="{}" y="{:.2}" font-size="12" text-anchor="end">{text}</text>"#,
                    LEFT - 5.0,
                    LEFT - 8.0,
                    y + 4.0
                );
            }
            k += 1.0;
        }
    }
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{}" font-size="14" text-anchor="middle">{}</text>"#,
        (LEFT + RIGHT) / 2.0,
        BOTTOM + 42.0,
        escape(&chart.x_label)
    );
    let _ = writeln!(
        svg,
        r#"<text transform="translate(22 {}) rotate(-90)" font-size="14" text-anchor="middle">{}</text>"#,
        (TOP + BOTTOM) / 2.0,
        escape(&chart.y_label)
    );
    // Legend, right of the data.
    let order = [
        Stability::UnstableParametric,
        Stability::Stable,
        Stability::AsymptoticallyStable,
        Stability::UnstableDivergent,
        Stability::UnstableFlutter,
        Stability::Undetermined,
    ];
    let mut y = TOP + 10.0;
    for label in order.iter().filter(|l| present.contains(l)) {
        let _ = writeln!(
            svg,
            r#"<rect x="{}" y="{y}" width="14" height="14" fill="{}" stroke="gray"/><text x="{}" y="{}" font-size="13">{}</text>"#,
            RIGHT + 16.0,
            colour(*label),
            RIGHT + 36.0,
            y + 12.0,
            label.label()
        );
        y += 22.0;
    }
    let _ = writeln!(
        svg,
        r#"<circle cx="{}" cy="{}" r="3" fill="black"/><text x="{}" y="{}" font-size="13">located transition</text>"#,
        RIGHT + 23.0,
        y + 7.0,
        RIGHT + 36.0,
        y + 12.0
    );
    svg.push_str("</svg>\n");
    svg
}
