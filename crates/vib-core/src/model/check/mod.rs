//! AST → checked [`Model`]: name resolution, constness, dimensions (spec §1).
//! Every error of the pass is collected. Numeric values that depend on the
//! parameters (constant lets, ranges, initial values) are left as
//! [`Deferred`] work so that `--set` overrides apply before they are computed.
//!
//! The pass by concept: [`statements`] (one method per statement kind),
//! [`lower`] (expressions: dimensions, dependencies, exact values),
//! [`names`] (diagnostics for unknown or misused names), [`deps`] (what an
//! expression depends on), [`chain`] (sums and products as shallow trees),
//! [`literal`] (number literals; exact values are [`crate::rational::Ratio`]), [`finalize`] (the values computed after
//! the overrides), [`unit`] (written units resolved to SI).

mod chain;
mod deps;
mod finalize;
mod hertz;
mod infer;
mod literal;
mod lower;
mod names;
mod statements;
pub(crate) mod unit;

use std::collections::BTreeSet;

use super::problem::{CheckProblem, Reserved};
use super::types::*;
use crate::rational::Ratio;
use crate::syntax::{KEYWORDS, ast};
use crate::units::{self, Dimension};
use deps::Deps;
use rustc_hash::FxHashMap as FxMap;

pub(crate) use finalize::{Deferred, finalize};

fn function(name: &str) -> Option<Func> {
    Func::from_name(name)
}

/// Why a name cannot be declared, if it is reserved.
fn reserved(name: &str) -> Option<Reserved> {
    if KEYWORDS.contains(&name) {
        Some(Reserved::Keyword)
    } else if function(name).is_some() {
        Some(Reserved::Function)
    } else if name == "t" {
        Some(Reserved::Time)
    } else if name == "pi" {
        Some(Reserved::Pi)
    } else {
        None
    }
}

#[derive(Debug, Clone, Copy)]
enum Symbol {
    Param(usize),
    Let(usize),
    Coord(usize),
    Constraint,
}

/// A lowered expression with what the checker knows about it.
#[derive(Debug, Clone)]
struct Lowered {
    expr: Expr,
    /// `None` when unknown because of an error already reported.
    dim: Option<Dimension>,
    deps: Deps,
    /// The exact rational value when it is made of numbers only.
    exact: Option<Ratio>,
    depth: usize,
}

struct LetInfo {
    deps: Deps,
    dim: Option<Dimension>,
}

struct Checker<'a> {
    source: &'a str,
    errors: Vec<CheckProblem>,
    model: Model,
    deferred: Deferred,
    /// Names borrow from the AST, which outlives the checker.
    scope: FxMap<&'a str, Symbol>,
    /// Every declaration in the file (first one per name), for "declared later".
    declarations: FxMap<&'a str, Span>,
    param_dims: Vec<Option<Dimension>>,
    lets: Vec<LetInfo>,
    coord_scales: Vec<f64>,
    /// False for a coordinate whose unit had an error.
    coord_dim_known: Vec<bool>,
    /// False when no unit with a dimension is written anywhere.
    dimensional: bool,
    kinetic_velocities: BTreeSet<usize>,
    kinetic_failed: bool,
    init_seen: FxMap<(usize, bool), Span>,
    title_span: Option<Span>,
    /// True once a `coord` statement was seen (even one with errors).
    coord_declared: bool,
}

/// Checks a parsed file. On success returns the model with params from the
/// source and the numeric work still to do.
pub(crate) fn check_file<'a>(
    source: &'a str,
    file: &ast::File<'a>,
) -> Result<(Model, Deferred), Vec<CheckProblem>> {
    let (model, deferred, errors) = check_file_collecting(source, file);
    if errors.is_empty() {
        Ok((model, deferred))
    } else {
        Err(errors)
    }
}

