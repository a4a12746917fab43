//! The plots of the parameter studies, written as plain SVG: the stability
//! map of `vib map` (one coloured cell per grid point, the boundary curves
//! over them, the legend to the right of the data) and the histograms of
//! `vib sample` (one panel per mode for ω_n and for ζ, with the 5 %, 50 %
//! and 95 % quantiles marked, their legend above the panels).

use std::fmt::Write;

use crate::analysis::map::StabilityMap;
use crate::analysis::study::PointLabel;
use crate::analysis::{Stability, format_number};
use crate::report::plot::curve::{Frame, cell, coordinate, escape, text_width};

/// The fill of each label's region.
pub fn label_colour(label: PointLabel) -> &'static str {
    match label {
        PointLabel::Stability(Stability::AsymptoticallyStable) => "#7FC97F",
        PointLabel::Stability(Stability::Stable) => "#C7E9C0",
        PointLabel::Stability(Stability::Undetermined) => "#BDBDBD",
        PointLabel::Stability(Stability::UnstableFlutter) => "#FDB462",
        PointLabel::Stability(Stability::UnstableDivergent) => "#F28E8E",
        PointLabel::Stability(Stability::UnstableParametric) => "#BEAED4",
        PointLabel::NoEquilibrium => "#FFFFFF",
    }
}

/// About `count` round tick values covering [lo, hi].
fn ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / count.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last.min(first + 50))
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < 1e-12 * step { 0.0 } else { v }
        })
        .collect()
}

/// A tick's label: the fewest digits that tell the ticks apart.
fn tick_text(value: f64) -> String {
    let text = format_number(value);
    if text == "-0" { "0".to_string() } else { text }
}

/// The frame, ticks, tick labels and axis labels of a data area.
fn axes(frame: &Frame, svg: &mut String, x_label: &str, y_label: &str) {
    let _ = writeln!(
        svg,
        r##"<rect class="plot-area" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#000000" stroke-width="1"/>"##,
        coordinate(frame.left),
        coordinate(frame.top),
        coordinate(frame.width()),
        coordinate(frame.height())
    );
    let bottom = frame.bottom;
    let (x, y) = (frame.x_range(), frame.y_range());
    for t in ticks(x.start, x.end, 6) {
        let x = frame.x_pixel(t);
        let _ = writeln!(
            svg,
            r##"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#000000"/><text x="{0}" y="{3}" font-size="12" text-anchor="middle">{4}</text>"##,
            coordinate(x),
            coordinate(bottom),
            coordinate(bottom + 5.0),
            coordinate(bottom + 18.0),
            escape(&tick_text(t))
        );
    }
    for t in ticks(y.start, y.end, 5) {
        let y = frame.y_pixel(t);
        let _ = writeln!(
            svg,
            r##"<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="#000000"/><text x="{3}" y="{4}" font-size="12" text-anchor="end">{5}</text>"##,
            coordinate(frame.left),
            coordinate(y),
            coordinate(frame.left - 5.0),
            coordinate(frame.left - 8.0),
            coordinate(y + 4.0),
            escape(&tick_text(t))
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{}" font-size="13" text-anchor="middle">{}</text>"#,
        coordinate(frame.left + frame.width() / 2.0),
        coordinate(bottom + 36.0),
        escape(x_label)
    );
    let (cx, cy) = (frame.left - 48.0, frame.top + frame.height() / 2.0);
    let _ = writeln!(
        svg,
        r#"<text x="{0}" y="{1}" font-size="13" text-anchor="middle" transform="rotate(-90 {0} {1})">{2}</text>"#,
        coordinate(cx),
        coordinate(cy),
        escape(y_label)
    );
}

fn open(svg: &mut String, width: f64, height: f64, title: &str) {
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" font-family="sans-serif">"#,
        coordinate(width),
        coordinate(height)
    );
    let _ = writeln!(
        svg,
        r##"<rect x="0" y="0" width="{}" height="{}" fill="#FFFFFF"/>"##,
        coordinate(width),
        coordinate(height)
    );
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="22" font-size="15" text-anchor="middle">{}</text>"#,
        coordinate(width / 2.0),
        escape(title)
    );
}

