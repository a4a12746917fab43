//! Identification of damping and frequency from a measured free decay
//! (`vib identify`): CSV parsing, peak picking, logarithmic decrement and
//! the derived ζ, ω_d, ω_n and period, plus the plain-text report.

use std::fmt;

use serde::Serialize;

/// Peaks whose height is below this fraction of the tallest peak are
/// ignored: near the end of a decay they are dominated by noise.
const PEAK_THRESHOLD_FRACTION: f64 = 0.1;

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

/// Names longer than this are not compared for a did-you-mean hint, which
/// keeps the edit-distance cost bounded on hostile input.
const MAX_SUGGESTION_NAME_CHARS: usize = 64;

/// A refusal to identify, located in the CSV where possible.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", locate(*.line, .column.as_deref(), .message))]
pub struct IdentifyError {
    /// 1-based line of the CSV text the problem is on, if it is on one.
    pub line: Option<usize>,
    /// Name of the column the problem is in, if it is in one.
    pub column: Option<String>,
    /// What is wrong, in words.
    pub message: String,
}

impl IdentifyError {
    fn new(line: Option<usize>, column: Option<&str>, message: impl Into<String>) -> Self {
        IdentifyError {
            line,
            column: column.map(str::to_owned),
            message: message.into(),
        }
    }
}

fn locate(line: Option<usize>, column: Option<&str>, message: &str) -> String {
    match (line, column) {
        (Some(line), Some(column)) => format!("line {line}, column '{column}': {message}"),
        (Some(line), None) => format!("line {line}: {message}"),
        (None, Some(column)) => format!("column '{column}': {message}"),
        (None, None) => message.to_owned(),
    }
}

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
    /// Neither fits clearly better (too few crests, too little decay, noise).
    Unclear,
}

/// The result of identifying a free decay. Serialises with the keys of the
/// spec (`peaks`, `delta`, `zeta`, `omega_d`, `omega_n`, `period`) first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identification {
    /// The peaks used, as `[t, x]` with x measured from the signal's mean
    /// (s, signal units), each refined by a parabola through three samples.
    pub peaks: Vec<[f64; 2]>,
    /// Logarithmic decrement δ = (1/n) ln(x_0/x_n) over the n + 1 peaks.
    pub delta: f64,
    /// Damping ratio ζ = δ/√(4π² + δ²).
    pub zeta: f64,
    /// Damped angular frequency ω_d = 2π / mean peak spacing (rad/s).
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
    /// Number of peaks used.
    pub n_peaks: usize,
    /// Successive decrements δ_i = ln(x_i/x_{i+1}): equal for viscous damping.
    pub delta_spread: Spread,
    /// Successive amplitude drops x_i − x_{i+1}: equal for Coulomb friction.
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
    /// Viscous, Coulomb or unclear, from which decay fits the crests.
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
            "the values are too large to process",
        ));
    }
    let (peaks, offset) = find_peaks(&samples.time, &centred);
    if peaks.len() < 2 {
        return Err(IdentifyError::new(
            None,
            Some(&samples.column),
            format!(
                "found {} peak(s) standing above the noise; at least two are needed \
                 (is this a free decay?)",
                peaks.len()
            ),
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
            "the values are too large or too close together to process",
        ));
    }
    Ok(result)
}

/// The two columns that matter, parsed and checked; time in seconds.
struct Samples {
    column: String,
    time_unit: String,
    time: Vec<f64>,
    signal: Vec<f64>,
}

