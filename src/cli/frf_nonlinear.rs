//! `vib frf --nonlinear` (spec §3.9): the periodic steady states of the
//! full model under its own harmonic forcing, continued in the forcing
//! frequency through folds; text or the JSON of §3.9, and a plot of the
//! amplitude against the frequency with the linear response and the
//! backbone beside it.

use super::{CliError, CommandOutput, FrfArgs, ModelInput, OutputFile, SweepSpec};
use crate::analysis::periodic::{
    PeriodicError, nonlinear_response, nonlinear_response_without_overlays,
};
use crate::mechanics::derive;

/// Runs the nonlinear response of parameter `p` over the sweep `spec`
/// (its written values times `scale` are SI).
pub fn run_nonlinear(
    input: &ModelInput,
    args: &FrfArgs,
    p: usize,
    spec: &SweepSpec,
    scale: f64,
) -> Result<CommandOutput, CliError> {
    let model = &input.model;
    let mut derived =
        derive(model).map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))?;
    let (start, stop, step) = (spec.start * scale, spec.stop * scale, spec.step * scale);
    // The linear curve and the backbones are drawn, never printed.
    let follow = if args.plot.is_some() {
        nonlinear_response
    } else {
        nonlinear_response_without_overlays
    };
    let response = follow(model, &mut derived, p, start, stop, step).map_err(|e| match e {
        PeriodicError::BadRange => CliError::Usage(format!("--param {}: {e}", spec.text)),
        PeriodicError::NotDriven | PeriodicError::Parametric => {
            CliError::Usage(format!("--nonlinear: {e}"))
        }
        other => CliError::Failed(format!("{}: {other}", input.file_name)),
    })?;
    let mut output = if args.json {
        CommandOutput::text(crate::report::periodic::response_json(&response))
    } else {
        CommandOutput::text(crate::report::periodic::response_text(&response, model))
    };
    if let Some(path) = &args.plot {
        let svg = crate::report::periodic_plot::response_plot(&response, model)
            .map_err(|e| CliError::Failed(format!("cannot draw the plot: {e}")))?;
        output.files.push(OutputFile {
            path: path.clone(),
            contents: svg.into_bytes(),
        });
    }
    Ok(output)
}
