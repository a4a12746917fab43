//! The `vib sweep --plot` SVG: every mode's ωn against the parameter on the
//! upper panel and its ζ on the lower one, one colour and one legend entry
//! per branch and mode, a marker at every sample, the legend in its own
//! column right of the panels. When the parameter is a speed it is a
//! Campbell diagram: forward whirl drawn solid with filled markers,
//! backward whirl dashed with open markers, and the 1× line ω = Ω.
//!
//! Drawn with plotters on a canvas [`SCALE`] times the displayed size (the
//! SVG's `viewBox`), so every coordinate has a quarter-pixel resolution.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::sweep::{Sweep, Whirl};
use crate::report::plot::colour;

/// Displayed width and height in pixels.
pub const SIZE: (u32, u32) = (960, 680);

/// Canvas units per displayed pixel.
pub const SCALE: u32 = 4;

/// Displayed width of the legend column.
pub const LEGEND_WIDTH: u32 = 250;

/// One sample of a curve: x, ωn, ζ, whirl.
type Sample = (f64, Option<f64>, Option<f64>, Option<Whirl>);

/// A run of samples drawn as one line, with its whirl.
type Run = (Option<Whirl>, Vec<(f64, f64)>);

/// One curve: a branch's mode, its samples with their whirl.
struct Curve {
    label: String,
    /// (x in the declared unit, ωn, ζ, whirl) per sample where the mode exists.
    samples: Vec<Sample>,
}

fn s(pixels: f64) -> i32 {
    (pixels * f64::from(SCALE)).round() as i32
}

fn font(size: f64) -> TextStyle<'static> {
    ("sans-serif", size * f64::from(SCALE)).into_font().into()
}

/// The curves of every branch: at each sample a branch's modes continue
/// the curves whose last ωn is nearest (closest pairs first), so that a
/// mode that vanishes for a moment (a rigid-body point) does not make the
/// others change curve; a mode left over starts a new curve.
fn curves(result: &Sweep) -> Vec<Curve> {
    // (branch, slot within the branch, last ωn, curve)
    let mut slots: Vec<(usize, usize, Option<f64>, Curve)> = Vec::new();
    for row in &result.rows {
        let x = result.in_declared_unit(row.value);
        for point in row.points() {
            let modes = &point.equilibrium.modes;
            let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
            for (slot_index, slot) in slots
                .iter()
                .enumerate()
                .filter(|(_, s)| s.0 == point.branch)
            {
                for (mode, m) in modes.iter().enumerate() {
                    let d = match (slot.2, m.omega_n) {
                        (Some(a), Some(b)) => (a - b).abs(),
                        (None, None) => 0.0,
                        _ => f64::INFINITY,
                    };
                    pairs.push((d, slot_index, mode));
                }
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let mut slot_of: Vec<Option<usize>> = vec![None; modes.len()];
            let mut used: Vec<usize> = Vec::new();
            for (_, slot_index, mode) in pairs {
                if used.contains(&slot_index) || slot_of.get(mode).is_none_or(Option::is_some) {
                    continue;
                }
                used.push(slot_index);
                if let Some(entry) = slot_of.get_mut(mode) {
                    *entry = Some(slot_index);
                }
            }
            // A mode whose frequency passes through 0 here is a pair of zero
            // eigenvalues, no complex mode: its curve goes through ω = 0.
            let zero_pairs = point
                .equilibrium
                .eigenvalues
                .iter()
                .filter(|z| z.re == 0.0 && z.im == 0.0)
                .count()
                / 2;
            let mut waiting: Vec<usize> = slots
                .iter()
                .enumerate()
                .filter(|(index, slot)| {
                    slot.0 == point.branch && slot.2.is_some() && !used.contains(index)
                })
                .map(|(index, _)| index)
                .collect();
            waiting.sort_by(|a, b| {
                let last = |i: &usize| slots.get(*i).and_then(|s| s.2).unwrap_or(f64::INFINITY);
                last(a).total_cmp(&last(b))
            });
            for &index in waiting.iter().take(zero_pairs) {
                if let Some(slot) = slots.get_mut(index) {
                    slot.2 = Some(0.0);
                    slot.3.samples.push((x, Some(0.0), None, None));
                }
            }
            for (mode, m) in modes.iter().enumerate() {
                let whirl = point.whirl.get(mode).copied().flatten();
                let sample = (x, m.omega_n, m.zeta, whirl);
                let slot_index = match slot_of.get(mode).copied().flatten() {
                    Some(index) => index,
                    None => {
                        let within = slots.iter().filter(|s| s.0 == point.branch).count();
                        slots.push((
                            point.branch,
                            within,
                            None,
                            Curve {
                                label: format!(
                                    "{}, mode {}",
                                    super::sweep::branch_label(result, point.branch),
                                    within + 1
                                ),
                                samples: Vec::new(),
                            },
                        ));
                        slots.len() - 1
                    }
                };
                if let Some(slot) = slots.get_mut(slot_index) {
                    slot.2 = m.omega_n;
                    slot.3.samples.push(sample);
                }
            }
        }
    }
    slots.sort_by_key(|s| (s.0, s.1));
    slots.into_iter().map(|s| s.3).collect()
}

/// A range padded by 5 % (a flat or empty range widened to a unit one).
fn padded(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() || !hi.is_finite() {
        return 0.0..1.0;
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - half)..(hi + half);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad)..(hi + pad)
}

