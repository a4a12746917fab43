//! The compiled system of a model with holonomic constraints (spec §3.8):
//! the index-1 form, q'' and λ solved together from the augmented system
//!
//! ```text
//! [ M    Φ_qᵀ ] [ q'' ]   [ f ]
//! [ Φ_q  0    ] [ λ   ] = [ γ ]
//! ```
//!
//! (γ = −(d/dt Φ_q) q' − Φ_tt − 2 Φ_qt q'), and the projections that keep a
//! state on Φ = 0 and Φ_q q' + Φ_t = 0. State layout `[q, q']` as for
//! [`super::CompiledSystem`].

use nalgebra::{DMatrix, DVector};

use super::derive::{Derived, MechanicsError};
use crate::model::Model;
use crate::numeric::{EvaluationError, NumericError, OdeSystem, check_state_length};
use crate::symbolic::{SymId, Tape};

/// Newton iterations of one projection onto Φ = 0 (quadratic convergence
/// needs a handful from a step's drift; the bound only stops a divergence).
const PROJECTION_ITERATIONS: usize = 50;

/// A constrained model compiled for numeric integration.
#[derive(Debug, Clone)]
pub struct ConstrainedSystem {
    n: usize,
    m: usize,
    /// M (n×n), f (n), Φ_q (m×n), γ (m) from `[q, q', t]`.
    dynamics: Tape,
    /// Φ (m), Φ_q (m×n), Φ_t (m) from `[q, q', t]`.
    manifold: Tape,
    /// T, V.
    energy: Tape,
    scratch: [Vec<f64>; 3],
    inputs: Vec<f64>,
    dynamics_values: Vec<f64>,
    manifold_values: Vec<f64>,
    names: Vec<String>,
    constraint_names: Vec<String>,
    initial: Vec<f64>,
}

/// How far a position is from one constraint's manifold.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// The constraint's name.
    pub constraint: String,
    /// Φ_k(q, t), in Φ's unit.
    pub residual: f64,
    /// |Φ_k| / ‖∇Φ_k‖: the distance to the manifold in the coordinates' units.
    pub distance: f64,
}

fn compile_error(e: crate::symbolic::UnboundSymbol) -> MechanicsError {
    MechanicsError::NotNumeric { symbol: e.0 }
}

impl ConstrainedSystem {
    /// Compiles the augmented system of a derived model with constraints.
    pub fn new(derived: &Derived, model: &Model) -> Result<ConstrainedSystem, MechanicsError> {
        let mass_form = derived.complete_mass_form()?;
        let mut store = derived.store.clone();
        let n = derived.coordinates.len();
        let constraints = &derived.constraints;
        let m = constraints.len();
        let t = store.time();
        let mut inputs: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        inputs.extend(derived.coordinates.iter().map(|c| c[1]));
        inputs.push(t);
        let mut dynamics: Vec<_> = mass_form
            .mass
            .iter()
            .map(|&e| store.collect_motion(e))
            .collect();
        for &f in &mass_form.rhs {
            dynamics.push(store.collect_motion(f));
        }
        dynamics.extend_from_slice(&constraints.gradient);
        dynamics.extend_from_slice(&constraints.bias);
        let mut manifold = constraints.phi.clone();
        manifold.extend_from_slice(&constraints.gradient);
        manifold.extend_from_slice(&constraints.time_rate);
        let energies = [derived.energies.kinetic, derived.energies.potential];
        let dynamics = Tape::compile(&store, &dynamics, &inputs).map_err(compile_error)?;
        let manifold = Tape::compile(&store, &manifold, &inputs).map_err(compile_error)?;
        let energy = Tape::compile(&store, &energies, &inputs).map_err(compile_error)?;
        let mut initial = vec![0.0; 2 * n];
        if let Some(init) = &model.init {
            for (i, v) in init.iter().enumerate().take(n) {
                initial[i] = v.position;
                initial[n + i] = v.velocity;
            }
        }
        Ok(ConstrainedSystem {
            n,
            m,
            scratch: [dynamics.scratch(), manifold.scratch(), energy.scratch()],
            dynamics_values: vec![0.0; dynamics.outputs()],
            manifold_values: vec![0.0; manifold.outputs()],
            dynamics,
            manifold,
            energy,
            inputs: vec![0.0; 2 * n + 1],
            names: model.coords.iter().map(|c| c.name.clone()).collect(),
            constraint_names: constraints.names.clone(),
            initial,
        })
    }

    /// The initial state from `init` (zeros where not given), unprojected.
    pub fn initial_state(&self) -> Vec<f64> {
        self.initial.clone()
    }

