//! The boundary points of one pair of labels joined into curves: two
//! points are neighbours when their edges belong to one grid cell (a cell
//! crossed by the boundary has two such edges; a saddle cell with four
//! pairs them around the cell), and each connected chain is one curve,
//! walked from an end. A curve names the more stable label first, and the
//! condition most of its points were snapped to.

use super::Axis;
use super::boundaries::{BoundaryPoint, Edge, NODE, PointSnap};
use crate::analysis::floquet::Resonance;
use crate::analysis::study::PointLabel;

/// One boundary curve between two labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// The more stable label.
    pub from: PointLabel,
    /// The other.
    pub to: PointLabel,
    /// The symbolic condition most of its points satisfy, if any.
    pub condition: Option<String>,
    /// The points (A, B) in SI, in curve order.
    pub points: Vec<[f64; 2]>,
    /// For a periodic model: the resonance on the unstable side (of most
    /// of its points).
    pub resonance: Option<Resonance>,
}

/// The pair of a point, more stable label first. with the resonance of a
/// periodic model's unstable side (two tongues that bound one narrow
/// stable strip are two curves).
fn pair(point: &BoundaryPoint) -> (PointLabel, PointLabel, Option<Resonance>) {
    if point.first.rank() <= point.second.rank() {
        (point.first, point.second, point.resonance)
    } else {
        (point.second, point.first, point.resonance)
    }
}

/// The condition a point satisfies, as printed.
fn condition_of(point: &BoundaryPoint, axes: &[Axis; 2]) -> Option<String> {
    match &point.snap {
        PointSnap::Exact(name) => Some(name.clone()),
        PointSnap::Zero => axes
            .get(point.edge.along)
            .map(|a| format!("{} = 0", a.name)),
        PointSnap::Bisected { .. } | PointSnap::Node => None,
    }
}

/// The four edges of cell (i, j), in order around it.
fn cell_edges(i: usize, j: usize) -> [Edge; 4] {
    [
        Edge { i, j, along: 0 },
        Edge {
            i: i + 1,
            j,
            along: 1,
        },
        Edge {
            i,
            j: j + 1,
            along: 0,
        },
        Edge { i, j, along: 1 },
    ]
}

/// Joins the points into curves, pairs in order of first appearance.
pub(crate) fn join(points: &[BoundaryPoint], axes: &[Axis; 2]) -> Vec<Boundary> {
    let mut pairs: Vec<(PointLabel, PointLabel, Option<Resonance>)> = Vec::new();
    for p in points {
        let key = pair(p);
        if !pairs.contains(&key) {
            pairs.push(key);
        }
    }
    let (rows, columns) = (axes[0].values.len(), axes[1].values.len());
    let mut out = Vec::new();
    for key in pairs {
        let members: Vec<&BoundaryPoint> = points.iter().filter(|p| pair(p) == key).collect();
        // The members touching cell (i, j): on one of its edges or corners.
        let touching = |i: usize, j: usize| -> Vec<usize> {
            let edges = cell_edges(i, j);
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let mut found: Vec<(usize, usize)> = Vec::new();
            for (k, p) in members.iter().enumerate() {
                let slot = if p.edge.along == NODE {
                    corners
                        .iter()
                        .position(|&c| c == (p.edge.i, p.edge.j))
                        .map(|c| 2 * c)
                } else {
                    edges.iter().position(|&e| e == p.edge).map(|e| 2 * e + 1)
                };
                if let Some(slot) = slot {
                    found.push((slot, k));
                }
            }
            found.sort();
            found.into_iter().map(|(_, k)| k).collect()
        };
        let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); members.len()];
        for i in 0..rows.saturating_sub(1) {
            for j in 0..columns.saturating_sub(1) {
                let found = touching(i, j);
                let links: Vec<(usize, usize)> = match found.as_slice() {
                    [x, y] => vec![(*x, *y)],
                    [x, y, z] => vec![(*x, *y), (*y, *z)],
                    [w, x, y, z] => vec![(*w, *x), (*y, *z)],
                    _ => Vec::new(),
                };
                for (x, y) in links {
                    if let Some(list) = neighbours.get_mut(x) {
                        list.push(y);
                    }
                    if let Some(list) = neighbours.get_mut(y) {
                        list.push(x);
                    }
                }
            }
        }
        let mut used = vec![false; members.len()];
        // Ends first (one neighbour), then what is left (closed curves).
        let order: Vec<usize> = (0..members.len())
            .filter(|&k| neighbours.get(k).is_some_and(|n| n.len() <= 1))
            .chain(0..members.len())
            .collect();
        for start in order {
            if used.get(start) != Some(&false) {
                continue;
            }
            let mut chain = vec![start];
            if let Some(slot) = used.get_mut(start) {
                *slot = true;
            }
            let mut current = start;
            while let Some(&next) = neighbours
                .get(current)
                .and_then(|n| n.iter().find(|&&k| used.get(k) == Some(&false)))
            {
                if let Some(slot) = used.get_mut(next) {
                    *slot = true;
                }
                chain.push(next);
                current = next;
            }
            let chosen: Vec<&BoundaryPoint> = chain
                .iter()
                .filter_map(|&k| members.get(k).copied())
                .collect();
            out.push(Boundary {
                from: key.0,
                to: key.1,
                condition: majority(chosen.iter().map(|p| condition_of(p, axes))),
                points: chosen.iter().map(|p| [p.a, p.b]).collect(),
                resonance: key.2,
            });
        }
    }
    out
}

/// The most frequent condition (ties: the first seen); `None` when no
/// point has one.
fn majority(conditions: impl Iterator<Item = Option<String>>) -> Option<String> {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for c in conditions.flatten() {
        match counts.iter_mut().find(|(name, _)| *name == c) {
            Some((_, n)) => *n += 1,
            None => counts.push((c, 1)),
        }
    }
    let best = counts.iter().map(|(_, n)| *n).max()?;
    counts.into_iter().find(|(_, n)| *n == best).map(|(c, _)| c)
}
