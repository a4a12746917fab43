//! Identification of damping and frequency from a measured free decay
//! (`vib identify`): the result types, the logarithmic decrement and the
//! derived ζ, ω_d, ω_n and period, and the viscous/Coulomb verdict. Reading
//! the CSV is [`samples`], finding the crests [`peaks`]; the text report is
//! `report::identify`.

mod compare;
mod peaks;
mod problem;
mod samples;
#[cfg(test)]
mod tests;

use serde::Serialize;

pub use compare::{CompareError, ModelComparison, compare_with_model};
use peaks::find_peaks;
pub use problem::{IdentifyError, IdentifyProblem};
use samples::read_samples;

/// Extremes whose height is below this fraction of the tallest are
/// ignored: near the end of a decay they are dominated by noise (a ζ = 0.25
/// decay still gives four crests and troughs above it).
const PEAK_THRESHOLD_FRACTION: f64 = 0.05;

/// The fewest crests and troughs an identification uses (§4).
const MIN_EXTREMES: usize = 3;

/// Peaks must also stand this many noise standard deviations above zero.
const NOISE_THRESHOLD_FACTOR: f64 = 5.0;

/// A crest is fitted over a window across which it falls by this many noise
/// standard deviations.
const WINDOW_NOISE_FACTOR: f64 = 6.0;

/// One decay model fits the crests this many times better (in the sum of
/// squared residuals) than the other before the verdict names it.
const VERDICT_RATIO: f64 = 4.0;

/// Crests falling by less than this fraction from first to last cannot tell
/// an exponential from a straight line.
const MIN_VERDICT_FALL: f64 = 0.15;

/// Minimum, maximum and standard deviation of a set of per-cycle estimates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spread {
    /// The individual estimates, one per pair of successive peaks, in order.
    pub values: Vec<f64>,
    /// Smallest estimate.
    pub min: f64,
    /// Largest estimate.
    pub max: f64,
    /// Sample standard deviation (n − 1 in the denominator); `None` for a
    /// single estimate.
    pub std_dev: Option<f64>,
}

/// Which damping the crests' decay points to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Equal successive decrements δ_i: the crests fall geometrically.
    Viscous,
    /// Equal successive drops: the crests fall on a straight line.
    Coulomb,
    /// The extremes grow: negative damping (ζ < 0).
    Growing,
    /// Neither fits clearly better (too few crests, too little decay, noise).
    Unclear,
}

/// The result of identifying a free decay. Serialises with the keys of the
/// spec (`peaks`, `delta`, `zeta`, `omega_d`, `omega_n`, `period`) first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identification {
    /// The crests and troughs used, as `[t, x]` with x measured from the
    /// equilibrium (s, signal units; troughs negative), each refined by a
    /// parabola through the samples about it (the first sample as it is,
    /// where the record starts at an extreme).
    pub peaks: Vec<[f64; 2]>,
    /// Logarithmic decrement per cycle δ = (2/n) ln(|x_0|/|x_n|) over the
    /// n + 1 extremes (n half cycles).
    pub delta: f64,
    /// Damping ratio ζ = δ/√(4π² + δ²).
    pub zeta: f64,
    /// Damped angular frequency ω_d = π / mean spacing of the extremes (rad/s).
    pub omega_d: f64,
    /// Undamped angular frequency ω_n = ω_d/√(1 − ζ²) (rad/s).
    pub omega_n: f64,
    /// Damped period 2π/ω_d (s).
    pub period: f64,
    /// Name of the signal column analysed.
    pub column: String,
    /// Equilibrium level the peaks are measured from (signal units): the
    /// signal's mean, refined from the successive crests and troughs.
    pub equilibrium: f64,
    /// Number of extremes used.
    pub n_peaks: usize,
    /// Successive decrements per cycle δ_i = 2 ln(|x_i|/|x_{i+1}|), one per
    /// half cycle: equal for viscous damping.
    pub delta_spread: Spread,
    /// Successive drops per cycle 2(|x_i| − |x_{i+1}|), one per half cycle:
    /// equal for Coulomb friction.
    pub drop_spread: Spread,
    /// The unit the time column was written in (`s`, `ms`, …); every time
    /// above is in seconds.
    pub time_unit: String,
    /// With a Coulomb verdict, the fall of the crests per cycle (signal
    /// units; the slope of a straight line through them), else `None`.
    pub drop_per_cycle: Option<f64>,
    /// With a Coulomb verdict, the friction force per unit stiffness F/k =
    /// drop/4 (signal units), else `None`.
    pub friction_per_stiffness: Option<f64>,
    /// Viscous, Coulomb, growing or unclear, from which decay fits the extremes.
    pub verdict: Verdict,
}

