//! Two-parameter stability maps (`vib map`, §3.10): the label at every
//! point of a grid of two parameters at one equilibrium branch (the one
//! nearest `--at`, followed by position from grid point to grid point), the
//! boundaries between labels on every grid edge whose ends differ (bisected
//! to 1e-10 relative and snapped to a symbolic condition where one is
//! known, [`boundaries`]), the boundary points of one pair of labels joined
//! into curves ([`curves`]), the labels' areas, and the destabilisation
//! paradox note ([`paradox`]). A periodic model gets §3.7's Floquet labels
//! and, for one coordinate, boundaries on its transition curves
//! ([`floquet`]). The model is derived once
//! ([`crate::analysis::study::Study`]); the grid rows are evaluated in
//! parallel, each row followed from its first point, so the result does
//! not depend on the number of threads. Typed results only: the text, JSON
//! and plot are in `report::map`.

pub mod boundaries;
pub mod curves;
mod floquet;
pub mod paradox;

use rayon::prelude::*;

use super::Stability;
use super::floquet::Resonance;
use super::study::{ParameterSet, PointLabel, Study, StudyError, Workspace};
use super::sweep::SweepParameter;
use crate::model::{Model, Override, OverrideError, override_value};
use floquet::{FloquetGap, FloquetPoint, FloquetStudy, FloquetWorkspace};

pub use boundaries::{BoundaryPoint, PointSnap};
pub use curves::Boundary;
pub use paradox::Paradox;

/// Bisection stops once the bracket is this small relative to the larger
/// of its ends' magnitudes (§3.10).
pub const MAP_BISECTION_TOLERANCE: f64 = 1e-10;

/// Most grid points of a map.
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// One axis of the map, in SI and as declared.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameter's name.
    pub name: String,
    /// Its index among the model's parameters.
    pub index: usize,
    /// The grid values in SI.
    pub values: Vec<f64>,
    /// The declared unit (empty when dimensionless).
    pub unit: String,
    /// From the declared unit to SI.
    pub unit_scale: f64,
    /// True when the parameter appears in the dissipation function.
    pub is_damping: bool,
}

impl Axis {
    /// An SI value in the declared unit.
    pub fn declared(&self, si: f64) -> f64 {
        if self.unit_scale != 0.0 && self.unit_scale.is_finite() {
            si / self.unit_scale
        } else {
            si
        }
    }

    /// `P = 1.4643 N`: an SI value as `NAME = VALUE UNIT`.
    pub fn value_text(&self, si: f64) -> String {
        let number = super::format_number(self.declared(si));
        if self.unit.is_empty() {
            format!("{} = {number}", self.name)
        } else {
            format!("{} = {number} {}", self.name, self.unit)
        }
    }

    /// `P [N]`, for a plot axis.
    pub fn axis_label(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} [{}]", self.name, self.unit)
        }
    }
}

/// What the reader of a map should know.
#[derive(Debug, Clone, PartialEq)]
pub enum MapNote {
    /// The boundary's limit as a damping parameter tends to 0 differs from
    /// its value at 0 (Ziegler's destabilisation paradox).
    Paradox(Paradox),
    /// Terms that depend on t are left out of the linearisation (they are
    /// not periodic, or do not multiply the motion).
    TimeTermsLeftOut,
    /// Grid points of a periodic model without Floquet multipliers
    /// (labelled `undetermined`) or not balanced at every t.
    FloquetGaps {
        /// The t-terms have no common period (a frequency is 0).
        no_period: usize,
        /// M(t) is singular within the period.
        singular_mass: usize,
        /// The monodromy or its eigenvalues failed.
        failed: usize,
        /// The followed point does not balance at every t (labelled all
        /// the same, as `analyze` labels it).
        unbalanced: usize,
    },
    /// No equilibrium at the first grid point: the branch is followed from
    /// the `--at` point itself.
    NoStartEquilibrium,
    /// The equilibria are not isolated at some grid points (labelled
    /// `undetermined`).
    NotIsolated {
        /// How many grid points.
        count: usize,
    },
    /// Some boundary points could not be snapped to a symbolic condition:
    /// they are bisected values.
    Bisected {
        /// How many points.
        count: usize,
        /// The widest half bracket, relative to the value.
        tolerance: f64,
    },
}

