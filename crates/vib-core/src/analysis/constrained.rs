//! The analysis of a model with holonomic constraints (spec §3.8):
//! equilibria on the constraint manifold, E(q0, 0, 0) + Φ_qᵀ λ = 0 and
//! Φ(q0) = 0 solved for q0 and λ by Newton's method from a grid of starts;
//! the linearisation in the tangent space (Z an orthonormal basis of the
//! null space of Φ_q(q0): M_r = ZᵀMZ, C_r = ZᵀCZ, K_r = Zᵀ(K + Σ λ_k ∇²Φ_k)Z);
//! the modes, stability and free response of the reduced system, with the
//! shapes in the model's coordinates (Z φ); the multipliers and the
//! constraint force −λ_k ∂Φ_k/∂q_i on each coordinate.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

use super::driver::{
    Analysis, AnalyzeError, CoordinateInfo, Equilibrium, Linearized, Note, describe_point,
};
use super::free_response::{ModalProblem, modal_free_response};
use super::modes::modal_analysis;
use super::named::Named;
use super::stability::state_eigen;
use super::{AnalysisError, FreeResponse, Mode, Stability, classify_stability};
use crate::mechanics::{Derived, MechanicsError};
use crate::model::Model;
use crate::symbolic::{SymId, Tape};

/// Start points of the equilibrium search, at most (a grid over the ranges).
const SEARCH_STARTS: usize = 400;
/// Newton iterations from one start.
const NEWTON_ITERATIONS: usize = 60;

/// What a constrained model adds to the analysis (JSON `constraints`,
/// `degrees_of_freedom`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConstraintSummary {
    /// The constraints' names.
    pub constraints: Vec<String>,
    /// n − m.
    pub degrees_of_freedom: usize,
    /// The unit of each multiplier (text only).
    #[serde(skip)]
    pub multiplier_units: Vec<String>,
    /// Each constraint as `Φ = 0` (text only).
    #[serde(skip)]
    pub equations: Vec<String>,
}

/// What a constrained model adds to an equilibrium (JSON `multipliers`,
/// `constraint_forces`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EquilibriumConstraints {
    /// λ_k by constraint name, SI.
    pub multipliers: Named<f64>,
    /// −λ_k ∂Φ_k/∂q_i by constraint, then coordinate, SI.
    pub constraint_forces: Named<Named<f64>>,
    /// Z, the orthonormal tangent basis (n rows, n − m columns).
    #[serde(skip)]
    pub basis: Option<DMatrix<f64>>,
    /// Φ_q here (m rows, n columns).
    #[serde(skip)]
    pub gradient: DMatrix<f64>,
    /// The rank of Φ_q is below m here.
    #[serde(skip)]
    pub dependent: bool,
}

/// The compiled constraints at rest: Φ, Φ_q and ∇²Φ of q (t = 0).
struct Manifold {
    n: usize,
    m: usize,
    tape: Tape,
    scratch: Vec<f64>,
}

impl Manifold {
    fn new(derived: &Derived) -> Result<Manifold, MechanicsError> {
        let mut store = derived.store.clone();
        let t = store.time();
        let mut inputs: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        inputs.push(t);
        let c = &derived.constraints;
        let mut outputs = c.phi.clone();
        outputs.extend_from_slice(&c.gradient);
        outputs.extend_from_slice(&c.hessians);
        let tape = Tape::compile(&store, &outputs, &inputs)
            .map_err(|e| MechanicsError::EquilibriumDependsOn { symbol: e.0 })?;
        Ok(Manifold {
            n: derived.coordinates.len(),
            m: c.len(),
            scratch: tape.scratch(),
            tape,
        })
    }

    /// (Φ, Φ_q, [∇²Φ_k]) at q.
    fn at(&mut self, q: &[f64]) -> (DVector<f64>, DMatrix<f64>, Vec<DMatrix<f64>>) {
        let (n, m) = (self.n, self.m);
        let mut input = q.to_vec();
        input.push(0.0);
        let mut out = vec![0.0; self.tape.outputs()];
        self.tape.eval(&input, &mut self.scratch, &mut out);
        let phi = DVector::from_column_slice(&out[..m]);
        let g = DMatrix::from_row_slice(m, n, &out[m..m + m * n]);
        let h = (0..m)
            .map(|k| {
                let start = m + m * n + k * n * n;
                DMatrix::from_row_slice(n, n, &out[start..start + n * n])
            })
            .collect();
        (phi, g, h)
    }
}

