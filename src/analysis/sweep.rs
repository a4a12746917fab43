//! Parameter sweeps (`vib sweep`): the model re-checked and analysed at each
//! value of one parameter (in parallel, results in value order), the
//! equilibria tracked between consecutive values by nearest position, and
//! each change of an equilibrium's stability label located by bisection on
//! the parameter. No I/O: progress is reported through a callback.

use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Map, Value};

use super::Stability;
use super::driver::{AnalyzeError, Equilibrium, analyze};
use crate::diagnostics::Diagnostic;
use crate::model::{CheckError, Override, check_source_detailed};

/// Most bisection steps spent locating one stability change.
pub const MAX_BISECTIONS: usize = 40;

/// Bisection stops once the bracket is this small relative to the value.
pub const BISECTION_RELATIVE_TOLERANCE: f64 = 1e-10;

/// The swept parameter and its values, as written on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepParameter {
    /// The parameter's name.
    pub name: String,
    /// The values, in `unit` (or the parameter's declared unit when `unit` is `None`).
    pub values: Vec<f64>,
    /// The unit written with the values, if any.
    pub unit: Option<String>,
    /// The sweep as written (`m=10kg:1000kg:110kg`), for messages.
    pub text: String,
}

/// One value of the sweep and the equilibria found there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// The parameter's value in SI.
    pub value: f64,
    /// The equilibria at this value, exactly as `vib analyze` reports them.
    pub equilibria: Vec<Equilibrium>,
}

/// A change of an equilibrium's stability label between two sweep values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transition {
    /// The equilibrium's position at the crossing (by coordinate name, SI).
    pub point: Map<String, Value>,
    /// The label below the crossing (on the side of the earlier value).
    pub from: Stability,
    /// The label beyond the crossing.
    pub to: Stability,
    /// The refined crossing value of the parameter, in SI.
    pub value: f64,
    /// The two consecutive sweep values (SI) that bracket the crossing.
    pub bracket: [f64; 2],
    /// The position at the crossing, in coordinate order (SI).
    #[serde(skip)]
    pub position: Vec<f64>,
}

/// The result of a sweep. Serialises as `{"parameter", "rows", "transitions"}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// The swept parameter's name.
    pub parameter: String,
    /// The parameter's declared unit (empty when dimensionless).
    #[serde(skip)]
    pub unit: String,
    /// Factor from the declared unit to SI.
    #[serde(skip)]
    pub unit_scale: f64,
    /// The model's title.
    #[serde(skip)]
    pub title: Option<String>,
    /// The coordinates' names, in order.
    #[serde(skip)]
    pub coordinates: Vec<String>,
    /// One row per value, in sweep order.
    pub rows: Vec<SweepRow>,
    /// Stability changes, in order of value, then of equilibrium.
    pub transitions: Vec<Transition>,
    /// The analyses' notes (search budget reached, …), each once, first
    /// occurrence first, prefixed by the value where it first appeared.
    #[serde(skip)]
    pub notes: Vec<String>,
}

impl Sweep {
    /// An SI value of the parameter in its declared unit.
    pub fn in_declared_unit(&self, si: f64) -> f64 {
        if self.unit_scale != 0.0 && self.unit_scale.is_finite() {
            si / self.unit_scale
        } else {
            si
        }
    }

    /// `98.1 N/m`: an SI value in the declared unit, 5 significant digits.
    pub fn value_text(&self, si: f64) -> String {
        let number = super::format_number(self.in_declared_unit(si));
        if self.unit.is_empty() {
            number
        } else {
            format!("{number} {}", self.unit)
        }
    }
}

/// Why a sweep could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The parameter is unknown, or its unit is of another dimension (exit status 2).
    #[error("{0}")]
    Usage(String),
    /// The model has errors at one value (a let divides by zero, …).
    #[error("at {at}: the model has errors")]
    Model {
        /// The value, as `NAME = VALUE UNIT`.
        at: String,
        /// The checker's diagnostics, located in the source.
        diagnostics: Vec<Diagnostic>,
    },
    /// The analysis failed at one value (no inertia, …).
    #[error("at {at}: {error}")]
    Analyze {
        /// The value, as `NAME = VALUE UNIT`.
        at: String,
        /// What went wrong.
        error: AnalyzeError,
    },
    /// The sweep has no values.
    #[error("the sweep has no values")]
    NoValues,
}

