//! `vib simulate` (spec §4): integrates the nonlinear (or, with `--linear`,
//! the linearised) equations; CSV on stdout or `--output`, an SVG plot with
//! `--plot`. Files are written only when the whole run succeeded.

use super::analyze::point_to_si;
use super::{CliError, CommandOutput, Method as CliMethod, ModelInput, OutputFile, SimulateArgs};
use crate::numeric::Method;
use crate::numeric::simulate::{Settings, simulate};
use crate::report::svg::{LinePlot, Series, line_plot};

/// Runs `vib simulate` on a checked model.
pub fn run_simulate(input: &ModelInput, args: &SimulateArgs) -> Result<CommandOutput, CliError> {
    let model = &input.model;
    let linear_about = if args.linear {
        Some(match &args.at {
            Some(p) => point_to_si(model, p)?,
            None => vec![0.0; model.coords.len()],
        })
    } else {
        if args.at.is_some() {
            return Err(CliError::Usage("--at goes with --linear".to_string()));
        }
        None
    };
    let settings = Settings {
        method: match args.method {
            CliMethod::Rk45 => Method::Rk45,
            CliMethod::Rk4 => Method::Rk4,
            CliMethod::Euler => Method::Euler,
            CliMethod::Verlet => Method::Verlet,
        },
        dt: args.dt,
        rtol: args.rtol,
        atol: args.atol,
        t_end: args.t_end,
        every: args.every,
        linear_about,
    };
    let trajectory = crate::syntax::with_large_stack(|| simulate(model, &settings))
        .map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))?;
    let csv = trajectory.to_csv();
    let mut output = CommandOutput::default();
    for note in &trajectory.notes {
        output.stderr.push_str(&format!("note: using {note}\n"));
    }
    if let Some(path) = &args.plot {
        let n = model.coords.len();
        let series = model
            .coords
            .iter()
            .enumerate()
            .map(|(i, c)| Series {
                name: if c.si_unit.is_empty() {
                    c.name.clone()
                } else {
                    format!("{} [{}]", c.name, c.si_unit)
                },
                points: trajectory.rows.iter().map(|r| (r[0], r[1 + i])).collect(),
            })
            .collect::<Vec<_>>();
        let units: Vec<&str> = model.coords.iter().map(|c| c.si_unit.as_str()).collect();
        let y_label = if n == 1 {
            series[0].name.clone()
        } else if units.iter().all(|u| *u == units[0]) && !units[0].is_empty() {
            format!("coordinates [{}]", units[0])
        } else {
            "coordinates (SI)".to_string()
        };
        let plot = LinePlot {
            title: model
                .title
                .clone()
                .unwrap_or_else(|| input.file_name.clone()),
            x_label: "t [s]".to_string(),
            y_label,
            series,
        };
        let svg =
            line_plot(&plot).map_err(|e| CliError::Failed(format!("cannot draw the plot: {e}")))?;
        output.files.push(OutputFile {
            path: path.clone(),
            contents: svg.into_bytes(),
        });
    }
    match &args.output {
        Some(path) => output.files.push(OutputFile {
            path: path.clone(),
            contents: csv.into_bytes(),
        }),
        None => output.stdout = csv,
    }
    Ok(output)
}
