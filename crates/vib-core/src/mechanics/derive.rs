//! From a checked [`Model`] to symbolic energies and equations: parameters
//! and constant lets become constant symbols (printed by name), coordinate-
//! dependent lets are substituted, `y'` of such a let is its time derivative,
//! and Lagrange's equations are formed and simplified.

use super::lagrange::{Derivation, Energies, MassMatrixForm, lagrange_equations, mass_matrix_form};
use super::linearize::{Linearization, linearize};
use crate::model::{BinOp, Expr, ExprKind, Model};
use crate::symbolic::{Id, Num, Store, SymId};

/// Expressions deeper than this are refused (the checker already bounds
/// nesting; lets can stack further).
pub const MAX_DEPTH: usize = 2_000;

/// Why a model could not be turned into equations, or its equations into
/// numbers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechanicsError {
    /// An expression is nested deeper than derivation recurses.
    #[error("an expression is nested more than {limit} levels deep")]
    TooDeep {
        /// The deepest nesting derived.
        limit: usize,
    },
    /// A constant `let` has no finite value.
    #[error("the constant '{name}' has no finite value")]
    ConstantWithoutValue {
        /// The let's name.
        name: String,
    },
    /// An expression to be evaluated numerically still holds a symbol that
    /// has no number (a parameter override left unbound, say).
    #[error("cannot evaluate '{symbol}' numerically")]
    NotNumeric {
        /// The symbol's name.
        symbol: String,
    },
    /// The equilibrium conditions hold a symbol that has no number.
    #[error("the equilibrium conditions depend on '{symbol}'")]
    EquilibriumDependsOn {
        /// The symbol's name.
        symbol: String,
    },
    /// The checked model broke one of its own invariants (an index out of
    /// range): a bug in vib, reported instead of a panic.
    #[error("internal error: bad {what}")]
    Internal {
        /// Which index.
        what: &'static str,
    },
}

/// The symbolic form of a model.
#[derive(Debug, Clone)]
pub struct Derived {
    /// The expression store holding everything below.
    pub store: Store,
    /// `[q, q', q'']` per coordinate.
    pub coordinates: Vec<[SymId; 3]>,
    /// Symbol of each parameter.
    pub params: Vec<SymId>,
    /// Symbol of each constant let (None for coordinate-dependent ones).
    pub lets: Vec<Option<SymId>>,
    /// T, V, D and the forces, simplified.
    pub energies: Energies,
    /// Lagrange's equation of each coordinate, with the intermediate steps.
    pub derivations: Vec<Derivation>,
    /// The equations in their printed, collected form (each `= 0`).
    pub equations: Vec<Id>,
    /// M(q) q'' = f(q, q', t) (without the constraint forces); empty when
    /// derived by [`derive_equations`].
    pub mass_form: MassMatrixForm,
    /// The holonomic constraints (spec §3.8); empty for most models.
    pub constraints: super::constraints::Constraints,
}

struct Converter<'m> {
    model: &'m Model,
    params: Vec<SymId>,
    lets: Vec<Option<SymId>>,
    let_values: Vec<Option<Id>>,
    coordinates: Vec<[SymId; 3]>,
}

