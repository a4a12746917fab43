//! The boundary points of a map: on every grid edge whose two ends have
//! different labels, the crossing is bisected in the edge's parameter (the
//! equilibrium followed from the side already known) to
//! [`MAP_BISECTION_TOLERANCE`] relative, then snapped to the root of a
//! symbolic condition where one changes sign along the edge: the
//! conditions of `vib sweep` ([`crate::analysis::sweep::snap`]: K = 0 and
//! C = 0 for one coordinate; the leading minors of K and, for two, the
//! Hurwitz determinant, the collision of root pairs and a1 = 0), compiled
//! once for the whole map with both parameters as inputs and solved by
//! Newton's method together with the equilibrium conditions. Else the
//! point is snapped to 0 where 0 lies in the final bracket (a damping
//! parameter's own boundary), else it is the bisected midpoint. On a
//! periodic one-coordinate model's edge whose transition margins differ in
//! sign, the crossing is the margin's root instead: the transition curve
//! |tr Φ(T)| = 1 + det Φ(T) itself ([`super::floquet`]).

use rayon::prelude::*;

use super::floquet::{FloquetPoint, FloquetStudy};
use super::{Grid, MAP_BISECTION_TOLERANCE, MapWorkspace};
use crate::analysis::floquet::Resonance;
use crate::analysis::study::PointLabel;
use crate::analysis::sweep::TransitionKind;
use crate::analysis::sweep::snap::{candidates, condition_text, solve_linear};
use crate::symbolic::{Id, SymId, Tape};

/// Most bisection steps on one edge.
const MAX_EDGE_BISECTIONS: usize = 80;

/// Most Newton steps of a snap.
const MAX_SNAP_STEPS: usize = 60;

/// A label met inside an edge, other than its ends', is a third region
/// only where the bracket is still wider than this (relative).
const THIRD_LABEL_WIDTH: f64 = 1e-4;

/// A root is kept within this fraction of the edge from the bisected value.
const REACH: f64 = 1e-3;

/// How a boundary point's value was obtained.
#[derive(Debug, Clone, PartialEq)]
pub enum PointSnap {
    /// The root of the named symbolic condition.
    Exact(String),
    /// 0 lies in the final bracket.
    Zero,
    /// A grid point lies on the boundary (its label is the boundary's own).
    Node,
    /// The bisected midpoint, within `relative` of the crossing (relative
    /// to the value).
    Bisected {
        /// Half the final bracket over the larger end's magnitude.
        relative: f64,
    },
}

/// One grid edge: from (i, j) to (i + 1, j) (`along` 0) or (i, j + 1) (1);
/// `along` [`NODE`] is the grid point (i, j) itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// Index of A at the first end.
    pub i: usize,
    /// Index of B at the first end.
    pub j: usize,
    /// Which parameter changes along the edge (0: A, 1: B).
    pub along: usize,
}

/// A boundary crossing on one grid edge.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryPoint {
    /// The edge.
    pub edge: Edge,
    /// The label at the edge's first end.
    pub first: PointLabel,
    /// The label beyond the crossing (at the edge's second end, or a third
    /// label met by the bisection in between).
    pub second: PointLabel,
    /// A at the crossing (SI).
    pub a: f64,
    /// B at the crossing (SI).
    pub b: f64,
    /// How the value was obtained.
    pub snap: PointSnap,
    /// For a periodic model: the resonance on the unstable side.
    pub resonance: Option<Resonance>,
}

/// A symbolic condition compiled for the map: rows [R_1…R_n, f], each its
/// value, its derivatives in q_1…q_n, then in A and B.
struct Condition {
    name: String,
    tape: Tape,
}

/// The conditions of the map's model, compiled once.
struct Conditions {
    list: Vec<Condition>,
    n: usize,
}