/// Draws the sweep plot and returns the SVG document.
pub fn sweep_plot(result: &Sweep) -> Result<String, String> {
    let curves = curves(result);
    let mut svg = String::new();
    draw(result, &curves, &mut svg).map_err(|e| e.to_string())?;
    let (w, h) = SIZE;
    let header = format!("<svg width=\"{}\" height=\"{}\" ", w * SCALE, h * SCALE);
    let display = format!("<svg width=\"{w}\" height=\"{h}\" ");
    Ok(svg.replacen(&header, &display, 1))
}

type Panel<'a> = DrawingArea<SVGBackend<'a>, Shift>;

fn draw(
    result: &Sweep,
    curves: &[Curve],
    svg: &mut String,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (SIZE.0 * SCALE, SIZE.1 * SCALE)).into_drawing_area();
    root.fill(&WHITE)?;
    let campbell = result.is_speed;
    let what = if campbell {
        format!(
            "Campbell diagram: ωn and ζ against the speed {}",
            result.parameter
        )
    } else {
        format!("ωn and ζ of every mode against {}", result.parameter)
    };
    let title = match &result.title {
        Some(model) => format!("{model}: {what}"),
        None => what,
    };
    // Room above the title: it does not touch the top edge.
    let root = root.margin(s(12.0), 0, 0, 0);
    let root = root.titled(&title, font(20.0))?;
    let (panels, legend) = root.split_horizontally(s(f64::from(SIZE.0 - LEGEND_WIDTH)));
    let height = panels.dim_in_pixel().1;
    let (upper, lower) = panels.split_vertically((f64::from(height) * 0.6) as u32);

    let x_range = padded(result.rows.iter().map(|r| result.in_declared_unit(r.value)));
    let mut omegas: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.samples.iter().filter_map(|s| s.1))
        .collect();
    if omegas.is_empty() {
        omegas.push(0.0);
    }
    let omega_range = padded(omegas.iter().copied().chain(std::iter::once(0.0)));
    let zeta_range = padded(
        curves
            .iter()
            .flat_map(|c| c.samples.iter().filter_map(|s| s.2))
            .chain(std::iter::once(0.0)),
    );
    let x_label = super::sweep::parameter_heading(result);
    panel(
        &upper,
        result,
        curves,
        (x_range.clone(), omega_range.clone()),
        (&x_label, "ωn [rad/s]"),
        |sample| sample.1,
        campbell,
    )?;
    panel(
        &lower,
        result,
        curves,
        (x_range, zeta_range),
        (&x_label, "ζ [-]"),
        |sample| sample.2,
        false,
    )?;
    draw_legend(&legend, curves, campbell, &result.parameter)?;
    root.present()?;
    Ok(())
}