impl Converter<'_> {
    fn convert(&mut self, s: &mut Store, e: &Expr, depth: usize) -> Result<Id, MechanicsError> {
        if depth > MAX_DEPTH {
            return Err(MechanicsError::TooDeep { limit: MAX_DEPTH });
        }
        let d = depth + 1;
        Ok(match &e.kind {
            ExprKind::Number(n) => match n.exact {
                Some(r) => s.rational(r.num(), r.den()),
                None => s.num(Num::Float(n.value)),
            },
            ExprKind::Param(i) => s.sym(self.param(*i)?),
            ExprKind::Let(i) => self.let_value(s, *i, d)?,
            ExprKind::LetRate(i) => {
                let v = self.let_value(s, *i, d)?;
                s.time_derivative(v)
            }
            ExprKind::Coord(i) => s.sym(self.coordinate(*i)?[0]),
            ExprKind::Velocity(i) => s.sym(self.coordinate(*i)?[1]),
            ExprKind::Time => {
                let t = s.time();
                s.sym(t)
            }
            ExprKind::Pi => s.pi(),
            ExprKind::Neg(a) => {
                let a = self.convert(s, a, d)?;
                s.neg(a)
            }
            ExprKind::Binary(op, a, b) => {
                let a = self.convert(s, a, d)?;
                let b = self.convert(s, b, d)?;
                match op {
                    BinOp::Add => s.add2(a, b),
                    BinOp::Sub => s.sub(a, b),
                    BinOp::Mul => s.mul2(a, b),
                    BinOp::Div => s.div(a, b),
                    BinOp::Pow => s.pow(a, b),
                }
            }
            ExprKind::Call(f, a) => {
                let a = self.convert(s, a, d)?;
                match f.elementary() {
                    Some(f) => s.call(f, a),
                    None => s.sqrt(a),
                }
            }
        })
    }

    fn param(&self, i: usize) -> Result<SymId, MechanicsError> {
        self.params
            .get(i)
            .copied()
            .ok_or_else(|| internal("parameter index"))
    }

    fn coordinate(&self, i: usize) -> Result<[SymId; 3], MechanicsError> {
        self.coordinates
            .get(i)
            .copied()
            .ok_or_else(|| internal("coordinate index"))
    }

    fn let_value(&mut self, s: &mut Store, i: usize, depth: usize) -> Result<Id, MechanicsError> {
        if let Some(Some(sym)) = self.lets.get(i) {
            return Ok(s.sym(*sym));
        }
        if let Some(Some(v)) = self.let_values.get(i) {
            return Ok(*v);
        }
        let model = self.model;
        let definition = model.lets.get(i).ok_or_else(|| internal("let index"))?;
        let v = self.convert(s, &definition.expr, depth)?;
        if let Some(slot) = self.let_values.get_mut(i) {
            *slot = Some(v);
        }
        Ok(v)
    }
}

fn internal(what: &'static str) -> MechanicsError {
    MechanicsError::Internal { what }
}

/// Builds the symbolic energies of a model and derives its equations of
/// motion and their mass-matrix form.
pub fn derive(model: &Model) -> Result<Derived, MechanicsError> {
    derive_with(model, true)
}

/// [`derive`] without the mass-matrix form (`mass_form` is left empty, and
/// compiling the result is refused): what printing the equations, their
/// derivation and the energies reads (`vib eom`). Everything else is the
/// same nodes as [`derive`] gives.
pub fn derive_equations(model: &Model) -> Result<Derived, MechanicsError> {
    derive_with(model, false)
}

fn derive_with(model: &Model, with_mass_form: bool) -> Result<Derived, MechanicsError> {
    let mut s = Store::new();
    let params: Vec<SymId> = model
        .params
        .iter()
        .map(|p| s.constant(&p.name, p.value))
        .collect();
    let mut lets = Vec::with_capacity(model.lets.len());
    for l in &model.lets {
        if l.constant {
            let value = l
                .value
                .ok_or_else(|| MechanicsError::ConstantWithoutValue {
                    name: l.name.clone(),
                })?;
            lets.push(Some(s.constant(&l.name, value)));
        } else {
            lets.push(None);
        }
    }
    let coordinates: Vec<[SymId; 3]> = model.coords.iter().map(|c| s.coordinate(&c.name)).collect();
    let mut conv = Converter {
        model,
        params: params.clone(),
        lets: lets.clone(),
        let_values: vec![None; model.lets.len()],
        coordinates: coordinates.clone(),
    };
    let mut sum_of = |s: &mut Store, terms: &[crate::model::Term]| -> Result<Id, MechanicsError> {
        let ids = terms
            .iter()
            .map(|t| conv.convert(s, &t.expr, 0))
            .collect::<Result<Vec<_>, _>>()?;
        let total = s.add(&ids);
        Ok(s.simplify(total))
    };
    let kinetic = sum_of(&mut s, &model.kinetic)?;
    let potential = sum_of(&mut s, &model.potential)?;
    let dissipation = sum_of(&mut s, &model.dissipation)?;
    let mut forces = vec![s.zero(); coordinates.len()];
    for f in &model.forces {
        let e = conv.convert(&mut s, &f.expr, 0)?;
        let slot = forces
            .get_mut(f.coord)
            .ok_or_else(|| internal("force coordinate"))?;
        let sum = s.add2(*slot, e);
        *slot = sum;
    }
    let forces: Vec<Id> = forces.into_iter().map(|f| s.simplify(f)).collect();
    let energies = Energies {
        kinetic,
        potential,
        dissipation,
        forces,
    };
    let derivations = lagrange_equations(&mut s, &energies);
    let raw: Vec<Id> = derivations.iter().map(|d| d.equation).collect();
    // What follows expands only the new partials and right-hand sides.
    s.forget_expansions();
    let mut equations: Vec<Id> = raw.iter().map(|&e| s.collect_motion(e)).collect();
    let mass_form = if with_mass_form {
        mass_matrix_form(&mut s, &raw)
    } else {
        MassMatrixForm::default()
    };
    let phi = model
        .constraints
        .iter()
        .map(|c| conv.convert(&mut s, &c.expr, 0))
        .collect::<Result<Vec<_>, _>>()?;
    let names: Vec<String> = model.constraints.iter().map(|c| c.name.clone()).collect();
    let constraints = super::constraints::build(&mut s, &names, &phi, &raw);
    if !constraints.is_empty() {
        equations = constraints.equations.clone();
    }
    Ok(Derived {
        store: s,
        coordinates,
        params,
        lets,
        energies,
        derivations,
        equations,
        mass_form,
        constraints,
    })
}

