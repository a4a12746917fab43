//! The printed reports: equations of motion (text, LaTeX, JSON, the
//! derivation of `--steps`) and the analysis report a student reads at a
//! glance. Numbers use one fixed format so output never flickers.

use crate::analysis::driver::{Analysis, Equilibrium};
use crate::analysis::modes::ModalBasis;
use crate::analysis::{FreeResponse, ResponseForm, format_number};
use crate::mechanics::Derived;
use crate::mechanics::linearize::energy_method;
use crate::model::Model;
use crate::symbolic::{Id, Syntax};
use crate::units::Dimension;
use serde_json::{Value, json};
use std::fmt::Write;

fn show(derived: &mut Derived, e: Id, syntax: Syntax) -> String {
    let c = derived.store.collect_motion(e);
    derived.store.print(c, syntax)
}

/// An energy in the shorter of its collected form (`(m1 + m2)*l1^2*θ1'^2/2 + …`)
/// and its form with the common factors taken out (`m*g*l*(1 - cos(θ))`).
fn show_energy(derived: &mut Derived, e: Id, syntax: Syntax) -> String {
    let collected = show(derived, e, syntax);
    let factors = derived.store.factor_common(e);
    let f = derived.store.mul(&factors);
    let factored = derived.store.print(f, syntax);
    if factored.chars().count() < collected.chars().count() {
        factored
    } else {
        collected
    }
}

/// The equations, one per line, `LHS = 0`.
pub fn equations(derived: &Derived, syntax: Syntax) -> String {
    let mut out = String::new();
    for &e in &derived.equations {
        let _ = writeln!(out, "{} = 0", derived.store.print(e, syntax));
    }
    for (name, &phi) in derived
        .constraints
        .names
        .iter()
        .zip(&derived.constraints.phi)
    {
        let equation = derived.store.print(phi, syntax);
        let _ = match syntax {
            Syntax::Latex => writeln!(out, "{equation} = 0 \\quad \\text{{({name})}}"),
            _ => writeln!(out, "{equation} = 0   ({name})"),
        };
    }
    out
}

/// `vib eom --format json`.
pub fn equations_json(model: &Model, derived: &mut Derived) -> Value {
    let e = derived.energies.clone();
    let mut value = json!({
        "coordinates": model.coords.iter().map(|c| json!({"name": c.name, "unit": c.si_unit})).collect::<Vec<_>>(),
        "kinetic": show_energy(derived, e.kinetic, Syntax::Text),
        "potential": show_energy(derived, e.potential, Syntax::Text),
        "dissipation": show_energy(derived, e.dissipation, Syntax::Text),
        "equations": derived.equation_texts(),
    });
    if !derived.constraints.is_empty()
        && let Some(object) = value.as_object_mut()
    {
        let constraints: Vec<Value> = model
            .constraints
            .iter()
            .zip(derived.constraint_texts())
            .map(|(c, equation)| {
                json!({"name": c.name, "multiplier": c.multiplier(), "equation": equation})
            })
            .collect();
        object.insert("constraints".to_string(), Value::Array(constraints));
    }
    value
}

/// The `vib eom --json` text: [`equations_json`], with the derivation in
/// `"steps"` when `steps` is set, pretty-printed and ending in a newline.
pub fn equations_json_text(
    model: &Model,
    derived: &mut Derived,
    steps: bool,
) -> Result<String, serde_json::Error> {
    let mut value = equations_json(model, derived);
    if steps && let Some(object) = value.as_object_mut() {
        object.insert(
            "steps".to_string(),
            Value::String(self::steps(model, derived, Syntax::Text)),
        );
    }
    Ok(format!("{}\n", serde_json::to_string_pretty(&value)?))
}

