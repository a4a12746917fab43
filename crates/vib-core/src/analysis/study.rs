//! One derivation of a model evaluated at many parameter sets: the shared
//! engine of `vib map` and `vib sample` (§3.10). The model is derived once;
//! its residual, Jacobian and M, C, K are compiled with the coordinates,
//! every parameter and every constant `let` as tape inputs, so a new
//! parameter set costs a tape evaluation, never a new derivation. Constant
//! lets are recomputed from the parameters (they may depend on them).
//!
//! Per point: the equilibrium followed from a known position (Newton's
//! method, the full search where Newton fails), and the one classification
//! function [`classify`] that gives the label of a linearisation (a Floquet
//! classification of periodic models plugs in here). Pure and `Sync`: each
//! thread brings its own [`Workspace`].

use nalgebra::DMatrix;

use super::modes::modal_analysis;
use super::stability::{state_eigen, state_spectrum};
use super::{
    DEFAULT_BUDGET, EquilibriumSearch, Mode, Stability, classify_stability, find_equilibria,
};
use crate::mechanics::linearize::Linearization;
use crate::mechanics::{Derived, MechanicsError, derive};
use crate::model::{Model, eval_constant};
use crate::symbolic::{Id, SymId, Tape};

/// Most Newton steps when following an equilibrium.
const MAX_FOLLOW_STEPS: usize = 40;

/// A followed point is an equilibrium when every |g_i| is at most this
/// times (1 + max |K_ij|), as `analyze` accepts one.
const EQUILIBRIUM_TOLERANCE: f64 = 1e-8;

/// Why a study cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// The symbolic stage failed.
    #[error("{0}")]
    Mechanics(#[from] MechanicsError),
    /// A named parameter is not one of the model's.
    #[error("'{name}' is not a parameter of this model{hint}")]
    NotAParameter {
        /// The name as given.
        name: String,
        /// `; did you mean 'k'?` or empty.
        hint: String,
    },
}

/// The label of one parameter point: a stability label of §3.3 at the
/// followed equilibrium, or no equilibrium to label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointLabel {
    /// The equilibrium's stability.
    Stability(Stability),
    /// The followed branch has no equilibrium here (it ended, or the
    /// matrices could not be evaluated).
    NoEquilibrium,
}

impl PointLabel {
    /// The snake_case label (`asymptotically_stable`, `no_equilibrium`).
    pub fn label(&self) -> &'static str {
        match self {
            PointLabel::Stability(s) => s.label(),
            PointLabel::NoEquilibrium => "no_equilibrium",
        }
    }

    /// Order from the most to the least stable (boundaries name the more
    /// stable side first).
    pub fn rank(&self) -> u8 {
        match self {
            PointLabel::Stability(Stability::AsymptoticallyStable) => 0,
            PointLabel::Stability(Stability::Stable) => 1,
            PointLabel::Stability(Stability::Undetermined) => 2,
            PointLabel::Stability(Stability::UnstableFlutter) => 3,
            PointLabel::Stability(Stability::UnstableDivergent) => 4,
            PointLabel::Stability(Stability::UnstableParametric) => 5,
            PointLabel::NoEquilibrium => 6,
        }
    }

    /// True for `stable` and `asymptotically_stable`.
    pub fn is_stable(&self) -> bool {
        matches!(
            self,
            PointLabel::Stability(Stability::Stable | Stability::AsymptoticallyStable)
        )
    }

    /// True for the unstable labels.
    pub fn is_unstable(&self) -> bool {
        matches!(
            self,
            PointLabel::Stability(
                Stability::UnstableFlutter
                    | Stability::UnstableDivergent
                    | Stability::UnstableParametric
            )
        )
    }
}

/// The linearised matrices at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrices {
    /// M.
    pub m: DMatrix<f64>,
    /// C.
    pub c: DMatrix<f64>,
    /// K.
    pub k: DMatrix<f64>,
}

