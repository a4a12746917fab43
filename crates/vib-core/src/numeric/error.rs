//! The error type of the numeric integrators: every failure names the time
//! and, where there is one, the state at which it happened, and the
//! settings to change as [`Setting`] values (no flag names: `cli` spells
//! them). [`OptionsError`] and [`EvaluationError`] are the data of the
//! invalid options and of a failed evaluation.

use super::Method;
use crate::setting::{Naming, Setting};

/// Formats a state vector compactly for error messages (at most 8 entries).
fn format_state(state: &[f64]) -> String {
    const SHOWN: usize = 8;
    let mut text = String::from("[");
    for (index, value) in state.iter().take(SHOWN).enumerate() {
        if index > 0 {
            text.push_str(", ");
        }
        text.push_str(&format!("{value:.6e}"));
    }
    if state.len() > SHOWN {
        text.push_str(&format!(", … ({} more)", state.len() - SHOWN));
    }
    text.push(']');
    text
}

/// Why an integration could not be completed. The messages name the
/// settings they suggest changing as [`Setting`]s: `Display` calls them by
/// their library names (`dt`), [`NumericError::describe`] as the caller
/// names them (`cli` passes its flags).
#[derive(Debug, Clone, PartialEq)]
pub enum NumericError {
    /// The mass matrix is not symmetric positive definite (or is numerically singular).
    SingularMassMatrix {
        /// Time of the evaluation.
        t: f64,
        /// State `[q, v]` at which the mass matrix was evaluated.
        state: Vec<f64>,
    },
    /// The adaptive step fell below what double precision can resolve.
    StepSizeUnderflow {
        /// Time at which the step became too small.
        t: f64,
        /// State at that time.
        state: Vec<f64>,
    },
    /// A state or derivative became NaN or infinite.
    NonFinite {
        /// Time of the evaluation.
        t: f64,
        /// State at which it happened.
        state: Vec<f64>,
    },
    /// The options, the initial state or the system's sizes do not fit
    /// together (in words that name no setting).
    InvalidOptions(OptionsError),
    /// A setting is out of its range: `atol` must be zero or positive, the
    /// others positive (and finite).
    OutOfRange {
        /// Which setting.
        setting: Setting,
        /// The value given.
        value: f64,
    },
    /// The row interval would give more rows than the step bound.
    TooManyRows {
        /// The requested output interval.
        every: f64,
        /// The bound on the number of rows.
        limit: u64,
    },
    /// A fixed-step method was called without a step.
    MissingStep,
    /// The output interval is not a whole multiple of the fixed step.
    EveryNotMultiple {
        /// The requested output interval.
        every: f64,
        /// The fixed step.
        dt: f64,
    },
    /// The step bound was reached.
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The bound on the number of steps.
        limit: u64,
    },
    /// The bound on stick/slip switches was reached (chattering friction).
    TooManySwitches {
        /// Time reached.
        t: f64,
        /// The bound on the number of switches.
        limit: u64,
    },
    /// Coulomb friction was combined with a fixed-step method.
    FrictionNeedsRk45,
    /// The system could not evaluate its equations.
    Evaluation {
        /// Time of the evaluation.
        t: f64,
        /// What went wrong.
        cause: EvaluationError,
    },
}

impl NumericError {
    /// The message, with each setting it names spelled by `name`.
    pub fn describe(&self, name: Naming) -> String {
        let (dt, rtol, atol) = (name(Setting::Dt), name(Setting::Rtol), name(Setting::Atol));
        match self {
            NumericError::SingularMassMatrix { t, state } => format!(
                "the mass matrix is singular or not positive definite at t = {t} s (state {}); \
                 check that every coordinate has inertia there",
                format_state(state)
            ),
            NumericError::StepSizeUnderflow { t, state } => format!(
                "step size underflow at t = {t} s (state {}): the solution changes too fast to \
                 follow (a singularity, a discontinuity or a very stiff system); try a fixed-step \
                 method with a small {dt}, looser {rtol}/{atol}, or check the model",
                format_state(state)
            ),
            NumericError::NonFinite { t, state } => format!(
                "the state or its derivative is not finite (NaN or infinite) at t = {t} s \
                 (state {}); the solution diverged or an expression is undefined there \
                 (division by zero, sqrt or ln of a negative number); try a smaller {dt}",
                format_state(state)
            ),
            NumericError::InvalidOptions(error) => format!("invalid simulation options: {error}"),
            NumericError::OutOfRange { setting, value } => {
                let range = match setting {
                    Setting::Atol => "zero or positive",
                    _ => "a positive number",
                };
                format!(
                    "invalid simulation options: {} must be {range}, not {value}",
                    name(*setting)
                )
            }
            NumericError::TooManyRows { every, limit } => format!(
                "invalid simulation options: {} {every} s would give more than {limit} rows; \
                 choose a larger interval",
                name(Setting::Every)
            ),
            NumericError::MissingStep => format!("the fixed-step method needs a step size {dt}"),
            NumericError::EveryNotMultiple {
                every: value,
                dt: step,
            } => {
                let every = name(Setting::Every);
                format!(
                    "{every} {value} s is not a whole multiple of {dt} {step} s; choose {every} = \
                     k*{dt} for a whole number k"
                )
            }
            NumericError::TooManySteps { t, limit } => format!(
                "too many steps: the bound of {limit} steps was reached at t = {t} s; shorten \
                 {}, enlarge {dt} or loosen {rtol}/{atol}",
                name(Setting::TEnd)
            ),
            NumericError::TooManySwitches { t, limit } => format!(
                "too many stick/slip switches: {limit} friction switches by t = {t} s; the \
                 friction chatters — check the friction and stiffness values"
            ),
            NumericError::FrictionNeedsRk45 => format!(
                "Coulomb friction (sign of a velocity) needs {} rk45, which locates the \
                 stick/slip switches",
                name(Setting::Method)
            ),
            NumericError::Evaluation { t, cause } => {
                format!("the equations cannot be evaluated at t = {t} s: {cause}")
            }
        }
    }
}

