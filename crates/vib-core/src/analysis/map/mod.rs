//! Two-parameter stability maps (`vib map`, §3.10): the label at every
//! point of a grid of two parameters at one equilibrium branch (the one
//! nearest `--at`, followed by position from grid point to grid point), the
//! boundaries between labels on every grid edge whose ends differ (bisected
//! to 1e-10 relative and snapped to a symbolic condition where one is
//! known, [`boundaries`]), the boundary points of one pair of labels joined
//! into curves ([`curves`]), the labels' areas, and the destabilisation
//! paradox note ([`paradox`]). The model is derived once
//! ([`crate::analysis::study::Study`]); the grid rows are evaluated in
//! parallel, each row followed from its first point, so the result does
//! not depend on the number of threads. Typed results only: the text, JSON
//! and plot are in `report::map`.

pub mod boundaries;
pub mod curves;
pub mod paradox;

use rayon::prelude::*;

use super::study::{ParameterSet, PointLabel, Study, StudyError, Workspace};
use super::sweep::SweepParameter;
use crate::model::{Model, Override, OverrideError, override_value};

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
    /// Terms that depend on t are left out of the linearisation (a periodic
    /// model's Floquet labels are not mapped yet).
    TimeTermsLeftOut,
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
                "terms that depend on t are left out of the equilibria and the linearisation (as in analyze); Floquet labels of periodic models are not mapped"
            ),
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
}

impl Grid<'_> {
    /// The parameter set at (a, b) in SI.
    pub(crate) fn set(&self, a: f64, b: f64) -> ParameterSet {
        self.study
            .parameters(&[(self.axes[0].index, a), (self.axes[1].index, b)])
    }

    /// The followed equilibrium and its label at (a, b) from `from`.
    pub(crate) fn point(
        &self,
        ws: &mut Workspace,
        a: f64,
        b: f64,
        from: &[f64],
    ) -> (Option<Vec<f64>>, PointLabel, bool) {
        let set = self.set(a, b);
        match self.study.follow(ws, &set, from, self.reach) {
            Some((q, not_isolated)) => {
                let label = self.study.label_at(ws, &set, &q, not_isolated);
                (Some(q), label, not_isolated)
            }
            None => (None, PointLabel::NoEquilibrium, false),
        }
    }
}

/// One grid point's result.
type Cell = (Option<Vec<f64>>, PointLabel, bool);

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
    let grid = Grid {
        study: &study,
        axes: &axes,
        reach: study.reach(),
    };
    let mut notes = Vec::new();
    if study.linearization().time_terms.any() {
        notes.push(MapNote::TimeTermsLeftOut);
    }
    let (a0, b0) = (axes[0].values[0], axes[1].values[0]);
    let mut ws = study.workspace();
    let start_set = grid.set(a0, b0);
    let start = study.nearest_equilibrium(&mut ws, &start_set, at);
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
        if let Some(q) = &cell.0 {
            from = q.clone();
        }
        column.push(cell);
    }
    let rows: Vec<Vec<Cell>> = column
        .into_par_iter()
        .enumerate()
        .map_init(
            || study.workspace(),
            |ws, (i, first)| {
                let a_value = axes[0].values[i];
                let mut from = first.0.clone().unwrap_or_else(|| at.to_vec());
                let mut row = Vec::with_capacity(axes[1].values.len());
                row.push(first);
                for &b_value in axes[1].values.iter().skip(1) {
                    let cell = grid.point(ws, a_value, b_value, &from);
                    if let Some(q) = &cell.0 {
                        from = q.clone();
                    }
                    row.push(cell);
                }
                row
            },
        )
        .collect();
    let not_isolated = rows.iter().flatten().filter(|c| c.2).count();
    if not_isolated > 0 {
        notes.push(MapNote::NotIsolated {
            count: not_isolated,
        });
    }
    let labels: Vec<Vec<PointLabel>> = rows
        .iter()
        .map(|row| row.iter().map(|c| c.1).collect())
        .collect();
    let positions: Vec<Vec<Option<Vec<f64>>>> = rows
        .into_iter()
        .map(|row| row.into_iter().map(|c| c.0).collect())
        .collect();
    let points = boundaries::locate(&grid, &labels, &positions);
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
        positions,
        boundaries,
        areas,
        notes,
    })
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
