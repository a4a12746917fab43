//! The reports of `vib sweep`: the text table (one line per mode of each
//! branch at each value, then the changes along the branches) and the JSON
//! of spec §4.1 (`{"parameter", "rows", "transitions"}`, each equilibrium
//! as in `analyze` plus its `branch` label, a failed value's row with its
//! `error`).

use serde_json::{Map, Value, json};

use crate::analysis::driver::describe_point;
use crate::analysis::format_number;
use crate::analysis::sweep::{RowOutcome, Snapped, Sweep, Transition, TransitionKind};

/// `k [N/m]`, or just `k` for a dimensionless parameter.
pub fn parameter_heading(result: &Sweep) -> String {
    if result.unit.is_empty() {
        result.parameter.clone()
    } else {
        format!("{} [{}]", result.parameter, result.unit)
    }
}

fn optional(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), format_number)
}

/// The label of branch `index`.
pub fn branch_label(result: &Sweep, index: usize) -> String {
    result
        .branches
        .get(index)
        .map_or_else(|| format!("branch {}", index + 1), |b| b.label.clone())
}

/// The table, then the changes along the branches.
pub fn sweep_text(result: &Sweep) -> String {
    let whirl = has_whirl(result);
    let moving = branches_move(result);
    let mut header = vec![parameter_heading(result), "branch".to_string()];
    if moving {
        header.push("position".to_string());
    }
    header.extend([
        "mode".to_string(),
        "ωn [rad/s]".to_string(),
        "fn [Hz]".to_string(),
        "ζ".to_string(),
        "damping".to_string(),
    ]);
    if whirl {
        header.push("whirl".to_string());
    }
    header.push("stability".to_string());
    let columns = header.len();
    let mut table: Vec<Vec<String>> = vec![header];
    for row in &result.rows {
        let value = format_number(result.in_declared_unit(row.value));
        let points = match &row.outcome {
            RowOutcome::Failed(reason) => {
                table.push(vec![value, format!("(analysis failed: {reason})")]);
                continue;
            }
            RowOutcome::Analysed(points) => points,
        };
        if points.is_empty() {
            table.push(vec![value, "(no equilibrium)".to_string()]);
            continue;
        }
        for point in points {
            let e = &point.equilibrium;
            let branch = branch_label(result, point.branch);
            let stability = e.stability.label().to_string();
            let position = describe_point(&result.coordinates, &e.values);
            let lead = |first: bool| {
                let mut cells = if first {
                    vec![value.clone(), branch.clone()]
                } else {
                    vec![String::new(), String::new()]
                };
                if moving {
                    cells.push(if first {
                        position.clone()
                    } else {
                        String::new()
                    });
                }
                cells
            };
            if e.modes.is_empty() {
                let mut cells = lead(true);
                cells.push("-".to_string());
                cells.resize(columns - 1, "-".to_string());
                cells.push(stability);
                table.push(cells);
                continue;
            }
            for (index, mode) in e.modes.iter().enumerate() {
                let first = index == 0;
                let mut cells = lead(first);
                cells.extend([
                    (index + 1).to_string(),
                    optional(mode.omega_n),
                    optional(mode.f_n),
                    optional(mode.zeta),
                    mode.damping.map_or("-", |d| d.label()).to_string(),
                ]);
                if whirl {
                    let whirl = point.whirl.get(index).copied().flatten();
                    cells.push(whirl.map_or("-", |w| w.label()).to_string());
                }
                cells.push(if first {
                    stability.clone()
                } else {
                    String::new()
                });
                table.push(cells);
            }
        }
    }

    let mut out = format!(
        "sweep of {} over {} values{}\n\n",
        result.parameter,
        result.rows.len(),
        result
            .title
            .as_ref()
            .map(|t| format!(": {t}"))
            .unwrap_or_default()
    );
    let mut left = vec![1, columns - 1, columns - 2];
    if moving {
        left.push(2);
    }
    if whirl {
        left.push(columns - 3);
    }
    out.push_str(&format_table(&table, &left));
    if whirl {
        out.push_str(
            "\nwhirl: the sense in which a complex mode turns (first toward second coordinate of one unit), forward = with the speed\n",
        );
    }
    out.push('\n');
    if result.transitions.is_empty() {
        out.push_str("changes along the branches: none\n");
    } else {
        out.push_str("changes along the branches:\n");
        for transition in &result.transitions {
            out.push_str(&format!("  {}\n", transition_text(result, transition)));
        }
    }
    out
}

/// True when the parameter is a speed and some mode has a whirl.
pub fn has_whirl(result: &Sweep) -> bool {
    result.is_speed
        && result
            .rows
            .iter()
            .flat_map(|row| row.points())
            .any(|p| p.whirl.iter().any(Option::is_some))
}