impl std::fmt::Display for MapNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MapNote::Paradox(p) => write!(f, "{p}"),
            MapNote::TimeTermsLeftOut => write!(
                f,
                "terms that depend on t are left out of the equilibria and the linearisation (as in analyze)"
            ),
            MapNote::FloquetGaps {
                no_period,
                singular_mass,
                failed,
                unbalanced,
            } => {
                let parts: Vec<String> = [
                    (no_period, "the t-terms have no common period (undetermined)"),
                    (singular_mass, "M(t) is singular within the period (undetermined)"),
                    (failed, "the monodromy could not be computed (undetermined)"),
                    (
                        unbalanced,
                        "the followed point does not balance at every t (its Floquet label is given as analyze gives it)",
                    ),
                ]
                .iter()
                .filter(|(count, _)| **count > 0)
                .map(|(count, what)| format!("at {count} grid point(s) {what}"))
                .collect();
                write!(f, "{}", parts.join("; "))
            }
            MapNote::NoStartEquilibrium => write!(
                f,
                "there is no equilibrium at the first grid point: the branch is followed from the --at point"
            ),
            MapNote::NotIsolated { count } => write!(
                f,
                "the equilibria are not isolated at {count} grid point(s), labelled undetermined"
            ),
            MapNote::Bisected { count, tolerance } => write!(
                f,
                "{count} boundary point(s) follow no symbolic condition: bisected to within {} relative",
                super::format_number(*tolerance)
            ),
        }
    }
}

/// A stability map.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityMap {
    /// The model's title.
    pub title: Option<String>,
    /// The coordinates' names.
    pub coordinates: Vec<String>,
    /// The two axes (A, B).
    pub axes: [Axis; 2],
    /// `labels[i][j]`: the label at A = `axes[0].values[i]`, B = `axes[1].values[j]`.
    pub labels: Vec<Vec<PointLabel>>,
    /// For a periodic model: the resonance of each `unstable_parametric`
    /// grid point (§3.7); empty otherwise.
    pub resonances: Vec<Vec<Option<Resonance>>>,
    /// The followed equilibrium at each grid point (`None`: none there).
    pub positions: Vec<Vec<Option<Vec<f64>>>>,
    /// The boundaries, one per curve.
    pub boundaries: Vec<Boundary>,
    /// Each label present with its share of the grid, most stable first.
    pub areas: Vec<(PointLabel, f64)>,
    /// Notes.
    pub notes: Vec<MapNote>,
}

/// Why a map could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// An axis names no parameter, or a value does not apply (the CLI
    /// names its flag).
    #[error("{1}")]
    Parameter(usize, Box<OverrideError>),
    /// Both axes are the same parameter.
    #[error("both axes are the parameter '{0}'")]
    SameParameter(String),
    /// An axis has no values.
    #[error("an axis has no values")]
    NoValues,
    /// The grid is too large.
    #[error("the grid has {0} points; at most {MAX_GRID_POINTS} are allowed")]
    TooLarge(usize),
    /// The study could not start.
    #[error("{0}")]
    Study(#[from] StudyError),
}

/// The parameter's index and its grid in SI.
fn axis_of(model: &Model, parameter: &SweepParameter, which: usize) -> Result<Axis, MapError> {
    let at = |value: f64| Override {
        name: parameter.name.clone(),
        value,
        unit: parameter.unit.clone(),
        text: parameter.text.clone(),
    };
    let mut values = Vec::with_capacity(parameter.values.len());
    let mut index = 0;
    for &written in &parameter.values {
        let (i, si) = override_value(model, &at(written))
            .map_err(|e| MapError::Parameter(which, Box::new(e)))?;
        index = i;
        values.push(si);
    }
    if values.is_empty() {
        return Err(MapError::NoValues);
    }
    let declared = model.params.get(index).ok_or(MapError::NoValues)?;
    Ok(Axis {
        name: parameter.name.clone(),
        index,
        values,
        unit: declared.unit.clone(),
        unit_scale: declared.unit_scale,
        is_damping: false,
    })
}

/// The grid and what it needs to re-evaluate a point.
pub(crate) struct Grid<'a> {
    pub(crate) study: &'a Study,
    pub(crate) axes: &'a [Axis; 2],
    /// How far a followed equilibrium may move between neighbours before
    /// the full search decides.
    pub(crate) reach: f64,
    /// The Floquet labels of a periodic model.
    pub(crate) floquet: Option<&'a FloquetStudy>,
}

/// One thread's scratch space of a map.
pub(crate) struct MapWorkspace {
    pub(crate) study: Workspace,
    floquet: Option<FloquetWorkspace>,
}

