//! A measured free decay set beside a model (`vib identify --model`): the
//! model's first stable equilibrium, its first mode's ω_n and ζ, and the
//! relative differences from the measurement.

use crate::analysis::driver::analyze;
use crate::analysis::{AnalyzeError, Equilibrium, Stability};
use crate::model::Model;

use super::Identification;

/// The model's values compared with the measured ones.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelComparison {
    /// The equilibrium compared with: its coordinate names and SI values.
    pub coordinates: Vec<String>,
    /// The point, in coordinate order (SI).
    pub point: Vec<f64>,
    /// The model's ω_n of mode 1 there (rad/s).
    pub omega_n: f64,
    /// The model's ζ of mode 1 there, if it has one.
    pub zeta: Option<f64>,
    /// (measured − model)/model for ω_n; `None` when the model's is 0.
    pub omega_n_difference: Option<f64>,
    /// (measured − model)/model for ζ; `None` without a model ζ or at ζ = 0.
    pub zeta_difference: Option<f64>,
}

/// Why a model cannot be compared with the measurement.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// The analysis of the model failed.
    #[error("{0}")]
    Analysis(#[from] AnalyzeError),
    /// No equilibrium of the model is stable.
    #[error("the model has no stable equilibrium to compare the measurement with")]
    NoStableEquilibrium,
    /// The first mode of the stable equilibrium has no positive ω_n.
    #[error("the first mode of the stable equilibrium has no natural frequency")]
    NoNaturalFrequency,
}

/// Compares a measurement with mode 1 at the model's first stable equilibrium.
pub fn compare_with_model(
    model: &Model,
    measured: &Identification,
) -> Result<ModelComparison, CompareError> {
    let analysis = analyze(model, &[])?;
    let equilibrium =
        first_stable(&analysis.equilibria).ok_or(CompareError::NoStableEquilibrium)?;
    let mode = equilibrium.modes.first();
    let omega_n = mode
        .and_then(|m| m.omega_n)
        .filter(|w| *w > 0.0)
        .ok_or(CompareError::NoNaturalFrequency)?;
    let zeta = mode.and_then(|m| m.zeta);
    Ok(ModelComparison {
        coordinates: model.coords.iter().map(|c| c.name.clone()).collect(),
        point: equilibrium.values.clone(),
        omega_n,
        zeta,
        omega_n_difference: relative_difference(omega_n, measured.omega_n),
        zeta_difference: zeta.and_then(|z| relative_difference(z, measured.zeta)),
    })
}

fn first_stable(equilibria: &[Equilibrium]) -> Option<&Equilibrium> {
    equilibria.iter().find(|e| {
        matches!(
            e.stability,
            Stability::Stable | Stability::AsymptoticallyStable
        )
    })
}

/// (measured − model) / model; `None` when the model's value is 0.
fn relative_difference(model: f64, measured: f64) -> Option<f64> {
    (model != 0.0 && model.is_finite()).then(|| (measured - model) / model)
}
