//! What an exported file holds, in the language-neutral form the code
//! generators print: the parameters and derived constants (with their
//! definitions in the store), the coordinates, the mass-matrix form
//! M(q) q'' = f(q, q', t), T and V, the initial state, and M, C, K at each
//! equilibrium found at the default parameter values. It derives the model
//! and searches its equilibria, so it is a stage of the analysis; the
//! `vib` crate's exporters only spell it in C, Python or Rust.

use crate::analysis::driver::Linearized;
use crate::analysis::driver::search_notes;
use crate::mechanics::{MechanicsError, derive};
use crate::model::{BinOp, Expr, ExprKind, Model};
use crate::symbolic::{Id, Num, Store, SymId};
use crate::units::describe;

/// Why the plan of an exported file could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The model could not be derived.
    #[error("{0}")]
    Derive(#[from] MechanicsError),
    /// A derived constant is nested deeper than the exporter recurses.
    #[error("a derived constant is nested more than {limit} levels deep")]
    TooDeep {
        /// The deepest nesting exported.
        limit: usize,
    },
    /// A derived constant's definition broke the checked model's invariants
    /// (it names no constant, or depends on the state): a bug in vib.
    #[error("internal error: a derived constant {what}")]
    BadConstant {
        /// What is wrong with it.
        what: &'static str,
    },
}

/// A parameter.
#[derive(Debug, Clone)]
pub struct ParamEntry {
    /// The name in the model.
    pub name: String,
    /// Its symbol.
    pub symbol: SymId,
    /// The value in SI.
    pub value: f64,
    /// The SI unit (`N/m`, `kg`, `dimensionless`).
    pub si_unit: String,
    /// `49.2 g` where the declaration's unit is not the SI one.
    pub declared: Option<String>,
}

/// A derived constant (`let` without coordinates).
#[derive(Debug, Clone)]
pub struct LetEntry {
    /// The name in the model.
    pub name: String,
    /// Its symbol.
    pub symbol: SymId,
    /// Its definition in the parameters and earlier constants.
    pub definition: Id,
    /// The SI unit.
    pub si_unit: String,
}

/// A coordinate.
#[derive(Debug, Clone)]
pub struct CoordEntry {
    /// The name in the model.
    pub name: String,
    /// q
    pub position: SymId,
    /// q'
    pub velocity: SymId,
    /// The SI unit (`m`, `rad`, empty).
    pub si_unit: String,
}

/// M, C and K at one equilibrium, at the default parameter values.
#[derive(Debug, Clone)]
pub struct EquilibriumEntry {
    /// The point, in SI, in coordinate order.
    pub point: Vec<f64>,
    /// M, row-major.
    pub mass: Vec<f64>,
    /// C, row-major.
    pub damping: Vec<f64>,
    /// K, row-major.
    pub stiffness: Vec<f64>,
}

/// Everything an exported file holds.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The model file's name as given (`<stdin>` for standard input).
    pub source_name: String,
    /// The model's title.
    pub title: Option<String>,
    /// The store holding every expression below.
    pub store: Store,
    /// Parameters, in declaration order.
    pub params: Vec<ParamEntry>,
    /// Derived constants, in declaration order.
    pub lets: Vec<LetEntry>,
    /// Coordinates, in declaration order.
    pub coords: Vec<CoordEntry>,
    /// M(q), row-major n×n.
    pub mass: Vec<Id>,
    /// f(q, q', t).
    pub force: Vec<Id>,
    /// T
    pub kinetic: Id,
    /// V
    pub potential: Id,
    /// The initial state [q…, q'…] in SI.
    pub initial: Vec<f64>,
    /// The equilibria with their linearisation.
    pub equilibria: Vec<EquilibriumEntry>,
    /// What the reader should know about the equilibria.
    pub equilibrium_notes: Vec<String>,
    /// The equations of motion as printed by `vib eom`.
    pub equations: Vec<String>,
    /// The time symbol, if the model uses `t`.
    pub time: Option<SymId>,
    /// The constraints (spec §3.8); empty for most models.
    pub constraints: ConstraintEntries,
}

