//! `analyze`'s check of a driven nonlinear model's linear steady state
//! (spec §3.9): the periodic steady state of the full equations at the
//! model's Ω, reached as a slow sweep would reach it from both sides —
//! up from below the lowest resonance and down from above the highest,
//! each direction ending at its first fold (where that sweep jumps) and
//! within a budget of orbits. One stable state that differs from the
//! linear one by more than 5 %, two different stable states (Ω inside a
//! hysteresis band), an unstable orbit only, or neither side reaching Ω
//! each become a note.

use super::forced::{Limits, StartPoint, response};
use crate::analysis::Equilibrium;
use crate::analysis::forced::SteadyState;
use crate::analysis::note::{Note, SteadyAmplitudes, Sweep};
use crate::analysis::periodic::forced::{OrbitStability, ResponseEnd};
use crate::mechanics::Derived;
use crate::model::Model;

/// The steady-state amplitude changes by more than this fraction: a note.
const AMPLITUDE_CHANGE: f64 = 0.05;
/// The most orbits each sweep direction may take to reach the forcing
/// frequency (analyze stays quick).
pub(crate) const STEADY_BUDGET: usize = 150;
/// Two stable orbits at Ω are different when an amplitude differs by more
/// than this fraction (the continuation's orbits agree to ~1e-9).
const DISTINCT: f64 = 1e-4;

/// What one sweep direction found at Ω.
enum Reached {
    /// The orbit at Ω: its amplitudes (SI) and whether it is stable.
    Orbit { amplitudes: Vec<f64>, stable: bool },
    /// The sweep met a fold (and would jump) before Ω, or could not go on.
    Not,
}

/// The parameter that is the forcing's frequency: a frequency equal to Ω
/// whose derivative of the equations depends on t.
fn forcing_parameter(model: &Model, derived: &Derived, omega: f64) -> Option<usize> {
    let per_second = crate::model::resolve_unit_text("1/s").ok()?.dimension;
    let mut store = derived.store.clone();
    let t = store.time();
    model.params.iter().enumerate().position(|(k, p)| {
        p.dimension == per_second
            && (p.value - omega).abs() <= 1e-12 * omega.abs()
            && derived.params.get(k).is_some_and(|&s| {
                derived.derivations.iter().any(|d| {
                    let rate = store.diff(d.equation, s);
                    let rate = store.simplify(rate);
                    store.depends_on(rate, t)
                })
            })
    })
}

/// Follows the forced branch from `from` to Ω = `omega`, ending at the
/// first fold.
fn sweep(
    model: &Model,
    derived: &mut Derived,
    parameter: usize,
    equilibria: &[Equilibrium],
    from: f64,
    omega: f64,
) -> Option<Reached> {
    let result = response(
        model,
        derived,
        parameter,
        (from, omega, (omega - from).abs() / 10.0),
        false,
        Some(StartPoint::of(equilibria).ok()?),
        Some(Limits {
            points: STEADY_BUDGET,
            first_fold_ends: true,
        }),
    );
    let Ok(result) = result else {
        return Some(Reached::Not);
    };
    let last = result.branches.first()?.points.last()?;
    if result.end != ResponseEnd::Stop || (last.omega - omega).abs() > 1e-9 * omega {
        return Some(Reached::Not);
    }
    let amplitudes = model
        .coords
        .iter()
        .map(|c| last.amplitude.get(&c.name).copied())
        .collect::<Option<Vec<f64>>>()?;
    Some(Reached::Orbit {
        amplitudes,
        stable: last.stability == OrbitStability::Stable,
    })
}

/// The note on a driven model's steady state, where the full equations'
/// periodic response at Ω differs from the linear one.
pub(crate) fn steady_note(
    model: &Model,
    derived: &mut Derived,
    equilibria: &[Equilibrium],
    steady: &SteadyState,
) -> Option<Note> {
    let [row] = steady.frequencies.as_slice() else {
        return None;
    };
    let omega = row.omega;
    let parameter = forcing_parameter(model, derived, omega)?;
    let frequencies: Vec<f64> = equilibria
        .get(steady.equilibrium)?
        .modes
        .iter()
        .filter_map(|m| m.omega_n)
        .filter(|w| *w > 0.0 && w.is_finite())
        .collect();
    let lowest = frequencies.iter().copied().fold(f64::INFINITY, f64::min);
    let highest = frequencies.iter().copied().fold(0.0, f64::max);
    let low = 0.5 * omega.min(lowest);
    if !(low > 0.0 && low < omega) {
        return None;
    }
    // Where the response is near-linear again: twice Ω, and half as far
    // again as the highest resonance.
    let high = (2.0 * omega).max(1.5 * highest);
    let up = sweep(model, derived, parameter, equilibria, low, omega)?;
    let down = sweep(model, derived, parameter, equilibria, high, omega)?;
    let linear = model
        .coords
        .iter()
        .map(|c| row.amplitude.get(&c.name).copied())
        .collect::<Option<Vec<f64>>>()?;
    let stable = |r: &Reached| match r {
        Reached::Orbit {
            amplitudes,
            stable: true,
        } => Some(amplitudes.clone()),
        _ => None,
    };
    let table = |states: &[&[f64]]| -> Vec<SteadyAmplitudes> {
        model
            .coords
            .iter()
            .enumerate()
            .map(|(j, c)| SteadyAmplitudes {
                name: c.name.clone(),
                nonlinear: states.iter().map(|s| s[j] / c.unit_scale).collect(),
                linear: linear[j] / c.unit_scale,
                unit: c.unit.clone(),
            })
            .collect()
    };
    // Relative to the second's size (the linear amplitude).
    let differs_from = |a: &[f64], b: &[f64], fraction: f64| {
        a.iter()
            .zip(b)
            .any(|(x, y)| (x - y).abs() > fraction * y.abs().max(f64::MIN_POSITIVE))
    };
    match (stable(&up), stable(&down)) {
        (Some(a), Some(b)) if differs_from(&a, &b, DISTINCT) => {
            Some(Note::NonlinearSteadyStateBistable {
                omega,
                amplitudes: table(&[&a, &b]),
            })
        }
        (Some(a), _) => {
            differs_from(&a, &linear, AMPLITUDE_CHANGE).then(|| Note::NonlinearSteadyState {
                omega,
                sweep: Sweep::Up,
                amplitudes: table(&[&a]),
            })
        }
        (None, Some(b)) => {
            differs_from(&b, &linear, AMPLITUDE_CHANGE).then(|| Note::NonlinearSteadyState {
                omega,
                sweep: Sweep::Down,
                amplitudes: table(&[&b]),
            })
        }
        (None, None) => {
            let unstable = [&up, &down].into_iter().find_map(|r| match r {
                Reached::Orbit { amplitudes, .. } => Some(amplitudes.clone()),
                Reached::Not => None,
            });
            Some(match unstable {
                Some(a) => Note::NonlinearSteadyStateUnstable {
                    omega,
                    amplitudes: table(&[&a]),
                },
                None => Note::NonlinearSteadyStateUnchecked {
                    omega,
                    points: STEADY_BUDGET,
                },
            })
        }
    }
}