/// The cell edges of grid values: midpoints between neighbours, the ends
/// at the first and last value.
fn cell_bounds(values: &[f64]) -> Vec<(f64, f64)> {
    (0..values.len())
        .map(|i| {
            let here = values[i];
            let lo = if i == 0 {
                here
            } else {
                (values[i - 1] + here) / 2.0
            };
            let hi = values.get(i + 1).map_or(here, |next| (here + next) / 2.0);
            (lo.min(hi), lo.max(hi))
        })
        .collect()
}

/// The stability map as an SVG document.
pub fn map_plot(map: &StabilityMap) -> String {
    let [a, b] = &map.axes;
    let xs: Vec<f64> = a.values.iter().map(|&v| a.declared(v)).collect();
    let ys: Vec<f64> = b.values.iter().map(|&v| b.declared(v)).collect();
    let range = |v: &[f64]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            })
    };
    let mut legend: Vec<(String, &'static str)> = map
        .areas
        .iter()
        .map(|(label, _)| (label.label().to_string(), label_colour(*label)))
        .collect();
    let legend_width = legend
        .iter()
        .map(|(t, _)| text_width(t, 12.0))
        .fold(text_width("boundary", 12.0), f64::max)
        + 40.0;
    let ((xl, xh), (yl, yh)) = (range(&xs), range(&ys));
    let frame = Frame::from_rect((80.0, 40.0), (480.0, 400.0), xl..xh, yl..yh);
    let width = frame.right + 20.0 + legend_width + 10.0;
    let height = frame.bottom + 55.0;
    let title = match &map.title {
        Some(t) => format!("{t}: stability map"),
        None => "Stability map".to_string(),
    };
    let mut svg = String::new();
    open(&mut svg, width, height, &title);
    let (bx, by) = (cell_bounds(&xs), cell_bounds(&ys));
    // One rectangle per run of equal labels along B (a fine grid stays small).
    for (i, row) in map.labels.iter().enumerate() {
        let mut start = 0;
        while start < row.len() {
            let label = row[start];
            let end = start + row[start..].iter().take_while(|&&l| l == label).count();
            let (Some(&(x0, x1)), Some(&(y0, _)), Some(&(_, y1))) =
                (bx.get(i), by.get(start), by.get(end - 1))
            else {
                break;
            };
            let (left, right) = (frame.x_pixel(x0), frame.x_pixel(x1));
            let (top, bottom) = (frame.y_pixel(y1), frame.y_pixel(y0));
            let _ = writeln!(
                svg,
                r#"<rect {} fill="{}" shape-rendering="crispEdges"/>"#,
                cell((left, top), (right, bottom)),
                label_colour(label)
            );
            start = end;
        }
    }
    for boundary in &map.boundaries {
        let points: Vec<String> = boundary
            .points
            .iter()
            .map(|p| {
                format!(
                    "{},{}",
                    coordinate(frame.x_pixel(a.declared(p[0]))),
                    coordinate(frame.y_pixel(b.declared(p[1])))
                )
            })
            .collect();
        let _ = writeln!(
            svg,
            r##"<polyline class="boundary" points="{}" fill="none" stroke="#000000" stroke-width="2"/>"##,
            points.join(" ")
        );
    }
    axes(&frame, &mut svg, &a.axis_label(), &b.axis_label());
    // The legend, to the right of the data area.
    let lx = frame.right + 20.0;
    legend.push(("boundary".to_string(), "line"));
    for (k, (text, colour)) in legend.iter().enumerate() {
        let y = frame.top + 10.0 + 22.0 * k as f64;
        if *colour == "line" {
            let _ = writeln!(
                svg,
                r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#000000" stroke-width="2"/>"##,
                coordinate(lx),
                coordinate(y + 7.0),
                coordinate(lx + 18.0),
                coordinate(y + 7.0)
            );
        } else {
            let _ = writeln!(
                svg,
                r##"<rect x="{}" y="{}" width="18" height="14" fill="{colour}" stroke="#555555"/>"##,
                coordinate(lx),
                coordinate(y)
            );
        }
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" font-size="12">{}</text>"#,
            coordinate(lx + 24.0),
            coordinate(y + 11.0),
            escape(text)
        );
    }
    svg.push_str("</svg>\n");
    svg
}

