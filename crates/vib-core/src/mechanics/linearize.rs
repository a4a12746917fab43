//! Equilibrium conditions and the linearised matrices, symbolically (spec
//! §3.2): from the residuals E_i(q, q', q'', t) of Lagrange's equations,
//! the conditions E(q, 0, 0) = 0 and the full Jacobians at rest
//! M = ∂E/∂q'', C = ∂E/∂q', K = ∂E/∂q — nothing dropped, nothing assumed
//! symmetric. So the velocity-free part T0 of T acts as the potential −T0,
//! terms of T linear in the velocities give C its gyroscopic part, and a
//! dissipation whose gradient at rest depends on q shifts the balance and K.
//! Terms that depend on `t` are left out, and which statements they came
//! from is recorded; `sign` terms (Coulomb friction) contribute nothing.

use super::lagrange::Energies;
use crate::symbolic::{Fun, Id, Node, Store, SymId};

/// The statements whose time-dependent terms were left out.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TimeTerms {
    /// `kinetic` depends on t (a moving support, a driven pivot).
    pub kinetic: bool,
    /// `potential` depends on t (a moved support, a parametric spring).
    pub potential: bool,
    /// `dissipation` depends on t.
    pub dissipation: bool,
    /// Per coordinate: its `force` depends on t.
    pub forces: Vec<bool>,
    /// Some time-dependent term of the residuals multiplies a coordinate, a
    /// velocity or an acceleration (parametric excitation).
    pub parametric: bool,
}

impl TimeTerms {
    /// True when anything was left out.
    pub fn any(&self) -> bool {
        self.kinetic || self.potential || self.dissipation || self.forces.iter().any(|&f| f)
    }
}

/// The symbolic pieces of the equilibrium search and the linearisation.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// E_i(q, 0, 0) without the time-dependent terms, zero at an equilibrium.
    pub residual: Vec<Id>,
    /// ∂E_i/∂q_j at rest, row-major (the same as `stiffness`).
    pub jacobian: Vec<Id>,
    /// M(q) = ∂E/∂q'' at rest, row-major.
    pub mass: Vec<Id>,
    /// C(q) = ∂E/∂q' at rest, row-major.
    pub damping: Vec<Id>,
    /// K(q) = ∂E/∂q at rest, row-major.
    pub stiffness: Vec<Id>,
    /// The time-dependent terms that were left out.
    pub time_terms: TimeTerms,
    /// Per coordinate: its residual holds a `sign` of a velocity (Coulomb
    /// friction, which the linearisation leaves out).
    pub friction: Vec<bool>,
}

/// Splits an expression into its time-free part and whether some term
/// depended on time (the sum of the dropped terms is the second value).
fn split_time_terms(store: &mut Store, e: Id, t: Option<SymId>) -> (Id, Id) {
    let Some(t) = t else {
        return (e, store.zero());
    };
    if !store.depends_on(e, t) {
        return (e, store.zero());
    }
    let e = store.expand(e);
    let (kept, dropped): (Vec<Id>, Vec<Id>) = store
        .terms(e)
        .into_iter()
        .partition(|&x| !store.depends_on(x, t));
    (store.add(&kept), store.add(&dropped))
}

/// True when `e` holds `sign(v)` of an argument with a velocity in it.
pub fn has_velocity_sign(store: &Store, e: Id) -> bool {
    let velocities: Vec<SymId> = store.coordinates().iter().map(|c| c[1]).collect();
    let mut stack = vec![e];
    let mut seen = crate::symbolic::FxMap::default();
    while let Some(x) = stack.pop() {
        if store.mask(x) == 0 || seen.insert(x, ()).is_some() {
            continue;
        }
        match store.node(x) {
            Node::Num(_) | Node::Sym(_) => {}
            Node::Add(xs) | Node::Mul(xs) => stack.extend(xs.iter().copied()),
            Node::Pow(b, p) => {
                stack.push(*b);
                stack.push(*p);
            }
            Node::Call(Fun::Sign, a) => {
                if velocities.iter().any(|&v| store.depends_on(*a, v)) {
                    return true;
                }
                stack.push(*a);
            }
            Node::Call(_, a) => stack.push(*a),
        }
    }
    false
}

