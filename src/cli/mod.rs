//! The `vib` command line (spec §4): argument parsing (clap), reading the
//! input files, dispatching to one function per command, printing, writing
//! output files atomically, and exit statuses (0 ok, 1 model or file error,
//! 2 usage error). This module is the crate's only I/O.
//!
//! A command function is pure: it gets a [`ModelInput`] (the checked model,
//! its file name and source, the overrides) and its clap arguments, and
//! returns a [`CommandOutput`] (text for stdout and stderr, files to write)
//! or a [`CliError`]. [`run`] does the rest, so a command never writes a
//! partial output file. Two commands whose output grows with their input
//! are also handed stdout, to write their rows as they are made: `simulate`
//! (as the integrator produces them) and `frf` (once its sweep and plot
//! are done).

mod analyze;
pub mod args;
mod backbone;
mod check;
#[cfg(feature = "jit")]
pub mod code_cache;
mod eom;
mod export;
mod flags;
mod fmt;
mod frf;
mod frf_nonlinear;
mod identify;
pub mod lsp;
mod map;
mod progress;
mod sample;
mod simulate;
mod sweep;

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand, ValueEnum};

pub use analyze::run_analyze;
pub use args::{Point, SweepSpec};
pub use backbone::run_backbone;
pub use check::run_check;
pub use eom::run_eom;
pub use export::{run_completions, run_export};
pub use fmt::run_fmt;
pub use frf::run_frf;
pub use identify::run_identify;
pub use map::run_map;
pub use sample::run_sample;
pub use simulate::run_simulate;
pub use sweep::run_sweep;

use crate::diagnostics::render;
use crate::model::{CheckError, Model, Override, check_source_detailed};

/// `vib [--set NAME=VALUE[UNIT]]... COMMAND FILE [OPTIONS]`
#[derive(Debug, Parser)]
#[command(
    name = "vib",
    version,
    about = "Mechanical vibrations from energies: equations of motion, equilibria, modes, stability, simulation"
)]
pub struct Cli {
    /// Override a parameter (repeatable): `--set k=5`, `--set "d=5 mm"`.
    /// A value without a unit is in the unit the parameter was declared with.
    #[arg(long = "set", value_name = "NAME=VALUE[UNIT]", global = true, value_parser = args::parse_set)]
    pub set: Vec<Override>,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands of spec §4.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Parse and check a model; print `ok: 1 coordinate, 3 parameters`.
    Check(CheckArgs),
    /// Print the equations of motion.
    Eom(EomArgs),
    /// Equilibria, linearisation, modes, damping, stability, free response.
    Analyze(AnalyzeArgs),
    /// Integrate the full nonlinear equations; CSV on stdout or `--output`.
    Simulate(SimulateArgs),
    /// Analyze over a range of one parameter.
    Sweep(SweepArgs),
    /// Identify damping and frequency from a measured free decay (CSV).
    Identify(IdentifyArgs),
    /// The equations of motion as a self-contained C, Python or Rust file.
    Export(ExportArgs),
    /// A completion script for bash, zsh, fish, elvish or powershell.
    Completions(CompletionsArgs),
    /// Frequency response: amplitude and phase lag, resonance peaks, Bode plot.
    Frf(FrfArgs),
    /// Print the model in canonical layout (comments kept); `--check`, `-w`.
    Fmt(FmtArgs),
    /// A Language Server Protocol server on stdin/stdout, for editors.
    Lsp,
    /// A two-parameter stability map: labels, boundaries, areas.
    Map(MapArgs),
    /// Uncertainty of ωn, ζ and stability under parameter distributions.
    Sample(SampleArgs),
    /// The free periodic motions of a mode against amplitude (backbone curve).
    Backbone(BackboneArgs),
}

