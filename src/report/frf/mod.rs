//! The text of a driven model's steady state in `vib analyze` and of
//! `vib frf`: per-frequency amplitudes and phase lags, the magnification,
//! the particular and total responses, the sweep table, resonance peaks
//! with half-power bandwidth, and antiresonances.

mod json;
mod number;

use std::fmt::Write;

pub use json::{sweep_json, write_sweep_json};
use number::{push_number, push_padded};

use crate::analysis::Named;
use crate::analysis::forced::{FrequencySweep, SteadyState};
use crate::analysis::format_number;
use crate::model::Model;

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

fn value_of(map: &Named<f64>, name: &str) -> f64 {
    map.get(name).copied().unwrap_or(f64::NAN)
}

/// `Ω = 15 rad/s (2.3873 Hz)`
fn frequency(omega: f64) -> String {
    format!(
        "{} rad/s ({} Hz)",
        format_number(omega),
        format_number(omega / std::f64::consts::TAU)
    )
}

/// A phase in radians with degrees beside it.
fn angle(radians: f64) -> String {
    format!(
        "{} rad ({}°)",
        format_number(radians),
        format_number(radians.to_degrees())
    )
}

/// The steady-state section of the analysis report.
pub fn steady_state_text(out: &mut String, state: &SteadyState, model: &Model) {
    let _ = writeln!(
        out,
        "\nsteady-state response to the harmonic forcing (linearised about equilibrium {}):",
        state.equilibrium + 1
    );
    for (k, row) in state.frequencies.iter().enumerate() {
        let _ = writeln!(out, "  Ω = {}:", frequency(row.omega));
        for c in &model.coords {
            let _ = write!(
                out,
                "    {}: amplitude {}{}, phase lag {}",
                c.name,
                format_number(value_of(&row.amplitude, &c.name)),
                unit_suffix(&c.si_unit),
                angle(value_of(&row.phase_lag, &c.name))
            );
            if let Some(m) = state.magnification.as_ref().and_then(|m| m.get(k)) {
                let _ = write!(out, ", magnification |X|·k/|F| = {}", format_number(*m));
            }
            let _ = writeln!(out);
        }
    }
    let _ = writeln!(out, "  particular solution:");
    for c in &model.coords {
        if let Some(e) = state.expressions.get(&c.name) {
            let _ = writeln!(out, "    {}(t) = {e}", c.name);
        }
    }
    if let (Some(total), Some(c)) = (&state.total, model.coords.first()) {
        let _ = writeln!(
            out,
            "  total response from init (free part from the initial state less the steady state's, plus the steady state):"
        );
        let _ = writeln!(out, "    {}(t) = {total}", c.name);
    }
}

/// The unit of a force on a coordinate of unit `unit` (energy over it).
fn force_unit(unit: &str) -> &'static str {
    match unit {
        "m" => "N",
        "rad" => "N*m",
        "" => "",
        _ => "J/unit",
    }
}

/// The SI unit of a swept parameter: a frequency in rad/s (Hz where it
/// was declared in Hz, whose SI value is the same number).
fn parameter_axis_unit(p: &crate::model::Param) -> String {
    let per_second = crate::model::resolve_unit_text("1/s").map(|u| u.dimension);
    if per_second.is_ok_and(|d| d == p.dimension) {
        return if p.unit.contains("Hz") { "Hz" } else { "rad/s" }.to_string();
    }
    crate::units::si_name(p.dimension).unwrap_or("").to_string()
}

/// The unit of an output's amplitude, by its name.
type UnitOf<'a> = Box<dyn Fn(&str) -> String + 'a>;

/// The text of `vib frf`.
pub fn sweep_text(sweep: &FrequencySweep, model: &Model) -> String {
    let mut bytes = Vec::with_capacity(1024 + sweep.rows.len() * (15 + sweep.outputs().len() * 34));
    // Writing into a Vec cannot fail.
    let _ = write_sweep_text(&mut bytes, sweep, model);
    String::from_utf8(bytes).unwrap_or_default()
}

/// Bytes gathered before they are handed to the writer (whole rows).
const CHUNK: usize = 1 << 16;