impl Conditions {
    fn new(grid: &Grid) -> Conditions {
        let study = grid.study;
        let n = study.coordinates();
        let empty = Conditions {
            list: Vec::new(),
            n,
        };
        // A periodic model's conditions are Floquet's, not those of the
        // time-free part.
        if !(1..=3).contains(&n)
            || study.model().lets.iter().any(|l| l.constant)
            || grid.floquet.is_some()
        {
            return empty;
        }
        let derived = study.derived();
        let lin = study.linearization();
        if lin.residual.len() != n
            || [&lin.mass, &lin.damping, &lin.stiffness]
                .iter()
                .any(|m| m.len() != n * n)
        {
            return empty;
        }
        let mut store = derived.store.clone();
        let q: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        let (Some(&pa), Some(&pb)) = (
            derived.params.get(grid.axes[0].index),
            derived.params.get(grid.axes[1].index),
        ) else {
            return empty;
        };
        let mut inputs = q.clone();
        inputs.extend_from_slice(study.symbols());
        let mut unknowns = q.clone();
        unknowns.push(pa);
        unknowns.push(pb);
        let found = candidates(
            &mut store,
            TransitionKind::Stability,
            n,
            [&lin.mass, &lin.damping, &lin.stiffness],
        );
        let mut list = Vec::new();
        for (name, f) in found {
            let mut outputs: Vec<Id> = Vec::with_capacity((n + 1) * (n + 3));
            for &e in lin.residual.iter().chain(std::iter::once(&f)) {
                outputs.push(e);
                for &u in &unknowns {
                    let d = store.diff(e, u);
                    outputs.push(d);
                }
            }
            let Ok(tape) = Tape::compile(&store, &outputs, &inputs) else {
                continue;
            };
            let name = condition_text(&mut store, f, &q, name);
            list.push(Condition { name, tape });
        }
        Conditions { list, n }
    }
}

/// A crossing's bracket after bisection.
struct Bisected {
    lo: f64,
    hi: f64,
    lo_position: Vec<f64>,
    hi_position: Vec<f64>,
    second: PointLabel,
}

/// Every edge with different labels at its ends, A-edges first, each in
/// grid order.
fn edges(labels: &[Vec<PointLabel>]) -> Vec<Edge> {
    let mut out = Vec::new();
    let rows = labels.len();
    for i in 0..rows {
        let Some(row) = labels.get(i) else { continue };
        for j in 0..row.len() {
            let here = row.get(j);
            if let Some(next) = labels.get(i + 1).and_then(|r| r.get(j))
                && Some(next) != here
            {
                out.push(Edge { i, j, along: 0 });
            }
            if let Some(next) = row.get(j + 1)
                && Some(next) != here
            {
                out.push(Edge { i, j, along: 1 });
            }
        }
    }
    out
}

/// Locates the crossing on every edge whose ends differ (in parallel; the
/// result in edge order).
pub(crate) fn locate(
    grid: &Grid,
    labels: &[Vec<PointLabel>],
    positions: &[Vec<Option<Vec<f64>>>],
    floquet: &[Vec<Option<FloquetPoint>>],
) -> Vec<BoundaryPoint> {
    let conditions = Conditions::new(grid);
    let nodes = boundary_nodes(labels);
    let on_node = |edge: &Edge| {
        let (i2, j2) = match edge.along {
            0 => (edge.i + 1, edge.j),
            _ => (edge.i, edge.j + 1),
        };
        nodes
            .iter()
            .any(|n| (n.i, n.j) == (edge.i, edge.j) || (n.i, n.j) == (i2, j2))
    };
    let crossings: Vec<Edge> = edges(labels).into_iter().filter(|e| !on_node(e)).collect();
    let mut points: Vec<BoundaryPoint> = crossings
        .par_iter()
        .map_init(
            || grid.workspace(),
            |ws, &edge| refine(grid, &conditions, ws, labels, positions, floquet, edge),
        )
        .flatten()
        .collect();
    for node in nodes {
        let (Some(&a), Some(&b)) = (
            grid.axes[0].values.get(node.i),
            grid.axes[1].values.get(node.j),
        ) else {
            continue;
        };
        points.push(BoundaryPoint {
            edge: Edge {
                i: node.i,
                j: node.j,
                along: NODE,
            },
            first: node.stable_side,
            second: node.unstable_side,
            a,
            b,
            snap: PointSnap::Node,
            // The node's own label is between: the resonance is its
            // unstable neighbour's.
            resonance: [(1, 0), (0, 1), (-1, 0), (0, -1)]
                .iter()
                .find_map(|&(di, dj)| {
                    let i = node.i.checked_add_signed(di)?;
                    let j = node.j.checked_add_signed(dj)?;
                    resonance_at(floquet, i, j)
                }),
        });
    }
    points
}

/// `Edge::along` of a boundary point at a grid node.
pub const NODE: usize = 2;

