//! Where `analyze`'s linear answers are out of their range (spec §3.9):
//! the period of the motion from `init` at its true amplitude, and the
//! periodic steady state of a driven nonlinear model at its Ω, each
//! becoming a note when it differs from the linear value by more than 1 %
//! (period) or 5 % (amplitude). Linear models are passed by at once. One
//! coordinate's period is here (the turning points of its energy); several
//! coordinates' in `modal_period.rs`, the steady state in `steady_check.rs`.

use super::backbone::period_through;
use super::modal_period::modal_period_note;
use super::steady_check::steady_note;
use crate::analysis::forced::SteadyState;
use crate::analysis::free_response::FreeResponse;
use crate::analysis::note::Note;
use crate::analysis::{Analysis, Equilibrium};
use crate::mechanics::full_jacobian::{FullEquations, is_linear};
use crate::mechanics::{CompiledSystem, Derived};
use crate::model::Model;
use crate::symbolic::Backend;

/// The period changes by more than this fraction: a note.
const PERIOD_CHANGE: f64 = 0.01;

/// Adds to an analysis of `model` the notes on its free response and
/// steady state where the full equations differ from the linear answer
/// (`vib analyze` only: a sweep's rows do not get them).
pub fn add_honesty_notes(model: &Model, analysis: &mut Analysis) {
    let Ok(mut derived) = crate::mechanics::derive(model) else {
        return;
    };
    let found: Vec<Equilibrium> = analysis
        .equilibria
        .iter()
        .filter(|e| !e.requested)
        .cloned()
        .collect();
    let notes = honesty_notes(
        model,
        &mut derived,
        &found,
        analysis.free_response.as_ref(),
        analysis.steady_state.as_ref(),
    );
    analysis.notes.extend(notes);
}

/// The notes for an analysis' free response and steady state.
fn honesty_notes(
    model: &Model,
    derived: &mut Derived,
    equilibria: &[Equilibrium],
    free: Option<&FreeResponse>,
    steady: Option<&SteadyState>,
) -> Vec<Note> {
    if (free.is_none() && steady.is_none()) || is_linear(derived) {
        return Vec::new();
    }
    let mut notes = Vec::new();
    if let Some(free) = free {
        let note = if model.coords.len() == 1 {
            period_note(model, derived, equilibria, free)
        } else {
            modal_period_note(model, derived, equilibria, free)
        };
        notes.extend(note);
    }
    if let Some(steady) = steady
        && let Some(note) = steady_note(model, derived, equilibria, steady)
    {
        notes.push(note);
    }
    notes
}

/// The turning point of a one-coordinate motion of energy `energy` on the
/// side `direction` of `centre` within `range`, by bisection on V.
fn turning_point(
    system: &mut CompiledSystem,
    centre: f64,
    energy: f64,
    direction: f64,
    range: (f64, f64),
) -> Option<f64> {
    let limit = if direction > 0.0 { range.1 } else { range.0 };
    let potential = |system: &mut CompiledSystem, q: f64| system.energy(0.0, &[q, 0.0]).1;
    let reach = (limit - centre).abs();
    // Outward in growing steps until V passes the energy.
    let mut inner = 0.0;
    let mut outer = None;
    let mut s = reach * 1e-4;
    for _ in 0..200 {
        let s_now = s.min(reach);
        if potential(system, centre + direction * s_now) >= energy {
            outer = Some(s_now);
            break;
        }
        inner = s_now;
        if s_now >= reach {
            break;
        }
        s *= 1.5;
    }
    let mut outer = outer?;
    for _ in 0..200 {
        let mid = 0.5 * (inner + outer);
        if potential(system, centre + direction * mid) >= energy {
            outer = mid;
        } else {
            inner = mid;
        }
        if outer - inner <= 1e-15 * outer.max(f64::MIN_POSITIVE) {
            break;
        }
    }
    Some(centre + direction * 0.5 * (inner + outer))
}

fn period_note(
    model: &Model,
    derived: &Derived,
    equilibria: &[Equilibrium],
    free: &FreeResponse,
) -> Option<Note> {
    let coordinate = model.coords.first()?;
    if model.coords.len() != 1 || free.omega_n.is_nan() || free.omega_n <= 0.0 {
        return None;
    }
    let centre = *equilibria.get(free.equilibrium)?.values.first()?;
    let mut system = CompiledSystem::with_backend(derived, model, Backend::Interpreter).ok()?;
    let start = system.initial_state();
    let (kinetic, potential) = system.energy(0.0, &start);
    let (_, rest) = system.energy(0.0, &[centre, 0.0]);
    let energy = kinetic + potential;
    if !(energy - rest > 0.0 && energy.is_finite()) {
        return None;
    }
    let above = turning_point(&mut system, centre, energy, 1.0, coordinate.range)?;
    let below = turning_point(&mut system, centre, energy, -1.0, coordinate.range)?;
    let amplitude = (above - centre).abs().max((centre - below).abs());
    let (mut equations, _) = FullEquations::conservative(derived, Backend::Native).ok()?;
    let period = period_through(&mut equations, centre, above, free.omega_n)?;
    let linear_period = 2.0 * std::f64::consts::PI / free.omega_n;
    ((period / linear_period - 1.0).abs() > PERIOD_CHANGE).then(|| Note::NonlinearPeriod {
        coordinate: coordinate.name.clone(),
        amplitude: amplitude / coordinate.unit_scale,
        unit: coordinate.unit.clone(),
        period,
        linear_period,
    })
}
