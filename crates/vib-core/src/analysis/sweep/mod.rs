//! Parameter sweeps (`vib sweep`): the model re-checked and analysed at each
//! value of one parameter (in parallel, results in value order); the
//! equilibria followed from value to value as branches, each labelled by its
//! position where it first appears ([`branches`]); every change of a
//! branch's stability label or of a mode's damping class located by
//! bisection and snapped to the exact value where a symbolic condition gives
//! one ([`transitions`], [`snap`]). A value where the analysis fails is a row
//! with the reason ([`RowFailure`]). Typed results only: the text, JSON and plot are in
//! `report::sweep` and `report::sweep_plot`. No I/O: progress is reported
//! through a callback.

pub mod branches;
pub(crate) mod floquet;
pub mod snap;
pub mod transitions;

use rayon::prelude::*;

use super::driver::{AnalyzeError, Equilibrium, analyze};
use super::{DampingClass, Stability};
use crate::diagnostics::Diagnostic;
use crate::model::{
    CheckError, Model, ModelError, Override, OverrideError, check_source_detailed, override_value,
    resolve_unit_text,
};

pub use branches::Branch;
pub use transitions::{MAX_BISECTIONS, Snapped, Transition, TransitionState};

/// Bisection stops once the bracket is this small relative to the larger
/// of its ends' magnitudes: a bisected value is within this of the crossing.
pub const BISECTION_RELATIVE_TOLERANCE: f64 = 1e-12;

/// The swept parameter and its values, as written on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepParameter {
    /// The parameter's name.
    pub name: String,
    /// The values, in `unit` (or the parameter's declared unit when `unit` is `None`).
    pub values: Vec<f64>,
    /// The unit written with the values, if any.
    pub unit: Option<String>,
    /// The sweep as written (`m=10kg:1000kg:110kg`), for messages.
    pub text: String,
}

/// The sense in which a complex mode's motion turns in the plane of the
/// first two coordinates that share a unit, relative to the positive sense
/// of the swept speed (from the first coordinate toward the second).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Whirl {
    /// Turns the same way as a positive speed.
    Forward,
    /// Turns against it.
    Backward,
}

impl Whirl {
    /// `forward` / `backward`.
    pub fn label(&self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
        }
    }
}

/// What the analysis gave at one sweep value.
#[derive(Debug, Clone, PartialEq)]
pub enum RowOutcome {
    /// The equilibria, exactly as `vib analyze` reports them, each with the
    /// index of its branch in [`Sweep::branches`] and the whirl of each mode.
    Analysed(Vec<BranchPoint>),
    /// The analysis failed here, and why.
    Failed(RowFailure),
}

/// Why the analysis at one sweep value failed: the error of the stage that
/// failed. `Display` is the reason as one line (`report::sweep` puts it in
/// the row).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RowFailure {
    /// Re-checking the model with the value gave errors (a constant let
    /// that does not evaluate to a finite number, …), in source order.
    #[error("the model has errors: {}", joined(.0))]
    Model(Vec<ModelError>),
    /// The value could not be applied as an override.
    #[error("{0}")]
    Override(OverrideError),
    /// The analysis of the re-checked model failed.
    #[error("{0}")]
    Analyze(AnalyzeError),
}

/// The model's errors, each on one line, separated by `; `.
fn joined(errors: &[ModelError]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// One equilibrium of a row, on its branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// Index into [`Sweep::branches`].
    pub branch: usize,
    /// The equilibrium as `vib analyze` reports it.
    pub equilibrium: Equilibrium,
    /// Per mode (same order as `equilibrium.modes`): its whirl, where the
    /// mode is complex and the model has two coordinates of one unit.
    pub whirl: Vec<Option<Whirl>>,
}

/// One value of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The parameter's value in SI.
    pub value: f64,
    /// The equilibria found there, or why there are none.
    pub outcome: RowOutcome,
}

impl SweepRow {
    /// The equilibria of this row (none where the analysis failed).
    pub fn points(&self) -> &[BranchPoint] {
        match &self.outcome {
            RowOutcome::Analysed(points) => points,
            RowOutcome::Failed(_) => &[],
        }
    }
}

/// The result of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The swept parameter's name.
    pub parameter: String,
    /// The parameter's declared unit (empty when dimensionless).
    pub unit: String,
    /// Factor from the declared unit to SI.
    pub unit_scale: f64,
    /// True when the parameter is a speed (dimension 1/s): a Campbell diagram.
    pub is_speed: bool,
    /// The model's title.
    pub title: Option<String>,
    /// The coordinates' names, in order.
    pub coordinates: Vec<String>,
    /// The branches, in order of first appearance.
    pub branches: Vec<Branch>,
    /// One row per value, in sweep order.
    pub rows: Vec<SweepRow>,
    /// Changes of stability and of damping class, in order of value, then
    /// of branch.
    pub transitions: Vec<Transition>,
    /// The analyses' notes (search budget reached, …), each once, first
    /// occurrence first, prefixed by the value where it first appeared.
    pub notes: Vec<String>,
}

