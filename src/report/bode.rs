//! The Bode diagram of `vib frf --plot`: |X| on a logarithmic axis above the
//! phase lag in degrees (unwrapped: continuous along the sweep), one curve
//! per output coordinate drawn at sub-pixel precision, ω in rad/s with a
//! Hz axis on top, peaks and antiresonances marked, and the legend in a
//! strip above the panels so that it never covers a curve.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::forced::FrequencySweep;
use crate::analysis::format_number;
use crate::model::Model;
use crate::report::plot::PlotError;
use crate::report::plot::curve::{Frame, Overlay};

/// Width and height of the diagram in pixels.
const SIZE: (u32, u32) = (900, 720);

/// Height of the strip holding the title and the legend.
const HEADER: u32 = 60;

/// Lowest decade shown below the largest amplitude: the zeros of an
/// undamped antiresonance would otherwise stretch the axis without end.
const DECADES: f64 = 8.0;

use crate::report::plot::colour;

/// One output's curves.
struct Curve {
    name: String,
    amplitude: Vec<(f64, f64)>,
    /// The phase lag in degrees, unwrapped: continuous along the sweep.
    lag: Vec<(f64, f64)>,
}

fn curves(sweep: &FrequencySweep) -> Vec<Curve> {
    let rows = &sweep.rows;
    sweep
        .outputs()
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let mut amplitude = Vec::new();
            let mut lag = Vec::new();
            let samples = rows
                .omega()
                .iter()
                .zip(rows.amplitude(j).iter().zip(rows.phase_lag(j)));
            for (&omega, (&a, &p)) in samples {
                if a.is_finite() && a > 0.0 {
                    amplitude.push((omega, a));
                }
                if p.is_finite() {
                    lag.push((omega, p.to_degrees()));
                }
            }
            let poles: Vec<f64> = sweep
                .peaks
                .iter()
                .filter(|p| p.output == *name)
                .map(|p| p.omega)
                .collect();
            let zeros: Vec<f64> = sweep
                .antiresonances
                .iter()
                .filter(|m| m.output == *name)
                .map(|m| m.omega)
                .collect();
            Curve {
                name: name.clone(),
                amplitude,
                lag: unwrap_lag(&lag, &poles, &zeros),
            }
        })
        .collect()
}

/// The phase lag (degrees, against ω in sweep order) made continuous:
/// each sample is moved by whole turns to lie within half a turn of the
/// one before. A jump of exactly half a turn (an undamped resonance or
/// antiresonance between two samples, where the response changes sign) is
/// ambiguous: a resonance crossed adds half a turn of lag, an antiresonance
/// takes it away.
fn unwrap_lag(lag: &[(f64, f64)], poles: &[f64], zeros: &[f64]) -> Vec<(f64, f64)> {
    /// How close to half a turn a jump is taken as a sign change.
    const HALF_TURN_TOLERANCE: f64 = 1.0;
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(lag.len());
    let mut offset = 0.0;
    for &(omega, degrees) in lag {
        let Some(&(previous_omega, previous)) = out.last() else {
            out.push((omega, degrees));
            continue;
        };
        let mut value = degrees + offset;
        let turns = ((value - previous) / 360.0).round();
        value -= 360.0 * turns;
        let between = |w: &f64| {
            let (a, b) = (previous_omega.min(omega), previous_omega.max(omega));
            a < *w && *w <= b
        };
        let jump = value - previous;
        if (jump.abs() - 180.0).abs() < HALF_TURN_TOLERANCE {
            let pole = poles.iter().any(between);
            let zero = zeros.iter().any(between);
            let rising = omega > previous_omega;
            // Which way the lag should move here, along increasing ω.
            let up = match (pole, zero) {
                (true, false) => Some(rising),
                (false, true) => Some(!rising),
                _ => None,
            };
            match up {
                Some(true) if jump < 0.0 => value += 360.0,
                Some(false) if jump > 0.0 => value -= 360.0,
                _ => {}
            }
        }
        offset = value - degrees;
        out.push((omega, value));
    }
    out
}

