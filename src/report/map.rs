//! The reports of `vib map` (§3.10): the text (the labels' areas, a
//! character map of the grid, each boundary with its condition, the notes)
//! and the JSON `{"parameters", "axes", "labels", "boundaries", "notes"}`
//! in SI.

use serde_json::{Value, json};

use crate::analysis::floquet::Resonance;
use crate::analysis::format_number;
use crate::analysis::map::StabilityMap;
use crate::analysis::study::PointLabel;
use crate::analysis::{Stability, driver::describe_point};

/// The character of a label in the text map.
fn symbol(label: PointLabel) -> char {
    match label {
        PointLabel::Stability(Stability::AsymptoticallyStable) => 'a',
        PointLabel::Stability(Stability::Stable) => 's',
        PointLabel::Stability(Stability::Undetermined) => '?',
        PointLabel::Stability(Stability::UnstableFlutter) => 'F',
        PointLabel::Stability(Stability::UnstableDivergent) => 'D',
        PointLabel::Stability(Stability::UnstableParametric) => 'P',
        PointLabel::NoEquilibrium => '.',
    }
}

/// Grids at most this wide (in either direction) get a character map.
const CHARACTER_MAP_LIMIT: usize = 80;

/// The text report.
pub fn map_text(map: &StabilityMap) -> String {
    let [a, b] = &map.axes;
    let mut out = String::new();
    if let Some(title) = &map.title {
        out.push_str(&format!("{title}\n"));
    }
    let range = |axis: &crate::analysis::map::Axis| {
        let first = axis.values.first().copied().unwrap_or(0.0);
        let last = axis.values.last().copied().unwrap_or(0.0);
        format!(
            "{} from {} to {} ({} values)",
            axis.name,
            format_number(axis.declared(first)),
            axis.value_text(last)
                .split_once(" = ")
                .map_or(String::new(), |(_, v)| v.to_string()),
            axis.values.len()
        )
    };
    out.push_str(&format!("stability map over {} × {}\n", range(a), range(b)));
    if let Some(Some(q)) = map.positions.first().and_then(|r| r.first()) {
        out.push_str(&format!(
            "branch followed from {}\n",
            describe_point(&map.coordinates, q)
        ));
    }
    out.push_str("\nlabels (share of the grid):\n");
    let width = map
        .areas
        .iter()
        .map(|(l, _)| l.label().len())
        .max()
        .unwrap_or(0);
    for (label, share) in &map.areas {
        out.push_str(&format!(
            "  {} {:<width$}  {:>6} %\n",
            symbol(*label),
            label.label(),
            format!("{:.1}", 100.0 * share)
        ));
        if *label == PointLabel::Stability(Stability::UnstableParametric) {
            out.push_str(&resonance_shares(map));
        }
    }
    let rows = a.values.len();
    let columns = b.values.len();
    if rows <= CHARACTER_MAP_LIMIT && columns <= CHARACTER_MAP_LIMIT {
        out.push_str(&format!(
            "\nmap ({} upwards, {} to the right):\n",
            b.axis_label(),
            a.axis_label()
        ));
        for j in (0..columns).rev() {
            let value = b.values.get(j).map_or(0.0, |&v| b.declared(v));
            let line: String = (0..rows)
                .map(|i| {
                    map.labels
                        .get(i)
                        .and_then(|r| r.get(j))
                        .map_or(' ', |l| symbol(*l))
                })
                .collect();
            out.push_str(&format!("  {:>10} | {line}\n", format_number(value)));
        }
        let first = a.values.first().map_or(0.0, |&v| a.declared(v));
        let last = a.values.last().map_or(0.0, |&v| a.declared(v));
        out.push_str(&format!(
            "  {:>10}   {} … {}\n",
            "",
            format_number(first),
            format_number(last)
        ));
    }
    out.push_str("\nboundaries:\n");
    if map.boundaries.is_empty() {
        out.push_str("  none: one label over the whole grid\n");
    }
    for boundary in &map.boundaries {
        let ends = match (boundary.points.first(), boundary.points.last()) {
            (Some(p), Some(q)) => format!(
                "from ({}, {}) to ({}, {})",
                a.value_text(p[0]),
                b.value_text(p[1]),
                a.value_text(q[0]),
                b.value_text(q[1])
            ),
            _ => String::new(),
        };
        out.push_str(&format!(
            "  {} → {}: {} point(s) {ends}\n    condition: {}\n",
            boundary.from.label(),
            boundary.to.label(),
            boundary.points.len(),
            boundary
                .condition
                .as_deref()
                .unwrap_or("none known (bisected)")
        ));
        if let Some(resonance) = boundary.resonance {
            out.push_str(&format!("    resonance: {}\n", resonance.label()));
        }
    }
    if !map.notes.is_empty() {
        out.push_str("\nnotes:\n");
        for note in &map.notes {
            out.push_str(&format!("  {note}\n"));
        }
    }
    out
}

/// The shares of the grid of each resonance of `unstable_parametric`.
fn resonance_shares(map: &StabilityMap) -> String {
    let total = map.labels.iter().map(Vec::len).sum::<usize>().max(1) as f64;
    let mut out = String::new();
    for resonance in [
        Resonance::Period2T,
        Resonance::PeriodT,
        Resonance::Combination,
    ] {
        let count = map
            .resonances
            .iter()
            .flatten()
            .filter(|r| **r == Some(resonance))
            .count();
        if count > 0 {
            out.push_str(&format!(
                "      resonance {:<11} {:>6} %\n",
                resonance.label(),
                format!("{:.1}", 100.0 * count as f64 / total)
            ));
        }
    }
    out
}

fn number(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The JSON of §3.10, pretty-printed, with a final newline.
pub fn map_json_text(map: &StabilityMap) -> Result<String, serde_json::Error> {
    let [a, b] = &map.axes;
    let value = json!({
        "parameters": [a.name, b.name],
        "axes": [
            a.values.iter().map(|&v| number(v)).collect::<Vec<_>>(),
            b.values.iter().map(|&v| number(v)).collect::<Vec<_>>(),
        ],
        "labels": map.labels.iter()
            .map(|row| row.iter().map(|l| l.label()).collect::<Vec<_>>())
            .collect::<Vec<_>>(),
        "boundaries": map.boundaries.iter().map(|boundary| {
            let mut value = json!({
                "from": boundary.from.label(),
                "to": boundary.to.label(),
                "condition": boundary.condition,
                "points": boundary.points.iter()
                    .map(|p| vec![number(p[0]), number(p[1])])
                    .collect::<Vec<_>>(),
            });
            // A periodic model's boundaries name their resonance (§3.7).
            if let (Some(resonance), Some(object)) = (boundary.resonance, value.as_object_mut()) {
                object.insert("resonance".to_string(), json!(resonance.label()));
            }
            value
        }).collect::<Vec<_>>(),
        "notes": map.notes.iter().map(ToString::to_string).collect::<Vec<_>>(),
    });
    Ok(format!("{}\n", serde_json::to_string_pretty(&value)?))
}
