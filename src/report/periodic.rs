//! The text and JSON of `vib backbone` and `vib frf --nonlinear` (spec
//! §3.9, §4.1): positions in the coordinates' declared units, the swept
//! parameter in its own, folds and jumps with nine significant digits
//! (they are located to 1e-8).

use std::fmt::Write;

use crate::analysis::format_number;
use crate::analysis::periodic::forced::{PointKind, ResponseEnd};
use crate::analysis::periodic::{
    Backbone, BackboneEnd, BifurcationKind, JumpDirection, NonlinearResponse, OrbitStability,
};
use crate::format::format_significant;
use crate::mechanics::full_jacobian::LeftOut;
use crate::model::Model;

fn unit_of(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// A coordinate's value in its declared unit, with the unit.
fn position(model: &Model, j: usize, si: f64, digits: usize) -> String {
    match model.coords.get(j) {
        Some(c) => {
            let value = si / c.unit_scale;
            let text = if digits > 5 {
                format_significant(value, digits)
            } else {
                format_number(value)
            };
            format!("{text}{}", unit_of(&c.unit))
        }
        None => format_number(si),
    }
}

/// The JSON of `vib backbone --json`, with its final newline.
pub fn backbone_json(backbone: &Backbone) -> String {
    let mut text = serde_json::to_string_pretty(backbone).unwrap_or_default();
    text.push('\n');
    text
}

/// The JSON of `vib frf --nonlinear --json`, with its final newline.
pub fn response_json(response: &NonlinearResponse) -> String {
    let mut text = serde_json::to_string_pretty(response).unwrap_or_default();
    text.push('\n');
    text
}

fn left_out_words(left_out: &[LeftOut]) -> Vec<&'static str> {
    left_out
        .iter()
        .map(|l| match l {
            LeftOut::Dissipation => "the dissipation",
            LeftOut::TimeForces => "the time-dependent forces",
            LeftOut::VelocityForces => "the velocity-dependent forces",
        })
        .collect()
}

/// Why a backbone stops, in words.
fn end_words(end: BackboneEnd) -> &'static str {
    match end {
        BackboneEnd::To => "at the amplitude asked for",
        BackboneEnd::Range => "at the edge of the coordinate's range",
        BackboneEnd::Separatrix => {
            "near a separatrix: the orbits approach a saddle and the period grows without bound"
        }
        BackboneEnd::UnboundedPeriod => "where the period grows without bound",
        BackboneEnd::Fold => "at a fold: the amplitude reaches its largest value on the family",
        BackboneEnd::NoConvergence => "where the continuation could not go on",
    }
}

/// The text of `vib backbone`.
pub fn backbone_text(backbone: &Backbone, model: &Model) -> String {
    let mut out = String::new();
    let lead = backbone.lead;
    let lead_name = model
        .coords
        .get(lead)
        .map(|c| c.name.as_str())
        .unwrap_or("?");
    let _ = writeln!(
        out,
        "backbone of mode {} (free periodic motions of the full equations, by shooting):",
        backbone.mode
    );
    let point: Vec<String> = backbone
        .equilibrium
        .iter()
        .enumerate()
        .map(|(j, (name, v))| format!("{name} = {}", position(model, j, *v, 5)))
        .collect();
    let _ = writeln!(out, "  about the equilibrium {}", point.join(", "));
    let _ = writeln!(
        out,
        "  linear: ω_n = {} rad/s, period {} s; amplitude of {lead_name} (max |{lead_name} − {lead_name}0|)",
        format_number(backbone.omega_n),
        format_number(std::f64::consts::TAU / backbone.omega_n)
    );
    let words = left_out_words(&backbone.left_out);
    if !words.is_empty() {
        let _ = writeln!(
            out,
            "  the backbone is that of the conservative part: {} left out",
            words.join(" and ")
        );
    }
    let unit = model
        .coords
        .get(lead)
        .map(|c| unit_of(&c.unit))
        .unwrap_or_default();
    let mut header = format!(
        "\n  {:>12}  {:>12}  {:>12}  {:>9}",
        format!("{lead_name}{}", bracket(&unit)),
        "ω [rad/s]",
        "T [s]",
        "ω/ω_n"
    );
    let others: Vec<usize> = (0..model.coords.len()).filter(|&j| j != lead).collect();
    for &j in &others {
        let c = &model.coords[j];
        let _ = write!(
            header,
            "  {:>12}",
            format!("{}{}", c.name, bracket(&unit_of(&c.unit)))
        );
    }
    let _ = writeln!(out, "{header}");
    for p in &backbone.points {
        let scale = model.coords.get(lead).map(|c| c.unit_scale).unwrap_or(1.0);
        let _ = write!(
            out,
            "  {:>12}  {:>12}  {:>12}  {:>9}",
            format_number(p.amplitude / scale),
            format_number(p.omega),
            format_significant(p.period, 9),
            format_significant(p.ratio, 6)
        );
        for &j in &others {
            let c = &model.coords[j];
            let v = p.amplitudes.get(&c.name).copied().unwrap_or(f64::NAN);
            let _ = write!(out, "  {:>12}", format_number(v / c.unit_scale));
        }
        out.push('\n');
    }
    let _ = writeln!(out, "\n  the family ends {}", end_words(backbone.end));
    out
}

fn bracket(unit: &str) -> String {
    let unit = unit.trim();
    if unit.is_empty() {
        String::new()
    } else {
        format!(" [{unit}]")
    }
}

/// The swept parameter's value in its declared unit.
fn parameter_value(model: &Model, name: &str, si: f64, digits: usize) -> String {
    let p = model.params.iter().find(|p| p.name == name);
    let (scale, unit) = p
        .map(|p| (p.unit_scale, p.unit.as_str()))
        .unwrap_or((1.0, ""));
    let value = si / scale;
    let text = if digits > 5 {
        format_significant(value, digits)
    } else {
        format_number(value)
    };
    format!("{text}{}", unit_of(unit))
}