/// One histogram panel: the values, the axis label and the quantiles.
pub struct Histogram {
    /// The quantity with its unit (`ωn of mode 1 [rad/s]`).
    pub label: String,
    /// The samples (finite ones are counted).
    pub values: Vec<f64>,
    /// q05, q50, q95.
    pub quantiles: [f64; 3],
}

/// Histograms in a grid of `columns` panels per row, as an SVG document.
pub fn histogram_plot(title: &str, panels: &[Histogram], columns: usize) -> String {
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let (panel_w, panel_h) = (380.0, 230.0);
    let (pad_left, pad_top) = (80.0, 70.0);
    let width = pad_left + columns as f64 * (panel_w + 90.0);
    let height = pad_top + rows as f64 * (panel_h + 70.0);
    let mut svg = String::new();
    open(&mut svg, width, height, title);
    let marks = [
        ("5 %", "#1F77B4", "4 3"),
        ("50 %", "#D62728", ""),
        ("95 %", "#1F77B4", "4 3"),
    ];
    // The legend of the quantile lines, above the panels.
    let mut lx = pad_left;
    for (name, colour, dash) in &marks[..2] {
        let text = if *name == "5 %" {
            "5 % and 95 % quantiles"
        } else {
            "median"
        };
        let _ = writeln!(
            svg,
            r#"<line x1="{}" y1="42" x2="{}" y2="42" stroke="{colour}" stroke-width="2" stroke-dasharray="{dash}"/><text x="{}" y="46" font-size="12">{}</text>"#,
            coordinate(lx),
            coordinate(lx + 22.0),
            coordinate(lx + 28.0),
            text
        );
        lx += 40.0 + text_width(text, 12.0);
    }
    for (index, panel) in panels.iter().enumerate() {
        let (row, column) = (index / columns, index % columns);
        let finite: Vec<f64> = panel
            .values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        let (lo, hi) = finite
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        let (lo, hi) = if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi > lo {
            (lo, hi)
        } else {
            let pad = 0.5 * lo.abs().max(1e-12);
            (lo - pad, hi + pad)
        };
        let bins = ((finite.len() as f64).sqrt().ceil() as usize).clamp(1, 60);
        let mut counts = vec![0usize; bins];
        for v in &finite {
            let k = (((v - lo) / (hi - lo)) * bins as f64).floor() as usize;
            if let Some(c) = counts.get_mut(k.min(bins - 1)) {
                *c += 1;
            }
        }
        let top_count = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
        let frame = Frame::from_rect(
            (
                pad_left + column as f64 * (panel_w + 90.0),
                pad_top + row as f64 * (panel_h + 70.0),
            ),
            (panel_w, panel_h),
            lo..hi,
            0.0..top_count * 1.05,
        );
        let step = (hi - lo) / bins as f64;
        for (k, &count) in counts.iter().enumerate() {
            let x0 = frame.x_pixel(lo + k as f64 * step);
            let x1 = frame.x_pixel(lo + (k + 1) as f64 * step);
            let y = frame.y_pixel(count as f64);
            let _ = writeln!(
                svg,
                r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#9ECAE1" stroke="#3182BD" stroke-width="0.5"/>"##,
                coordinate(x0),
                coordinate(y),
                coordinate((x1 - x0).max(0.0)),
                coordinate((frame.y_pixel(0.0) - y).max(0.0))
            );
        }
        for ((_, colour, dash), &q) in marks.iter().zip(&panel.quantiles) {
            if !q.is_finite() {
                continue;
            }
            let x = frame.x_pixel(q);
            let _ = writeln!(
                svg,
                r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="{colour}" stroke-width="2" stroke-dasharray="{dash}"/>"#,
                coordinate(x),
                coordinate(frame.top),
                coordinate(frame.bottom)
            );
        }
        axes(&frame, &mut svg, &panel.label, "samples");
    }
    svg.push_str("</svg>\n");
    svg
}
