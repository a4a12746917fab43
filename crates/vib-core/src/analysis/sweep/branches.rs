//! Equilibrium branches of a sweep: the equilibria of consecutive values
//! matched one to one by nearest position (closest pairs first), each
//! branch labelled by its position where it first appears (`θ = 0`,
//! `θ = 0.19525`), so that a label does not change when another branch
//! appears or vanishes. Also the whirl of each complex mode.

use super::{BranchPoint, Point, RowOutcome, SweepRow, Whirl};
use crate::analysis::driver::{Equilibrium, describe_point};

/// One equilibrium branch followed through the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// Its label: the position where it first appears (`x = 0, y = 0`),
    /// with ` (2)`, … where two branches would share one.
    pub label: String,
    /// The index of the row where it first appears.
    pub first_row: usize,
    /// The position there, in coordinate order (SI).
    pub position: Vec<f64>,
}

/// Euclidean distance of two positions (infinite where a component is not finite).
pub(crate) fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Matches `before` positions with `after` equilibria one to one, closest
/// pairs first (ties by index, so the result is deterministic).
pub(crate) fn match_nearest(before: &[Vec<f64>], after: &[Equilibrium]) -> Vec<(usize, usize)> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, a) in before.iter().enumerate() {
        for (j, b) in after.iter().enumerate() {
            let d = distance(a, &b.values);
            if d.is_finite() {
                pairs.push((d, i, j));
            }
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    let mut used_before = vec![false; before.len()];
    let mut used_after = vec![false; after.len()];
    let mut matched = Vec::new();
    for (_, i, j) in pairs {
        if used_before.get(i) == Some(&false) && used_after.get(j) == Some(&false) {
            if let Some(slot) = used_before.get_mut(i) {
                *slot = true;
            }
            if let Some(slot) = used_after.get_mut(j) {
                *slot = true;
            }
            matched.push((i, j));
        }
    }
    matched
}

/// The first two coordinates that share a unit: the plane of whirl.
fn whirl_plane(units: &[String]) -> Option<(usize, usize)> {
    for (i, a) in units.iter().enumerate() {
        for (j, b) in units.iter().enumerate().skip(i + 1) {
            if a == b {
                return Some((i, j));
            }
        }
    }
    None
}

/// The whirl of each complex mode of `e` in the plane `(i, j)`: the mean
/// of x ẏ − y ẋ over a cycle is ω a_i a_j sin(φ_i − φ_j), positive when the
/// motion turns from coordinate i toward j; forward when that is the sense
/// of the speed `speed` (its sign).
pub(crate) fn whirls(
    e: &Equilibrium,
    plane: Option<(usize, usize)>,
    speed: f64,
) -> Vec<Option<Whirl>> {
    e.modes
        .iter()
        .map(|mode| {
            let (i, j) = plane?;
            let phase = mode.phase.as_ref()?;
            let (a_i, a_j) = (mode.shape.get(i)?.1, mode.shape.get(j)?.1);
            let (p_i, p_j) = (phase.get(i)?.1, phase.get(j)?.1);
            let turning = a_i * a_j * (p_i - p_j).sin();
            if turning.abs() <= 1e-9 || speed == 0.0 || !speed.is_finite() {
                return None;
            }
            Some(if (turning > 0.0) == (speed > 0.0) {
                Whirl::Forward
            } else {
                Whirl::Backward
            })
        })
        .collect()
}

/// Follows the equilibria of `points` as branches; returns the branches
/// and one row per point. A row where the analysis failed leaves the
/// branches as they were, to be matched again at the next row.
pub(crate) fn follow(
    names: &[String],
    units: &[String],
    is_speed: bool,
    points: Vec<Point>,
) -> (Vec<Branch>, Vec<SweepRow>) {
    let plane = if is_speed { whirl_plane(units) } else { None };
    let mut branches: Vec<Branch> = Vec::new();
    // The branches of the last analysed row and their positions there.
    let mut live: Vec<(usize, Vec<f64>)> = Vec::new();
    // Each branch's last position.
    let mut last: Vec<Vec<f64>> = Vec::new();
    let mut rows = Vec::with_capacity(points.len());
    for (row_index, point) in points.into_iter().enumerate() {
        let equilibria = match point.equilibria {
            Ok(equilibria) => equilibria,
            Err(reason) => {
                rows.push(SweepRow {
                    value: point.si,
                    outcome: RowOutcome::Failed(reason),
                });
                continue;
            }
        };
        let before: Vec<Vec<f64>> = live.iter().map(|(_, p)| p.clone()).collect();
        let mut branch_of: Vec<Option<usize>> = vec![None; equilibria.len()];
        for (i, j) in match_nearest(&before, &equilibria) {
            if let (Some(slot), Some((branch, _))) = (branch_of.get_mut(j), live.get(i)) {
                *slot = Some(*branch);
            }
        }
        let mut row_points = Vec::with_capacity(equilibria.len());
        let mut next_live = Vec::with_capacity(equilibria.len());
        for (equilibrium, branch) in equilibria.into_iter().zip(branch_of) {
            // An equilibrium back where a branch was before a gap (a
            // degenerate value in between) continues that branch.
            let resumed = || {
                (0..branches.len()).find(|b| {
                    !live.iter().any(|(l, _)| l == b)
                        && !next_live.iter().any(|(l, _): &(usize, Vec<f64>)| l == b)
                        && last.get(*b).is_some_and(|p: &Vec<f64>| {
                            p.iter()
                                .zip(&equilibrium.values)
                                .all(|(a, v)| (a - v).abs() <= 1e-9 * (1.0 + a.abs()))
                        })
                })
            };
            let branch = branch.or_else(resumed).unwrap_or_else(|| {
                let label = unique_label(&branches, describe_point(names, &equilibrium.values));
                branches.push(Branch {
                    label,
                    first_row: row_index,
                    position: equilibrium.values.clone(),
                });
                branches.len() - 1
            });
            next_live.push((branch, equilibrium.values.clone()));
            if let Some(slot) = last.get_mut(branch) {
                *slot = equilibrium.values.clone();
            } else {
                last.push(equilibrium.values.clone());
            }
            let whirl = whirls(&equilibrium, plane, point.si);
            row_points.push(BranchPoint {
                branch,
                equilibrium,
                whirl,
            });
        }
        live = next_live;
        rows.push(SweepRow {
            value: point.si,
            outcome: RowOutcome::Analysed(row_points),
        });
    }
    (branches, rows)
}

/// `label`, or `label (2)`, … if a branch already has it.
fn unique_label(branches: &[Branch], label: String) -> String {
    if !branches.iter().any(|b| b.label == label) {
        return label;
    }
    (2..)
        .map(|n| format!("{label} ({n})"))
        .find(|candidate| !branches.iter().any(|b| &b.label == candidate))
        .unwrap_or(label)
}