fn panel(
    area: &Panel,
    result: &Sweep,
    curves: &[Curve],
    (x_range, y_range): (std::ops::Range<f64>, std::ops::Range<f64>),
    (x_label, y_label): (&str, &str),
    y_of: impl Fn(&Sample) -> Option<f64>,
    campbell: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .margin(s(10.0))
        .x_label_area_size(s(42.0))
        .y_label_area_size(s(70.0))
        .build_cartesian_2d(x_range.clone(), y_range.clone())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(10)
        .y_labels(8)
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.12))
        .axis_style(BLACK.stroke_width(SCALE))
        .label_style(font(13.0))
        .axis_desc_style(font(15.0))
        // Tick labels a little away from their ticks.
        .set_all_tick_mark_size(s(4.0))
        .x_label_offset(0)
        .y_label_offset(0)
        .draw()?;
    if campbell {
        // The 1× line ω = Ω (Ω in SI, the axis in the declared unit).
        let si = |x: f64| {
            x * if result.unit_scale.is_finite() {
                result.unit_scale
            } else {
                1.0
            }
        };
        let (a, b) = (x_range.start, x_range.end);
        let line = [(a, si(a)), (b, si(b))];
        let style = ShapeStyle::from(BLACK.mix(0.55)).stroke_width(SCALE * 3 / 2);
        chart.draw_series(DashedLineSeries::new(line, s(3.0), s(6.0), style))?;
    }
    for (index, curve) in curves.iter().enumerate() {
        let colour = colour(index);
        // Runs of consecutive samples with a value and one whirl.
        let mut runs: Vec<Run> = Vec::new();
        let mut previous: Option<(f64, Option<Whirl>)> = None;
        for sample in &curve.samples {
            let Some(y) = y_of(sample).filter(|y| y.is_finite()) else {
                previous = None;
                continue;
            };
            let whirl = if campbell { sample.3 } else { None };
            match runs.last_mut() {
                Some((w, points)) if previous.is_some() && *w == whirl => {
                    points.push((sample.0, y))
                }
                _ => {
                    let mut points = Vec::new();
                    // Join a change of whirl to the last point of the run before.
                    if let (Some(_), Some((_, last))) = (previous, runs.last())
                        && let Some(&p) = last.last()
                    {
                        points.push(p);
                    }
                    points.push((sample.0, y));
                    runs.push((whirl, points));
                }
            }
            previous = Some((y, whirl));
        }
        let line = ShapeStyle::from(colour).stroke_width(SCALE * 2);
        for (whirl, points) in &runs {
            if *whirl == Some(Whirl::Backward) {
                chart.draw_series(DashedLineSeries::new(points.clone(), s(6.0), s(4.0), line))?;
            } else {
                chart.draw_series(LineSeries::new(points.iter().copied(), line))?;
            }
        }
        for sample in &curve.samples {
            let Some(y) = y_of(sample).filter(|y| y.is_finite()) else {
                continue;
            };
            let open = campbell && sample.3 == Some(Whirl::Backward);
            let fill = if open {
                ShapeStyle::from(WHITE).filled()
            } else {
                ShapeStyle::from(colour).filled()
            };
            let edge = ShapeStyle::from(colour).stroke_width(SCALE);
            chart.draw_series(std::iter::once(
                EmptyElement::at((sample.0, y))
                    + Circle::new((0, 0), s(3.5), fill)
                    + Circle::new((0, 0), s(3.5), edge),
            ))?;
        }
    }
    Ok(())
}

fn draw_legend(
    area: &Panel,
    curves: &[Curve],
    campbell: bool,
    parameter: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let x0 = s(12.0);
    let mut y = s(40.0);
    let step = s(22.0);
    // Only curves that are drawn get an entry (a branch whose modes never
    // have a frequency or a ζ draws nothing).
    let drawn = |curve: &Curve| {
        curve
            .samples
            .iter()
            .any(|s| s.1.is_some_and(f64::is_finite) || s.2.is_some_and(f64::is_finite))
    };
    for (index, curve) in curves.iter().enumerate().filter(|(_, c)| drawn(c)) {
        let colour = colour(index);
        area.draw(&Rectangle::new(
            [(x0, y - s(4.0)), (x0 + s(20.0), y + s(4.0))],
            colour.filled(),
        ))?;
        area.draw(&Text::new(
            curve.label.clone(),
            (x0 + s(28.0), y - s(7.0)),
            font(13.0),
        ))?;
        y += step;
    }
    if campbell {
        y += step / 2;
        let grey = BLACK.mix(0.7);
        let solid = ShapeStyle::from(grey).stroke_width(SCALE * 2);
        area.draw(&PathElement::new(vec![(x0, y), (x0 + s(20.0), y)], solid))?;
        area.draw(&Circle::new((x0 + s(10.0), y), s(3.5), grey.filled()))?;
        area.draw(&Text::new(
            "forward whirl",
            (x0 + s(28.0), y - s(7.0)),
            font(13.0),
        ))?;
        y += step;
        for k in 0..2 {
            let a = x0 + k * s(12.0);
            area.draw(&PathElement::new(vec![(a, y), (a + s(7.0), y)], solid))?;
        }
        area.draw(&Circle::new((x0 + s(10.0), y), s(3.5), WHITE.filled()))?;
        area.draw(&Circle::new(
            (x0 + s(10.0), y),
            s(3.5),
            grey.stroke_width(SCALE),
        ))?;
        area.draw(&Text::new(
            "backward whirl",
            (x0 + s(28.0), y - s(7.0)),
            font(13.0),
        ))?;
        y += step;
        let thin = ShapeStyle::from(BLACK.mix(0.55)).stroke_width(SCALE * 3 / 2);
        for k in 0..3 {
            let a = x0 + k * s(8.0);
            area.draw(&PathElement::new(vec![(a, y), (a + s(4.0), y)], thin))?;
        }
        area.draw(&Text::new(
            format!("1× line: ω = {parameter}"),
            (x0 + s(28.0), y - s(7.0)),
            font(13.0),
        ))?;
    }
    Ok(())
}