/// The derivation a student can follow (`vib eom --steps`); in LaTeX each
/// block is an `aligned` environment and headings are `%` comments.
pub fn steps(model: &Model, derived: &mut Derived, syntax: Syntax) -> String {
    let latex = syntax == Syntax::Latex;
    let mut out = String::new();
    let e = derived.energies.clone();
    let _ = writeln!(out, "T = {}", show_energy(derived, e.kinetic, syntax));
    let _ = writeln!(out, "V = {}", show_energy(derived, e.potential, syntax));
    let _ = writeln!(out, "D = {}", show_energy(derived, e.dissipation, syntax));
    let heading = |out: &mut String, text: &str| {
        let _ = writeln!(out);
        let _ = writeln!(out, "{}{text}", if latex { "% " } else { "" });
    };
    let block = |out: &mut String, rows: &[(String, String)]| {
        if latex {
            let _ = writeln!(out, "\\begin{{aligned}}");
            for (label, value) in rows {
                let _ = writeln!(out, "{label} &= {value} \\\\");
            }
            let _ = writeln!(out, "\\end{{aligned}}");
        } else {
            let width = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
            for (label, value) in rows {
                let pad = width - label.chars().count();
                let _ = writeln!(out, "  {label}{} = {value}", " ".repeat(pad));
            }
        }
    };
    let steps = derived.derivations.clone();
    for (i, step) in steps.iter().enumerate() {
        let name = model.coords[i].name.clone();
        let labels: [String; 7] = if latex {
            let q = crate::symbolic::latex_name(&name);
            let dq = crate::symbolic::latex_decorated(&name, "\\dot");
            [
                format!("\\frac{{\\partial T}}{{\\partial {dq}}}"),
                format!("\\frac{{d}}{{dt}} \\frac{{\\partial T}}{{\\partial {dq}}}"),
                format!("\\frac{{\\partial T}}{{\\partial {q}}}"),
                format!("\\frac{{\\partial V}}{{\\partial {q}}}"),
                format!("\\frac{{\\partial D}}{{\\partial {dq}}}"),
                format!("Q_{{{q}}}"),
                format!(
                    "\\frac{{d}}{{dt}} \\frac{{\\partial T}}{{\\partial {dq}}} - \\frac{{\\partial T}}{{\\partial {q}}} + \\frac{{\\partial V}}{{\\partial {q}}} + \\frac{{\\partial D}}{{\\partial {dq}}} - Q_{{{q}}}"
                ),
            ]
        } else {
            let dq = format!("{name}'");
            [
                format!("∂T/∂{dq}"),
                format!("d/dt(∂T/∂{dq})"),
                format!("∂T/∂{name}"),
                format!("∂V/∂{name}"),
                format!("∂D/∂{dq}"),
                format!("Q_{name}"),
                format!("d/dt(∂T/∂{dq}) - ∂T/∂{name} + ∂V/∂{name} + ∂D/∂{dq} - Q_{name}"),
            ]
        };
        heading(&mut out, &format!("Lagrange's equation for {name}:"));
        let values = [
            step.momentum,
            step.momentum_rate,
            step.kinetic_gradient,
            step.potential_gradient,
            step.dissipation_gradient,
            step.force,
        ];
        let mut rows: Vec<(String, String)> = labels
            .iter()
            .zip(values)
            .map(|(l, v)| (l.clone(), show(derived, v, syntax)))
            .collect();
        rows.push((
            labels[6].clone(),
            derived.store.print(derived.equations[i], syntax),
        ));
        block(&mut out, &rows[..6]);
        if latex {
            let _ = writeln!(out, "{} = {} = 0", rows[6].0, rows[6].1);
        } else {
            let _ = writeln!(out, "  {} = 0:", rows[6].0);
            let _ = writeln!(out, "  {} = 0", rows[6].1);
        }
    }
    let conservative = model.coords.len() == 1
        && derived
            .store
            .as_num(e.dissipation)
            .is_some_and(|n| n.is_zero())
        && e.forces
            .iter()
            .all(|&f| derived.store.as_num(f).is_some_and(|n| n.is_zero()));
    if conservative {
        let equation = derived.derivations[0].equation;
        let (rate, product) = energy_method(&mut derived.store, &e, equation);
        let name = model.coords[0].name.clone();
        heading(&mut out, "Energy method (one conservative coordinate):");
        let (l1, l2) = if latex {
            (
                "\\frac{d}{dt}(T + V)".to_string(),
                format!(
                    "{} \\cdot (\\mathrm{{LHS}})",
                    crate::symbolic::latex_decorated(&name, "\\dot")
                ),
            )
        } else {
            ("d(T + V)/dt".to_string(), format!("{name}'·(LHS)"))
        };
        let rows = [
            (l1, show(derived, rate, syntax)),
            (l2, show(derived, product, syntax)),
        ];
        block(&mut out, &rows);
        let check = if rate == product {
            "they agree: d(T + V)/dt = 0 along every motion gives the same equation"
        } else {
            "they DISAGREE: this is a bug in vib; please report it"
        };
        let _ = writeln!(out, "{}{check}", if latex { "% " } else { "  " });
    }
    out
}

