//! The simulation of a checked model (spec §4 `simulate`): the compiled
//! nonlinear system (or the linearised one), the defaults for the end time
//! and the fixed step taken from the model's modes, and the rows of the CSV
//! (t, coordinates, velocities, T, V, T + V), handed to a [`RowSink`] as
//! they are produced so that a run of any length holds one row at a time.

use super::driver::Linearized;
use super::held_rows::HeldRows;
pub use super::held_rows::ModeRange;
use crate::format::format_number;
use crate::mechanics::system::LinearSystem;
use crate::mechanics::{CompiledSystem, MechanicsError, derive};
use crate::model::Model;
use crate::numeric::{
    ContactHistory, Method, NumericError, Options, default_fixed_step, integrate_contacts,
    integrate_mechanical,
};
use crate::setting::{Naming, Setting};

/// What the user asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Integration method.
    pub method: Method,
    /// Fixed step (or first rk45 step).
    pub dt: Option<f64>,
    /// rk45 relative tolerance.
    pub rtol: f64,
    /// rk45 absolute tolerance.
    pub atol: f64,
    /// End time; None for the default.
    pub t_end: Option<f64>,
    /// Row interval.
    pub every: Option<f64>,
    /// Simulate the linearised model about this point (SI), if set.
    pub linear_about: Option<Vec<f64>>,
    /// How the compiled equations are evaluated (machine code by default).
    pub backend: crate::symbolic::Backend,
}

/// Receives the rows of a simulation while it runs.
pub trait RowSink {
    /// Called once, before any row, with the column names (`t`,
    /// coordinates, velocities, `kinetic,potential,energy`) and the end
    /// time of the run (the rows' t go from 0 to it).
    fn header(&mut self, columns: &[String], t_end: f64);
    /// Called once before the integration starts (before [`RowSink::header`])
    /// with the defaults chosen and the warnings about the run, so that a
    /// caller can say them before a long run rather than after it.
    fn before_run(&mut self, _notes: &[Note]) {}
    /// One row, in the header's order; the slice is reused for the next row.
    fn row(&mut self, values: &[f64]);
    /// The slowest and fastest ω_n at the equilibrium nearest the start
    /// that an earlier run of the same model found, where the caller keeps
    /// them (the binary's cache): the run then takes its defaults and notes
    /// from them instead of searching the equilibria. None by default.
    fn known_modes(&mut self) -> Option<ModeRange> {
        None
    }
    /// The mode range the run found (once, when it searched), for a caller
    /// that keeps it for the next run.
    fn found_modes(&mut self, _modes: ModeRange) {}
}

/// Every row kept in memory (for tests and library callers with short runs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CollectedRows {
    /// The column names.
    pub header: Vec<String>,
    /// One row per output time.
    pub rows: Vec<Vec<f64>>,
}

impl RowSink for CollectedRows {
    fn header(&mut self, columns: &[String], _t_end: f64) {
        self.header = columns.to_vec();
    }

    fn row(&mut self, values: &[f64]) {
        self.rows.push(values.to_vec());
    }
}

/// What a finished simulation reports besides its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Defaults that were chosen, for the user's information.
    pub notes: Vec<Note>,
    /// Steps, rejections, evaluations, switches.
    pub stats: crate::numeric::Stats,
    /// Each Coulomb contact's relative velocity (`x1' - x2'`) and what it did.
    pub contacts: Vec<(String, ContactHistory)>,
    /// The `sign(·)` terms that are no contacts (integrated as plain functions).
    pub contact_notes: Vec<String>,
}

