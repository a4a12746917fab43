//! The steady state of a driven model in `analyze` (spec §3.6): the
//! harmonic loads at the driven equilibrium, X per component, the particular
//! solution as an expression, and the total response from `init`.

use super::*;
use crate::analysis::point::Equilibrium;
use crate::analysis::{Named, Stability, free_response};
use crate::mechanics::Derived;
use crate::mechanics::forcing::{Forcing, harmonic_forcing};
use crate::model::Model;
use crate::symbolic::{FxMap, Store};
use num_complex::Complex64;
use serde::Serialize;

/// The steady state of a driven model in `analyze` (spec §4.1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyState {
    /// Index of the equilibrium linearised about.
    pub equilibrium: usize,
    /// One row per harmonic component.
    pub frequencies: Vec<ResponseRow>,
    /// The particular solution q_j(t) per coordinate.
    pub expressions: Named<String>,
    /// |X|·K/|F| per frequency (one coordinate).
    #[serde(skip)]
    pub magnification: Option<Vec<f64>>,
    /// The total response from `init`: free part plus steady state (one coordinate).
    #[serde(skip)]
    pub total: Option<String>,
    /// X per frequency and coordinate.
    #[serde(skip)]
    pub amplitudes: Vec<Vec<Complex64>>,
    /// F per frequency and coordinate.
    #[serde(skip)]
    pub forces: Vec<Vec<Complex64>>,
}

/// One harmonic load: f(t) = Re(F e^(iΩt)).
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicLoad {
    /// Ω (rad/s).
    pub omega: f64,
    /// F per coordinate.
    pub force: Vec<Complex64>,
}

/// `A*cos(Ω*t - φ)` terms summed, numbers as in the free response.
pub(super) fn harmonic_expression(terms: &[(f64, f64, f64)]) -> String {
    use crate::analysis::format_number;
    let mut text = String::new();
    for &(amplitude, omega, phase) in terms {
        let a = format_number(amplitude);
        if a == "0" {
            continue;
        }
        let w = format_number(omega);
        let argument = if w == "1" {
            "t".to_string()
        } else {
            format!("{w}*t")
        };
        let p = format_number(phase.abs());
        let argument = match (p.as_str(), phase < 0.0) {
            ("0", _) => argument,
            (_, true) => format!("{argument} - {p}"),
            (_, false) => format!("{argument} + {p}"),
        };
        let term = if a == "1" {
            format!("cos({argument})")
        } else {
            format!("{a}*cos({argument})")
        };
        if !text.is_empty() {
            text.push_str(" + ");
        }
        text.push_str(&term);
    }
    if text.is_empty() {
        "0".to_string()
    } else {
        text
    }
}

/// The steady state of `loads` on the linearisation `system`; `None` when a
/// load hits a singular dynamic stiffness.
pub fn steady_state(
    system: &mut DynamicStiffness,
    names: &[String],
    loads: &[HarmonicLoad],
    equilibrium: usize,
) -> Option<SteadyState> {
    let n = system.n();
    let mut frequencies = Vec::with_capacity(loads.len());
    let mut amplitudes = Vec::with_capacity(loads.len());
    let mut per_coordinate: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); n];
    for load in loads {
        let mut x = vec![Complex64::new(0.0, 0.0); n];
        if !system.solve(load.omega, &load.force, &mut x) {
            return None;
        }
        let reference = reference_phase(&load.force);
        frequencies.push(ResponseRow::new(
            load.omega,
            names
                .iter()
                .zip(&x)
                .map(|(name, v)| (name.as_str(), v.norm(), phase_lag(reference, *v))),
        ));
        for (terms, v) in per_coordinate.iter_mut().zip(&x) {
            terms.push((v.norm(), load.omega, v.arg()));
        }
        amplitudes.push(x);
    }
    let expressions = names
        .iter()
        .zip(&per_coordinate)
        .map(|(name, terms)| (name.clone(), harmonic_expression(terms)))
        .collect();
    let magnification = (n == 1).then(|| {
        loads
            .iter()
            .zip(&amplitudes)
            .map(|(load, x)| x[0].norm() * system.stiffness[0] / load.force[0].norm())
            .collect()
    });
    Some(SteadyState {
        equilibrium,
        frequencies,
        expressions,
        magnification,
        total: None,
        amplitudes,
        forces: loads.iter().map(|l| l.force.clone()).collect(),
    })
}

