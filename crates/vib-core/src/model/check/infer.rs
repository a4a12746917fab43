//! The declaration an undeclared name needs (spec §4, "Hints"): where no
//! did-you-mean is plausible, the hint is `param NAME = … UNIT`, the unit
//! being the dimension the name's use implies — in a force on `x` (N),
//! `-c*x'` makes `c` N*s/m; in a potential (J), `1/2*k*x^2` makes `k` N/m.
//! Worked out once the whole file is read, from the statement's required
//! dimension down through sums, products, powers and function arguments.

use super::{Checker, Symbol};
use crate::model::problem::{CheckProblem, NameHint};
use crate::model::types::Span;
use crate::syntax::ast::{self, ExprKind, MulOp};
use crate::units::{self, Dimension};

/// How deep the search goes (the checker has bounded the AST already).
const MAX_DEPTH: usize = 256;

impl Checker<'_> {
    /// Gives each unknown name still without a hint the declaration it needs.
    pub(super) fn declaration_hints(&mut self, file: &ast::File) {
        let mut hints = Vec::new();
        for (index, error) in self.errors.iter().enumerate() {
            if let CheckProblem::UnknownName {
                name,
                span,
                hint: None,
            } = error
            {
                let unit = self
                    .dimension_of_use(file, *span)
                    .filter(|_| self.dimensional)
                    .filter(|d| !d.is_dimensionless())
                    .map(units::describe);
                hints.push((index, name.clone(), unit));
            }
        }
        for (index, name, unit) in hints {
            if let Some(CheckProblem::UnknownName { hint, .. }) = self.errors.get_mut(index) {
                *hint = Some(NameHint::Declare { name, unit });
            }
        }
    }

    /// The dimension the use at `span` must have, when its statement says.
    fn dimension_of_use(&self, file: &ast::File, span: Span) -> Option<Dimension> {
        for statement in &file.statements {
            if !(statement.span.start <= span.start && span.end <= statement.span.end) {
                continue;
            }
            let (expr, target) = match &statement.kind {
                ast::StatementKind::Kinetic(e) | ast::StatementKind::Potential(e) => {
                    (e, Dimension::ENERGY)
                }
                ast::StatementKind::Dissipation(e) => (e, Dimension::POWER),
                ast::StatementKind::Force { coord, expr } => {
                    let coord = self.coord_dimension(coord.text)?;
                    (expr, Dimension::ENERGY.checked_div(coord)?)
                }
                _ => return None,
            };
            return self.needed(expr, Some(target), span, 0).flatten();
        }
        None
    }

    fn coord_dimension(&self, name: &str) -> Option<Dimension> {
        match self.scope.get(name) {
            Some(Symbol::Coord(i)) => self.coord_dim(*i),
            _ => None,
        }
    }

    /// `None` when `span` is not in `expr`; else the dimension it needs
    /// there (`Some(None)` when the use does not tell).
    fn needed(
        &self,
        expr: &ast::Expr,
        target: Option<Dimension>,
        span: Span,
        depth: usize,
    ) -> Option<Option<Dimension>> {
        if depth > MAX_DEPTH || !(expr.span.start <= span.start && span.end <= expr.span.end) {
            return None;
        }
        let d = depth + 1;
        match &expr.kind {
            ExprKind::Ident(_) => (expr.span == span).then_some(target),
            ExprKind::Number(_) | ExprKind::Primed(_) => None,
            ExprKind::Neg(inner) => self.needed(inner, target, span, d),
            ExprKind::Sum(first, rest) => std::iter::once(first.as_ref())
                .chain(rest.iter().map(|(_, e)| e))
                .find_map(|term| self.needed(term, target, span, d)),
            ExprKind::Product(first, rest) => {
                let factors: Vec<(MulOp, &ast::Expr)> =
                    std::iter::once((MulOp::Mul, first.as_ref()))
                        .chain(rest.iter().map(|(op, e)| (*op, e)))
                        .collect();
                let (position, (op, factor)) = factors
                    .iter()
                    .enumerate()
                    .find(|(_, (_, f))| f.span.start <= span.start && span.end <= f.span.end)?;
                // The product of the other factors (divisors inverted).
                let others = factors
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != position)
                    .try_fold(Dimension::NONE, |acc, (_, (op, f))| {
                        let dim = self.dimension_of(f, d)?;
                        match op {
                            MulOp::Mul => acc.checked_mul(dim),
                            MulOp::Div => acc.checked_div(dim),
                        }
                    });
                let need = match (target, others) {
                    (Some(target), Some(others)) => match op {
                        MulOp::Mul => target.checked_div(others),
                        MulOp::Div => others.checked_div(target),
                    },
                    _ => None,
                };
                self.needed(factor, need, span, d)
            }
            ExprKind::Pow(base, exponent) => {
                if let Some(found) = self.needed(exponent, Some(Dimension::NONE), span, d) {
                    return Some(found);
                }
                let power = integer(exponent);
                let need = match (target, power) {
                    (Some(t), Some(p)) if p != 0 => t.checked_pow_ratio(1, p),
                    _ => None,
                };
                self.needed(base, need, span, d)
            }
            ExprKind::Call(function, arg) => {
                let need = match function.text {
                    "sqrt" => target.map(|t| t.powi(2)),
                    "abs" => target,
                    "sign" => None,
                    _ => Some(Dimension::NONE),
                };
                self.needed(arg, need, span, d)
            }
        }
    }

    /// The dimension of an expression whose names are all known.
    fn dimension_of(&self, expr: &ast::Expr, depth: usize) -> Option<Dimension> {
        if depth > MAX_DEPTH {
            return None;
        }
        let d = depth + 1;
        match &expr.kind {
            ExprKind::Number(_) => Some(Dimension::NONE),
            ExprKind::Ident("t") => Some(Dimension::TIME),
            ExprKind::Ident("pi") => Some(Dimension::NONE),
            ExprKind::Ident(name) => match self.scope.get(name)? {
                Symbol::Param(i) => self.param_dims.get(*i).copied().flatten(),
                Symbol::Let(i) => self.lets.get(*i).and_then(|l| l.dim),
                Symbol::Coord(i) => self.coord_dim(*i),
                Symbol::Constraint => None,
            },
            ExprKind::Primed(name) => self.coord_dimension(name)?.checked_div(Dimension::TIME),
            ExprKind::Neg(inner) => self.dimension_of(inner, d),
            ExprKind::Sum(first, _) => self.dimension_of(first, d),
            ExprKind::Product(first, rest) => {
                rest.iter()
                    .try_fold(self.dimension_of(first, d)?, |acc, (op, e)| {
                        let dim = self.dimension_of(e, d)?;
                        match op {
                            MulOp::Mul => acc.checked_mul(dim),
                            MulOp::Div => acc.checked_div(dim),
                        }
                    })
            }
            ExprKind::Pow(base, exponent) => {
                let dim = self.dimension_of(base, d)?;
                if dim.is_dimensionless() {
                    return Some(dim);
                }
                dim.checked_pow_ratio(integer(exponent)?, 1)
            }
            ExprKind::Call(function, arg) => match function.text {
                "sqrt" => self.dimension_of(arg, d)?.sqrt(),
                "abs" => self.dimension_of(arg, d),
                _ => Some(Dimension::NONE),
            },
        }
    }
}

/// A small whole-number exponent as written (`2`, `-1`), else `None`.
fn integer(expr: &ast::Expr) -> Option<i64> {
    match &expr.kind {
        ExprKind::Number(number) if number.exponent >= 0 && number.exponent < 3 => {
            let digits: i64 = number.digits.parse().ok()?;
            digits.checked_mul(10_i64.checked_pow(u32::try_from(number.exponent).ok()?)?)
        }
        ExprKind::Neg(inner) => integer(inner).map(|n| -n),
        _ => None,
    }
}
