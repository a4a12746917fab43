//! Equilibrium conditions and the linearised matrices, symbolically:
//! g(q) = ∂(V − T0)/∂q − Q(q, 0) with T0 the velocity-free part of T,
//! M = ∂²T/∂q'², C = ∂²D/∂q'² − ∂Q/∂q', K = ∂²(V − T0)/∂q² − ∂Q/∂q,
//! all at rest. Force terms that depend on time are left out here.

use super::lagrange::Energies;
use crate::symbolic::{Id, Store};

/// The symbolic pieces of the equilibrium search and the linearisation.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// g_i(q), zero at an equilibrium.
    pub residual: Vec<Id>,
    /// ∂g_i/∂q_j, row-major.
    pub jacobian: Vec<Id>,
    /// M(q) at rest, row-major.
    pub mass: Vec<Id>,
    /// C(q) at rest, row-major.
    pub damping: Vec<Id>,
    /// K(q) at rest, row-major (equal to the jacobian).
    pub stiffness: Vec<Id>,
    /// True when some force depended on time and was left out.
    pub time_forces_dropped: bool,
}

/// Removes the terms of an expanded expression that depend on time.
fn without_time_terms(store: &mut Store, e: Id) -> (Id, bool) {
    let Some(t) = store.time_if_used() else {
        return (e, false);
    };
    let e = store.expand(e);
    let terms = store.terms(e);
    let kept: Vec<Id> = terms
        .iter()
        .copied()
        .filter(|&x| !store.depends_on(x, t))
        .collect();
    let dropped = kept.len() != terms.len();
    (store.add(&kept), dropped)
}

/// Builds the equilibrium residual and the linearised matrices.
pub fn linearize(store: &mut Store, energies: &Energies) -> Linearization {
    let coordinates = store.coordinates().to_vec();
    let n = coordinates.len();
    let static_kinetic = store.at_rest(energies.kinetic);
    let effective = store.sub(energies.potential, static_kinetic);
    let mut time_forces_dropped = false;
    let forces: Vec<Id> = (0..n)
        .map(|i| {
            let q = energies.forces.get(i).copied().unwrap_or(store.zero());
            let (q, dropped) = without_time_terms(store, q);
            time_forces_dropped |= dropped;
            q
        })
        .collect();
    // A moving support (`let y = Y*sin(w*t)` in V or D) puts t into the
    // gradients: those terms are forcing (spec §3.6), not statics.
    let mut potential_gradients = Vec::with_capacity(n);
    let mut dissipation_gradients = Vec::with_capacity(n);
    for c in &coordinates {
        let dv = store.diff(effective, c[0]);
        let (dv, dropped_v) = without_time_terms(store, dv);
        let dd = store.diff(energies.dissipation, c[1]);
        let (dd, dropped_d) = without_time_terms(store, dd);
        time_forces_dropped |= dropped_v | dropped_d;
        potential_gradients.push(dv);
        dissipation_gradients.push(dd);
    }
    let mut residual = Vec::with_capacity(n);
    for (i, _) in coordinates.iter().enumerate() {
        let dv = potential_gradients[i];
        let q_rest = store.at_rest(forces[i]);
        let g = store.sub(dv, q_rest);
        let g = store.at_rest(g);
        residual.push(store.simplify(g));
    }
    let mut jacobian = Vec::with_capacity(n * n);
    let mut mass = Vec::with_capacity(n * n);
    let mut damping = Vec::with_capacity(n * n);
    for i in 0..n {
        let dt_i = store.diff(energies.kinetic, coordinates[i][1]);
        let dd_i = dissipation_gradients[i];
        let dv_i = potential_gradients[i];
        for c in &coordinates {
            let m = store.diff(dt_i, c[1]);
            let m = store.at_rest(m);
            mass.push(store.simplify(m));
            let d = store.diff(dd_i, c[1]);
            let dq = store.diff(forces[i], c[1]);
            let d = store.sub(d, dq);
            let d = store.at_rest(d);
            damping.push(store.simplify(d));
            let k = store.diff(dv_i, c[0]);
            let kq = store.diff(forces[i], c[0]);
            let k = store.sub(k, kq);
            let k = store.at_rest(k);
            jacobian.push(store.simplify(k));
        }
    }
    Linearization {
        residual,
        stiffness: jacobian.clone(),
        jacobian,
        mass,
        damping,
        time_forces_dropped,
    }
}

/// The energy method for one conservative coordinate: d(T + V)/dt and
/// q'·(LHS), both simplified; they must agree.
pub fn energy_method(store: &mut Store, energies: &Energies, equation: Id) -> (Id, Id) {
    let total = store.add2(energies.kinetic, energies.potential);
    let rate = store.time_derivative(total);
    let rate = store.simplify(rate);
    let v = store.coordinates()[0][1];
    let vn = store.sym(v);
    let product = store.mul2(vn, equation);
    let product = store.simplify(product);
    (rate, product)
}
