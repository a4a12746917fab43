//! `vib sweep` (spec §4): formats a parameter sweep of
//! [`crate::analysis::sweep`] as a table (or JSON), the stability changes,
//! an optional SVG plot of ω_n, and a progress bar on a terminal's stderr
//! when the sweep is slow.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::{CliError, CommandOutput, ModelInput, OutputFile, SweepArgs};
use crate::analysis::driver::describe_point;
use crate::analysis::format_number;
use crate::analysis::sweep::{Sweep, SweepError, SweepParameter, sweep};
use crate::diagnostics::render;
use crate::report::svg::{LinePlot, Series, line_plot};

/// The progress bar appears only once a sweep has run this long.
const PROGRESS_DELAY: Duration = Duration::from_secs(1);

/// How often the progress bar is redrawn.
const PROGRESS_REFRESH: Duration = Duration::from_millis(100);

/// Runs `vib sweep` on a checked model.
pub fn run_sweep(input: &ModelInput, args: &SweepArgs) -> Result<CommandOutput, CliError> {
    let spec = &args.param;
    let parameter = SweepParameter {
        name: spec.name.clone(),
        values: spec.values(),
        unit: spec.unit.clone(),
        text: spec.text.clone(),
    };
    let result = sweep_with_progress(input, &parameter);
    let result = result.map_err(|error| sweep_error(input, error))?;

    let mut output = if args.json {
        let text = serde_json::to_string_pretty(&result)
            .map_err(|e| CliError::Failed(format!("cannot write JSON: {e}")))?;
        CommandOutput::text(format!("{text}\n"))
    } else {
        CommandOutput::text(render_sweep(&result))
    };
    for note in &result.notes {
        output.stderr.push_str(&format!("note: {note}\n"));
    }
    if let Some(path) = &args.plot {
        let svg = line_plot(&plot_of(&result))
            .map_err(|e| CliError::Failed(format!("cannot draw the plot: {e}")))?;
        output.files.push(OutputFile {
            path: path.clone(),
            contents: svg.into_bytes(),
        });
    }
    Ok(output)
}

fn sweep_error(input: &ModelInput, error: SweepError) -> CliError {
    match error {
        SweepError::Usage(message) => CliError::Usage(message),
        SweepError::Model { at, diagnostics } => CliError::Model(format!(
            "{}note: with --param {at}\n",
            render(&input.file_name, &input.source, &diagnostics)
        )),
        other @ (SweepError::Analyze { .. } | SweepError::NoValues) => {
            CliError::Failed(format!("{}: {other}", input.file_name))
        }
    }
}

/// Runs the sweep on a helper thread while this thread draws the progress
/// bar: the caller holds the stderr lock (reentrant, so only this thread
/// may write to stderr).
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
        let mut progress = Progress::new(parameter.values.len());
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

/// A progress bar on stderr, drawn only on a terminal and only once the
/// sweep has taken longer than [`PROGRESS_DELAY`].
struct Progress {
    bar: Option<ProgressBar>,
    total: usize,
    started: Instant,
    terminal: bool,
}

impl Progress {
    fn new(total: usize) -> Progress {
        Progress {
            bar: None,
            total,
            started: Instant::now(),
            terminal: std::io::stderr().is_terminal(),
        }
    }