/// Writes the text of `vib frf` to `sink` as it is made, in chunks of
/// whole rows (the table of a long sweep is never held whole).
pub fn write_sweep_text(
    sink: &mut dyn std::io::Write,
    sweep: &FrequencySweep,
    model: &Model,
) -> std::io::Result<()> {
    let mut out = String::new();
    if let Some(title) = &model.title {
        let _ = writeln!(out, "{title}");
    }
    let unit_of = |name: &str| super::coordinate_si_unit(model, name);
    let (drive, axis, amplitude_unit): (String, String, UnitOf) =
        match (&sweep.input, &sweep.parameter) {
            (Some(input), _) => {
                let per = force_unit(&unit_of(input));
                (
                    format!("a unit harmonic force on {input} (receptance)"),
                    "ω [rad/s]".to_string(),
                    Box::new(move |name: &str| {
                        let u = unit_of(name);
                        match (u.as_str(), per) {
                            ("", "") => String::new(),
                            (u, "") => u.to_string(),
                            ("", p) => format!("1/{p}"),
                            (u, p) if p.contains('*') => format!("{u}/({p})"),
                            (u, p) => format!("{u}/{p}"),
                        }
                    }),
                )
            }
            (None, Some(p)) => {
                let unit = model
                    .params
                    .iter()
                    .find(|q| q.name == *p)
                    .map(parameter_axis_unit)
                    .unwrap_or_default();
                (
                    format!("the model's harmonic forcing, {p} swept"),
                    if unit.is_empty() {
                        p.clone()
                    } else {
                        format!("{p} [{unit}]")
                    },
                    Box::new(unit_of),
                )
            }
            (None, None) => (String::new(), "ω".to_string(), Box::new(unit_of)),
        };
    let point = sweep
        .equilibrium
        .iter()
        .map(|(name, v)| format!("{name} = {}", format_number(*v)))
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(
        out,
        "frequency response to {drive}, linearised about equilibrium {} ({point})",
        sweep.equilibrium_index + 1
    );
    let mut header = format!("{axis:>14}");
    for name in sweep.outputs() {
        let unit = amplitude_unit(name);
        let amplitude = if unit.is_empty() {
            format!("|{name}|")
        } else {
            format!("|{name}| [{unit}]")
        };
        let _ = write!(
            header,
            "  {amplitude:>16}  {:>14}",
            format!("lag {name} [deg]")
        );
    }
    let _ = writeln!(out, "\n{header}");
    sink.write_all(out.as_bytes())?;
    out.clear();
    let rows = &sweep.rows;
    let columns: Vec<(&[f64], &[f64])> = (0..rows.outputs().len())
        .map(|j| (rows.amplitude(j), rows.phase_lag(j)))
        .collect();
    let mut chunk: Vec<u8> = Vec::with_capacity(CHUNK + 1024);
    for (i, &omega) in rows.omega().iter().enumerate() {
        push_number(&mut chunk, omega, 14);
        for (amplitude, phase_lag) in &columns {
            let a = amplitude.get(i).copied().unwrap_or(f64::NAN);
            let lag = phase_lag.get(i).copied().unwrap_or(f64::NAN);
            chunk.extend_from_slice(b"  ");
            if a.is_nan() {
                push_padded(&mut chunk, b"inf", 16);
            } else {
                push_number(&mut chunk, a, 16);
            }
            chunk.extend_from_slice(b"  ");
            push_number(&mut chunk, lag.to_degrees(), 14);
        }
        chunk.push(b'\n');
        if chunk.len() >= CHUNK {
            sink.write_all(&chunk)?;
            chunk.clear();
        }
    }
    sink.write_all(&chunk)?;
    // A swept parameter that is not in rad/s is named and printed as itself.
    let own_axis = sweep.parameter.is_some() && !axis.ends_with("[rad/s]");
    let omega_name = if own_axis {
        axis.split(' ').next().unwrap_or("ω").to_string()
    } else {
        "ω".to_string()
    };
    let at = |omega: f64| {
        if own_axis {
            format_number(omega)
        } else {
            frequency(omega)
        }
    };
    let _ = writeln!(out, "\nresonance peaks:");
    if sweep.peaks.is_empty() {
        let _ = writeln!(out, "  none in the swept range");
    }
    for p in &sweep.peaks {
        let unit = amplitude_unit(&p.output);
        let band = match (p.bandwidth, p.zeta) {
            (Some(b), Some(z)) => format!(
                ", half-power bandwidth Δω = {} rad/s, ζ ≈ Δω/(2ω) = {}",
                format_number(b),
                format_number(z)
            ),
            _ => ", half-power bandwidth not within the swept range".to_string(),
        };
        let height = if p.amplitude.is_finite() {
            format!(
                "|{}| = {}{}",
                p.output,
                format_number(p.amplitude),
                unit_suffix(&unit)
            )
        } else {
            format!("|{}| unbounded (no damping)", p.output)
        };
        let _ = writeln!(
            out,
            "  {}: {omega_name} = {}, {height}{band}",
            p.output,
            at(p.omega),
        );
    }
    let _ = writeln!(out, "\nantiresonances:");
    if sweep.antiresonances.is_empty() {
        let _ = writeln!(out, "  none in the swept range");
    }
    for a in &sweep.antiresonances {
        let unit = amplitude_unit(&a.output);
        let _ = writeln!(
            out,
            "  {}: {omega_name} = {}, |{}| = {}{}",
            a.output,
            at(a.omega),
            a.output,
            format_number(a.amplitude),
            unit_suffix(&unit)
        );
    }
    sink.write_all(out.as_bytes())
}