/// Solves `a x = b`, by LU, else (singular `a`) in the least-squares sense.
fn solve(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    // A non-finite entry would keep the SVD iterating: refuse it first.
    if !a.iter().chain(b.iter()).all(|v| v.is_finite()) {
        return None;
    }
    if let Some(x) = a.clone().lu().solve(b)
        && x.iter().all(|v| v.is_finite())
    {
        return Some(x);
    }
    let svd = nalgebra::linalg::SVD::try_new(
        a.clone(),
        true,
        true,
        f64::EPSILON,
        super::MAX_EIGEN_ITERATIONS,
    )?;
    let tolerance = 1e-12 * svd.singular_values.max();
    svd.solve(b, tolerance)
        .ok()
        .filter(|x| x.iter().all(|v| v.is_finite()))
}

/// The multipliers that best balance E at q: the least-squares solution of
/// Φ_qᵀ λ = −E.
fn balancing_multipliers(g: &DMatrix<f64>, e: &DVector<f64>) -> DVector<f64> {
    let gram = g * g.transpose();
    solve(&gram, &(-(g * e))).unwrap_or_else(|| DVector::zeros(g.nrows()))
}

/// A point where Newton's method converged.
pub(crate) struct Converged {
    pub q: Vec<f64>,
    pub lambda: Vec<f64>,
    /// The balance's Jacobian is singular with independent constraints:
    /// the equilibria form a continuum through this point.
    pub not_isolated: bool,
}

/// True when `jac` (the Jacobian of [E + Φ_qᵀλ; Φ]) is singular while the
/// constraints' gradients `g` are independent (a direction along the
/// constraints without restoring force).
fn not_isolated(jac: &DMatrix<f64>, g: &DMatrix<f64>) -> bool {
    let smallest_ratio = |a: &DMatrix<f64>| {
        if !a.iter().all(|v| v.is_finite()) {
            return None;
        }
        let svd = nalgebra::linalg::SVD::try_new(
            a.clone(),
            false,
            false,
            f64::EPSILON,
            super::MAX_EIGEN_ITERATIONS,
        )?;
        let largest = svd.singular_values.max();
        (largest > 0.0).then(|| svd.singular_values.min() / largest)
    };
    let independent = smallest_ratio(&(g * g.transpose())).is_some_and(|r| r > 1e-12);
    independent && smallest_ratio(jac).is_some_and(|r| r <= 1e-10)
}

fn newton(lin: &mut Linearized, manifold: &mut Manifold, start: &[f64]) -> Option<Converged> {
    let n = manifold.n;
    let mut e = vec![0.0; n];
    let mut k = vec![0.0; n * n];
    let mut eval = |q: &[f64]| -> Option<Balance> {
        if !lin.residual(q, &mut e) || !lin.jacobian(q, &mut k) {
            return None;
        }
        let (phi, g, h) = manifold.at(q);
        Some(Balance {
            residual: DVector::from_column_slice(&e),
            jacobian: DMatrix::from_row_slice(n, n, &k),
            phi,
            gradient: g,
            hessians: h,
        })
    };
    newton_from(&mut eval, start, None)
}

/// Adds the multipliers' curvature Σ_k λ_k ∇²Φ_k to a stiffness (or
/// Jacobian) matrix.
pub(crate) fn add_curvature(
    stiffness: &mut DMatrix<f64>,
    lambda: &[f64],
    hessians: &[DMatrix<f64>],
) {
    for (l, h) in lambda.iter().zip(hessians) {
        *stiffness += h * *l;
    }
}

/// E(q0, 0, 0), ∂E/∂q, Φ, Φ_q and ∇²Φ_k at one point.
pub(crate) struct Balance {
    pub residual: DVector<f64>,
    pub jacobian: DMatrix<f64>,
    pub phi: DVector<f64>,
    pub gradient: DMatrix<f64>,
    pub hessians: Vec<DMatrix<f64>>,
}