    fn update(&mut self, finished: usize) {
        if self.bar.is_none() && self.terminal && self.started.elapsed() > PROGRESS_DELAY {
            let bar = ProgressBar::with_draw_target(
                Some(self.total as u64),
                ProgressDrawTarget::stderr(),
            );
            if let Ok(style) = ProgressStyle::with_template("sweep {bar:40} {pos}/{len} {eta}") {
                bar.set_style(style);
            }
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(finished as u64);
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// `k [N/m]`, or just `k` for a dimensionless parameter.
fn parameter_heading(result: &Sweep) -> String {
    if result.unit.is_empty() {
        result.parameter.clone()
    } else {
        format!("{} [{}]", result.parameter, result.unit)
    }
}

fn optional(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), format_number)
}

/// The table (one row per value and equilibrium), then the stability changes.
pub(crate) fn render_sweep(result: &Sweep) -> String {
    let mode_count = result
        .rows
        .iter()
        .flat_map(|row| row.equilibria.iter().map(|e| e.modes.len()))
        .max()
        .unwrap_or(1)
        .max(1);
    let mut header = vec![
        parameter_heading(result),
        "equilibrium".to_string(),
        "ω_n [rad/s]".to_string(),
        "f_n [Hz]".to_string(),
        "ζ".to_string(),
    ];
    for mode in 2..=mode_count {
        header.push(format!("ω_n{mode} [rad/s]"));
    }
    header.push("stability".to_string());

    let mut table: Vec<Vec<String>> = vec![header];
    for row in &result.rows {
        let value = format_number(result.in_declared_unit(row.value));
        if row.equilibria.is_empty() {
            let mut cells = vec![value, "(none)".to_string()];
            cells.resize(table.first().map_or(0, Vec::len), String::new());
            table.push(cells);
            continue;
        }
        for equilibrium in &row.equilibria {
            let first = equilibrium.modes.first();
            let mut cells = vec![
                value.clone(),
                describe_point(&result.coordinates, &equilibrium.values),
                optional(first.and_then(|m| m.omega_n)),
                optional(first.and_then(|m| m.f_n)),
                optional(first.and_then(|m| m.zeta)),
            ];
            for mode in 1..mode_count {
                cells.push(optional(
                    equilibrium.modes.get(mode).and_then(|m| m.omega_n),
                ));
            }
            cells.push(equilibrium.stability.label().to_string());
            table.push(cells);
        }
    }

    let mut out = String::new();
    out.push_str(&format!(
        "sweep of {} over {} values{}\n\n",
        result.parameter,
        result.rows.len(),
        result
            .title
            .as_ref()
            .map(|t| format!(": {t}"))
            .unwrap_or_default()
    ));
    out.push_str(&format_table(&table));
    out.push('\n');
    if result.transitions.is_empty() {
        out.push_str("stability changes: none\n");
    } else {
        out.push_str("stability changes:\n");
        for transition in &result.transitions {
            out.push_str(&format!(
                "  equilibrium {}: {} -> {} at {} = {}\n",
                describe_point(&result.coordinates, &transition.position),
                transition.from.label(),
                transition.to.label(),
                result.parameter,
                result.value_text(transition.value)
            ));
        }
    }
    out
}

/// Columns padded to their widest cell (in characters): the parameter value
/// and the numbers right-aligned, the point and the label left-aligned.
fn format_table(table: &[Vec<String>]) -> String {
    let columns = table.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            table
                .iter()
                .filter_map(|row| row.get(c))
                .map(|cell| cell.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for row in table {
        let mut line = String::new();
        for (c, cell) in row.iter().enumerate() {
            let width = widths.get(c).copied().unwrap_or(0);
            let pad = " ".repeat(width.saturating_sub(cell.chars().count()));
            if c > 0 {
                line.push_str("  ");
            }
            let left_aligned = c == 1 || c + 1 == columns;
            if left_aligned {
                line.push_str(cell);
                line.push_str(&pad);
            } else {
                line.push_str(&pad);
                line.push_str(cell);
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// ω_n of the first mode of each equilibrium (by its place in the list)
/// against the parameter in its declared unit.
fn plot_of(result: &Sweep) -> LinePlot {
    let count = result
        .rows
        .iter()
        .map(|row| row.equilibria.len())
        .max()
        .unwrap_or(0);
    let series = (0..count)
        .map(|index| Series {
            name: format!("equilibrium {}", index + 1),
            points: result
                .rows
                .iter()
                .filter_map(|row| {
                    let omega = row.equilibria.get(index)?.modes.first()?.omega_n?;
                    Some((result.in_declared_unit(row.value), omega))
                })
                .collect(),
        })
        .collect();
    LinePlot {
        title: format!("ωn of the first mode against {}", result.parameter),
        x_label: parameter_heading(result),
        y_label: "ωn [rad/s]".to_string(),
        series,
    }
}
