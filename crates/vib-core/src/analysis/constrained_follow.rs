//! The linearisation on the constraints followed in one parameter (for
//! `frf --param` where it depends on the swept parameter): at each value
//! p the equilibrium on the constraints, E(q0; p) + Φ_q(q0; p)ᵀ λ = 0 and
//! Φ(q0; p) = 0, solved again by Newton's method from the last value's
//! (q0, λ), and the augmented system of M, C, K + Σ λ_k ∇²Φ_k bordered by
//! Φ_q at it, all evaluated with p as an input. Its first n unknowns are
//! X = Z (K_r − Ω²M_r + iΩC_r)⁻¹ Zᵀ F exactly, Z the tangent basis at p.

use nalgebra::{DMatrix, DVector};

use super::constrained::{Balance, add_curvature, augment, newton_from, tangent_basis};
use crate::mechanics::Derived;
use crate::symbolic::{SymId, Tape, UnboundSymbol};

/// The constrained linearisation of a derived model as a function of one
/// parameter, with the equilibrium it follows.
pub struct FollowedConstraints {
    n: usize,
    m: usize,
    /// E (n), ∂E/∂q (n²), M (n²), C (n²), K (n²), Φ (m), Φ_q (m n),
    /// ∇²Φ_k (m n²) from `[q, t = 0, p]`.
    tape: Tape,
    scratch: Vec<f64>,
    values: Vec<f64>,
    q: Vec<f64>,
    lambda: Vec<f64>,
}

impl FollowedConstraints {
    /// Compiles the model's constrained linearisation with `parameter` as
    /// an input, following the equilibrium (`q0`, `lambda0`) found at its
    /// value in the model.
    pub fn new(
        derived: &mut Derived,
        parameter: SymId,
        q0: &[f64],
        lambda0: &[f64],
    ) -> Result<FollowedConstraints, UnboundSymbol> {
        let lin = derived.linearize();
        let t = derived.store.time();
        let mut inputs: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        inputs.push(t);
        inputs.push(parameter);
        let c = &derived.constraints;
        let mut outputs = lin.residual.clone();
        for part in [
            &lin.jacobian,
            &lin.mass,
            &lin.damping,
            &lin.stiffness,
            &c.phi,
            &c.gradient,
            &c.hessians,
        ] {
            outputs.extend_from_slice(part);
        }
        let tape = Tape::compile(&derived.store, &outputs, &inputs)?;
        Ok(FollowedConstraints {
            n: derived.coordinates.len(),
            m: c.len(),
            scratch: tape.scratch(),
            values: vec![0.0; tape.outputs()],
            tape,
            q: q0.to_vec(),
            lambda: lambda0.to_vec(),
        })
    }

    /// Evaluates every output at (q, p).
    fn eval(&mut self, q: &[f64], p: f64) -> bool {
        let mut input = q.to_vec();
        input.push(0.0);
        input.push(p);
        self.tape.eval(&input, &mut self.scratch, &mut self.values);
        self.values.iter().all(|v| v.is_finite())
    }

    /// The n × n block `index` (0: ∂E/∂q, 1: M, 2: C, 3: K) of the last
    /// evaluation.
    fn block(&self, index: usize) -> DMatrix<f64> {
        let (n, nn) = (self.n, self.n * self.n);
        let start = n + index * nn;
        DMatrix::from_row_slice(n, n, &self.values[start..start + nn])
    }

    /// The balance at q for parameter value p.
    fn balance(&mut self, q: &[f64], p: f64) -> Option<Balance> {
        if !self.eval(q, p) {
            return None;
        }
        let (n, m, nn) = (self.n, self.m, self.n * self.n);
        let constraints = n + 4 * nn;
        let v = &self.values;
        Some(Balance {
            residual: DVector::from_column_slice(&v[..n]),
            jacobian: self.block(0),
            phi: DVector::from_column_slice(&v[constraints..constraints + m]),
            gradient: DMatrix::from_row_slice(m, n, &v[constraints + m..constraints + m + m * n]),
            hessians: (0..m)
                .map(|k| {
                    let start = constraints + m + m * n + k * nn;
                    DMatrix::from_row_slice(n, n, &v[start..start + nn])
                })
                .collect(),
        })
    }

    /// The equilibrium on the constraints at parameter value `p`, from the
    /// last one found, and the augmented M, C and K there (row-major,
    /// (n + m)² each); None when Newton's method does not converge there or
    /// the constraints are dependent.
    pub fn augmented_at(&mut self, p: f64) -> Option<super::constrained::Augmented> {
        let (q0, l0) = (self.q.clone(), self.lambda.clone());
        let converged = {
            let mut eval = |q: &[f64]| self.balance(q, p);
            newton_from(&mut eval, &q0, Some(&l0))?
        };
        let balance = self.balance(&converged.q, p)?;
        let g = balance.gradient;
        // Dependent constraints at the point: no tangent space to reduce to.
        tangent_basis(&g)?;
        let mut stiffness = self.block(3);
        add_curvature(&mut stiffness, &converged.lambda, &balance.hessians);
        let augmented = augment(&self.block(1), &self.block(2), &stiffness, &g);
        self.q = converged.q;
        self.lambda = converged.lambda;
        Some(augmented)
    }
}