/// `vib backbone FILE [--mode K] [--to AMPLITUDE] [--json] [--plot FILE.svg]`
#[derive(Debug, Clone, clap::Args)]
pub struct BackboneArgs {
    /// The model file.
    pub file: PathBuf,
    /// The linear mode the family starts from (1 = the lowest).
    #[arg(long, default_value_t = 1)]
    pub mode: usize,
    /// The last amplitude, in the leading coordinate's unit or with a unit ('90 deg').
    #[arg(long, value_name = "AMPLITUDE")]
    pub to: Option<String>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Draw frequency against amplitude into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// `vib fmt FILE [--check] [-w]`
#[derive(Debug, Clone, clap::Args)]
pub struct FmtArgs {
    /// The model file (`-` reads standard input).
    pub file: PathBuf,
    /// Print nothing; exit 1 with a diff on stderr when the file is not in canonical layout.
    #[arg(long, conflicts_with = "write")]
    pub check: bool,
    /// Write the file in place (whole or not at all) instead of printing it.
    #[arg(short = 'w', long = "write")]
    pub write: bool,
}

/// `vib check FILE`
#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// The model file (`-` reads standard input).
    pub file: PathBuf,
}

/// Output format of `eom`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EomFormat {
    /// `m*x'' + c*x' + k*x = 0`
    Text,
    /// Dot notation.
    Latex,
    /// One JSON object.
    Json,
}

/// `vib eom FILE [--format text|latex|json] [--steps]`
#[derive(Debug, Clone, clap::Args)]
pub struct EomArgs {
    /// The model file (`-` reads standard input).
    pub file: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = EomFormat::Text)]
    pub format: EomFormat,
    /// Also show the energy method (one conservative coordinate).
    #[arg(long)]
    pub steps: bool,
}

/// `vib analyze FILE [--json] [--at NAME=VALUE,...]`
#[derive(Debug, Clone, clap::Args)]
pub struct AnalyzeArgs {
    /// The model file (`-` reads standard input).
    pub file: PathBuf,
    /// Print one JSON object, all values in SI.
    #[arg(long)]
    pub json: bool,
    /// Also linearise about this point (repeatable).
    #[arg(long, value_name = "NAME=VALUE,...", value_parser = args::parse_point)]
    pub at: Vec<Point>,
    /// With more than 12 equilibria, print each one's full block (default:
    /// one line each).
    #[arg(long)]
    pub all: bool,
}

/// Integration method of `simulate`: the one enum is [`crate::numeric::Method`];
/// the core knows nothing of clap, so its command-line face (help, order;
/// the names are [`Method::name`]) is this `ValueEnum` newtype.
pub use crate::numeric::Method;

/// A [`Method`] as a command-line value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MethodArg(pub Method);

impl ValueEnum for MethodArg {
    fn value_variants<'a>() -> &'a [Self] {
        &[
            MethodArg(Method::Rk45),
            MethodArg(Method::Rk4),
            MethodArg(Method::Euler),
            MethodArg(Method::Verlet),
        ]
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        let help = match self.0 {
            Method::Rk45 => "Dormand–Prince 5(4) with error control",
            Method::Rk4 => "Classical Runge–Kutta, fixed step",
            Method::Euler => "Explicit Euler, fixed step",
            Method::Verlet => "Velocity Verlet, fixed step",
        };
        Some(clap::builder::PossibleValue::new(self.0.name()).help(help))
    }
}

