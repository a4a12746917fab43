//! Floquet stability of a model with periodic coefficients (spec §3.7):
//! about each point at rest that balances at every t, the periodic
//! linearisation M(t) q'' + C(t) q' + K(t) q = 0 as y' = A(t) y with
//! A = [[0, I], [−M⁻¹K, −M⁻¹C]]; its monodromy Φ(T) over one period by
//! `numeric::variational::flow` (Gauss–Legendre, step doubling to
//! [`MONODROMY_RTOL`]); the multipliers μ (eigenvalues of Φ(T) by
//! `numeric::eigen`), the Floquet exponent, the characteristic exponents
//! and the label of §3.7's table with its `resonance`.
//!
//! [`labels_at`] gives the labels of a model at given parameter values (for
//! `vib map` and other callers that scan parameters): one call per point.

use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::Serialize;

use super::driver::{
    AnalyzeError, Equilibrium, Note, analyze, describe_point, singular_directions,
};
use super::stability::{ComplexValue, Stability};
use super::{MASS_DIAGONAL_TOLERANCE, MASS_PIVOT_TOLERANCE, MAX_EIGEN_ITERATIONS};
use super::{cholesky_lower, symmetric_part};
use crate::mechanics::periodic::{
    PeriodicLinearization, Periodicity, TimeDependence, periodic_linearization, time_dependence,
};
use crate::mechanics::system::NATIVE_AFTER;
use crate::mechanics::{Derived, MechanicsError};
use crate::model::{CheckError, ModelError, Override, OverrideError, check_source_detailed};
use crate::numeric::NumericError;
use crate::numeric::eigen::eigensystem;
use crate::numeric::variational::{Flow, FlowError, FlowOptions, JacobianSystem, flow};
use crate::symbolic::{Backend, Evaluator, Id};

/// The tolerance of §3.7 on |μ| = 1.
pub const MULTIPLIER_TOLERANCE: f64 = 1e-7;

/// The monodromy's relative error bound (§3.7 asks ≤ 1e-10).
pub const MONODROMY_RTOL: f64 = 1e-11;

/// |Im μ| at most this times |μ|: μ is real (for `resonance`).
const REAL_TOLERANCE: f64 = 1e-9;

/// Multipliers on the unit circle closer than this are one repeated μ,
/// checked for a full set of eigenvectors.
const CLUSTER_TOLERANCE: f64 = 1e-6;

/// A singular value of Φ − μI at most this times max(1, |Φ|) spans the
/// eigenspace of μ.
const NULL_TOLERANCE: f64 = 1e-6;

/// The residual at rest balances at a sample time when each |E_i| is at
/// most this times 1 + max |K_ij(t)| (as `Linearized::is_equilibrium`).
const BALANCE_TOLERANCE: f64 = 1e-8;

/// Which growing motion a parametric resonance has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Resonance {
    /// The dominant μ is real and negative: the motion repeats every 2T
    /// (the principal resonance, drive at twice the natural frequency).
    #[serde(rename = "period_2T")]
    Period2T,
    /// The dominant μ is real and positive: period T.
    #[serde(rename = "period_T")]
    PeriodT,
    /// The dominant μ is complex: a combination of two modes.
    #[serde(rename = "combination")]
    Combination,
}

impl Resonance {
    /// The JSON label.
    pub fn label(&self) -> &'static str {
        match self {
            Resonance::Period2T => "period_2T",
            Resonance::PeriodT => "period_T",
            Resonance::Combination => "combination",
        }
    }

    /// In words, for the text report.
    pub fn describe(&self) -> &'static str {
        match self {
            Resonance::Period2T => {
                "period 2T: the growing motion repeats every two periods (principal resonance)"
            }
            Resonance::PeriodT => "period T: the growing motion repeats every period",
            Resonance::Combination => "combination: the growing motion mixes two modes",
        }
    }
}

/// The Floquet analysis of one point (JSON `floquet`, §4.1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Floquet {
    /// T (s).
    pub period: f64,
    /// The multipliers μ, by |μ| descending (then by Im μ descending).
    pub multipliers: Vec<ComplexValue>,
    /// σ = ln(max |μ|)/T (1/s).
    pub exponent: f64,
    /// ρ = ln(μ)/T, principal logarithm, in the multipliers' order (1/s).
    pub characteristic_exponents: Vec<ComplexValue>,
    /// For `unstable_parametric`: which resonance.
    pub resonance: Option<Resonance>,
    /// tr Φ(T).
    #[serde(skip)]
    pub trace: f64,
    /// det Φ(T).
    #[serde(skip)]
    pub determinant: f64,
    /// The monodromy's estimated relative error.
    #[serde(skip)]
    pub error: f64,
}

