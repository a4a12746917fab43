//! Crests and troughs of a centred free decay: lobes between zero
//! crossings, each extremum refined by a least-squares parabola, and the
//! residual offset of the equilibrium level.

use super::{NOISE_THRESHOLD_FACTOR, PEAK_THRESHOLD_FRACTION, WINDOW_NOISE_FACTOR};

/// A refined extremum of the centred signal.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Extremum {
    time: f64,
    value: f64,
    is_crest: bool,
}

/// A run of samples on one side of zero: `first..=last`, with its extreme
/// sample.
struct Lobe {
    first: usize,
    last: usize,
    extreme: usize,
    is_crest: bool,
}

/// Crests and troughs of a zero-mean signal, in time order. Each lobe (a run
/// of samples of one sign) contributes at most one extremum, so noise
/// wiggles near a crest count once; lobes cut off by the start or end of
/// the record, or smaller than the threshold, are dropped.
fn find_extrema(time: &[f64], signal: &[f64]) -> Vec<Extremum> {
    let lobes: Vec<Lobe> = split_lobes(signal)
        .into_iter()
        .filter(|lobe| holds_its_extreme(signal, lobe))
        .collect();
    let tallest = lobes
        .iter()
        .filter_map(|lobe| signal.get(lobe.extreme))
        .fold(0.0_f64, |m, &x| m.max(x.abs()));
    let noise = noise_level(signal);
    let threshold = (PEAK_THRESHOLD_FRACTION * tallest).max(NOISE_THRESHOLD_FACTOR * noise);
    lobes
        .iter()
        .filter(|lobe| {
            signal
                .get(lobe.extreme)
                .is_some_and(|x| x.abs() >= threshold)
        })
        .filter_map(|lobe| refine_extremum(time, signal, lobe, noise))
        .collect()
}

/// Whether a lobe's extreme is a true crest (or trough) of the record: an
/// interior lobe always; a lobe cut off by the start or end of the record
/// only if the signal at the cut is at most half the extreme, so the crest
/// lies well inside and is not an artefact of the cut, or if the record
/// starts at its extreme (a decay released from rest: the first sample is
/// the first crest).
fn holds_its_extreme(signal: &[f64], lobe: &Lobe) -> bool {
    let Some(extreme) = signal.get(lobe.extreme).map(|x| x.abs()) else {
        return false;
    };
    if lobe.extreme == 0 && starts_at_rest(signal) {
        return true;
    }
    let cut_is_low = |index: usize| signal.get(index).is_some_and(|x| x.abs() <= 0.5 * extreme);
    let start_ok = lobe.first > 0 || cut_is_low(0);
    let end_ok = lobe.last + 1 < signal.len() || cut_is_low(lobe.last);
    start_ok && end_ok
}

/// Whether the record starts at an extreme: the parabola through its first
/// three samples (equally spaced) has its vertex within a tenth of a
/// sample of the first (further out, extrapolating the parabola places the
/// extreme worse than leaving it out does). A record that starts moving does not (its slope at the
/// start is as large as the next one).
fn starts_at_rest(signal: &[f64]) -> bool {
    starting_vertex(signal).is_some()
}

/// The vertex (u in samples from the first, value) of the parabola through
/// the first three samples, when it lies within [`START_VERTEX`] samples of
/// the first and curves back toward zero.
fn starting_vertex(signal: &[f64]) -> Option<(f64, f64)> {
    let [a, b, c] = match signal.get(..3) {
        Some(&[a, b, c]) => [a, b, c],
        _ => return None,
    };
    // y = a + p u + q u² through u = 0, 1, 2.
    let q = (a - 2.0 * b + c) / 2.0;
    let p = b - a - q;
    let u = -p / (2.0 * q);
    (q * a < 0.0 && u.abs() <= START_VERTEX).then_some((u, a + p * u + q * u * u))
}

/// How far (in samples) from the first sample a starting extreme may lie.
const START_VERTEX: f64 = 0.1;