/// `vib simulate FILE [OPTIONS]`
#[derive(Debug, Clone, clap::Args)]
pub struct SimulateArgs {
    /// The model file (`-` reads standard input).
    pub file: PathBuf,
    /// Integration method.
    #[arg(long, value_enum, default_value_t = MethodArg(Method::Rk45))]
    pub method: MethodArg,
    /// Step of the fixed-step methods; first step of rk45.
    #[arg(long, value_parser = args::parse_positive)]
    pub dt: Option<f64>,
    /// Relative tolerance of rk45.
    #[arg(long, default_value_t = 1e-8, value_parser = args::parse_positive)]
    pub rtol: f64,
    /// Absolute tolerance of rk45.
    #[arg(long, default_value_t = 1e-10, value_parser = args::parse_positive)]
    pub atol: f64,
    /// End time (default: ten periods of the slowest stable mode, else 10 s).
    #[arg(long = "t-end", value_parser = args::parse_positive)]
    pub t_end: Option<f64>,
    /// One row at each multiple of this interval.
    #[arg(long, value_parser = args::parse_positive)]
    pub every: Option<f64>,
    /// Simulate the model linearised about `--at` (default the origin).
    #[arg(long)]
    pub linear: bool,
    /// The point to linearise about with `--linear`.
    #[arg(long, value_name = "NAME=VALUE,...", value_parser = args::parse_point)]
    pub at: Option<Point>,
    /// Plot the coordinates against time (a panel per unit) and the energies into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Plot each velocity against its coordinate into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub phase_plot: Option<PathBuf>,
    /// Write the CSV here instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// `vib sweep FILE --param NAME=START:STOP:STEP [--json] [--plot FILE.svg]`
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// The model file (`-` reads standard input).
    pub file: PathBuf,
    /// The parameter and its values.
    #[arg(long, value_name = "NAME=START:STOP:STEP", value_parser = args::parse_sweep)]
    pub param: SweepSpec,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Plot the natural frequencies against the parameter into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// `vib map FILE --param A=START:STOP:STEP --param B=START:STOP:STEP [--at …]`
#[derive(Debug, Clone, clap::Args)]
pub struct MapArgs {
    /// The model file (`-` reads standard input).
    pub file: PathBuf,
    /// The two parameters and their values (given twice: A, then B).
    #[arg(long, value_name = "NAME=START:STOP:STEP", value_parser = args::parse_sweep, required = true)]
    pub param: Vec<SweepSpec>,
    /// Follow the equilibrium branch nearest this point (default the origin).
    #[arg(long, value_name = "NAME=VALUE,...", value_parser = args::parse_point)]
    pub at: Option<Point>,
    /// Print one JSON object, all values in SI.
    #[arg(long)]
    pub json: bool,
    /// Draw the regions and boundaries into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// `vib sample FILE --dist NAME=DIST … [-n N] [--seed S] [--shard I/K]`, or `vib sample --merge FILES…`
#[derive(Debug, Clone, clap::Args)]
pub struct SampleArgs {
    /// The model file (`-` reads standard input); not with `--merge`.
    #[arg(required_unless_present = "merge")]
    pub file: Option<PathBuf>,
    /// A parameter's distribution in its declared unit (repeatable):
    /// `k=normal(MEAN, SD)`, `m=uniform(LO, HI)`, `c=lognormal(MEAN, SD)`.
    #[arg(long, value_name = "NAME=DIST", value_parser = args::parse_dist,
          required_unless_present = "merge")]
    pub dist: Vec<crate::analysis::sample::Distribution>,
    /// The number of samples.
    #[arg(short = 'n', long = "samples", default_value_t = 10_000,
          value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub n: u64,
    /// The seed: the same seed gives the same samples on any number of threads.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Draw only part I of K of the N samples (1 ≤ I ≤ K); its JSON carries every sample.
    #[arg(long, value_name = "I/K", value_parser = args::parse_shard)]
    pub shard: Option<crate::analysis::sample::Shard>,
    /// Follow the equilibrium branch nearest this point (default the origin).
    #[arg(long, value_name = "NAME=VALUE,...", value_parser = args::parse_point)]
    pub at: Option<Point>,
    /// Combine the JSON of shards into the result of one run.
    #[arg(long, value_name = "FILES", num_args = 1.., conflicts_with_all = ["file", "dist", "shard", "at"])]
    pub merge: Vec<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Draw histograms of each mode's ωn and ζ into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// `vib frf FILE (--param NAME=START:STOP:STEP | --input NAME --omega START:STOP:STEP)`
#[derive(Debug, Clone, clap::Args)]
pub struct FrfArgs {
    /// The model file.
    pub file: PathBuf,
    /// Sweep the model's own harmonic forcing in its frequency parameter.
    #[arg(long, value_name = "NAME=START:STOP:STEP", value_parser = args::parse_sweep,
          conflicts_with_all = ["input", "omega"], required_unless_present = "input")]
    pub param: Option<SweepSpec>,
    /// A unit harmonic generalized force on this coordinate (the receptance).
    #[arg(long, value_name = "NAME", requires = "omega")]
    pub input: Option<String>,
    /// The driving frequencies of `--input`, in rad/s.
    #[arg(long, value_name = "START:STOP:STEP", value_parser = args::parse_omega, requires = "input")]
    pub omega: Option<SweepSpec>,
    /// Report only this coordinate.
    #[arg(long, value_name = "NAME")]
    pub output: Option<String>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Draw a Bode diagram into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// The periodic steady states of the full nonlinear model (with --param).
    #[arg(long, requires = "param", conflicts_with = "output")]
    pub nonlinear: bool,
}

