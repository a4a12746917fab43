//! The warning for a frequency declared in Hz (cycles per second) used as an
//! angular frequency: multiplying `t` inside `sin`, `cos` or `tan` without a
//! factor `pi` (spec §4, "Units in the output"). The model is checked; the
//! warning never stops it.

use crate::function::Fun;
use crate::model::problem::CheckWarning;
use crate::model::types::*;

/// The warnings for the Hz parameters that multiply `t` inside a circular
/// function without `2*pi`, in source order.
pub(crate) fn hertz_as_angular(model: &Model) -> Vec<CheckWarning> {
    let mut found = Vec::new();
    let expressions = model
        .lets
        .iter()
        .map(|l| &l.expr)
        .chain(model.kinetic.iter().map(|t| &t.expr))
        .chain(model.potential.iter().map(|t| &t.expr))
        .chain(model.dissipation.iter().map(|t| &t.expr))
        .chain(model.forces.iter().map(|f| &f.expr));
    for expr in expressions {
        walk(model, expr, &mut found);
    }
    found.sort_by_key(|w| match w {
        CheckWarning::HertzAsAngular { span, .. } => span.start,
        _ => 0,
    });
    found
}

fn is_in_hertz(param: &Param) -> bool {
    param.unit.ends_with("Hz") && !param.unit.contains(['*', '/', '^'])
}

/// Looks for circular functions in `expr` (the checker bounds its depth).
fn walk(model: &Model, expr: &Expr, found: &mut Vec<CheckWarning>) {
    match &expr.kind {
        ExprKind::Call(func, arg) => {
            if let Func::Elementary(fun @ (Fun::Sin | Fun::Cos | Fun::Tan)) = func {
                argument_terms(model, fun.name(), arg, found);
            }
            walk(model, arg, found);
        }
        ExprKind::Neg(inner) => walk(model, inner, found),
        ExprKind::Binary(_, left, right) => {
            walk(model, left, found);
            walk(model, right, found);
        }
        _ => {}
    }
}

/// Each term of a circular function's argument: a product with `t` and an
/// Hz parameter but no `pi` is an angular frequency written in Hz.
fn argument_terms(
    model: &Model,
    function: &'static str,
    arg: &Expr,
    found: &mut Vec<CheckWarning>,
) {
    match &arg.kind {
        ExprKind::Binary(BinOp::Add | BinOp::Sub, left, right) => {
            argument_terms(model, function, left, found);
            argument_terms(model, function, right, found);
        }
        ExprKind::Neg(inner) => argument_terms(model, function, inner, found),
        _ => {
            let mut factors = Vec::new();
            factors_of(arg, &mut factors);
            let has_time = factors.iter().any(|f| matches!(f.kind, ExprKind::Time));
            let has_pi = factors.iter().any(|f| matches!(f.kind, ExprKind::Pi));
            if !has_time || has_pi {
                return;
            }
            for factor in factors {
                if let ExprKind::Param(i) = factor.kind
                    && let Some(param) = model.params.get(i)
                    && is_in_hertz(param)
                {
                    found.push(CheckWarning::HertzAsAngular {
                        name: param.name.clone(),
                        function,
                        span: factor.span,
                    });
                }
            }
        }
    }
}

/// The factors of a product (numerators and denominators alike).
fn factors_of<'e>(expr: &'e Expr, factors: &mut Vec<&'e Expr>) {
    match &expr.kind {
        ExprKind::Binary(BinOp::Mul | BinOp::Div, left, right) => {
            factors_of(left, factors);
            factors_of(right, factors);
        }
        ExprKind::Neg(inner) => factors_of(inner, factors),
        _ => factors.push(expr),
    }
}