/// A robust estimate of the standard deviation of white measurement noise:
/// the median absolute second difference, which a smooth, finely sampled
/// signal barely contributes to (Var Δ²y = 6σ² for white noise; the median
/// of |N(0, s)| is 0.6745 s).
fn noise_level(signal: &[f64]) -> f64 {
    let mut second_differences: Vec<f64> = signal
        .windows(3)
        .filter_map(|w| match w {
            [a, b, c] => Some((a - 2.0 * b + c).abs()),
            _ => None,
        })
        .collect();
    if second_differences.is_empty() {
        return 0.0;
    }
    let middle = second_differences.len() / 2;
    let (_, median, _) = second_differences.select_nth_unstable_by(middle, f64::total_cmp);
    *median / (0.6745 * 6.0_f64.sqrt())
}

fn split_lobes(signal: &[f64]) -> Vec<Lobe> {
    let mut lobes = Vec::new();
    let mut current: Option<Lobe> = None;
    for (index, &value) in signal.iter().enumerate() {
        let side = if value > 0.0 {
            Some(true)
        } else if value < 0.0 {
            Some(false)
        } else {
            None
        };
        match (&mut current, side) {
            (Some(lobe), Some(is_crest)) if lobe.is_crest == is_crest => {
                lobe.last = index;
                let more_extreme = signal
                    .get(lobe.extreme)
                    .is_some_and(|&best| if is_crest { value > best } else { value < best });
                if more_extreme {
                    lobe.extreme = index;
                }
            }
            (_, side) => {
                lobes.extend(current.take());
                current = side.map(|is_crest| Lobe {
                    first: index,
                    last: index,
                    extreme: index,
                    is_crest,
                });
            }
        }
    }
    lobes.extend(current);
    lobes
}

/// Refines a lobe's extreme sample with a least-squares parabola through
/// the samples around it: its two neighbours on clean data (the parabola
/// through three samples), widening on noisy data until the crest falls by
/// a few noise levels across the window (at most ±60° of phase, a third of
/// the lobe's duration either side) so the fit averages the noise out.
/// `None` if the extreme sample is not a local extremum.
fn refine_extremum(time: &[f64], signal: &[f64], lobe: &Lobe, noise: f64) -> Option<Extremum> {
    let sign = if lobe.is_crest { 1.0 } else { -1.0 };
    let centre = lobe.extreme;
    let t_centre = *time.get(centre)?;
    let y_centre = *signal.get(centre)? * sign;
    if centre == 0 {
        // The record starts at its extreme: the parabola through the first
        // three samples places it (the samples are taken as equally spaced).
        let (u, value) = starting_vertex(signal)?;
        let step = time.get(1)? - t_centre;
        return Some(Extremum {
            time: t_centre + u * step,
            value,
            is_crest: lobe.is_crest,
        });
    }
    let before = centre.checked_sub(1)?;
    if *signal.get(before)? * sign >= y_centre || *signal.get(centre + 1)? * sign > y_centre {
        return None;
    }
    // A crest y_c cos θ falls by y_c (1 − cos θ) over ±θ of phase.
    let relative_drop = (WINDOW_NOISE_FACTOR * noise / y_centre).min(0.5);
    let half_phase = (1.0 - relative_drop).acos();
    let half_width =
        (time.get(lobe.last)? - time.get(lobe.first)?) * half_phase / std::f64::consts::PI;
    let mut first = before;
    while first > lobe.first
        && time
            .get(first - 1)
            .is_some_and(|&t| t_centre - t <= half_width)
    {
        first -= 1;
    }
    let mut last = centre + 1;
    while last < lobe.last
        && time
            .get(last + 1)
            .is_some_and(|&t| t - t_centre <= half_width)
    {
        last += 1;
    }
    let window_t = time.get(first..=last)?;
    let window_y = signal.get(first..=last)?;
    let scale = window_t
        .iter()
        .fold(0.0_f64, |m, &t| m.max((t - t_centre).abs()));
    // Fit y·sign − y_centre = c + p u + q u² with u = (t − t_centre)/scale.
    let mut moments = [0.0_f64; 5];
    let mut rhs = [0.0_f64; 3];
    for (&t, &y) in window_t.iter().zip(window_y) {
        let u = (t - t_centre) / scale;
        let dy = y * sign - y_centre;
        let powers = [1.0, u, u * u, u * u * u, u * u * u * u];
        for (moment, power) in moments.iter_mut().zip(powers) {
            *moment += power;
        }
        for (r, power) in rhs.iter_mut().zip(powers) {
            *r += dy * power;
        }
    }
    let [s0, s1, s2, s3, s4] = moments;
    let normal = [[s0, s1, s2], [s1, s2, s3], [s2, s3, s4]];
    let fallback = Extremum {
        time: t_centre,
        value: y_centre * sign,
        is_crest: lobe.is_crest,
    };
    let Some([c, p, q]) = solve_3x3(normal, rhs) else {
        return Some(fallback);
    };
    if q.is_nan() || q >= 0.0 {
        return Some(fallback);
    }
    let u_min = (window_t.first()? - t_centre) / scale;
    let u_max = (window_t.last()? - t_centre) / scale;
    let vertex = (-p / (2.0 * q)).clamp(u_min, u_max);
    let value = y_centre + c + p * vertex + q * vertex * vertex;
    Some(Extremum {
        time: t_centre + vertex * scale,
        value: value * sign,
        is_crest: lobe.is_crest,
    })
}

