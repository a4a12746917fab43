//! Lagrange's equations on the expression store:
//! d/dt(∂T/∂q') − ∂T/∂q + ∂V/∂q + ∂D/∂q' − Q = 0 for every coordinate,
//! and the mass-matrix form M(q) q'' = f(q, q', t).

use crate::symbolic::{Id, Store, SymId};

/// The energies and forces of a system, already in the store.
#[derive(Debug, Clone)]
pub struct Energies {
    /// Kinetic energy T.
    pub kinetic: Id,
    /// Potential energy V.
    pub potential: Id,
    /// Rayleigh dissipation D.
    pub dissipation: Id,
    /// Generalized force on each coordinate.
    pub forces: Vec<Id>,
}

/// The intermediate results of one coordinate's equation, for `--steps`.
#[derive(Debug, Clone)]
pub struct Derivation {
    /// ∂T/∂q'
    pub momentum: Id,
    /// d/dt ∂T/∂q'
    pub momentum_rate: Id,
    /// ∂T/∂q
    pub kinetic_gradient: Id,
    /// ∂V/∂q
    pub potential_gradient: Id,
    /// ∂D/∂q'
    pub dissipation_gradient: Id,
    /// Q
    pub force: Id,
    /// The left side, simplified (= 0).
    pub equation: Id,
}

/// Forms and simplifies Lagrange's equation for every coordinate.
pub fn lagrange_equations(store: &mut Store, energies: &Energies) -> Vec<Derivation> {
    let coordinates = store.coordinates().to_vec();
    let qs: Vec<SymId> = coordinates.iter().map(|c| c[0]).collect();
    let vs: Vec<SymId> = coordinates.iter().map(|c| c[1]).collect();
    // Every partial of each energy in one walk (the nodes `diff` gives).
    let n = coordinates.len();
    let kinetic = store.gradient(energies.kinetic, &[vs.as_slice(), &qs].concat());
    let (kinetic_by_v, kinetic_by_q) = kinetic.split_at(n);
    let potential_by_q = store.gradient(energies.potential, &qs);
    let dissipation_by_v = store.gradient(energies.dissipation, &vs);
    let mut out = Vec::with_capacity(coordinates.len());
    for i in 0..n {
        let momentum = store.simplify(kinetic_by_v[i]);
        let momentum_rate = store.time_derivative(momentum);
        let momentum_rate = store.simplify(momentum_rate);
        let kinetic_gradient = store.simplify(kinetic_by_q[i]);
        let potential_gradient = store.simplify(potential_by_q[i]);
        let dissipation_gradient = store.simplify(dissipation_by_v[i]);
        let force = energies.forces.get(i).copied().unwrap_or(store.zero());
        let force = store.simplify(force);
        let minus_kg = store.neg(kinetic_gradient);
        let minus_q = store.neg(force);
        let lhs = store.add(&[
            momentum_rate,
            minus_kg,
            potential_gradient,
            dissipation_gradient,
            minus_q,
        ]);
        let equation = store.simplify(lhs);
        out.push(Derivation {
            momentum,
            momentum_rate,
            kinetic_gradient,
            potential_gradient,
            dissipation_gradient,
            force,
            equation,
        });
    }
    out
}

/// M(q) q'' = f(q, q', t): the equations are linear in the accelerations,
/// M_ij = ∂E_i/∂q_j'' and f_i = −E_i at q'' = 0.
#[derive(Debug, Clone, Default)]
pub struct MassMatrixForm {
    /// Row-major n×n.
    pub mass: Vec<Id>,
    /// n right-hand sides.
    pub rhs: Vec<Id>,
}

/// Splits the equations into the mass-matrix form.
pub fn mass_matrix_form(store: &mut Store, equations: &[Id]) -> MassMatrixForm {
    let accelerations: Vec<SymId> = store.coordinates().iter().map(|c| c[2]).collect();
    let zero = store.zero();
    let mut mass = Vec::with_capacity(equations.len() * accelerations.len());
    let mut rhs = Vec::with_capacity(equations.len());
    let map: crate::symbolic::FxMap<SymId, Id> = accelerations.iter().map(|&a| (a, zero)).collect();
    for &e in equations {
        for m in store.gradient(e, &accelerations) {
            mass.push(store.simplify(m));
        }
        let rest = store.substitute(e, &map);
        let f = store.neg(rest);
        rhs.push(store.simplify(f));
    }
    MassMatrixForm { mass, rhs }
}
