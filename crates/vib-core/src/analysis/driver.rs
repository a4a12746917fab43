//! The analysis of a whole model (spec §3.2–§3.5): its equilibria, the
//! linearisation about each, modes, damping, stability and its condition,
//! and the free response — as the data behind `vib analyze` and its JSON.

use super::free_response::{ModalProblem, modal_free_response};
use super::modes::modal_analysis;
use super::named::Named;
use super::stability::{
    gyroscopic_part_alone_stabilises, state_eigen, stiffness_positive_definite,
};
use super::{
    AnalysisError, DEFAULT_BUDGET, EquilibriumSearch, FreeResponse, Stability, classify_stability,
    find_equilibria, free_response,
};
use crate::mechanics::linearize::TimeTerms;
use crate::mechanics::{Derived, MechanicsError, derive};
use crate::model::Model;
use crate::symbolic::{Fun, FxMap, Id, Num, SymId, Tape};
use nalgebra::DMatrix;
use serde::Serialize;

pub use super::note::{Note, SteadyAmplitudes, Sweep};
pub use super::point::{AnalyzeError, Equilibrium};

/// A coordinate as listed in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoordinateInfo {
    /// Name.
    pub name: String,
    /// SI unit (`m`, `rad`, or empty).
    pub unit: String,
}

/// Everything `vib analyze` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    /// The model's title.
    pub model: Option<String>,
    /// The coordinates.
    pub coordinates: Vec<CoordinateInfo>,
    /// A constrained model's constraints and degrees of freedom (§3.8).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub constrained: Option<super::constrained::ConstraintSummary>,
    /// Parameter values in SI, in declaration order.
    pub parameters: Named<f64>,
    /// Values of the derived constants (`let` without coordinates), SI.
    pub constants: Named<f64>,
    /// The equations of motion, `LHS = 0`.
    pub equations: Vec<String>,
    /// Each equilibrium (then each `--at` point).
    pub equilibria: Vec<Equilibrium>,
    /// The closed-form free response from `init`.
    pub free_response: Option<FreeResponse>,
    /// The steady state of a driven model (spec §3.6).
    pub steady_state: Option<super::forced::SteadyState>,
    /// What the reader should know: terms left out, a search cut short, …
    pub notes: Vec<Note>,
    /// Why there is no free response although the model has `init`.
    #[serde(skip)]
    pub no_free_response: Option<String>,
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
    /// The time-dependent terms left out.
    pub time_terms: TimeTerms,
    /// Per coordinate: Coulomb friction in its equation.
    pub friction: Vec<bool>,
    /// True when M, C and K depend on no coordinate or velocity: the model
    /// is linear, and no nonlinear term can decide an undetermined point.
    pub linear: bool,
}

impl Linearized {
    /// Compiles the linearisation of a derived model.
    pub fn new(derived: &mut Derived) -> Result<Linearized, MechanicsError> {
        let lin = derived.linearize();
        let inputs: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        let err = |e: crate::symbolic::UnboundSymbol| MechanicsError::EquilibriumDependsOn {
            symbol: e.0,
        };
        let residual = Tape::compile(&derived.store, &lin.residual, &inputs).map_err(err)?;
        let jacobian = Tape::compile(&derived.store, &lin.jacobian, &inputs).map_err(err)?;
        let mut all = lin.mass.clone();
        all.extend_from_slice(&lin.damping);
        all.extend_from_slice(&lin.stiffness);
        let matrices = Tape::compile(&derived.store, &all, &inputs).map_err(err)?;
        let linear = all.iter().all(|&entry| {
            derived.coordinates.iter().all(|c| {
                !derived.store.depends_on(entry, c[0]) && !derived.store.depends_on(entry, c[1])
            })
        });
        Ok(Linearized {
            n: inputs.len(),
            scratch: vec![residual.scratch(), jacobian.scratch(), matrices.scratch()],
            residual,
            jacobian,
            matrices,
            stiffness: lin.stiffness,
            damping: lin.damping,
            time_terms: lin.time_terms,
            friction: lin.friction,
            linear,
        })
    }