impl SteadyState {
    /// q_j(t) of the steady state.
    pub fn evaluate(&self, loads: &[HarmonicLoad], coordinate: usize, t: f64) -> f64 {
        loads
            .iter()
            .zip(&self.amplitudes)
            .map(|(l, x)| (x[coordinate] * Complex64::new(0.0, l.omega * t).exp()).re)
            .sum()
    }

    /// q_j'(t) of the steady state.
    pub fn rate(&self, loads: &[HarmonicLoad], coordinate: usize, t: f64) -> f64 {
        loads
            .iter()
            .zip(&self.amplitudes)
            .map(|(l, x)| {
                (x[coordinate]
                    * Complex64::new(0.0, l.omega)
                    * Complex64::new(0.0, l.omega * t).exp())
                .re
            })
            .sum()
    }
}

/// Which equilibrium a driven model's steady state is taken about: the one
/// nearest the initial state with `init` (as the free response), else the
/// first asymptotically stable one.
fn driven_equilibrium(model: &Model, equilibria: &[Equilibrium]) -> Option<usize> {
    match model.init.as_ref() {
        Some(init) => {
            let distance = |e: &Equilibrium| -> f64 {
                e.values
                    .iter()
                    .zip(init)
                    .map(|(q, i)| (q - i.position).powi(2))
                    .sum()
            };
            (0..equilibria.len())
                .min_by(|&a, &b| distance(&equilibria[a]).total_cmp(&distance(&equilibria[b])))
        }
        None => equilibria
            .iter()
            .position(|e| e.stability == Stability::AsymptoticallyStable)
            .or(if equilibria.is_empty() { None } else { Some(0) }),
    }
}

/// What the steady state of `analyze` leaves out or cannot give (its
/// notes, as `analysis::driver::Note::SteadyState`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SteadyNote {
    /// Terms in t multiply a coordinate: no harmonic forcing, no steady state.
    Parametric,
    /// Terms in t that are no a·cos(Ω t) + b·sin(Ω t) are left out.
    Unrecognised,
    /// A forcing component whose Ω is not a positive finite number is left
    /// out; `omega` is its Ω as the expression store writes it.
    NoPositiveFrequency {
        /// The Ω as written by the store (`w`).
        omega: String,
    },
    /// The driven equilibrium (1-based `number`) is not asymptotically
    /// stable, so there is no steady state.
    NotAsymptoticallyStable {
        /// The equilibrium's 1-based number.
        number: usize,
    },
    /// The dynamic stiffness is singular at a forcing frequency.
    SingularDynamicStiffness,
}

impl std::fmt::Display for SteadyNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SteadyNote::Parametric => f.write_str(
                "terms in t multiply a coordinate (parametric excitation): they are no harmonic \
                 forcing, and there is no steady state",
            ),
            SteadyNote::Unrecognised => f.write_str(
                "terms in t that are no a*cos(Ω*t) + b*sin(Ω*t) with constant a, b, Ω are left \
                 out of the steady state",
            ),
            SteadyNote::NoPositiveFrequency { omega } => write!(
                f,
                "the forcing term at Ω = {omega} has no positive frequency and is left out"
            ),
            SteadyNote::NotAsymptoticallyStable { number } => write!(
                f,
                "no steady-state response: equilibrium {number} is not asymptotically stable"
            ),
            SteadyNote::SingularDynamicStiffness => {
                f.write_str("no steady-state response: the dynamic stiffness is singular")
            }
        }
    }
}