/// Cramer's rule; `None` when the system is singular.
fn solve_3x3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let mut solution = [0.0; 3];
    for (column, x) in solution.iter_mut().enumerate() {
        let mut m = a;
        for (row, value) in m.iter_mut().zip(b) {
            row[column] = value;
        }
        *x = det(m) / d;
    }
    solution.iter().all(|x| x.is_finite()).then_some(solution)
}

/// The equilibrium level left after removing the mean. The mean of a
/// decaying record is not its equilibrium; successive extrema of a viscous
/// decay satisfy e_k − b = −ρ (e_(k−1) − b), so a straight-line fit of e_k
/// against e_(k−1) gives b. Zero when that fit is not trustworthy: fewer
/// than two pairs, no alternation, or a shift of more than half the
/// tallest extremum.
fn residual_offset(extrema: &[Extremum]) -> f64 {
    let pairs: Vec<(f64, f64)> = extrema
        .windows(2)
        .filter_map(|w| match w {
            [a, b] if a.is_crest != b.is_crest => Some((a.value, b.value)),
            _ => None,
        })
        .collect();
    if pairs.len() < 2 {
        return 0.0;
    }
    let count = pairs.len() as f64;
    let mean_x = pairs.iter().map(|p| p.0).sum::<f64>() / count;
    let mean_y = pairs.iter().map(|p| p.1).sum::<f64>() / count;
    let sxx: f64 = pairs.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = pairs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    let slope = sxy / sxx;
    let intercept = mean_y - slope * mean_x;
    let offset = intercept / (1.0 - slope);
    let tallest = pairs
        .iter()
        .flat_map(|&(a, b)| [a.abs(), b.abs()])
        .fold(0.0, f64::max);
    if slope < 0.0 && offset.is_finite() && offset.abs() <= 0.5 * tallest {
        offset
    } else {
        0.0
    }
}

/// The crests and troughs of the centred signal, measured from the refined
/// equilibrium, as `[t, x]` (troughs negative), and that equilibrium's
/// offset from the mean. The lobes are
/// split again about each refined equilibrium, since a mean far from it
/// (a heavily damped record) can hide the later crests.
pub(super) fn find_peaks(time: &[f64], signal: &[f64]) -> (Vec<[f64; 2]>, f64) {
    const PASSES: usize = 4;
    let mut offset = 0.0;
    let mut shifted = signal.to_vec();
    let mut extrema = find_extrema(time, &shifted);
    for _ in 1..PASSES {
        let correction = residual_offset(&extrema);
        if correction == 0.0 {
            break;
        }
        offset += correction;
        for (y, x) in shifted.iter_mut().zip(signal) {
            *y = x - offset;
        }
        extrema = find_extrema(time, &shifted);
    }
    let peaks = extrema.iter().map(|e| [e.time, e.value]).collect();
    (peaks, offset)
}
