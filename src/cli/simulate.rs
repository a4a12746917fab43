//! `vib simulate` (spec §4): integrates the nonlinear (or, with `--linear`,
//! the linearised) equations; CSV on stdout or `--output`, an SVG plot with
//! `--plot` (coordinates by unit, energies) and `--phase-plot`. Rows are
//! formatted and written as the integrator produces them (into a temporary
//! beside `--output`, renamed when the whole run succeeded; or through a
//! buffer to stdout), and the plot keeps only what it can show, so memory
//! does not grow with the run's length.

use std::io::{BufWriter, Write};

use super::analyze::point_to_si;
use super::flags::flag;
use super::progress::Progress;
use super::{
    CliError, CommandOutput, ModelInput, OutputFile, SimulateArgs, StagedFile, check_svg_name,
};
use crate::analysis::simulation::{
    ModeRange, Note, PROJECT_AFTER_ROWS, RowSink, Settings, projected_rows, simulate,
};
use crate::report::csv::CsvWriter;
use crate::report::envelope::{Envelope, Thinned};
use crate::report::plot::PlotError;
use crate::report::plot::simulation::{self as plot, Recorded};
use crate::symbolic::Backend;

/// What the plots keep of the run while it lasts.
#[derive(Default)]
struct Plotted {
    /// Coordinates, then T, V and T + V, against time.
    time: Vec<Envelope>,
    /// Each velocity against its coordinate.
    phase: Vec<Thinned>,
}

/// What the run says on stderr while it lasts (spec §4, "Long runs"): the
/// model's warnings and the chosen defaults before it integrates, the
/// projected row count of a long rk45 run, and the progress bar.
struct Watch<'a> {
    stderr: &'a mut dyn Write,
    /// Printed before the notes: the model's warnings, the `init` note.
    preamble: String,
    progress: Option<Progress>,
    t_end: f64,
    rows: usize,
    /// True with `--every` (no row count to warn about).
    every: bool,
}

/// Parts of the run the progress bar counts.
const PROGRESS_STEPS: f64 = 1000.0;

impl Watch<'_> {
    fn say(&mut self, text: &str) {
        // stderr is best effort: a closed stderr must not stop the run.
        let _ = self.stderr.write_all(text.as_bytes());
        let _ = self.stderr.flush();
    }

    fn row(&mut self, t: f64) {
        self.rows += 1;
        if self.rows.is_multiple_of(256)
            && let Some(progress) = &mut self.progress
        {
            progress.update((t / self.t_end * PROGRESS_STEPS) as usize);
        }
        if !self.every
            && self.rows == PROJECT_AFTER_ROWS
            && let Some(rows) = projected_rows(self.rows, t, self.t_end)
        {
            let warning = Note::ManyRows { rows };
            let text = format!("{}{}\n", warning.heading(), warning.describe(flag));
            self.say(&text);
        }
    }
}

/// Where the rows go while the run lasts: the CSV writer and the plots'
/// points; the first write error is kept and reported after the run.
struct Rows<'a, 'm, W: Write> {
    csv: CsvWriter<W>,
    error: Option<std::io::Error>,
    /// The number of coordinates.
    n: usize,
    /// The number of constraints (their λ columns follow the velocities).
    m: usize,
    /// Which plots were asked for.
    wanted: (bool, bool),
    plotted: Plotted,
    watch: Watch<'a>,
    /// The model's source and `--set`s: the key of its kept mode range.
    input: &'m ModelInput,
}

impl<W: Write> RowSink for Rows<'_, '_, W> {
    fn before_run(&mut self, notes: &[Note]) {
        let mut text = std::mem::take(&mut self.watch.preamble);
        for note in notes {
            text.push_str(&format!("{}{}\n", note.heading(), note.describe(flag)));
        }
        self.watch.say(&text);
    }

    fn header(&mut self, columns: &[String], t_end: f64) {
        self.watch.t_end = t_end;
        self.watch.progress = Some(Progress::new("simulate", PROGRESS_STEPS as usize));
        let n = self.n;
        if self.wanted.0 {
            let curves = n + self.m + 3;
            self.plotted.time = (0..curves).map(|_| Envelope::new(0.0, t_end)).collect();
        }
        if self.wanted.1 {
            self.plotted.phase = (0..n).map(|_| Thinned::new()).collect();
        }
        if self.error.is_none()
            && let Err(e) = self.csv.header(columns)
        {
            self.error = Some(e);
        }
    }