/// Newton's method on F(q, λ) = [E + Φ_qᵀλ; Φ] from `start` (and
/// `lambda`, else the balancing multipliers there), with `eval` giving
/// the balance at a point.
pub(crate) fn newton_from(
    eval: &mut dyn FnMut(&[f64]) -> Option<Balance>,
    start: &[f64],
    lambda: Option<&[f64]>,
) -> Option<Converged> {
    let n = start.len();
    let mut q = DVector::from_column_slice(start);
    let mut lambda: Option<DVector<f64>> = lambda.map(DVector::from_column_slice);
    for _ in 0..NEWTON_ITERATIONS {
        let Balance {
            residual: ev,
            jacobian: mut stiffness,
            phi,
            gradient: g,
            hessians: h,
        } = eval(q.as_slice())?;
        let m = phi.len();
        if lambda.as_ref().is_some_and(|l| l.len() != m) {
            return None;
        }
        let l = lambda
            .take()
            .unwrap_or_else(|| balancing_multipliers(&g, &ev));
        let mut jac = DMatrix::<f64>::zeros(n + m, n + m);
        add_curvature(&mut stiffness, l.as_slice(), &h);
        jac.view_mut((0, 0), (n, n)).copy_from(&stiffness);
        jac.view_mut((0, n), (n, m)).copy_from(&g.transpose());
        jac.view_mut((n, 0), (m, n)).copy_from(&g);
        let mut f = DVector::<f64>::zeros(n + m);
        f.rows_mut(0, n).copy_from(&(&ev + g.transpose() * &l));
        f.rows_mut(n, m).copy_from(&phi);
        let scale = 1.0 + stiffness.amax() * (1.0 + q.amax());
        let distance = (0..m)
            .map(|r| phi[r].abs() / g.row(r).norm().max(1e-300))
            .fold(0.0f64, f64::max);
        if f.rows(0, n).amax() <= 1e-12 * scale && distance <= 1e-13 * (1.0 + q.amax()) {
            // Multipliers that cancel (their force below the rounding of
            // the balance) are exactly 0.
            let lambda = (0..m)
                .map(|r| {
                    let force = l[r].abs() * g.row(r).norm();
                    if force <= 1e-12 * scale { 0.0 } else { l[r] }
                })
                .collect();
            return Some(Converged {
                q: q.as_slice().to_vec(),
                lambda,
                not_isolated: not_isolated(&jac, &g),
            });
        }
        let step = solve(&jac, &(-&f))?;
        q += step.rows(0, n);
        lambda = Some(&l + step.rows(n, m));
        if !q.iter().all(|v| v.is_finite()) || q.amax() > 1e12 {
            return None;
        }
    }
    None
}

/// An equilibrium on the constraints: q0 and λ.
type Rest = (Vec<f64>, Vec<f64>);

