//! The simulation of a model with constraints (spec §3.8): the index-1
//! form of [`ConstrainedSystem`], projected back onto Φ = 0 and
//! Φ_q q' + Φ_t = 0 after every step; rows `t, q, q', λ, T, V, T + V`.
//! An initial position off a constraint by more than 1e-9 (relative to the
//! coordinates' scale) is an error; initial velocities off the velocity
//! constraint are projected, and the run says which it used.

use super::simulation::{Note, RowSink, Run, Settings, SimulateError};
use crate::mechanics::constrained_system::ConstrainedSystem;
use crate::model::Model;
use crate::numeric::NumericError;

/// How far an initial position may be off a constraint, relative to the
/// coordinates' scale.
pub const INITIAL_TOLERANCE: f64 = 1e-9;

/// Why a constrained run cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConstrainedStartError {
    /// The initial positions violate a constraint.
    #[error(
        "the initial state violates constraint '{constraint}': its residual is {residual:e} \
         (distance {distance:e} from it, more than {INITIAL_TOLERANCE:e} of the coordinates' scale)"
    )]
    InitialViolation {
        /// The constraint.
        constraint: String,
        /// Φ at the initial positions.
        residual: f64,
        /// |Φ| / ‖∇Φ‖.
        distance: f64,
    },
    /// Coulomb friction with constraints (not available): the stick–slip
    /// integration holds a stuck contact as one more constraint on free
    /// coordinates, and does not solve its force together with the
    /// multipliers of holonomic constraints.
    #[error(
        "Coulomb friction together with constraints cannot be simulated: the equation of {} holds \
         `sign` of a velocity. vib's stick–slip integration holds a stuck contact as one more \
         constraint on independent coordinates; with holonomic constraints its friction force \
         would have to be solved together with the multipliers λ (and a friction limit set by a \
         normal force that is a constraint force would need λ, which is no value in expressions), \
         which is not implemented. Instead eliminate the constraint by hand (coordinates along \
         it, so that the friction acts on an independent coordinate), or replace the friction by \
         a viscous `dissipation`; `simulate --linear` runs, leaving the friction out",
        .coordinates.join(", ")
    )]
    Friction {
        /// The coordinates whose equations hold the friction.
        coordinates: Vec<String>,
    },
}

/// Integrates a constrained model (called by [`super::simulation::simulate`]).
pub fn simulate_constrained(
    model: &Model,
    settings: &Settings,
    sink: &mut dyn RowSink,
    t_end: f64,
    dt: Option<f64>,
    mut notes: Vec<Note>,
) -> Result<Run, SimulateError> {
    let mut derived = crate::mechanics::derive(model).map_err(SimulateError::Derive)?;
    // The linearisation leaves friction out (the note says so).
    let with_friction: Vec<String> = derived
        .mass_form
        .rhs
        .iter()
        .zip(&model.coords)
        .filter(|(f, _)| crate::mechanics::linearize::has_velocity_sign(&derived.store, **f))
        .map(|(_, c)| c.name.clone())
        .collect();
    if settings.linear_about.is_none() && !with_friction.is_empty() {
        return Err(SimulateError::Constrained(
            ConstrainedStartError::Friction {
                coordinates: with_friction,
            },
        ));
    }
    let mut system = ConstrainedSystem::new(&derived, model).map_err(SimulateError::Compile)?;
    let n = system.coordinates();
    let mut start = system.initial_state();
    let scale = start[..n].iter().fold(1e-6f64, |a, b| a.max(b.abs()));
    for violation in system.violations(0.0, &start[..n]) {
        // NaN counts as a violation.
        if violation.distance.is_nan() || violation.distance > INITIAL_TOLERANCE * scale {
            return Err(SimulateError::Constrained(
                ConstrainedStartError::InitialViolation {
                    constraint: violation.constraint,
                    residual: violation.residual,
                    distance: violation.distance,
                },
            ));
        }
    }
    let before = start[n..].to_vec();
    let velocity_residual = system
        .velocity_residuals(0.0, &start)
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    system.project_state(0.0, &mut start)?;
    let speed = before.iter().fold(1e-300f64, |a, b| a.max(b.abs()));
    if velocity_residual > 1e-12 * speed.max(scale) {
        notes.push(Note::ProjectedVelocities {
            names: model
                .coords
                .iter()
                .map(|c| format!("{}'", c.name))
                .collect(),
            velocities: start[n..].to_vec(),
        });
    }
    sink.before_run(&notes);
    let options = super::simulation::options(settings, t_end, dt);
    let mut header = vec!["t".to_string()];
    header.extend(system.state_names());
    header.extend(system.multiplier_names());
    header.extend(["kinetic", "potential", "energy"].map(String::from));
    sink.header(&header, t_end);
    let mut observer = system.clone();
    let mut row = Vec::with_capacity(header.len());
    let mut failure: Option<NumericError> = None;
    let mut state = vec![0.0; 2 * n];
    let mut record = |t: f64, y: &[f64]| {
        // Rows between steps come from the dense output: projected too.
        state.copy_from_slice(y);
        if let Err(e) = observer.project_state(t, &mut state) {
            failure.get_or_insert(e);
        }
        let lambda = match observer.multipliers(t, &state) {
            Ok(l) => l,
            Err(e) => {
                failure.get_or_insert(e);
                vec![f64::NAN; observer.constraints()]
            }
        };
        let (kinetic, potential) = observer.energy(t, &state);
        row.clear();
        row.push(t);
        row.extend_from_slice(&state);
        row.extend_from_slice(&lambda);
        row.extend([kinetic, potential, kinetic + potential]);
        sink.row(&row);
    };
    let stats = match &settings.linear_about {
        Some(point) => super::constrained_linear::simulate_linear(
            model,
            &mut derived,
            point,
            &start,
            &options,
            sink,
        )?,
        None => crate::numeric::integrate(&mut system, 0.0, &start, &options, &mut record)?,
    };
    if let Some(e) = failure {
        return Err(e.into());
    }
    Ok(Run {
        notes,
        stats,
        contacts: Vec::new(),
        contact_notes: Vec::new(),
    })
}