    fn row(&mut self, values: &[f64]) {
        // t, the coordinates, the velocities, the multipliers, then T, V, T + V.
        if let Some((&t, rest)) = values.split_first() {
            self.watch.row(t);
            let (q, rest) = rest.split_at(self.n.min(rest.len()));
            let (v, rest) = rest.split_at(self.n.min(rest.len()));
            let (lambda, energies) = rest.split_at(self.m.min(rest.len()));
            let shown = q.iter().chain(lambda).chain(energies);
            for (envelope, &y) in self.plotted.time.iter_mut().zip(shown) {
                envelope.push(t, y);
            }
            for (curve, (&x, &y)) in self.plotted.phase.iter_mut().zip(q.iter().zip(v)) {
                curve.push(x, y);
            }
        }
        if self.error.is_none()
            && let Err(e) = self.csv.row(values)
        {
            self.error = Some(e);
        }
    }

    fn known_modes(&mut self) -> Option<ModeRange> {
        let (source, overrides) = (&self.input.source, &self.input.overrides);
        #[cfg(feature = "jit")]
        if let Some(cache) = super::code_cache::installed() {
            return cache.known_modes(source, overrides);
        }
        // Without the code generator there is no cache.
        #[cfg(not(feature = "jit"))]
        let _ = (source, overrides);
        None
    }

    fn found_modes(&mut self, modes: ModeRange) {
        #[cfg(feature = "jit")]
        if let Some(cache) = super::code_cache::installed() {
            cache.keep_modes(&self.input.source, &self.input.overrides, modes);
        }
        #[cfg(not(feature = "jit"))]
        let _ = modes;
    }
}

/// Bytes of CSV gathered before they go to stdout.
const CHUNK: usize = 1 << 16;

/// The CSV on its way to stdout, handed over a chunk at a time. Dropped
/// without a flush (the run failed) it discards what it holds, so a run
/// that fails before its first chunk prints nothing.
struct Chunks<'a> {
    buffer: Vec<u8>,
    out: &'a mut dyn Write,
}

impl Write for Chunks<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.buffer.extend_from_slice(bytes);
        if self.buffer.len() >= CHUNK {
            self.out.write_all(&self.buffer)?;
            self.buffer.clear();
        }
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.write_all(&self.buffer)?;
        self.buffer.clear();
        self.out.flush()
    }
}

/// A finished run: its notes, the plots' points, the writer (`None` when
/// its reader closed the pipe: `vib simulate … | head`).
type Finished<W> = (crate::analysis::simulation::Run, Recorded, Option<W>);

/// True for the error of writing into a pipe whose reader has gone.
fn is_closed_pipe(error: &std::io::Error) -> bool {
    error.kind() == std::io::ErrorKind::BrokenPipe
}

