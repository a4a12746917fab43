//! The analysis of a whole model (spec §3.2–§3.5): its equilibria, the
//! linearisation about each, modes, damping, stability and its condition,
//! and the free response — as the data behind `vib analyze` and its JSON.

use super::{
    AnalysisError, ComplexValue, DEFAULT_BUDGET, FreeResponse, Mode, Stability, classify_stability,
    find_equilibria, free_response, modes, state_eigenvalues,
};
use crate::mechanics::{Derived, MechanicsError, derive};
use crate::model::Model;
use crate::symbolic::{FxMap, Id, Num, SymId, Tape};
use nalgebra::DMatrix;
use serde::Serialize;
use serde_json::{Map, Value};

/// A coordinate as listed in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoordinateInfo {
    /// Name.
    pub name: String,
    /// SI unit (`m`, `rad`, or empty).
    pub unit: String,
}

/// The linearisation about one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Equilibrium {
    /// The point, by coordinate name, in SI.
    pub point: Map<String, Value>,
    /// M.
    pub mass_matrix: Vec<Vec<f64>>,
    /// C.
    pub damping_matrix: Vec<Vec<f64>>,
    /// K.
    pub stiffness_matrix: Vec<Vec<f64>>,
    /// Eigenvalues of the state matrix, sorted.
    pub eigenvalues: Vec<ComplexValue>,
    /// The stability label.
    pub stability: Stability,
    /// `K > 0` in the parameters (one coordinate, parameter-free position).
    pub stability_condition: Option<String>,
    /// The undamped modes, ascending.
    pub modes: Vec<Mode>,
    /// With damping: the condition for asymptotic stability (`c > 0`).
    #[serde(skip)]
    pub damping_condition: Option<String>,
    /// The point in coordinate order.
    #[serde(skip)]
    pub values: Vec<f64>,
    /// True for a point given with `--at` that is not an equilibrium.
    #[serde(skip)]
    pub not_an_equilibrium: bool,
    /// True for a point given with `--at`.
    #[serde(skip)]
    pub requested: bool,
}

/// Everything `vib analyze` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    /// The model's title.
    pub model: Option<String>,
    /// The coordinates.
    pub coordinates: Vec<CoordinateInfo>,
    /// Parameter values in SI, in declaration order.
    pub parameters: Map<String, Value>,
    /// The equations of motion, `LHS = 0`.
    pub equations: Vec<String>,
    /// Each equilibrium (then each `--at` point).
    pub equilibria: Vec<Equilibrium>,
    /// The closed-form free response (one coordinate with `init`).
    pub free_response: Option<FreeResponse>,
    /// The steady state of a driven model (spec §3.6).
    pub steady_state: Option<super::forced::SteadyState>,
    /// What the reader should know: forces left out, a search cut short, …
    /// (in the text report; spec §4.1 has no key for it).
    #[serde(skip)]
    pub notes: Vec<String>,
}