/// True when some branch leaves the position it is labelled by (then the
/// table shows each equilibrium's position too).
fn branches_move(result: &Sweep) -> bool {
    result
        .rows
        .iter()
        .flat_map(|row| row.points())
        .any(|point| {
            result.branches.get(point.branch).is_none_or(|b| {
                b.position
                    .iter()
                    .zip(&point.equilibrium.values)
                    .any(|(a, v)| (a - v).abs() > 1e-12 * a.abs().max(v.abs()).max(1e-300))
            })
        })
}

/// `θ = 0: stability unstable_divergent -> stable at k = 98.1 N/m (exact: m*g*l - k*l^2 = 0)`
pub fn transition_text(result: &Sweep, t: &Transition) -> String {
    let what = match (t.kind, t.mode) {
        (TransitionKind::Damping, Some(mode)) => format!("damping of mode {}", mode + 1),
        (kind, _) => kind.label().to_string(),
    };
    let how = match &t.snapped {
        Snapped::Exact(condition) => format!("exact: {condition}"),
        Snapped::Value => "a sweep value inside the bisected bracket".to_string(),
        Snapped::Bisected { tolerance } => {
            let tolerance = result.in_declared_unit(*tolerance).abs();
            let unit = if result.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", result.unit)
            };
            format!("bisected, within {:.1e}{unit}", tolerance)
        }
    };
    format!(
        "{}: {what} {} -> {} at {} = {} ({how})",
        branch_label(result, t.branch),
        t.from.label(),
        t.to.label(),
        result.parameter,
        result.value_text(t.value),
    )
}

/// Columns padded to their widest cell (in characters): the numbers
/// right-aligned, the columns in `left` left-aligned.
fn format_table(table: &[Vec<String>], left: &[usize]) -> String {
    let columns = table.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            table
                .iter()
                // A row of two cells (a failed value) spans the table.
                .filter(|row| row.len() > 2 || c == 0)
                .filter_map(|row| row.get(c))
                .map(|cell| cell.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for row in table {
        let mut line = String::new();
        for (c, cell) in row.iter().enumerate() {
            let width = widths.get(c).copied().unwrap_or(0);
            let pad = " ".repeat(width.saturating_sub(cell.chars().count()));
            if c > 0 {
                line.push_str("  ");
            }
            if left.contains(&c) || row.len() <= 2 && c == 1 {
                line.push_str(cell);
                line.push_str(&pad);
            } else {
                line.push_str(&pad);
                line.push_str(cell);
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

fn number(x: f64) -> Value {
    let clean = if x == 0.0 { 0.0 } else { x };
    serde_json::Number::from_f64(clean).map_or(Value::Null, Value::Number)
}

/// The `vib sweep --json` text: [`sweep_json`] pretty-printed, ending in a
/// newline.
pub fn sweep_json_text(result: &Sweep) -> Result<String, serde_json::Error> {
    Ok(format!(
        "{}\n",
        serde_json::to_string_pretty(&sweep_json(result)?)?
    ))
}

/// The JSON of spec §4.1.
pub fn sweep_json(result: &Sweep) -> Result<Value, serde_json::Error> {
    let mut rows = Vec::with_capacity(result.rows.len());
    for row in &result.rows {
        let mut object = Map::new();
        object.insert("value".into(), number(row.value));
        match &row.outcome {
            RowOutcome::Analysed(points) => {
                let mut equilibria = Vec::with_capacity(points.len());
                for point in points {
                    let mut e = serde_json::to_value(&point.equilibrium)?;
                    if let Value::Object(map) = &mut e {
                        map.insert("branch".into(), json!(branch_label(result, point.branch)));
                        if result.is_speed
                            && let Some(Value::Array(modes)) = map.get_mut("modes")
                        {
                            for (mode, whirl) in modes.iter_mut().zip(&point.whirl) {
                                if let Value::Object(mode) = mode {
                                    mode.insert(
                                        "whirl".into(),
                                        whirl.map_or(Value::Null, |w| json!(w.label())),
                                    );
                                }
                            }
                        }
                    }
                    equilibria.push(e);
                }
                object.insert("equilibria".into(), Value::Array(equilibria));
            }
            RowOutcome::Failed(reason) => {
                object.insert("equilibria".into(), Value::Array(Vec::new()));
                object.insert("error".into(), json!(reason.to_string()));
            }
        }
        rows.push(Value::Object(object));
    }
    let transitions: Vec<Value> = result
        .transitions
        .iter()
        .map(|t| {
            let point: Map<String, Value> = result
                .coordinates
                .iter()
                .zip(&t.position)
                .map(|(name, &v)| (name.clone(), number(v)))
                .collect();
            json!({
                "point": point,
                "from": t.from.label(),
                "to": t.to.label(),
                "value": number(t.value),
                "bracket": [number(t.bracket[0]), number(t.bracket[1])],
                "kind": t.kind.label(),
            })
        })
        .collect();
    Ok(json!({
        "parameter": result.parameter,
        "rows": rows,
        "transitions": transitions,
    }))
}
