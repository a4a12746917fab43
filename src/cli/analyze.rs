//! `vib analyze` (spec §4): equilibria, linearisation, modes, damping,
//! stability and the free response, as text or the JSON of §4.1.

use super::args::Point;
use super::flags::flag;
use super::{AnalyzeArgs, CliError, CommandOutput, ModelInput};
use crate::analysis::driver::analyze;
use crate::model::{Model, resolve_unit_text};
use crate::units;

/// Converts `--at NAME=VALUE[UNIT],...` to SI, coordinates not named at 0.
pub(crate) fn point_to_si(model: &Model, point: &Point) -> Result<Vec<f64>, CliError> {
    let mut values = vec![0.0; model.coords.len()];
    for v in &point.values {
        let Some(i) = model.coords.iter().position(|c| c.name == v.name) else {
            let names = model.coords.iter().map(|c| c.name.as_str());
            let hint = match crate::diagnostics::suggest(&v.name, names) {
                Some(s) => format!("; did you mean '{s}'?"),
                None => String::new(),
            };
            return Err(CliError::Usage(format!(
                "--at: '{}' is not a coordinate of this model{hint}",
                v.name
            )));
        };
        let coord = &model.coords[i];
        let unit_text = v.unit.clone().unwrap_or_else(|| coord.unit.clone());
        let scale = if unit_text.is_empty() {
            1.0
        } else {
            let resolved = resolve_unit_text(&unit_text)
                .map_err(|e| CliError::Usage(format!("--at {}: {e}", v.text)))?;
            if resolved.dimension != coord.dimension {
                return Err(CliError::Usage(format!(
                    "--at {}: '{}' is {} but '{unit_text}' is {}",
                    v.text,
                    coord.name,
                    units::describe(coord.dimension),
                    units::describe(resolved.dimension)
                )));
            }
            resolved.scale
        };
        values[i] = v.value * scale;
    }
    Ok(values)
}

/// Runs `vib analyze` on a checked model.
pub fn run_analyze(input: &ModelInput, args: &AnalyzeArgs) -> Result<CommandOutput, CliError> {
    let model = &input.model;
    let points = args
        .at
        .iter()
        .map(|p| point_to_si(model, p))
        .collect::<Result<Vec<_>, _>>()?;
    let mut analysis = analyze(model, &points)
        .map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))?;
    crate::analysis::periodic::add_honesty_notes(model, &mut analysis);
    let mut output = if args.json {
        let text = crate::report::json::analysis(&analysis, flag)
            .map_err(|e| CliError::Failed(format!("cannot write JSON: {e}")))?;
        CommandOutput::text(format!("{text}\n"))
    } else {
        CommandOutput::text(crate::report::text::analysis_listing(
            &analysis, model, flag, args.all,
        ))
    };
    for e in analysis.equilibria.iter().filter(|e| e.not_an_equilibrium) {
        let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
        output.stderr.push_str(&format!(
            "warning: {} is not an equilibrium (the forces there do not balance)\n",
            crate::analysis::driver::describe_point(&names, &e.values)
        ));
    }
    Ok(output)
}
