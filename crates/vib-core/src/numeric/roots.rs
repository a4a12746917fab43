//! A bracketing root finder (Illinois variant of regula falsi) for event
//! location on the dense output.

/// Finds t in `[a, b]` where `g` changes sign, given g(a) = `ga` and g(b) =
/// `gb` of opposite signs (or one of them zero). Stops when the bracket is
/// shorter than `tolerance` and returns the end on the side of `b` (after
/// the event), so that the event has happened at the returned time.
/// Runs at most 200 iterations.
pub(crate) fn illinois<E>(
    mut g: impl FnMut(f64) -> Result<f64, E>,
    mut a: f64,
    mut ga: f64,
    mut b: f64,
    mut gb: f64,
    tolerance: f64,
) -> Result<f64, E> {
    if gb == 0.0 {
        return Ok(b);
    }
    // Which end was kept last: -1 for a, +1 for b, 0 at the start.
    let mut kept = 0;
    for _ in 0..200 {
        if (b - a).abs() <= tolerance {
            break;
        }
        let mut t = (a * gb - b * ga) / (gb - ga);
        if !(t > a.min(b) && t < a.max(b)) {
            t = 0.5 * (a + b);
        }
        let gt = g(t)?;
        if gt == 0.0 {
            // Keep the root as the post-event end.
            b = t;
            break;
        }
        if (gt > 0.0) == (gb > 0.0) {
            b = t;
            gb = gt;
            if kept == 1 {
                ga *= 0.5;
            }
            kept = 1;
        } else {
            a = t;
            ga = gt;
            if kept == -1 {
                gb *= 0.5;
            }
            kept = -1;
        }
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_of_smooth_functions() {
        type Case = (fn(f64) -> f64, f64, f64, f64);
        let cases: [Case; 3] = [
            (|t| t * t - 2.0, 0.0, 3.0, 2f64.sqrt()),
            (|t| t.cos(), 1.0, 2.0, std::f64::consts::FRAC_PI_2),
            (|t| (t - 0.3).powi(3), 0.0, 1.0, 0.3),
        ];
        for (function, a, b, root) in cases {
            let found: Result<f64, ()> =
                illinois(|t| Ok(function(t)), a, function(a), b, function(b), 1e-13);
            let found = found.unwrap_or(f64::NAN);
            assert!((found - root).abs() < 1e-9, "{found} vs {root}");
            // Returned on the post-event side: same sign as g(b) or zero.
            assert!(function(found) == 0.0 || (function(found) > 0.0) == (function(b) > 0.0));
        }
    }
}
