//! The warnings about a model that checks ([`CheckWarning`]): printed, never
//! a reason to stop; each gives the located `Diagnostic` `cli` renders.

use crate::diagnostics::Diagnostic;
use crate::span::Span;

/// A warning about a model that checks (printed, never a reason to stop).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckWarning {
    /// An initial angle over a full turn written without a unit (radians).
    #[error(
        "the initial angle of '{name}' has no unit, so it is {position} rad: more than a full turn"
    )]
    UnitlessAngleOverTurn {
        /// The coordinate.
        name: String,
        /// The value, in radians.
        position: f64,
        /// The value as written.
        span: Span,
    },
    /// An initial angle without a unit that is a whole number between 3
    /// and 2π: more likely degrees than radians.
    #[error(
        "the initial angle of '{name}' has no unit, so it is {position} rad: a whole number that reads like degrees"
    )]
    UnitlessWholeAngle {
        /// The coordinate.
        name: String,
        /// The value, in radians.
        position: f64,
        /// The value as written.
        span: Span,
    },
    /// A parameter declared in Hz multiplying `t` inside a circular
    /// function without `2*pi`: a frequency in cycles per second used as
    /// one in radians per second.
    #[error(
        "`{name}` is in Hz (cycles per second) but multiplies t inside {function}: write `2*pi*{name}*t`, or declare it in rad/s"
    )]
    HertzAsAngular {
        /// The parameter.
        name: String,
        /// `sin`, `cos` or `tan`.
        function: &'static str,
        /// The parameter's use.
        span: Span,
    },
}

impl CheckWarning {
    /// A stable name of the kind of warning.
    pub fn code(&self) -> &'static str {
        match self {
            CheckWarning::UnitlessAngleOverTurn { .. } => "unitless-angle-over-turn",
            CheckWarning::UnitlessWholeAngle { .. } => "unitless-whole-angle",
            CheckWarning::HertzAsAngular { .. } => "hertz-as-angular-frequency",
        }
    }

    /// The located warning diagnostic.
    pub fn to_diagnostic(&self) -> Diagnostic {
        match self {
            CheckWarning::UnitlessAngleOverTurn { position, span, .. }
            | CheckWarning::UnitlessWholeAngle { position, span, .. } => {
                Diagnostic::warning(self.to_string(), *span)
                    .with_code(self.code())
                    .with_hint(format!("if you meant degrees, write `{position} deg`"))
            }
            CheckWarning::HertzAsAngular { span, .. } => {
                Diagnostic::warning(self.to_string(), *span).with_code(self.code())
            }
        }
    }
}

impl From<&CheckWarning> for Diagnostic {
    fn from(warning: &CheckWarning) -> Diagnostic {
        warning.to_diagnostic()
    }
}
