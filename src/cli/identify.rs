//! `vib identify DATA.csv` (spec §4): the report (text or JSON) of
//! [`crate::analysis::identify`], errors located in the CSV, and with
//! `--model` a comparison of the measured ω_n and ζ with the model's first
//! stable equilibrium.

use serde_json::{Map, Value};

use super::{CliError, CommandOutput, DataInput, IdentifyArgs, ModelInput};
use crate::analysis::driver::{analyze, describe_point};
use crate::analysis::format_number;
use crate::analysis::identify::{Identification, IdentifyError, identify, render_text};
use crate::analysis::{Equilibrium, Stability};

/// The model's values compared with the measured ones.
struct Comparison {
    file_name: String,
    equilibrium: Map<String, Value>,
    point_text: String,
    omega_n: f64,
    zeta: Option<f64>,
}

/// Runs `vib identify` on a data file, with the optional `--model`.
pub fn run_identify(
    data: &DataInput,
    model: Option<&ModelInput>,
    args: &IdentifyArgs,
) -> Result<CommandOutput, CliError> {
    let measured = identify(&data.text, args.column.as_deref())
        .map_err(|error| located(&data.file_name, &error))?;
    let comparison = model.map(compare_with).transpose()?;
    if args.json {
        let mut object = match serde_json::to_value(&measured) {
            Ok(Value::Object(object)) => object,
            Ok(_) => Map::new(),
            Err(e) => return Err(CliError::Failed(format!("cannot write JSON: {e}"))),
        };
        if let Some(comparison) = &comparison {
            object.insert("model".to_string(), comparison_json(comparison, &measured));
        }
        let text = serde_json::to_string_pretty(&Value::Object(object))
            .map_err(|e| CliError::Failed(format!("cannot write JSON: {e}")))?;
        return Ok(CommandOutput::text(format!("{text}\n")));
    }
    let mut text = render_text(&measured);
    if let Some(comparison) = &comparison {
        text.push('\n');
        text.push_str(&comparison_text(comparison, &measured));
    }
    Ok(CommandOutput::text(text))
}

/// `data.csv:4: error: column 'x': …` (exit status 1).
fn located(file_name: &str, error: &IdentifyError) -> CliError {
    let place = match error.line {
        Some(line) => format!("{file_name}:{line}"),
        None => file_name.to_string(),
    };
    let column = error
        .column
        .as_ref()
        .map(|c| format!("column '{c}': "))
        .unwrap_or_default();
    CliError::Model(format!("{place}: error: {column}{}\n", error.message))
}

fn first_stable(equilibria: &[Equilibrium]) -> Option<&Equilibrium> {
    equilibria.iter().find(|e| {
        matches!(
            e.stability,
            Stability::Stable | Stability::AsymptoticallyStable
        )
    })
}

fn compare_with(input: &ModelInput) -> Result<Comparison, CliError> {
    let model = &input.model;
    let analysis =
        analyze(model, &[]).map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))?;
    let Some(equilibrium) = first_stable(&analysis.equilibria) else {
        return Err(CliError::Failed(format!(
            "{}: the model has no stable equilibrium to compare the measurement with",
            input.file_name
        )));
    };
    let mode = equilibrium.modes.first();
    let Some(omega_n) = mode.and_then(|m| m.omega_n).filter(|w| *w > 0.0) else {
        return Err(CliError::Failed(format!(
            "{}: the first mode of the stable equilibrium has no natural frequency",
            input.file_name
        )));
    };
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    Ok(Comparison {
        file_name: input.file_name.clone(),
        equilibrium: equilibrium.point.clone(),
        point_text: describe_point(&names, &equilibrium.values),
        omega_n,
        zeta: mode.and_then(|m| m.zeta),
    })
}

/// (measured − model) / model; `None` when the model's value is 0.
fn relative_difference(model: f64, measured: f64) -> Option<f64> {
    (model != 0.0 && model.is_finite()).then(|| (measured - model) / model)
}

fn percent(difference: Option<f64>) -> String {
    difference.map_or_else(
        || "-".to_string(),
        |d| format!("{}%", format_number(100.0 * d)),
    )
}

fn comparison_text(comparison: &Comparison, measured: &Identification) -> String {
    let rows = [
        (
            "ω_n [rad/s]",
            format_number(comparison.omega_n),
            format_number(measured.omega_n),
            percent(relative_difference(comparison.omega_n, measured.omega_n)),
        ),
        (
            "ζ",
            comparison
                .zeta
                .map_or_else(|| "-".to_string(), format_number),
            format_number(measured.zeta),
            percent(
                comparison
                    .zeta
                    .and_then(|z| relative_difference(z, measured.zeta)),
            ),
        ),
    ];
    let mut out = format!(
        "compared with {} (equilibrium {}, mode 1):\n",
        comparison.file_name, comparison.point_text
    );
    out.push_str(&format!(
        "  {:<12} {:>12} {:>12} {:>12}\n",
        "", "model", "measured", "difference"
    ));
    for (name, model, measured, difference) in rows {
        let pad = 12usize.saturating_sub(name.chars().count());
        out.push_str(&format!(
            "  {name}{} {model:>12} {measured:>12} {difference:>12}\n",
            " ".repeat(pad)
        ));
    }
    out
}

fn number(value: f64) -> Value {
    serde_json::Number::from_f64(value).map_or(Value::Null, Value::Number)
}

fn comparison_json(comparison: &Comparison, measured: &Identification) -> Value {
    let mut object = Map::new();
    object.insert(
        "file".to_string(),
        Value::String(comparison.file_name.clone()),
    );
    object.insert(
        "equilibrium".to_string(),
        Value::Object(comparison.equilibrium.clone()),
    );
    object.insert("omega_n".to_string(), number(comparison.omega_n));
    object.insert(
        "zeta".to_string(),
        comparison.zeta.map_or(Value::Null, number),
    );
    object.insert(
        "omega_n_difference".to_string(),
        relative_difference(comparison.omega_n, measured.omega_n).map_or(Value::Null, number),
    );
    object.insert(
        "zeta_difference".to_string(),
        comparison
            .zeta
            .and_then(|z| relative_difference(z, measured.zeta))
            .map_or(Value::Null, number),
    );
    Value::Object(object)
}