/// Identifies the damping ratio and frequencies of a measured free decay.
///
/// `csv_text` is a CSV file with a header row, time in the first column: in
/// seconds, or in the unit its header names (`t_ms`, `time [ms]`, `t (s)`).
/// `column` names the signal column; `None` takes the second column.
pub fn identify(csv_text: &str, column: Option<&str>) -> Result<Identification, IdentifyError> {
    let samples = read_samples(csv_text, column)?;
    let mean = mean_of(&samples.signal);
    let centred: Vec<f64> = samples.signal.iter().map(|x| x - mean).collect();
    if !mean.is_finite() || centred.iter().any(|x| !x.is_finite()) {
        return Err(IdentifyError::new(
            None,
            Some(&samples.column),
            IdentifyProblem::TooLarge,
        ));
    }
    let (peaks, offset) = find_peaks(&samples.time, &centred);
    if peaks.len() < MIN_EXTREMES {
        return Err(IdentifyError::new(
            None,
            Some(&samples.column),
            IdentifyProblem::TooFewPeaks { found: peaks.len() },
        ));
    }
    let mut result = from_peaks(peaks, samples.column, mean + offset);
    result.time_unit = samples.time_unit;
    let all_finite = [
        result.delta,
        result.zeta,
        result.omega_d,
        result.omega_n,
        result.period,
    ]
    .iter()
    .chain(result.delta_spread.values.iter())
    .chain(result.drop_spread.values.iter())
    .all(|x| x.is_finite());
    if !all_finite {
        return Err(IdentifyError::new(
            None,
            Some(&result.column),
            IdentifyProblem::NotProcessable,
        ));
    }
    Ok(result)
}

/// Sum of squared residuals of the least-squares line through (i, y_i),
/// and its slope.
fn line_fit(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean_i = (n - 1.0) / 2.0;
    let mean_y = values.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, y) in values.iter().enumerate() {
        let di = i as f64 - mean_i;
        sxy += di * (y - mean_y);
        sxx += di * di;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let ssr = values
        .iter()
        .enumerate()
        .map(|(i, y)| (y - (mean_y + slope * (i as f64 - mean_i))).powi(2))
        .sum();
    (ssr, slope)
}