/// The stability line: an undetermined point of a linear model names its
/// zero-frequency modes (spec §4) instead of deferring to nonlinear terms
/// that are not there.
fn stability_text(e: &Equilibrium) -> String {
    let zero: Vec<String> = e
        .modes
        .iter()
        .enumerate()
        .filter(|(_, mode)| mode.omega_sq == Some(0.0))
        .map(|(index, mode)| {
            let shape: Vec<String> = mode
                .shape
                .iter()
                .map(|(name, value)| format!("{name} = {}", format_number(*value)))
                .collect();
            format!("mode {} ({})", index + 1, shape.join(", "))
        })
        .collect();
    if e.stability != crate::analysis::Stability::Undetermined || !e.linear_model || zero.is_empty()
    {
        return e.stability.describe().to_string();
    }
    let (list, verb) = if zero.len() == 1 {
        (zero.join(""), "is a rigid-body motion")
    } else {
        (zero.join(" and "), "are rigid-body motions")
    };
    format!(
        "undetermined: {list} {verb}: nothing restores it, so the coordinates drift along \
         it at the speed they start with (the model is linear: no nonlinear term decides)"
    )
}

fn matrix(rows: &[Vec<f64>]) -> String {
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| r.iter().map(|&x| format_number(x)).collect())
        .collect();
    let width = cells.iter().flatten().map(|c| c.len()).max().unwrap_or(1);
    let lines: Vec<String> = cells
        .iter()
        .map(|r| {
            r.iter()
                .map(|c| format!("{c:>width$}"))
                .collect::<Vec<_>>()
                .join("  ")
        })
        .collect();
    if lines.len() == 1 {
        format!("[{}]", lines[0])
    } else {
        lines
            .iter()
            .map(|l| format!("[{l}]"))
            .collect::<Vec<_>>()
            .join("\n      ")
    }
}