/// The label of a linearisation (§3.3): the one per-point classification
/// of the studies. M singular or the eigenvalues not computable:
/// `undetermined`.
pub fn classify(matrices: &Matrices) -> PointLabel {
    match state_spectrum(&matrices.m, &matrices.c, &matrices.k) {
        Ok((values, defective)) => PointLabel::Stability(classify_stability(&values, defective)),
        Err(_) => PointLabel::Stability(Stability::Undetermined),
    }
}

/// The label and the modes of a linearisation, as `analyze` gives them.
pub fn classify_with_modes(matrices: &Matrices, names: &[String]) -> (PointLabel, Vec<Mode>) {
    let Ok(eigen) = state_eigen(&matrices.m, &matrices.c, &matrices.k) else {
        return (PointLabel::Stability(Stability::Undetermined), Vec::new());
    };
    let label = PointLabel::Stability(classify_stability(&eigen.values, eigen.defective_imaginary));
    match modal_analysis(&matrices.m, &matrices.c, &matrices.k, names, &eigen) {
        Ok((_, _, modes)) => (label, modes),
        Err(_) => (PointLabel::Stability(Stability::Undetermined), Vec::new()),
    }
}

/// Per-thread scratch space of the compiled tapes.
pub struct Workspace {
    residual: Vec<f64>,
    jacobian: Vec<f64>,
    matrices: Vec<f64>,
    inputs: Vec<f64>,
    /// The last M, C, K evaluated and the tape inputs they belong to: the
    /// label of a followed point reuses those of its equilibrium test.
    last: Option<Matrices>,
    last_inputs: Vec<f64>,
    /// The tape's M, C, K entries (row-major, one after another).
    matrix_values: Vec<f64>,
}

/// The model derived once and compiled for many parameter sets.
pub struct Study {
    model: Model,
    names: Vec<String>,
    n: usize,
    residual: Tape,
    jacobian: Tape,
    matrices: Tape,
    /// Parameter values then constant-let values (SI): the base inputs.
    base: Vec<f64>,
    /// The symbols of the parameters then of the constant lets (the tape
    /// inputs after the coordinates).
    symbols: Vec<SymId>,
    /// The derivation (for the symbolic conditions of `map`).
    derived: Derived,
    /// Its symbolic linearisation.
    lin: Linearization,
    /// True when the model has constant lets (recomputed per point).
    has_lets: bool,
}

/// A parameter set: every parameter's and constant let's value, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSet(pub Vec<f64>);

impl Study {
    /// Derives `model` and compiles its linearisation.
    pub fn new(model: &Model) -> Result<Study, StudyError> {
        let mut derived = derive(model)?;
        let lin = derived.linearize();
        let q: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        let mut symbols: Vec<SymId> = derived.params.clone();
        symbols.extend(derived.lets.iter().flatten().copied());
        let mut inputs = q.clone();
        inputs.extend(&symbols);
        let err = |e: crate::symbolic::UnboundSymbol| MechanicsError::EquilibriumDependsOn {
            symbol: e.0,
        };
        let residual = Tape::compile(&derived.store, &lin.residual, &inputs).map_err(err)?;
        let jacobian = Tape::compile(&derived.store, &lin.jacobian, &inputs).map_err(err)?;
        let mut all: Vec<Id> = lin.mass.clone();
        all.extend_from_slice(&lin.damping);
        all.extend_from_slice(&lin.stiffness);
        let matrices = Tape::compile(&derived.store, &all, &inputs).map_err(err)?;
        let mut base: Vec<f64> = model.params.iter().map(|p| p.value).collect();
        base.extend(
            model
                .lets
                .iter()
                .filter(|l| l.constant)
                .map(|l| l.value.unwrap_or(f64::NAN)),
        );
        Ok(Study {
            names: model.coords.iter().map(|c| c.name.clone()).collect(),
            n: q.len(),
            has_lets: model.lets.iter().any(|l| l.constant),
            model: model.clone(),
            residual,
            jacobian,
            matrices,
            base,
            symbols,
            derived,
            lin,
        })
    }

    /// The checked model the study was derived from.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The derivation.
    pub fn derived(&self) -> &Derived {
        &self.derived
    }

    /// The symbolic linearisation (residual, M, C, K).
    pub fn linearization(&self) -> &Linearization {
        &self.lin
    }