/// Builds the equilibrium residual and the linearised matrices from the
/// residuals `equations` (E_i, one per coordinate) of Lagrange's equations.
pub fn linearize(store: &mut Store, energies: &Energies, equations: &[Id]) -> Linearization {
    let coordinates = store.coordinates().to_vec();
    let n = coordinates.len();
    let t = store.time_if_used();
    let depends_on_time = |store: &Store, e: Id| t.is_some_and(|t| store.depends_on(e, t));
    let mut time_terms = TimeTerms {
        kinetic: depends_on_time(store, energies.kinetic),
        potential: depends_on_time(store, energies.potential),
        dissipation: depends_on_time(store, energies.dissipation),
        forces: (0..n)
            .map(|i| {
                energies
                    .forces
                    .get(i)
                    .is_some_and(|&f| depends_on_time(store, f))
            })
            .collect(),
        parametric: false,
    };
    let mut friction = vec![false; n];
    let mut residual = Vec::with_capacity(n);
    let mut mass = Vec::with_capacity(n * n);
    let mut damping = Vec::with_capacity(n * n);
    let mut stiffness = Vec::with_capacity(n * n);
    for (i, has_friction) in friction.iter_mut().enumerate() {
        let equation = equations.get(i).copied().unwrap_or(store.zero());
        *has_friction = has_velocity_sign(store, equation);
        let (kept, dropped) = split_time_terms(store, equation, t);
        if dropped != store.zero() {
            let multiplies_motion = coordinates.iter().any(|c| {
                c.iter().any(|&s| {
                    let d = store.diff(dropped, s);
                    let d = store.simplify(d);
                    d != store.zero()
                })
            });
            time_terms.parametric |= multiplies_motion;
        }
        let at_rest = store.at_rest(kept);
        residual.push(store.simplify(at_rest));
        for c in &coordinates {
            let m = store.diff(kept, c[2]);
            let m = store.at_rest(m);
            mass.push(store.simplify(m));
            let d = store.diff(kept, c[1]);
            let d = store.at_rest(d);
            damping.push(store.simplify(d));
            let k = store.diff(at_rest, c[0]);
            stiffness.push(store.simplify(k));
        }
    }
    Linearization {
        residual,
        jacobian: stiffness.clone(),
        mass,
        damping,
        stiffness,
        time_terms,
        friction,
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

#[cfg(test)]
mod tests {
    use crate::mechanics::derive;
    use crate::model::check_source;

    /// (M, C, K) entries as printed text, for a one-line check.
    fn matrices(source: &str) -> (Vec<String>, Vec<String>, Vec<String>) {
        let model = check_source(source, &[]).expect("model checks");
        let mut derived = derive(&model).expect("derives");
        let lin = derived.linearize();
        let text = |ids: &[crate::symbolic::Id]| -> Vec<String> {
            ids.iter().map(|&e| derived.store.text(e)).collect()
        };
        (text(&lin.mass), text(&lin.damping), text(&lin.stiffness))
    }

    #[test]
    fn rotating_frame_has_gyroscopic_damping_and_centrifugal_softening() {
        let (m, c, k) = matrices(
            "param m = 2 kg\nparam k = 50 N/m\nparam W = 3 rad/s\ncoord x m\ncoord y m\n\
             kinetic 1/2*m*((x' - W*y)^2 + (y' + W*x)^2)\npotential 1/2*k*(x^2 + y^2)\n",
        );
        assert_eq!(m, ["m", "0", "0", "m"]);
        assert_eq!(c, ["0", "-2*m*W", "2*m*W", "0"]);
        assert_eq!(k, ["k - m*W^2", "0", "0", "k - m*W^2"]);
    }

    #[test]
    fn stationary_damper_in_rotating_coordinates_is_circulatory() {
        let (_, c, k) = matrices(
            "param m = 1 kg\nparam k = 1 N/m\nparam c = 0.1 N*s/m\nparam W = 1 rad/s\n\
             coord x m\ncoord y m\nkinetic 1/2*m*(x'^2 + y'^2)\npotential 1/2*k*(x^2 + y^2)\n\
             dissipation 1/2*c*((x' - W*y)^2 + (y' + W*x)^2)\n",
        );
        assert_eq!(c, ["c", "0", "0", "c"]);
        assert_eq!(k, ["k", "-c*W", "c*W", "k"]);
    }
}