/// `vib identify DATA.csv [--column NAME] [--json] [--model FILE]`
#[derive(Debug, Clone, clap::Args)]
pub struct IdentifyArgs {
    /// The measured free decay: CSV with a header, time in the first column.
    pub data: PathBuf,
    /// The column to analyse (default: the second).
    #[arg(long)]
    pub column: Option<String>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// A model to compare the identified values with.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
}

/// Target language of `export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportLanguage {
    /// C99, `<math.h>` only.
    C,
    /// Python 3, standard library only.
    Python,
    /// Rust, no dependencies.
    Rust,
}

/// `vib export FILE --lang c|python|rust [--output FILE]`
#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// The model file (`-` for standard input).
    pub file: PathBuf,
    /// The language of the source file.
    #[arg(long, value_enum)]
    pub lang: ExportLanguage,
    /// Write the source here (atomically) instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// `vib completions SHELL`
#[derive(Debug, Clone, clap::Args)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// A checked model with what it came from.
#[derive(Debug, Clone)]
pub struct ModelInput {
    /// The file name as given on the command line.
    pub file_name: String,
    /// The file's text.
    pub source: String,
    /// The model, overrides applied.
    pub model: Model,
    /// The `--set` overrides (already applied to `model`).
    pub overrides: Vec<Override>,
    /// The model's warnings, rendered; printed on stderr before the
    /// command's own output.
    pub warnings: String,
}

/// A data file (for `identify`).
#[derive(Debug, Clone)]
pub struct DataInput {
    /// The file name as given.
    pub file_name: String,
    /// The file's text.
    pub text: String,
}

/// A file a command wants written (atomically, after it succeeded).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFile {
    /// Where.
    pub path: PathBuf,
    /// What.
    pub contents: Vec<u8>,
}

/// A file a command streamed into a temporary beside its target while it
/// ran: renamed into place once everything succeeded, removed otherwise
/// (when dropped uncommitted), so no partial file is ever left.
#[derive(Debug, PartialEq)]
pub struct StagedFile {
    temporary: PathBuf,
    path: PathBuf,
    committed: bool,
}

impl StagedFile {
    /// Creates the temporary for `path` (same directory, so the rename is atomic).
    pub fn create(path: &Path) -> Result<(StagedFile, std::fs::File), CliError> {
        let temporary = temporary_beside(path);
        let file = std::fs::File::create(&temporary)
            .map_err(|e| CliError::Failed(format!("cannot write '{}': {e}", path.display())))?;
        Ok((
            StagedFile {
                temporary,
                path: path.to_path_buf(),
                committed: false,
            },
            file,
        ))
    }

    /// The file's final name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn commit(&mut self) -> std::io::Result<()> {
        std::fs::rename(&self.temporary, &self.path)?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: the temporary may not exist any more.
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

fn temporary_beside(path: &Path) -> PathBuf {
    let mut temporary = path.to_path_buf().into_os_string();
    temporary.push(format!(".vib-tmp-{}", std::process::id()));
    PathBuf::from(temporary)
}

/// What a command produced.
#[derive(Debug, Default, PartialEq)]
pub struct CommandOutput {
    /// Printed on stdout.
    pub stdout: String,
    /// Printed on stderr (warnings).
    pub stderr: String,
    /// Written after success.
    pub files: Vec<OutputFile>,
    /// Already written beside their targets; renamed after success.
    pub staged: Vec<StagedFile>,
}

impl CommandOutput {
    /// Only stdout text.
    pub fn text(stdout: impl Into<String>) -> CommandOutput {
        CommandOutput {
            stdout: stdout.into(),
            ..CommandOutput::default()
        }
    }
}

/// A plot name must end in `.svg`: vib writes SVG only, and an SVG in a
/// file named `.png` opens as a broken image.
pub(crate) fn check_svg_name(option: &str, path: &std::path::Path) -> Result<(), CliError> {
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

/// Why a command failed.
#[derive(Debug, Clone, PartialEq)]
pub enum CliError {
    /// Model errors, already rendered (spec §2); exit status 1.
    Model(String),
    /// A usage error (bad `--set`, unknown parameter); exit status 2.
    Usage(String),
    /// Any other failure (unreadable file, not implemented); exit status 1.
    Failed(String),
}

impl CliError {
    /// The exit status for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Model(_) | CliError::Failed(_) => 1,
        }
    }