impl Derived {
    /// The mass-matrix form, or the error that it was not derived
    /// ([`derive_equations`]).
    pub fn complete_mass_form(&self) -> Result<&MassMatrixForm, MechanicsError> {
        let n = self.coordinates.len();
        let form = &self.mass_form;
        if form.mass.len() == n * n && form.rhs.len() == n {
            Ok(form)
        } else {
            Err(internal("mass-matrix form (derived without it)"))
        }
    }

    /// The equations as printed text, `LHS = 0`.
    pub fn equation_texts(&self) -> Vec<String> {
        self.equations
            .iter()
            .map(|&e| format!("{} = 0", self.store.text(e)))
            .collect()
    }

    /// The equations in LaTeX.
    pub fn equation_latex(&self) -> Vec<String> {
        self.equations
            .iter()
            .map(|&e| format!("{} = 0", self.store.latex(e)))
            .collect()
    }

    /// The constraints as printed text, `Φ = 0` each (empty without any).
    pub fn constraint_texts(&self) -> Vec<String> {
        self.constraints
            .phi
            .iter()
            .map(|&p| format!("{} = 0", self.store.text(p)))
            .collect()
    }

    /// The symbolic equilibrium conditions and linearised matrices.
    pub fn linearize(&mut self) -> Linearization {
        let energies = self.energies.clone();
        let residuals: Vec<Id> = self.derivations.iter().map(|d| d.equation).collect();
        linearize(&mut self.store, &energies, &residuals)
    }

    /// A readable form of an energy for reports (collected like the equations).
    pub fn energy_text(&mut self, e: Id) -> String {
        let c = self.store.collect_motion(e);
        self.store.text(c)
    }
}

#[cfg(test)]
mod tests {
    use super::{derive, derive_equations};
    use crate::mechanics::CompiledSystem;
    use crate::model::check_source;

    /// The equations without the mass-matrix form print as the full
    /// derivation's do, and compiling them is refused (an error, no panic).
    #[test]
    fn equations_alone_print_alike_and_do_not_compile() {
        let source = "param m = 1 kg\nparam k = 4 N/m\nparam l = 1 m\nparam g = 9.81 m/s^2\n\
                      coord x m\ncoord q rad\n\
                      kinetic 1/2*m*(x'^2 + (x' + l*cos(q)*q')^2 + (l*sin(q)*q')^2)\n\
                      potential 1/2*k*x^2 - m*g*l*cos(q)\n";
        let model = check_source(source, &[]).expect("model checks");
        let mut full = derive(&model).expect("derives");
        let mut alone = derive_equations(&model).expect("derives");
        assert_eq!(alone.equation_texts(), full.equation_texts());
        let (t_full, t_alone) = (full.energies.kinetic, alone.energies.kinetic);
        assert_eq!(alone.energy_text(t_alone), full.energy_text(t_full));
        assert!(alone.mass_form.mass.is_empty() && alone.complete_mass_form().is_err());
        assert!(full.complete_mass_form().is_ok());
        assert!(CompiledSystem::new(&alone, &model).is_err());
        assert!(CompiledSystem::new(&full, &model).is_ok());
    }
}