/// What `rhs` needs of a model's constraints: q'' and λ from
/// [[M, Φ_qᵀ], [Φ_q, 0]] [q''; λ] = [f; γ].
#[derive(Debug, Clone, Default)]
pub struct ConstraintEntries {
    /// The constraints' names.
    pub names: Vec<String>,
    /// Φ_q, row-major m×n.
    pub gradient: Vec<Id>,
    /// γ = −(d/dt Φ_q) q' − Φ_tt − 2 Φ_qt q', m entries.
    pub bias: Vec<Id>,
    /// Each constraint as printed, `Φ = 0`.
    pub equations: Vec<String>,
}

impl ConstraintEntries {
    /// The number of constraints m.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True without constraints.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

impl Plan {
    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.coords.len()
    }

    /// True when T or V depends on time.
    pub fn energies_depend_on_time(&self) -> bool {
        self.time.is_some_and(|t| {
            self.store.depends_on(self.kinetic, t) || self.store.depends_on(self.potential, t)
        })
    }
}

/// Nesting deeper than this in a derived constant's definition is refused.
const MAX_DEPTH: usize = 2_000;

/// A derived constant's definition in the store, over the symbols of the
/// parameters and of the earlier constants.
fn constant_definition(
    store: &mut Store,
    e: &Expr,
    params: &[SymId],
    lets: &[Option<SymId>],
    depth: usize,
) -> Result<Id, PlanError> {
    if depth > MAX_DEPTH {
        return Err(PlanError::TooDeep { limit: MAX_DEPTH });
    }
    let d = depth + 1;
    let missing = || PlanError::BadConstant {
        what: "refers to no constant",
    };
    Ok(match &e.kind {
        ExprKind::Number(n) => match n.exact {
            Some(r) => store.rational(r.num(), r.den()),
            None => store.num(Num::Float(n.value)),
        },
        ExprKind::Param(i) => store.sym(*params.get(*i).ok_or_else(missing)?),
        ExprKind::Let(i) => store.sym(lets.get(*i).copied().flatten().ok_or_else(missing)?),
        ExprKind::Pi => store.pi(),
        ExprKind::Neg(a) => {
            let a = constant_definition(store, a, params, lets, d)?;
            store.neg(a)
        }
        ExprKind::Binary(op, a, b) => {
            let a = constant_definition(store, a, params, lets, d)?;
            let b = constant_definition(store, b, params, lets, d)?;
            match op {
                BinOp::Add => store.add2(a, b),
                BinOp::Sub => store.sub(a, b),
                BinOp::Mul => store.mul2(a, b),
                BinOp::Div => store.div(a, b),
                BinOp::Pow => store.pow(a, b),
            }
        }
        ExprKind::Call(f, a) => {
            let a = constant_definition(store, a, params, lets, d)?;
            match f.elementary() {
                Some(f) => store.call(f, a),
                None => store.sqrt(a),
            }
        }
        ExprKind::LetRate(_) | ExprKind::Coord(_) | ExprKind::Velocity(_) | ExprKind::Time => {
            return Err(PlanError::BadConstant {
                what: "depends on the state",
            });
        }
    })
}

/// A unit for comments: the SI name, empty for none.
fn si_unit(dimension: crate::units::Dimension) -> String {
    if dimension.is_dimensionless() {
        String::new()
    } else {
        describe(dimension)
    }
}