    /// The text printed on stderr.
    pub fn message(&self) -> String {
        match self {
            CliError::Model(rendered) => rendered.clone(),
            CliError::Usage(message) | CliError::Failed(message) => format!("error: {message}\n"),
        }
    }
}

/// Runs vib with the process's arguments and returns the exit status.
/// The whole command runs on the binary's one large-stack thread
/// ([`crate::stack`]), so nothing under it starts another for deep input.
pub fn main() -> i32 {
    crate::stack::with_large_stack(|| {
        // The binary keeps generated code between runs (library callers
        // of `run_with_args` get the plain generator).
        #[cfg(feature = "jit")]
        code_cache::install();
        crate::install_jit();
        // Parsed once: the server's writer thread owns stdout, which must
        // not be locked for `lsp`.
        let parsed = Cli::try_parse_from(std::env::args_os());
        if let Ok(cli) = &parsed
            && matches!(cli.command, Command::Lsp)
        {
            return run(cli, &mut std::io::sink(), &mut std::io::stderr());
        }
        let stdout = std::io::stdout();
        let stderr = std::io::stderr();
        run_parsed(parsed, &mut stdout.lock(), &mut stderr.lock())
    })
}

/// Runs vib with the given arguments (the first is the program name).
pub fn run_with_args(
    arguments: impl IntoIterator<Item = OsString>,
    stdout: &mut dyn Write,
    stderr: &mut dyn Write,
) -> i32 {
    // Machine code for the integrators where the build has it (idempotent).
    crate::install_jit();
    run_parsed(Cli::try_parse_from(arguments), stdout, stderr)
}

/// Runs a command line as clap parsed it: its usage error (or help) is
/// printed with clap's exit status.
fn run_parsed(
    parsed: Result<Cli, clap::Error>,
    stdout: &mut dyn Write,
    stderr: &mut dyn Write,
) -> i32 {
    match parsed {
        Ok(cli) => run(&cli, stdout, stderr),
        Err(error) => {
            let text = error.render().to_string();
            let code = error.exit_code();
            let sink: &mut dyn Write = if code == 0 { stdout } else { stderr };
            let _ = sink.write_all(text.as_bytes());
            code
        }
    }
}

/// Runs a parsed command line; prints, writes files, returns the exit status.
pub fn run(cli: &Cli, stdout: &mut dyn Write, stderr: &mut dyn Write) -> i32 {
    let output = dispatch(cli, stdout, stderr);
    match output.and_then(|mut output| write_files(&mut output).map(|()| output)) {
        Ok(output) => {
            let printed = stdout
                .write_all(output.stdout.as_bytes())
                .and_then(|()| stdout.flush());
            let _ = stderr.write_all(output.stderr.as_bytes());
            // A reader that closed the pipe (`vib … | head`) has what it wanted.
            match printed {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => 1,
                _ => 0,
            }
        }
        Err(error) => {
            let _ = stderr.write_all(error.message().as_bytes());
            error.exit_code()
        }
    }
}

/// Runs a command on a loaded model; the model's warnings go first on stderr.
fn on_model(
    input: &ModelInput,
    command: impl FnOnce(&ModelInput) -> Result<CommandOutput, CliError>,
) -> Result<CommandOutput, CliError> {
    let mut output = command(input)?;
    output.stderr.insert_str(0, &input.warnings);
    Ok(output)
}

