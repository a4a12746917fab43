//! The stability condition of an equilibrium on one constraint (spec §3.3,
//! §3.8), symbolic in the parameters: where each coordinate of the rest is
//! exact (0, ± a parameter, a multiple of π/2 for an angle) and the rest
//! holds symbolically (Φ = 0 and E + λ ∇Φ = 0 with λ = −∇Φ·E / |∇Φ|²), the
//! reduced stiffness K_r = Zᵀ(K + λ∇²Φ)Z is positive definite, by
//! Sylvester's criterion on a tangent basis that needs no square root
//! (z_a = g_k e_a − g_a e_k for a ≠ k, g_k the largest component of ∇Φ:
//! a congruence of the orthonormal one, so the signs are the same). Else
//! the reason there is none, for the analysis's note.

use nalgebra::DMatrix;

use super::driver::{all_positive, exact_position, leading_minors};
use crate::mechanics::Derived;
use crate::mechanics::linearize::Linearization;
use crate::model::Model;
use crate::symbolic::{FxMap, Id, Num, Store};

/// Why an equilibrium on the constraints has no symbolic condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoCondition {
    /// More than one constraint (λ would need a symbolic linear solve).
    SeveralConstraints,
    /// More than three degrees of freedom on the constraints.
    TooManyDegrees,
    /// Damping or time terms (the condition is that of a conservative model).
    NotConservative,
    /// The rest's position is not exact in the parameters.
    NotExact,
}

impl std::fmt::Display for NoCondition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            NoCondition::SeveralConstraints => {
                "with several constraints the multipliers are not solved symbolically"
            }
            NoCondition::TooManyDegrees => {
                "a condition is given for two to four coordinates on one constraint"
            }
            NoCondition::NotConservative => {
                "the linearisation has damping or time terms (the condition is for conservative models)"
            }
            NoCondition::NotExact => {
                "the rest is not exact in the parameters (a condition needs each coordinate at 0, ± a parameter or a multiple of π/2 for an angle, with the constraint and the balance holding symbolically there)"
            }
        })
    }
}

/// Whether `e` is 0, for the declared signs of the parameters where
/// needed (sqrt(l^2) is l); `signs_used` says when they were.
fn is_zero(store: &mut Store, e: Id, signs_used: &mut bool) -> bool {
    let expanded = store.expand(e);
    let simplified = store.simplify(expanded);
    if store.as_num(simplified).is_some_and(Num::is_zero) {
        return true;
    }
    let (rewritten, changed) = super::signs::with_declared_signs(store, simplified);
    let expanded = store.expand(rewritten);
    let simplified = store.simplify(expanded);
    let zero = store.as_num(simplified).is_some_and(Num::is_zero);
    *signs_used |= zero && changed;
    zero
}

/// The exact symbolic position of each coordinate at `q`.
fn exact_rest(
    model: &Model,
    derived: &mut Derived,
    q: &[f64],
) -> Option<FxMap<crate::symbolic::SymId, Id>> {
    let mut map = FxMap::default();
    for (i, &v) in q.iter().enumerate() {
        let coordinate = model.coords.get(i)?;
        let symbol = derived.coordinates.get(i)?[0];
        let exact = exact_position(&mut derived.store, v, coordinate.angle).or_else(|| {
            model
                .params
                .iter()
                .zip(&derived.params)
                .find_map(|(p, &s)| {
                    let near = |a: f64| (v - a).abs() <= 1e-12 * v.abs();
                    if near(p.value) {
                        Some(derived.store.sym(s))
                    } else if near(-p.value) {
                        let e = derived.store.sym(s);
                        Some(derived.store.neg(e))
                    } else {
                        None
                    }
                })
        })?;
        map.insert(symbol, exact);
    }
    Some(map)
}

