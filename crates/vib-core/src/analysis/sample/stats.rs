//! The statistics of a sampling run, from its samples in index order (so a
//! merged run gives the one run's numbers exactly): per mode the mean,
//! standard deviation (n − 1) and the 5 %, 50 %, 95 % quantiles (linear
//! interpolation between order statistics, NumPy's default) of ω_n, f_n
//! and ζ; each label's share with its 95 % Wilson score interval; and the
//! Spearman rank correlation (ties ranked by their mean rank) of each
//! sampled parameter with each mode's ω_n.

use super::{SampleResult, SampleRun};
use crate::analysis::study::PointLabel;

/// The normal quantile of 97.5 %: the 95 % interval's z.
const Z_95: f64 = 1.959_963_984_540_054;

/// The statistics of one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Statistics {
    /// How many samples had a value.
    pub count: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1; 0 for one sample).
    pub sd: f64,
    /// 5 % quantile.
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
}

/// One mode's statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSummary {
    /// ω_n (rad/s).
    pub omega_n: Option<Statistics>,
    /// f_n (Hz).
    pub f_n: Option<Statistics>,
    /// ζ.
    pub zeta: Option<Statistics>,
    /// Per sampled parameter, its Spearman correlation with ω_n (`None`
    /// where either does not vary).
    pub sensitivity: Vec<(String, Option<f64>)>,
}

/// A label's share of the samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelShare {
    /// The label.
    pub label: PointLabel,
    /// How many samples.
    pub count: usize,
    /// The share.
    pub p: f64,
    /// The 95 % Wilson score interval.
    pub ci: [f64; 2],
}

/// The statistics of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// How many samples were analysed.
    pub count: usize,
    /// Per mode (as many as the most modes of any sample).
    pub modes: Vec<ModeSummary>,
    /// Each label present, most stable first.
    pub labels: Vec<LabelShare>,
}

/// The quantile `p` of sorted values (linear interpolation, NumPy's default).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let Some(last) = sorted.len().checked_sub(1) else {
        return f64::NAN;
    };
    let h = p * last as f64;
    let below = h.floor() as usize;
    let above = (below + 1).min(last);
    let (Some(&lo), Some(&hi)) = (sorted.get(below), sorted.get(above)) else {
        return f64::NAN;
    };
    lo + (h - below as f64) * (hi - lo)
}

/// The statistics of `values` (in sample order), or `None` when empty.
pub fn statistics(values: &[f64]) -> Option<Statistics> {
    if values.is_empty() {
        return None;
    }
    let count = values.len();
    let mean = values.iter().sum::<f64>() / count as f64;
    let sd = if count > 1 {
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (count - 1) as f64).sqrt()
    } else {
        0.0
    };
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    Some(Statistics {
        count,
        mean,
        sd,
        q05: quantile(&sorted, 0.05),
        q50: quantile(&sorted, 0.5),
        q95: quantile(&sorted, 0.95),
    })
}

/// The 95 % Wilson score interval of `successes` out of `n`.
pub fn wilson(successes: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let n = n as f64;
    let p = successes as f64 / n;
    let z2 = Z_95 * Z_95;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = Z_95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denominator;
    // The interval reaches 0 (1) exactly when no (every) sample succeeds.
    let lo = if successes == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if p == 1.0 {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    [lo, hi]
}

/// The ranks of `values` (1-based), ties given their mean rank.
fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
    let mut out = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        let rank = (start + end + 1) as f64 / 2.0;
        for &k in &order[start..end] {
            out[k] = rank;
        }
        start = end;
    }
    out
}

/// Spearman's rank correlation of paired values; `None` when either side
/// has no spread.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let n = rx.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let mut sxy = 0.0;
    let mut sxx = 0.0;
    let mut syy = 0.0;
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// The values of one quantity of mode `k`, in sample order.
fn column(
    samples: &[SampleResult],
    k: usize,
    pick: fn(&super::ModeValues) -> Option<f64>,
) -> Vec<f64> {
    samples
        .iter()
        .filter_map(|s| s.modes.get(k).and_then(pick))
        .filter(|v| v.is_finite())
        .collect()
}

/// The statistics of a run.
pub fn summarise(run: &SampleRun) -> Summary {
    let samples = &run.samples;
    let mode_count = samples.iter().map(|s| s.modes.len()).max().unwrap_or(0);
    let modes = (0..mode_count)
        .map(|k| {
            let sensitivity = run
                .distributions
                .iter()
                .enumerate()
                .map(|(p, d)| {
                    let (xs, ys): (Vec<f64>, Vec<f64>) = samples
                        .iter()
                        .filter_map(|s| {
                            let w = s.modes.get(k)?.omega_n.filter(|v| v.is_finite())?;
                            Some((*s.parameters.get(p)?, w))
                        })
                        .unzip();
                    (d.name.clone(), spearman(&xs, &ys))
                })
                .collect();
            ModeSummary {
                omega_n: statistics(&column(samples, k, |m| m.omega_n)),
                f_n: statistics(&column(samples, k, |m| m.f_n)),
                zeta: statistics(&column(samples, k, |m| m.zeta)),
                sensitivity,
            }
        })
        .collect();
    let mut counts: Vec<(PointLabel, usize)> = Vec::new();
    for s in samples {
        match counts.iter_mut().find(|(l, _)| *l == s.label) {
            Some((_, c)) => *c += 1,
            None => counts.push((s.label, 1)),
        }
    }
    counts.sort_by_key(|(l, _)| l.rank());
    let n = samples.len();
    Summary {
        count: n,
        modes,
        labels: counts
            .into_iter()
            .map(|(label, count)| LabelShare {
                label,
                count,
                p: count as f64 / n.max(1) as f64,
                ci: wilson(count, n),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.5), 3.0);
        // numpy.quantile([1,2,3,4,5], 0.05) = 1.2
        assert!((quantile(&v, 0.05) - 1.2).abs() < 1e-15);
        assert!((quantile(&v, 0.95) - 4.8).abs() < 1e-15);
    }

    #[test]
    fn wilson_interval_of_known_cases() {
        // 0 of 10: [0, z²/(n + z²)] = [0, 0.27754]
        let [lo, hi] = wilson(0, 10);
        assert_eq!(lo, 0.0);
        assert!((hi - Z_95 * Z_95 / (10.0 + Z_95 * Z_95)).abs() < 1e-15);
        // 50 of 100: centre 0.5, half width from the closed form.
        let [lo, hi] = wilson(50, 100);
        assert!((lo + hi - 1.0).abs() < 1e-15);
        // Wilson (1927) by hand: 0.5 + 1.96·√(0.0025 + z²/4e4)/(1 + z²/100).
        assert!((hi - 0.596_168_469_634_004_4).abs() < 1e-12);
    }

    #[test]
    fn spearman_of_monotone_and_tied_values() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(spearman(&x, &[10.0, 20.0, 30.0, 40.0]), Some(1.0));
        assert_eq!(spearman(&x, &[4.0, 3.0, 2.0, 1.0]), Some(-1.0));
        assert_eq!(spearman(&x, &[1.0, 1.0, 1.0, 1.0]), None);
        // scipy.stats.spearmanr([1,2,3,4], [1,2,2,3]) = 0.9486832980505138
        let r = spearman(&x, &[1.0, 2.0, 2.0, 3.0]).unwrap_or(0.0);
        assert!((r - 0.948_683_298_050_513_8).abs() < 1e-12);
    }
}