/// One grid point's result.
#[derive(Debug, Clone)]
pub(crate) struct Cell {
    /// The followed equilibrium (`None`: none here).
    pub(crate) position: Option<Vec<f64>>,
    /// Its label.
    pub(crate) label: PointLabel,
    /// The equilibria are not isolated here.
    pub(crate) not_isolated: bool,
    /// A periodic model's Floquet result.
    pub(crate) floquet: Option<FloquetPoint>,
}

impl Grid<'_> {
    /// A fresh workspace for one thread.
    pub(crate) fn workspace(&self) -> MapWorkspace {
        MapWorkspace {
            study: self.study.workspace(),
            floquet: self.floquet.map(FloquetStudy::workspace),
        }
    }

    /// The parameter set at (a, b) in SI.
    pub(crate) fn set(&self, a: f64, b: f64) -> ParameterSet {
        self.study
            .parameters(&[(self.axes[0].index, a), (self.axes[1].index, b)])
    }

    /// The followed equilibrium and its label at (a, b) from `from`.
    pub(crate) fn point(&self, ws: &mut MapWorkspace, a: f64, b: f64, from: &[f64]) -> Cell {
        let set = self.set(a, b);
        let Some((q, not_isolated)) = self.study.follow(&mut ws.study, &set, from, self.reach)
        else {
            return Cell {
                position: None,
                label: PointLabel::NoEquilibrium,
                not_isolated: false,
                floquet: None,
            };
        };
        let (label, floquet) = match (self.floquet, ws.floquet.as_mut()) {
            (Some(study), Some(fws)) => {
                let point = study.at(fws, &set, &q);
                (PointLabel::Stability(point.stability), Some(point))
            }
            _ => (
                self.study.label_at(&mut ws.study, &set, &q, not_isolated),
                None,
            ),
        };
        Cell {
            position: Some(q),
            label,
            not_isolated,
            floquet,
        }
    }
}

/// Maps the model over the grid of `a` × `b` at the branch nearest `at`
/// (SI, coordinate order).
pub fn map(
    model: &Model,
    a: &SweepParameter,
    b: &SweepParameter,
    at: &[f64],
) -> Result<StabilityMap, MapError> {
    let mut axis_a = axis_of(model, a, 0)?;
    let mut axis_b = axis_of(model, b, 1)?;
    if axis_a.index == axis_b.index {
        return Err(MapError::SameParameter(axis_a.name));
    }
    let points = axis_a.values.len().saturating_mul(axis_b.values.len());
    if points > MAX_GRID_POINTS {
        return Err(MapError::TooLarge(points));
    }
    let study = Study::new(model)?;
    for axis in [&mut axis_a, &mut axis_b] {
        axis.is_damping = is_damping_parameter(&study, axis.index);
    }
    let axes = [axis_a, axis_b];
    let periodic = FloquetStudy::new(&study);
    let grid = Grid {
        study: &study,
        axes: &axes,
        reach: study.reach(),
        floquet: periodic.as_ref(),
    };
    let mut notes = Vec::new();
    if periodic.is_none() && study.linearization().time_terms.any() {
        notes.push(MapNote::TimeTermsLeftOut);
    }
    let (a0, b0) = (axes[0].values[0], axes[1].values[0]);
    let mut ws = grid.workspace();
    let start_set = grid.set(a0, b0);
    let start = study.nearest_equilibrium(&mut ws.study, &start_set, at);
    let start = match start {
        Some(q) => q,
        None => {
            notes.push(MapNote::NoStartEquilibrium);
            at.to_vec()
        }
    };
    // The first column in A, sequentially: each row then starts from it.
    let mut column: Vec<Cell> = Vec::with_capacity(axes[0].values.len());
    let mut from = start;
    for &value in &axes[0].values {
        let cell = grid.point(&mut ws, value, b0, &from);
        if let Some(q) = &cell.position {
            from.clone_from(q);
        }
        column.push(cell);
    }
    let rows: Vec<Vec<Cell>> = column
        .into_par_iter()
        .enumerate()
        .map_init(
            || grid.workspace(),
            |ws, (i, first)| {
                let a_value = axes[0].values[i];
                let mut from = first.position.clone().unwrap_or_else(|| at.to_vec());
                let mut row = Vec::with_capacity(axes[1].values.len());
                row.push(first);
                for &b_value in axes[1].values.iter().skip(1) {
                    let cell = grid.point(ws, a_value, b_value, &from);
                    if let Some(q) = &cell.position {
                        from.clone_from(q);
                    }
                    row.push(cell);
                }
                row
            },
        )
        .collect();
    let not_isolated = rows
        .iter()
        .flatten()
        .filter(|c| c.not_isolated && c.label == PointLabel::Stability(Stability::Undetermined))
        .count();
    if not_isolated > 0 {
        notes.push(MapNote::NotIsolated {
            count: not_isolated,
        });
    }
    if periodic.is_some()
        && let Some(note) = floquet_gaps(&rows)
    {
        notes.push(note);
    }
    let labels: Vec<Vec<PointLabel>> = rows
        .iter()
        .map(|row| row.iter().map(|c| c.label).collect())
        .collect();
    let floquet: Vec<Vec<Option<FloquetPoint>>> = rows
        .iter()
        .map(|row| row.iter().map(|c| c.floquet).collect())
        .collect();
    let resonances: Vec<Vec<Option<Resonance>>> = match periodic {
        Some(_) => floquet
            .iter()
            .map(|row| row.iter().map(|f| f.and_then(|f| f.resonance)).collect())
            .collect(),
        None => Vec::new(),
    };
    let positions: Vec<Vec<Option<Vec<f64>>>> = rows
        .into_iter()
        .map(|row| row.into_iter().map(|c| c.position).collect())
        .collect();
    let points = boundaries::locate(&grid, &labels, &positions, &floquet);
    let bisected: Vec<&BoundaryPoint> = points
        .iter()
        .filter(|p| matches!(p.snap, PointSnap::Bisected { .. }))
        .collect();
    if !bisected.is_empty() {
        let tolerance = bisected
            .iter()
            .map(|p| match p.snap {
                PointSnap::Bisected { relative } => relative,
                _ => 0.0,
            })
            .fold(0.0f64, f64::max);
        notes.push(MapNote::Bisected {
            count: bisected.len(),
            tolerance,
        });
    }
    let boundaries = curves::join(&points, &axes);
    let areas = areas(&labels);
    if let Some(p) = paradox::find(&axes, &boundaries, &points) {
        notes.insert(0, MapNote::Paradox(p));
    }
    Ok(StabilityMap {
        title: model.title.clone(),
        coordinates: study.names().to_vec(),
        axes,
        labels,
        resonances,
        positions,
        boundaries,
        areas,
        notes,
    })
}