/// Checks a parsed file and keeps what it built whatever the errors: the
/// model (a statement with an error is left out or holds a placeholder),
/// the numeric work still to do, and the errors.
pub(crate) fn check_file_collecting<'a>(
    source: &'a str,
    file: &ast::File<'a>,
) -> (Model, Deferred, Vec<CheckProblem>) {
    // Sized up front: growing these one statement at a time reallocates
    // large blocks over and over in big files.
    let counts = StatementCounts::of(file);
    let names = counts.params + counts.lets + counts.coords;
    let mut checker = Checker {
        source,
        errors: Vec::new(),
        model: Model {
            title: None,
            params: Vec::with_capacity(counts.params),
            lets: Vec::with_capacity(counts.lets),
            coords: Vec::with_capacity(counts.coords),
            kinetic: Vec::with_capacity(counts.kinetic),
            potential: Vec::with_capacity(counts.potential),
            dissipation: Vec::with_capacity(counts.dissipation),
            forces: Vec::with_capacity(counts.forces),
            constraints: Vec::new(),
            init: None,
            warnings: Vec::new(),
        },
        deferred: Deferred::default(),
        scope: FxMap::with_capacity_and_hasher(names, Default::default()),
        declarations: FxMap::with_capacity_and_hasher(names, Default::default()),
        param_dims: Vec::with_capacity(counts.params),
        lets: Vec::with_capacity(counts.lets),
        coord_scales: Vec::with_capacity(counts.coords),
        coord_dim_known: Vec::with_capacity(counts.coords),
        dimensional: file_has_dimensioned_unit(file),
        kinetic_velocities: BTreeSet::new(),
        kinetic_failed: false,
        init_seen: FxMap::default(),
        title_span: None,
        coord_declared: false,
    };
    for statement in &file.statements {
        if let Some(name) = declared_name(statement) {
            checker.declarations.entry(name.text).or_insert(name.span);
        }
    }
    for statement in &file.statements {
        checker.statement(statement);
    }
    checker.finish_structure();
    checker.declaration_hints(file);
    let mut model = checker.model;
    if checker.errors.is_empty() {
        for warning in hertz::hertz_as_angular(&model) {
            model
                .warnings
                .push(crate::diagnostics::Diagnostic::from(&warning));
        }
    }
    (model, checker.deferred, checker.errors)
}

/// How many statements of each kind a file has.
#[derive(Default)]
struct StatementCounts {
    params: usize,
    lets: usize,
    coords: usize,
    kinetic: usize,
    potential: usize,
    dissipation: usize,
    forces: usize,
}

impl StatementCounts {
    fn of(file: &ast::File) -> StatementCounts {
        let mut counts = StatementCounts::default();
        for statement in &file.statements {
            let slot = match &statement.kind {
                ast::StatementKind::Param { .. } => &mut counts.params,
                ast::StatementKind::Let { .. } => &mut counts.lets,
                ast::StatementKind::Coord { .. } => &mut counts.coords,
                ast::StatementKind::Kinetic(_) => &mut counts.kinetic,
                ast::StatementKind::Potential(_) => &mut counts.potential,
                ast::StatementKind::Dissipation(_) => &mut counts.dissipation,
                ast::StatementKind::Force { .. } => &mut counts.forces,
                ast::StatementKind::Model { .. }
                | ast::StatementKind::Init(_)
                | ast::StatementKind::Constraint { .. } => continue,
            };
            *slot += 1;
        }
        counts
    }
}

fn declared_name<'s, 'a>(statement: &'s ast::Statement<'a>) -> Option<&'s ast::Name<'a>> {
    match &statement.kind {
        ast::StatementKind::Param { name, .. }
        | ast::StatementKind::Let { name, .. }
        | ast::StatementKind::Coord { name, .. }
        | ast::StatementKind::Constraint { name, .. } => Some(name),
        _ => None,
    }
}

fn file_has_dimensioned_unit(file: &ast::File) -> bool {
    let dimensioned = |unit: &Option<ast::Unit>| {
        unit.as_ref().is_some_and(|u| {
            u.factors.iter().any(|f| {
                units::lookup(f.name).is_none_or(|info| !info.dimension.is_dimensionless())
            })
        })
    };
    file.statements.iter().any(|s| match &s.kind {
        ast::StatementKind::Param { unit, .. } => dimensioned(unit),
        ast::StatementKind::Coord { unit, range, .. } => {
            dimensioned(unit)
                || range
                    .as_ref()
                    .is_some_and(|(lo, hi)| dimensioned(&lo.unit) || dimensioned(&hi.unit))
        }
        ast::StatementKind::Init(items) => items.iter().any(|i| dimensioned(&i.value.unit)),
        _ => false,
    })
}

impl<'a> Checker<'a> {
    fn coord_dim(&self, index: usize) -> Option<Dimension> {
        if self.coord_dim_known.get(index).copied().unwrap_or(false) {
            self.model.coords.get(index).map(|c| c.dimension)
        } else {
            None
        }
    }

    fn error(&mut self, problem: CheckProblem) {
        self.errors.push(problem);
    }

    /// Checks a name being declared; returns false when it cannot be used.
    fn declare(&mut self, name: &ast::Name<'a>) -> bool {
        if let Some(why) = reserved(name.text) {
            self.error(CheckProblem::ReservedWord {
                name: name.text.to_string(),
                why,
                span: name.span,
            });
            return false;
        }
        if self.scope.contains_key(name.text) {
            let first = self.declarations.get(name.text).copied();
            self.error(CheckProblem::DeclaredTwice {
                name: name.text.to_string(),
                span: name.span,
                first,
            });
            return false;
        }
        true
    }
}

fn placeholder(span: Span) -> Expr {
    Expr {
        kind: ExprKind::Number(Number {
            value: 0.0,
            exact: Some(Ratio::ZERO),
        }),
        span,
    }
}