    /// Every equilibrium within the coordinates' ranges, by the budgeted
    /// search (the one search behind `analyze`, `sweep` and `export`).
    pub fn search_equilibria(&mut self, model: &Model) -> EquilibriumSearch {
        let ranges: Vec<(f64, f64)> = model.coords.iter().map(|c| c.range).collect();
        let cell = std::cell::RefCell::new(self);
        let mut residual = |q: &[f64], out: &mut [f64]| cell.borrow_mut().residual(q, out);
        let mut jacobian = |q: &[f64], out: &mut [f64]| cell.borrow_mut().jacobian(q, out);
        find_equilibria(&ranges, &mut residual, &mut jacobian, DEFAULT_BUDGET)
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
        self.matrices
            .eval_cancelling(q, &mut self.scratch[2], &mut out);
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
pub(crate) fn exact_position(
    store: &mut crate::symbolic::Store,
    q: f64,
    angle: bool,
) -> Option<Id> {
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

/// The statements whose time-dependent terms were left out, as the report names them.
pub(crate) fn time_statements(model: &Model, terms: &TimeTerms) -> Vec<String> {
    let mut names = Vec::new();
    if terms.kinetic {
        names.push("kinetic".to_string());
    }
    if terms.potential {
        names.push("potential".to_string());
    }
    if terms.dissipation {
        names.push("dissipation".to_string());
    }
    for (coordinate, _) in terms.forces.iter().enumerate().filter(|(_, f)| **f) {
        if let Some(c) = model.coords.get(coordinate) {
            names.push(format!("force {}", c.name));
        }
    }
    names
}

/// The notes on what the linearisation leaves out (time terms, friction).
fn linearisation_notes(model: &Model, lin: &Linearized) -> Vec<Note> {
    let mut notes = Vec::new();
    if lin.time_terms.any() {
        notes.push(Note::TimeTermsLeftOut {
            statements: time_statements(model, &lin.time_terms),
        });
    }
    if lin.time_terms.parametric {
        notes.push(Note::ParametricLeftOut);
    }
    notes
}

/// Checks that every coordinate's velocity appears in the kinetic energy
/// (else it has no inertia anywhere: an error, not a singular point).
fn check_inertia(model: &Model, derived: &Derived) -> Result<(), AnalyzeError> {
    for (i, c) in derived.coordinates.iter().enumerate() {
        if !derived.store.depends_on(derived.energies.kinetic, c[1]) {
            return Err(AnalyzeError::Numeric(AnalysisError::NoInertia {
                coordinate: model
                    .coords
                    .get(i)
                    .map(|c| c.name.clone())
                    .unwrap_or_default(),
            }));
        }
    }
    Ok(())
}

/// What a search leaves unsaid, as notes: its budget reached, equilibria
/// that are not isolated (`stability_undetermined`: the note says the
/// reported point's stability is undetermined, as `analyze` leaves it).
pub fn search_notes(search: &EquilibriumSearch, stability_undetermined: bool) -> Vec<Note> {
    let mut notes = Vec::new();
    if search.truncated {
        notes.push(Note::SearchBudget);
    }
    if search.not_isolated {
        notes.push(Note::NotIsolated {
            stability_undetermined,
        });
    }
    notes
}

/// The equilibria an unconstrained model's search finds, each linearised
/// (modes, stability), with the notes on the search and the linearisation.
struct Searched {
    lin: Linearized,
    periodic: Option<super::floquet::PeriodicModel>,
    equilibria: Vec<Equilibrium>,
    notes: Vec<Note>,
}

/// The first part of [`analyze_derived`] for an unconstrained model: the
/// search and the linearisation about each equilibrium found.
fn search_linearized(
    model: &Model,
    derived: &mut Derived,
    names: &[String],
) -> Result<Searched, AnalyzeError> {
    let mut lin = Linearized::new(derived)?;
    let periodic = super::floquet::PeriodicModel::detect(derived, lin.time_terms.parametric)?;
    let mut notes: Vec<Note> = match periodic {
        Some(_) => Vec::new(),
        None => linearisation_notes(model, &lin),
    };
    let search = lin.search_equilibria(model);
    notes.extend(search_notes(&search, true));
    let mut equilibria = Vec::new();
    for point in &search.points {
        let mut e = linearize_at(model, derived, &mut lin, point, names)?;
        if search.not_isolated {
            e.stability = Stability::Undetermined;
            e.stability_condition = None;
            e.gyroscopic_stabilisation = false;
            e.velocity_stabilisation = false;
        }
        if let Some(periodic) = &periodic {
            let number = equilibria.len() + 1;
            notes.extend(periodic.apply(&mut e, names, number));
            if search.not_isolated {
                if periodic.isolated(&e.values) {
                    notes.retain(|n| !matches!(n, Note::NotIsolated { .. }));
                } else {
                    e.stability = Stability::Undetermined;
                }
            }
        }
        equilibria.push(e);
    }
    Ok(Searched {
        lin,
        periodic,
        equilibria,
        notes,
    })
}

/// The equilibria [`analyze_derived`] finds (the same values, modes and
/// stability), without what it reports besides: the free response, the
/// steady state, the equations' text (simulate's defaults need only the
/// modes of the equilibrium nearest the initial state).
pub(crate) fn equilibria_derived(
    model: &Model,
    derived: &mut Derived,
) -> Result<Vec<Equilibrium>, AnalyzeError> {
    check_inertia(model, derived)?;
    if !derived.constraints.is_empty() {
        return Ok(super::constrained::analyze_constrained(model, derived, &[])?.equilibria);
    }
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    Ok(search_linearized(model, derived, &names)?.equilibria)
}

/// Like [`analyze`], for an already derived model.
pub fn analyze_derived(
    model: &Model,
    derived: &mut Derived,
    extra_points: &[Vec<f64>],
) -> Result<Analysis, AnalyzeError> {
    check_inertia(model, derived)?;
    if !derived.constraints.is_empty() {
        return super::constrained::analyze_constrained(model, derived, extra_points);
    }
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let Searched {
        mut lin,
        periodic,
        mut equilibria,
        mut notes,
    } = search_linearized(model, derived, &names)?;
    let found = equilibria.len();
    for point in extra_points {
        let mut e = linearize_at(model, derived, &mut lin, point, &names)?;
        e.requested = true;
        e.not_an_equilibrium = !lin.is_equilibrium(point);
        if let Some(periodic) = &periodic {
            let number = equilibria.len() + 1;
            let periodic_notes = periodic.apply(&mut e, &names, number);
            e.not_an_equilibrium |= periodic_notes
                .iter()
                .any(|n| matches!(n, Note::NotBalancedAtEveryT { .. }));
            notes.extend(
                periodic_notes
                    .into_iter()
                    .filter(|n| !matches!(n, Note::NotBalancedAtEveryT { .. })),
            );
        }
        if e.not_an_equilibrium {
            notes.push(Note::NotAnEquilibrium {
                point: describe_point(&names, point),
            });
        }
        equilibria.push(e);
    }
    for (index, e) in equilibria.iter().enumerate() {
        if !e.singular_coordinates.is_empty() {
            notes.push(Note::SingularMass {
                requested: e.requested,
                number: index + 1,
                point: describe_point(&names, &e.values),
                coordinates: e.singular_coordinates.clone(),
            });
        }
        if e.gyroscopic_stabilisation {
            notes.push(Note::GyroscopicStabilisation {
                requested: e.requested,
                number: index + 1,
            });
        }
        if e.velocity_stabilisation {
            notes.push(Note::VelocityStabilisation {
                requested: e.requested,
                number: index + 1,
            });
        }
    }
    if equilibria.iter().any(|e| e.signs_assumed) {
        notes.push(Note::DeclaredSigns);
    }
    notes.extend(friction_notes(model, derived, &lin, &equilibria[..found]));
    let (free, no_free_response) = match periodic {
        // No closed form with periodic coefficients; no steady state either.
        Some(_) => (
            None,
            model
                .init
                .as_ref()
                .map(|_| super::floquet::NO_CLOSED_FORM.to_string()),
        ),
        None => free_response_of(model, &equilibria[..found]),
    };
    let mut forced_notes = Vec::new();
    let steady_state = match periodic {
        Some(_) => None,
        None => super::forced::analyze_steady_state(
            model,
            derived,
            &equilibria[..found],
            &mut forced_notes,
        ),
    };
    // The steady state's parametric note says more than the linearisation's.
    if forced_notes.contains(&super::forced::SteadyNote::Parametric) {
        notes.retain(|n| *n != Note::ParametricLeftOut);
    }
    notes.extend(forced_notes.into_iter().map(Note::SteadyState));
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
        constrained: None,
        parameters: model
            .params
            .iter()
            .map(|p| (p.name.clone(), number(p.value)))
            .collect(),
        constants: model
            .lets
            .iter()
            .filter(|l| l.constant)
            .filter_map(|l| l.value.map(|v| (l.name.clone(), number(v))))
            .collect(),
        equations: derived.equation_texts(),
        equilibria,
        free_response: free,
        steady_state,
        notes,
        no_free_response,
    })
}

/// The friction note (§3.2): for one coordinate with its effect from the
/// friction force F at rest, 4F/K per cycle and the stop band F/K.
fn friction_notes(
    model: &Model,
    derived: &Derived,
    lin: &Linearized,
    equilibria: &[Equilibrium],
) -> Vec<Note> {
    if !lin.friction.iter().any(|&f| f) {
        return Vec::new();
    }
    let general = Note::FrictionLeftOut;
    if model.coords.len() != 1 {
        return vec![Note::FrictionLeftOutSimulated];
    }
    let Some(coordinate) = model.coords.first() else {
        return vec![general];
    };
    let Some(e) = equilibria.first() else {
        return vec![general];
    };
    let (Some(force), Some(k)) = (
        friction_force(derived, e.values[0]),
        e.stiffness_matrix.first().and_then(|r| r.first()).copied(),
    ) else {
        return vec![general];
    };
    if k.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        || force.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
    {
        return vec![general];
    }
    vec![Note::FrictionBand {
        force,
        stiffness: k,
        coordinate: coordinate.name.clone(),
        rest: e.values[0],
        unit: coordinate.si_unit.clone(),
    }]
}

/// F, the coefficient of `sign(q')` in the one equation at rest, at q.
fn friction_force(derived: &Derived, q: f64) -> Option<f64> {
    let mut store = derived.store.clone();
    let [position, velocity, _] = *derived.coordinates.first()?;
    let equation = derived.derivations.first()?.equation;
    let sigma = store.constant("sign(v)", 0.0);
    let v = store.sym(velocity);
    let sign = store.call(Fun::Sign, v);
    let sigma_node = store.sym(sigma);
    let replaced = store.replace(equation, sign, sigma_node);
    let coefficient = store.diff(replaced, sigma);
    let coefficient = store.at_rest(coefficient);
    let coefficient = store.simplify(coefficient);
    let tape = Tape::compile(&store, &[coefficient], &[position]).ok()?;
    let mut out = [0.0];
    tape.eval(&[q], &mut tape.scratch(), &mut out);
    out[0].is_finite().then(|| out[0].abs())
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

fn number(x: f64) -> f64 {
    clean(x)
}

/// The coordinates with a non-zero component in the null space of `m`.
pub(crate) fn singular_directions(m: &DMatrix<f64>, names: &[String]) -> Vec<String> {
    let Some(svd) = nalgebra::linalg::SVD::try_new(
        super::symmetric_part(m),
        false,
        true,
        f64::EPSILON,
        super::MAX_EIGEN_ITERATIONS,
    ) else {
        return names.to_vec();
    };
    let Some(v_t) = svd.v_t.as_ref() else {
        return names.to_vec();
    };
    let largest = svd.singular_values.max();
    let mut involved = vec![false; names.len()];
    for (row, &sigma) in svd.singular_values.iter().enumerate() {
        if sigma <= 1e-12 * largest {
            for (j, flag) in involved.iter_mut().enumerate() {
                if v_t[(row, j)].abs() > 1e-6 {
                    *flag = true;
                }
            }
        }
    }
    let found: Vec<String> = names
        .iter()
        .zip(&involved)
        .filter(|(_, f)| **f)
        .map(|(n, _)| n.clone())
        .collect();
    if found.is_empty() {
        names.to_vec()
    } else {
        found
    }
}

fn linearize_at(
    model: &Model,
    derived: &mut Derived,
    lin: &mut Linearized,
    point: &[f64],
    names: &[String],
) -> Result<Equilibrium, AnalyzeError> {
    let (m, c, k) = lin.matrices(point);
    let mut e = Equilibrium::unanalysed(names, point, rows(&m), rows(&c), rows(&k));
    e.linear_model = lin.linear;
    let eigen = match state_eigen(&m, &c, &k) {
        Ok(eigen) => eigen,
        Err(AnalysisError::SingularMass { .. } | AnalysisError::NoInertia { .. }) => {
            e.singular_coordinates = singular_directions(&m, names);
            return Ok(e);
        }
        Err(other) => return Err(other.into()),
    };
    let (basis, parts, mode_list) = match modal_analysis(&m, &c, &k, names, &eigen) {
        Ok(found) => found,
        Err(AnalysisError::SingularMass { .. } | AnalysisError::NoInertia { .. }) => {
            e.singular_coordinates = singular_directions(&m, names);
            return Ok(e);
        }
        Err(other) => return Err(other.into()),
    };
    e.stability = classify_stability(&eigen.values, eigen.defective_imaginary);
    let held = matches!(
        e.stability,
        Stability::Stable | Stability::AsymptoticallyStable
    ) && !stiffness_positive_definite(&k);
    e.gyroscopic_stabilisation =
        held && parts.gyroscopic && gyroscopic_part_alone_stabilises(&m, &c, &k);
    e.velocity_stabilisation = held && !e.gyroscopic_stabilisation;
    e.set_modal_results(eigen, parts, basis, mode_list);
    let mut signs_used = false;
    let (stability_condition, damping_condition) = match names.len() {
        1 => conditions(model, derived, lin, point[0], &mut signs_used),
        2 | 3 => (
            sylvester_condition(model, derived, lin, point, &mut signs_used),
            None,
        ),
        _ => (None, None),
    };
    e.signs_assumed = signs_used && stability_condition.is_some();
    e.stability_condition = stability_condition;
    e.damping_condition = damping_condition;
    Ok(e)
}

/// The substitution of each coordinate by its exact position, if every one is exact.
fn exact_point(model: &Model, derived: &mut Derived, point: &[f64]) -> Option<FxMap<SymId, Id>> {
    let mut map = FxMap::default();
    for (i, &q) in point.iter().enumerate() {
        let angle = model.coords.get(i).is_some_and(|c| c.angle);
        let position = exact_position(&mut derived.store, q, angle)?;
        map.insert(derived.coordinates.get(i)?[0], position);
    }
    Some(map)
}

/// `e > 0` simplified, or `true`/`false` when no parameter is left in it.
fn positive(store: &mut crate::symbolic::Store, e: Id, signs_used: &mut bool) -> String {
    let e = store.simplify(e);
    let (e, rewritten) = super::signs::with_declared_signs(store, e);
    *signs_used |= rewritten;
    // Never holding for the declared signs is `false`; a condition that
    // holds by them keeps its parameters (`k > 0` says which one matters,
    // as §3.3 and §4.1 print it).
    if !store.free_symbols(e).is_empty()
        && super::signs::sign_of(store, e) == Some(super::signs::Sign::Negative)
    {
        *signs_used = true;
        return "false".to_string();
    }
    if store.free_symbols(e).is_empty()
        || store
            .free_symbols(e)
            .iter()
            .all(|&s| matches!(store.symbol(s).kind, crate::symbolic::SymKind::Pi))
    {
        let value = Tape::compile(store, &[e], &[]).ok().map(|tape| {
            let mut out = [0.0];
            tape.eval(&[], &mut tape.scratch(), &mut out);
            out[0]
        });
        return if value.is_some_and(|v| v > 0.0) {
            "true"
        } else {
            "false"
        }
        .to_string();
    }
    let collected = store.text(e);
    let factors = store.factor_common(e);
    let product = store.mul(&factors);
    let factored = store.text(product);
    let shorter = if factored.chars().count() < collected.chars().count() {
        factored
    } else {
        collected
    };
    format!("{shorter} > 0")
}

/// `K > 0` and `C > 0` with the equilibrium's exact position substituted.
fn conditions(
    model: &Model,
    derived: &mut Derived,
    lin: &Linearized,
    q: f64,
    signs_used: &mut bool,
) -> (Option<String>, Option<String>) {
    let Some(map) = exact_point(model, derived, &[q]) else {
        return (None, None);
    };
    let store = &mut derived.store;
    let k = store.substitute(lin.stiffness[0], &map);
    let k = positive(store, k, signs_used);
    let c = store.substitute(lin.damping[0], &map);
    let c = store.simplify(c);
    let c = if store.as_num(c).is_some_and(Num::is_zero) {
        None
    } else {
        Some(positive(store, c, signs_used))
    };
    (Some(k), c)
}

/// Sylvester's criterion on the symbolic K for a conservative model of 2 or
/// 3 coordinates: every leading principal minor positive, joined by `and`.
fn sylvester_condition(
    model: &Model,
    derived: &mut Derived,
    lin: &Linearized,
    point: &[f64],
    signs_used: &mut bool,
) -> Option<String> {
    let n = point.len();
    let map = exact_point(model, derived, point)?;
    let store = &mut derived.store;
    let mut k = Vec::with_capacity(n * n);
    for &entry in &lin.stiffness {
        let e = store.substitute(entry, &map);
        k.push(store.simplify(e));
    }
    for &entry in &lin.damping {
        let e = store.substitute(entry, &map);
        let e = store.simplify(e);
        if !store.as_num(e).is_some_and(Num::is_zero) {
            return None;
        }
    }
    for i in 0..n {
        for j in (i + 1)..n {
            let difference = store.sub(k[i * n + j], k[j * n + i]);
            let difference = store.simplify(difference);
            let difference = store.expand(difference);
            let difference = store.simplify(difference);
            if !store.as_num(difference).is_some_and(Num::is_zero) {
                return None;
            }
        }
    }
    let minors = leading_minors(store, &k, n);
    Some(all_positive(store, minors, signs_used))
}

/// Every expression of `minors` positive, joined by `and` (`false` when one
/// never is, `true` when each always is).
pub(crate) fn all_positive(
    store: &mut crate::symbolic::Store,
    minors: Vec<Id>,
    signs_used: &mut bool,
) -> String {
    let parts: Vec<String> = minors
        .into_iter()
        .map(|minor| {
            let expanded = store.expand(minor);
            positive(store, expanded, signs_used)
        })
        .collect();
    if parts.iter().any(|p| p == "false") {
        return "false".to_string();
    }
    let open: Vec<String> = parts.into_iter().filter(|p| p != "true").collect();
    if open.is_empty() {
        "true".to_string()
    } else {
        open.join(" and ")
    }
}

/// The equilibrium nearest `init` (its index) with the initial positions
/// and velocities, when it is stable; else why there is no free response
/// (`None` without an `init`).
pub(crate) type NearestStable<'e> = (usize, &'e Equilibrium, Vec<f64>, Vec<f64>);

/// See [`NearestStable`].
pub(crate) fn nearest_stable<'e>(
    model: &Model,
    equilibria: &'e [Equilibrium],
) -> Result<NearestStable<'e>, Option<String>> {
    let Some(init) = model.init.as_ref() else {
        return Err(None);
    };
    let n = model.coords.len();
    let start: Vec<f64> = (0..n)
        .map(|i| init.get(i).map_or(0.0, |s| s.position))
        .collect();
    let rates: Vec<f64> = (0..n)
        .map(|i| init.get(i).map_or(0.0, |s| s.velocity))
        .collect();
    let Some((index, e)) = equilibria.iter().enumerate().min_by(|a, b| {
        let distance = |e: &Equilibrium| {
            e.values
                .iter()
                .zip(&start)
                .map(|(q, x)| (q - x).powi(2))
                .sum::<f64>()
        };
        distance(a.1).total_cmp(&distance(b.1))
    }) else {
        return Err(Some(
            "there is no equilibrium to linearise about".to_string(),
        ));
    };
    if !matches!(
        e.stability,
        Stability::Stable | Stability::AsymptoticallyStable
    ) {
        return Err(Some(format!(
            "the equilibrium nearest the initial state (equilibrium {}) is {}",
            index + 1,
            e.stability.label().replace('_', " ")
        )));
    }
    Ok((index, e, start, rates))
}