/// A grid point on a boundary: its label is held by none of its four
/// neighbours and lies between two of theirs (`stable` exactly where
/// `asymptotically_stable` meets `unstable_flutter`, `undetermined` where
/// K is singular between stable and divergent).
struct BoundaryNode {
    i: usize,
    j: usize,
    stable_side: PointLabel,
    unstable_side: PointLabel,
}

fn boundary_nodes(labels: &[Vec<PointLabel>]) -> Vec<BoundaryNode> {
    let at = |i: usize, j: usize| labels.get(i).and_then(|r| r.get(j)).copied();
    let mut out = Vec::new();
    for (i, row) in labels.iter().enumerate() {
        for (j, &here) in row.iter().enumerate() {
            let around: Vec<PointLabel> = [
                i.checked_sub(1).and_then(|i| at(i, j)),
                at(i + 1, j),
                j.checked_sub(1).and_then(|j| at(i, j)),
                at(i, j + 1),
            ]
            .into_iter()
            .flatten()
            .collect();
            if around.is_empty() || around.contains(&here) {
                continue;
            }
            let low = around.iter().copied().min_by_key(PointLabel::rank);
            let high = around.iter().copied().max_by_key(PointLabel::rank);
            if let (Some(low), Some(high)) = (low, high)
                && low.rank() < here.rank()
                && here.rank() < high.rank()
            {
                out.push(BoundaryNode {
                    i,
                    j,
                    stable_side: low,
                    unstable_side: high,
                });
            }
        }
    }
    out
}

/// The two ends of an edge: (A, B) in SI.
fn ends(grid: &Grid, edge: Edge) -> Option<[(f64, f64); 2]> {
    let a = |i: usize| grid.axes[0].values.get(i).copied();
    let b = |j: usize| grid.axes[1].values.get(j).copied();
    let first = (a(edge.i)?, b(edge.j)?);
    let second = match edge.along {
        0 => (a(edge.i + 1)?, b(edge.j)?),
        _ => (a(edge.i)?, b(edge.j + 1)?),
    };
    Some([first, second])
}

/// The resonance of the grid point (i, j), if it is parametric.
fn resonance_at(floquet: &[Vec<Option<FloquetPoint>>], i: usize, j: usize) -> Option<Resonance> {
    floquet.get(i)?.get(j).copied().flatten()?.resonance
}

