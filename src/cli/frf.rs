//! `vib frf` (spec §3.6, §4): the frequency response of the linearisation
//! at the first stable equilibrium, to the model's own harmonic forcing
//! swept in its frequency parameter (`--param`) or to a unit harmonic force
//! on one coordinate (`--input` with `--omega`); as a table or the JSON of
//! §4.1 (written to stdout as it is formatted), and optionally a Bode
//! diagram.

use super::args::SweepSpec;
use super::flags::flag;
use std::io::Write;

use super::{CliError, CommandOutput, FrfArgs, ModelInput, StagedFile};
use crate::analysis::forced::{Drive, SweepFailure, frequency_sweep};
use crate::mechanics::derive;
use crate::model::{Model, resolve_unit_text};
use crate::units;

/// `'NAME' is not a coordinate of this model; did you mean 'x'?`
fn coordinate_index(model: &Model, option: &str, name: &str) -> Result<usize, CliError> {
    model
        .coords
        .iter()
        .position(|c| c.name == name)
        .ok_or_else(|| {
            let hint =
                crate::diagnostics::suggest(name, model.coords.iter().map(|c| c.name.as_str()))
                    .map(|s| format!("; did you mean '{s}'?"))
                    .unwrap_or_default();
            CliError::Usage(format!(
                "{option}: '{name}' is not a coordinate of this model{hint}"
            ))
        })
}

/// The sweep's values in SI: a value without a unit is in `unit` (the
/// declared unit of the parameter), a written unit must have `dimension`.
fn values_in_si(
    spec: &SweepSpec,
    option: &str,
    default_scale: f64,
    dimension: units::Dimension,
) -> Result<Vec<f64>, CliError> {
    let scale = scale_to_si(spec, option, default_scale, dimension)?;
    Ok(spec.values().into_iter().map(|v| v * scale).collect())
}

/// The factor from the sweep's written values to SI.
fn scale_to_si(
    spec: &SweepSpec,
    option: &str,
    default_scale: f64,
    dimension: units::Dimension,
) -> Result<f64, CliError> {
    Ok(match &spec.unit {
        None => default_scale,
        Some(unit) => {
            let resolved = resolve_unit_text(unit)
                .map_err(|e| CliError::Usage(format!("{option} {}: {e}", spec.text)))?;
            if resolved.dimension != dimension {
                return Err(CliError::Usage(format!(
                    "{option} {}: '{unit}' is {}, expected {}",
                    spec.text,
                    units::describe(resolved.dimension),
                    units::describe(dimension)
                )));
            }
            resolved.scale
        }
    })
}

/// Runs `vib frf` on a checked model. Once the sweep is made and its plot
/// staged beside its target, the table or JSON is written to `stdout` as
/// it is formatted (never held whole).
pub fn run_frf(
    input: &ModelInput,
    args: &FrfArgs,
    stdout: &mut dyn Write,
) -> Result<CommandOutput, CliError> {
    let model = &input.model;
    if let Some(path) = &args.plot {
        super::check_svg_name("--plot", path)?;
    }
    let output = args
        .output
        .as_deref()
        .map(|name| coordinate_index(model, "--output", name))
        .transpose()?;
    let (drive, values) = match (&args.param, &args.input, &args.omega) {
        (Some(spec), None, None) => {
            let Some(p) = model.params.iter().position(|p| p.name == spec.name) else {
                let hint = crate::diagnostics::suggest(
                    &spec.name,
                    model.params.iter().map(|p| p.name.as_str()),
                )
                .map(|s| format!("; did you mean '{s}'?"))
                .unwrap_or_default();
                return Err(CliError::Usage(format!(
                    "--param: '{}' is not a parameter of this model{hint}",
                    spec.name
                )));
            };
            let parameter = &model.params[p];
            if args.nonlinear {
                let scale =
                    scale_to_si(spec, "--param", parameter.unit_scale, parameter.dimension)?;
                return super::frf_nonlinear::run_nonlinear(input, args, p, spec, scale);
            }
            let values = values_in_si(spec, "--param", parameter.unit_scale, parameter.dimension)?;
            (Drive::Parameter(p), values)
        }
        (None, Some(name), Some(spec)) => {
            let j = coordinate_index(model, "--input", name)?;
            let per_second = resolve_unit_text("1/s")
                .map_err(CliError::Failed)?
                .dimension;
            (
                Drive::Input(j),
                values_in_si(spec, "--omega", 1.0, per_second)?,
            )
        }
        _ => {
            return Err(CliError::Usage(
                "give either --param NAME=START:STOP:STEP or --input NAME --omega START:STOP:STEP"
                    .to_string(),
            ));
        }
    };
    let sweep = derive(model)
        .map_err(SweepFailure::Derive)
        .and_then(|mut derived| frequency_sweep(model, &mut derived, &drive, &values, output))
        .map_err(|e| match e {
            e if e.is_usage() => CliError::Usage(e.describe(flag)),
            other => CliError::Failed(format!("{}: {}", input.file_name, other.describe(flag))),
        })?;
    let mut out = CommandOutput::default();
    if let Some(path) = &args.plot {
        let svg = crate::report::bode::bode_plot(&sweep, model)
            .map_err(|e| CliError::Failed(format!("cannot draw the plot: {e}")))?;
        let (staged, mut file) = StagedFile::create(path)?;
        file.write_all(svg.as_bytes())
            .map_err(|e| CliError::Failed(format!("cannot write '{}': {e}", path.display())))?;
        out.staged.push(staged);
    }
    let written = if args.json {
        crate::report::frf::write_sweep_json(stdout, &sweep)
    } else {
        crate::report::frf::write_sweep_text(stdout, &sweep, model)
    };
    written.map_err(|e| CliError::Failed(format!("cannot write the output: {e}")))?;
    for note in &sweep.notes {
        out.stderr.push_str(&format!("note: {note}\n"));
    }
    Ok(out)
}