/// The free response from `init` about the equilibrium nearest it, or why
/// there is none.
fn free_response_of(
    model: &Model,
    equilibria: &[Equilibrium],
) -> (Option<FreeResponse>, Option<String>) {
    let (index, e, start, rates) = match nearest_stable(model, equilibria) {
        Ok(found) => found,
        Err(why) => return (None, why),
    };
    let n = model.coords.len();
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let displacement: Vec<f64> = start.iter().zip(&e.values).map(|(x, q)| x - q).collect();
    let response = if n == 1 {
        free_response(
            e.mass_matrix[0][0],
            e.damping_matrix[0][0],
            e.stiffness_matrix[0][0],
            displacement[0],
            rates[0],
        )
    } else {
        let to_matrix = |rows: &[Vec<f64>]| DMatrix::from_fn(n, n, |i, j| rows[i][j]);
        let (m, c, k) = (
            to_matrix(&e.mass_matrix),
            to_matrix(&e.damping_matrix),
            to_matrix(&e.stiffness_matrix),
        );
        match (&e.eigen, e.modal_basis) {
            (Some(eigen), Some(basis)) => modal_free_response(
                &ModalProblem {
                    matrices: (&m, &c, &k),
                    basis,
                    modes: &e.modes,
                    eigen,
                    names: &names,
                },
                &displacement,
                &rates,
            ),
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
    if n == 1 {
        response.expressions = vec![(names[0].clone(), response.expression.clone())];
    }
    for ((_, expression), &q_star) in response.expressions.iter_mut().zip(&e.values) {
        if q_star != 0.0 {
            *expression = format!(
                "{} + {}",
                super::free_response::format_number(q_star),
                expression
            );
        }
    }
    if let Some((_, first)) = response.expressions.first() {
        response.expression = first.clone();
    }
    (Some(response), None)
}

/// det of the leading 1×1, 2×2 (and 3×3) blocks of an n×n matrix.
pub(crate) fn leading_minors(store: &mut crate::symbolic::Store, a: &[Id], n: usize) -> Vec<Id> {
    let at = |i: usize, j: usize| a[i * n + j];
    let mut out = vec![at(0, 0)];
    let p = store.mul2(at(0, 0), at(1, 1));
    let q = store.mul2(at(0, 1), at(1, 0));
    out.push(store.sub(p, q));
    if n == 3 {
        let mut cofactor = |a1: Id, b1: Id, c1: Id, d1: Id| {
            let l = store.mul2(a1, b1);
            let r = store.mul2(c1, d1);
            store.sub(l, r)
        };
        let c0 = cofactor(at(1, 1), at(2, 2), at(1, 2), at(2, 1));
        let c1 = cofactor(at(1, 0), at(2, 2), at(1, 2), at(2, 0));
        let c2 = cofactor(at(1, 0), at(2, 1), at(1, 1), at(2, 0));
        let t0 = store.mul2(at(0, 0), c0);
        let t1 = store.mul2(at(0, 1), c1);
        let t2 = store.mul2(at(0, 2), c2);
        let minus = store.neg(t1);
        out.push(store.add(&[t0, minus, t2]));
    }
    out
}
