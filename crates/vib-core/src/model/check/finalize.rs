//! The numeric work left for after the overrides: constant lets, ranges and
//! the initial state, computed from the final parameters.

use crate::diagnostics::Diagnostic;
use crate::model::eval::eval_constant;
use crate::model::problem::{CheckProblem, CheckWarning};
use crate::model::types::*;

/// A value to compute once the parameters are final: `eval(expr) * scale`.
#[derive(Debug, Clone)]
pub(crate) struct DeferredValue {
    pub expr: Expr,
    pub scale: f64,
    pub span: Span,
}

/// Numeric work left for after the overrides.
#[derive(Debug, Clone, Default)]
pub(crate) struct Deferred {
    /// Per coordinate with a written range: (coord, lo, hi).
    pub ranges: Vec<(usize, DeferredValue, DeferredValue)>,
    /// (coord, velocity?, value)
    pub init: Vec<(usize, bool, DeferredValue)>,
    /// Initial positions of coordinates in `rad` written without a unit:
    /// (coord, span of the value), to warn about when over 2π.
    pub unitless_angles: Vec<(usize, Span)>,
}

/// Computes the deferred values (constant lets, ranges, initial state) from
/// the final parameters.
pub(crate) fn finalize(model: &mut Model, deferred: &Deferred) -> Result<(), Vec<CheckProblem>> {
    let mut errors = Vec::new();
    for i in 0..model.lets.len() {
        let Some(item) = model.lets.get(i) else {
            continue;
        };
        if !item.constant {
            continue;
        }
        let value = eval_constant(model, &item.expr);
        if value.is_none() {
            errors.push(CheckProblem::LetNotFinite {
                name: item.name.clone(),
                span: item.span,
            });
        }
        if let Some(slot) = model.lets.get_mut(i) {
            slot.value = value;
        }
    }
    let evaluate = |model: &Model, value: &DeferredValue, errors: &mut Vec<CheckProblem>| {
        let result = eval_constant(model, &value.expr).map(|v| v * value.scale);
        match result.filter(|v| v.is_finite()) {
            Some(v) => Some(v),
            None => {
                errors.push(CheckProblem::ValueNotFinite { span: value.span });
                None
            }
        }
    };
    for (coord, lo, hi) in &deferred.ranges {
        let lo_value = evaluate(model, lo, &mut errors);
        let hi_value = evaluate(model, hi, &mut errors);
        if let (Some(l), Some(h)) = (lo_value, hi_value) {
            if l < h {
                if let Some(c) = model.coords.get_mut(*coord) {
                    c.range = (l, h);
                }
            } else {
                errors.push(CheckProblem::RangeReversed {
                    lo: l,
                    hi: h,
                    span: lo.span.cover(hi.span),
                });
            }
        }
    }
    if model.init.is_some() {
        let mut init = vec![Initial::default(); model.coords.len()];
        for (coord, velocity, value) in &deferred.init {
            if let Some(v) = evaluate(model, value, &mut errors)
                && let Some(slot) = init.get_mut(*coord)
            {
                if *velocity {
                    slot.velocity = v;
                } else {
                    slot.position = v;
                }
            }
        }
        for (coord, span) in &deferred.unitless_angles {
            let (Some(c), Some(start)) = (model.coords.get(*coord), init.get(*coord)) else {
                continue;
            };
            let size = start.position.abs();
            let (name, position, span) = (c.name.clone(), start.position, *span);
            let warning = if size > std::f64::consts::TAU {
                CheckWarning::UnitlessAngleOverTurn {
                    name,
                    position,
                    span,
                }
            } else if size >= 3.0 && size.fract() == 0.0 {
                CheckWarning::UnitlessWholeAngle {
                    name,
                    position,
                    span,
                }
            } else {
                continue;
            };
            model.warnings.push(Diagnostic::from(&warning));
        }
        model.init = Some(init);
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}