/// A default the simulation chose, for the user's information.
#[derive(Debug, Clone, PartialEq)]
pub enum Note {
    /// The end time, ten periods of the slowest oscillating mode at the
    /// equilibrium nearest the initial state (`slowest`: its ω_n in
    /// rad/s), but at most 1000 periods of the fastest (`capped`: its ω_n),
    /// or 10 s when there is none.
    TEnd {
        /// The end time chosen, s.
        t_end: f64,
        /// The slowest ω_n it was taken from.
        slowest: Option<f64>,
        /// The fastest ω_n, when 1000 of its periods are shorter.
        capped: Option<f64>,
    },
    /// The run will write more than [`MANY_ROWS`] rows (about `rows`)
    /// without a row interval.
    ManyRows {
        /// The expected number of rows.
        rows: f64,
    },
    /// `linear_about` was asked for a model with Coulomb friction, which
    /// the linearisation leaves out (§3.2: `sign` terms contribute nothing).
    LinearWithoutFriction {
        /// The model has constraints: the full simulation cannot include
        /// the friction either.
        constrained: bool,
    },
    /// The rows are further apart than 1/8 of the shortest period
    /// (`period`, s): a plot of them aliases.
    CoarseRows {
        /// The row interval, s.
        every: f64,
        /// The shortest period of the modes, s.
        period: f64,
    },
    /// The fixed step.
    Dt {
        /// The step chosen, s.
        dt: f64,
        /// What it was taken from.
        from: StepFrom,
        /// The row interval and the number of steps per row, when the
        /// step was shortened to divide it.
        shortened: Option<(f64, f64)>,
    },
    /// The initial velocities violated Φ_q q' + Φ_t = 0 and were projected
    /// onto it (a constrained model): the velocities used.
    ProjectedVelocities {
        /// `x'`, … in coordinate order.
        names: Vec<String>,
        /// The velocities used, SI.
        velocities: Vec<f64>,
    },
}

/// What a default fixed step was taken from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepFrom {
    /// 1/100 of the shortest period (s) of the modes at the equilibrium
    /// nearest the initial state.
    ShortestPeriod(f64),
    /// 1/100 of the end time, shorter than 1/100 of the shortest period.
    EndTime,
    /// 1/10000 of the end time: no oscillating mode.
    NoMode,
}

impl Note {
    /// True for a note that is a warning (the input was changed).
    pub fn is_warning(&self) -> bool {
        matches!(self, Note::ProjectedVelocities { .. })
    }

