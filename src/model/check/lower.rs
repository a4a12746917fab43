//! Expression lowering: AST expression → model [`Expr`], with its dimension,
//! what it depends on, its exact value and its depth.

use super::chain::Chain;
use super::deps::Deps;
use super::literal::{not_finite, to_number};
use super::{Checker, FUNCTIONS, Lowered, Symbol, function};
use crate::diagnostics::Diagnostic;
use crate::model::types::*;
use crate::syntax::ast;
use crate::units::{Dimension, describe, describe_long};

/// Deepest [`Expr`] the checker hands on; downstream recursion may rely on it.
pub const MAX_EXPR_DEPTH: usize = 512;

impl Checker<'_> {
    /// Lowers a statement's expression and checks its depth.
    pub(super) fn lower_top(
        &mut self,
        expr: &ast::Expr,
        defining: Option<&ast::Name>,
    ) -> Option<Lowered> {
        let lowered = self.lower(expr, defining)?;
        if lowered.depth > MAX_EXPR_DEPTH {
            self.error(
                Diagnostic::error(
                    format!("this expression is nested more than {MAX_EXPR_DEPTH} deep"),
                    expr.span,
                )
                .with_hint("split it with `let`"),
            );
            return None;
        }
        Some(lowered)
    }

    pub(super) fn leaf(
        &self,
        kind: ExprKind,
        span: Span,
        dim: Option<Dimension>,
        deps: Deps,
    ) -> Lowered {
        let exact = match &kind {
            ExprKind::Number(n) => n.exact,
            _ => None,
        };
        Lowered {
            expr: Expr { kind, span },
            dim,
            deps,
            exact,
            depth: 1,
        }
    }

    /// AST → model expression. Recursion follows the AST, whose depth the
    /// parser bounds by [`crate::syntax::MAX_AST_DEPTH`].
    pub(super) fn lower(
        &mut self,
        expr: &ast::Expr,
        defining: Option<&ast::Name>,
    ) -> Option<Lowered> {
        let span = expr.span;
        match &expr.kind {
            ast::ExprKind::Number(literal) => match to_number(literal) {
                Some(number) => Some(self.leaf(
                    ExprKind::Number(number),
                    span,
                    Some(Dimension::NONE),
                    Deps::default(),
                )),
                None => {
                    self.error(not_finite(span));
                    None
                }
            },
            ast::ExprKind::Ident(name) => self.lower_ident(name, span, defining),
            ast::ExprKind::Primed(name) => self.lower_primed(name, span, defining),
            ast::ExprKind::Neg(operand) => {
                let inner = self.lower(operand, defining)?;
                Some(Lowered {
                    exact: inner.exact.and_then(crate::rational::Ratio::checked_neg),
                    depth: inner.depth + 1,
                    dim: inner.dim,
                    deps: inner.deps,
                    expr: Expr {
                        kind: ExprKind::Neg(Box::new(inner.expr)),
                        span,
                    },
                })
            }
            ast::ExprKind::Sum(first, rest) => {
                let mut chain = Chain::with_capacity(rest.len() + 1);
                let mut ok = true;
                let mut left_dim = None;
                match self.lower(first, defining) {
                    Some(l) => {
                        left_dim = l.dim;
                        chain.push(BinOp::Add, l);
                    }
                    None => ok = false,
                }
                for (op, term) in rest {
                    let Some(lowered) = self.lower(term, defining) else {
                        ok = false;
                        continue;
                    };
                    let op = match op {
                        ast::AddOp::Add => BinOp::Add,
                        ast::AddOp::Sub => BinOp::Sub,
                    };
                    if let (Some(left), Some(right)) = (left_dim, lowered.dim)
                        && left != right
                    {
                        let verb = if op == BinOp::Add { "add" } else { "subtract" };
                        self.error(
                            Diagnostic::error(
                                format!(
                                    "cannot {verb} {} and {}: both sides of '{}' must have the same dimension",
                                    describe(left),
                                    describe(right),
                                    if op == BinOp::Add { '+' } else { '-' }
                                ),
                                term.span,
                            )
                            .with_hint(format!(
                                "the left side is {}, the right side is {}",
                                describe(left),
                                describe(right)
                            )),
                        );
                        left_dim = None;
                    }
                    chain.push(op, lowered);
                }
                if !ok {
                    return None;
                }
                Some(chain.finish(span, left_dim))
            }
            ast::ExprKind::Product(first, rest) => {
                let mut chain = Chain::with_capacity(rest.len() + 1);
                let mut ok = true;
                let mut dim = Some(Dimension::NONE);
                match self.lower(first, defining) {
                    Some(l) => {
                        dim = l.dim;
                        chain.push(BinOp::Mul, l);
                    }
                    None => ok = false,
                }
                for (op, factor) in rest {
                    let Some(lowered) = self.lower(factor, defining) else {
                        ok = false;
                        continue;
                    };
                    let op = match op {
                        ast::MulOp::Mul => BinOp::Mul,
                        ast::MulOp::Div => BinOp::Div,
                    };
                    dim = match (dim, lowered.dim) {
                        (Some(a), Some(b)) => {
                            let next = if op == BinOp::Mul {
                                a.checked_mul(b)
                            } else {
                                a.checked_div(b)
                            };
                            if next.is_none() {
                                self.error(Diagnostic::error(
                                    "the dimension of this product is out of range",
                                    span,
                                ));
                                ok = false;
                            }
                            next
                        }
                        _ => None,
                    };
                    chain.push(op, lowered);
                }
                if !ok {
                    return None;
                }
                Some(chain.finish(span, dim))
            }
            ast::ExprKind::Pow(base, exponent) => {
                let base = self.lower(base, defining);
                let exponent = self.lower(exponent, defining);
                let (base, exponent) = (base?, exponent?);
                self.power(base, exponent, span)
            }
            ast::ExprKind::Call(name, arg) => {
                let func = function(&name.text);
                if func.is_none() {
                    let diagnostic = self.unknown_function(name);
                    self.error(diagnostic);
                }
                let arg = self.lower(arg, defining)?;
                self.call(func?, arg, span)
            }
        }
    }

    pub(super) fn lower_ident(
        &mut self,
        name: &str,
        span: Span,
        defining: Option<&ast::Name>,
    ) -> Option<Lowered> {
        match name {
            "t" => {
                let deps = Deps {
                    time: true,
                    ..Deps::default()
                };
                return Some(self.leaf(ExprKind::Time, span, Some(Dimension::TIME), deps));
            }
            "pi" => {
                return Some(self.leaf(ExprKind::Pi, span, Some(Dimension::NONE), Deps::default()));
            }
            _ => {}
        }
        match self.scope.get(name).copied() {
            Some(Symbol::Param(i)) => {
                let dim = self.param_dims.get(i).copied().flatten();
                Some(self.leaf(ExprKind::Param(i), span, dim, Deps::default()))
            }
            Some(Symbol::Let(i)) => {
                let (dim, deps) = match self.lets.get(i) {
                    Some(info) => (info.dim, info.deps.clone()),
                    None => (None, Deps::default()),
                };
                let mut deps = deps;
                if deps.velocity_span.is_some() {
                    deps.velocity_span = Some(span);
                }
                Some(self.leaf(ExprKind::Let(i), span, dim, deps))
            }
            Some(Symbol::Coord(i)) => {
                let dim = self.coord_dim(i);
                let mut deps = Deps::default();
                deps.coords.insert(i);
                Some(self.leaf(ExprKind::Coord(i), span, dim, deps))
            }
            None => {
                let diagnostic = self.unknown_name(name, span, defining);
                self.error(diagnostic);
                None
            }
        }
    }

    pub(super) fn lower_primed(
        &mut self,
        name: &str,
        span: Span,
        defining: Option<&ast::Name>,
    ) -> Option<Lowered> {
        match self.scope.get(name).copied() {
            Some(Symbol::Coord(i)) => {
                let dim = self.coord_dim(i).map(|d| d / Dimension::TIME);
                let mut deps = Deps::default();
                deps.velocities.insert(i);
                deps.velocity_span = Some(span);
                Some(self.leaf(ExprKind::Velocity(i), span, dim, deps))
            }
            Some(Symbol::Let(i)) => {
                let info = self.lets.get(i)?;
                if info.deps.is_constant() {
                    self.error(
                        Diagnostic::error(
                            format!("'{name}' is a constant; it has no rate {name}'"),
                            span,
                        )
                        .with_hint("only coordinates and lets that depend on them have a rate"),
                    );
                    return None;
                }
                if !info.deps.velocities.is_empty() {
                    self.error(
                        Diagnostic::error(
                            format!("'{name}' depends on a velocity, so {name}' would need an acceleration"),
                            span,
                        )
                        .with_hint("write the rate only of lets of coordinates and t"),
                    );
                    return None;
                }
                let mut deps = info.deps.clone();
                let dim = info.dim.map(|d| d / Dimension::TIME);
                // The chain rule brings in the velocity of every coordinate the let uses.
                deps.velocities.union_with(&deps.coords);
                if !deps.velocities.is_empty() {
                    deps.velocity_span = Some(span);
                }
                Some(self.leaf(ExprKind::LetRate(i), span, dim, deps))
            }
            Some(Symbol::Param(_)) => {
                self.error(
                    Diagnostic::error(
                        format!("'{name}' is a parameter; it has no rate {name}'"),
                        span,
                    )
                    .with_hint("only coordinates and lets that depend on them have a rate"),
                );
                None
            }
            None => {
                if name == "t" || name == "pi" {
                    self.error(Diagnostic::error(
                        format!("'{name}' has no rate {name}'"),
                        span,
                    ));
                    return None;
                }
                let diagnostic = self.unknown_name(name, span, defining);
                self.error(diagnostic);
                None
            }
        }
    }

    pub(super) fn power(
        &mut self,
        base: Lowered,
        exponent: Lowered,
        span: Span,
    ) -> Option<Lowered> {
        if !exponent.deps.is_constant() {
            self.error(
                Diagnostic::error("an exponent must be a constant", exponent.expr.span)
                    .with_hint("it may not depend on a coordinate, a velocity or t"),
            );
            return None;
        }
        if let Some(dim) = exponent.dim
            && !dim.is_dimensionless()
        {
            self.error(Diagnostic::error(
                format!(
                    "an exponent must be dimensionless but this is {}",
                    describe(dim)
                ),
                exponent.expr.span,
            ));
            return None;
        }
        let dim = match base.dim {
            Some(d) if d.is_dimensionless() => Some(d),
            Some(d) => match exponent.exact {
                None => {
                    self.error(
                        Diagnostic::error(
                            format!(
                                "the exponent of a dimensioned base ({}) must be a number",
                                describe(d)
                            ),
                            exponent.expr.span,
                        )
                        .with_hint("write a number or a fraction such as 2 or 1/2"),
                    );
                    return None;
                }
                Some(ratio) => {
                    let result = d.checked_pow_ratio(ratio.num(), ratio.den());
                    if result.is_none() {
                        self.error(
                            Diagnostic::error(
                                format!(
                                    "{} to the power {} has a fractional dimension",
                                    describe(d),
                                    ratio
                                ),
                                span,
                            )
                            .with_hint(format!("the base is {}", describe_long(d))),
                        );
                        return None;
                    }
                    result
                }
            },
            None => None,
        };
        let exact = match (base.exact, exponent.exact) {
            (Some(a), Some(b)) => a.checked_pow(b),
            _ => None,
        };
        let mut deps = base.deps;
        deps.merge(&exponent.deps);
        Some(Lowered {
            depth: base.depth.max(exponent.depth) + 1,
            expr: Expr {
                kind: ExprKind::Binary(BinOp::Pow, Box::new(base.expr), Box::new(exponent.expr)),
                span,
            },
            dim,
            deps,
            exact,
        })
    }

    pub(super) fn call(&mut self, func: Func, arg: Lowered, span: Span) -> Option<Lowered> {
        let name = FUNCTIONS
            .iter()
            .find(|(_, f)| *f == func)
            .map_or("?", |(n, _)| *n);
        let dim = match (func, arg.dim) {
            (_, None) => None,
            (Func::Abs, Some(d)) => Some(d),
            (Func::Sign, Some(_)) => Some(Dimension::NONE),
            (Func::Sqrt, Some(d)) => match d.sqrt() {
                Some(half) => Some(half),
                None => {
                    self.error(
                        Diagnostic::error(
                            format!(
                                "the square root of {} has a fractional dimension",
                                describe(d)
                            ),
                            arg.expr.span,
                        )
                        .with_hint(format!("the argument is {}", describe_long(d))),
                    );
                    return None;
                }
            },
            (_, Some(d)) if d.is_dimensionless() => Some(d),
            (_, Some(d)) => {
                self.error(
                    Diagnostic::error(
                        format!(
                            "the argument of {name} must be dimensionless but this is {}",
                            describe(d)
                        ),
                        arg.expr.span,
                    )
                    .with_hint(format!("the argument is {}", describe_long(d))),
                );
                return None;
            }
        };
        Some(Lowered {
            depth: arg.depth + 1,
            expr: Expr {
                kind: ExprKind::Call(func, Box::new(arg.expr)),
                span,
            },
            dim,
            deps: arg.deps,
            exact: None,
        })
    }
}
