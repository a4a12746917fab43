//! The full nonlinear equations E(q, q', q'', t; p) = 0 compiled for
//! periodic orbits: M(q) and f(q, q', t; p) (so that q'' = M⁻¹f), and the
//! residuals' partial derivatives ∂E/∂q, ∂E/∂q', ∂E/∂t and ∂E/∂p at any
//! state and acceleration, p being one parameter made an input (the
//! forcing frequency of a nonlinear frequency response). From them the
//! state-space Jacobian is ∂q''/∂x = −M⁻¹ ∂E/∂x at the solved q''.
//!
//! The residuals are the model's own, or its conservative part (kinetic
//! and potential terms and the forces that depend on neither t nor a
//! velocity), for backbones.

use super::derive::{Derived, MechanicsError};
use crate::symbolic::{Backend, Evaluator, Id, Store, SymId, Tape};

/// What the conservative part of a model leaves out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeftOut {
    /// The Rayleigh dissipation.
    Dissipation,
    /// Forces that depend on t (the forcing).
    TimeForces,
    /// Forces that depend on a velocity.
    VelocityForces,
}

/// The compiled equations and their derivatives.
#[derive(Debug, Clone)]
pub struct FullEquations {
    n: usize,
    /// Inputs [q, v, t, p]; outputs M (n², row-major) then f (n).
    motion: Evaluator,
    /// Inputs [q, v, t, p, a]; outputs ∂E/∂q (n², row i = equation i),
    /// ∂E/∂v (n²), ∂E/∂t (n), ∂E/∂p (n).
    derivatives: Evaluator,
    inputs: Vec<f64>,
    /// True when some residual depends on t.
    pub time_dependent: bool,
}

fn compile_error(e: crate::symbolic::UnboundSymbol) -> MechanicsError {
    MechanicsError::NotNumeric { symbol: e.0 }
}

impl FullEquations {
    /// The model's full equations, with `parameter` (a parameter's symbol)
    /// as an input.
    pub fn full(
        derived: &Derived,
        parameter: Option<SymId>,
        backend: Backend,
    ) -> Result<FullEquations, MechanicsError> {
        let residuals: Vec<Id> = derived.derivations.iter().map(|d| d.equation).collect();
        let mut store = derived.store.clone();
        FullEquations::compile(&mut store, derived, &residuals, parameter, backend)
    }

    /// The conservative part of the model's equations and what it leaves out.
    pub fn conservative(
        derived: &Derived,
        backend: Backend,
    ) -> Result<(FullEquations, Vec<LeftOut>), MechanicsError> {
        let mut store = derived.store.clone();
        let mut left_out = Vec::new();
        if derived.energies.dissipation != store.zero() {
            left_out.push(LeftOut::Dissipation);
        }
        let t = store.time();
        let velocities: Vec<SymId> = derived.coordinates.iter().map(|c| c[1]).collect();
        let mut residuals = Vec::with_capacity(derived.derivations.len());
        for d in &derived.derivations {
            let mut kept = Vec::new();
            let expanded = store.expand(d.force);
            for term in store.terms(expanded) {
                if store.depends_on(term, t) {
                    push_once(&mut left_out, LeftOut::TimeForces);
                } else if velocities.iter().any(|&v| store.depends_on(term, v)) {
                    push_once(&mut left_out, LeftOut::VelocityForces);
                } else {
                    kept.push(term);
                }
            }
            let force = store.add(&kept);
            let minus_kg = store.neg(d.kinetic_gradient);
            let minus_q = store.neg(force);
            let lhs = store.add(&[d.momentum_rate, minus_kg, d.potential_gradient, minus_q]);
            residuals.push(store.simplify(lhs));
        }
        let equations = FullEquations::compile(&mut store, derived, &residuals, None, backend)?;
        Ok((equations, left_out))
    }