fn refine(
    grid: &Grid,
    conditions: &Conditions,
    ws: &mut MapWorkspace,
    labels: &[Vec<PointLabel>],
    positions: &[Vec<Option<Vec<f64>>>],
    floquet: &[Vec<Option<FloquetPoint>>],
    edge: Edge,
) -> Option<BoundaryPoint> {
    let [start, end] = ends(grid, edge)?;
    let (i2, j2) = match edge.along {
        0 => (edge.i + 1, edge.j),
        _ => (edge.i, edge.j + 1),
    };
    let first = *labels.get(edge.i)?.get(edge.j)?;
    let last = *labels.get(i2)?.get(j2)?;
    let p0 = positions.get(edge.i)?.get(edge.j)?.clone();
    let p1 = positions.get(i2)?.get(j2)?.clone();
    let at = |s: f64| match edge.along {
        0 => (s, start.1),
        _ => (start.0, s),
    };
    let (s0, s1) = match edge.along {
        0 => (start.0, end.0),
        _ => (start.1, end.1),
    };
    let resonance = resonance_at(floquet, i2, j2).or(resonance_at(floquet, edge.i, edge.j));
    let end_margin = |i: usize, j: usize| {
        let f = floquet.get(i).and_then(|r| r.get(j)).copied().flatten()?;
        Some((f.margin?, f.determinant))
    };
    let margins = [end_margin(edge.i, edge.j), end_margin(i2, j2)];
    if let ([Some(f0), Some(f1)], Some(q0)) = (margins, &p0) {
        let mut from = q0.clone();
        let margin = |s: f64| -> Option<(f64, f64)> {
            let (a, b) = at(s);
            let cell = grid.point(ws, a, b, &from);
            let f = cell.floquet?;
            from = cell.position?;
            Some((f.margin?, f.determinant))
        };
        if let Some((value, condition)) = FloquetStudy::crossing([s0, s1], [f0, f1], margin) {
            let (a, bv) = at(value);
            return Some(BoundaryPoint {
                edge,
                first,
                second: last,
                a: clean_zero(a),
                b: clean_zero(bv),
                snap: PointSnap::Exact(condition.to_string()),
                resonance,
            });
        }
    }
    let n = grid.study.coordinates();
    let fallback = vec![0.0; n];
    let mut b = Bisected {
        lo: s0,
        hi: s1,
        lo_position: p0.clone().unwrap_or_else(|| fallback.clone()),
        hi_position: p1.clone().unwrap_or(fallback),
        second: last,
    };
    // One bisection step; false once the bracket is final (the fine
    // tolerance, the midpoint on the boundary, or the step budget).
    let mut steps = 0;
    let mut bisect = |b: &mut Bisected| -> bool {
        steps += 1;
        let size = b.lo.abs().max(b.hi.abs());
        if steps > MAX_EDGE_BISECTIONS || (b.hi - b.lo).abs() <= MAP_BISECTION_TOLERANCE * size {
            return false;
        }
        let mid = b.lo + (b.hi - b.lo) / 2.0;
        if mid == b.lo || mid == b.hi {
            return false;
        }
        let (ma, mb) = at(mid);
        let cell = grid.point(ws, ma, mb, &b.lo_position);
        let (q, label) = (cell.position, cell.label);
        let (low, high) = (first.rank().min(last.rank()), first.rank().max(last.rank()));
        if label != first && label != last && low < label.rank() && label.rank() < high {
            // The midpoint is on the boundary itself (`stable` exactly
            // between `asymptotically_stable` and `unstable_flutter`).
            b.lo = mid;
            b.hi = mid;
            if let Some(q) = q {
                b.lo_position = q.clone();
                b.hi_position = q;
            }
            return false;
        }
        if label == first {
            b.lo = mid;
            if let Some(q) = q {
                b.lo_position = q;
            }
        } else {
            b.hi = mid;
            // A third label counts only where it holds over more than the
            // labels' own tolerance band at the crossing (there `stable`
            // separates `asymptotically_stable` from `unstable_flutter`).
            if label != last && (b.hi - b.lo).abs() > THIRD_LABEL_WIDTH * size {
                b.second = label;
            }
            if let Some(q) = q {
                b.hi_position = q;
            }
        }
        true
    };
    // First to the width at which the decisions below are already made (a
    // crossing at 0, a snap's start): the rest of the bisection only where
    // they are not.
    let edge_width = (s1 - s0).abs();
    let zero_band = THIRD_LABEL_WIDTH * edge_width;
    let mut more = true;
    while more && (b.hi - b.lo).abs() > zero_band {
        more = bisect(&mut b);
    }
    // A crossing at 0 (a damping parameter's own boundary) within the
    // labels' tolerance band of it is at 0.
    let edge_holds_zero = s0.min(s1) <= 0.0 && s0.max(s1) >= 0.0;
    let zero_inside = |b: &Bisected| {
        edge_holds_zero && b.lo.abs().min(b.hi.abs()) <= THIRD_LABEL_WIDTH * edge_width
    };
    // The final bracket lies inside this one: where it holds 0, or lies
    // farther than the band from 0, the zero test's answer is known now.
    let (lo, hi) = (b.lo.min(b.hi), b.lo.max(b.hi));
    let zero_known =
        !edge_holds_zero || (lo <= 0.0 && hi >= 0.0) || lo > zero_band || hi < -zero_band;
    let mut exact = None;
    if zero_known
        && !zero_inside(&b)
        && let (Some(q0), Some(q1)) = (&p0, &p1)
    {
        exact = snap(grid, conditions, edge, [s0, s1], [q0, q1], &b);
    }
    if exact.is_none() && !(zero_known && zero_inside(&b)) {
        while more {
            more = bisect(&mut b);
        }
        if !zero_inside(&b)
            && let (Some(q0), Some(q1)) = (&p0, &p1)
        {
            exact = snap(grid, conditions, edge, [s0, s1], [q0, q1], &b);
        }
    }
    let zero_inside = zero_inside(&b);
    let mid = b.lo + (b.hi - b.lo) / 2.0;
    let (value, snapped) = match exact {
        Some((value, name)) => (value, PointSnap::Exact(name)),
        None if zero_inside => (0.0, PointSnap::Zero),
        None => {
            let size = b.lo.abs().max(b.hi.abs());
            let relative = if size > 0.0 {
                ((b.hi - b.lo) / 2.0).abs() / size
            } else {
                0.0
            };
            (mid, PointSnap::Bisected { relative })
        }
    };
    let (a, bv) = at(value);
    Some(BoundaryPoint {
        edge,
        first,
        second: b.second,
        a: clean_zero(a),
        b: clean_zero(bv),
        snap: snapped,
        resonance,
    })
}