/// Draws the Bode diagram of a sweep and returns the SVG document.
pub fn bode_plot(sweep: &FrequencySweep, model: &Model) -> Result<String, PlotError> {
    let curves = curves(sweep);
    let omegas: Vec<f64> = sweep
        .rows
        .omega()
        .iter()
        .copied()
        .filter(|w| w.is_finite())
        .collect();
    let (Some(&first), Some(&last)) = (omegas.first(), omegas.last()) else {
        return Err(PlotError::NoFinitePoint);
    };
    let (mut lo, mut hi) = (first.min(last), first.max(last));
    if hi <= lo {
        lo -= 0.5 * lo.abs().max(1.0);
        hi += 0.5 * hi.abs().max(1.0);
    }
    let largest = curves
        .iter()
        .flat_map(|c| c.amplitude.iter().map(|p| p.1))
        .fold(0.0f64, f64::max);
    if !(largest > 0.0 && largest.is_finite()) {
        return Err(PlotError::NoFinitePoint);
    }
    let smallest = curves
        .iter()
        .flat_map(|c| c.amplitude.iter().map(|p| p.1))
        .fold(largest, f64::min)
        .max(largest * 10f64.powf(-DECADES));
    let (y_lo, y_hi) = if smallest < largest {
        (smallest / 1.5, largest * 1.5)
    } else {
        (largest / 10.0, largest * 10.0)
    };
    let lag_range = lag_range(&curves);
    let mut svg = String::new();
    let overlay = {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        let overlay = draw(
            &root,
            sweep,
            model,
            &curves,
            (lo, hi),
            (y_lo, y_hi),
            lag_range.clone(),
        )
        .map_err(|e| PlotError::Drawing(e.to_string()))?;
        root.present()
            .map_err(|e| PlotError::Drawing(e.to_string()))?;
        overlay
    };
    Ok(overlay.finish(svg))
}

/// The phase axis: whole quarter turns around the unwrapped lags, a little
/// more so that no curve runs along the frame.
fn lag_range(curves: &[Curve]) -> std::ops::Range<f64> {
    let lags = || curves.iter().flat_map(|c| c.lag.iter().map(|p| p.1));
    let low = lags().fold(0.0f64, f64::min);
    let high = lags().fold(0.0f64, f64::max);
    let low = (low / 90.0).floor() * 90.0;
    let high = ((high / 90.0).ceil() * 90.0).max(low + 180.0);
    let pad = 0.05 * (high - low);
    (low - pad)..(high + pad)
}