    fn compile(
        store: &mut Store,
        derived: &Derived,
        residuals: &[Id],
        parameter: Option<SymId>,
        backend: Backend,
    ) -> Result<FullEquations, MechanicsError> {
        let n = derived.coordinates.len();
        let t = store.time();
        let p = parameter.unwrap_or_else(|| store.constant("parameter#periodic", 0.0));
        let q: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        let v: Vec<SymId> = derived.coordinates.iter().map(|c| c[1]).collect();
        let a: Vec<SymId> = derived.coordinates.iter().map(|c| c[2]).collect();
        let zero = store.zero();
        let at_rest: crate::symbolic::FxMap<SymId, Id> = a.iter().map(|&s| (s, zero)).collect();
        let mut motion = Vec::with_capacity(n * n + n);
        let mut forces = Vec::with_capacity(n);
        let mut time_dependent = false;
        for &e in residuals {
            for &aj in &a {
                let m = store.diff(e, aj);
                motion.push(store.simplify(m));
            }
            let rest = store.substitute(e, &at_rest);
            let f = store.neg(rest);
            forces.push(store.simplify(f));
            time_dependent |= store.depends_on(e, t);
        }
        motion.extend(forces);
        let mut derivatives = Vec::with_capacity(2 * n * n + 2 * n);
        for group in [&q, &v] {
            for &e in residuals {
                for &s in group.iter() {
                    let d = store.diff(e, s);
                    derivatives.push(store.simplify(d));
                }
            }
        }
        for s in [t, p] {
            for &e in residuals {
                let d = store.diff(e, s);
                derivatives.push(store.simplify(d));
            }
        }
        let mut inputs: Vec<SymId> = q.clone();
        inputs.extend(&v);
        inputs.push(t);
        inputs.push(p);
        let motion = Tape::compile_for_speed(store, &motion, &inputs).map_err(compile_error)?;
        inputs.extend(&a);
        let derivatives =
            Tape::compile_for_speed(store, &derivatives, &inputs).map_err(compile_error)?;
        Ok(FullEquations {
            n,
            motion: Evaluator::new(motion, backend),
            derivatives: Evaluator::new(derivatives, backend),
            inputs: vec![0.0; 3 * n + 2],
            time_dependent,
        })
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.n
    }

    fn load(&mut self, t: f64, q: &[f64], v: &[f64], p: f64) {
        let n = self.n;
        self.inputs[..n].copy_from_slice(&q[..n]);
        self.inputs[n..2 * n].copy_from_slice(&v[..n]);
        self.inputs[2 * n] = t;
        self.inputs[2 * n + 1] = p;
    }

    /// M (n², row-major) then f (n) at (t, q, v; p) into `out`.
    pub fn motion(&mut self, t: f64, q: &[f64], v: &[f64], p: f64, out: &mut [f64]) {
        self.load(t, q, v, p);
        let n = self.n;
        self.motion.eval(&self.inputs[..2 * n + 2], out);
    }

    /// ∂E/∂q, ∂E/∂v (n² each), ∂E/∂t, ∂E/∂p (n each) at (t, q, v, a; p) into `out`.
    pub fn derivatives(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        p: f64,
        out: &mut [f64],
    ) {
        self.load(t, q, v, p);
        let n = self.n;
        self.inputs[2 * n + 2..].copy_from_slice(&a[..n]);
        self.derivatives.eval(&self.inputs, out);
    }
}

/// True when every residual is linear in the coordinates, velocities and
/// accelerations jointly (each first derivative free of all of them): the
/// linearisation is then the model itself.
pub fn is_linear(derived: &Derived) -> bool {
    let mut store = derived.store.clone();
    let motion: Vec<SymId> = derived.coordinates.iter().flatten().copied().collect();
    for d in &derived.derivations {
        for &s in &motion {
            let first = store.diff(d.equation, s);
            let first = store.simplify(first);
            if motion.iter().any(|&m| store.depends_on(first, m)) {
                return false;
            }
        }
    }
    true
}

fn push_once(list: &mut Vec<LeftOut>, item: LeftOut) {
    if !list.contains(&item) {
        list.push(item);
    }
}