impl Floquet {
    /// For one coordinate: |tr Φ(T)| − (1 + det Φ(T)), positive where a real
    /// multiplier lies outside the unit circle and zero on the transition
    /// curves (|tr Φ(T)| = 2 for an undamped model). `None` otherwise.
    pub fn transition_margin(&self) -> Option<f64> {
        (self.multipliers.len() == 2).then(|| self.trace.abs() - (1.0 + self.determinant))
    }
}

/// The linear periodic system y' = A(t) y about one point, from the
/// compiled periodic linearisation (native code after [`NATIVE_AFTER`]
/// evaluations, as the simulator's tapes).
pub struct PeriodicSystem {
    n: usize,
    evaluator: Evaluator,
    inputs: Vec<f64>,
    out: Vec<f64>,
}

impl PeriodicSystem {
    /// The system about `point` (SI, one value per coordinate).
    pub fn new(linearization: &PeriodicLinearization, point: &[f64]) -> PeriodicSystem {
        let n = linearization.n;
        let mut inputs = point.to_vec();
        inputs.resize(n, 0.0);
        inputs.push(0.0);
        PeriodicSystem {
            n,
            evaluator: Evaluator::tiered(linearization.tape.clone(), Backend::Native, NATIVE_AFTER),
            inputs,
            out: vec![0.0; n + 3 * n * n],
        }
    }

    /// The system of an n-coordinate tape with inputs (q, t, extra…) about
    /// `point`, evaluated by `evaluator` (a caller scanning parameters
    /// shares one generated code), with the `extra` inputs (parameters).
    pub fn with_evaluator(
        n: usize,
        evaluator: Evaluator,
        point: &[f64],
        extra: &[f64],
    ) -> PeriodicSystem {
        let mut inputs = point.to_vec();
        inputs.resize(n, 0.0);
        inputs.push(0.0);
        inputs.extend_from_slice(extra);
        PeriodicSystem {
            n,
            evaluator,
            inputs,
            out: vec![0.0; n + 3 * n * n],
        }
    }

    /// The evaluator back (to reuse for the next point).
    pub fn into_evaluator(self) -> Evaluator {
        self.evaluator
    }

    /// E(q0, 0, 0, t) and (M, C, K) at t.
    pub fn at(&mut self, t: f64) -> (Vec<f64>, [DMatrix<f64>; 3]) {
        let n = self.n;
        if let Some(time) = self.inputs.get_mut(n) {
            *time = t;
        }
        self.evaluator.eval(&self.inputs, &mut self.out);
        let block = |k: usize| DMatrix::from_row_slice(n, n, &self.out[n + k * n * n..][..n * n]);
        (self.out[..n].to_vec(), [block(0), block(1), block(2)])
    }

    /// A(t), row-major 2n × 2n.
    fn state_matrix(&mut self, t: f64, a: &mut [f64]) -> Result<(), NumericError> {
        let n = self.n;
        let (_, [m, c, k]) = self.at(t);
        let singular = || NumericError::SingularMassMatrix {
            t,
            state: vec![0.0; 2 * n],
        };
        let lu = m.lu();
        let (Some(mk), Some(mc)) = (lu.solve(&k), lu.solve(&c)) else {
            return Err(singular());
        };
        if mk.iter().chain(mc.iter()).any(|v| !v.is_finite()) {
            return Err(singular());
        }
        let d = 2 * n;
        a.fill(0.0);
        for i in 0..n {
            a[i * d + n + i] = 1.0;
            for j in 0..n {
                a[(n + i) * d + j] = -mk[(i, j)];
                a[(n + i) * d + n + j] = -mc[(i, j)];
            }
        }
        Ok(())
    }
}

impl JacobianSystem for PeriodicSystem {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        // The monodromy starts at y = 0 and stays there: no evaluation needed.
        if y.iter().all(|&v| v == 0.0) {
            dy.fill(0.0);
            return Ok(());
        }
        let d = 2 * self.n;
        let mut a = vec![0.0; d * d];
        self.state_matrix(t, &mut a)?;
        for (i, out) in dy.iter_mut().enumerate().take(d) {
            *out = (0..d).map(|j| a[i * d + j] * y[j]).sum();
        }
        Ok(())
    }

    fn jacobian(&mut self, t: f64, _y: &[f64], jacobian: &mut [f64]) -> Result<(), NumericError> {
        self.state_matrix(t, jacobian)
    }
}

