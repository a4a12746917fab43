//! Changes along the branches of a sweep: of the stability label, and of
//! each mode's damping class (§3.3). Each change between two consecutive
//! analysed values is located by bisection on the parameter (the branch's
//! equilibrium at a midpoint is the one nearest its position on the side
//! already known), then snapped: to the root of the symbolic condition
//! where one decides it ([`super::snap`]), else to a sweep value or to 0
//! where one lies inside the final bracket, else the bisected midpoint.

use rayon::prelude::*;

use super::branches::distance;
use super::{
    BISECTION_RELATIVE_TOLERANCE, Context, SweepRow, TransitionKind, analyze_at, damping_classes,
    snap, stability_of,
};
use crate::analysis::driver::Equilibrium;
use crate::analysis::{DampingClass, Stability};

/// Most bisection steps spent locating one change.
pub const MAX_BISECTIONS: usize = 60;

/// The value of the property on one side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransitionState {
    /// A stability label.
    Stability(Stability),
    /// A damping class.
    Damping(DampingClass),
}

impl TransitionState {
    /// The snake_case label (§3.3).
    pub fn label(&self) -> &'static str {
        match self {
            TransitionState::Stability(s) => s.label(),
            TransitionState::Damping(d) => d.label(),
        }
    }
}

/// How the reported value was obtained.
#[derive(Debug, Clone, PartialEq)]
pub enum Snapped {
    /// The root of a symbolic condition, solved to machine precision
    /// together with the equilibrium condition (`c^2 - 4*k*m = 0`).
    Exact(String),
    /// A value of the sweep (or 0) lies inside the final bracket.
    Value,
    /// The bisected midpoint; the crossing is within `tolerance` (SI) of it.
    Bisected {
        /// Half the final bracket's width, in SI.
        tolerance: f64,
    },
}

/// A change along one branch between two sweep values.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    /// The branch (index into `Sweep::branches`).
    pub branch: usize,
    /// What changes.
    pub kind: TransitionKind,
    /// For a damping change, the mode (0-based, in the modes' order).
    pub mode: Option<usize>,
    /// The value on the side of the earlier sweep value.
    pub from: TransitionState,
    /// The value beyond the crossing.
    pub to: TransitionState,
    /// The crossing value of the parameter, in SI.
    pub value: f64,
    /// The two consecutive sweep values (SI) that bracket the crossing.
    pub bracket: [f64; 2],
    /// The equilibrium's position at the crossing, in coordinate order (SI).
    pub position: Vec<f64>,
    /// How `value` was obtained.
    pub snapped: Snapped,
}

/// A change seen between two consecutive analysed rows.
struct Bracket {
    branch: usize,
    kind: TransitionKind,
    mode: Option<usize>,
    from: TransitionState,
    to: TransitionState,
    /// The written values either side.
    written: [f64; 2],
    /// The equilibrium's positions either side.
    positions: [Vec<f64>; 2],
    /// For a damping change, the classes on the `from` side.
    from_set: Option<Vec<DampingClass>>,
}

/// The damping classes of an equilibrium's modes as a sorted multiset
/// (modes of equal |λ| may come in either order); `None` where a mode has
/// no class (ω² < 0, a singular M).
fn class_set(e: &Equilibrium) -> Option<Vec<DampingClass>> {
    let mut classes = damping_classes(e).into_iter().collect::<Option<Vec<_>>>()?;
    classes.sort_by_key(|c| c.label());
    Some(classes)
}

/// True when `e` is on the `from` side of `bracket`.
fn on_from_side(e: &Equilibrium, bracket: &Bracket) -> bool {
    match bracket.kind {
        TransitionKind::Stability => TransitionState::Stability(stability_of(e)) == bracket.from,
        TransitionKind::Damping => class_set(e) == bracket.from_set,
    }
}

/// The first class in `a` that is not matched in `b` (multisets).
fn missing(a: &[DampingClass], b: &[DampingClass]) -> Option<DampingClass> {
    let mut rest = b.to_vec();
    for class in a {
        match rest.iter().position(|c| c == class) {
            Some(i) => {
                rest.remove(i);
            }
            None => return Some(*class),
        }
    }
    None
}

fn brackets(context: &Context, rows: &[SweepRow]) -> Vec<Bracket> {
    let mut found = Vec::new();
    for (index, pair) in rows.windows(2).enumerate() {
        let [before, after] = pair else { continue };
        let (Some(&lo), Some(&hi)) = (context.written.get(index), context.written.get(index + 1))
        else {
            continue;
        };
        for a in before.points() {
            let Some(b) = after.points().iter().find(|b| b.branch == a.branch) else {
                continue;
            };
            let (ea, eb) = (&a.equilibrium, &b.equilibrium);
            let positions = [ea.values.clone(), eb.values.clone()];
            if ea.stability != eb.stability {
                found.push(Bracket {
                    branch: a.branch,
                    kind: TransitionKind::Stability,
                    mode: None,
                    from: TransitionState::Stability(ea.stability),
                    to: TransitionState::Stability(eb.stability),
                    written: [lo, hi],
                    positions: positions.clone(),
                    from_set: None,
                });
            }
            if let (Some(sa), Some(sb)) = (class_set(ea), class_set(eb))
                && sa != sb
                && let (Some(x), Some(y)) = (missing(&sa, &sb), missing(&sb, &sa))
            {
                let mode = damping_classes(ea).iter().position(|c| *c == Some(x));
                found.push(Bracket {
                    branch: a.branch,
                    kind: TransitionKind::Damping,
                    mode,
                    from: TransitionState::Damping(x),
                    to: TransitionState::Damping(y),
                    written: [lo, hi],
                    positions,
                    from_set: Some(sa),
                });
            }
        }
    }
    found
}

