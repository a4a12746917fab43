//! Holonomic constraints Φ_k(q, t) = 0 held by Lagrange multipliers λ_k
//! (spec §3.8), symbolically: Φ, its gradient Φ_q, its time partial Φ_t, the
//! acceleration-level right-hand side γ = −(d²Φ/dt²)|_{q''=0}
//! = −(d/dt Φ_q) q' − Φ_tt − 2 Φ_qt q', the Hessians ∇²Φ_k (the multipliers'
//! curvature in the linearisation), and the printed equations
//! E_i + Σ_k λ_k ∂Φ_k/∂q_i = 0 (SymPy's sign: the constraint force on q_i
//! is −Σ_k λ_k ∂Φ_k/∂q_i).

use crate::symbolic::{FxMap, Id, Store, SymId};

/// The constraints of a derived model, in the model's order (empty for a
/// model without any).
#[derive(Debug, Clone, Default)]
pub struct Constraints {
    /// The constraints' names as written.
    pub names: Vec<String>,
    /// The multiplier symbols `λ_NAME` (printing only: they have no value).
    pub multipliers: Vec<SymId>,
    /// Φ_k, simplified.
    pub phi: Vec<Id>,
    /// ∂Φ_k/∂q_i, row-major m×n.
    pub gradient: Vec<Id>,
    /// ∂Φ_k/∂t (zero where Φ_k does not depend on t).
    pub time_rate: Vec<Id>,
    /// γ_k = −(d²Φ_k/dt²) at q'' = 0, so that Φ_q q'' = γ.
    pub bias: Vec<Id>,
    /// ∇²Φ_k: m blocks of n×n, row-major.
    pub hessians: Vec<Id>,
    /// E_i + Σ_k λ_k ∂Φ_k/∂q_i, collected for printing.
    pub equations: Vec<Id>,
}

impl Constraints {
    /// The number of constraints m.
    pub fn len(&self) -> usize {
        self.phi.len()
    }

    /// True for a model without constraints.
    pub fn is_empty(&self) -> bool {
        self.phi.is_empty()
    }
}

/// Builds the constraints `phi` (named `names`) against the residuals
/// `residuals` (E_i, one per coordinate) of Lagrange's equations.
pub fn build(store: &mut Store, names: &[String], phi: &[Id], residuals: &[Id]) -> Constraints {
    if phi.is_empty() {
        return Constraints::default();
    }
    let coordinates = store.coordinates().to_vec();
    let n = coordinates.len();
    let zero_accelerations: FxMap<SymId, Id> =
        coordinates.iter().map(|c| (c[2], store.zero())).collect();
    let mut out = Constraints {
        names: names.to_vec(),
        ..Constraints::default()
    };
    for (name, &raw) in names.iter().zip(phi) {
        let p = store.simplify(raw);
        out.phi.push(p);
        out.multipliers
            .push(store.constant(&format!("λ_{name}"), 0.0));
        let mut row = Vec::with_capacity(n);
        for c in &coordinates {
            let d = store.diff(p, c[0]);
            row.push(store.simplify(d));
        }
        for &g in &row {
            for c in &coordinates {
                let h = store.diff(g, c[0]);
                out.hessians.push(store.simplify(h));
            }
        }
        out.gradient.extend(row);
        let rate = match store.time_if_used() {
            Some(t) => {
                let d = store.diff(p, t);
                store.simplify(d)
            }
            None => store.zero(),
        };
        out.time_rate.push(rate);
        let first = store.time_derivative(p);
        let second = store.time_derivative(first);
        let free = store.substitute(second, &zero_accelerations);
        let bias = store.neg(free);
        out.bias.push(store.simplify(bias));
    }
    for (i, &e) in residuals.iter().enumerate() {
        let mut terms = vec![e];
        for (k, &lambda) in out.multipliers.iter().enumerate() {
            let g = out.gradient.get(k * n + i).copied().unwrap_or(store.zero());
            let l = store.sym(lambda);
            terms.push(store.mul2(l, g));
        }
        let sum = store.add(&terms);
        let simplified = store.simplify(sum);
        out.equations.push(store.collect_motion(simplified));
    }
    out
}