fn read_samples(csv_text: &str, column: Option<&str>) -> Result<Samples, IdentifyError> {
    let text = csv_text.strip_prefix('\u{feff}').unwrap_or(csv_text);
    if text.trim().is_empty() {
        return Err(IdentifyError::new(None, None, "the file is empty"));
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(csv_error)?
        .iter()
        .map(str::to_owned)
        .collect();
    let header_line = 1;
    if header.len() < 2 {
        let semicolons = header.first().is_some_and(|h| h.contains(';'));
        return Err(IdentifyError::new(
            Some(header_line),
            None,
            format!(
                "the header has {} column(s); need time in the first column and at \
                 least one signal column{}",
                header.len(),
                if semicolons {
                    "; the file looks ';'-separated: vib reads comma-separated values \
                     (replace ';' by ',', and a decimal comma by '.')"
                } else {
                    ""
                }
            ),
        ));
    }
    let signal_index = select_column(&header, column)?;
    let (time_name, signal_name) = match (header.first(), header.get(signal_index)) {
        (Some(t), Some(x)) => (t.clone(), x.clone()),
        _ => return Err(IdentifyError::new(Some(header_line), None, "bad header")),
    };

    let (time_unit, time_scale) = time_unit_of(&time_name)
        .map_err(|message| IdentifyError::new(Some(header_line), Some(&time_name), message))?;
    let mut time = Vec::new();
    let mut signal = Vec::new();
    let mut previous_time: Option<(f64, usize)> = None;
    for record in reader.records() {
        let record = record.map_err(csv_error)?;
        let line = record_line(&record);
        if record.len() != header.len() {
            return Err(IdentifyError::new(
                line,
                None,
                format!(
                    "{} field(s), but the header has {}",
                    record.len(),
                    header.len()
                ),
            ));
        }
        let t = parse_value(record.get(0), line, &time_name)?;
        let x = parse_value(record.get(signal_index), line, &signal_name)?;
        if let Some((t_prev, line_prev)) = previous_time
            && t <= t_prev
        {
            return Err(IdentifyError::new(
                line,
                Some(&time_name),
                format!(
                    "time {t} is not after {t_prev} on line {line_prev}; time must be \
                     strictly increasing"
                ),
            ));
        }
        previous_time = Some((t, line.unwrap_or(0)));
        time.push(t * time_scale);
        signal.push(x);
    }
    if time.is_empty() {
        return Err(IdentifyError::new(
            None,
            None,
            "the file has a header but no data rows",
        ));
    }
    Ok(Samples {
        column: signal_name,
        time_unit,
        time,
        signal,
    })
}

/// Time units a header may name, with their factor to seconds.
const TIME_UNITS: [(&str, f64); 8] = [
    ("s", 1.0),
    ("sec", 1.0),
    ("ms", 1e-3),
    ("us", 1e-6),
    ("µs", 1e-6),
    ("μs", 1e-6),
    ("ns", 1e-9),
    ("min", 60.0),
];

/// The unit a time column's header names, and its factor to seconds:
/// `time [ms]`, `t (ms)`, `t/ms`, `t_ms`, `t in ms`; seconds when it names
/// none. A bracketed unit that is no time unit is an error; a suffix that is
/// none is part of the name (`t_sample`).
fn time_unit_of(header: &str) -> Result<(String, f64), String> {
    let header = header.trim();
    let known = |unit: &str| {
        TIME_UNITS
            .iter()
            .find(|(name, _)| *name == unit)
            .map(|(name, scale)| ((*name).to_string(), *scale))
    };
    let bracketed = [('[', ']'), ('(', ')')].iter().find_map(|(open, close)| {
        let inner = header.strip_suffix(*close)?;
        let at = inner.rfind(*open)?;
        Some(inner[at + open.len_utf8()..].trim())
    });
    if let Some(unit) = bracketed {
        return known(unit).ok_or_else(|| {
            format!("the time column's unit '{unit}' is not a time unit (s, ms, us, ns, min)")
        });
    }
    let suffix = header
        .rfind(['_', '/', ' '])
        .map(|at| header[at + 1..].trim());
    Ok(suffix
        .and_then(known)
        .unwrap_or_else(|| ("s".to_string(), 1.0)))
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

/// The verdict from the crest heights, and the drop per cycle of the
/// straight line through them. Viscous damping makes ln x_i a straight line
/// in i (equal δ_i), Coulomb friction x_i itself (equal drops); each model is
/// fitted and its residuals compared in x, and the verdict goes to the one
/// that fits [`VERDICT_RATIO`] times better. With fewer than four crests, or
/// crests that fall too little to tell the curves apart, it is unclear.
fn verdict_of(heights: &[f64]) -> (Verdict, f64) {
    let (linear_ssr, slope) = line_fit(heights);
    let drop = -slope;
    let (Some(first), Some(last)) = (heights.first(), heights.last()) else {
        return (Verdict::Unclear, drop);
    };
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

fn csv_error(error: csv::Error) -> IdentifyError {
    let line = error
        .position()
        .and_then(|p| usize::try_from(p.line()).ok());
    IdentifyError::new(line, None, format!("malformed CSV: {error}"))
}

fn record_line(record: &csv::StringRecord) -> Option<usize> {
    record
        .position()
        .and_then(|p| usize::try_from(p.line()).ok())
}

fn parse_value(
    field: Option<&str>,
    line: Option<usize>,
    column: &str,
) -> Result<f64, IdentifyError> {
    let field = field.unwrap_or("");
    if field.is_empty() {
        return Err(IdentifyError::new(
            line,
            Some(column),
            "the value is missing",
        ));
    }
    match field.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(IdentifyError::new(
            line,
            Some(column),
            format!("'{}' is not a finite number", shorten(field)),
        )),
        Err(_) => Err(IdentifyError::new(
            line,
            Some(column),
            format!("'{}' is not a number", shorten(field)),
        )),
    }
}

/// Keeps error messages readable when a field is enormous.
fn shorten(text: &str) -> String {
    const MAX_CHARS: usize = 40;
    if text.chars().count() <= MAX_CHARS {
        text.to_owned()
    } else {
        let head: String = text.chars().take(MAX_CHARS).collect();
        format!("{head}…")
    }
}

/// Index of the signal column: the named one, or the second.
fn select_column(header: &[String], column: Option<&str>) -> Result<usize, IdentifyError> {
    let Some(name) = column else {
        return Ok(1);
    };
    let matches: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.as_str() == name)
        .map(|(i, _)| i)
        .collect();
    match matches.as_slice() {
        [0] => Err(IdentifyError::new(
            Some(1),
            Some(name),
            "this is the time column; name a signal column",
        )),
        [index] => Ok(*index),
        [] => {
            let list = header
                .iter()
                .skip(1)
                .map(|h| format!("'{}'", shorten(h)))
                .collect::<Vec<_>>()
                .join(", ");
            let hint = suggest(name, header.get(1..).unwrap_or(&[]))
                .map(|s| format!("; did you mean '{s}'?"))
                .unwrap_or_default();
            Err(IdentifyError::new(
                None,
                Some(&shorten(name)),
                format!("no such column; the signal columns are {list}{hint}"),
            ))
        }
        _ => Err(IdentifyError::new(
            Some(1),
            Some(name),
            "the header names this column more than once",
        )),
    }
}

/// The candidate closest to `name` by edit distance, if close enough.
fn suggest<'a>(name: &str, candidates: &'a [String]) -> Option<&'a str> {
    if name.chars().count() > MAX_SUGGESTION_NAME_CHARS {
        return None;
    }
    let limit = (name.chars().count() / 3).max(2);
    candidates
        .iter()
        .filter(|c| c.chars().count() <= MAX_SUGGESTION_NAME_CHARS)
        .map(|c| (edit_distance(&name.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c.as_str())
}

/// Levenshtein distance over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = Vec::with_capacity(b.len() + 1);
        current.push(i + 1);
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous
                .get(j)
                .map_or(usize::MAX, |d| d + usize::from(ca != *cb));
            let deletion = previous.get(j + 1).map_or(usize::MAX, |d| d + 1);
            let insertion = current.last().map_or(usize::MAX, |d| d + 1);
            current.push(substitution.min(deletion).min(insertion));
        }
        previous = current;
    }
    previous.last().copied().unwrap_or(0)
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
/// lies well inside and is not an artefact of the cut.
fn holds_its_extreme(signal: &[f64], lobe: &Lobe) -> bool {
    let Some(extreme) = signal.get(lobe.extreme).map(|x| x.abs()) else {
        return false;
    };
    let cut_is_low = |index: usize| signal.get(index).is_some_and(|x| x.abs() <= 0.5 * extreme);
    let start_ok = lobe.first > 0 || cut_is_low(0);
    let end_ok = lobe.last + 1 < signal.len() || cut_is_low(lobe.last);
    start_ok && end_ok
}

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

