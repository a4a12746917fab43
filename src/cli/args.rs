//! Command-line value types and their parsers (`--set`, `--at`, `--param`,
//! positive numbers). A value that does not parse is a usage error (exit 2).

use crate::model::{Override, parse_override, split_number};

/// `--set` value parser.
pub fn parse_set(text: &str) -> Result<Override, String> {
    parse_override(text).map_err(|e| e.to_string())
}

/// A point `NAME=VALUE[UNIT],...` given with `--at`.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The coordinates' values, as written (a value without a unit is in
    /// the coordinate's unit).
    pub values: Vec<Override>,
}

/// `--at` value parser: comma-separated `NAME=VALUE[UNIT]`.
pub fn parse_point(text: &str) -> Result<Point, String> {
    let mut values = Vec::new();
    for part in text.split(',') {
        let part = part.trim();
        if part.is_empty() {
            continue;
        }
        values.push(parse_override(part).map_err(|e| e.to_string())?);
    }
    if values.is_empty() {
        return Err(format!("'{text}' is not NAME=VALUE,..."));
    }
    Ok(Point { values })
}

/// `--param NAME=START:STOP:STEP` of `sweep`. A unit may follow any of the
/// three numbers; all written units must agree and apply to all three.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The parameter.
    pub name: String,
    /// First value (as written).
    pub start: f64,
    /// Last value, included within rounding.
    pub stop: f64,
    /// Step (non-zero, towards `stop`).
    pub step: f64,
    /// The unit, if written.
    pub unit: Option<String>,
    /// The text as given.
    pub text: String,
}

/// Most values a sweep may have.
pub const MAX_SWEEP_VALUES: usize = 100_000;

impl SweepSpec {
    /// START, START+STEP, … up to and including STOP (within 1e-9 of a step).
    pub fn values(&self) -> Vec<f64> {
        let span = (self.stop - self.start) / self.step;
        let count = (span + 1e-9).floor();
        if !count.is_finite() || count < 0.0 {
            return vec![self.start];
        }
        let count = (count as usize).min(MAX_SWEEP_VALUES - 1);
        (0..=count)
            .map(|i| self.start + i as f64 * self.step)
            .collect()
    }

    /// One override per value, for [`crate::model::check_source`].
    pub fn overrides(&self) -> Vec<Override> {
        self.values()
            .into_iter()
            .map(|value| Override {
                name: self.name.clone(),
                value,
                unit: self.unit.clone(),
                text: format!(
                    "{}={value}{}",
                    self.name,
                    self.unit
                        .as_ref()
                        .map(|u| format!(" {u}"))
                        .unwrap_or_default()
                ),
            })
            .collect()
    }
}

/// `--param` value parser.
pub fn parse_sweep(text: &str) -> Result<SweepSpec, String> {
    let Some((name, range)) = text.split_once('=') else {
        return Err(format!("'{text}' is not NAME=START:STOP:STEP"));
    };
    let parts: Vec<&str> = range.split(':').collect();
    let [start, stop, step] = parts.as_slice() else {
        return Err(format!("'{text}' is not NAME=START:STOP:STEP"));
    };
    let mut unit: Option<String> = None;
    let mut numbers = [0.0f64; 3];
    for (slot, part) in numbers.iter_mut().zip([start, stop, step]) {
        let over = parse_override(&format!("{}={}", name.trim(), part.trim()))
            .map_err(|e| e.to_string())?;
        *slot = over.value;
        if let Some(u) = over.unit {
            if unit.as_ref().is_some_and(|seen| *seen != u) {
                return Err(format!(
                    "'{text}': the units of START, STOP and STEP differ"
                ));
            }
            unit = Some(u);
        }
    }
    let [start, stop, step] = numbers;
    if step == 0.0 || ((stop - start) / step) < -1e-9 {
        return Err(format!(
            "'{text}': STEP must be non-zero and lead from START to STOP"
        ));
    }
    if (stop - start) / step + 1.0 > MAX_SWEEP_VALUES as f64 {
        return Err(format!("'{text}': more than {MAX_SWEEP_VALUES} values"));
    }
    Ok(SweepSpec {
        name: name.trim().to_string(),
        start,
        stop,
        step,
        unit,
        text: text.to_string(),
    })
}

/// `--omega START:STOP:STEP` value parser (rad/s unless a unit is written).
pub fn parse_omega(text: &str) -> Result<SweepSpec, String> {
    let mut spec = parse_sweep(&format!("omega={text}"))?;
    spec.text = text.to_string();
    Ok(spec)
}

/// A finite number > 0 (tolerances, steps, times).
pub fn parse_positive(text: &str) -> Result<f64, String> {
    match split_number(text.trim()) {
        Some((value, "")) if value > 0.0 => Ok(value),
        _ => Err(format!("'{text}' is not a positive number")),
    }
}

/// `--dist NAME=DIST` value parser: `k=normal(100, 5)`.
pub fn parse_dist(text: &str) -> Result<crate::analysis::sample::Distribution, String> {
    let Some((name, dist)) = text.split_once('=') else {
        return Err(format!("'{text}' is not NAME=DIST"));
    };
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("'{text}' names no parameter"));
    }
    Ok(crate::analysis::sample::Distribution {
        name: name.to_string(),
        kind: crate::analysis::sample::DistributionKind::parse(dist)?,
    })
}

/// `--shard I/K` value parser, 1 ≤ I ≤ K.
pub fn parse_shard(text: &str) -> Result<crate::analysis::sample::Shard, String> {
    let parse = |p: &str| p.trim().parse::<u64>().ok();
    match text.split_once('/') {
        Some((i, k)) => match (parse(i), parse(k)) {
            (Some(index), Some(count)) if index >= 1 && index <= count => {
                Ok(crate::analysis::sample::Shard { index, count })
            }
            _ => Err(format!("'{text}' is not I/K with 1 ≤ I ≤ K")),
        },
        None => Err(format!("'{text}' is not I/K")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_includes_the_stop_value() {
        let spec = parse_sweep("k=100:200:50").ok();
        let values = spec.map(|s| s.values()).unwrap_or_default();
        assert_eq!(values, vec![100.0, 150.0, 200.0]);
        let spec = parse_sweep("d=1 mm:2mm:0.1 mm").ok();
        assert_eq!(spec.as_ref().map(|s| s.values().len()), Some(11));
        assert_eq!(spec.and_then(|s| s.unit).as_deref(), Some("mm"));
        assert!(parse_sweep("k=1:2:0").is_err());
        assert!(parse_sweep("k=2:1:1").is_err());
        assert!(parse_sweep("k=1:2").is_err());
    }

    #[test]
    fn points_and_positive_numbers_parse() {
        let point = parse_point("x=0.1,θ=30 deg").ok();
        assert_eq!(point.map(|p| p.values.len()), Some(2));
        assert_eq!(parse_positive("1e-8"), Ok(1e-8));
        assert!(parse_positive("0").is_err());
        assert!(parse_positive("-1").is_err());
        assert!(parse_positive("abc").is_err());
    }
}
