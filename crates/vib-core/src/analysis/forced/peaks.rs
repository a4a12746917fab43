//! Resonance peaks (golden-section refined, half-power bandwidth, ζ ≈
//! Δω/(2ω)) and antiresonances of the sampled amplitude of one output.

use serde::Serialize;

/// A resonance peak of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Peak {
    /// The output coordinate.
    pub output: String,
    /// Frequency of the maximum, refined between samples.
    pub omega: f64,
    /// |X| there (infinite, `null` in JSON, for an undamped resonance).
    pub amplitude: f64,
    /// Half-power bandwidth Δω (null where |X| does not fall to peak/√2
    /// on both sides within the sweep).
    pub bandwidth: Option<f64>,
    /// ζ ≈ Δω/(2 ω_peak).
    pub zeta: Option<f64>,
    /// The half-power frequencies (below, above).
    #[serde(skip)]
    pub half_power: Option<(f64, f64)>,
}

/// An antiresonance (local minimum) of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Antiresonance {
    /// The output coordinate.
    pub output: String,
    /// Frequency of the minimum, refined between samples.
    pub omega: f64,
    /// |X| there.
    pub amplitude: f64,
}

/// Golden-section iterations: the bracket shrinks by 0.618 each, so 120
/// reach the rounding level of any bracket.
const GOLDEN_ITERATIONS: usize = 120;

/// Bisection iterations for a half-power point.
const BISECTION_ITERATIONS: usize = 200;

/// The extremum of `f` in [lo, hi] by golden section (`maximum` or minimum).
fn golden(f: &mut dyn FnMut(f64) -> f64, lo: f64, hi: f64, maximum: bool) -> (f64, f64) {
    let sign = if maximum { -1.0 } else { 1.0 };
    let mut g = |x: f64| sign * f(x);
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut fc, mut fd) = (g(c), g(d));
    for _ in 0..GOLDEN_ITERATIONS {
        if (b - a).abs() <= 4.0 * f64::EPSILON * (a.abs() + b.abs()) {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - ratio * (b - a);
            fc = g(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + ratio * (b - a);
            fd = g(d);
        }
    }
    let x = if fc < fd { c } else { d };
    (x, f(x))
}

/// The point in [a, b] where `f` crosses `level` (f(a) ≥ level > f(b) or
/// the reverse), by bisection.
fn crossing(f: &mut dyn FnMut(f64) -> f64, mut a: f64, mut b: f64, level: f64) -> f64 {
    let above_at_a = f(a) >= level;
    for _ in 0..BISECTION_ITERATIONS {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            break;
        }
        if (f(m) >= level) == above_at_a {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Amplitude for comparisons: a singular solve (exact undamped resonance)
/// counts as infinitely large.
fn magnitude(value: Option<f64>) -> f64 {
    match value {
        Some(v) if v.is_finite() => v,
        _ => f64::INFINITY,
    }
}

/// The peaks and antiresonances of one output, from its samples
/// `amplitudes[i]` at `omegas[i]` and the exact response `f(ω)` = |X(ω)|
/// (None where singular).
pub fn peaks_of(
    output: &str,
    omegas: &[f64],
    amplitudes: &[f64],
    f: &mut dyn FnMut(f64) -> Option<f64>,
) -> (Vec<Peak>, Vec<Antiresonance>) {
    let mut peaks = Vec::new();
    let mut minima = Vec::new();
    let count = omegas.len().min(amplitudes.len());
    let mut exact = |w: f64| magnitude(f(w));
    for i in 1..count.saturating_sub(1) {
        let (before, here, after) = (amplitudes[i - 1], amplitudes[i], amplitudes[i + 1]);
        let (lo, hi) = (omegas[i - 1], omegas[i + 1]);
        if here > before && here >= after {
            let (omega, height) = golden(&mut exact, lo, hi, true);
            let half_power = half_power_points(&mut exact, omegas, amplitudes, omega, height);
            let bandwidth = half_power.map(|(a, b)| b - a);
            peaks.push(Peak {
                output: output.to_string(),
                omega,
                amplitude: height,
                bandwidth,
                zeta: bandwidth.map(|b| b / (2.0 * omega)),
                half_power,
            });
        } else if here < before && here <= after {
            let (omega, depth) = golden(&mut exact, lo, hi, false);
            minima.push(Antiresonance {
                output: output.to_string(),
                omega,
                amplitude: depth,
            });
        }
    }
    (peaks, minima)
}

/// Where |X| falls to peak/√2 on each side of a peak at `omega`, walking
/// the samples outwards and bisecting the bracketing interval; `None` on a
/// side that reaches the end of the sweep or a higher value first.
fn half_power_points(
    f: &mut dyn FnMut(f64) -> f64,
    omegas: &[f64],
    amplitudes: &[f64],
    omega: f64,
    height: f64,
) -> Option<(f64, f64)> {
    if !height.is_finite() {
        return None;
    }
    let level = height / std::f64::consts::SQRT_2;
    let mut side = |towards_lower: bool| -> Option<f64> {
        let mut previous = omega;
        let samples: Box<dyn Iterator<Item = (&f64, &f64)>> = if towards_lower {
            Box::new(
                omegas
                    .iter()
                    .zip(amplitudes)
                    .rev()
                    .filter(|(w, _)| **w < omega),
            )
        } else {
            Box::new(omegas.iter().zip(amplitudes).filter(|(w, _)| **w > omega))
        };
        for (&w, &a) in samples {
            if a > height {
                return None;
            }
            if a < level {
                return Some(crossing(f, previous, w, level));
            }
            previous = w;
        }
        None
    };
    let lower = side(true)?;
    let upper = side(false)?;
    Some((lower, upper))
}