fn dispatch(
    cli: &Cli,
    stdout: &mut dyn Write,
    stderr: &mut dyn Write,
) -> Result<CommandOutput, CliError> {
    let load = |file: &Path| load_model(file, &cli.set);
    match &cli.command {
        Command::Check(args) => on_model(&load(&args.file)?, |m| run_check(m, args)),
        Command::Eom(args) => on_model(&load(&args.file)?, |m| run_eom(m, args)),
        Command::Analyze(args) => on_model(&load(&args.file)?, |m| run_analyze(m, args)),
        // simulate prints the model's warnings itself, before it integrates.
        Command::Simulate(args) => run_simulate(&load(&args.file)?, args, stdout, stderr),
        Command::Sweep(args) => on_model(&load(&args.file)?, |m| run_sweep(m, args)),
        Command::Export(args) => on_model(&load(&args.file)?, |m| run_export(m, args)),
        Command::Completions(args) => Ok(run_completions(args)),
        Command::Frf(args) => on_model(&load(&args.file)?, |m| run_frf(m, args, stdout)),
        Command::Fmt(args) => run_fmt(args),
        Command::Lsp => lsp::run_lsp(),
        Command::Map(args) => on_model(&load(&args.file)?, |m| run_map(m, args)),
        Command::Sample(args) => match &args.file {
            Some(file) if args.merge.is_empty() => {
                on_model(&load(file)?, |m| run_sample(Some(m), args))
            }
            _ => run_sample(None, args),
        },
        Command::Backbone(args) => on_model(&load(&args.file)?, |m| run_backbone(m, args)),
        Command::Identify(args) => {
            let data = read_text(&args.data)?;
            let model = match &args.model {
                Some(path) => Some(load_model(path, &cli.set)?),
                None => None,
            };
            run_identify(
                &DataInput {
                    file_name: input_name(&args.data),
                    text: data,
                },
                model.as_ref(),
                args,
            )
        }
    }
}

/// The name of an input in messages: `<stdin>` for `-`, else the path.
pub fn input_name(path: &Path) -> String {
    if path == Path::new("-") {
        STDIN_NAME.to_string()
    } else {
        path.display().to_string()
    }
}

/// How standard input is named in diagnostics.
pub const STDIN_NAME: &str = "<stdin>";

/// Reads a file as UTF-8 (`-` reads standard input); a missing file or
/// invalid UTF-8 is a located error.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    let name = input_name(path);
    let bytes = if path == Path::new("-") {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut bytes)
            .map(|_| bytes)
            .map_err(|e| CliError::Failed(format!("cannot read {name}: {e}")))?
    } else {
        std::fs::read(path).map_err(|e| CliError::Failed(format!("cannot read '{name}': {e}")))?
    };
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let valid = bytes.get(..offset).unwrap_or(&[]);
        // The prefix is valid UTF-8 by construction.
        let prefix = std::str::from_utf8(valid).unwrap_or("");
        let line = prefix.matches('\n').count() + 1;
        let column = prefix
            .rsplit('\n')
            .next()
            .map_or(0, |last| last.chars().count())
            + 1;
        let byte = bytes.get(offset).copied().unwrap_or(0);
        CliError::Model(format!(
            "{name}:{line}:{column}: error: the file is not valid UTF-8 (byte 0x{byte:02X} at offset {offset})\n"
        ))
    })
}

/// Reads and checks a model file with the overrides.
pub fn load_model(path: &Path, overrides: &[Override]) -> Result<ModelInput, CliError> {
    let source = read_text(path)?;
    let file_name = input_name(path);
    match check_source_detailed(&source, overrides) {
        Ok(model) => Ok(ModelInput {
            warnings: render(&file_name, &source, &model.warnings),
            file_name,
            source,
            model,
            overrides: overrides.to_vec(),
        }),
        Err(error @ CheckError::Model(_)) => Err(CliError::Model(render(
            &file_name,
            &source,
            &error.diagnostics(),
        ))),
        Err(CheckError::Usage(error)) => Err(CliError::Usage(match error.value_text() {
            Some(text) => format!("--set {text}: {error}"),
            None => error.to_string(),
        })),
    }
}

/// Writes every file through a temporary file and a rename, so a failure
/// never leaves a partial file behind; then renames the staged files.
fn write_files(output: &mut CommandOutput) -> Result<(), CliError> {
    for file in &output.files {
        let temporary = temporary_beside(&file.path);
        let result = std::fs::write(&temporary, &file.contents)
            .and_then(|()| std::fs::rename(&temporary, &file.path));
        if let Err(e) = result {
            let _ = std::fs::remove_file(&temporary);
            return Err(CliError::Failed(format!(
                "cannot write '{}': {e}",
                file.path.display()
            )));
        }
    }
    for staged in &mut output.staged {
        staged.commit().map_err(|e| {
            CliError::Failed(format!("cannot write '{}': {e}", staged.path.display()))
        })?;
    }
    Ok(())
}