/// A system y' = A(t) y given by a closure writing A(t) row-major (false
/// where it cannot be evaluated): for tests and callers with their own A.
pub struct ClosureSystem<F: FnMut(f64, &mut [f64]) -> bool> {
    /// The state's length.
    pub dim: usize,
    /// A(t).
    pub matrix: F,
}

impl<F: FnMut(f64, &mut [f64]) -> bool> JacobianSystem for ClosureSystem<F> {
    fn dim(&self) -> usize {
        self.dim
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        let d = self.dim;
        let mut a = vec![0.0; d * d];
        self.jacobian(t, y, &mut a)?;
        for (i, out) in dy.iter_mut().enumerate().take(d) {
            *out = (0..d).map(|j| a[i * d + j] * y[j]).sum();
        }
        Ok(())
    }

    fn jacobian(&mut self, t: f64, y: &[f64], jacobian: &mut [f64]) -> Result<(), NumericError> {
        if (self.matrix)(t, jacobian) {
            Ok(())
        } else {
            Err(NumericError::NonFinite {
                t,
                state: y.to_vec(),
            })
        }
    }
}

/// Φ(T) of y' = A(t) y over [0, T], to [`MONODROMY_RTOL`].
pub fn monodromy(system: &mut dyn JacobianSystem, period: f64) -> Result<Flow, FlowError> {
    let options = FlowOptions {
        rtol: MONODROMY_RTOL,
        atol: 1e-12,
        min_steps: 16,
        max_steps: 1 << 20,
        keep_states: false,
    };
    let zero = vec![0.0; system.dim()];
    flow(system, 0.0, period, &zero, &options)
}

/// −0 as 0.
fn clean(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x }
}

/// The multipliers, exponents and label of a monodromy matrix `phi` over
/// the period `period`; `None` where its eigenvalues cannot be computed.
pub fn classify(phi: &DMatrix<f64>, period: f64) -> Option<(Stability, Floquet)> {
    let mut values = eigensystem(phi).ok()?.values;
    values.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    let largest = values.first().map_or(0.0, |m| m.norm());
    let dominant = values.first().copied().unwrap_or_default();
    let on_circle = |m: &Complex64| (m.norm() - 1.0).abs() <= MULTIPLIER_TOLERANCE;
    let (stability, resonance) = if largest > 1.0 + MULTIPLIER_TOLERANCE {
        let resonance = if dominant.im.abs() > REAL_TOLERANCE * dominant.norm() {
            Resonance::Combination
        } else if dominant.re < 0.0 {
            Resonance::Period2T
        } else {
            Resonance::PeriodT
        };
        (Stability::UnstableParametric, Some(resonance))
    } else if values.iter().all(|m| m.norm() < 1.0 - MULTIPLIER_TOLERANCE) {
        (Stability::AsymptoticallyStable, None)
    } else if semisimple_on_circle(phi, &values, on_circle) {
        (Stability::Stable, None)
    } else {
        (Stability::Undetermined, None)
    };
    // ln|μ| within the monodromy's accuracy of 0 is 0 (a multiplier on the circle).
    let log_modulus = |m: &Complex64| {
        let l = m.norm().ln();
        if l.abs() <= 10.0 * MONODROMY_RTOL {
            0.0
        } else {
            l
        }
    };
    let exponent = values.first().map_or(f64::NEG_INFINITY, log_modulus) / period;
    let complex = |z: Complex64| ComplexValue {
        re: clean(z.re),
        im: clean(z.im),
    };
    let characteristic_exponents = values
        .iter()
        .map(|m| complex(Complex64::new(log_modulus(m), m.arg()) / period))
        .collect();
    Some((
        stability,
        Floquet {
            period,
            multipliers: values.iter().copied().map(complex).collect(),
            exponent: clean(exponent),
            characteristic_exponents,
            resonance,
            trace: phi.trace(),
            determinant: phi.determinant(),
            error: 0.0,
        },
    ))
}