pub(crate) fn complex(re: f64, im: f64) -> String {
    if im == 0.0 {
        format_number(re)
    } else if im > 0.0 {
        format!("{} + {}i", format_number(re), format_number(im))
    } else {
        format!("{} - {}i", format_number(re), format_number(-im))
    }
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// A value in the unit it was declared with (`49.2 g`), the SI value beside
/// it where the number differs (`49.2 g (0.0492 kg)`); a value without a
/// unit, or with a dimensionless one, as a plain number.
fn declared_quantity(si_value: f64, unit: &str, scale: f64, dimension: Dimension) -> String {
    let si_unit = if dimension.is_dimensionless() {
        String::new()
    } else {
        crate::units::describe(dimension)
    };
    if unit.is_empty() {
        return format!("{}{}", format_number(si_value), unit_suffix(&si_unit));
    }
    let written = if scale != 0.0 && scale.is_finite() {
        si_value / scale
    } else {
        si_value
    };
    let declared = format!("{} {unit}", format_number(written));
    if format_number(written) == format_number(si_value) {
        declared
    } else {
        format!(
            "{declared} ({}{})",
            format_number(si_value),
            unit_suffix(&si_unit)
        )
    }
}

/// A position in its coordinate's unit as declared (`x = 5 mm`, `θ = 180 deg`).
fn position_text(coord: &crate::model::Coord, si_value: f64) -> String {
    let scale = if coord.unit_scale != 0.0 && coord.unit_scale.is_finite() {
        coord.unit_scale
    } else {
        1.0
    };
    format!(
        "{} = {}{}",
        coord.name,
        format_number(si_value / scale),
        unit_suffix(&coord.unit)
    )
}

/// An equilibrium's point, each coordinate in its declared unit.
fn point_text(model: &Model, e: &Equilibrium) -> String {
    model
        .coords
        .iter()
        .zip(&e.values)
        .map(|(c, v)| position_text(c, *v))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One line for an equilibrium: its point, stability and lowest ω_n.
fn equilibrium_line(out: &mut String, model: &Model, index: usize, e: &Equilibrium) {
    let point = point_text(model, e);
    let lowest = e
        .modes
        .iter()
        .filter_map(|m| m.omega_n)
        .filter(|w| *w > 0.0)
        .fold(f64::INFINITY, f64::min);
    let lowest = if lowest.is_finite() {
        format!(", lowest ω_n = {} rad/s", format_number(lowest))
    } else {
        String::new()
    };
    let _ = writeln!(
        out,
        "equilibrium {}: {point}: {}{lowest}",
        index + 1,
        e.stability.label()
    );
}

fn equilibrium_text(
    out: &mut String,
    analysis: &Analysis,
    model: &Model,
    index: usize,
    e: &Equilibrium,
) {
    let point = point_text(model, e);
    let kind = if e.requested {
        if e.not_an_equilibrium {
            "point (--at, NOT an equilibrium)"
        } else {
            "point (--at)"
        }
    } else {
        "equilibrium"
    };
    let _ = writeln!(out, "\n{kind} {}: {point}", index + 1);
    let _ = writeln!(out, "  M = {}", matrix(&e.mass_matrix));
    let _ = writeln!(out, "  C = {}", matrix(&e.damping_matrix));
    let _ = writeln!(out, "  K = {}", matrix(&e.stiffness_matrix));
    if let Some(summary) = &analysis.constrained {
        super::constrained::equilibrium_text(out, summary, model, e);
    }
    if let Some(floquet) = &e.floquet {
        super::floquet::floquet_text(out, e, floquet);
        return;
    }
    if model.coords.len() == 1 {
        let (m, c, k) = (
            e.mass_matrix[0][0],
            e.damping_matrix[0][0],
            e.stiffness_matrix[0][0],
        );
        let q = &model.coords[0].name;
        if m != 0.0 {
            let term = |coefficient: f64, variable: String| -> String {
                if coefficient == 0.0 {
                    String::new()
                } else if coefficient == 1.0 {
                    format!(" + {variable}")
                } else if coefficient == -1.0 {
                    format!(" - {variable}")
                } else if coefficient < 0.0 {
                    format!(" - {}*{variable}", format_number(-coefficient))
                } else {
                    format!(" + {}*{variable}", format_number(coefficient))
                }
            };
            let _ = writeln!(
                out,
                "  standard form: {q}''{}{} = 0   ({q}'' + 2ζω_n {q}' + ω_n² {q} = 0)",
                term(c / m, format!("{q}'")),
                term(k / m, q.clone())
            );
        }
    }
    let parts = e.parts.names();
    if !parts.is_empty() {
        let _ = writeln!(out, "  parts: {}", parts.join(", "));
    }
    if !e.singular_coordinates.is_empty() {
        let _ = writeln!(
            out,
            "  M is singular here (along {}): no modes",
            e.singular_coordinates.join(", ")
        );
    }
    let complex_basis = e.modal_basis == Some(ModalBasis::Complex);
    if complex_basis {
        let _ = writeln!(
            out,
            "  modes: complex modes of the state matrix (ω_n = |λ|, ζ = -Re λ/|λ|, ω_d = |Im λ|)"
        );
    }
    for (i, mode) in e.modes.iter().enumerate() {
        match mode.omega_n {
            Some(w) if w > 0.0 => {
                let _ = writeln!(
                    out,
                    "  mode {}: ω_n = {} rad/s, f_n = {} Hz, period = {} s",
                    i + 1,
                    format_number(w),
                    mode.f_n.map(format_number).unwrap_or_default(),
                    mode.period.map(format_number).unwrap_or_default()
                );
                let zeta = mode.zeta.map(format_number).unwrap_or_else(|| "-".into());
                let class = mode
                    .damping
                    .map(|d| d.label().replace('_', " "))
                    .unwrap_or_default();
                let wd = match (mode.omega_d, mode.damped_period) {
                    (Some(wd), Some(period)) => format!(
                        ", ω_d = {} rad/s, damped period = {} s",
                        format_number(wd),
                        format_number(period)
                    ),
                    (Some(wd), None) => format!(", ω_d = {} rad/s", format_number(wd)),
                    _ => String::new(),
                };
                let _ = writeln!(out, "          ζ = {zeta} ({class}){wd}");
            }
            _ => {
                let _ = writeln!(
                    out,
                    "  mode {}: ω² = {}: no oscillation (the stiffness is not positive along this mode)",
                    i + 1,
                    mode.omega_sq.map(format_number).unwrap_or_default()
                );
            }
        }
        let shape = match &mode.phase {
            Some(phase) => mode
                .shape
                .iter()
                .zip(phase)
                .map(|((n, v), (_, p))| {
                    format!("{n} = {} at {} rad", format_number(*v), format_number(*p))
                })
                .collect::<Vec<_>>()
                .join(", "),
            None => mode
                .shape
                .iter()
                .map(|(n, v)| format!("{n} = {}", format_number(*v)))
                .collect::<Vec<_>>()
                .join(", "),
        };
        let _ = writeln!(out, "          shape: {shape}");
    }
    if complex_basis {
        for &rate in &e.real_motions {
            let kind = if rate < 0.0 { "decays" } else { "grows" };
            let _ = writeln!(
                out,
                "  non-oscillating motion: λ = {} 1/s, {kind} with time constant {} s",
                format_number(rate),
                format_number(1.0 / rate.abs())
            );
        }
    }
    let eig = e
        .eigenvalues
        .iter()
        .map(|z| complex(z.re, z.im))
        .collect::<Vec<_>>()
        .join(", ");
    if !e.eigenvalues.is_empty() {
        let _ = writeln!(out, "  eigenvalues: {eig}");
    }
    let _ = writeln!(out, "  stability: {}", stability_text(e));
    match e.stability_condition.as_deref() {
        Some("false") if e.signs_assumed => {
            let _ = writeln!(
                out,
                "  condition: false (never, whatever the parameters' sizes: see the note)"
            );
        }
        Some(cond @ ("true" | "false")) => {
            let _ = writeln!(
                out,
                "  condition: {cond} (the stiffness here does not depend on the parameters)"
            );
        }
        Some(cond) => {
            let also = match &e.damping_condition {
                Some(c) if c != "true" && c != "false" => {
                    format!("; asymptotically stable when also {c}")
                }
                _ => String::new(),
            };
            let _ = writeln!(out, "  condition: stable when {cond}{also}");
        }
        None => {}
    }
    let _ = analysis;
}

/// The analysis report of `vib analyze`.
pub fn analysis(analysis: &Analysis, model: &Model, naming: crate::setting::Naming) -> String {
    analysis_listing(analysis, model, naming, false)
}

/// With more equilibria than this, the text gives one line to each (spec §4).
pub const FULL_BLOCKS_UP_TO: usize = 12;

/// [`analysis`], with `all` printing every equilibrium's full block however
/// many there are (`analyze --all`).
pub fn analysis_listing(
    analysis: &Analysis,
    model: &Model,
    naming: crate::setting::Naming,
    all: bool,
) -> String {
    let mut out = String::new();
    if let Some(title) = &analysis.model {
        let _ = writeln!(out, "{title}");
    }
    let coords = model
        .coords
        .iter()
        .map(|c| {
            let unit = if c.unit.is_empty() {
                &c.si_unit
            } else {
                &c.unit
            };
            if unit.is_empty() {
                c.name.clone()
            } else {
                format!("{} [{unit}]", c.name)
            }
        })
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(out, "coordinates: {coords}");
    if !model.params.is_empty() {
        let params = model
            .params
            .iter()
            .map(|p| {
                format!(
                    "{} = {}",
                    p.name,
                    declared_quantity(p.value, &p.unit, p.unit_scale, p.dimension)
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(out, "parameters: {params}");
    }
    let constants = model
        .lets
        .iter()
        .filter_map(|l| {
            let value = l.value.filter(|_| l.constant)?;
            // J and N*m are one unit; a derived constant of this dimension is
            // more often a torque or a torsional stiffness than an energy.
            let unit = if l.dimension == Dimension::ENERGY {
                "N*m"
            } else {
                l.unit.as_str()
            };
            Some(format!(
                "{} = {}",
                l.name,
                declared_quantity(value, unit, 1.0, l.dimension)
            ))
        })
        .collect::<Vec<_>>();
    if !constants.is_empty() {
        let _ = writeln!(out, "derived constants: {}", constants.join(", "));
    }
    let _ = writeln!(out, "\nequations of motion:");
    for e in &analysis.equations {
        let _ = writeln!(out, "  {e}");
    }
    if let Some(summary) = &analysis.constrained {
        super::constrained::constraints_text(&mut out, summary, model);
    }
    let found = analysis.equilibria.iter().filter(|e| !e.requested).count();
    if found == 0 {
        let _ = writeln!(out, "\nno equilibrium in the coordinates' ranges");
    }
    let brief = !all && found > FULL_BLOCKS_UP_TO;
    if brief {
        let _ = writeln!(
            out,
            "\n{found} equilibria, one line each (`--all` prints each one's matrices and modes):"
        );
    }
    for (i, e) in analysis.equilibria.iter().enumerate() {
        if brief && !e.requested {
            equilibrium_line(&mut out, model, i, e);
        } else {
            equilibrium_text(&mut out, analysis, model, i, e);
        }
    }
    if let Some(fr) = &analysis.free_response {
        free_response_text(&mut out, fr, model);
    } else if let Some(reason) = &analysis.no_free_response {
        let _ = writeln!(out, "\nno free response: {reason}");
    }
    if let Some(state) = &analysis.steady_state {
        super::frf::steady_state_text(&mut out, state, model);
    }
    for note in &analysis.notes {
        let _ = writeln!(out, "\nnote: {}", note.describe(naming));
    }
    out
}

/// The stderr lines of `simulate` about its Coulomb contacts: per contact
/// the number of slip and stick phases and, when it ended stuck, since when.
pub fn contact_report(contacts: &[(String, crate::numeric::ContactHistory)]) -> Vec<String> {
    let plural = |count: u64, word: &str| {
        format!("{count} {word} phase{}", if count == 1 { "" } else { "s" })
    };
    contacts
        .iter()
        .map(|(label, history)| {
            let end = match history.stuck_since {
                Some(t) => format!("; stuck from t = {} s to the end", format_number(t)),
                None => "; slipping at the end".to_string(),
            };
            format!(
                "contact sign({label}): {}, {}{end}",
                plural(history.slip_phases, "slip"),
                plural(history.stick_phases, "stick"),
            )
        })
        .collect()
}

fn free_response_text(out: &mut String, fr: &FreeResponse, model: &Model) {
    let init = model.init.clone().unwrap_or_default();
    let state = model
        .coords
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let start = init.get(i).copied().unwrap_or_default();
            format!(
                "{} = {}{}, {}' = {}{}",
                q.name,
                format_number(start.position),
                unit_suffix(&q.si_unit),
                q.name,
                format_number(start.velocity),
                if q.si_unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}/s", q.si_unit)
                }
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(
        out,
        "\nfree response from {state} (linearised about equilibrium {}):",
        fr.equilibrium + 1
    );
    for (name, expression) in &fr.expressions {
        let _ = writeln!(out, "  {name}(t) = {expression}");
    }
    let form = match fr.form {
        ResponseForm::Undamped => "undamped: A sin(ω_n t + φ)",
        ResponseForm::Underdamped => "underdamped: A e^(−ζω_n t) sin(ω_d t + φ)",
        ResponseForm::CriticallyDamped => "critically damped: (a1 + a2 t) e^(−ω_n t)",
        ResponseForm::Overdamped => {
            "overdamped: e^(−ζω_n t)(a1 e^(−ω_n√(ζ²−1) t) + a2 e^(ω_n√(ζ²−1) t))"
        }
        ResponseForm::Modal => "modal: the sum over the modes (modal superposition)",
    };
    let _ = writeln!(out, "  form: {form}");
    let unit = model
        .coords
        .first()
        .map(|q| q.si_unit.clone())
        .unwrap_or_default();
    if let (Some(a), Some(p)) = (fr.amplitude, fr.phase) {
        let _ = writeln!(
            out,
            "  amplitude A = {}{}, phase φ = {} rad",
            format_number(a),
            unit_suffix(&unit),
            format_number(p)
        );
    }
    if let (Some(a1), Some(a2)) = (fr.a1, fr.a2) {
        let _ = writeln!(
            out,
            "  a1 = {}, a2 = {}",
            format_number(a1),
            format_number(a2)
        );
    }
    if let (Some(v), Some(a)) = (fr.v_max, fr.a_max) {
        let _ = writeln!(
            out,
            "  v_max = ω_n A = {} {unit}/s, a_max = ω_n² A = {} {unit}/s^2",
            format_number(v),
            format_number(a)
        );
    }
}
