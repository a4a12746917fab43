//! Periodic motions of the full nonlinear equations (spec §3.9): the
//! backbone of a mode (the free periodic family from the linear mode,
//! continued in amplitude: [`backbone`]) and the nonlinear forced response
//! (the periodic steady states of the model's own harmonic forcing,
//! continued in the forcing frequency through folds, with the Floquet
//! multipliers of every orbit: [`forced`]). Both are shooting problems on
//! one period of the full equations ([`orbit`]: the flow and its
//! sensitivity from `numeric::variational`), followed by
//! `numeric::continuation`.

pub mod backbone;
pub mod forced;
mod honesty;
mod modal_period;
pub mod orbit;
mod steady_check;
#[cfg(test)]
mod tests;

pub use backbone::{Backbone, BackboneEnd, BackbonePoint, backbone, backbone_of};
pub use forced::{
    Bifurcation, BifurcationKind, Fold, Jump, JumpDirection, NonlinearResponse, OrbitStability,
    ResponseBranch, ResponsePoint, nonlinear_response, nonlinear_response_without_overlays,
};

pub use honesty::add_honesty_notes;

use crate::analysis::{AnalyzeError, Equilibrium, Stability};
use crate::mechanics::MechanicsError;
use crate::numeric::continuation::ContinuationError;
use crate::numeric::variational::FlowError;

/// Why a periodic motion could not be followed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PeriodicError {
    /// The model could not be analysed.
    #[error("{0}")]
    Analyze(#[from] AnalyzeError),
    /// The equations could not be compiled.
    #[error("{0}")]
    Mechanics(#[from] MechanicsError),
    /// No equilibrium is stable: no family of small periodic motions starts there.
    #[error("no equilibrium is stable: {0}")]
    NoStableEquilibrium(&'static str),
    /// The mode asked for does not exist (1-based).
    #[error("there is no mode {mode}: the stable equilibrium has {modes} oscillating mode(s)")]
    NoSuchMode {
        /// The mode asked for.
        mode: usize,
        /// The oscillating modes there are.
        modes: usize,
    },
    /// The model's potential or kinetic energy depends on t.
    #[error("the model's energies depend on t: it has no free periodic motions")]
    TimeInEnergies,
    /// The target amplitude is not positive and finite.
    #[error("the amplitude to reach must be positive and finite")]
    BadTarget,
    /// The model has no t-terms: nothing drives a forced response.
    #[error("the model has no harmonic forcing: there is no forced response")]
    NotDriven,
    /// The forcing multiplies a coordinate (parametric excitation).
    #[error(
        "the model's time terms multiply a coordinate (parametric excitation): the nonlinear \
         frequency response needs an additive harmonic forcing"
    )]
    Parametric,
    /// The frequency range is empty or not positive.
    #[error("the frequencies must be positive, with START and STOP different")]
    BadRange,
    /// The linear response at the start is unbounded (undamped, at resonance).
    #[error("the linear response at the start is not finite: start away from a resonance")]
    SingularStart,
    /// The periodic orbit at the start could not be found.
    #[error("no periodic orbit was found at the start: {0}")]
    Start(String),
    /// The flow over a period failed.
    #[error("{0}")]
    Flow(#[from] FlowError),
}

impl From<ContinuationError<FlowError>> for PeriodicError {
    fn from(e: ContinuationError<FlowError>) -> Self {
        match e {
            ContinuationError::Curve(f) => PeriodicError::Flow(f),
            other => PeriodicError::Start(other.to_string()),
        }
    }
}

/// The first equilibrium of an analysis that is stable (asymptotically or
/// marginally), with its index.
pub(crate) fn stable_equilibrium(equilibria: &[Equilibrium]) -> Option<(usize, &Equilibrium)> {
    equilibria.iter().enumerate().find(|(_, e)| {
        !e.requested
            && matches!(
                e.stability,
                Stability::Stable | Stability::AsymptoticallyStable
            )
    })
}