/// True when every repeated multiplier on the unit circle has as many
/// eigenvectors as its multiplicity (the null space of Φ − μI by SVD).
fn semisimple_on_circle(
    phi: &DMatrix<f64>,
    values: &[Complex64],
    on_circle: impl Fn(&Complex64) -> bool,
) -> bool {
    let d = phi.nrows();
    let scale = phi.amax().max(1.0);
    let mut done = vec![false; values.len()];
    for (i, mu) in values.iter().enumerate() {
        if done[i] || !on_circle(mu) {
            continue;
        }
        let cluster: Vec<usize> = (i..values.len())
            .filter(|&j| (values[j] - mu).norm() <= CLUSTER_TOLERANCE)
            .collect();
        for &j in &cluster {
            done[j] = true;
        }
        if cluster.len() < 2 {
            continue;
        }
        let shifted = DMatrix::from_fn(d, d, |r, c| {
            let identity = if r == c { *mu } else { Complex64::default() };
            Complex64::new(phi[(r, c)], 0.0) - identity
        });
        let Some(svd) =
            nalgebra::linalg::SVD::try_new(shifted, false, false, 1e-15, MAX_EIGEN_ITERATIONS)
        else {
            return false;
        };
        let null = svd
            .singular_values
            .iter()
            .filter(|&&s| s <= NULL_TOLERANCE * scale)
            .count();
        if null < cluster.len() {
            return false;
        }
    }
    true
}

/// The times at which "for every t" is checked: S points spread over one
/// period, S = 8·(highest harmonic) + 32 (at most 4096), offset from the
/// grid so that no sample sits on a symmetric zero. A t-part that is a
/// trigonometric polynomial of degree < S/2 in ω0 t (products of up to
/// four harmonics of the highest one) that vanishes at S distinct points
/// of a period vanishes identically.
pub fn sample_times(periodicity: &Periodicity) -> Vec<f64> {
    let count = (8 * periodicity.highest_harmonic.max(1) + 32).min(4096) as usize;
    (0..count)
        .map(|k| periodicity.period * (k as f64 + 0.382) / count as f64)
        .collect()
}

/// The sample time at which E(q0, 0, 0, t) does not balance, if any.
pub fn unbalanced_at(system: &mut PeriodicSystem, times: &[f64]) -> Option<f64> {
    times.iter().copied().find(|&t| {
        let (residual, [_, _, k]) = system.at(t);
        let scale = 1.0 + k.amax();
        residual
            .iter()
            .any(|r| r.is_nan() || r.abs() > BALANCE_TOLERANCE * scale)
    })
}

/// The first sample time at which M(t) is not positive definite, if any.
pub fn singular_mass_at(system: &mut PeriodicSystem, times: &[f64]) -> Option<f64> {
    std::iter::once(0.0)
        .chain(times.iter().copied())
        .find(|&t| {
            let (_, [m, _, _]) = system.at(t);
            m.iter().any(|v| !v.is_finite())
                || cholesky_lower(
                    &symmetric_part(&m),
                    MASS_DIAGONAL_TOLERANCE,
                    MASS_PIVOT_TOLERANCE,
                )
                .is_err()
        })
}

/// True when K(t) stacked over the sample times has full column rank: the
/// point at rest is pinned by the t-terms (see [`PeriodicModel::isolated`]).
pub fn isolated_at(system: &mut PeriodicSystem, times: &[f64]) -> bool {
    let n = system.n;
    let mut stacked = DMatrix::<f64>::zeros(n * times.len(), n);
    for (row, &t) in times.iter().enumerate() {
        let (_, [_, _, k]) = system.at(t);
        stacked.view_mut((row * n, 0), (n, n)).copy_from(&k);
    }
    if stacked.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let Some(svd) =
        nalgebra::linalg::SVD::try_new(stacked, false, false, f64::EPSILON, MAX_EIGEN_ITERATIONS)
    else {
        return false;
    };
    let values = svd.singular_values;
    let largest = values.max();
    largest > 0.0 && values.min() > 1e-9 * largest
}

/// Why the Floquet analysis of a point gave no multipliers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FloquetFailure {
    /// The monodromy could not be integrated.
    #[error("the monodromy could not be integrated: {0}")]
    Flow(#[from] FlowError),
    /// Its eigenvalues could not be computed.
    #[error("the multipliers could not be computed")]
    Eigen,
}

/// The label and Floquet analysis about one point of a periodic model.
pub fn floquet_at(
    system: &mut PeriodicSystem,
    period: f64,
) -> Result<(Stability, Floquet), FloquetFailure> {
    let flow = monodromy(system, period)?;
    let (stability, mut floquet) =
        classify(&flow.sensitivity, period).ok_or(FloquetFailure::Eigen)?;
    floquet.error = flow.error;
    Ok((stability, floquet))
}

