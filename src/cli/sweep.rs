//! `vib sweep` (spec §4): runs the parameter sweep of
//! [`crate::analysis::sweep`], prints its report ([`crate::report::sweep`])
//! and writes the plot ([`crate::report::sweep_plot`]); a progress bar on a
//! terminal's stderr when the sweep is slow.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use super::progress::Progress;
use super::{CliError, CommandOutput, ModelInput, OutputFile, SweepArgs};
use crate::analysis::sweep::{Sweep, SweepError, SweepParameter, sweep};
use crate::diagnostics::render;
use crate::report::sweep::{sweep_json_text, sweep_text};
use crate::report::sweep_plot::sweep_plot;

/// How often the progress bar is redrawn.
const PROGRESS_REFRESH: Duration = Duration::from_millis(100);

/// Runs `vib sweep` on a checked model.
pub fn run_sweep(input: &ModelInput, args: &SweepArgs) -> Result<CommandOutput, CliError> {
    if let Some(path) = &args.plot {
        super::check_svg_name("--plot", path)?;
    }
    let spec = &args.param;
    let parameter = SweepParameter {
        name: spec.name.clone(),
        values: spec.values(),
        unit: spec.unit.clone(),
        text: spec.text.clone(),
    };
    let result = sweep_with_progress(input, &parameter);
    let result = result.map_err(|error| sweep_error(input, &parameter, error))?;

    let mut output = if args.json {
        let text = sweep_json_text(&result)
            .map_err(|e| CliError::Failed(format!("cannot write JSON: {e}")))?;
        CommandOutput::text(text)
    } else {
        CommandOutput::text(sweep_text(&result))
    };
    for note in &result.notes {
        output.stderr.push_str(&format!("note: {note}\n"));
    }
    if let Some(path) = &args.plot {
        let svg = sweep_plot(&result)
            .map_err(|e| CliError::Failed(format!("cannot draw the plot: {e}")))?;
        output.files.push(OutputFile {
            path: path.clone(),
            contents: svg.into_bytes(),
        });
    }
    Ok(output)
}

fn sweep_error(input: &ModelInput, parameter: &SweepParameter, error: SweepError) -> CliError {
    match error {
        SweepError::Parameter(reason) => {
            CliError::Usage(format!("--param {}: {reason}", parameter.text))
        }
        SweepError::Usage(error) => CliError::Usage(match error.value_text() {
            Some(text) => format!("--set {text}: {error}"),
            None => error.to_string(),
        }),
        SweepError::Model { at, diagnostics } => CliError::Model(format!(
            "{}note: with --param {at}\n",
            render(&input.file_name, &input.source, &diagnostics)
        )),
        other @ SweepError::NoValues => CliError::Failed(format!("{}: {other}", input.file_name)),
    }
}

/// Runs the sweep on a helper thread while this thread draws the progress
/// bar: the caller holds the stderr lock (reentrant, so only this thread
/// may write to stderr).
// The error comes back once per run (the core's own `sweep` returns it
// unboxed too); boxing it here would buy nothing.
#[allow(clippy::result_large_err)]
fn sweep_with_progress(
    input: &ModelInput,
    parameter: &SweepParameter,
) -> Result<Sweep, SweepError> {
    let finished = AtomicUsize::new(0);
    let drawing = std::thread::current();
    let joined = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let result = sweep(&input.source, &input.overrides, parameter, &|| {
                finished.fetch_add(1, Ordering::Relaxed);
            });
            drawing.unpark();
            result
        });
        let mut progress = Progress::new("sweep", parameter.values.len());
        while !worker.is_finished() {
            std::thread::park_timeout(PROGRESS_REFRESH);
            progress.update(finished.load(Ordering::Relaxed));
        }
        progress.finish();
        worker.join()
    });
    match joined {
        Ok(result) => result,
        Err(panic) => std::panic::resume_unwind(panic),
    }
}