/// The root of the first condition that changes sign along the edge and
/// lies next to the bisected crossing: (value, condition).
fn snap(
    grid: &Grid,
    conditions: &Conditions,
    edge: Edge,
    [s0, s1]: [f64; 2],
    [q0, q1]: [&Vec<f64>; 2],
    b: &Bisected,
) -> Option<(f64, String)> {
    let n = conditions.n;
    let width = n + 3;
    let (fixed_a, fixed_b) = ends(grid, edge)?[0];
    let mid_q: Vec<f64> = b
        .lo_position
        .iter()
        .zip(&b.hi_position)
        .map(|(x, y)| (x + y) / 2.0)
        .collect();
    let start_p = b.lo + (b.hi - b.lo) / 2.0;
    let reach = REACH * (s1 - s0).abs() + (b.hi - b.lo).abs();
    let column = n + 1 + edge.along;
    for condition in &conditions.list {
        let mut scratch = condition.tape.scratch();
        let mut out = vec![0.0; condition.tape.outputs()];
        let mut eval = |q: &[f64], p: f64| -> Vec<f64> {
            let (a, bv) = match edge.along {
                0 => (p, fixed_b),
                _ => (fixed_a, p),
            };
            let set = grid.set(a, bv);
            let mut inputs = q.to_vec();
            inputs.extend_from_slice(&set.0);
            condition.tape.eval(&inputs, &mut scratch, &mut out);
            out.clone()
        };
        let f0 = *eval(q0, s0).get(n * width)?;
        let f1 = *eval(q1, s1).get(n * width)?;
        if f0 * f1 > 0.0 || !(f0 * f1).is_finite() {
            continue;
        }
        let fixed = q0 == q1;
        let mut q = if fixed { q0.clone() } else { mid_q.clone() };
        let mut p = start_p;
        let mut failed = false;
        for _ in 0..MAX_SNAP_STEPS {
            let values = eval(&q, p);
            if fixed {
                let (Some(&fv), Some(&fp)) =
                    (values.get(n * width), values.get(n * width + column))
                else {
                    failed = true;
                    break;
                };
                if fp == 0.0 || !fp.is_finite() {
                    failed = true;
                    break;
                }
                let dp = -fv / fp;
                p += dp;
                if dp == 0.0 || !p.is_finite() {
                    break;
                }
                continue;
            }
            let mut a = Vec::with_capacity(n + 1);
            let mut rhs = Vec::with_capacity(n + 1);
            for row in 0..=n {
                let base = row * width;
                let (Some(&value), Some(dq), Some(&dp)) = (
                    values.get(base),
                    values.get(base + 1..base + 1 + n),
                    values.get(base + column),
                ) else {
                    failed = true;
                    break;
                };
                rhs.push(-value);
                let mut r = dq.to_vec();
                r.push(dp);
                a.push(r);
            }
            if failed {
                break;
            }
            let Some(step) = solve_linear(a, rhs) else {
                failed = true;
                break;
            };
            let mut moved = false;
            for (x, d) in q.iter_mut().zip(&step) {
                if *d != 0.0 {
                    moved = true;
                }
                *x += d;
            }
            if let Some(dp) = step.get(n) {
                if *dp != 0.0 {
                    moved = true;
                }
                p += dp;
            }
            if !p.is_finite() || q.iter().any(|v| !v.is_finite()) {
                failed = true;
                break;
            }
            if !moved {
                break;
            }
        }
        if failed {
            continue;
        }
        let values = eval(&q, p);
        if values.iter().step_by(width).any(|v| !v.is_finite()) {
            continue;
        }
        let inside = p >= s0.min(s1) && p <= s0.max(s1);
        let close = (p - start_p).abs() <= reach;
        let near = q
            .iter()
            .zip(&mid_q)
            .zip(q0.iter().zip(q1))
            .all(|((v, s), (x, y))| (v - s).abs() <= 1e-6 * (1.0 + s.abs()) + (x - y).abs());
        if inside && close && near {
            return Some((p, condition.name.clone()));
        }
    }
    None
}

/// −0 as 0.
fn clean_zero(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x }
}