/// Why a periodic model has no free response in closed form.
pub const NO_CLOSED_FORM: &str = "the coefficients are periodic in t: the linearised motion has \
     no closed form (`vib simulate` integrates it)";

/// A model whose t-terms are periodic and multiply the motion, ready for
/// the Floquet analysis of its points at rest.
pub struct PeriodicModel {
    /// T and the frequencies.
    pub periodicity: Periodicity,
    /// E(q, 0, 0, t), M, C, K compiled.
    pub linearization: PeriodicLinearization,
    /// Where "for every t" is checked.
    times: Vec<f64>,
}

impl PeriodicModel {
    /// The periodic model of `derived`, when `parametric` (some t-term
    /// multiplies a coordinate, velocity or acceleration) and its t-terms
    /// are periodic; `None` otherwise.
    pub fn detect(
        derived: &mut Derived,
        parametric: bool,
    ) -> Result<Option<PeriodicModel>, MechanicsError> {
        if !parametric {
            return Ok(None);
        }
        let equations: Vec<Id> = derived.derivations.iter().map(|d| d.equation).collect();
        let TimeDependence::Periodic(periodicity) = time_dependence(&mut derived.store, &equations)
        else {
            return Ok(None);
        };
        let linearization = periodic_linearization(&mut derived.store, &equations)
            .map_err(|e| MechanicsError::EquilibriumDependsOn { symbol: e.0 })?;
        let times = sample_times(&periodicity);
        Ok(Some(PeriodicModel {
            periodicity,
            linearization,
            times,
        }))
    }

    /// True when the point is pinned by the t-terms although the time-free
    /// part's equilibria are not isolated (Mathieu's x'' + ε cos(ωt) x = 0
    /// holds at every t only at x = 0): K(t) stacked over the sample times
    /// has full column rank.
    pub fn isolated(&self, point: &[f64]) -> bool {
        let mut system = PeriodicSystem::new(&self.linearization, point);
        isolated_at(&mut system, &self.times)
    }

    /// Replaces the time-invariant analysis of `e` (equilibrium `number`,
    /// 1-based) by the Floquet analysis about its point: M, C, K at t = 0,
    /// the multipliers and §3.7's label; modes, eigenvalues and conditions
    /// cleared. Returns the notes it needs.
    pub fn apply(&self, e: &mut Equilibrium, names: &[String], number: usize) -> Vec<Note> {
        let mut notes = Vec::new();
        let mut system = PeriodicSystem::new(&self.linearization, &e.values);
        let (_, [m, c, k]) = system.at(0.0);
        let rows = |a: &DMatrix<f64>| -> Vec<Vec<f64>> {
            (0..a.nrows())
                .map(|i| (0..a.ncols()).map(|j| clean(a[(i, j)])).collect())
                .collect()
        };
        e.mass_matrix = rows(&m);
        e.damping_matrix = rows(&c);
        e.stiffness_matrix = rows(&k);
        e.eigenvalues.clear();
        e.modes.clear();
        e.modal_basis = None;
        e.real_motions.clear();
        e.eigen = None;
        e.stability_condition = None;
        e.damping_condition = None;
        e.signs_assumed = false;
        e.velocity_stabilisation = false;
        e.gyroscopic_stabilisation = false;
        e.stability = Stability::Undetermined;
        if unbalanced_at(&mut system, &self.times).is_some() {
            notes.push(Note::NotBalancedAtEveryT {
                number,
                point: describe_point(names, &e.values),
            });
        }
        if let Some(t) = singular_mass_at(&mut system, &self.times) {
            let (_, [m, _, _]) = system.at(t);
            if e.singular_coordinates.is_empty() {
                e.singular_coordinates = singular_directions(&m, names);
            }
            return notes;
        }
        match floquet_at(&mut system, self.periodicity.period) {
            Ok((stability, floquet)) => {
                e.stability = stability;
                e.floquet = Some(floquet);
            }
            Err(failure) => notes.push(Note::FloquetFailed {
                number,
                reason: failure.to_string(),
            }),
        }
        notes
    }
}

/// One equilibrium's label at a parameter point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointLabel {
    /// The equilibrium, in coordinate order (SI).
    pub position: Vec<f64>,
    /// Its label (§3.3, or §3.7 for a periodic model).
    pub stability: Stability,
    /// For a periodic one-coordinate model: |tr Φ(T)| − (1 + det Φ(T)),
    /// a continuous function of the parameters whose zeros are the
    /// transition curves (bisect on its sign).
    pub transition_margin: Option<f64>,
}

