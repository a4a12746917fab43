//! `vib simulate` (spec §4): integrates the nonlinear (or, with `--linear`,
//! the linearised) equations; CSV on stdout or `--output`, an SVG plot with
//! `--plot`. Rows are formatted and written as the integrator produces them
//! (into a temporary beside `--output`, renamed when the whole run
//! succeeded; stdout gets the text only after success), and the plot keeps
//! only what it can show, so memory does not grow with the run's length.

use std::io::{BufWriter, Write};

use super::analyze::point_to_si;
use super::{CliError, CommandOutput, ModelInput, OutputFile, SimulateArgs, StagedFile};
use crate::analysis::simulation::{RowSink, Settings, simulate};
use crate::report::csv::CsvWriter;
use crate::report::envelope::Envelope;
use crate::report::svg::{LinePlot, Series, line_plot};
use crate::symbolic::Backend;

/// Where the rows go while the run lasts: the CSV writer and the plot's
/// envelopes; the first write error is kept and reported after the run.
struct Rows<W: Write> {
    csv: CsvWriter<W>,
    error: Option<std::io::Error>,
    /// With `--plot`: how many coordinates, and their envelopes once the
    /// end time is known.
    plotted: Option<usize>,
    plot: Vec<Envelope>,
}

impl<W: Write> RowSink for Rows<W> {
    fn header(&mut self, columns: &[String], t_end: f64) {
        if let Some(n) = self.plotted {
            self.plot = (0..n).map(|_| Envelope::new(0.0, t_end)).collect();
        }
        if self.error.is_none()
            && let Err(e) = self.csv.header(columns)
        {
            self.error = Some(e);
        }
    }

    fn row(&mut self, values: &[f64]) {
        if let Some((&t, rest)) = values.split_first() {
            for (envelope, &q) in self.plot.iter_mut().zip(rest) {
                envelope.push(t, q);
            }
        }
        if self.error.is_none()
            && let Err(e) = self.csv.row(values)
        {
            self.error = Some(e);
        }
    }
}

/// A finished run: its notes, the plot's points per coordinate, the writer.
type Finished<W> = (crate::analysis::simulation::Run, Vec<Vec<(f64, f64)>>, W);

/// Runs the simulation into `out`; returns the run's notes, the plot's
/// points per coordinate and the writer.
fn run_into<W: Write + Send>(
    input: &ModelInput,
    settings: &Settings,
    out: W,
    plot: bool,
) -> Result<Finished<W>, CliError> {
    let model = &input.model;
    let mut rows = Rows {
        csv: CsvWriter::new(out, settings.every),
        error: None,
        plotted: plot.then_some(model.coords.len()),
        plot: Vec::new(),
    };
    let run = crate::syntax::with_large_stack(|| simulate(model, settings, &mut rows))
        .map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))?;
    let write_error = |e: std::io::Error| CliError::Failed(format!("cannot write the CSV: {e}"));
    if let Some(e) = rows.error {
        return Err(write_error(e));
    }
    let points = rows.plot.into_iter().map(Envelope::into_points).collect();
    let out = rows.csv.finish().map_err(write_error)?;
    Ok((run, points, out))
}

/// A plot name must end in `.svg`: vib writes SVG only, and an SVG in a
/// file named `.png` opens as a broken image.
fn check_svg_name(option: &str, path: &std::path::Path) -> Result<(), CliError> {
    let is_svg = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if is_svg {
        Ok(())
    } else {
        Err(CliError::Usage(format!(
            "{option} {}: vib draws SVG only; give a file name ending in .svg \
             (convert it afterwards, e.g. `rsvg-convert -o plot.png plot.svg`)",
            path.display()
        )))
    }
}

/// `VIB_BACKEND=interpreter` evaluates the equations with the tape
/// interpreter instead of machine code (the reference, for tests and
/// for checking a suspected code-generation fault).
fn backend_from_environment() -> Backend {
    match std::env::var("VIB_BACKEND") {
        Ok(value) if value == "interpreter" => Backend::Interpreter,
        _ => Backend::Native,
    }
}

/// Runs `vib simulate` on a checked model.
pub fn run_simulate(input: &ModelInput, args: &SimulateArgs) -> Result<CommandOutput, CliError> {
    let model = &input.model;
    if let Some(path) = &args.plot {
        check_svg_name("--plot", path)?;
    }
    let fixed_step = args.method.is_fixed_step();
    if let (true, Some(dt), Some(every)) = (fixed_step, args.dt, args.every)
        && !crate::analysis::simulation::divides(dt, every)
    {
        return Err(CliError::Usage(format!(
            "--every {every} is not a whole multiple of --dt {dt}: a fixed-step method writes a \
             row every k steps; choose --dt = --every/k, or leave --dt out and vib picks one"
        )));
    }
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
        method: args.method,
        dt: args.dt,
        rtol: args.rtol,
        atol: args.atol,
        t_end: args.t_end,
        every: args.every,
        linear_about,
        backend: backend_from_environment(),
    };
    let mut output = CommandOutput::default();
    let plot = args.plot.is_some();
    let (run, points) = match &args.output {
        Some(path) => {
            let (staged, file) = StagedFile::create(path)?;
            let (run, points, file) = run_into(input, &settings, BufWriter::new(file), plot)?;
            file.into_inner().map_err(|e| {
                let e = e.into_error();
                CliError::Failed(format!("cannot write '{}': {e}", staged.path().display()))
            })?;
            output.staged.push(staged);
            (run, points)
        }
        None => {
            let (run, points, text) = run_into(input, &settings, Vec::new(), plot)?;
            output.stdout = String::from_utf8(text)
                .map_err(|e| CliError::Failed(format!("the CSV is not text: {e}")))?;
            (run, points)
        }
    };
    if model.init.is_none() {
        output.stderr.push_str(
            "note: the model has no `init`: the simulation starts at rest at the origin\n",
        );
    }
    for note in &run.notes {
        output.stderr.push_str(&format!("note: using {note}\n"));
    }
    for note in &run.contact_notes {
        output.stderr.push_str(&format!("note: {note}\n"));
    }
    for line in crate::report::text::contact_report(&run.contacts) {
        output.stderr.push_str(&format!("{line}\n"));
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
                points: points.get(i).cloned().unwrap_or_default(),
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
            title: {
                let name = model
                    .title
                    .clone()
                    .unwrap_or_else(|| input.file_name.clone());
                match &settings.linear_about {
                    Some(point) => {
                        let names: Vec<String> =
                            model.coords.iter().map(|c| c.name.clone()).collect();
                        format!(
                            "{name}, linearised about {}",
                            crate::analysis::driver::describe_point(&names, point)
                        )
                    }
                    None => name,
                }
            },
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
    Ok(output)
}
