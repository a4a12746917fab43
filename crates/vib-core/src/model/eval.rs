//! Numeric evaluation of constant expressions (params, constant lets, numbers, π).

use super::types::*;

/// Deepest expression evaluated; deeper ones give `None` instead of
/// risking the stack (the checker never builds one this deep).
const MAX_EVAL_DEPTH: usize = 4096;

/// Evaluates `expr` with the model's parameter values and constant lets, in
/// SI. `None` when it depends on a coordinate, velocity or `t`, or when the
/// result (or a step on the way) is not finite.
pub fn eval_constant(model: &Model, expr: &Expr) -> Option<f64> {
    eval(model, expr, 0)
}

fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

pub use crate::function::sign;

/// Applies a built-in function.
pub fn apply_func(func: Func, x: f64) -> f64 {
    func.apply(x)
}

fn eval(model: &Model, expr: &Expr, depth: usize) -> Option<f64> {
    if depth > MAX_EVAL_DEPTH {
        return None;
    }
    let value = match &expr.kind {
        ExprKind::Number(n) => n.value,
        ExprKind::Param(i) => model.params.get(*i)?.value,
        ExprKind::Let(i) => {
            let item = model.lets.get(*i)?;
            if !item.constant {
                return None;
            }
            item.value?
        }
        ExprKind::Pi => std::f64::consts::PI,
        ExprKind::LetRate(_) | ExprKind::Coord(_) | ExprKind::Velocity(_) | ExprKind::Time => {
            return None;
        }
        ExprKind::Neg(inner) => -eval(model, inner, depth + 1)?,
        ExprKind::Binary(op, a, b) => {
            let a = eval(model, a, depth + 1)?;
            let b = eval(model, b, depth + 1)?;
            match op {
                BinOp::Add => a + b,
                BinOp::Sub => a - b,
                BinOp::Mul => a * b,
                BinOp::Div => a / b,
                BinOp::Pow => a.powf(b),
            }
        }
        ExprKind::Call(func, arg) => apply_func(*func, eval(model, arg, depth + 1)?),
    };
    finite(value)
}