impl std::fmt::Display for NumericError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(Setting::name))
    }
}

impl std::error::Error for NumericError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            NumericError::InvalidOptions(error) => Some(error),
            _ => None,
        }
    }
}

impl From<OptionsError> for NumericError {
    fn from(error: OptionsError) -> Self {
        NumericError::InvalidOptions(error)
    }
}

/// What does not fit together in a call of an integrator: the times, the
/// method, or the lengths of the state, a contact or a caller's buffer
/// against the system's size. [`NumericError::InvalidOptions`] carries it;
/// its `Display` is the part after "invalid simulation options: ".
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptionsError {
    /// The initial state does not have the system's dimension.
    #[error("the initial state has {entries} entries, the system has {dim}")]
    InitialState {
        /// Entries given.
        entries: usize,
        /// The system's state dimension.
        dim: usize,
    },
    /// The initial positions or velocities do not number the coordinates.
    #[error(
        "the initial state has {positions} positions and {velocities} velocities, the system \
         has {coordinates} coordinates"
    )]
    InitialPositions {
        /// Positions given.
        positions: usize,
        /// Velocities given.
        velocities: usize,
        /// The system's number of coordinates.
        coordinates: usize,
    },
    /// A state `[q, v]` handed to the system is not `2 n` long.
    #[error("a state of length {length} for a system of {coordinates} coordinates")]
    StateLength {
        /// The state's length.
        length: usize,
        /// The system's number of coordinates n.
        coordinates: usize,
    },
    /// The start or end time is not finite.
    #[error("start time {t0} and end time {t_end} must be finite")]
    NonFiniteTimes {
        /// The start time.
        t0: f64,
        /// The end time.
        t_end: f64,
    },
    /// The end time is not after the start time.
    #[error("the end time {t_end} s must be after the start time {t0} s")]
    EndBeforeStart {
        /// The start time.
        t0: f64,
        /// The end time.
        t_end: f64,
    },
    /// Velocity Verlet was given a state that is no `[q, v]` pair.
    #[error("velocity Verlet needs a [q, v] state of even length, not {dim}")]
    OddVerletState {
        /// The state's length.
        dim: usize,
    },
    /// An adaptive method was handed to the fixed-step integrator.
    #[error("{} is not a fixed-step method", method.name())]
    NotFixedStep {
        /// The method.
        method: Method,
    },
    /// A contact's direction does not have one coefficient per coordinate.
    #[error(
        "the system has {coordinates} coordinates but contact sign({label}) has {coefficients} \
         coefficients"
    )]
    ContactDirection {
        /// The system's number of coordinates.
        coordinates: usize,
        /// The contact's label (its relative velocity).
        label: String,
        /// The coefficients its direction has.
        coefficients: usize,
    },
    /// The buffer for the contact forces is not `contacts × n` long.
    #[error("{entries} contact force entries for {contacts} contacts")]
    ContactForces {
        /// Entries of the buffer.
        entries: usize,
        /// The system's number of contacts.
        contacts: usize,
    },
    /// A stick problem named a contact the system does not have, or a
    /// state of the wrong length.
    #[error("a stick problem of an unknown contact or state")]
    StickProblem,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_time_and_state() {
        let error = NumericError::NonFinite {
            t: 1.5,
            state: vec![1.0, f64::NAN],
        };
        let text = error.to_string();
        assert!(text.contains("t = 1.5 s"), "{text}");
        assert!(text.contains("NaN"), "{text}");
        let long = format_state(&[0.0; 10]);
        assert!(long.contains("2 more"), "{long}");
    }
}

/// Why a system could not evaluate its equations at some time
/// ([`NumericError::Evaluation`] carries it); its `Display` is the part
/// after "the equations cannot be evaluated at t = … s: ".
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvaluationError {
    /// The friction forces of the stuck contacts do not act on their
    /// relative velocities independently (their Schur complement is
    /// singular), so no multipliers hold them all stuck.
    #[error(
        "the stuck contacts {} cannot be held: their friction forces do not act \
         on their relative velocities independently",
        signs_of(.contacts)
    )]
    StuckContactsDependent {
        /// The labels of the stuck contacts (the written relative velocity
        /// of each), in the contacts' order.
        contacts: Vec<String>,
    },
    /// The constrained system's matrix [[M, Φ_qᵀ], [Φ_q, 0]] is singular:
    /// the constraints are dependent here (rank of Φ_q below m), or M is
    /// singular on their tangent space, so q'' and λ are not determined.
    #[error(
        "the constraints {} do not determine the accelerations and multipliers here: \
         they are dependent (the rank of their gradients is below their number) or the \
         mass matrix is singular along them",
        .constraints.join(", ")
    )]
    ConstraintsDependent {
        /// The constraints' names.
        constraints: Vec<String>,
    },
    /// The projection back onto Φ = 0 did not converge.
    #[error(
        "the state could not be projected back onto constraint '{constraint}' (residual {residual:e})"
    )]
    ProjectionFailed {
        /// The constraint with the largest residual.
        constraint: String,
        /// Its residual Φ.
        residual: f64,
    },
}

/// `sign(a), sign(b)`: the stuck contacts as the message names them.
fn signs_of(labels: &[String]) -> String {
    labels
        .iter()
        .map(|label| format!("sign({label})"))
        .collect::<Vec<_>>()
        .join(", ")
}