/// Locates every change along the branches of `rows` (in parallel).
pub(crate) fn locate(context: &Context, rows: &[SweepRow]) -> Vec<Transition> {
    brackets(context, rows)
        .par_iter()
        .map(|bracket| refine(context, bracket))
        .collect()
}

/// The equilibrium of a re-analysed point nearest `position`.
pub(super) fn nearest<'e>(
    equilibria: &'e [Equilibrium],
    position: &[f64],
) -> Option<&'e Equilibrium> {
    equilibria
        .iter()
        .map(|e| (distance(&e.values, position), e))
        .filter(|(d, _)| d.is_finite())
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .map(|(_, e)| e)
}

/// Bisects a bracket, then snaps the value.
fn refine(context: &Context, bracket: &Bracket) -> Transition {
    if bracket.kind == TransitionKind::Stability
        && let Some((value, position, condition)) =
            super::floquet::transition_curve_crossing(context, bracket.written, &bracket.positions)
    {
        return located(
            bracket,
            context.scale,
            (value, position, Snapped::Exact(condition)),
        );
    }
    let [mut lo, mut hi] = bracket.written;
    let [mut lo_position, mut hi_position] = bracket.positions.clone();
    for _ in 0..MAX_BISECTIONS {
        let size = lo.abs().max(hi.abs());
        if (hi - lo).abs() <= BISECTION_RELATIVE_TOLERANCE * size {
            break;
        }
        let mid = lo + (hi - lo) / 2.0;
        if mid == lo || mid == hi {
            break;
        }
        let point = analyze_at(
            context.source,
            context.overrides,
            context.parameter,
            context.scale,
            mid,
        );
        let Ok(equilibria) = point.equilibria else {
            break;
        };
        match nearest(&equilibria, &lo_position) {
            Some(e) if on_from_side(e, bracket) => {
                lo = mid;
                lo_position = e.values.clone();
            }
            Some(e) => {
                hi = mid;
                hi_position = e.values.clone();
            }
            None => hi = mid,
        }
    }
    let scale = context.scale;
    let ends = snap::Ends {
        sweep: bracket.written,
        sweep_positions: [&bracket.positions[0], &bracket.positions[1]],
        bisected: [lo, hi],
        bisected_positions: [&lo_position, &hi_position],
    };
    let (value, position, snapped) = match snap::exact(context, bracket.kind, &ends) {
        Some(found) => (found.si, found.position, Snapped::Exact(found.condition)),
        None => {
            let inside = |v: f64| v >= lo.min(hi) && v <= lo.max(hi);
            let simple = std::iter::once(0.0)
                .chain(context.written.iter().copied())
                .find(|&v| inside(v));
            match simple {
                Some(v) => {
                    let side = if (v - lo).abs() <= (v - hi).abs() {
                        lo_position.clone()
                    } else {
                        hi_position.clone()
                    };
                    (v * scale, side, Snapped::Value)
                }
                None => (
                    (lo + (hi - lo) / 2.0) * scale,
                    lo_position.clone(),
                    Snapped::Bisected {
                        tolerance: claimed_tolerance(bracket.written, [lo, hi]) * scale.abs(),
                    },
                ),
            }
        }
    };
    located(bracket, scale, (value, position, snapped))
}

/// The change of `bracket` found at `value` (SI), the branch at `position`.
fn located(
    bracket: &Bracket,
    scale: f64,
    (value, position, snapped): (f64, Vec<f64>, Snapped),
) -> Transition {
    Transition {
        branch: bracket.branch,
        kind: bracket.kind,
        mode: bracket.mode,
        from: bracket.from,
        to: bracket.to,
        value: clean_zero(value),
        bracket: bracket.written.map(|v| clean_zero(v * scale)),
        position: position.into_iter().map(clean_zero).collect(),
        snapped,
    }
}

/// The labels of §3.3 change within a tolerance (1e-9 of the largest |λ|,
/// ζ within 1e-12), which moves a bisected change by up to this fraction of
/// the sweep step from the true one (as [`snap`]'s reach allows).
const LABEL_RESOLUTION: f64 = 1e-3;

/// The half-width a bisected value is claimed within: the bisection's
/// final bracket, but never less than the labels resolve (a change at
/// c = 0 bisected to c = 2e-7 is not "within 1e-17").
fn claimed_tolerance(sweep: [f64; 2], bisected: [f64; 2]) -> f64 {
    let half = ((bisected[1] - bisected[0]) / 2.0).abs();
    half.max(LABEL_RESOLUTION * (sweep[1] - sweep[0]).abs())
}

/// −0 as 0.
fn clean_zero(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x }
}