/// Runs the simulation into `out`; returns the run's notes, the plots'
/// points (for the plots in `wanted`: time plot, phase plot) and the writer.
fn run_into<W: Write>(
    input: &ModelInput,
    settings: &Settings,
    out: W,
    wanted: (bool, bool),
    watch: Watch,
) -> Result<Finished<W>, CliError> {
    let model = &input.model;
    let n = model.coords.len();
    let m = model.constraints.len();
    let mut rows = Rows {
        csv: CsvWriter::new(out, settings.every),
        error: None,
        n,
        m,
        wanted,
        plotted: Plotted::default(),
        watch,
        input,
    };
    // The binary runs on a large stack already (`cli::main`).
    let result = simulate(model, settings, &mut rows);
    if let Some(progress) = &rows.watch.progress {
        progress.finish();
    }
    let run = result
        .map_err(|e| CliError::Failed(format!("{}: {}", input.file_name, e.describe(flag))))?;
    let write_error = |e: std::io::Error| CliError::Failed(format!("cannot write the CSV: {e}"));
    let closed = rows.error.as_ref().is_some_and(is_closed_pipe);
    if let Some(e) = rows.error.take()
        && !closed
    {
        return Err(write_error(e));
    }
    let mut time: Vec<Vec<(f64, f64)>> = rows
        .plotted
        .time
        .into_iter()
        .map(Envelope::into_points)
        .collect();
    let (energies, multipliers) = if time.len() == n + m + 3 {
        let tail = time.split_off(n + m);
        let multipliers = time.split_off(n);
        let mut tail = tail.into_iter();
        (
            [(); 3].map(|()| tail.next().unwrap_or_default()),
            multipliers,
        )
    } else {
        Default::default()
    };
    let recorded = Recorded {
        coordinates: time,
        multipliers,
        energies,
        phase: rows
            .plotted
            .phase
            .into_iter()
            .map(Thinned::into_points)
            .collect(),
    };
    let out = match rows.csv.finish() {
        Ok(out) if !closed => Some(out),
        Ok(_) => None,
        Err(e) if closed || is_closed_pipe(&e) => None,
        Err(e) => return Err(write_error(e)),
    };
    Ok((run, recorded, out))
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
///
/// Without `--output` the CSV goes to `stdout` as the rows are made, in
/// chunks of 64 KiB (memory stays flat however long the run); a run that
/// fails after its first chunk leaves the rows before the failure there.
///
/// The model's warnings and the chosen defaults go to `stderr` before the
/// integration starts (a long run says what it does first); what comes
/// after the run goes into the returned output.
pub fn run_simulate(
    input: &ModelInput,
    args: &SimulateArgs,
    stdout: &mut dyn Write,
    stderr: &mut dyn Write,
) -> Result<CommandOutput, CliError> {
    let model = &input.model;
    if let Some(path) = &args.plot {
        check_svg_name("--plot", path)?;
    }
    if let Some(path) = &args.phase_plot {
        check_svg_name("--phase-plot", path)?;
    }
    let fixed_step = args.method.0.is_fixed_step();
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
            // The origin is seldom on the constraints: their default is
            // the stable equilibrium nearest the initial state.
            None if !model.constraints.is_empty() => {
                crate::analysis::constrained_linear::default_point(model).map_err(|why| {
                    CliError::Usage(format!(
                        "--linear of a model with constraints: {why}; give the point with --at"
                    ))
                })?
            }
            None => vec![0.0; model.coords.len()],
        })
    } else {
        if args.at.is_some() {
            return Err(CliError::Usage("--at goes with --linear".to_string()));
        }
        None
    };
    let settings = Settings {
        method: args.method.0,
        dt: args.dt,
        rtol: args.rtol,
        atol: args.atol,
        t_end: args.t_end,
        every: args.every,
        linear_about,
        backend: backend_from_environment(),
    };
    let mut output = CommandOutput::default();
    let plot = (args.plot.is_some(), args.phase_plot.is_some());
    let mut preamble = input.warnings.clone();
    if model.init.is_none() {
        preamble.push_str(
            "note: the model has no `init`: the simulation starts at rest at the origin\n",
        );
    }
    let watch = Watch {
        stderr,
        preamble,
        progress: None,
        t_end: 0.0,
        rows: 0,
        every: settings.every.is_some(),
    };
    let (run, recorded) = match &args.output {
        Some(path) => {
            let (staged, file) = StagedFile::create(path)?;
            let (run, recorded, file) =
                run_into(input, &settings, BufWriter::new(file), plot, watch)?;
            if let Some(file) = file {
                file.into_inner().map_err(|e| {
                    let e = e.into_error();
                    CliError::Failed(format!("cannot write '{}': {e}", staged.path().display()))
                })?;
            }
            output.staged.push(staged);
            (run, recorded)
        }
        None => {
            let out = Chunks {
                buffer: Vec::with_capacity(CHUNK + 4096),
                out: stdout,
            };
            let (run, recorded, _) = run_into(input, &settings, out, plot, watch)?;
            (run, recorded)
        }
    };
    for note in &run.contact_notes {
        output.stderr.push_str(&format!("note: {note}\n"));
    }
    for line in crate::report::text::contact_report(&run.contacts) {
        output.stderr.push_str(&format!("{line}\n"));
    }
    let linearised_about = settings.linear_about.as_ref().map(|point| {
        let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
        crate::analysis::driver::describe_point(&names, point)
    });
    let title = plot::title(model, &input.file_name, linearised_about.as_deref());
    let drawn = |svg: Result<String, PlotError>| {
        svg.map_err(|e| CliError::Failed(format!("cannot draw the plot: {e}")))
    };
    if let Some(path) = &args.plot {
        let svg = drawn(plot::time_plot(model, &title, &recorded))?;
        output.files.push(OutputFile {
            path: path.clone(),
            contents: svg.into_bytes(),
        });
    }
    if let Some(path) = &args.phase_plot {
        let svg = drawn(plot::phase_plot(model, &title, &recorded))?;
        output.files.push(OutputFile {
            path: path.clone(),
            contents: svg.into_bytes(),
        });
    }
    Ok(output)
}