    /// The note (what was used and why), with each setting it names spelled
    /// by `name` (`Display` uses the library's names, `cli` its flags).
    pub fn describe(&self, name: Naming) -> String {
        let t_end = name(Setting::TEnd);
        match self {
            Note::ProjectedVelocities { names, velocities } => format!(
                "the initial velocities violate the constraints (Φ_q q' + Φ_t ≠ 0): they are \
                 projected onto them, and the run uses {}",
                names
                    .iter()
                    .zip(velocities)
                    .map(|(n, v)| format!("{n} = {}", format_number(*v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Note::TEnd {
                t_end: value,
                slowest: Some(slow),
                capped: Some(fast),
            } => format!(
                "{t_end} {} s (1000 periods of the fastest mode, ω_n = {} rad/s, rather than ten \
                 periods of the slowest, ω_n = {} rad/s, at the equilibrium nearest the initial \
                 state)",
                format_number(*value),
                format_number(*fast),
                format_number(*slow)
            ),
            Note::LinearWithoutFriction { constrained } => format!(
                "{} leaves the Coulomb friction out (its `sign` terms contribute nothing to the \
                 linearisation); {}",
                name(Setting::Linear),
                if *constrained {
                    "with constraints the full simulation cannot include it either"
                } else {
                    "simulate without it to include the friction"
                }
            ),
            Note::ManyRows { rows } => format!(
                "the run will write about {} rows (over a million); give {} to write one row \
                 per interval",
                format_number(rows.round()),
                name(Setting::Every)
            ),
            Note::CoarseRows { every, period } => format!(
                "{} {} s gives fewer than 8 rows per shortest period ({} s): a plot of the rows \
                 will alias",
                name(Setting::Every),
                format_number(*every),
                format_number(*period)
            ),
            Note::TEnd {
                t_end: value,
                slowest: Some(slow),
                capped: None,
            } => format!(
                "{t_end} {} s (ten periods of the slowest oscillating mode at the equilibrium \
                 nearest the initial state, ω_n = {} rad/s)",
                format_number(*value),
                format_number(*slow)
            ),
            Note::TEnd { slowest: None, .. } => format!(
                "{t_end} 10 s (no oscillating mode at the equilibrium nearest the initial \
                 state to take ten periods of)"
            ),
            Note::Dt {
                dt,
                from,
                shortened,
            } => {
                let why = match from {
                    StepFrom::ShortestPeriod(period) => format!(
                        "1/100 of the shortest period, {} s, of the modes at the equilibrium \
                         nearest the initial state",
                        format_number(*period)
                    ),
                    StepFrom::EndTime => {
                        format!("1/100 of {t_end}, shorter than 1/100 of the shortest period")
                    }
                    StepFrom::NoMode => {
                        format!("1/10000 of {t_end}: no oscillating mode to take it from")
                    }
                };
                let shortened = match shortened {
                    Some((every, steps)) => format!(
                        ", shortened to divide {} {} into {steps} steps",
                        name(Setting::Every),
                        format_number(*every)
                    ),
                    None => String::new(),
                };
                format!(
                    "{} {} s ({why}{shortened})",
                    name(Setting::Dt),
                    format_number(*dt)
                )
            }
        }
    }
}

impl Note {
    /// How the note is introduced on stderr: `note: using ` for a default
    /// chosen, `warning: ` about the rows, `note: ` for what is left out.
    pub fn heading(&self) -> &'static str {
        match self {
            Note::TEnd { .. } | Note::Dt { .. } => "note: using ",
            Note::ManyRows { .. } | Note::CoarseRows { .. } => "warning: ",
            Note::LinearWithoutFriction { .. } => "note: ",
            Note::ProjectedVelocities { .. } => "warning: ",
        }
    }
}

/// More rows than this without `every` get [`Note::ManyRows`] (§4).
pub const MANY_ROWS: f64 = 1e6;

/// The rows a fixed-step run will write without `every`: one per step.
/// (rk45's count is known only as it runs: [`projected_rows`].)
fn expected_rows(settings: &Settings, t_end: f64, dt: Option<f64>) -> Option<f64> {
    if settings.every.is_some() || !settings.method.is_fixed_step() {
        return None;
    }
    dt.filter(|dt| *dt > 0.0)
        .map(|dt| (t_end / dt).ceil() + 1.0)
}

/// Rows after which a run without `every` projects its total.
pub const PROJECT_AFTER_ROWS: usize = 20_000;

/// The rows a run will write in all, projected from `rows` written up to
/// time `t` of `t_end` (for rk45, whose steps are not known ahead), when
/// over [`MANY_ROWS`]; asked once, at [`PROJECT_AFTER_ROWS`] rows.
pub fn projected_rows(rows: usize, t: f64, t_end: f64) -> Option<f64> {
    let total = rows as f64 * t_end / t;
    (t > 0.0 && total.is_finite() && total > MANY_ROWS).then_some(total)
}

impl std::fmt::Display for Note {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(Setting::name))
    }
}

/// Why a simulation failed: the stage that failed, with its error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulateError {
    /// The model's equations could not be derived ([`derive`]).
    #[error("{0}")]
    Derive(#[source] MechanicsError),
    /// The derived equations could not be compiled for evaluation
    /// ([`CompiledSystem`]).
    #[error("{0}")]
    Compile(#[source] MechanicsError),
    /// The linearisation could not be compiled ([`Linearized::new`], for
    /// [`Settings::linear_about`]).
    #[error("{0}")]
    Linearize(#[source] MechanicsError),
    /// The integration stopped.
    #[error("{0}")]
    Numeric(#[from] NumericError),
    /// A constrained model's run cannot start (spec §3.8).
    #[error("{0}")]
    Constrained(#[from] super::constrained_simulation::ConstrainedStartError),
    /// The linearisation on the constraints about the requested point could
    /// not be formed (the constraints dependent there, or its analysis failed).
    #[error("the linearisation on the constraints: {0}")]
    LinearOnConstraints(String),
    /// The linearised model was asked for about a point that is no equilibrium.
    #[error("{}", self.describe(Setting::name))]
    NotAnEquilibrium {
        /// The coordinates' names.
        names: Vec<String>,
        /// The point (SI).
        point: Vec<f64>,
    },
}

impl SimulateError {
    /// The message, with each setting it names spelled by `name` (`Display`
    /// uses the library's names, `cli` its flags).
    pub fn describe(&self, name: Naming) -> String {
        match self {
            SimulateError::Derive(error)
            | SimulateError::Compile(error)
            | SimulateError::Linearize(error) => error.to_string(),
            SimulateError::Numeric(error) => error.describe(name),
            SimulateError::Constrained(error) => error.to_string(),
            SimulateError::LinearOnConstraints(_) => self.to_string(),
            SimulateError::NotAnEquilibrium { names, point } => format!(
                "{}: {} is not an equilibrium (give one with {}; `vib analyze` lists them)",
                name(Setting::Linear),
                crate::analysis::driver::describe_point(names, point),
                name(Setting::At)
            ),
        }
    }
}

/// The largest step not above `dt` that divides `every` exactly (a whole
/// number of steps per row); `dt` itself without `--every`.
pub fn divide_every(dt: f64, every: Option<f64>) -> f64 {
    match every {
        Some(every) if every.is_finite() && every > 0.0 && dt > 0.0 => {
            let steps = (every / dt * (1.0 - 1e-12)).ceil().max(1.0);
            every / steps
        }
        _ => dt,
    }
}

/// True when `every` is a whole multiple (at least 1) of `dt`, within the
/// fixed-step integrators' tolerance.
pub fn divides(dt: f64, every: f64) -> bool {
    let multiple = every / dt;
    let whole = multiple.round();
    whole >= 1.0 && (multiple - whole).abs() <= 1e-9 * multiple
}

/// The slowest and fastest stable ω_n at the equilibrium nearest `start`.
fn mode_range(
    model: &Model,
    derived: &mut crate::mechanics::Derived,
    start: &[f64],
) -> Option<(f64, f64)> {
    let equilibria = super::driver::equilibria_derived(model, derived).ok()?;
    let nearest = equilibria.iter().min_by(|a, b| {
        let d = |e: &crate::analysis::Equilibrium| {
            e.values
                .iter()
                .zip(start)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
        };
        d(a).total_cmp(&d(b))
    })?;
    let omegas: Vec<f64> = nearest
        .modes
        .iter()
        .filter_map(|m| m.omega_n)
        .filter(|w| *w > 0.0)
        .collect();
    let slow = omegas.iter().copied().fold(f64::INFINITY, f64::min);
    let fast = omegas.iter().copied().fold(0.0, f64::max);
    (slow.is_finite() && fast > 0.0).then_some((slow, fast))
}

/// The end time and fixed step of a run and the notes on them.
struct Defaults {
    t_end: f64,
    dt: Option<f64>,
    notes: Vec<Note>,
}

/// The defaults `settings` leave to the modes (`modes`: the slowest and
/// fastest ω_n at the equilibrium nearest the start, if found).
fn defaults(
    model: &Model,
    settings: &Settings,
    modes: Option<(f64, f64)>,
    friction: bool,
) -> Defaults {
    let mut notes = Vec::new();
    let t_end = match settings.t_end {
        Some(t) => t,
        None => match modes {
            Some((slow, fast)) => {
                let ten_slow = 10.0 * std::f64::consts::TAU / slow;
                let thousand_fast = 1000.0 * std::f64::consts::TAU / fast;
                let (t, capped) = if thousand_fast < ten_slow {
                    (thousand_fast, Some(fast))
                } else {
                    (ten_slow, None)
                };
                notes.push(Note::TEnd {
                    t_end: t,
                    slowest: Some(slow),
                    capped,
                });
                t
            }
            None => {
                notes.push(Note::TEnd {
                    t_end: 10.0,
                    slowest: None,
                    capped: None,
                });
                10.0
            }
        },
    };
    let dt = match (settings.dt, settings.method.is_fixed_step()) {
        (None, true) => {
            let first = default_fixed_step(modes.map(|m| m.1), t_end);
            let dt = divide_every(first, settings.every);
            let from = match modes {
                Some((_, fast))
                    if first >= std::f64::consts::TAU / fast / 100.0 * (1.0 - 1e-12) =>
                {
                    StepFrom::ShortestPeriod(std::f64::consts::TAU / fast)
                }
                Some(_) => StepFrom::EndTime,
                None => StepFrom::NoMode,
            };
            let shortened = match settings.every {
                Some(every) if dt < first => Some((every, (every / dt).round())),
                _ => None,
            };
            notes.push(Note::Dt {
                dt,
                from,
                shortened,
            });
            Some(dt)
        }
        (dt, _) => dt,
    };
    let fast = modes.map(|m| m.1);
    if let Some(rows) = expected_rows(settings, t_end, dt)
        && rows > MANY_ROWS
    {
        notes.push(Note::ManyRows { rows });
    }
    if let (Some(every), Some(fast)) = (settings.every, fast) {
        let period = std::f64::consts::TAU / fast;
        if every > period / 8.0 {
            notes.push(Note::CoarseRows { every, period });
        }
    }
    if settings.linear_about.is_some() && friction {
        notes.push(Note::LinearWithoutFriction {
            constrained: !model.constraints.is_empty(),
        });
    }
    Defaults { t_end, dt, notes }
}

/// Integrates a model, handing each row to `sink` as soon as it is computed.
pub fn simulate(
    model: &Model,
    settings: &Settings,
    sink: &mut dyn RowSink,
) -> Result<Run, SimulateError> {
    let mut derived = derive(model).map_err(SimulateError::Derive)?;
    let n = model.coords.len();
    let mut system = CompiledSystem::with_backend(&derived, model, settings.backend)
        .map_err(SimulateError::Compile)?;
    let plain = model.constraints.is_empty() && settings.linear_about.is_none();
    if plain && !system.has_friction() {
        // The rhs's machine code is generated while the modes are found and
        // the first steps are interpreted (the same bits either way).
        system.generate_native_in_background();
    }
    let start = system.initial_state();
    let fixed_default = settings.method.is_fixed_step() && settings.dt.is_none();
    let needs_modes = settings.t_end.is_none() || settings.every.is_some() || fixed_default;
    let known = if needs_modes {
        sink.known_modes()
    } else {
        None
    };
    if needs_modes && known.is_none() && plain && settings.t_end.is_some() && !fixed_default {
        // The modes decide only whether the rows are too coarse (a note):
        // the run starts while they are found on another thread.
        return simulate_while_searching(model, settings, sink, &mut derived, &mut system, &start);
    }
    let modes = match known {
        Some(modes) => modes,
        None if needs_modes => {
            let modes = mode_range(model, &mut derived, &start[..n]);
            sink.found_modes(modes);
            modes
        }
        None => None,
    };
    let Defaults { t_end, dt, notes } = defaults(model, settings, modes, system.has_friction());
    if !model.constraints.is_empty() {
        // It says the notes itself, with the projected velocities' warning.
        return super::constrained_simulation::simulate_constrained(
            model, settings, sink, t_end, dt, notes,
        );
    }
    sink.before_run(&notes);
    let options = options(settings, t_end, dt);
    sink.header(&header(&system), t_end);
    let mut row = Vec::with_capacity(2 * n + 4);
    let mut emit = |t: f64, y: &[f64], kinetic: f64, potential: f64| {
        fill_row(&mut row, t, y, kinetic, potential);
        sink.row(&row);
    };
    let (stats, contacts) = match &settings.linear_about {
        None => integrate_nonlinear(&mut system, &start, &options, &mut emit)?,
        Some(point) => {
            let mut lin = Linearized::new(&mut derived).map_err(SimulateError::Linearize)?;
            if !lin.is_equilibrium(point) {
                return Err(SimulateError::NotAnEquilibrium {
                    names: model.coords.iter().map(|c| c.name.clone()).collect(),
                    point: point.clone(),
                });
            }
            let (m, c, k) = lin.matrices(point);
            let to_rows = |x: &nalgebra::DMatrix<f64>| -> Vec<f64> {
                (0..n)
                    .flat_map(|i| (0..n).map(move |j| (i, j)))
                    .map(|(i, j)| x[(i, j)])
                    .collect()
            };
            let mut linear =
                LinearSystem::new(to_rows(&m), to_rows(&c), to_rows(&k), point.clone());
            let energy = linear.clone();
            let mut record = |t: f64, y: &[f64]| {
                let (kinetic, potential) = energy.energy(y);
                emit(t, y, kinetic, potential);
            };
            let (q0, v0) = start.split_at(n);
            let stats = integrate_mechanical(&mut linear, 0.0, q0, v0, &options, &mut record)?;
            (stats, Vec::new())
        }
    };
    Ok(Run {
        notes,
        stats,
        contacts,
        contact_notes: system.contact_notes().to_vec(),
    })
}

/// [`simulate`] of an unconstrained nonlinear model whose modes decide only
/// [`Note::CoarseRows`]: they are found on another thread while the run
/// starts, its first rows held until the notes are said ([`HeldRows`]).
fn simulate_while_searching(
    model: &Model,
    settings: &Settings,
    sink: &mut dyn RowSink,
    derived: &mut crate::mechanics::Derived,
    system: &mut CompiledSystem,
    start: &[f64],
) -> Result<Run, SimulateError> {
    let n = model.coords.len();
    let friction = system.has_friction();
    // Without the modes: the same end time and step (neither depends on them here).
    let Defaults { t_end, dt, .. } = defaults(model, settings, None, friction);
    let options = options(settings, t_end, dt);
    let notes = |modes: ModeRange| defaults(model, settings, modes, friction).notes;
    let header = header(system);
    let rhs_generation = system.rhs_generation();
    let ready = || rhs_code_done(rhs_generation.as_ref());
    std::thread::scope(|scope| {
        let q0 = &start[..n];
        let search = Box::new(move || mode_range(model, derived, q0));
        let mut held = HeldRows::new(sink, scope, search, &ready, &notes, header, t_end);
        let mut row = Vec::with_capacity(2 * n + 4);
        let mut emit = |t: f64, y: &[f64], kinetic: f64, potential: f64| {
            fill_row(&mut row, t, y, kinetic, potential);
            held.row(&row);
        };
        let outcome = integrate_nonlinear(system, start, &options, &mut emit);
        // The notes, the header and the rows held, also before an error.
        let notes = held.release();
        let (stats, contacts) = outcome?;
        Ok(Run {
            notes,
            stats,
            contacts,
            contact_notes: system.contact_notes().to_vec(),
        })
    })
}

/// True once the rhs's machine code generated in the background is done
/// (or none is): more work beside the run starts then, so as not to slow
/// the switch from the interpreter by sharing the spare core with it.
fn rhs_code_done(generation: Option<&crate::symbolic::PendingRhs>) -> bool {
    generation.is_none_or(|pending| pending.poll().is_some())
}

/// The integrator's options for a run to `t_end` with step `dt`.
pub(crate) fn options(settings: &Settings, t_end: f64, dt: Option<f64>) -> Options {
    Options {
        method: settings.method,
        dt,
        rtol: settings.rtol,
        atol: settings.atol,
        t_end,
        every: settings.every,
    }
}

/// The rows' columns: t, the state, the energies.
fn header(system: &CompiledSystem) -> Vec<String> {
    let mut header = vec!["t".to_string()];
    header.extend(system.state_names());
    header.extend(["kinetic", "potential", "energy"].map(String::from));
    header
}

/// `row` = t, y, T, V, T + V.
fn fill_row(row: &mut Vec<f64>, t: f64, y: &[f64], kinetic: f64, potential: f64) {
    row.clear();
    row.push(t);
    row.extend_from_slice(y);
    row.extend([kinetic, potential, kinetic + potential]);
}

/// Receives a row's t, state, kinetic and potential energy.
type Emit<'a> = dyn FnMut(f64, &[f64], f64, f64) + 'a;

/// Integrates the nonlinear equations from `start`, each row's state and
/// energies to `emit`; the stats and each contact's history.
fn integrate_nonlinear(
    system: &mut CompiledSystem,
    start: &[f64],
    options: &Options,
    emit: &mut Emit<'_>,
) -> Result<(crate::numeric::Stats, Vec<(String, ContactHistory)>), NumericError> {
    let n = system.coordinates();
    let mut energy_system = system.clone();
    let rhs_generation = system.rhs_generation();
    // The energies' code, once the rhs's is done: Wanted, then Running
    // (or kept from an earlier run: at once).
    let mut energy_code = EnergyCode::new(&mut energy_system, options);
    let mut record = |t: f64, y: &[f64]| {
        if let Some(evaluator) = energy_code.poll(&energy_system, rhs_generation.as_ref()) {
            energy_system.set_energy_evaluator(evaluator);
        }
        let (kinetic, potential) = energy_system.energy(t, y);
        emit(t, y, kinetic, potential);
    };
    if system.has_friction() {
        let labels: Vec<String> = system.contacts().iter().map(|c| c.label.clone()).collect();
        let (q0, v0) = start.split_at(n.min(start.len()));
        let (stats, histories) = integrate_contacts(system, 0.0, q0, v0, options, &mut record)?;
        Ok((stats, labels.into_iter().zip(histories).collect()))
    } else {
        // Without friction the compiled system's own solve is the fast path.
        let stats = crate::numeric::integrate(system, 0.0, start, options, &mut record)?;
        Ok((stats, Vec::new()))
    }
}

/// Rows a run writes, at least, for the energies' machine code to be
/// generated while it starts (the interpreter evaluates them once a row,
/// ~0.4 µs for the 5-link pendulum, the code ~0.05 µs; generating it costs
/// ~0.2 ms on another thread).
const ENERGY_CODE_ROWS: f64 = 500.0;

/// True when the run writes more than [`ENERGY_CODE_ROWS`] rows by its row
/// interval or fixed step (an rk45 run without `every` has no count ahead:
/// its energies go native after the tiered evaluator's count).
fn many_rows(options: &Options) -> bool {
    let interval = options
        .every
        .or(options.dt.filter(|_| options.method.is_fixed_step()));
    interval.is_some_and(|h| h > 0.0 && options.t_end / h > ENERGY_CODE_ROWS)
}

/// The energies' machine code for a run's rows, generated on a thread of
/// its own once the rhs's code is done; the interpreter evaluates them until
/// then, to the same bits. A run that ends first does not wait for it.
enum EnergyCode {
    /// Not wanted (few rows, the interpreter, no generator) or taken.
    None,
    /// To start once the rhs's code is done.
    Wanted,
    Running(std::thread::JoinHandle<crate::symbolic::Evaluator>),
}

impl EnergyCode {
    fn new(system: &mut CompiledSystem, options: &Options) -> EnergyCode {
        let native = system.backend() == crate::symbolic::Backend::Native;
        let generator = crate::symbolic::code_generator().is_some();
        if native && many_rows(options) && generator && !system.use_kept_energy_code() {
            EnergyCode::Wanted
        } else {
            EnergyCode::None
        }
    }

    /// The evaluator with its code once it is done (once).
    fn poll(
        &mut self,
        system: &CompiledSystem,
        rhs_generation: Option<&crate::symbolic::PendingRhs>,
    ) -> Option<crate::symbolic::Evaluator> {
        match self {
            EnergyCode::Wanted if rhs_code_done(rhs_generation) => {
                let mut evaluator = system.energy_evaluator();
                // Generated soon (the interpreter runs meanwhile).
                let spawned = std::thread::Builder::new()
                    .name("vib-codegen".to_string())
                    .stack_size(crate::stack::LARGE_STACK)
                    .spawn(move || {
                        evaluator.generate_for(crate::symbolic::Generation::Soon);
                        crate::symbolic::keep_generated();
                        evaluator
                    });
                *self = spawned.map_or(EnergyCode::None, EnergyCode::Running);
                None
            }
            EnergyCode::Running(handle) if handle.is_finished() => {
                match std::mem::replace(self, EnergyCode::None) {
                    EnergyCode::Running(handle) => handle.join().ok(),
                    _ => None,
                }
            }
            _ => None,
        }
    }
}
