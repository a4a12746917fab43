//! `vib map` (spec §3.10): the two-parameter stability map of
//! [`crate::analysis::map`], printed by [`crate::report::map`], drawn by
//! [`crate::report::study_plot::map_plot`].

use super::analyze::point_to_si;
use super::{CliError, CommandOutput, MapArgs, ModelInput, OutputFile, check_svg_name};
use crate::analysis::map::{MapError, map};
use crate::analysis::sweep::SweepParameter;
use crate::report::map::{map_json_text, map_text};
use crate::report::study_plot::map_plot;

/// Runs `vib map` on a checked model.
pub fn run_map(input: &ModelInput, args: &MapArgs) -> Result<CommandOutput, CliError> {
    if let Some(path) = &args.plot {
        check_svg_name("--plot", path)?;
    }
    let [a, b] = args.param.as_slice() else {
        return Err(CliError::Usage(format!(
            "--param: vib map takes exactly two parameters (--param A=START:STOP:STEP --param B=START:STOP:STEP), {} given",
            args.param.len()
        )));
    };
    let parameters: Vec<SweepParameter> = [a, b]
        .iter()
        .map(|spec| SweepParameter {
            name: spec.name.clone(),
            values: spec.values(),
            unit: spec.unit.clone(),
            text: spec.text.clone(),
        })
        .collect();
    let at = match &args.at {
        Some(point) => point_to_si(&input.model, point)?,
        None => vec![0.0; input.model.coords.len()],
    };
    let result = map(&input.model, &parameters[0], &parameters[1], &at).map_err(|e| match e {
        MapError::Parameter(which, reason) => CliError::Usage(format!(
            "--param {}: {reason}",
            parameters.get(which).map_or("", |p| p.text.as_str())
        )),
        MapError::SameParameter(_) | MapError::TooLarge(_) | MapError::NoValues => {
            CliError::Usage(format!("--param: {e}"))
        }
        MapError::Study(e) => CliError::Failed(format!("{}: {e}", input.file_name)),
    })?;
    let mut output = if args.json {
        CommandOutput::text(
            map_json_text(&result)
                .map_err(|e| CliError::Failed(format!("cannot write JSON: {e}")))?,
        )
    } else {
        CommandOutput::text(map_text(&result))
    };
    if let Some(path) = &args.plot {
        output.files.push(OutputFile {
            path: path.clone(),
            contents: map_plot(&result).into_bytes(),
        });
    }
    Ok(output)
}
