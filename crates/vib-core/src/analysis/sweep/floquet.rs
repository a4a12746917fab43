//! Stability changes of a periodic one-coordinate model (spec §3.7): the
//! crossing is where a real multiplier passes through ±1, on the Strutt
//! transition curve |tr Φ(T)| = 1 + det Φ(T) (= 2 without damping). The
//! margin |tr Φ(T)| − (1 + det Φ(T)) is continuous in the parameter, so
//! its sign is bisected from the two sweep values to
//! [`BISECTION_RELATIVE_TOLERANCE`] and the last bracket interpolated;
//! the label's own bisection would stop inside the 1e-7 band of |μ| = 1.

use super::transitions::{MAX_BISECTIONS, nearest};
use super::{BISECTION_RELATIVE_TOLERANCE, Context, analyze_at};
use crate::analysis::floquet::Floquet;

/// det Φ(T) within this of 1: the model is undamped, the curve |tr Φ| = 2.
const UNDAMPED: f64 = 1e-9;

/// The crossing on the transition curve between the written values
/// `written` (the branch at `positions` there): (value in SI, position,
/// condition), or `None` where the margin does not change sign between
/// them (a complex pair leaving the circle, several coordinates).
pub(crate) fn transition_curve_crossing(
    context: &Context,
    written: [f64; 2],
    positions: &[Vec<f64>; 2],
) -> Option<(f64, Vec<f64>, String)> {
    let at = |value: f64, position: &[f64]| -> Option<(f64, Floquet, Vec<f64>)> {
        let point = analyze_at(
            context.source,
            context.overrides,
            context.parameter,
            context.scale,
            value,
        );
        let equilibria = point.equilibria.ok()?;
        let e = nearest(&equilibria, position)?;
        let floquet = e.floquet.clone()?;
        Some((floquet.transition_margin()?, floquet, e.values.clone()))
    };
    let [mut lo, mut hi] = written;
    let (mut f_lo, _, mut lo_position) = at(lo, &positions[0])?;
    let (mut f_hi, _, _) = at(hi, &positions[1])?;
    if f_lo.is_nan() || f_hi.is_nan() || f_lo.signum() == f_hi.signum() {
        return None;
    }
    let mut floquet = None;
    for _ in 0..MAX_BISECTIONS {
        if (hi - lo).abs() <= BISECTION_RELATIVE_TOLERANCE * lo.abs().max(hi.abs()) {
            break;
        }
        let mid = lo + (hi - lo) / 2.0;
        if mid == lo || mid == hi {
            break;
        }
        let (f_mid, at_mid, position) = at(mid, &lo_position)?;
        if f_mid.signum() == f_lo.signum() {
            (lo, f_lo, lo_position) = (mid, f_mid, position);
        } else {
            (hi, f_hi) = (mid, f_mid);
        }
        floquet = Some(at_mid);
    }
    // The margin is linear across the last bracket: interpolate within it.
    let root = if f_hi != f_lo {
        (lo - f_lo * (hi - lo) / (f_hi - f_lo)).clamp(lo.min(hi), lo.max(hi))
    } else {
        lo + (hi - lo) / 2.0
    };
    let condition = transition_condition(floquet.map_or(f64::NAN, |f: Floquet| f.determinant));
    Some((root * context.scale, lo_position, condition.to_string()))
}

/// The transition curve's condition at a crossing with det Φ(T) =
/// `determinant`: |tr Φ(T)| = 2 where the model is undamped (det = 1).
pub(crate) fn transition_condition(determinant: f64) -> &'static str {
    if (determinant - 1.0).abs() <= UNDAMPED {
        "|tr Φ(T)| = 2"
    } else {
        "|tr Φ(T)| = 1 + det Φ(T)"
    }
}