impl Sweep {
    /// An SI value of the parameter in its declared unit.
    pub fn in_declared_unit(&self, si: f64) -> f64 {
        if self.unit_scale != 0.0 && self.unit_scale.is_finite() {
            si / self.unit_scale
        } else {
            si
        }
    }

    /// `98.1 N/m`: an SI value in the declared unit, 5 significant digits.
    pub fn value_text(&self, si: f64) -> String {
        let number = super::format_number(self.in_declared_unit(si));
        if self.unit.is_empty() {
            number
        } else {
            format!("{number} {}", self.unit)
        }
    }

    /// The largest number of modes of any equilibrium of the sweep.
    pub fn mode_count(&self) -> usize {
        self.rows
            .iter()
            .flat_map(|row| row.points().iter().map(|p| p.equilibrium.modes.len()))
            .max()
            .unwrap_or(0)
    }
}

/// Why a sweep could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The swept parameter is wrong (the CLI names its flag).
    #[error("{0}")]
    Parameter(OverrideError),
    /// A `--set` override is wrong (exit status 2).
    #[error("{0}")]
    Usage(OverrideError),
    /// The model has errors before any value is swept.
    #[error("at {at}: the model has errors")]
    Model {
        /// The value, as `NAME = VALUE UNIT`.
        at: String,
        /// The checker's diagnostics, located in the source.
        diagnostics: Vec<Diagnostic>,
    },
    /// The sweep has no values.
    #[error("the sweep has no values")]
    NoValues,
}

/// What one sweep value gives.
pub(crate) struct Point {
    /// The parameter in SI.
    pub(crate) si: f64,
    /// The equilibria, or why the analysis failed.
    pub(crate) equilibria: Result<Vec<Equilibrium>, RowFailure>,
    pub(crate) notes: Vec<String>,
}

/// The model checked with the overrides and one value of the swept parameter.
pub(crate) fn check_at(
    source: &str,
    overrides: &[Override],
    parameter: &SweepParameter,
    written: f64,
) -> Result<Model, CheckError> {
    let mut all = overrides.to_vec();
    all.push(Override {
        name: parameter.name.clone(),
        value: written,
        unit: parameter.unit.clone(),
        text: parameter.text.clone(),
    });
    check_source_detailed(source, &all)
}

/// Re-checks the source with the overrides plus the swept value (so constant
/// lets are recomputed) and analyses the model; a failure is the reason.
pub(crate) fn analyze_at(
    source: &str,
    overrides: &[Override],
    parameter: &SweepParameter,
    scale: f64,
    written: f64,
) -> Point {
    let fallback = written * scale;
    let model = match check_at(source, overrides, parameter, written) {
        Ok(model) => model,
        Err(CheckError::Model(errors)) => {
            return Point {
                si: fallback,
                equilibria: Err(RowFailure::Model(errors)),
                notes: Vec::new(),
            };
        }
        Err(CheckError::Usage(error)) => {
            return Point {
                si: fallback,
                equilibria: Err(RowFailure::Override(error)),
                notes: Vec::new(),
            };
        }
    };
    let si = model
        .params
        .iter()
        .find(|p| p.name == parameter.name)
        .map_or(fallback, |p| p.value);
    match analyze(&model, &[]) {
        Ok(analysis) => Point {
            si,
            equilibria: Ok(analysis.equilibria),
            // No point is requested here, so every note is in words.
            notes: analysis.notes.iter().map(ToString::to_string).collect(),
        },
        Err(error) => Point {
            si,
            equilibria: Err(RowFailure::Analyze(error)),
            notes: Vec::new(),
        },
    }
}

/// `m = 10 kg`: a value as written (5 significant digits).
pub(crate) fn written_text(parameter: &SweepParameter, written: f64) -> String {
    let unit_suffix = parameter
        .unit
        .as_ref()
        .map(|u| format!(" {u}"))
        .unwrap_or_default();
    format!(
        "{} = {}{unit_suffix}",
        parameter.name,
        super::format_number(written)
    )
}

/// The declared parameter's index, and the factor from the written values
/// to SI (the SI value of 1 as written); every value checked.
fn validate(model: &Model, parameter: &SweepParameter) -> Result<(usize, f64), OverrideError> {
    let at = |value: f64| Override {
        name: parameter.name.clone(),
        value,
        unit: parameter.unit.clone(),
        text: parameter.text.clone(),
    };
    let (index, scale) = override_value(model, &at(1.0))?;
    for &value in &parameter.values {
        override_value(model, &at(value))?;
    }
    Ok((index, scale))
}