    /// Number of coordinates.
    pub fn coordinates(&self) -> usize {
        self.n
    }

    /// Number of constraints.
    pub fn constraints(&self) -> usize {
        self.m
    }

    /// The names of the state's entries: `x`, …, `x'`, ….
    pub fn state_names(&self) -> Vec<String> {
        let mut names = self.names.clone();
        names.extend(self.names.iter().map(|n| format!("{n}'")));
        names
    }

    /// The multipliers' column names, `λ_NAME`.
    pub fn multiplier_names(&self) -> Vec<String> {
        self.constraint_names
            .iter()
            .map(|c| format!("λ_{c}"))
            .collect()
    }

    fn load(&mut self, t: f64, q: &[f64], v: &[f64]) {
        let n = self.n;
        self.inputs[..n].copy_from_slice(&q[..n]);
        self.inputs[n..2 * n].copy_from_slice(&v[..n]);
        self.inputs[2 * n] = t;
    }

    /// Kinetic and potential energy at a state.
    pub fn energy(&mut self, t: f64, state: &[f64]) -> (f64, f64) {
        let n = self.n;
        if state.len() < 2 * n {
            return (f64::NAN, f64::NAN);
        }
        let (q, v) = state.split_at(n);
        self.load(t, q, v);
        let mut out = [0.0; 2];
        self.energy
            .eval(&self.inputs, &mut self.scratch[2], &mut out);
        (out[0], out[1])
    }

    /// q'' and λ at a state, from the augmented system.
    pub fn solve(
        &mut self,
        t: f64,
        y: &[f64],
        accelerations: &mut [f64],
        multipliers: &mut [f64],
    ) -> Result<(), NumericError> {
        let (n, m) = (self.n, self.m);
        if y.len() != 2 * n || accelerations.len() != n || multipliers.len() != m {
            return Err(crate::numeric::OptionsError::StateLength {
                length: y.len(),
                coordinates: n,
            }
            .into());
        }
        let (q, v) = y.split_at(n);
        self.load(t, q, v);
        self.dynamics.eval(
            &self.inputs,
            &mut self.scratch[0],
            &mut self.dynamics_values,
        );
        let values = &self.dynamics_values;
        let size = n + m;
        let mut a = DMatrix::<f64>::zeros(size, size);
        let mut b = DVector::<f64>::zeros(size);
        for i in 0..n {
            for j in 0..n {
                a[(i, j)] = values[i * n + j];
            }
            b[i] = values[n * n + i];
        }
        let gradient = n * n + n;
        for k in 0..m {
            for j in 0..n {
                let g = values[gradient + k * n + j];
                a[(n + k, j)] = g;
                a[(j, n + k)] = g;
            }
            b[n + k] = values[gradient + m * n + k];
        }
        let solution = a.lu().solve(&b).filter(|x| x.iter().all(|v| v.is_finite()));
        let Some(x) = solution else {
            if values.iter().all(|v| v.is_finite()) {
                return Err(NumericError::Evaluation {
                    t,
                    cause: EvaluationError::ConstraintsDependent {
                        constraints: self.constraint_names.clone(),
                    },
                });
            }
            return Err(NumericError::NonFinite {
                t,
                state: y.to_vec(),
            });
        };
        accelerations.copy_from_slice(&x.as_slice()[..n]);
        multipliers.copy_from_slice(&x.as_slice()[n..]);
        Ok(())
    }

    /// λ at a state.
    pub fn multipliers(&mut self, t: f64, y: &[f64]) -> Result<Vec<f64>, NumericError> {
        let mut a = vec![0.0; self.n];
        let mut l = vec![0.0; self.m];
        self.solve(t, y, &mut a, &mut l)?;
        Ok(l)
    }

    /// Φ, Φ_q (row-major) and Φ_t at (q, q', t).
    fn manifold_at(&mut self, t: f64, q: &[f64], v: &[f64]) -> (Vec<f64>, DMatrix<f64>, Vec<f64>) {
        let (n, m) = (self.n, self.m);
        self.load(t, q, v);
        self.manifold.eval(
            &self.inputs,
            &mut self.scratch[1],
            &mut self.manifold_values,
        );
        let values = &self.manifold_values;
        let phi = values[..m].to_vec();
        let g = DMatrix::from_row_slice(m, n, &values[m..m + m * n]);
        let rate = values[m + m * n..].to_vec();
        (phi, g, rate)
    }