/// Why a model could not be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalyzeError {
    /// The symbolic stage failed.
    #[error("{0}")]
    Mechanics(#[from] MechanicsError),
    /// The numeric stage failed (e.g. a coordinate without inertia).
    #[error("{0}")]
    Numeric(#[from] AnalysisError),
}

/// The compiled linearisation: residual g, its Jacobian, M, C, K, all at rest.
pub struct Linearized {
    n: usize,
    residual: Tape,
    jacobian: Tape,
    matrices: Tape,
    scratch: Vec<Vec<f64>>,
    /// K(q) symbolically, for the stability condition.
    pub stiffness: Vec<Id>,
    /// C(q) symbolically.
    pub damping: Vec<Id>,
    /// True when time-dependent force terms were left out.
    pub time_forces_dropped: bool,
}

impl Linearized {
    /// Compiles the linearisation of a derived model.
    pub fn new(derived: &mut Derived) -> Result<Linearized, MechanicsError> {
        let lin = derived.linearize();
        let inputs: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        let err = |e: crate::symbolic::UnboundSymbol| MechanicsError {
            message: format!("the equilibrium conditions depend on '{}'", e.0),
        };
        let residual = Tape::compile(&derived.store, &lin.residual, &inputs).map_err(err)?;
        let jacobian = Tape::compile(&derived.store, &lin.jacobian, &inputs).map_err(err)?;
        let mut all = lin.mass.clone();
        all.extend_from_slice(&lin.damping);
        all.extend_from_slice(&lin.stiffness);
        let matrices = Tape::compile(&derived.store, &all, &inputs).map_err(err)?;
        Ok(Linearized {
            n: inputs.len(),
            scratch: vec![residual.scratch(), jacobian.scratch(), matrices.scratch()],
            residual,
            jacobian,
            matrices,
            stiffness: lin.stiffness,
            damping: lin.damping,
            time_forces_dropped: lin.time_forces_dropped,
        })
    }

    /// g(q).
    pub fn residual(&mut self, q: &[f64], out: &mut [f64]) -> bool {
        self.residual.eval(q, &mut self.scratch[0], out);
        out.iter().all(|v| v.is_finite())
    }

    /// ∂g/∂q.
    pub fn jacobian(&mut self, q: &[f64], out: &mut [f64]) -> bool {
        self.jacobian.eval(q, &mut self.scratch[1], out);
        out.iter().all(|v| v.is_finite())
    }

    /// True when the forces balance at q: every |g_i| ≤ 1e-8 (1 + max |K_ij|).
    pub fn is_equilibrium(&mut self, q: &[f64]) -> bool {
        let mut g = vec![0.0; self.n];
        let finite = self.residual(q, &mut g);
        let (_, _, k) = self.matrices(q);
        let scale = 1.0 + k.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        finite && g.iter().all(|v| v.abs() <= 1e-8 * scale)
    }

    /// (M, C, K) at q, at rest.
    pub fn matrices(&mut self, q: &[f64]) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let n = self.n;
        let mut out = vec![0.0; 3 * n * n];
        self.matrices.eval(q, &mut self.scratch[2], &mut out);
        let m = DMatrix::from_row_slice(n, n, &out[..n * n]);
        let c = DMatrix::from_row_slice(n, n, &out[n * n..2 * n * n]);
        let k = DMatrix::from_row_slice(n, n, &out[2 * n * n..]);
        (m, c, k)
    }
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| clean(m[(i, j)])).collect())
        .collect()
}

/// −0 prints as 0.
fn clean(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x }
}

/// q as an exact multiple of π/2 (for angles) or exactly 0, if it is one.
fn exact_position(store: &mut crate::symbolic::Store, q: f64, angle: bool) -> Option<Id> {
    if q == 0.0 {
        return Some(store.zero());
    }
    if angle {
        let halves = q / std::f64::consts::FRAC_PI_2;
        let k = halves.round();
        if (halves - k).abs() < 1e-12 && k.abs() < 1e6 {
            let pi = store.pi();
            let r = store.rational(k as i64, 2);
            return Some(store.mul2(r, pi));
        }
    }
    None
}

/// Analyses a checked model. `extra_points` are `--at` points in SI.
pub fn analyze(model: &Model, extra_points: &[Vec<f64>]) -> Result<Analysis, AnalyzeError> {
    let mut derived = derive(model)?;
    analyze_derived(model, &mut derived, extra_points)
}

/// Like [`analyze`], for an already derived model.
pub fn analyze_derived(
    model: &Model,
    derived: &mut Derived,
    extra_points: &[Vec<f64>],
) -> Result<Analysis, AnalyzeError> {
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let mut lin = Linearized::new(derived)?;
    let mut notes = Vec::new();
    if lin.time_forces_dropped {
        notes.push(
            "forces that depend on t are left out of the equilibria and the linearisation"
                .to_string(),
        );
    }
    let ranges: Vec<(f64, f64)> = model.coords.iter().map(|c| c.range).collect();
    let search = {
        let cell = std::cell::RefCell::new(&mut lin);
        let mut residual = |q: &[f64], out: &mut [f64]| cell.borrow_mut().residual(q, out);
        let mut jacobian = |q: &[f64], out: &mut [f64]| cell.borrow_mut().jacobian(q, out);
        find_equilibria(&ranges, &mut residual, &mut jacobian, DEFAULT_BUDGET)
    };
    if search.truncated {
        notes.push(
            "the equilibrium search reached its budget: there may be equilibria it did not find"
                .to_string(),
        );
    }
    if search.not_isolated {
        notes.push(
            "the equilibria are not isolated (a coordinate has no restoring force): one point is reported".to_string(),
        );
    }
    let mut equilibria = Vec::new();
    for point in &search.points {
        let mut e = linearize_at(model, derived, &mut lin, point, &names)?;
        if search.not_isolated {
            e.stability = Stability::Undetermined;
            e.stability_condition = None;
        }
        equilibria.push(e);
    }
    let found = equilibria.len();
    for point in extra_points {
        let mut e = linearize_at(model, derived, &mut lin, point, &names)?;
        e.requested = true;
        e.not_an_equilibrium = !lin.is_equilibrium(point);
        if e.not_an_equilibrium {
            notes.push(format!(
                "the point {} given with --at is not an equilibrium: the linearisation there ignores the static force",
                describe_point(&names, point)
            ));
        }
        equilibria.push(e);
    }
    let free = free_response_of(model, &equilibria[..found]);
    let steady_state =
        super::forced::analyze_steady_state(model, derived, &equilibria[..found], &mut notes);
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
        parameters: model
            .params
            .iter()
            .map(|p| (p.name.clone(), number(p.value)))
            .collect(),
        equations: derived.equation_texts(),
        equilibria,
        free_response: free,
        steady_state,
        notes,
    })
}