/// What one sweep value gives.
struct Point {
    /// The parameter in SI.
    si: f64,
    equilibria: Vec<Equilibrium>,
    notes: Vec<String>,
}

/// Re-checks the source with the overrides plus the swept value (so constant
/// lets are recomputed) and analyses the model.
fn analyze_at(
    source: &str,
    overrides: &[Override],
    parameter: &SweepParameter,
    written: f64,
) -> Result<Point, SweepError> {
    let at = written_text(parameter, written);
    let mut all = overrides.to_vec();
    all.push(Override {
        name: parameter.name.clone(),
        value: written,
        unit: parameter.unit.clone(),
        text: parameter.text.clone(),
    });
    let model = match check_source_detailed(source, &all) {
        Ok(model) => model,
        Err(CheckError::Model(diagnostics)) => return Err(SweepError::Model { at, diagnostics }),
        Err(CheckError::Usage(message)) => {
            return Err(SweepError::Usage(usage_message(
                parameter,
                &message.to_string(),
            )));
        }
    };
    let si = model
        .params
        .iter()
        .find(|p| p.name == parameter.name)
        .map(|p| p.value)
        .ok_or_else(|| {
            SweepError::Usage(format!("--param {}: no such parameter", parameter.text))
        })?;
    let analysis = crate::syntax::with_large_stack(|| analyze(&model, &[]))
        .map_err(|error| SweepError::Analyze { at, error })?;
    Ok(Point {
        si,
        equilibria: analysis.equilibria,
        notes: analysis.notes,
    })
}

/// `m = 10 kg`: a value as written (5 significant digits).
fn written_text(parameter: &SweepParameter, written: f64) -> String {
    let unit_suffix = parameter
        .unit
        .as_ref()
        .map(|u| format!(" {u}"))
        .unwrap_or_default();
    format!(
        "{} = {}{unit_suffix}",
        parameter.name,
        super::format_number(written)
    )
}

/// The override checker speaks of `--set`; here the value came from `--param`.
fn usage_message(parameter: &SweepParameter, message: &str) -> String {
    match message.strip_prefix("--set ") {
        Some(rest) => match rest.split_once(": ") {
            Some((_, reason)) => format!("--param {}: {reason}", parameter.text),
            None => format!("--param {rest}"),
        },
        None => format!("--param {}: {message}", parameter.text),
    }
}

/// Sweeps `parameter` over its values: each value is analysed with
/// `overrides` (the `--set` ones) plus the swept value, in parallel;
/// `progress` is called once per analysed value. Then the equilibria of
/// consecutive values are matched by nearest position and every change of
/// a matched equilibrium's label is refined by bisection.
pub fn sweep(
    source: &str,
    overrides: &[Override],
    parameter: &SweepParameter,
    progress: &(dyn Fn() + Sync),
) -> Result<Sweep, SweepError> {
    let first = *parameter.values.first().ok_or(SweepError::NoValues)?;
    // Check once up front: a usage error is reported before any work.
    let mut probe = overrides.to_vec();
    probe.push(Override {
        name: parameter.name.clone(),
        value: first,
        unit: parameter.unit.clone(),
        text: parameter.text.clone(),
    });
    let model = match check_source_detailed(source, &probe) {
        Ok(model) => model,
        Err(CheckError::Usage(message)) => {
            return Err(SweepError::Usage(usage_message(
                parameter,
                &message.to_string(),
            )));
        }
        Err(CheckError::Model(diagnostics)) => {
            return Err(SweepError::Model {
                at: written_text(parameter, first),
                diagnostics,
            });
        }
    };
    let declared = model
        .params
        .iter()
        .find(|p| p.name == parameter.name)
        .ok_or_else(|| {
            SweepError::Usage(format!("--param {}: no such parameter", parameter.text))
        })?;

    let points: Vec<Result<Point, SweepError>> = parameter
        .values
        .par_iter()
        .map(|&written| {
            let point = analyze_at(source, overrides, parameter, written);
            progress();
            point
        })
        .collect();
    let points = points
        .into_iter()
        .collect::<Result<Vec<Point>, SweepError>>()?;

    let brackets = find_brackets(parameter, &points);
    let transitions: Vec<Transition> = brackets
        .par_iter()
        .map(|bracket| refine(source, overrides, parameter, bracket, &model.coords))
        .collect();

    let mut notes: Vec<String> = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    for (point, &written) in points.iter().zip(&parameter.values) {
        for note in &point.notes {
            if !seen.contains(&note.as_str()) {
                seen.push(note);
                notes.push(format!("at {}: {note}", written_text(parameter, written)));
            }
        }
    }
    Ok(Sweep {
        parameter: parameter.name.clone(),
        unit: declared.unit.clone(),
        unit_scale: declared.unit_scale,
        title: model.title.clone(),
        coordinates: model.coords.iter().map(|c| c.name.clone()).collect(),
        transitions,
        notes,
        rows: points
            .into_iter()
            .map(|p| SweepRow {
                value: p.si,
                equilibria: p.equilibria,
            })
            .collect(),
    })
}

