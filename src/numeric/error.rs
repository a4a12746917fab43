//! The error type of the numeric integrators: every failure names the time
//! and, where there is one, the state at which it happened.

use thiserror::Error;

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

/// Why an integration could not be completed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NumericError {
    /// The mass matrix is not symmetric positive definite (or is numerically singular).
    #[error(
        "the mass matrix is singular or not positive definite at t = {t} s (state {}); \
         check that every coordinate has inertia there",
        format_state(.state)
    )]
    SingularMassMatrix {
        /// Time of the evaluation.
        t: f64,
        /// State `[q, v]` at which the mass matrix was evaluated.
        state: Vec<f64>,
    },
    /// The adaptive step fell below what double precision can resolve.
    #[error(
        "step size underflow at t = {t} s (state {}): the solution changes too fast to \
         follow (a singularity, a discontinuity or a very stiff system); try a fixed-step \
         method with a small --dt, looser --rtol/--atol, or check the model",
        format_state(.state)
    )]
    StepSizeUnderflow {
        /// Time at which the step became too small.
        t: f64,
        /// State at that time.
        state: Vec<f64>,
    },
    /// A state or derivative became NaN or infinite.
    #[error(
        "the state or its derivative is not finite (NaN or infinite) at t = {t} s \
         (state {}); the solution diverged or an expression is undefined there \
         (division by zero, sqrt or ln of a negative number); try a smaller --dt",
        format_state(.state)
    )]
    NonFinite {
        /// Time of the evaluation.
        t: f64,
        /// State at which it happened.
        state: Vec<f64>,
    },
    /// The options are inconsistent or out of range.
    #[error("invalid simulation options: {0}")]
    InvalidOptions(String),
    /// A fixed-step method was called without a step.
    #[error("the fixed-step method needs a step size --dt")]
    MissingStep,
    /// The output interval is not a whole multiple of the fixed step.
    #[error(
        "--every {every} s is not a whole multiple of --dt {dt} s; choose --every = k*--dt \
         for a whole number k"
    )]
    EveryNotMultiple {
        /// The requested output interval.
        every: f64,
        /// The fixed step.
        dt: f64,
    },
    /// The step bound was reached.
    #[error(
        "too many steps: the bound of {limit} steps was reached at t = {t} s; shorten \
         --t-end, enlarge --dt or loosen --rtol/--atol"
    )]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The bound on the number of steps.
        limit: u64,
    },
    /// The bound on stick/slip switches was reached (chattering friction).
    #[error(
        "too many stick/slip switches: {limit} friction switches by t = {t} s; the \
         friction chatters — check the friction and stiffness values"
    )]
    TooManySwitches {
        /// Time reached.
        t: f64,
        /// The bound on the number of switches.
        limit: u64,
    },
    /// Coulomb friction was combined with a fixed-step method.
    #[error(
        "Coulomb friction (sign of a velocity) needs --method rk45, which locates the stick/slip switches"
    )]
    FrictionNeedsRk45,
    /// The system could not evaluate its equations.
    #[error("the equations cannot be evaluated at t = {t} s: {message}")]
    Evaluation {
        /// Time of the evaluation.
        t: f64,
        /// What went wrong, in words.
        message: String,
    },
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