/// Why [`labels_at`] gave no labels.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LabelError {
    /// The model with these values has errors.
    #[error("the model has errors")]
    Model(Vec<ModelError>),
    /// An override is wrong (no such parameter, a unit of another dimension).
    #[error("{0}")]
    Override(OverrideError),
    /// The analysis failed.
    #[error("{0}")]
    Analyze(AnalyzeError),
}

/// The label of every equilibrium of the model `source` with `overrides`
/// (the parameter values of the point, as `--set` gives them): what
/// `vib map` needs per grid point. Periodic models get §3.7's labels and
/// their transition margin; others §3.3's. Equivalent to `vib analyze`
/// with those `--set`s, so one call costs one analysis.
pub fn labels_at(source: &str, overrides: &[Override]) -> Result<Vec<PointLabel>, LabelError> {
    let model = check_source_detailed(source, overrides).map_err(|e| match e {
        CheckError::Model(errors) => LabelError::Model(errors),
        CheckError::Usage(error) => LabelError::Override(error),
    })?;
    let analysis = analyze(&model, &[]).map_err(LabelError::Analyze)?;
    Ok(analysis.equilibria.iter().map(point_label).collect())
}

/// The label of one analysed equilibrium.
pub fn point_label(e: &Equilibrium) -> PointLabel {
    PointLabel {
        position: e.values.clone(),
        stability: e.stability,
        transition_margin: e.floquet.as_ref().and_then(Floquet::transition_margin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Φ(T) of a constant A is exp(AT): for the undamped oscillator
    /// x'' + ω²x = 0 it is the rotation by ωT.
    #[test]
    fn constant_oscillator_gives_the_rotation() {
        let omega = 1.7;
        let mut system = ClosureSystem {
            dim: 2,
            matrix: |_: f64, a: &mut [f64]| {
                a.copy_from_slice(&[0.0, 1.0, -omega * omega, 0.0]);
                true
            },
        };
        // ωT < π: the principal logarithm gives Im ρ = ω itself.
        let period = 1.3;
        let flow = monodromy(&mut system, period).expect("integrates");
        let phi = &flow.sensitivity;
        let (c, s) = ((omega * period).cos(), (omega * period).sin());
        let expected = [c, s / omega, -omega * s, c];
        for (got, want) in phi.transpose().iter().zip(expected) {
            assert!((got - want).abs() < 1e-10, "{got} vs {want}");
        }
        let (stability, floquet) = classify(phi, period).expect("eigenvalues");
        assert_eq!(stability, Stability::Stable);
        assert!(floquet.exponent.abs() < 1e-10);
        assert!((floquet.characteristic_exponents[0].im.abs() - omega).abs() < 1e-9);
    }

    #[test]
    fn labels_follow_the_table() {
        let t = 1.0;
        let label = |rows: [f64; 4]| classify(&DMatrix::from_row_slice(2, 2, &rows), t);
        let (s, f) = label([-2.0, 0.0, 0.0, -0.5]).expect("eigen");
        assert_eq!(
            (s, f.resonance),
            (Stability::UnstableParametric, Some(Resonance::Period2T))
        );
        let (s, f) = label([3.0, 0.0, 0.0, 1.0 / 3.0]).expect("eigen");
        assert_eq!(
            (s, f.resonance),
            (Stability::UnstableParametric, Some(Resonance::PeriodT))
        );
        assert!((f.exponent - 3f64.ln()).abs() < 1e-15);
        let (s, _) = label([0.5, 0.1, 0.0, -0.3]).expect("eigen");
        assert_eq!(s, Stability::AsymptoticallyStable);
        // μ = 1 twice with one eigenvector (a free mass): undetermined.
        let (s, _) = label([1.0, 1.0, 0.0, 1.0]).expect("eigen");
        assert_eq!(s, Stability::Undetermined);
        // μ = 1 twice with two eigenvectors: stable.
        let (s, _) = label([1.0, 0.0, 0.0, 1.0]).expect("eigen");
        assert_eq!(s, Stability::Stable);
        let rotation = |a: f64, r: f64| [r * a.cos(), -r * a.sin(), r * a.sin(), r * a.cos()];
        let (s, f) =
            classify(&DMatrix::from_row_slice(2, 2, &rotation(0.7, 1.5)), t).expect("eigen");
        assert_eq!(
            (s, f.resonance),
            (Stability::UnstableParametric, Some(Resonance::Combination))
        );
    }
}