/// The verdict from the heights |x_i| of successive extremes (half a cycle
/// apart), and the drop per cycle of the straight line through them.
/// Viscous damping makes ln |x_i| a straight line in i (equal δ_i), Coulomb
/// friction |x_i| itself (equal drops); each model is fitted and its
/// residuals compared in x, and the verdict goes to the one that fits
/// [`VERDICT_RATIO`] times better. Heights that rise by [`MIN_VERDICT_FALL`]
/// or more are `growing`. With fewer than four extremes, or extremes that
/// fall too little to tell the curves apart, it is unclear.
fn verdict_of(heights: &[f64]) -> (Verdict, f64) {
    let (linear_ssr, slope) = line_fit(heights);
    let drop = -2.0 * slope;
    let (Some(first), Some(last)) = (heights.first(), heights.last()) else {
        return (Verdict::Unclear, drop);
    };
    if heights.iter().all(|h| *h > 0.0) && last / first - 1.0 >= MIN_VERDICT_FALL {
        return (Verdict::Growing, drop);
    }
    if heights.len() < 4
        || heights.iter().any(|h| *h <= 0.0)
        || 1.0 - last / first < MIN_VERDICT_FALL
    {
        return (Verdict::Unclear, drop);
    }
    let logs: Vec<f64> = heights.iter().map(|h| h.ln()).collect();
    let (_, log_slope) = line_fit(&logs);
    let n = logs.len() as f64;
    let mean_i = (n - 1.0) / 2.0;
    let mean_log = logs.iter().sum::<f64>() / n;
    let exponential_ssr: f64 = heights
        .iter()
        .enumerate()
        .map(|(i, h)| (h - (mean_log + log_slope * (i as f64 - mean_i)).exp()).powi(2))
        .sum();
    let scale = first * first * 1e-24;
    let verdict = if linear_ssr > VERDICT_RATIO * exponential_ssr.max(scale) {
        Verdict::Viscous
    } else if exponential_ssr > VERDICT_RATIO * linear_ssr.max(scale) {
        Verdict::Coulomb
    } else {
        Verdict::Unclear
    };
    (verdict, drop)
}

/// Mean computed on scaled values so that large inputs do not overflow.
fn mean_of(values: &[f64]) -> f64 {
    let scale = values.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if scale == 0.0 || values.is_empty() {
        return 0.0;
    }
    let sum: f64 = values.iter().map(|x| x / scale).sum();
    sum / values.len() as f64 * scale
}

fn from_peaks(peaks: Vec<[f64; 2]>, column: String, equilibrium: f64) -> Identification {
    let n_peaks = peaks.len();
    let half_cycles = n_peaks.saturating_sub(1).max(1) as f64;
    let (first, last) = match (peaks.first(), peaks.last()) {
        (Some(f), Some(l)) => (*f, *l),
        _ => ([0.0; 2], [0.0; 2]),
    };
    let delta = 2.0 * (first[1].abs() / last[1].abs()).ln() / half_cycles;
    let zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    let mean_spacing = (last[0] - first[0]) / half_cycles;
    let omega_d = std::f64::consts::PI / mean_spacing;
    let omega_n = omega_d / (1.0 - zeta * zeta).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega_d;
    let decrements = peaks.windows(2).map(|w| match w {
        [a, b] => 2.0 * (a[1].abs() / b[1].abs()).ln(),
        _ => f64::NAN,
    });
    let drops = peaks.windows(2).map(|w| match w {
        [a, b] => 2.0 * (a[1].abs() - b[1].abs()),
        _ => f64::NAN,
    });
    let heights: Vec<f64> = peaks.iter().map(|p| p[1].abs()).collect();
    let (verdict, drop) = verdict_of(&heights);
    let coulomb = verdict == Verdict::Coulomb;
    // Dry friction does not change the frequency of the oscillation:
    // ω_n from ζ would pretend a viscous damping that is not there.
    let omega_n = if coulomb { omega_d } else { omega_n };
    Identification {
        delta,
        zeta,
        omega_d,
        omega_n,
        period,
        column,
        equilibrium,
        n_peaks,
        delta_spread: spread(decrements.collect()),
        drop_spread: spread(drops.collect()),
        peaks,
        time_unit: "s".to_string(),
        drop_per_cycle: coulomb.then_some(drop),
        friction_per_stiffness: coulomb.then_some(drop / 4.0),
        verdict,
    }
}

fn spread(values: Vec<f64>) -> Spread {
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let count = values.len() as f64;
    let std_dev = (values.len() >= 2).then(|| {
        let mean = values.iter().sum::<f64>() / count;
        let squares: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
        (squares / (count - 1.0)).sqrt()
    });
    Spread {
        values,
        min,
        max,
        std_dev,
    }
}
