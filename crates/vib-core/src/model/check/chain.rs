//! Sums and products as binary trees: left-associative when short, balanced
//! (same value) when long, so that trees stay shallow.

use super::deps::Deps;
use super::{Lowered, placeholder};
use crate::model::types::*;
use crate::rational::Ratio;
use crate::units::Dimension;

/// Sums and products longer than this become balanced trees.
pub(super) const BALANCE_ABOVE: usize = 4;

/// One operand of a chain: the operator before it (ignored for the first),
/// the expression, its exact value, its depth.
pub(super) type ChainItem = Option<(BinOp, Expr, Option<Ratio>, usize)>;

/// The operands of a sum or product as they are lowered, with what they
/// depend on merged on the way (no second pass over the operands).
pub(super) struct Chain {
    items: Vec<ChainItem>,
    deps: Deps,
}

impl Chain {
    pub(super) fn with_capacity(capacity: usize) -> Chain {
        Chain {
            items: Vec::with_capacity(capacity),
            deps: Deps::default(),
        }
    }

    /// Appends an operand; `op` is ignored for the first.
    pub(super) fn push(&mut self, op: BinOp, operand: Lowered) {
        self.deps.merge(&operand.deps);
        self.items
            .push(Some((op, operand.expr, operand.exact, operand.depth)));
    }

    /// Joins the operands into a binary tree: left-associative when short,
    /// balanced (same value) when long, so the tree stays shallow.
    pub(super) fn finish(mut self, span: Span, dim: Option<Dimension>) -> Lowered {
        let (mut expr, exact, depth) = build_chain(&mut self.items, false);
        expr.span = span;
        Lowered {
            expr,
            dim,
            deps: self.deps,
            exact,
            depth,
        }
    }
}

/// Left-associative when short, balanced when long:
/// `a ∘ b ∘ c ∘ d = (a ∘ b) ∘c (c ∘' d)`, where inside the right half the
/// operators flip when the joining one is `-` or `/` (`flipped` carries that
/// down). Recursion depth is the log of the chain's length.
pub(super) fn build_chain(items: &mut [ChainItem], flipped: bool) -> (Expr, Option<Ratio>, usize) {
    let effective = |op: BinOp| if flipped { flip(op) } else { op };
    if items.len() <= BALANCE_ABOVE {
        let mut iter = items.iter_mut().filter_map(Option::take);
        let Some((_, mut expr, mut exact, mut depth)) = iter.next() else {
            return (placeholder(Span::default()), None, 1);
        };
        for (op, item, item_exact, item_depth) in iter {
            let op = effective(op);
            exact = match (exact, item_exact) {
                (Some(a), Some(b)) => exact_binary(op, a, b),
                _ => None,
            };
            depth = depth.max(item_depth) + 1;
            let span = expr.span.cover(item.span);
            expr = Expr {
                kind: ExprKind::Binary(op, Box::new(expr), Box::new(item)),
                span,
            };
        }
        return (expr, exact, depth);
    }
    let middle = items.len() / 2;
    let join_op = match items.get(middle) {
        Some(Some((op, ..))) => effective(*op),
        _ => BinOp::Add,
    };
    let inverse = matches!(join_op, BinOp::Sub | BinOp::Div);
    let (left_items, right_items) = items.split_at_mut(middle);
    let (left_expr, left_exact, left_depth) = build_chain(left_items, flipped);
    let (right_expr, right_exact, right_depth) = build_chain(right_items, flipped != inverse);
    let exact = match (left_exact, right_exact) {
        (Some(a), Some(b)) => exact_binary(join_op, a, b),
        _ => None,
    };
    let span = left_expr.span.cover(right_expr.span);
    (
        Expr {
            kind: ExprKind::Binary(join_op, Box::new(left_expr), Box::new(right_expr)),
            span,
        },
        exact,
        left_depth.max(right_depth) + 1,
    )
}

pub(super) fn flip(op: BinOp) -> BinOp {
    match op {
        BinOp::Add => BinOp::Sub,
        BinOp::Sub => BinOp::Add,
        BinOp::Mul => BinOp::Div,
        BinOp::Div => BinOp::Mul,
        BinOp::Pow => BinOp::Pow,
    }
}

/// The exact value of `a op b`, when it fits.
pub(super) fn exact_binary(op: BinOp, a: Ratio, b: Ratio) -> Option<Ratio> {
    match op {
        BinOp::Add => a.checked_add(b),
        BinOp::Sub => a.checked_sub(b),
        BinOp::Mul => a.checked_mul(b),
        BinOp::Div => a.checked_div(b),
        BinOp::Pow => a.checked_pow(b),
    }
}