/// The condition at the rest `q` with the numeric gradient `gradient`
/// (1 × n), from the model's symbolic linearisation `lin`; `signs_used`
/// is set when the declared signs simplified it.
pub fn condition(
    model: &Model,
    derived: &mut Derived,
    lin: &Linearization,
    q: &[f64],
    gradient: &DMatrix<f64>,
    signs_used: &mut bool,
) -> Result<String, NoCondition> {
    let n = q.len();
    if derived.constraints.len() != 1 || gradient.nrows() != 1 || gradient.ncols() != n {
        return Err(NoCondition::SeveralConstraints);
    }
    if !(2..=4).contains(&n) {
        return Err(NoCondition::TooManyDegrees);
    }
    let timed = derived.store.time_if_used().is_some_and(|t| {
        derived
            .constraints
            .phi
            .iter()
            .any(|&p| derived.store.depends_on(p, t))
    });
    if lin.time_terms.any() || timed {
        return Err(NoCondition::NotConservative);
    }
    let map = exact_rest(model, derived, q).ok_or(NoCondition::NotExact)?;
    let c = derived.constraints.clone();
    let store = &mut derived.store;
    // At the rest, for the declared signs (sqrt(l^2) is l at y = −l).
    let mut declared = false;
    let mut at = |store: &mut Store, e: Id| {
        let e = store.substitute(e, &map);
        let e = store.simplify(e);
        let (e, changed) = super::signs::with_declared_signs(store, e);
        declared |= changed;
        e
    };
    for &d in &lin.damping {
        let d = at(store, d);
        if !is_zero(store, d, signs_used) {
            return Err(NoCondition::NotConservative);
        }
    }
    let phi = at(store, c.phi[0]);
    if !is_zero(store, phi, signs_used) {
        return Err(NoCondition::NotExact);
    }
    let g: Vec<Id> = c.gradient.iter().map(|&e| at(store, e)).collect();
    let e: Vec<Id> = lin.residual.iter().map(|&e| at(store, e)).collect();
    let squares: Vec<Id> = g.iter().map(|&gi| store.mul2(gi, gi)).collect();
    let gg = store.add(&squares);
    let products: Vec<Id> = g
        .iter()
        .zip(&e)
        .map(|(&gi, &ei)| store.mul2(gi, ei))
        .collect();
    let ge = store.add(&products);
    let ratio = store.div(ge, gg);
    let lambda = store.neg(ratio);
    let lambda = store.simplify(lambda);
    for (&gi, &ei) in g.iter().zip(&e) {
        let force = store.mul2(gi, lambda);
        let balance = store.add2(ei, force);
        if !is_zero(store, balance, signs_used) {
            return Err(NoCondition::NotExact);
        }
    }
    let mut h = Vec::with_capacity(n * n);
    for (&k, &hk) in lin.stiffness.iter().zip(&c.hessians) {
        let k = at(store, k);
        let hk = at(store, hk);
        let curvature = store.mul2(lambda, hk);
        let sum = store.add2(k, curvature);
        h.push(store.simplify(sum));
    }
    // The pivot: the largest component of the gradient here.
    let k = (0..n)
        .max_by(|&a, &b| gradient[(0, a)].abs().total_cmp(&gradient[(0, b)].abs()))
        .unwrap_or(0);
    let others: Vec<usize> = (0..n).filter(|&i| i != k).collect();
    let d = others.len();
    let mut reduced = Vec::with_capacity(d * d);
    for &a in &others {
        for &b in &others {
            // (g_k e_a − g_a e_k)ᵀ H (g_k e_b − g_b e_k)
            let terms = [
                (g[k], g[k], h[a * n + b], false),
                (g[k], g[b], h[a * n + k], true),
                (g[a], g[k], h[k * n + b], true),
                (g[a], g[b], h[k * n + k], false),
            ];
            let parts: Vec<Id> = terms
                .iter()
                .map(|&(x, y, z, minus)| {
                    let xy = store.mul2(x, y);
                    let term = store.mul2(xy, z);
                    if minus { store.neg(term) } else { term }
                })
                .collect();
            let sum = store.add(&parts);
            reduced.push(store.simplify(sum));
        }
    }
    *signs_used |= declared;
    let minors = if d == 1 {
        reduced
    } else {
        leading_minors(store, &reduced, d)
    };
    Ok(all_positive(store, minors, signs_used))
}
