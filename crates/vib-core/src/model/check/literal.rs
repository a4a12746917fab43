//! Number literals: the nearest `f64` (correctly rounded) and the exact
//! rational of a decimal literal ([`Ratio::from_decimal`]).

use crate::model::problem::CheckProblem;
use crate::model::types::{Number, Span};
use crate::rational::Ratio;
use crate::syntax::ast;

/// Exact powers of ten as `f64` (10^22 is the largest one).
pub(super) const EXACT_POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The value of `digits × 10^exponent`, correctly rounded.
pub(super) fn decimal_value(literal: &ast::NumberLit) -> Option<f64> {
    // Clinger's fast path: digits below 10^15 and a power of ten up to 10^22
    // are exact in f64, so one correctly rounded operation equals parsing.
    if literal.digits.len() <= 15
        && let Ok(digits) = literal.digits.parse::<u64>()
        && let Ok(power) = usize::try_from(literal.exponent.unsigned_abs())
        && let Some(&scale) = EXACT_POWERS_OF_TEN.get(power)
    {
        // Below 10^15, so the conversion is exact.
        #[allow(clippy::cast_precision_loss)]
        let digits = digits as f64;
        return Some(if literal.exponent >= 0 {
            digits * scale
        } else {
            digits / scale
        });
    }
    format!("{}e{}", literal.digits, literal.exponent)
        .parse()
        .ok()
}

/// Converts an exact literal to a [`Number`]; `None` when it is not a finite f64.
pub(crate) fn to_number(literal: &ast::NumberLit) -> Option<Number> {
    let value = decimal_value(literal)?;
    if !value.is_finite() {
        return None;
    }
    Some(Number {
        value,
        exact: Ratio::from_decimal(&literal.digits, literal.exponent),
    })
}

pub(super) fn not_finite(span: Span) -> CheckProblem {
    CheckProblem::NumberNotFinite { span }
}