    /// The coordinates' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The number of coordinates.
    pub fn coordinates(&self) -> usize {
        self.n
    }

    /// The tape inputs after the coordinates: the parameters' symbols, then
    /// the constant lets'.
    pub fn symbols(&self) -> &[SymId] {
        &self.symbols
    }

    /// The index of a parameter by name, with a did-you-mean.
    pub fn parameter_index(&self, name: &str) -> Result<usize, StudyError> {
        self.model
            .params
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = self.model.params.iter().map(|p| p.name.as_str()).collect();
                let hint = crate::diagnostics::suggest(name, names.iter().copied())
                    .map(|s| format!("; did you mean '{s}'?"))
                    .unwrap_or_default();
                StudyError::NotAParameter {
                    name: name.to_string(),
                    hint,
                }
            })
    }

    /// A fresh workspace for one thread.
    pub fn workspace(&self) -> Workspace {
        Workspace {
            residual: self.residual.scratch(),
            jacobian: self.jacobian.scratch(),
            matrices: self.matrices.scratch(),
            inputs: vec![0.0; self.n + self.base.len()],
            last: None,
            last_inputs: Vec::new(),
            matrix_values: Vec::new(),
        }
    }

    /// The parameter set with the given parameters (index, SI value)
    /// changed and the constant lets recomputed from them.
    pub fn parameters(&self, changes: &[(usize, f64)]) -> ParameterSet {
        let mut values = self.base.clone();
        for &(index, value) in changes {
            if let Some(slot) = values.get_mut(index) {
                *slot = value;
            }
        }
        if self.has_lets && !changes.is_empty() {
            let mut model = Model {
                title: None,
                params: self.model.params.clone(),
                lets: self.model.lets.clone(),
                coords: Vec::new(),
                kinetic: Vec::new(),
                potential: Vec::new(),
                dissipation: Vec::new(),
                forces: Vec::new(),
                constraints: Vec::new(),
                init: None,
                warnings: Vec::new(),
            };
            for (param, value) in model.params.iter_mut().zip(&values) {
                param.value = *value;
            }
            let count = model.params.len();
            let mut slot = count;
            for i in 0..model.lets.len() {
                let Some(item) = model.lets.get(i) else {
                    continue;
                };
                if !item.constant {
                    continue;
                }
                let value = eval_constant(&model, &item.expr);
                if let Some(l) = model.lets.get_mut(i) {
                    l.value = value;
                }
                if let Some(v) = values.get_mut(slot) {
                    *v = value.unwrap_or(f64::NAN);
                }
                slot += 1;
            }
        }
        ParameterSet(values)
    }

    fn load(&self, ws: &mut Workspace, q: &[f64], set: &ParameterSet) {
        ws.inputs.clear();
        ws.inputs.extend_from_slice(q);
        ws.inputs.extend_from_slice(&set.0);
    }

    /// g(q) at the parameter set; false where not finite.
    fn residual(&self, ws: &mut Workspace, q: &[f64], set: &ParameterSet, out: &mut [f64]) -> bool {
        self.load(ws, q, set);
        self.residual.eval(&ws.inputs, &mut ws.residual, out);
        out.iter().all(|v| v.is_finite())
    }

    /// ∂g/∂q row-major.
    fn jacobian(&self, ws: &mut Workspace, q: &[f64], set: &ParameterSet, out: &mut [f64]) -> bool {
        self.load(ws, q, set);
        self.jacobian.eval(&ws.inputs, &mut ws.jacobian, out);
        out.iter().all(|v| v.is_finite())
    }

    /// M, C, K at (q, set), or `None` where an entry is not finite.
    pub fn matrices(&self, ws: &mut Workspace, q: &[f64], set: &ParameterSet) -> Option<Matrices> {
        self.matrices_at(ws, q, set).cloned()
    }

    /// [`Study::matrices`] kept in the workspace: evaluated again only at
    /// other tape inputs (the same inputs, bit for bit, give the same bits).
    fn matrices_at<'w>(
        &self,
        ws: &'w mut Workspace,
        q: &[f64],
        set: &ParameterSet,
    ) -> Option<&'w Matrices> {
        let n = self.n;
        self.load(ws, q, set);
        let same = ws.last_inputs.len() == ws.inputs.len()
            && ws
                .last_inputs
                .iter()
                .zip(&ws.inputs)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            // The previous matrices' storage is refilled (a map evaluates
            // M, C, K thousands of times): no allocation per point.
            let previous = ws.last.take();
            ws.last_inputs.clear();
            let out = &mut ws.matrix_values;
            out.clear();
            out.resize(3 * n * n, 0.0);
            // As `analyze` evaluates them: terms that cancel are exactly 0.
            self.matrices
                .eval_cancelling(&ws.inputs, &mut ws.matrices, out);
            if out.iter().all(|v| v.is_finite()) {
                let blocks = [
                    out.get(..n * n)?,
                    out.get(n * n..2 * n * n)?,
                    out.get(2 * n * n..)?,
                ];
                ws.last = Some(match previous {
                    Some(mut matrices) if matrices.m.shape() == (n, n) => {
                        for (matrix, values) in [&mut matrices.m, &mut matrices.c, &mut matrices.k]
                            .into_iter()
                            .zip(blocks)
                        {
                            fill_row_major(matrix, values);
                        }
                        matrices
                    }
                    _ => Matrices {
                        m: DMatrix::from_row_slice(n, n, blocks[0]),
                        c: DMatrix::from_row_slice(n, n, blocks[1]),
                        k: DMatrix::from_row_slice(n, n, blocks[2]),
                    },
                });
            }
            ws.last_inputs.clone_from(&ws.inputs);
        }
        ws.last.as_ref()
    }

    /// Every equilibrium in the coordinates' ranges at the parameter set
    /// (the budgeted search of `analyze`).
    pub fn equilibria(&self, ws: &mut Workspace, set: &ParameterSet) -> EquilibriumSearch {
        let ranges: Vec<(f64, f64)> = self.model.coords.iter().map(|c| c.range).collect();
        let cell = std::cell::RefCell::new(ws);
        let mut residual = |q: &[f64], out: &mut [f64]| {
            let mut ws = cell.borrow_mut();
            self.residual(&mut ws, q, set, out)
        };
        let mut jacobian = |q: &[f64], out: &mut [f64]| {
            let mut ws = cell.borrow_mut();
            self.jacobian(&mut ws, q, set, out)
        };
        find_equilibria(&ranges, &mut residual, &mut jacobian, DEFAULT_BUDGET)
    }

    /// How far a followed equilibrium may move between neighbouring
    /// parameter sets before the full search decides: 5 % of the diagonal
    /// of the coordinates' ranges.
    pub fn reach(&self) -> f64 {
        let diagonal = self
            .model
            .coords
            .iter()
            .map(|c| (c.range.1 - c.range.0).powi(2))
            .sum::<f64>()
            .sqrt();
        0.05 * diagonal.max(1e-9)
    }

    /// The equilibrium nearest `at` at the parameter set, by the full search.
    pub fn nearest_equilibrium(
        &self,
        ws: &mut Workspace,
        set: &ParameterSet,
        at: &[f64],
    ) -> Option<Vec<f64>> {
        let distance = super::sweep::branches::distance;
        self.equilibria(ws, set)
            .points
            .into_iter()
            .min_by(|x, y| distance(x, at).total_cmp(&distance(y, at)))
    }

    /// True when the forces balance at q (the tolerance of `analyze`).
    fn balanced(&self, ws: &mut Workspace, q: &[f64], set: &ParameterSet) -> bool {
        let mut g = vec![0.0; self.n];
        self.residual_balanced(ws, q, set, &mut g) == Some(true)
    }

    /// g(q) into `g` and whether the forces balance at q; `None` where g
    /// is not finite.
    fn residual_balanced(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        set: &ParameterSet,
        g: &mut [f64],
    ) -> Option<bool> {
        if !self.residual(ws, q, set, g) {
            return None;
        }
        let Some(matrices) = self.matrices_at(ws, q, set) else {
            return Some(false);
        };
        let scale = 1.0 + matrices.k.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        Some(g.iter().all(|v| v.abs() <= EQUILIBRIUM_TOLERANCE * scale))
    }

    fn in_range(&self, q: &[f64]) -> bool {
        self.model.coords.iter().zip(q).all(|(c, &v)| {
            let (lo, hi) = c.range;
            let slack = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
            v >= lo - slack && v <= hi + slack
        })
    }

    /// The equilibrium of the branch through `from`: Newton's method from
    /// there, kept when it converges inside the ranges within `reach` of
    /// `from`; else the nearest equilibrium the full search finds. `None`
    /// where there is none. The flag is true where the equilibria are not
    /// isolated (the label is then `undetermined`).
    pub fn follow(
        &self,
        ws: &mut Workspace,
        set: &ParameterSet,
        from: &[f64],
        reach: f64,
    ) -> Option<(Vec<f64>, bool)> {
        if let Some(q) = self.newton(ws, set, from)
            && super::sweep::branches::distance(&q, from) <= reach
        {
            return Some((q, false));
        }
        let search = self.equilibria(ws, set);
        let nearest = search
            .points
            .iter()
            .map(|p| (super::sweep::branches::distance(p, from), p))
            .filter(|(d, _)| d.is_finite())
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, p)| p.clone())?;
        Some((nearest, search.not_isolated))
    }

    /// Newton's method on g(q) = 0 from `start`; `None` where it does not
    /// converge to a balanced point inside the ranges.
    fn newton(&self, ws: &mut Workspace, set: &ParameterSet, start: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        let mut q = start.to_vec();
        let mut g = vec![0.0; n];
        let mut j = vec![0.0; n * n];
        for _ in 0..MAX_FOLLOW_STEPS {
            // g(q) is evaluated once per step: the test and the step share it.
            let balanced = self.residual_balanced(ws, &q, set, &mut g);
            if balanced == Some(true) {
                // One more step polishes a point that is only just balanced.
                if g.iter().all(|v| *v == 0.0) {
                    return self.in_range(&q).then_some(q);
                }
                if self.jacobian(ws, &q, set, &mut j)
                    && let Some(step) = DMatrix::from_row_slice(n, n, &j)
                        .lu()
                        .solve(&nalgebra::DVector::from_column_slice(&g))
                {
                    let polished: Vec<f64> =
                        q.iter().zip(step.iter()).map(|(a, d)| a - d).collect();
                    if polished.iter().all(|v| v.is_finite()) && self.balanced(ws, &polished, set) {
                        q = polished;
                    }
                }
                return self.in_range(&q).then_some(q);
            }
            if balanced.is_none() || !self.jacobian(ws, &q, set, &mut j) {
                return None;
            }
            let step = DMatrix::from_row_slice(n, n, &j)
                .lu()
                .solve(&nalgebra::DVector::from_column_slice(&g))?;
            for (a, d) in q.iter_mut().zip(step.iter()) {
                *a -= d;
            }
            if q.iter().any(|v| !v.is_finite()) {
                return None;
            }
        }
        None
    }

    /// The label at the branch point `q` of `set`: [`classify`] of the
    /// linearisation there (`undetermined` where the equilibria are not
    /// isolated).
    pub fn label_at(
        &self,
        ws: &mut Workspace,
        set: &ParameterSet,
        q: &[f64],
        not_isolated: bool,
    ) -> PointLabel {
        if not_isolated {
            return PointLabel::Stability(Stability::Undetermined);
        }
        match self.matrices_at(ws, q, set) {
            Some(matrices) => classify(matrices),
            None => PointLabel::NoEquilibrium,
        }
    }

    /// The parameters of a symbol-free default: the model's own values.
    pub fn base(&self) -> ParameterSet {
        ParameterSet(self.base.clone())
    }
}

/// Overwrites the square `matrix` with `values` given row by row (as
/// `DMatrix::from_row_slice` reads them).
fn fill_row_major(matrix: &mut DMatrix<f64>, values: &[f64]) {
    let columns = matrix.ncols();
    for (index, &value) in values.iter().enumerate() {
        if let Some(entry) = matrix.get_mut((index / columns.max(1), index % columns.max(1))) {
            *entry = value;
        }
    }
}