#[allow(clippy::too_many_arguments)]
fn draw(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    sweep: &FrequencySweep,
    model: &Model,
    curves: &[Curve],
    (lo, hi): (f64, f64),
    (y_lo, y_hi): (f64, f64),
    lag_range: std::ops::Range<f64>,
) -> Result<Overlay, Box<dyn std::error::Error>> {
    let mut overlay = Overlay::default();
    root.fill(&WHITE)?;
    let (header, body) = root.split_vertically(HEADER);
    let title = match (&sweep.input, &sweep.parameter) {
        (Some(input), _) => format!("Frequency response to a unit force on {input}"),
        (None, Some(p)) => format!("Frequency response, {p} swept"),
        _ => "Frequency response".to_string(),
    };
    let title = match &model.title {
        Some(t) => format!("{t}: {title}"),
        None => title,
    };
    header.draw(&Text::new(title, (20, 8), ("sans-serif", 20).into_font()))?;
    let mut x = 20;
    for (i, c) in curves.iter().enumerate() {
        header.draw(&Rectangle::new([(x, 40), (x + 22, 46)], colour(i).filled()))?;
        let label = format!("|{}|, lag {}", c.name, c.name);
        header.draw(&Text::new(
            label.clone(),
            (x + 28, 35),
            ("sans-serif", 15).into_font(),
        ))?;
        x += 40 + 8 * label.chars().count() as i32;
    }
    header.draw(&Text::new(
        "● peak   ▲ antiresonance".to_string(),
        (x.max(560), 35),
        ("sans-serif", 15).into_font(),
    ))?;
    let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 * 57 / 100);
    let x_axis = match &sweep.parameter {
        Some(p) => format!("{p} = ω [rad/s]"),
        None => "ω [rad/s]".to_string(),
    };
    let unit = |name: &str| super::coordinate_si_unit(model, name);
    let amplitude_label = if let Some(input) = &sweep.input {
        // The receptance: the output's unit per the input's force unit.
        let force = match unit(input).as_str() {
            "" => String::new(),
            "m" => "N".to_string(),
            "rad" => "N*m".to_string(),
            other => format!("(J/{other})"),
        };
        let units: Vec<String> = sweep.outputs().iter().map(|o| unit(o)).collect();
        match units.first() {
            Some(u) if !u.is_empty() && !force.is_empty() && units.iter().all(|v| v == u) => {
                format!("|X| per unit force [{u}/{force}] (log)")
            }
            _ => "|X| per unit force (log)".to_string(),
        }
    } else {
        let units: Vec<String> = sweep.outputs().iter().map(|o| unit(o)).collect();
        match units.first() {
            Some(u) if !u.is_empty() && units.iter().all(|v| v == u) => format!("|X| [{u}] (log)"),
            _ => "|X| (log)".to_string(),
        }
    };
    let mut amplitude = ChartBuilder::on(&top)
        .margin_left(15)
        .margin_right(25)
        .margin_top(5)
        .x_label_area_size(0)
        .top_x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(lo..hi, (y_lo..y_hi).log_scale())?
        .set_secondary_coord(
            (lo / std::f64::consts::TAU)..(hi / std::f64::consts::TAU),
            (y_lo..y_hi).log_scale(),
        );
    amplitude
        .configure_mesh()
        .y_desc(amplitude_label)
        .x_labels(10)
        .y_labels(8)
        .y_label_formatter(&|v| format_number(*v))
        .x_label_formatter(&|_| String::new())
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.12))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()?;
    amplitude
        .configure_secondary_axes()
        .x_desc("f [Hz]")
        .x_labels(10)
        .x_label_formatter(&|v| format_number(*v))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()?;
    let frame = Frame::new(
        amplitude.plotting_area().get_pixel_range(),
        lo..hi,
        y_lo..y_hi,
        true,
    );
    let clip = overlay.area(&frame);
    for (i, c) in curves.iter().enumerate() {
        overlay.curve(
            &frame,
            &clip,
            &format!("|{}|", c.name),
            &c.amplitude,
            colour(i),
        );
    }
    let mut labelled: Vec<f64> = Vec::new();
    for p in &sweep.peaks {
        let i = curves.iter().position(|c| c.name == p.output).unwrap_or(0);
        // An undamped peak is infinite: marked at the top of the curves.
        let a = p.amplitude.clamp(y_lo * 1.5, y_hi / 1.5);
        overlay.dot(&frame, (p.omega, a), 5.0, colour(i));
        // Peaks of several outputs at one frequency share one label.
        if labelled
            .iter()
            .any(|w| (w - p.omega).abs() < 0.04 * (hi - lo))
        {
            continue;
        }
        labelled.push(p.omega);
        let a = sweep
            .peaks
            .iter()
            .filter(|q| (q.omega - p.omega).abs() < 0.04 * (hi - lo))
            .map(|q| q.amplitude.clamp(y_lo * 1.5, y_hi / 1.5))
            .fold(a, f64::max);
        if let Some(at) = frame.map((p.omega + 0.012 * (hi - lo), a)) {
            overlay.text(
                at,
                &format!("{} rad/s", format_number(p.omega)),
                13.0,
                "start",
            );
        }
    }
    for m in &sweep.antiresonances {
        let i = curves.iter().position(|c| c.name == m.output).unwrap_or(0);
        let a = m.amplitude.clamp(y_lo * 1.5, y_hi / 1.5);
        overlay.triangle(&frame, (m.omega, a), 6.0, colour(i));
    }
    let mut phase = ChartBuilder::on(&bottom)
        .margin_left(15)
        .margin_right(25)
        .margin_top(10)
        .margin_bottom(5)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(lo..hi, lag_range.clone())?;
    phase
        .configure_mesh()
        .x_desc(x_axis)
        .y_desc("phase lag [deg]")
        .x_labels(10)
        .y_labels(
            ((lag_range.end - lag_range.start) / 90.0)
                .round()
                .clamp(3.0, 12.0) as usize
                + 1,
        )
        .x_label_formatter(&|v| format_number(*v))
        .y_label_formatter(&|v| format_number(*v))
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.12))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()?;
    let frame = Frame::new(
        phase.plotting_area().get_pixel_range(),
        lo..hi,
        lag_range,
        false,
    );
    let clip = overlay.area(&frame);
    for (i, c) in curves.iter().enumerate() {
        overlay.curve(&frame, &clip, &format!("lag {}", c.name), &c.lag, colour(i));
    }
    Ok(overlay)
}