/// `x = 0, θ = 3.1416`
pub fn describe_point(names: &[String], point: &[f64]) -> String {
    names
        .iter()
        .zip(point)
        .map(|(n, v)| format!("{n} = {}", super::format_number(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn number(x: f64) -> Value {
    serde_json::Number::from_f64(clean(x))
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

fn linearize_at(
    model: &Model,
    derived: &mut Derived,
    lin: &mut Linearized,
    point: &[f64],
    names: &[String],
) -> Result<Equilibrium, AnalyzeError> {
    let (m, c, k) = lin.matrices(point);
    let mode_list = modes(&m, &c, &k, names)?;
    let eigenvalues = state_eigenvalues(&m, &c, &k)?;
    let stability = classify_stability(&eigenvalues, &k);
    let (stability_condition, damping_condition) = if names.len() == 1 {
        conditions(model, derived, lin, point[0])
    } else {
        (None, None)
    };
    Ok(Equilibrium {
        point: names
            .iter()
            .zip(point)
            .map(|(n, v)| (n.clone(), number(*v)))
            .collect(),
        mass_matrix: rows(&m),
        damping_matrix: rows(&c),
        stiffness_matrix: rows(&k),
        eigenvalues: eigenvalues.into_iter().map(ComplexValue::from).collect(),
        stability,
        stability_condition,
        modes: mode_list,
        damping_condition,
        values: point.to_vec(),
        not_an_equilibrium: false,
        requested: false,
    })
}

/// `K > 0` and `C > 0` with the equilibrium's exact position substituted.
fn conditions(
    model: &Model,
    derived: &mut Derived,
    lin: &Linearized,
    q: f64,
) -> (Option<String>, Option<String>) {
    let store = &mut derived.store;
    let angle = model.coords.first().is_some_and(|c| c.angle);
    let Some(position) = exact_position(store, q, angle) else {
        return (None, None);
    };
    let coordinate = derived.coordinates[0][0];
    let mut map = FxMap::default();
    map.insert(coordinate, position);
    let mut inequality = |e: Id| -> Option<String> {
        let e = store.substitute(e, &map);
        let e = store.simplify(e);
        if store.as_num(e).is_some_and(Num::is_zero) {
            return None;
        }
        Some(format!("{} > 0", store.text(e)))
    };
    let k = inequality(lin.stiffness[0]);
    let c = inequality(lin.damping[0]);
    (k.or_else(|| Some("0 > 0".to_string())), c)
}

fn free_response_of(model: &Model, equilibria: &[Equilibrium]) -> Option<FreeResponse> {
    if model.coords.len() != 1 {
        return None;
    }
    let init = model.init.as_ref()?.first()?;
    let (index, e) = equilibria.iter().enumerate().min_by(|a, b| {
        let da = (a.1.values[0] - init.position).abs();
        let db = (b.1.values[0] - init.position).abs();
        da.total_cmp(&db)
    })?;
    let m = e.mass_matrix[0][0];
    let c = e.damping_matrix[0][0];
    let k = e.stiffness_matrix[0][0];
    let q_star = e.values[0];
    let mut response = free_response(m, c, k, init.position - q_star, init.velocity)?;
    response.equilibrium = index;
    if q_star != 0.0 {
        response.expression = format!("{} + {}", super::format_number(q_star), response.expression);
    }
    Some(response)
}
