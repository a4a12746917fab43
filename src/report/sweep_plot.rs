//! The `vib sweep --plot` SVG: every mode's ωn against the parameter on the
//! upper panel and its ζ on the lower one, one colour and one legend entry
//! per branch and mode, a marker at every sample, the legend in its own
//! column right of the panels. When the parameter is a speed it is a
//! Campbell diagram: forward whirl drawn solid with filled markers,
//! backward whirl dashed with open markers, and the 1× line ω = Ω.
//!
//! plotters draws the frames; the curves, markers and the legend are
//! written at sub-pixel precision by [`crate::report::plot::curve`].

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::sweep::{Sweep, Whirl};
use crate::report::plot::colour;
use crate::report::plot::curve::{Frame, LegendEntry, Overlay, Stroke, Swatch};

/// Width and height in pixels.
pub const SIZE: (u32, u32) = (960, 680);

/// Width of the legend column.
pub const LEGEND_WIDTH: u32 = 250;

/// The dashes of a backward-whirl curve.
const BACKWARD_DASH: &str = "6,4";
/// The dashes of the 1× line.
const ONE_X_DASH: &str = "3,6";
/// The 1× line's grey (black at 55 % on white).
const ONE_X_GREY: RGBColor = RGBColor(115, 115, 115);
/// The forward/backward legend swatches' grey (black at 70 %).
const WHIRL_GREY: RGBColor = RGBColor(77, 77, 77);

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

fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().into()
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
    let overlay = {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        let overlay = draw(&root, result, &curves).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
        overlay
    };
    Ok(overlay.finish(svg))
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

fn draw(
    root: &Area<'_>,
    result: &Sweep,
    curves: &[Curve],
) -> Result<Overlay, Box<dyn std::error::Error>> {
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
    let root = root.margin(12, 0, 0, 0);
    let root = root.titled(&title, font(20))?;
    let (panels, _) = root.split_horizontally(SIZE.0 - LEGEND_WIDTH);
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
    let mut overlay = Overlay::default();
    let top = panel(
        &mut overlay,
        &upper,
        result,
        curves,
        (x_range.clone(), omega_range.clone()),
        (&x_label, "ωn [rad/s]"),
        |sample| sample.1,
        campbell,
    )?;
    panel(
        &mut overlay,
        &lower,
        result,
        curves,
        (x_range, zeta_range),
        (&x_label, "ζ [-]"),
        |sample| sample.2,
        false,
    )?;
    let legend_left = f64::from(SIZE.0 - LEGEND_WIDTH) + 12.0;
    overlay.legend_entries(
        legend_left,
        top,
        &legend(curves, campbell, &result.parameter),
    );
    Ok(overlay)
}

/// Draws one panel's frame with plotters and its curves and markers into
/// `overlay`; returns the top of its plotting area.
#[allow(clippy::too_many_arguments)]
fn panel(
    overlay: &mut Overlay,
    area: &Area,
    result: &Sweep,
    curves: &[Curve],
    (x_range, y_range): (std::ops::Range<f64>, std::ops::Range<f64>),
    (x_label, y_label): (&str, &str),
    y_of: impl Fn(&Sample) -> Option<f64>,
    campbell: bool,
) -> Result<f64, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x_range.clone(), y_range.clone())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(10)
        .y_labels(8)
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.12))
        .axis_style(BLACK.stroke_width(1))
        .label_style(font(13))
        .axis_desc_style(font(15))
        // Tick labels a little away from their ticks.
        .set_all_tick_mark_size(4)
        .x_label_offset(0)
        .y_label_offset(0)
        .draw()?;
    let frame = Frame::new(
        chart.plotting_area().get_pixel_range(),
        x_range.clone(),
        y_range,
        false,
    );
    let clip = overlay.area(&frame);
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
        let stroke = Stroke {
            colour: ONE_X_GREY,
            width: 1.5,
            dash: Some(ONE_X_DASH),
        };
        overlay.line(&frame, &clip, "1× line", &[(a, si(a)), (b, si(b))], stroke);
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
        for (whirl, points) in &runs {
            let dash = (*whirl == Some(Whirl::Backward)).then_some(BACKWARD_DASH);
            let stroke = Stroke {
                colour,
                width: 2.0,
                dash,
            };
            overlay.line(&frame, &clip, &curve.label, points, stroke);
        }
        for sample in &curve.samples {
            let Some(y) = y_of(sample).filter(|y| y.is_finite()) else {
                continue;
            };
            let open = campbell && sample.3 == Some(Whirl::Backward);
            overlay.marker(&frame, &clip, (sample.0, y), 3.5, colour, open);
        }
    }
    Ok(frame.top)
}

/// The legend: one entry per drawn curve, then for a Campbell diagram the
/// whirl styles and the 1× line.
fn legend(curves: &[Curve], campbell: bool, parameter: &str) -> Vec<LegendEntry> {
    // Only curves that are drawn get an entry (a branch whose modes never
    // have a frequency or a ζ draws nothing).
    let drawn = |curve: &Curve| {
        curve
            .samples
            .iter()
            .any(|s| s.1.is_some_and(f64::is_finite) || s.2.is_some_and(f64::is_finite))
    };
    let mut entries: Vec<LegendEntry> = curves
        .iter()
        .enumerate()
        .filter(|(_, c)| drawn(c))
        .map(|(index, curve)| LegendEntry {
            name: curve.label.clone(),
            colour: colour(index),
            swatch: Swatch::Line(None),
        })
        .collect();
    if campbell {
        entries.extend([
            LegendEntry {
                name: "forward whirl".to_string(),
                colour: WHIRL_GREY,
                swatch: Swatch::Marked {
                    dash: None,
                    open: false,
                },
            },
            LegendEntry {
                name: "backward whirl".to_string(),
                colour: WHIRL_GREY,
                swatch: Swatch::Marked {
                    dash: Some(BACKWARD_DASH),
                    open: true,
                },
            },
            LegendEntry {
                name: format!("1× line: ω = {parameter}"),
                colour: ONE_X_GREY,
                swatch: Swatch::Line(Some(ONE_X_DASH)),
            },
        ]);
    }
    entries
}