/// The note on the grid points whose Floquet label leaves something out.
fn floquet_gaps(rows: &[Vec<Cell>]) -> Option<MapNote> {
    let count = |gap: FloquetGap| {
        rows.iter()
            .flatten()
            .filter(|c| c.floquet.is_some_and(|f| f.failure == Some(gap)))
            .count()
    };
    let note = MapNote::FloquetGaps {
        no_period: count(FloquetGap::NoPeriod),
        singular_mass: count(FloquetGap::SingularMass),
        failed: count(FloquetGap::Failed),
        unbalanced: count(FloquetGap::Unbalanced),
    };
    match note {
        MapNote::FloquetGaps {
            no_period: 0,
            singular_mass: 0,
            failed: 0,
            unbalanced: 0,
        } => None,
        note => Some(note),
    }
}

/// True when the dissipation function is linear in the parameter and
/// depends on it (a damper's coefficient; not a speed, whose square a
/// stationary damper in rotating coordinates holds).
fn is_damping_parameter(study: &Study, index: usize) -> bool {
    let derived = study.derived();
    let Some(&p) = derived.params.get(index) else {
        return false;
    };
    let d = derived.energies.dissipation;
    if !derived.store.depends_on(d, p) {
        return false;
    }
    let mut store = derived.store.clone();
    let first = store.diff(d, p);
    let second = store.diff(first, p);
    let second = store.simplify(second);
    store
        .as_num(second)
        .is_some_and(crate::symbolic::Num::is_zero)
}

/// Each label's share of the grid points, most stable first.
fn areas(labels: &[Vec<PointLabel>]) -> Vec<(PointLabel, f64)> {
    let total = labels.iter().map(Vec::len).sum::<usize>();
    let mut counts: Vec<(PointLabel, usize)> = Vec::new();
    for &label in labels.iter().flatten() {
        match counts.iter_mut().find(|(l, _)| *l == label) {
            Some((_, count)) => *count += 1,
            None => counts.push((label, 1)),
        }
    }
    counts.sort_by_key(|(l, _)| l.rank());
    counts
        .into_iter()
        .map(|(l, count)| (l, count as f64 / total.max(1) as f64))
        .collect()
}