/// The crests of the centred signal, measured from the refined equilibrium,
/// as `[t, x]`, and that equilibrium's offset from the mean. The lobes are
/// split again about each refined equilibrium, since a mean far from it
/// (a heavily damped record) can hide the later crests.
fn find_peaks(time: &[f64], signal: &[f64]) -> (Vec<[f64; 2]>, f64) {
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
    let peaks = extrema
        .iter()
        .filter(|e| e.is_crest)
        .map(|e| [e.time, e.value])
        .collect();
    (peaks, offset)
}

fn from_peaks(peaks: Vec<[f64; 2]>, column: String, equilibrium: f64) -> Identification {
    let n_peaks = peaks.len();
    let cycles = (n_peaks - 1) as f64;
    let (first, last) = match (peaks.first(), peaks.last()) {
        (Some(f), Some(l)) => (*f, *l),
        _ => ([0.0; 2], [0.0; 2]),
    };
    let delta = (first[1] / last[1]).ln() / cycles;
    let zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    let mean_spacing = (last[0] - first[0]) / cycles;
    let omega_d = 2.0 * std::f64::consts::PI / mean_spacing;
    let omega_n = omega_d / (1.0 - zeta * zeta).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega_d;
    let decrements = peaks.windows(2).map(|w| match w {
        [a, b] => (a[1] / b[1]).ln(),
        _ => f64::NAN,
    });
    let drops = peaks.windows(2).map(|w| match w {
        [a, b] => a[1] - b[1],
        _ => f64::NAN,
    });
    let heights: Vec<f64> = peaks.iter().map(|p| p[1]).collect();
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

/// A readable report of an identification: the peaks, δ, ζ, ω_d, ω_n (rad/s
/// and Hz), the period, and the spread of the per-cycle estimates.
pub fn render_text(id: &Identification) -> String {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut out = String::new();
    let mut line = |text: String| {
        out.push_str(&text);
        out.push('\n');
    };
    line(format!(
        "free decay of column '{}' about equilibrium {}: {} peaks",
        id.column,
        number(id.equilibrium),
        id.n_peaks
    ));
    line(format!("  {:>4}  {:>14}  {:>14}", "#", "t [s]", "x"));
    for (index, [t, x]) in id.peaks.iter().enumerate() {
        line(format!(
            "  {index:>4}  {:>14}  {:>14}",
            number(*t),
            number(*x)
        ));
    }
    if id.time_unit != "s" {
        line(format!(
            "time read in {} (the time column's header), shown in s",
            id.time_unit
        ));
    }
    match (id.verdict, id.drop_per_cycle, id.friction_per_stiffness) {
        (Verdict::Coulomb, Some(drop), Some(per_stiffness)) => {
            line(
                "verdict: Coulomb friction: the crests fall by equal drops, on a straight line"
                    .to_string(),
            );
            line(format!("drop per cycle = {}", number(drop)));
            line(format!(
                "friction force per unit stiffness F/k = drop/4 = {}",
                number(per_stiffness)
            ));
            line(format!(
                "(δ = {} and ζ = {} describe viscous damping, and mean nothing here)",
                number(id.delta),
                number(id.zeta)
            ));
        }
        (verdict, ..) => {
            line(format!(
                "verdict: {}",
                if verdict == Verdict::Viscous {
                    "viscous damping: the crests fall by equal ratios (equal δ_i)"
                } else {
                    "unclear: neither equal ratios (viscous) nor equal drops (Coulomb) fit clearly better"
                }
            ));
            line(format!("logarithmic decrement δ = {}", number(id.delta)));
            line(format!("damping ratio ζ = {}", number(id.zeta)));
        }
    }
    line(format!(
        "damped frequency ω_d = {} rad/s ({} Hz)",
        number(id.omega_d),
        number(id.omega_d / two_pi)
    ));
    line(format!(
        "natural frequency ω_n = {} rad/s ({} Hz)",
        number(id.omega_n),
        number(id.omega_n / two_pi)
    ));
    line(format!("period = {} s", number(id.period)));
    line(format!(
        "successive δ_i = ln(x_i/x_(i+1)): {} (equal for viscous damping)",
        spread_text(&id.delta_spread)
    ));
    line(format!(
        "successive drops x_i - x_(i+1): {} (equal for Coulomb friction)",
        spread_text(&id.drop_spread)
    ));
    out
}

fn spread_text(spread: &Spread) -> String {
    let std_dev = spread
        .std_dev
        .map(number)
        .unwrap_or_else(|| "n/a".to_owned());
    format!(
        "min {}, max {}, std dev {}",
        number(spread.min),
        number(spread.max),
        std_dev
    )
}

/// Six significant digits, in scientific notation for very small or large
/// magnitudes.
fn number(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 {
        "0".to_owned()
    } else if !(1e-4..1e6).contains(&magnitude) {
        format!("{value:.5e}")
    } else {
        let digits_before = magnitude.log10().floor() as i32 + 1;
        let decimals = usize::try_from(6 - digits_before).unwrap_or(0);
        format!("{value:.decimals$}")
    }
}

impl fmt::Display for Spread {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&spread_text(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;
    use std::fmt::Write;

    /// A deterministic linear congruential generator (Knuth's MMIX constants).
    struct Lcg(u64);

    impl Lcg {
        /// Uniform in [-1, 1).
        fn next_symmetric(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    struct Decay {
        zeta: f64,
        omega_n: f64,
        amplitude: f64,
        phase: f64,
        offset: f64,
        samples: usize,
        duration: f64,
    }

    const BOLT: Decay = Decay {
        zeta: 0.05,
        omega_n: 10.0,
        amplitude: 0.02,
        phase: 0.3,
        offset: 1.5,
        samples: 2000,
        duration: 10.0,
    };

    impl Decay {
        fn omega_d(&self) -> f64 {
            self.omega_n * (1.0 - self.zeta * self.zeta).sqrt()
        }

        /// CSV text of the decay with `noise` × amplitude of uniform noise.
        fn csv(&self, noise: f64, seed: u64) -> String {
            let mut rng = Lcg(seed);
            let mut text = String::from("t,v,x\n");
            for i in 0..self.samples {
                let t = self.duration * i as f64 / (self.samples - 1) as f64;
                let clean = self.amplitude
                    * (-self.zeta * self.omega_n * t).exp()
                    * (self.omega_d() * t + self.phase).sin();
                let x = self.offset + clean + noise * self.amplitude * rng.next_symmetric();
                writeln!(text, "{t},0,{x}").unwrap();
            }
            text
        }
    }

    fn relative_error(estimate: f64, exact: f64) -> f64 {
        ((estimate - exact) / exact).abs()
    }

    #[test]
    fn clean_decay_recovers_zeta_and_omega_d() {
        let id = identify(&BOLT.csv(0.0, 0), Some("x")).unwrap();
        assert!(
            relative_error(id.zeta, BOLT.zeta) < 1e-3,
            "zeta {} vs {}",
            id.zeta,
            BOLT.zeta
        );
        assert!(
            relative_error(id.omega_d, BOLT.omega_d()) < 1e-4,
            "omega_d {} vs {}",
            id.omega_d,
            BOLT.omega_d()
        );
        assert!(relative_error(id.omega_n, BOLT.omega_n) < 1e-3);
        assert!(relative_error(id.period, 2.0 * PI / BOLT.omega_d()) < 1e-4);
        // The decrement is δ = 2πζ/√(1 − ζ²) in closed form.
        let delta = 2.0 * PI * BOLT.zeta / (1.0 - BOLT.zeta * BOLT.zeta).sqrt();
        assert!(relative_error(id.delta, delta) < 1e-3);
        assert!(relative_error(id.equilibrium, BOLT.offset) < 1e-6);
        assert_eq!(id.n_peaks, id.peaks.len());
        assert!(id.n_peaks >= 5, "only {} peaks", id.n_peaks);
    }

    #[test]
    fn clean_peaks_lie_on_the_envelope_one_period_apart() {
        let id = identify(&BOLT.csv(0.0, 0), Some("x")).unwrap();
        let period = 2.0 * PI / BOLT.omega_d();
        // A crest of A e^(−σt) sin(ω_d t + φ) is where tan(ω_d t + φ) = ω_d/σ.
        let sigma = BOLT.zeta * BOLT.omega_n;
        let first_crest = ((BOLT.omega_d() / sigma).atan() - BOLT.phase) / BOLT.omega_d();
        let mut previous_cycle = None;
        for (index, [t, x]) in id.peaks.iter().enumerate() {
            let cycle = ((t - first_crest) / period).round();
            if let Some(previous) = previous_cycle {
                assert_eq!(cycle, previous + 1.0, "peak {index} skips a cycle");
            }
            previous_cycle = Some(cycle);
            let exact_t = first_crest + cycle * period;
            assert!((t - exact_t).abs() < 1e-4 * period, "peak {index} at {t}");
            let exact_x = BOLT.amplitude
                * (-sigma * exact_t).exp()
                * (BOLT.omega_d() * exact_t + BOLT.phase).sin();
            assert!(relative_error(*x, exact_x) < 1e-3, "peak {index}: {x}");
        }
        let spread = id.delta_spread.std_dev.unwrap();
        assert!(spread < 1e-3 * id.delta, "viscous decay spread {spread}");
    }

    #[test]
    fn noisy_decay_stays_within_tolerance() {
        for seed in 1..=20 {
            let id = identify(&BOLT.csv(0.01, seed), Some("x")).unwrap();
            assert!(
                relative_error(id.zeta, BOLT.zeta) < 0.05,
                "seed {seed}: zeta {}",
                id.zeta
            );
            assert!(
                relative_error(id.omega_d, BOLT.omega_d()) < 0.005,
                "seed {seed}: omega_d {}",
                id.omega_d
            );
        }
    }

    #[test]
    fn default_column_is_the_second() {
        let text = BOLT.csv(0.0, 0).replace("t,v,x", "t,x,v");
        assert!(identify(&text, Some("v")).is_ok());
        let id_default = identify(&text, None);
        // The second column is now the constant "0": no peaks at all.
        assert!(id_default.is_err());
        let text = BOLT.csv(0.0, 0).replace(",0,", ",").replace("t,v,x", "t,v");
        let id = identify(&text, None).unwrap();
        assert_eq!(id.column, "v");
        assert!(relative_error(id.zeta, BOLT.zeta) < 1e-3);
    }

    #[test]
    fn coulomb_friction_shows_equal_drops() {
        // Linear envelope: x = (A − r t) sin(ω t), peaks fall by a constant.
        let omega: f64 = 8.0;
        let mut text = String::from("t,x\n");
        for i in 0..3000 {
            let t = i as f64 * 0.002;
            let envelope = (1.0 - 0.15 * t).max(0.0);
            writeln!(text, "{t},{}", envelope * (omega * t).sin()).unwrap();
        }
        let id = identify(&text, None).unwrap();
        let drops = &id.drop_spread;
        let decrements = &id.delta_spread;
        assert!(drops.std_dev.unwrap() < 0.05 * drops.min.abs());
        // Successive decrements grow as the amplitude falls.
        assert!(decrements.max > 1.5 * decrements.min);
        assert_eq!(id.verdict, Verdict::Coulomb);
        // The envelope falls 0.15 per second, one period is 2π/8 s.
        let drop = 0.15 * 2.0 * PI / omega;
        let measured = id.drop_per_cycle.unwrap_or(f64::NAN);
        // The crests of (A − r t) sin ωt lie a little off the envelope: 0.2 %.
        assert!(
            relative_error(measured, drop) < 2e-3,
            "{measured} vs {drop}"
        );
        let per_stiffness = id.friction_per_stiffness.unwrap_or(f64::NAN);
        assert!(relative_error(per_stiffness, measured / 4.0) < 1e-12);
    }

    #[test]
    fn time_headers_name_their_unit() {
        let scale = time_unit_of;
        assert_eq!(scale("t"), Ok(("s".to_string(), 1.0)));
        assert_eq!(scale("t_ms"), Ok(("ms".to_string(), 1e-3)));
        assert_eq!(scale("time [ms]"), Ok(("ms".to_string(), 1e-3)));
        assert_eq!(scale("t (s)"), Ok(("s".to_string(), 1.0)));
        assert_eq!(scale("t/us"), Ok(("us".to_string(), 1e-6)));
        assert_eq!(scale("time in ms"), Ok(("ms".to_string(), 1e-3)));
        assert_eq!(scale("t_sample"), Ok(("s".to_string(), 1.0)));
        assert!(scale("t [kg]").is_err());
    }

    fn error_of(text: &str, column: Option<&str>) -> IdentifyError {
        match identify(text, column) {
            Ok(id) => panic!("expected an error, got {id:?}"),
            Err(error) => error,
        }
    }

    #[test]
    fn empty_file_is_refused() {
        for text in ["", "  \n\n", "\u{feff}"] {
            let error = error_of(text, None);
            assert_eq!(error.line, None);
            assert!(error.message.contains("empty"), "{error}");
        }
    }

    #[test]
    fn header_only_is_refused() {
        let error = error_of("t,x\n", None);
        assert!(error.message.contains("no data rows"), "{error}");
    }

    #[test]
    fn one_column_is_refused_at_the_header() {
        let error = error_of("t\n0\n1\n", None);
        assert_eq!(error.line, Some(1));
        assert!(error.message.contains("1 column"), "{error}");
    }

    #[test]
    fn text_in_a_number_is_located() {
        let error = error_of("t,x\n0,1\n0.1,2\n0.2,abc\n", None);
        assert_eq!(error.line, Some(4));
        assert_eq!(error.column.as_deref(), Some("x"));
        assert_eq!(
            error.to_string(),
            "line 4, column 'x': 'abc' is not a number"
        );
        let error = error_of("t,x\n0,1\nzero,2\n", None);
        assert_eq!((error.line, error.column.as_deref()), (Some(3), Some("t")));
    }

    #[test]
    fn non_finite_and_missing_values_are_located() {
        let error = error_of("t,x\n0,1\n0.1,NaN\n", None);
        assert_eq!(error.line, Some(3));
        assert!(error.message.contains("not a finite number"), "{error}");
        let error = error_of("t,x\n0,1\n0.1,inf\n", None);
        assert!(error.message.contains("not a finite number"), "{error}");
        let error = error_of("t,x\n0,1\n0.1,\n", None);
        assert_eq!(error.line, Some(3));
        assert!(error.message.contains("missing"), "{error}");
        let error = error_of("t,x\n0,1\n0.1\n", None);
        assert_eq!(error.line, Some(3));
        assert!(error.message.contains("1 field"), "{error}");
    }

    #[test]
    fn decreasing_time_names_the_line() {
        let error = error_of("t,x\n0,1\n0.2,2\n0.1,3\n", None);
        assert_eq!(error.line, Some(4));
        assert_eq!(error.column.as_deref(), Some("t"));
        assert!(error.message.contains("line 3"), "{error}");
        let error = error_of("t,x\n0,1\n0,2\n", None);
        assert_eq!(error.line, Some(3));
    }

    #[test]
    fn a_single_peak_is_refused() {
        let mut text = String::from("t,x\n");
        for i in 0..100 {
            let t = i as f64 * 0.01;
            writeln!(text, "{t},{}", (PI * t).sin()).unwrap();
        }
        let error = error_of(&text, None);
        assert!(error.message.contains("found 1 peak"), "{error}");
    }

    #[test]
    fn a_flat_signal_has_no_peaks() {
        let error = error_of("t,x\n0,1\n1,1\n2,1\n3,1\n", None);
        assert!(error.message.contains("found 0 peak"), "{error}");
    }

    #[test]
    fn unknown_column_lists_the_columns_and_suggests() {
        let error = error_of("t,theta,x\n0,1,2\n", Some("tehta"));
        assert_eq!(error.column.as_deref(), Some("tehta"));
        assert!(error.message.contains("'theta', 'x'"), "{error}");
        assert!(error.message.contains("did you mean 'theta'?"), "{error}");
        let error = error_of("t,theta,x\n0,1,2\n", Some("velocity"));
        assert!(!error.message.contains("did you mean"), "{error}");
        let error = error_of("t,x\n0,1\n", Some("t"));
        assert!(error.message.contains("time column"), "{error}");
    }

    #[test]
    fn edit_distance_matches_hand_counts() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("θ1", "θ2"), 1);
        assert_eq!(edit_distance("same", "same"), 0);
    }

    #[test]
    fn json_keys_follow_the_spec_order() {
        let id = identify(&BOLT.csv(0.0, 0), Some("x")).unwrap();
        let json = serde_json::to_string(&id).unwrap();
        let keys = [
            "\"peaks\":[[",
            "\"delta\":",
            "\"zeta\":",
            "\"omega_d\":",
            "\"omega_n\":",
            "\"period\":",
        ];
        let positions: Vec<usize> = keys.iter().map(|k| json.find(k).unwrap()).collect();
        assert_eq!(positions[0], 1, "{json}");
        assert!(positions.windows(2).all(|w| w[0] < w[1]), "{json}");
        let value: serde_json::Value = serde_json::from_str(&json).unwrap();
        // serde_json's default parser may be off by an ulp.
        let zeta = value["zeta"].as_f64().unwrap();
        assert!(relative_error(zeta, id.zeta) < 1e-15);
        let first_peak = value["peaks"][0][1].as_f64().unwrap();
        assert!(relative_error(first_peak, id.peaks[0][1]) < 1e-15);
        assert_eq!(value["n_peaks"].as_u64(), Some(id.n_peaks as u64));
    }

    #[test]
    fn text_report_shows_every_quantity() {
        let id = identify(&BOLT.csv(0.0, 0), Some("x")).unwrap();
        let text = render_text(&id);
        for needle in [
            "δ =", "ζ =", "ω_d =", "ω_n =", "rad/s", "Hz", "period =", "std dev",
        ] {
            assert!(text.contains(needle), "missing {needle} in\n{text}");
        }
        assert!(text.contains(&number(id.zeta)));
        assert!(text.contains("verdict: viscous"), "{text}");
        assert_eq!(text.lines().count(), id.n_peaks + 10);
    }

    #[test]
    fn numbers_have_six_significant_digits() {
        assert_eq!(number(0.0), "0");
        assert_eq!(number(9.98749), "9.98749");
        assert_eq!(number(0.0500001), "0.0500001");
        assert_eq!(number(132.0341), "132.034");
        assert_eq!(number(-1.5e-7), "-1.50000e-7");
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(64))]
        #[test]
        fn clean_decays_are_recovered(
            zeta in 0.005f64..0.2,
            omega_n in 1.0f64..100.0,
            phase in 0.0f64..(2.0 * PI),
            offset in -10.0f64..10.0,
            amplitude in 1e-3f64..1e3,
        ) {
            let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
            // Long enough to reach 10% of the first crest, 200 samples a period.
            let delta = 2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt();
            let periods = (10.0f64.ln() / delta).ceil() + 3.0;
            let decay = Decay {
                zeta,
                omega_n,
                amplitude,
                phase,
                offset,
                samples: (periods * 200.0) as usize,
                duration: periods * 2.0 * PI / omega_d,
            };
            let id = identify(&decay.csv(0.0, 0), Some("x")).unwrap();
            proptest::prop_assert!(relative_error(id.zeta, zeta) < 1e-3, "zeta {} vs {zeta}", id.zeta);
            proptest::prop_assert!(relative_error(id.omega_d, omega_d) < 1e-4, "omega_d {} vs {omega_d}", id.omega_d);
        }
    }

    proptest::proptest! {
        #[test]
        fn arbitrary_text_never_panics(text in "\\PC{0,300}", column in proptest::option::of("\\PC{0,8}")) {
            let _ = identify(&text, column.as_deref());
        }

        #[test]
        fn numeric_tables_never_panic(rows in proptest::collection::vec((-1e308f64..1e308, -1e308f64..1e308), 0..60)) {
            let mut text = String::from("t,x\n");
            for (t, x) in rows {
                text.push_str(&format!("{t},{x}\n"));
            }
            let _ = identify(&text, None);
        }
    }
}