/// True when `dimension` is that of 1/s (rad/s): a speed.
fn is_speed(dimension: crate::units::Dimension) -> bool {
    resolve_unit_text("1/s").is_ok_and(|speed| speed.dimension == dimension)
}

/// Runs `task` on a pool whose threads have the large stack (deep models
/// recurse in the symbolic stage), or on the global pool if none can start.
fn on_large_stacks<T: Send>(task: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new()
        .stack_size(crate::stack::LARGE_STACK)
        .build()
    {
        Ok(pool) => pool.install(task),
        Err(_) => task(),
    }
}

/// Sweeps `parameter` over its values: each value is analysed with
/// `overrides` (the `--set` ones) plus the swept value, in parallel;
/// `progress` is called once per analysed value. Then the equilibria are
/// followed as branches, and every change along a branch is located.
pub fn sweep(
    source: &str,
    overrides: &[Override],
    parameter: &SweepParameter,
    progress: &(dyn Fn() + Sync),
) -> Result<Sweep, SweepError> {
    let first = *parameter.values.first().ok_or(SweepError::NoValues)?;
    // Check once up front: a usage error is reported before any work.
    let model = match check_source_detailed(source, overrides) {
        Ok(model) => model,
        Err(CheckError::Usage(message)) => return Err(SweepError::Usage(message)),
        Err(CheckError::Model(_)) => match check_at(source, overrides, parameter, first) {
            Ok(model) => model,
            Err(CheckError::Usage(message)) => return Err(SweepError::Usage(message)),
            Err(CheckError::Model(errors)) => {
                return Err(SweepError::Model {
                    at: written_text(parameter, first),
                    diagnostics: errors.iter().map(Diagnostic::from).collect(),
                });
            }
        },
    };
    let (index, scale) = validate(&model, parameter).map_err(SweepError::Parameter)?;
    let declared = model.params.get(index).ok_or(SweepError::NoValues)?;
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let units: Vec<String> = model.coords.iter().map(|c| c.si_unit.clone()).collect();

    on_large_stacks(|| {
        let points: Vec<Point> = parameter
            .values
            .par_iter()
            .map(|&written| {
                let point = analyze_at(source, overrides, parameter, scale, written);
                progress();
                point
            })
            .collect();

        let mut notes: Vec<String> = Vec::new();
        let mut seen: Vec<String> = Vec::new();
        for (point, &written) in points.iter().zip(&parameter.values) {
            for note in &point.notes {
                if !seen.contains(note) {
                    seen.push(note.clone());
                    notes.push(format!("at {}: {note}", written_text(parameter, written)));
                }
            }
        }
        let (branches, rows) =
            branches::follow(&names, &units, is_speed(declared.dimension), points);
        let context = Context {
            source,
            overrides,
            parameter,
            scale,
            written: &parameter.values,
        };
        let transitions = transitions::locate(&context, &rows);
        Ok(Sweep {
            parameter: parameter.name.clone(),
            unit: declared.unit.clone(),
            unit_scale: declared.unit_scale,
            is_speed: is_speed(declared.dimension),
            title: model.title.clone(),
            coordinates: names.clone(),
            branches,
            rows,
            transitions,
            notes,
        })
    })
}

/// The damping class of each mode of an equilibrium, with one `overdamped`
/// for each pair of real eigenvalues of a complex-mode basis (a pair that
/// no longer oscillates), so that a pair becoming overdamped is a change.
pub(crate) fn damping_classes(e: &Equilibrium) -> Vec<Option<DampingClass>> {
    let mut classes: Vec<Option<DampingClass>> = e.modes.iter().map(|m| m.damping).collect();
    if e.modal_basis == Some(super::modes::ModalBasis::Complex) {
        let decaying = e.real_motions.iter().filter(|&&r| r < 0.0).count();
        classes.extend(std::iter::repeat_n(
            Some(DampingClass::Overdamped),
            decaying / 2,
        ));
    }
    classes
}

/// The stability label of an equilibrium (re-exported for the bisection).
pub(crate) fn stability_of(e: &Equilibrium) -> Stability {
    e.stability
}

/// Which property changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransitionKind {
    /// The stability label.
    Stability,
    /// A mode's damping class.
    Damping,
}

impl TransitionKind {
    /// `stability` / `damping`, as in JSON `kind`.
    pub fn label(&self) -> &'static str {
        match self {
            TransitionKind::Stability => "stability",
            TransitionKind::Damping => "damping",
        }
    }
}

/// What the bisection needs to re-analyse the model.
pub(crate) struct Context<'a> {
    pub(crate) source: &'a str,
    pub(crate) overrides: &'a [Override],
    pub(crate) parameter: &'a SweepParameter,
    /// From the written values to SI.
    pub(crate) scale: f64,
    /// The sweep values as written.
    pub(crate) written: &'a [f64],
}