/// The equilibria on the manifold inside the coordinates' ranges, sorted,
/// and whether they are not isolated (then only the one nearest the
/// origin is kept, as §3.2 reports it).
fn search(model: &Model, lin: &mut Linearized, manifold: &mut Manifold) -> (Vec<Rest>, bool) {
    let ranges: Vec<(f64, f64)> = model.coords.iter().map(|c| c.range).collect();
    let n = ranges.len();
    let per_axis = ((SEARCH_STARTS as f64).powf(1.0 / n as f64).floor() as usize).max(2);
    let total = per_axis
        .saturating_pow(n as u32)
        .min(SEARCH_STARTS.max(1 << n));
    let mut starts: Vec<Vec<f64>> = Vec::with_capacity(total + 1);
    starts.push(
        ranges
            .iter()
            .map(|&(lo, hi)| 0.0f64.clamp(lo, hi))
            .collect(),
    );
    for index in 0..total {
        let mut rest = index;
        let point = ranges
            .iter()
            .map(|&(lo, hi)| {
                let i = rest % per_axis;
                rest /= per_axis;
                lo + (i as f64 + 0.5) / per_axis as f64 * (hi - lo)
            })
            .collect();
        starts.push(point);
    }
    let mut found: Vec<Rest> = Vec::new();
    let mut continuum = false;
    for start in &starts {
        let Some(Converged {
            q,
            lambda: l,
            not_isolated,
        }) = newton(lin, manifold, start)
        else {
            continue;
        };
        let inside = q.iter().zip(&ranges).all(|(v, &(lo, hi))| {
            let slack = 1e-9 * (hi - lo).abs();
            *v >= lo - slack && *v <= hi + slack
        });
        let duplicate = found.iter().any(|(p, _)| {
            p.iter()
                .zip(&q)
                .zip(&ranges)
                .all(|((a, b), &(lo, hi))| (a - b).abs() <= 1e-7 * (hi - lo).abs().max(1e-300))
        });
        if inside && !duplicate {
            continuum |= not_isolated;
            found.push((q, l));
        }
    }
    if continuum {
        let origin: Vec<f64> = ranges
            .iter()
            .map(|&(lo, hi)| 0.0f64.clamp(lo, hi))
            .collect();
        let distance = |q: &[f64]| -> f64 {
            q.iter()
                .zip(&origin)
                .zip(&ranges)
                .map(|((a, b), &(lo, hi))| ((a - b) / (hi - lo).abs().max(1e-300)).powi(2))
                .sum()
        };
        found.sort_by(|a, b| distance(&a.0).total_cmp(&distance(&b.0)));
        found.truncate(1);
    }
    // Newton stops within 1e-13 of the scale: what is below 1e-12 of a
    // coordinate's range is its rounding (the top of a hoop at x = 7e-14).
    for (q, _) in &mut found {
        for (v, &(lo, hi)) in q.iter_mut().zip(&ranges) {
            if v.abs() <= 1e-12 * (hi - lo).abs().max(1.0) {
                *v = 0.0;
            }
        }
    }
    found.sort_by(|a, b| {
        a.0.iter()
            .zip(&b.0)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    (found, continuum)
}

/// An orthonormal basis of the null space of `g` (n − m columns), each
/// column signed so that its largest component is positive; None when the
/// rank of `g` is below its number of rows.
pub(crate) fn tangent_basis(g: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (m, n) = g.shape();
    if !g.iter().all(|v| v.is_finite()) {
        return None;
    }
    let gram = g.transpose() * g;
    let eigen = nalgebra::SymmetricEigen::try_new(gram, f64::EPSILON, super::MAX_EIGEN_ITERATIONS)?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let largest = eigen.eigenvalues.amax();
    let rank = eigen
        .eigenvalues
        .iter()
        .filter(|&&v| v > 1e-12 * largest)
        .count();
    if rank < m || largest <= 0.0 {
        return None;
    }
    let mut z = DMatrix::<f64>::zeros(n, n - m);
    for (column, &index) in order.iter().take(n - m).enumerate() {
        let mut v = eigen.eigenvectors.column(index).into_owned();
        let (at, _) = v.iter().enumerate().fold((0, 0.0f64), |best, (i, x)| {
            if x.abs() > best.1 + 1e-12 {
                (i, x.abs())
            } else {
                best
            }
        });
        if v[at] < 0.0 {
            v = -v;
        }
        z.set_column(column, &v);
    }
    Some(z)
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| {
            (0..m.ncols())
                .map(|j| if m[(i, j)] == 0.0 { 0.0 } else { m[(i, j)] })
                .collect()
        })
        .collect()
}

/// Entries below 1e-12 of the largest are exactly 0 (rounding of ZᵀAZ).
fn cleaned(mut a: DMatrix<f64>) -> DMatrix<f64> {
    let largest = a.amax();
    a.apply(|x| {
        if x.abs() <= 1e-12 * largest {
            *x = 0.0;
        }
    });
    a
}

/// A reduced mode's shape in the model's coordinates: Z φ, largest
/// component +1 (complex: the largest component made 1, the others'
/// magnitudes and phases relative to it).
fn model_shape(mode: &mut Mode, z: &DMatrix<f64>, names: &[String]) {
    let reduced: Vec<Complex64> = match &mode.phase {
        None => mode
            .shape
            .iter()
            .map(|(_, v)| Complex64::new(*v, 0.0))
            .collect(),
        Some(phase) => mode
            .shape
            .iter()
            .zip(phase)
            .map(|((_, r), (_, p))| Complex64::from_polar(*r, *p))
            .collect(),
    };
    let full: Vec<Complex64> = (0..z.nrows())
        .map(|i| reduced.iter().enumerate().map(|(j, v)| v * z[(i, j)]).sum())
        .collect();
    let pivot = full
        .iter()
        .copied()
        .fold(Complex64::new(0.0, 0.0), |best, v| {
            if v.norm() > best.norm() * (1.0 + 1e-12) {
                v
            } else {
                best
            }
        });
    if pivot.norm() == 0.0 {
        return;
    }
    let clean = |x: f64| if x.abs() < 1e-12 { 0.0 } else { x };
    match &mode.phase {
        None => {
            let scale = pivot.re;
            mode.shape = names
                .iter()
                .zip(&full)
                .map(|(n, v)| (n.clone(), clean(v.re / scale)))
                .collect();
        }
        Some(_) => {
            let scaled: Vec<Complex64> = full.iter().map(|v| v / pivot).collect();
            mode.shape = names
                .iter()
                .zip(&scaled)
                .map(|(n, v)| (n.clone(), clean(v.norm())))
                .collect();
            mode.phase = Some(
                names
                    .iter()
                    .zip(&scaled)
                    .map(|(n, v)| (n.clone(), if v.norm() < 1e-12 { 0.0 } else { v.arg() }))
                    .collect(),
            );
        }
    }
}

/// The unit of λ_k: the residual's over Φ's gradient's, energy over Φ.
fn multiplier_unit(dimension: crate::units::Dimension) -> String {
    let unit = crate::units::Dimension::ENERGY / dimension;
    if unit.is_dimensionless() {
        String::new()
    } else {
        crate::units::describe(unit)
    }
}

/// Analyses a derived model that has constraints (called by
/// [`super::analyze_derived`]).
pub fn analyze_constrained(
    model: &Model,
    derived: &mut Derived,
    extra_points: &[Vec<f64>],
) -> Result<Analysis, AnalyzeError> {
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let n = names.len();
    let m = derived.constraints.len();
    let mut lin = Linearized::new(derived)?;
    let mut manifold = Manifold::new(derived)?;
    let mut notes = Vec::new();
    if lin.time_terms.any() {
        notes.push(Note::TimeTermsLeftOut {
            statements: super::driver::time_statements(model, &lin.time_terms),
        });
    }
    if let Some(t) = derived.store.time_if_used() {
        let timed: Vec<String> = derived
            .constraints
            .phi
            .iter()
            .zip(&model.constraints)
            .filter(|(p, _)| derived.store.depends_on(**p, t))
            .map(|(_, c)| format!("constraint {}", c.name))
            .collect();
        if !timed.is_empty() {
            notes.push(Note::TimeTermsLeftOut { statements: timed });
        }
    }
    if lin.friction.iter().any(|&f| f) {
        notes.push(Note::FrictionLeftOutConstrained);
    }
    let (found, continuum) = search(model, &mut lin, &mut manifold);
    if continuum {
        notes.push(Note::NotIsolated {
            stability_undetermined: true,
        });
    }
    let mut equilibria = Vec::new();
    for (q, l) in &found {
        let mut e = linearize_on_manifold(model, &mut lin, &mut manifold, q, l)?;
        if continuum {
            e.stability = Stability::Undetermined;
        }
        equilibria.push(e);
    }
    let count = equilibria.len();
    conditions(model, derived, &mut equilibria, &mut notes);
    for point in extra_points {
        let mut e = vec![0.0; n];
        lin.residual(point, &mut e);
        let (phi, g, _) = manifold.at(point);
        let l = balancing_multipliers(&g, &DVector::from_column_slice(&e));
        let mut eq = linearize_on_manifold(model, &mut lin, &mut manifold, point, l.as_slice())?;
        eq.requested = true;
        let balance = DVector::from_column_slice(&e) + g.transpose() * &l;
        let (_, _, k) = lin.matrices(point);
        let scale = 1.0 + k.amax();
        eq.not_an_equilibrium = balance.amax() > 1e-8 * scale
            || phi.amax() > 1e-9 * (1.0 + DVector::from_column_slice(point).amax());
        if eq.not_an_equilibrium {
            notes.push(Note::NotAnEquilibrium {
                point: describe_point(&names, point),
            });
        }
        equilibria.push(eq);
    }
    for (index, e) in equilibria.iter().enumerate() {
        if e.constraint_data.as_ref().is_some_and(|c| c.dependent) {
            notes.push(Note::ConstraintsDependent {
                requested: e.requested,
                number: index + 1,
                point: describe_point(&names, &e.values),
            });
        }
    }
    let (free, no_free_response) = free_response_on_manifold(model, &equilibria[..count]);
    let mut forced_notes = Vec::new();
    let steady_state = super::forced::analyze_steady_state(
        model,
        derived,
        &equilibria[..count],
        &mut forced_notes,
    );
    notes.extend(forced_notes.into_iter().map(Note::SteadyState));
    let summary = ConstraintSummary {
        constraints: model.constraints.iter().map(|c| c.name.clone()).collect(),
        degrees_of_freedom: n - m,
        multiplier_units: model
            .constraints
            .iter()
            .map(|c| multiplier_unit(c.dimension))
            .collect(),
        equations: derived.constraint_texts(),
    };
    Ok(Analysis {
        model: model.title.clone(),
        coordinates: model
            .coords
            .iter()
            .map(|c| CoordinateInfo {
                name: c.name.clone(),
                unit: c.si_unit.clone(),
            })
            .collect(),
        constrained: Some(summary),
        parameters: model
            .params
            .iter()
            .map(|p| (p.name.clone(), p.value))
            .collect(),
        constants: model
            .lets
            .iter()
            .filter(|l| l.constant)
            .filter_map(|l| l.value.map(|v| (l.name.clone(), v)))
            .collect(),
        equations: derived.equation_texts(),
        equilibria,
        free_response: free,
        steady_state,
        notes,
        no_free_response,
    })
}

/// The linearisation at (q0, λ) in the tangent space of the manifold.
fn linearize_on_manifold(
    model: &Model,
    lin: &mut Linearized,
    manifold: &mut Manifold,
    q: &[f64],
    lambda: &[f64],
) -> Result<Equilibrium, AnalyzeError> {
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let (mass, damping, stiffness) = lin.matrices(q);
    let (_, g, hessians) = manifold.at(q);
    let mut k = stiffness.clone();
    add_curvature(&mut k, lambda, &hessians);
    let mut multipliers = Named::new();
    let mut forces = Named::new();
    for (index, c) in model.constraints.iter().enumerate() {
        let l = lambda.get(index).copied().unwrap_or(0.0);
        multipliers.push_distinct(c.name.clone(), if l == 0.0 { 0.0 } else { l });
        let mut per = Named::new();
        for (i, name) in names.iter().enumerate() {
            let f = -l * g[(index, i)];
            per.push_distinct(name.clone(), if f == 0.0 { 0.0 } else { f });
        }
        forces.push_distinct(c.name.clone(), per);
    }
    let basis = tangent_basis(&g);
    let mut e = Equilibrium::unanalysed(&names, q, rows(&mass), rows(&damping), rows(&k));
    e.constraint_data = Some(EquilibriumConstraints {
        multipliers,
        constraint_forces: forces,
        basis: basis.clone(),
        gradient: g.clone(),
        dependent: basis.is_none(),
    });
    let Some(z) = basis else {
        return Ok(e);
    };
    let m_r = cleaned(z.transpose() * &mass * &z);
    let c_r = cleaned(z.transpose() * &damping * &z);
    let k_r = cleaned(z.transpose() * &k * &z);
    let reduced_names: Vec<String> = (1..=z.ncols()).map(|i| format!("r{i}")).collect();
    let eigen = match state_eigen(&m_r, &c_r, &k_r) {
        Ok(eigen) => eigen,
        Err(AnalysisError::SingularMass { .. } | AnalysisError::NoInertia { .. }) => {
            e.singular_coordinates = names.clone();
            return Ok(e);
        }
        Err(other) => return Err(other.into()),
    };
    let (basis_kind, parts, mut modes) =
        match modal_analysis(&m_r, &c_r, &k_r, &reduced_names, &eigen) {
            Ok(found) => found,
            Err(AnalysisError::SingularMass { .. } | AnalysisError::NoInertia { .. }) => {
                e.singular_coordinates = names.clone();
                return Ok(e);
            }
            Err(other) => return Err(other.into()),
        };
    for mode in &mut modes {
        model_shape(mode, &z, &names);
    }
    e.stability = classify_stability(&eigen.values, eigen.defective_imaginary);
    e.set_modal_results(eigen, parts, basis_kind, modes);
    Ok(e)
}

/// The free response from `init` about the nearest stable equilibrium:
/// the reduced system's from r0 = Zᵀ(q_init − q0), r0' = Zᵀ q_init', each
/// coordinate q_j = q0_j + Σ_i Z_ji r_i(t).
fn free_response_on_manifold(
    model: &Model,
    equilibria: &[Equilibrium],
) -> (Option<FreeResponse>, Option<String>) {
    let (index, e, start, rates) = match super::driver::nearest_stable(model, equilibria) {
        Ok(found) => found,
        Err(why) => return (None, why),
    };
    let n = model.coords.len();
    let Some(z) = e.constraint_data.as_ref().and_then(|c| c.basis.clone()) else {
        return (
            None,
            Some("the constraints are dependent there".to_string()),
        );
    };
    let to_matrix = |rows: &[Vec<f64>]| DMatrix::from_fn(n, n, |i, j| rows[i][j]);
    let (mass, damping, stiffness) = (
        to_matrix(&e.mass_matrix),
        to_matrix(&e.damping_matrix),
        to_matrix(&e.stiffness_matrix),
    );
    let m_r = cleaned(z.transpose() * &mass * &z);
    let c_r = cleaned(z.transpose() * &damping * &z);
    let k_r = cleaned(z.transpose() * &stiffness * &z);
    let displacement = DVector::from_iterator(n, start.iter().zip(&e.values).map(|(x, q)| x - q));
    let r0 = z.transpose() * displacement;
    let v0 = z.transpose() * DVector::from_column_slice(&rates);
    let dof = z.ncols();
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let reduced_names: Vec<String> = (1..=dof).map(|i| format!("r{i}")).collect();
    let response = if dof == 1 {
        // Each coordinate is Z_j r(t): the one-coordinate closed form from
        // the scaled initial state (it is linear in it).
        let mut first: Option<FreeResponse> = None;
        let mut expressions = Vec::with_capacity(n);
        for (j, name) in names.iter().enumerate() {
            let scale = z[(j, 0)];
            let text = if scale.abs() < 1e-12 {
                "0".to_string()
            } else {
                match super::free_response(
                    m_r[(0, 0)],
                    c_r[(0, 0)],
                    k_r[(0, 0)],
                    scale * r0[0],
                    scale * v0[0],
                ) {
                    Some(r) => r.expression.clone(),
                    None => {
                        return (
                            None,
                            Some("the reduced linearisation gives no closed form here".to_string()),
                        );
                    }
                }
            };
            expressions.push((name.clone(), text));
        }
        let base = super::free_response(m_r[(0, 0)], c_r[(0, 0)], k_r[(0, 0)], r0[0], v0[0]);
        if let Some(mut r) = base {
            r.form = super::ResponseForm::Modal;
            r.amplitude = None;
            r.phase = None;
            r.a1 = None;
            r.a2 = None;
            r.v_max = None;
            r.a_max = None;
            r.expressions = expressions;
            first = Some(r);
        }
        first
    } else {
        match (&e.eigen, e.modal_basis) {
            (Some(eigen), Some(basis)) => {
                let reduced_modes = reduced_modes(&m_r, &c_r, &k_r, &reduced_names, eigen);
                reduced_modes
                    .and_then(|modes| {
                        modal_free_response(
                            &ModalProblem {
                                matrices: (&m_r, &c_r, &k_r),
                                basis,
                                modes: &modes,
                                eigen,
                                names: &reduced_names,
                            },
                            r0.as_slice(),
                            v0.as_slice(),
                        )
                    })
                    .map(|mut r| {
                        let parts: Vec<String> =
                            r.expressions.iter().map(|(_, x)| x.clone()).collect();
                        r.expressions = names
                            .iter()
                            .enumerate()
                            .map(|(j, name)| {
                                let mut text = String::new();
                                for (i, x) in parts.iter().enumerate() {
                                    let coefficient = z[(j, i)];
                                    if coefficient.abs() < 1e-12 {
                                        continue;
                                    }
                                    let size =
                                        super::free_response::format_number(coefficient.abs());
                                    let term = if size == "1" {
                                        format!("({x})")
                                    } else {
                                        format!("{size}*({x})")
                                    };
                                    let sign = coefficient < 0.0;
                                    text = match (text.is_empty(), sign) {
                                        (true, false) => term,
                                        (true, true) => format!("-{term}"),
                                        (false, false) => format!("{text} + {term}"),
                                        (false, true) => format!("{text} - {term}"),
                                    };
                                }
                                if text.is_empty() {
                                    text = "0".to_string();
                                }
                                (name.clone(), text)
                            })
                            .collect();
                        r
                    })
            }
            _ => None,
        }
    };
    let Some(mut response) = response else {
        return (
            None,
            Some("the linearisation's modes do not give a closed form here".to_string()),
        );
    };
    response.equilibrium = index;
    for ((_, expression), &q_star) in response.expressions.iter_mut().zip(&e.values) {
        if q_star != 0.0 {
            let offset = super::free_response::format_number(q_star);
            *expression = if expression == "0" {
                offset
            } else {
                format!("{offset} + {expression}")
            };
        }
    }
    if let Some((_, first)) = response.expressions.first() {
        response.expression = first.clone();
    }
    (Some(response), None)
}

/// The reduced system's modes in its own coordinates (for the modal
/// free response, which needs them unmapped).
fn reduced_modes(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    names: &[String],
    eigen: &super::stability::StateEigen,
) -> Option<Vec<Mode>> {
    modal_analysis(m, c, k, names, eigen)
        .ok()
        .map(|(_, _, modes)| modes)
}

/// The size n + m and the row-major M, C and K of an augmented system.
pub type Augmented = (usize, Vec<f64>, Vec<f64>, Vec<f64>);

/// The dynamic stiffness of the linearisation on the constraints, as the
/// augmented system of n + m unknowns (X and the multipliers' amplitudes):
/// M and C padded with zeros, K + Σλ∇²Φ bordered by Φ_q; its first n
/// unknowns are X = Z (K_r − Ω²M_r + iΩC_r)⁻¹ Zᵀ F.
pub fn augmented_matrices(e: &Equilibrium) -> Option<Augmented> {
    let data = e.constraint_data.as_ref()?;
    if data.dependent {
        return None;
    }
    let n = e.mass_matrix.len();
    let matrix = |rows: &[Vec<f64>]| -> Option<DMatrix<f64>> {
        let flat: Option<Vec<f64>> = (0..n * n)
            .map(|k| rows.get(k / n).and_then(|r| r.get(k % n)).copied())
            .collect();
        Some(DMatrix::from_row_slice(n, n, &flat?))
    };
    Some(augment(
        &matrix(&e.mass_matrix)?,
        &matrix(&e.damping_matrix)?,
        &matrix(&e.stiffness_matrix)?,
        &data.gradient,
    ))
}

/// The augmented system of M, C, K + Σλ∇²Φ (n × n) bordered by Φ_q (m × n).
pub(crate) fn augment(
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
    gradient: &DMatrix<f64>,
) -> Augmented {
    let n = mass.nrows();
    let m = gradient.nrows();
    let size = n + m;
    let mut out = (
        size,
        vec![0.0; size * size],
        vec![0.0; size * size],
        vec![0.0; size * size],
    );
    for i in 0..n {
        for j in 0..n {
            out.1[i * size + j] = mass[(i, j)];
            out.2[i * size + j] = damping[(i, j)];
            out.3[i * size + j] = stiffness[(i, j)];
        }
    }
    for k in 0..m {
        for j in 0..n {
            let g = gradient[(k, j)];
            out.3[(n + k) * size + j] = g;
            out.3[j * size + n + k] = g;
        }
    }
    out
}

/// The symbolic stability condition of each equilibrium (one constraint),
/// with one note per reason for those that have none.
fn conditions(
    model: &Model,
    derived: &mut Derived,
    equilibria: &mut [Equilibrium],
    notes: &mut Vec<Note>,
) {
    use super::constrained_condition::{NoCondition, condition};
    let lin = (derived.constraints.len() == 1).then(|| derived.linearize());
    let mut missing: Vec<(NoCondition, Vec<usize>)> = Vec::new();
    for (index, e) in equilibria.iter_mut().enumerate() {
        let Some(data) = e.constraint_data.as_ref().filter(|d| !d.dependent) else {
            continue;
        };
        if e.stability == Stability::Undetermined && e.eigen.is_none() {
            continue;
        }
        let mut signs_used = false;
        let found = match &lin {
            Some(lin) => condition(
                model,
                derived,
                lin,
                &e.values,
                &data.gradient,
                &mut signs_used,
            ),
            None => Err(NoCondition::SeveralConstraints),
        };
        match found {
            Ok(text) => {
                e.signs_assumed = signs_used;
                e.stability_condition = Some(text);
            }
            Err(why) => match missing.iter_mut().find(|(w, _)| *w == why) {
                Some((_, numbers)) => numbers.push(index + 1),
                None => missing.push((why, vec![index + 1])),
            },
        }
    }
    if equilibria.iter().any(|e| e.signs_assumed) {
        notes.push(Note::DeclaredSigns);
    }
    for (why, numbers) in missing {
        notes.push(Note::ConstrainedNoCondition {
            numbers,
            reason: why.to_string(),
        });
    }
}