    /// Each constraint's residual and distance at the positions `q`.
    pub fn violations(&mut self, t: f64, q: &[f64]) -> Vec<Violation> {
        let zeros = vec![0.0; self.n];
        let (phi, g, _) = self.manifold_at(t, q, &zeros);
        (0..self.m)
            .map(|k| {
                let norm = g.row(k).norm();
                Violation {
                    constraint: self.constraint_names.get(k).cloned().unwrap_or_default(),
                    residual: phi[k],
                    distance: if norm > 0.0 {
                        phi[k].abs() / norm
                    } else {
                        phi[k].abs()
                    },
                }
            })
            .collect()
    }

    /// The velocity-level residuals Φ_q q' + Φ_t.
    pub fn velocity_residuals(&mut self, t: f64, y: &[f64]) -> Vec<f64> {
        let n = self.n;
        let (q, v) = y.split_at(n.min(y.len()));
        let (_, g, rate) = self.manifold_at(t, q, v);
        let gv = &g * DVector::from_column_slice(v);
        (0..self.m).map(|k| gv[k] + rate[k]).collect()
    }

    /// Moves q to the nearest point of Φ = 0 (Gauss–Newton on the minimal
    /// correction, q ← q − Φ_qᵀ (Φ_q Φ_qᵀ)⁻¹ Φ) and q' onto
    /// Φ_q q' + Φ_t = 0 (its orthogonal projection).
    pub fn project_state(&mut self, t: f64, y: &mut [f64]) -> Result<(), NumericError> {
        let n = self.n;
        if y.len() != 2 * n {
            return Err(crate::numeric::OptionsError::StateLength {
                length: y.len(),
                coordinates: n,
            }
            .into());
        }
        let zeros = vec![0.0; n];
        let mut converged = false;
        for _ in 0..PROJECTION_ITERATIONS {
            let q = y[..n].to_vec();
            let (phi, g, _) = self.manifold_at(t, &q, &zeros);
            let scale = q.iter().fold(1e-300f64, |a, b| a.max(b.abs()));
            let distance = (0..self.m)
                .map(|k| phi[k].abs() / g.row(k).norm().max(1e-300))
                .fold(0.0f64, f64::max);
            if distance <= 1e-15 * scale.max(1e-12) {
                converged = true;
                break;
            }
            let Some(correction) = minimal_correction(&g, &phi) else {
                break;
            };
            for (value, c) in y[..n].iter_mut().zip(correction.iter()) {
                *value -= c;
            }
            if correction.norm() <= 1e-16 * scale {
                converged = true;
                break;
            }
        }
        if !converged {
            let q = y[..n].to_vec();
            let worst = self
                .violations(t, &q)
                .into_iter()
                .max_by(|a, b| a.distance.total_cmp(&b.distance));
            if let Some(worst) = worst
                && (worst.distance.is_nan()
                    || worst.distance > 1e-12 * q.iter().fold(1.0f64, |a, b| a.max(b.abs())))
            {
                return Err(NumericError::Evaluation {
                    t,
                    cause: EvaluationError::ProjectionFailed {
                        constraint: worst.constraint,
                        residual: worst.residual,
                    },
                });
            }
        }
        let (q, v) = y.split_at(n);
        let (q, v) = (q.to_vec(), v.to_vec());
        let (_, g, rate) = self.manifold_at(t, &q, &v);
        let mut residual = &g * DVector::from_column_slice(&v);
        for k in 0..self.m {
            residual[k] += rate[k];
        }
        if let Some(correction) = minimal_correction(&g, residual.as_slice()) {
            for (value, c) in y[n..].iter_mut().zip(correction.iter()) {
                *value -= c;
            }
        }
        Ok(())
    }
}

/// Φ_qᵀ (Φ_q Φ_qᵀ)⁻¹ r: the smallest change of q (or q') that removes the
/// residual r to first order; None where Φ_q has dependent rows.
fn minimal_correction(g: &DMatrix<f64>, r: &[f64]) -> Option<DVector<f64>> {
    let gram = g * g.transpose();
    let mu = gram.lu().solve(&DVector::from_column_slice(r))?;
    let correction = g.transpose() * mu;
    correction
        .iter()
        .all(|v| v.is_finite())
        .then_some(correction)
}

impl OdeSystem for ConstrainedSystem {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        let n = self.n;
        check_state_length(n, y, dy)?;
        let mut lambda = vec![0.0; self.m];
        let (dq, dv) = dy.split_at_mut(n);
        dq.copy_from_slice(&y[n..]);
        self.solve(t, y, dv, &mut lambda)
    }

    fn project(&mut self, t: f64, y: &mut [f64]) -> Result<bool, NumericError> {
        self.project_state(t, y)?;
        Ok(true)
    }
}