/// A label change of one tracked equilibrium between values `index` and `index + 1`.
struct Bracket {
    /// The written values either side.
    written: [f64; 2],
    /// The SI values either side.
    si: [f64; 2],
    /// The equilibrium's position on the lower side.
    position: Vec<f64>,
    from: Stability,
    to: Stability,
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Matches equilibria of two consecutive values one-to-one, closest pairs
/// first (ties by index, so the result is deterministic).
fn match_nearest(before: &[Equilibrium], after: &[Equilibrium]) -> Vec<(usize, usize)> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, a) in before.iter().enumerate() {
        for (j, b) in after.iter().enumerate() {
            let d = distance(&a.values, &b.values);
            if d.is_finite() {
                pairs.push((d, i, j));
            }
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    let mut used_before = vec![false; before.len()];
    let mut used_after = vec![false; after.len()];
    let mut matched = Vec::new();
    for (_, i, j) in pairs {
        if used_before.get(i) == Some(&false) && used_after.get(j) == Some(&false) {
            if let Some(slot) = used_before.get_mut(i) {
                *slot = true;
            }
            if let Some(slot) = used_after.get_mut(j) {
                *slot = true;
            }
            matched.push((i, j));
        }
    }
    matched.sort_unstable();
    matched
}

fn find_brackets(parameter: &SweepParameter, points: &[Point]) -> Vec<Bracket> {
    let mut brackets = Vec::new();
    for (index, pair) in points.windows(2).enumerate() {
        let [before, after] = pair else { continue };
        let (Some(&lo), Some(&hi)) = (parameter.values.get(index), parameter.values.get(index + 1))
        else {
            continue;
        };
        for (i, j) in match_nearest(&before.equilibria, &after.equilibria) {
            let (Some(a), Some(b)) = (before.equilibria.get(i), after.equilibria.get(j)) else {
                continue;
            };
            if a.stability != b.stability {
                brackets.push(Bracket {
                    written: [lo, hi],
                    si: [before.si, after.si],
                    position: a.values.clone(),
                    from: a.stability,
                    to: b.stability,
                });
            }
        }
    }
    brackets
}

/// Bisects a bracket: at each midpoint the equilibrium nearest the tracked
/// position decides the side (its label equal to `from`, or not).
fn refine(
    source: &str,
    overrides: &[Override],
    parameter: &SweepParameter,
    bracket: &Bracket,
    coords: &[crate::model::Coord],
) -> Transition {
    let [mut lo, mut hi] = bracket.written;
    let [mut lo_si, mut hi_si] = bracket.si;
    let mut position = bracket.position.clone();
    for _ in 0..MAX_BISECTIONS {
        let scale = lo.abs().max(hi.abs());
        if (hi - lo).abs() <= BISECTION_RELATIVE_TOLERANCE * scale {
            break;
        }
        let mid = lo + (hi - lo) / 2.0;
        let Ok(point) = analyze_at(source, overrides, parameter, mid) else {
            break;
        };
        let nearest = point
            .equilibria
            .iter()
            .map(|e| (distance(&e.values, &position), e))
            .filter(|(d, _)| d.is_finite())
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, e)| e);
        match nearest {
            Some(e) if e.stability == bracket.from => {
                lo = mid;
                lo_si = point.si;
                position = e.values.clone();
            }
            _ => {
                hi = mid;
                hi_si = point.si;
            }
        }
    }
    let mut point = Map::new();
    for (coord, value) in coords.iter().zip(&position) {
        let clean = if *value == 0.0 { 0.0 } else { *value };
        let number = serde_json::Number::from_f64(clean).map_or(Value::Null, Value::Number);
        point.insert(coord.name.clone(), number);
    }
    Transition {
        point,
        from: bracket.from,
        to: bracket.to,
        value: lo_si + (hi_si - lo_si) / 2.0,
        bracket: bracket.si,
        position,
    }
}