/// Derives the model and gathers what an exported file holds.
pub fn plan(model: &Model, source_name: &str) -> Result<Plan, PlanError> {
    let mut derived = derive(model)?;
    let n = model.coords.len();
    // Equilibria and their M, C, K at the default parameter values; a model
    // whose equilibrium conditions cannot be formed is exported without them.
    let mut equilibrium_notes = Vec::new();
    let mut equilibria = Vec::new();
    if !model.constraints.is_empty() {
        // On the constraints: the equilibria of §3.8 with K + Σ λ ∇²Φ.
        match crate::analysis::constrained::analyze_constrained(model, &mut derived, &[]) {
            Ok(analysis) => {
                equilibrium_notes.push(
                    "with constraints, K holds the multipliers' curvature Σ λ ∇²Φ; the \
                     linearisation is the reduced one on the constraints (vib analyze)"
                        .to_string(),
                );
                for e in &analysis.equilibria {
                    let flat = |rows: &[Vec<f64>]| rows.iter().flatten().map(|x| x + 0.0).collect();
                    equilibria.push(EquilibriumEntry {
                        point: e.values.iter().map(|x| x + 0.0).collect(),
                        mass: flat(&e.mass_matrix),
                        damping: flat(&e.damping_matrix),
                        stiffness: flat(&e.stiffness_matrix),
                    });
                }
            }
            Err(e) => equilibrium_notes.push(format!("no equilibria are given: {e}")),
        }
    } else {
        match Linearized::new(&mut derived) {
            Ok(mut lin) => {
                let search = lin.search_equilibria(model);
                equilibrium_notes
                    .extend(search_notes(&search, false).iter().map(ToString::to_string));
                if lin.time_terms.any() {
                    equilibrium_notes.push(
                        "terms that depend on t are left out of the equilibria and of M, C, K"
                            .to_string(),
                    );
                }
                for point in &search.points {
                    let (m, c, k) = lin.matrices(point);
                    let rows = |a: &nalgebra::DMatrix<f64>| -> Vec<f64> {
                        (0..n)
                            .flat_map(|i| (0..n).map(move |j| (i, j)))
                            .map(|(i, j)| a[(i, j)] + 0.0)
                            .collect()
                    };
                    equilibria.push(EquilibriumEntry {
                        point: point.iter().map(|x| x + 0.0).collect(),
                        mass: rows(&m),
                        damping: rows(&c),
                        stiffness: rows(&k),
                    });
                }
            }
            Err(e) => equilibrium_notes.push(format!("no equilibria are given: {e}")),
        }
    }
    let mut equations = derived.equation_texts();
    for (name, text) in derived
        .constraints
        .names
        .iter()
        .zip(derived.constraint_texts())
    {
        equations.push(format!("{text}   (constraint {name}, held by λ_{name})"));
    }
    let constraints = ConstraintEntries {
        names: derived.constraints.names.clone(),
        gradient: derived.constraints.gradient.clone(),
        bias: derived.constraints.bias.clone(),
        equations: derived.constraint_texts(),
    };
    let mut store = derived.store;
    let mass: Vec<Id> = derived
        .mass_form
        .mass
        .iter()
        .map(|&m| store.collect_motion(m))
        .collect();
    let force: Vec<Id> = derived
        .mass_form
        .rhs
        .iter()
        .map(|&f| store.collect_motion(f))
        .collect();
    let kinetic = store.collect_motion(derived.energies.kinetic);
    let potential = store.collect_motion(derived.energies.potential);
    let params = model
        .params
        .iter()
        .zip(&derived.params)
        .map(|(p, &symbol)| ParamEntry {
            name: p.name.clone(),
            symbol,
            value: p.value,
            si_unit: si_unit(p.dimension),
            declared: (!p.unit.is_empty() && p.unit_scale != 1.0)
                .then(|| format!("{} {}", p.value / p.unit_scale, p.unit)),
        })
        .collect();
    let mut lets = Vec::new();
    for (l, symbol) in model.lets.iter().zip(&derived.lets) {
        if let Some(symbol) = symbol {
            let definition =
                constant_definition(&mut store, &l.expr, &derived.params, &derived.lets, 0)?;
            lets.push(LetEntry {
                name: l.name.clone(),
                symbol: *symbol,
                definition,
                si_unit: si_unit(l.dimension),
            });
        }
    }
    let coords = model
        .coords
        .iter()
        .zip(&derived.coordinates)
        .map(|(c, s)| CoordEntry {
            name: c.name.clone(),
            position: s[0],
            velocity: s[1],
            si_unit: c.si_unit.clone(),
        })
        .collect();
    let mut initial = vec![0.0; 2 * n];
    if let Some(init) = &model.init {
        for (i, v) in init.iter().enumerate().take(n) {
            initial[i] = v.position;
            initial[n + i] = v.velocity;
        }
    }
    Ok(Plan {
        source_name: source_name.to_string(),
        title: model.title.clone(),
        time: store.time_if_used(),
        store,
        params,
        lets,
        coords,
        mass,
        force,
        kinetic,
        potential,
        initial,
        equilibria,
        equilibrium_notes,
        equations,
        constraints,
    })
}
