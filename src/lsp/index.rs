//! Every name in a parsed file, where it is and what it is: declarations
//! (param, let, coord), uses, velocities, function names, unit names and
//! the built-ins `t` and `pi`. Hover, definition, references, completion
//! and symbols all read this one list. A new statement kind is one arm of
//! [`Index::statement`].

use std::collections::HashMap;

use crate::span::Span;
use crate::syntax::ast::{Expr, ExprKind, File, Quantity, Statement, StatementKind, Unit};

/// What a declaration declares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Declares {
    /// `param`
    Param,
    /// `let`
    Let,
    /// `coord`
    Coord,
    /// `constraint` (its multiplier λ_NAME)
    Constraint,
}

/// What a name at a place is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The name a statement declares.
    Declaration(Declares),
    /// A use of a declared name (or of an unknown one).
    Use,
    /// `x'`: a coordinate's velocity, or a let's rate (the span is the name's).
    Velocity,
    /// A function's name in a call.
    Function,
    /// A unit name in a written unit.
    Unit,
    /// `t` or `pi`.
    Builtin,
}

/// One name in the source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Occurrence<'src> {
    /// The name as written.
    pub text: &'src str,
    /// Where.
    pub span: Span,
    /// What it is.
    pub role: Role,
    /// Index of its statement in the file.
    pub statement: usize,
}

/// The names of a file in source order.
#[derive(Debug, Clone, Default)]
pub struct Index<'src> {
    /// Every occurrence, in source order.
    pub occurrences: Vec<Occurrence<'src>>,
    /// Every written unit (for hovers of the whole unit).
    pub units: Vec<Span>,
    /// The first declaration of each name (an index into `occurrences`).
    first_declaration: HashMap<&'src str, usize>,
}

impl<'src> Index<'src> {
    /// The names of `file`.
    pub fn new(file: &File<'src>) -> Index<'src> {
        let mut index = Index::default();
        for (n, statement) in file.statements.iter().enumerate() {
            index.statement(n, statement);
        }
        index
            .occurrences
            .sort_by_key(|o| (o.span.start, o.span.end));
        for (n, occurrence) in index.occurrences.iter().enumerate() {
            if matches!(occurrence.role, Role::Declaration(_)) {
                index.first_declaration.entry(occurrence.text).or_insert(n);
            }
        }
        index
    }

    fn push(&mut self, statement: usize, text: &'src str, span: Span, role: Role) {
        self.occurrences.push(Occurrence {
            text,
            span,
            role,
            statement,
        });
    }

    fn statement(&mut self, n: usize, statement: &Statement<'src>) {
        match &statement.kind {
            StatementKind::Model { .. } => {}
            StatementKind::Param { name, unit, .. } => {
                self.push(n, name.text, name.span, Role::Declaration(Declares::Param));
                self.unit(n, unit.as_ref());
            }
            StatementKind::Let { name, expr } => {
                self.push(n, name.text, name.span, Role::Declaration(Declares::Let));
                self.expr(n, expr);
            }
            StatementKind::Coord { name, unit, range } => {
                self.push(n, name.text, name.span, Role::Declaration(Declares::Coord));
                self.unit(n, unit.as_ref());
                if let Some((lo, hi)) = range {
                    self.quantity(n, lo);
                    self.quantity(n, hi);
                }
            }
            StatementKind::Kinetic(expr)
            | StatementKind::Potential(expr)
            | StatementKind::Dissipation(expr) => self.expr(n, expr),
            StatementKind::Force { coord, expr } => {
                self.push(n, coord.text, coord.span, Role::Use);
                self.expr(n, expr);
            }
            StatementKind::Constraint { name, lhs, rhs } => {
                self.push(
                    n,
                    name.text,
                    name.span,
                    Role::Declaration(Declares::Constraint),
                );
                self.expr(n, lhs);
                self.expr(n, rhs);
            }
            StatementKind::Init(items) => {
                for item in items {
                    let role = if item.velocity {
                        Role::Velocity
                    } else {
                        Role::Use
                    };
                    self.push(n, item.name.text, item.name.span, role);
                    self.quantity(n, &item.value);
                }
            }
        }
    }

    fn quantity(&mut self, n: usize, quantity: &Quantity<'src>) {
        self.expr(n, &quantity.expr);
        self.unit(n, quantity.unit.as_ref());
    }

    fn unit(&mut self, n: usize, unit: Option<&Unit<'src>>) {
        let Some(unit) = unit else {
            return;
        };
        self.units.push(unit.span);
        for factor in &unit.factors {
            self.push(n, factor.name, factor.span, Role::Unit);
        }
    }

    /// The names of an expression, walked with a stack of its own.
    fn expr(&mut self, n: usize, expr: &Expr<'src>) {
        let mut pending = vec![expr];
        while let Some(expr) = pending.pop() {
            match &expr.kind {
                ExprKind::Number(_) => {}
                ExprKind::Ident(name) => {
                    let role = if matches!(*name, "t" | "pi") {
                        Role::Builtin
                    } else {
                        Role::Use
                    };
                    self.push(n, name, expr.span, role);
                }
                ExprKind::Primed(name) => {
                    let span = Span {
                        start: expr.span.start,
                        end: expr.span.start + name.len(),
                    };
                    self.push(n, name, span, Role::Velocity);
                }
                ExprKind::Neg(operand) => pending.push(operand),
                ExprKind::Sum(first, rest) => {
                    pending.push(first);
                    pending.extend(rest.iter().map(|(_, e)| e));
                }
                ExprKind::Product(first, rest) => {
                    pending.push(first);
                    pending.extend(rest.iter().map(|(_, e)| e));
                }
                ExprKind::Pow(base, exponent) => {
                    pending.push(base);
                    pending.push(exponent);
                }
                ExprKind::Call(name, argument) => {
                    self.push(n, name.text, name.span, Role::Function);
                    pending.push(argument);
                }
            }
        }
    }

    /// The occurrence at a byte offset (a cursor just past a name counts).
    pub fn at(&self, offset: usize) -> Option<&Occurrence<'src>> {
        let inside = self
            .occurrences
            .iter()
            .find(|o| o.span.start <= offset && offset < o.span.end);
        inside.or_else(|| self.occurrences.iter().find(|o| o.span.end == offset))
    }

    /// The declaration a name refers to: the first one of that name.
    pub fn declaration(&self, name: &str) -> Option<&Occurrence<'src>> {
        self.first_declaration
            .get(name)
            .and_then(|&n| self.occurrences.get(n))
    }

    /// The declaration an occurrence refers to, if it names one.
    pub fn declaration_of(&self, occurrence: &Occurrence) -> Option<&Occurrence<'src>> {
        match occurrence.role {
            Role::Declaration(_) | Role::Use | Role::Velocity => self.declaration(occurrence.text),
            Role::Function | Role::Unit | Role::Builtin => None,
        }
    }

    /// Every occurrence that refers to the same declaration as `occurrence`.
    pub fn references(&self, declaration: &Occurrence) -> Vec<&Occurrence<'src>> {
        self.occurrences
            .iter()
            .filter(|o| {
                o.text == declaration.text
                    && matches!(o.role, Role::Declaration(_) | Role::Use | Role::Velocity)
                    && self
                        .declaration_of(o)
                        .is_some_and(|d| d.span == declaration.span)
            })
            .collect()
    }

    /// The units written in the file.
    pub fn unit_at(&self, offset: usize) -> Option<Span> {
        self.units
            .iter()
            .copied()
            .find(|s| s.start <= offset && offset <= s.end)
    }
}
