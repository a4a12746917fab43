//! `vib backbone` (spec §3.9, §4): the free periodic motions of a mode of
//! the full nonlinear model against amplitude, as text or the JSON of
//! §4.1, and optionally a plot of frequency against amplitude.

use super::{BackboneArgs, CliError, CommandOutput, ModelInput, OutputFile};
use crate::analysis::periodic::{PeriodicError, backbone};
use crate::mechanics::derive;
use crate::model::{Model, resolve_unit_text, split_number};

/// `--to`: a number in the leading coordinate's declared unit, or with a
/// unit of its dimension (`'90 deg'`). Resolved once the leading
/// coordinate is known, so the text is kept until then.
fn target_in_si(model: &Model, lead: usize, text: &str) -> Result<f64, CliError> {
    let usage = |why: String| CliError::Usage(format!("--to {text}: {why}"));
    let (value, unit) =
        split_number(text.trim()).ok_or_else(|| usage("not a number".to_string()))?;
    let coord = model
        .coords
        .get(lead)
        .ok_or_else(|| usage("the model has no coordinates".to_string()))?;
    let scale = match unit.trim() {
        "" => coord.unit_scale,
        unit => {
            let resolved = resolve_unit_text(unit).map_err(usage)?;
            if resolved.dimension != coord.dimension {
                return Err(usage(format!(
                    "'{unit}' is {}, but {} is {}",
                    crate::units::describe(resolved.dimension),
                    coord.name,
                    crate::units::describe(coord.dimension)
                )));
            }
            resolved.scale
        }
    };
    let si = value * scale;
    if !(si > 0.0 && si.is_finite()) {
        return Err(usage("the amplitude must be positive".to_string()));
    }
    Ok(si)
}

fn failure(input: &ModelInput, e: PeriodicError) -> CliError {
    match e {
        PeriodicError::NoSuchMode { .. } => CliError::Usage(format!("--mode: {e}")),
        other => CliError::Failed(format!("{}: {other}", input.file_name)),
    }
}

/// Runs `vib backbone` on a checked model.
pub fn run_backbone(input: &ModelInput, args: &BackboneArgs) -> Result<CommandOutput, CliError> {
    let model = &input.model;
    if let Some(path) = &args.plot {
        super::check_svg_name("--plot", path)?;
    }
    let mut derived =
        derive(model).map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))?;
    // `--to` is in the unit of the mode's leading coordinate.
    let to = match &args.to {
        None => None,
        Some(text) => {
            let lead = crate::analysis::periodic::backbone::leading_coordinate(
                model,
                &mut derived,
                args.mode,
            )
            .map_err(|e| failure(input, e))?;
            Some(target_in_si(model, lead, text)?)
        }
    };
    let result = backbone(model, &mut derived, args.mode, to).map_err(|e| failure(input, e))?;
    let mut output = if args.json {
        CommandOutput::text(crate::report::periodic::backbone_json(&result))
    } else {
        CommandOutput::text(crate::report::periodic::backbone_text(&result, model))
    };
    if let Some(path) = &args.plot {
        let svg = crate::report::periodic_plot::backbone_plot(&result, model)
            .map_err(|e| CliError::Failed(format!("cannot draw the plot: {e}")))?;
        output.files.push(OutputFile {
            path: path.clone(),
            contents: svg.into_bytes(),
        });
    }
    Ok(output)
}
