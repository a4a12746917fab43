//! `vib identify DATA.csv` (spec §4): runs [`crate::analysis::identify`],
//! locates its errors in the CSV, and with `--model` compares the measured
//! ω_n and ζ with the model's first stable equilibrium; the text and JSON
//! are `report::identify`'s.

use super::{CliError, CommandOutput, DataInput, IdentifyArgs, ModelInput};
use crate::analysis::identify::{IdentifyError, compare_with_model, identify};
use crate::report::identify::{comparison_text, identify_json, render_text};

/// Runs `vib identify` on a data file, with the optional `--model`.
pub fn run_identify(
    data: &DataInput,
    model: Option<&ModelInput>,
    args: &IdentifyArgs,
) -> Result<CommandOutput, CliError> {
    let measured = identify(&data.text, args.column.as_deref())
        .map_err(|error| located(&data.file_name, &error))?;
    let comparison = model
        .map(|input| {
            compare_with_model(&input.model, &measured)
                .map(|comparison| (input.file_name.as_str(), comparison))
                .map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))
        })
        .transpose()?;
    let comparison = comparison.as_ref().map(|(name, c)| (*name, c));
    if args.json {
        let text = identify_json(&measured, comparison)
            .map_err(|e| CliError::Failed(format!("cannot write JSON: {e}")))?;
        return Ok(CommandOutput::text(text));
    }
    let mut text = render_text(&measured);
    if let Some((file_name, comparison)) = comparison {
        text.push('\n');
        text.push_str(&comparison_text(file_name, comparison, &measured));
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
    CliError::Model(format!("{place}: error: {column}{}\n", error.kind))
}