/// The text of `vib frf --nonlinear`.
pub fn response_text(response: &NonlinearResponse, model: &Model) -> String {
    let mut out = String::new();
    let name = response.parameter.as_str();
    let (start, stop) = response.range;
    let _ = writeln!(
        out,
        "nonlinear frequency response: periodic steady states of the full equations (shooting, \
         continued in {name} from {} to {})",
        parameter_value(model, name, start, 5),
        parameter_value(model, name, stop, 5)
    );
    let point: Vec<String> = response
        .names
        .iter()
        .zip(&response.equilibrium)
        .enumerate()
        .map(|(j, (n, v))| format!("{n} = {}", position(model, j, *v, 5)))
        .collect();
    let _ = writeln!(out, "  about the equilibrium {}", point.join(", "));
    let unit = model
        .params
        .iter()
        .find(|p| p.name == name)
        .map(|p| bracket(&p.unit))
        .unwrap_or_default();
    let mut header = format!("\n  {:>12}", format!("{name}{unit}"));
    for c in &model.coords {
        let u = bracket(&unit_of(&c.unit));
        let _ = write!(
            header,
            "  {:>12}  {:>12}  {:>10}",
            format!("{}{u}", c.name),
            format!("{}₁{u}", c.name),
            format!("lag {} [°]", c.name)
        );
    }
    let _ = writeln!(out, "{header}  {:>9}  {:>9}", "max |μ|", "stability");
    for branch in &response.branches {
        for p in &branch.points {
            let scale = model
                .params
                .iter()
                .find(|q| q.name == name)
                .map(|q| q.unit_scale)
                .unwrap_or(1.0);
            let _ = write!(out, "  {:>12}", format_number(p.omega / scale));
            for c in &model.coords {
                let a = p.amplitude.get(&c.name).copied().unwrap_or(f64::NAN);
                let h = p.harmonic.get(&c.name).copied().unwrap_or([f64::NAN; 2]);
                let _ = write!(
                    out,
                    "  {:>12}  {:>12}  {:>10}",
                    format_number(a / c.unit_scale),
                    format_number(h[0] / c.unit_scale),
                    format_number(h[1].to_degrees())
                );
            }
            let largest = p
                .multipliers
                .iter()
                .map(|m| m.re.hypot(m.im))
                .fold(0.0f64, f64::max);
            let stability = match p.stability {
                OrbitStability::Stable => "stable",
                OrbitStability::Unstable => "unstable",
            };
            let mark = match p.kind {
                PointKind::Fold => "  fold",
                PointKind::Bifurcation => "  bifurcation",
                _ => "",
            };
            let _ = writeln!(
                out,
                "  {:>9}  {:>9}{mark}",
                format_number(largest),
                stability
            );
        }
    }
    if response.folds.is_empty() {
        let _ = writeln!(out, "\n  folds: none in this range");
    } else {
        let _ = writeln!(out, "\n  folds (a real multiplier through +1):");
        for fold in &response.folds {
            let amplitudes: Vec<String> = fold
                .amplitude
                .iter()
                .enumerate()
                .map(|(j, (n, a))| format!("{n} = {}", position(model, j, *a, 5)))
                .collect();
            let _ = writeln!(
                out,
                "    {name} = {}: {}",
                parameter_value(model, name, fold.omega, 9),
                amplitudes.join(", ")
            );
        }
    }
    if !response.jumps.is_empty() {
        let _ = writeln!(out, "\n  jumps:");
        for jump in &response.jumps {
            let sweep = if jump.sweeping_up { "up" } else { "down" };
            let direction = match jump.direction {
                JumpDirection::Up => "up",
                JumpDirection::Down => "down",
            };
            let change: Vec<String> = jump
                .from
                .iter()
                .enumerate()
                .map(|(j, (n, a))| {
                    let to = jump.to.get(n).copied().unwrap_or(f64::NAN);
                    format!(
                        "{n} {} → {}",
                        position(model, j, *a, 5),
                        position(model, j, to, 5)
                    )
                })
                .collect();
            let _ = writeln!(
                out,
                "    sweeping {sweep}, the response jumps {direction} at {name} = {}: {}",
                parameter_value(model, name, jump.omega, 9),
                change.join(", ")
            );
        }
    }
    for b in &response.bifurcations {
        let kind = match b.kind {
            BifurcationKind::PeriodDoubling => "period doubling (a multiplier through −1)",
            BifurcationKind::NeimarkSacker => {
                "Neimark–Sacker (a complex pair of multipliers through the unit circle)"
            }
        };
        let _ = writeln!(
            out,
            "  {kind} at {name} = {}",
            parameter_value(model, name, b.omega, 9)
        );
    }
    for (a, b) in &response.quasi_periodic {
        let _ = writeln!(
            out,
            "  no stable periodic response between {name} = {} and {}: quasi-periodic motion",
            parameter_value(model, name, *a, 9),
            parameter_value(model, name, *b, 9)
        );
    }
    match response.end {
        ResponseEnd::Stop | ResponseEnd::Fold => {}
        ResponseEnd::TurnedBack => {
            let _ = writeln!(
                out,
                "\n  the branch turned back past the start and was left there"
            );
        }
        ResponseEnd::NoConvergence => {
            let _ = writeln!(
                out,
                "\n  the continuation could not go on past the last point (the response is not followed to the end of the range)"
            );
        }
        ResponseEnd::Budget => {
            let _ = writeln!(
                out,
                "\n  the point budget ran out before the end of the range"
            );
        }
    }
    out
}