/// The numeric harmonic loads of a symbolic forcing (constants at their
/// values), ascending in Ω; components whose Ω is not a positive finite
/// number are left out with a note.
pub fn numeric_loads(
    store: &Store,
    forcing: &Forcing,
    notes: &mut Vec<SteadyNote>,
) -> Vec<HarmonicLoad> {
    let values = FxMap::default();
    let mut loads = Vec::new();
    for component in &forcing.components {
        let omega = store.eval(component.omega, &values);
        if !(omega.is_finite() && omega > 0.0) {
            notes.push(SteadyNote::NoPositiveFrequency {
                omega: store.text(component.omega),
            });
            continue;
        }
        let force: Vec<Complex64> = component
            .cos
            .iter()
            .zip(&component.sin)
            .map(|(&a, &b)| complex_amplitude(store.eval(a, &values), store.eval(b, &values)))
            .collect();
        loads.push(HarmonicLoad { omega, force });
    }
    loads.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    loads
}

/// The steady state of a driven model for `analyze` (spec §3.6), with the
/// notes on what it leaves out; `None` for a model without time terms.
pub fn analyze_steady_state(
    model: &Model,
    derived: &mut Derived,
    equilibria: &[Equilibrium],
    notes: &mut Vec<SteadyNote>,
) -> Option<SteadyState> {
    derived.store.time_if_used()?;
    let index = driven_equilibrium(model, equilibria)?;
    let e = equilibria.get(index)?;
    let equations: Vec<_> = derived.derivations.iter().map(|d| d.equation).collect();
    let forcing = harmonic_forcing(&mut derived.store, &equations, &e.values);
    if forcing.parametric {
        notes.push(SteadyNote::Parametric);
        return None;
    }
    if forcing.unrecognised {
        notes.push(SteadyNote::Unrecognised);
    }
    let loads = numeric_loads(&derived.store, &forcing, notes);
    if loads.is_empty() {
        return None;
    }
    if e.stability != Stability::AsymptoticallyStable {
        notes.push(SteadyNote::NotAsymptoticallyStable { number: index + 1 });
        return None;
    }
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let (mut system, loads) = if model.constraints.is_empty() {
        let system =
            DynamicStiffness::from_rows(&e.mass_matrix, &e.damping_matrix, &e.stiffness_matrix)?;
        (system, loads)
    } else {
        // On the constraints (§3.8): the augmented system, the loads padded
        // with the constraints' zero right-hand sides.
        let (size, mass, damping, stiffness) = crate::analysis::constrained::augmented_matrices(e)?;
        let system = DynamicStiffness::new(size, mass, damping, stiffness)?;
        let padded = loads
            .into_iter()
            .map(|mut load| {
                load.force.resize(size, Complex64::new(0.0, 0.0));
                load
            })
            .collect();
        (system, padded)
    };
    let Some(mut state) = steady_state(&mut system, &names, &loads, index) else {
        notes.push(SteadyNote::SingularDynamicStiffness);
        return None;
    };
    if let (1, Some(init)) = (names.len(), model.init.as_ref().and_then(|i| i.first())) {
        let q0 = e.values[0];
        let x0 = init.position - q0 - state.evaluate(&loads, 0, 0.0);
        let v0 = init.velocity - state.rate(&loads, 0, 0.0);
        let free = free_response(
            e.mass_matrix[0][0],
            e.damping_matrix[0][0],
            e.stiffness_matrix[0][0],
            x0,
            v0,
        );
        if let (Some(free), Some(particular)) = (free, state.expressions.get(&names[0])) {
            let offset = if q0 == 0.0 {
                String::new()
            } else {
                format!("{} + ", crate::analysis::format_number(q0))
            };
            state.total = Some(format!("{offset}{} + {particular}", free.expression));
        }
    }
    Some(state)
}
