//! Expression lowering: AST expression → model [`Expr`], with its dimension,
//! what it depends on, its exact value and its depth.

use super::chain::Chain;
use super::deps::Deps;
use super::literal::{not_finite, to_number};
use super::{Checker, Lowered, Symbol, function};
use crate::function::Fun;
use crate::model::problem::CheckProblem;
use crate::model::types::*;
use crate::syntax::ast;
use crate::units::Dimension;

impl Checker<'_> {
    /// Lowers a statement's expression and checks its depth.
    pub(super) fn lower_top(
        &mut self,
        expr: &ast::Expr,
        defining: Option<&ast::Name>,
    ) -> Option<Lowered> {
        let lowered = self.lower(expr, defining)?;
        if lowered.depth > MAX_EXPR_DEPTH {
            self.error(CheckProblem::ExpressionTooDeep { span: expr.span });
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
                        self.error(CheckProblem::SumDimension {
                            subtract: op == BinOp::Sub,
                            left,
                            right,
                            span: term.span,
                        });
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
                                self.error(CheckProblem::ProductDimensionOutOfRange { span });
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
                let func = function(name.text);
                if func.is_none() {
                    let problem = self.unknown_function(name);
                    self.error(problem);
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
            Some(Symbol::Constraint) => {
                self.error(CheckProblem::ConstraintAsValue {
                    name: name.to_string(),
                    span,
                });
                None
            }
            None => {
                let problem = self.unknown_name(name, span, defining);
                self.error(problem);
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
                    self.error(CheckProblem::ConstantRate {
                        name: name.to_string(),
                        span,
                    });
                    return None;
                }
                if !info.deps.velocities.is_empty() {
                    self.error(CheckProblem::RateNeedsAcceleration {
                        name: name.to_string(),
                        span,
                    });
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
            Some(Symbol::Constraint) => {
                self.error(CheckProblem::ConstraintAsValue {
                    name: name.to_string(),
                    span,
                });
                None
            }
            Some(Symbol::Param(_)) => {
                self.error(CheckProblem::ParameterRate {
                    name: name.to_string(),
                    span,
                });
                None
            }
            None => {
                if name == "t" || name == "pi" {
                    self.error(CheckProblem::BuiltinRate {
                        name: name.to_string(),
                        span,
                    });
                    return None;
                }
                let problem = self.unknown_name(name, span, defining);
                self.error(problem);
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
            self.error(CheckProblem::ExponentNotConstant {
                span: exponent.expr.span,
            });
            return None;
        }
        if let Some(dim) = exponent.dim
            && !dim.is_dimensionless()
        {
            self.error(CheckProblem::ExponentDimension {
                found: dim,
                span: exponent.expr.span,
            });
            return None;
        }
        let dim = match base.dim {
            Some(d) if d.is_dimensionless() => Some(d),
            Some(d) => match exponent.exact {
                None => {
                    self.error(CheckProblem::ExponentNotNumber {
                        base: d,
                        span: exponent.expr.span,
                    });
                    return None;
                }
                Some(ratio) => {
                    let result = d.checked_pow_ratio(ratio.num(), ratio.den());
                    if result.is_none() {
                        self.error(CheckProblem::FractionalPower {
                            base: d,
                            exponent: ratio,
                            span,
                        });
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
        let name = func.name();
        let dim = match (func, arg.dim) {
            (_, None) => None,
            (Func::Elementary(Fun::Abs), Some(d)) => Some(d),
            (Func::Elementary(Fun::Sign), Some(_)) => Some(Dimension::NONE),
            (Func::Sqrt, Some(d)) => match d.sqrt() {
                Some(half) => Some(half),
                None => {
                    self.error(CheckProblem::FractionalSqrt {
                        found: d,
                        span: arg.expr.span,
                    });
                    return None;
                }
            },
            (_, Some(d)) if d.is_dimensionless() => Some(d),
            (_, Some(d)) => {
                self.error(CheckProblem::ArgumentDimension {
                    function: name,
                    found: d,
                    span: arg.expr.span,
                });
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
