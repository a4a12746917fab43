//! `vib eom` (spec §4): the equations of motion in text, LaTeX or JSON, and
//! with `--steps` the derivation (and the energy method for one
//! conservative coordinate).

use super::{CliError, CommandOutput, EomArgs, EomFormat, ModelInput};
use crate::mechanics::derive_equations;
use crate::report::text;
use crate::symbolic::Syntax;

/// Runs `vib eom` on a checked model.
pub fn run_eom(input: &ModelInput, args: &EomArgs) -> Result<CommandOutput, CliError> {
    let model = &input.model;
    let steps = args.steps;
    let format = args.format;
    let result = render(model, steps, format);
    result
        .map(CommandOutput::text)
        .map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))
}

/// The equations (or the derivation) of `model` in `format`.
fn render(model: &crate::model::Model, steps: bool, format: EomFormat) -> Result<String, String> {
    // The equations are printed, never compiled: no mass-matrix form.
    let mut derived = derive_equations(model).map_err(|e| e.to_string())?;
    let text = match format {
        EomFormat::Json => {
            text::equations_json_text(model, &mut derived, steps).map_err(|e| e.to_string())?
        }
        EomFormat::Text | EomFormat::Latex => {
            let syntax = if format == EomFormat::Latex {
                Syntax::Latex
            } else {
                Syntax::Text
            };
            if steps {
                text::steps(model, &mut derived, syntax)
            } else {
                text::equations(&derived, syntax)
            }
        }
    };
    // The process ends after printing: leave the store to the operating
    // system instead of freeing it piece by piece.
    std::mem::forget(derived);
    Ok(text)
}
