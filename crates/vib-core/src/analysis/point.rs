//! The result types of one analysed point, shared by the whole-model
//! analysis (`driver`), the forced response (`forced`) and the sweeps: the
//! linearisation about a point with its modes and stability
//! ([`Equilibrium`]), and why a model could not be analysed
//! ([`AnalyzeError`]). Defined here, below both, so that neither imports
//! the other's types.

use serde::Serialize;

use super::modes::{ModalBasis, Parts};
use super::named::Named;
use super::stability::StateEigen;
use super::{AnalysisError, ComplexValue, Mode, Stability};
use crate::mechanics::MechanicsError;

/// The linearisation about one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Equilibrium {
    /// The point, by coordinate name, in SI.
    pub point: Named<f64>,
    /// M.
    pub mass_matrix: Vec<Vec<f64>>,
    /// C.
    pub damping_matrix: Vec<Vec<f64>>,
    /// K.
    pub stiffness_matrix: Vec<Vec<f64>>,
    /// The non-classical parts present (§3.2).
    pub parts: Parts,
    /// Eigenvalues of the state matrix, sorted.
    pub eigenvalues: Vec<ComplexValue>,
    /// The stability label.
    pub stability: Stability,
    /// `K > 0` (one coordinate) or Sylvester's criterion (2–3 conservative
    /// coordinates) in the parameters, at a parameter-free position.
    pub stability_condition: Option<String>,
    /// Which modes `modes` are; `None` where M is singular.
    pub modal_basis: Option<ModalBasis>,
    /// The normal modes ascending in ω², or the complex modes by |λ|.
    pub modes: Vec<Mode>,
    /// A periodic model's multipliers and exponents (§3.7); M, C, K are
    /// then those at t = 0, and `modes` and `eigenvalues` are empty.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floquet: Option<super::floquet::Floquet>,
    /// Real eigenvalues ≠ 0: non-oscillating motions (text: time constants).
    #[serde(skip)]
    pub real_motions: Vec<f64>,
    /// Coordinates along which M is singular here (empty when it is not).
    #[serde(skip)]
    pub singular_coordinates: Vec<String>,
    /// Stable although K is not positive definite: the gyroscopic terms hold it.
    #[serde(skip)]
    pub gyroscopic_stabilisation: bool,
    /// The model is linear (see `driver::Linearized::linear`).
    #[serde(skip)]
    pub linear_model: bool,
    /// The conditions were simplified with the parameters' declared signs.
    #[serde(skip)]
    pub signs_assumed: bool,
    /// Stable although K is not positive definite, held by the damping or
    /// feedback (the gyroscopic part alone would not hold it).
    #[serde(skip)]
    pub velocity_stabilisation: bool,
    /// The state eigenvalues and eigenvectors.
    #[serde(skip)]
    pub eigen: Option<StateEigen>,
    /// With damping: the condition for asymptotic stability (`c > 0`).
    #[serde(skip)]
    pub damping_condition: Option<String>,
    /// The point in coordinate order.
    #[serde(skip)]
    pub values: Vec<f64>,
    /// True for a point given with `--at` that is not an equilibrium.
    #[serde(skip)]
    pub not_an_equilibrium: bool,
    /// True for a point given with `--at`.
    #[serde(skip)]
    pub requested: bool,
    /// A constrained model's multipliers and constraint forces here (§3.8).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub constraint_data: Option<super::constrained::EquilibriumConstraints>,
}

/// Why a model could not be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalyzeError {
    /// The symbolic stage failed.
    #[error("{0}")]
    Mechanics(#[from] MechanicsError),
    /// The numeric stage failed (e.g. a coordinate without inertia).
    #[error("{0}")]
    Numeric(#[from] AnalysisError),
}

impl Equilibrium {
    /// The point `values` of the coordinates `names` (−0 printed as 0) with
    /// its M, C and K, before any analysis: no eigenvalues, modes or
    /// stability yet (`Undetermined`), not linear, not requested, no
    /// constraints.
    pub(crate) fn unanalysed(
        names: &[String],
        values: &[f64],
        mass_matrix: Vec<Vec<f64>>,
        damping_matrix: Vec<Vec<f64>>,
        stiffness_matrix: Vec<Vec<f64>>,
    ) -> Self {
        Equilibrium {
            point: names
                .iter()
                .zip(values)
                .map(|(n, v)| (n.clone(), if *v == 0.0 { 0.0 } else { *v }))
                .collect(),
            mass_matrix,
            damping_matrix,
            stiffness_matrix,
            parts: Parts::default(),
            eigenvalues: Vec::new(),
            stability: Stability::Undetermined,
            stability_condition: None,
            modal_basis: None,
            modes: Vec::new(),
            floquet: None,
            real_motions: Vec::new(),
            singular_coordinates: Vec::new(),
            gyroscopic_stabilisation: false,
            velocity_stabilisation: false,
            linear_model: false,
            signs_assumed: false,
            eigen: None,
            damping_condition: None,
            values: values.to_vec(),
            not_an_equilibrium: false,
            requested: false,
            constraint_data: None,
        }
    }

    /// Fills the results of the state eigenproblem and the modal analysis:
    /// the eigenvalues, the non-oscillating motions (real λ ≠ 0), the parts,
    /// the modal basis and the modes.
    pub(crate) fn set_modal_results(
        &mut self,
        eigen: StateEigen,
        parts: Parts,
        basis: ModalBasis,
        modes: Vec<Mode>,
    ) {
        self.real_motions = eigen
            .values
            .iter()
            .filter(|v| v.im == 0.0 && v.re != 0.0)
            .map(|v| v.re)
            .collect();
        self.eigenvalues = eigen
            .values
            .iter()
            .copied()
            .map(ComplexValue::from)
            .collect();
        self.parts = parts;
        self.modal_basis = Some(basis);
        self.modes = modes;
        self.eigen = Some(eigen);
    }
}
