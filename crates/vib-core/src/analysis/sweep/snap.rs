//! Exact crossing values from symbolic conditions. The linearisation
//! M q'' + C q' + K q = 0 has M, C, K symbolic in the position and the
//! parameters, and each change of §3.3 happens where one expression of them
//! vanishes:
//! - one coordinate: the stability label where K = 0 (divergence) or C = 0
//!   (the damping changes sign); the damping class where C² − 4MK = 0
//!   (critical damping) or C = 0;
//! - two or three coordinates, the stability label: where a leading
//!   principal minor of K vanishes (an eigenvalue through 0); for two, also
//!   where the characteristic polynomial a0 λ⁴ + a1 λ³ + a2 λ² + a3 λ + a4
//!   has a root pair on the imaginary axis: Hurwitz's a1 a2 a3 − a0 a3² −
//!   a1² a4 = 0 (flutter of a damped system), a2² − 4 a0 a4 = 0 (two pairs
//!   colliding, an undamped gyroscopic system), or a1 = 0.
//!
//! A condition is used when it changes sign between the two sweep values;
//! its root is solved together with the equilibrium conditions R(q, p) = 0
//! (or alone in p where the branch does not move, as at a pitchfork, where
//! R's Jacobian is singular) by Newton's method on the symbolic derivatives, to machine precision
//! (`c = 0` comes out as 0, `c = 2*sqrt(k*m)` as that number), and kept
//! only if it lies between the sweep values and within 1e-3 of their
//! distance from the bisected value. Where a constant `let` depends on the
//! swept parameter, the lets are substituted by their formulas first (the
//! derived store otherwise holds each let's value at one end, not its
//! dependence on the parameter).

use super::check_at;
use super::{Context, TransitionKind};
use crate::analysis::driver::leading_minors;
use crate::mechanics::derive;
use crate::symbolic::{Id, Store, SymId, Tape};

/// Most Newton steps.
const MAX_NEWTON_STEPS: usize = 60;

/// A root is kept within this fraction of the sweep step from the bisected
/// value (the labels' tolerances of §3.3 move the bisected value a little).
const REACH: f64 = 1e-3;

/// Where the bisection ended: the two sweep values (written) with the
/// branch's positions there, and the final bisected bracket with its.
pub(crate) struct Ends<'a> {
    pub(crate) sweep: [f64; 2],
    pub(crate) sweep_positions: [&'a [f64]; 2],
    pub(crate) bisected: [f64; 2],
    pub(crate) bisected_positions: [&'a [f64]; 2],
}

/// A crossing solved exactly.
pub(crate) struct Found {
    /// The parameter, in SI.
    pub(crate) si: f64,
    /// The equilibrium's position there.
    pub(crate) position: Vec<f64>,
    /// The condition, as printed (`c^2 - 4*m*k = 0`, `det K = 0`).
    pub(crate) condition: String,
}

/// The candidate conditions for a change of `kind` with `n` coordinates.
pub(crate) fn candidates(
    store: &mut Store,
    kind: TransitionKind,
    n: usize,
    [m, c, k]: [&[Id]; 3],
) -> Vec<(&'static str, Id)> {
    let at = |matrix: &[Id], i: usize, j: usize| matrix.get(i * n + j).copied();
    let mut out = Vec::new();
    let (Some(m11), Some(c11), Some(k11)) = (at(m, 0, 0), at(c, 0, 0), at(k, 0, 0)) else {
        return out;
    };
    match (kind, n) {
        (TransitionKind::Stability, 1) => {
            out.push(("K = 0", k11));
            out.push(("C = 0", c11));
        }
        (TransitionKind::Damping, 1) => {
            let c2 = store.powi(c11, 2);
            let four = store.int(4);
            let mk = store.mul(&[four, m11, k11]);
            out.push(("C^2 = 4*M*K", store.sub(c2, mk)));
            out.push(("C = 0", c11));
        }
        // A mode's ζ through 0 is an eigenvalue pair through the imaginary
        // axis: the same conditions as the stability label's.
        (_, 2 | 3) => {
            let minors = leading_minors(store, k, n);
            let names = ["K11 = 0", "the 2×2 leading minor of K = 0", "det K = 0"];
            let last = minors.len().saturating_sub(1);
            for (index, minor) in minors.into_iter().enumerate() {
                let name = if index == last {
                    "det K = 0"
                } else {
                    names[index]
                };
                out.push((name, minor));
            }
            if n == 2 {
                out.extend(two_coordinate_conditions(store, [m, c, k]));
            }
        }
        _ => {}
    }
    out
}

/// For two coordinates: the coefficients of det(M λ² + C λ + K) and the
/// conditions for roots on the imaginary axis.
fn two_coordinate_conditions(store: &mut Store, [m, c, k]: [&[Id]; 3]) -> Vec<(&'static str, Id)> {
    let e = |a: &[Id], i: usize| a[i];
    // a[0] a[3] − a[1] a[2] summed over the pairs of matrices giving λ^p.
    let cross = |store: &mut Store, x: &[Id], y: &[Id]| {
        let p = store.mul2(e(x, 0), e(y, 3));
        let q = store.mul2(e(x, 1), e(y, 2));
        store.sub(p, q)
    };
    let a0 = cross(store, m, m);
    let mc = cross(store, m, c);
    let cm = cross(store, c, m);
    let a1 = store.add(&[mc, cm]);
    let mk = cross(store, m, k);
    let cc = cross(store, c, c);
    let km = cross(store, k, m);
    let a2 = store.add(&[mk, cc, km]);
    let ck = cross(store, c, k);
    let kc = cross(store, k, c);
    let a3 = store.add(&[ck, kc]);
    let a4 = cross(store, k, k);
    let hurwitz = {
        let t1 = store.mul(&[a1, a2, a3]);
        let a3_2 = store.powi(a3, 2);
        let t2 = store.mul2(a0, a3_2);
        let a1_2 = store.powi(a1, 2);
        let t3 = store.mul2(a1_2, a4);
        let sum = store.sub(t1, t2);
        store.sub(sum, t3)
    };
    let collision = {
        let a2_2 = store.powi(a2, 2);
        let four = store.int(4);
        let product = store.mul(&[four, a0, a4]);
        store.sub(a2_2, product)
    };
    vec![
        ("a1*a2*a3 = a0*a3^2 + a1^2*a4 (Hurwitz)", hurwitz),
        ("a2^2 = 4*a0*a4 (root pairs meet)", collision),
        ("a1 = 0", a1),
    ]
}

/// The exact crossing near the bisected one, or `None` where no symbolic
/// condition decides it.
pub(crate) fn exact(context: &Context, kind: TransitionKind, ends: &Ends) -> Option<Found> {
    let [lo, hi] = ends.sweep;
    let [b_lo, b_hi] = ends.bisected;
    let (source, overrides, parameter) = (context.source, context.overrides, context.parameter);
    let low = check_at(source, overrides, parameter, lo).ok()?;
    let high = check_at(source, overrides, parameter, hi).ok()?;
    let n = low.coords.len();
    if !(1..=3).contains(&n) {
        return None;
    }
    let lets_move = low
        .lets
        .iter()
        .zip(&high.lets)
        .any(|(a, b)| a.constant && a.value != b.value);
    let mut low = low;
    if lets_move {
        // Derived as coordinate-dependent lets are: substituted where used.
        for item in &mut low.lets {
            item.constant = false;
        }
    }
    let index = low.params.iter().position(|p| p.name == parameter.name)?;
    let (p_lo, p_hi) = (low.params.get(index)?.value, high.params.get(index)?.value);
    let mid = |a: &[f64], b: &[f64]| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| (x + y) / 2.0).collect()
    };
    let start_q = mid(ends.bisected_positions[0], ends.bisected_positions[1]);
    let start_p = (b_lo + (b_hi - b_lo) / 2.0) * context.scale;
    let reach = REACH * (p_hi - p_lo).abs() + ((b_hi - b_lo) * context.scale).abs();
    let mut derived = derive(&low).ok()?;
    let lin = derived.linearize();
    let p = *derived.params.get(index)?;
    let q: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
    if q.len() != n
        || lin.residual.len() != n
        || [&lin.mass, &lin.damping, &lin.stiffness]
            .iter()
            .any(|matrix| matrix.len() != n * n)
    {
        return None;
    }
    let store = &mut derived.store;
    let list = candidates(store, kind, n, [&lin.mass, &lin.damping, &lin.stiffness]);
    let problem = Problem {
        residual: &lin.residual,
        q: &q,
        p,
        sweep: (
            [ends.sweep_positions[0], ends.sweep_positions[1]],
            [p_lo, p_hi],
        ),
        start: (&start_q, start_p),
        reach,
    };
    for (name, f) in list {
        let Some((p_root, q_root)) = problem.solve(store, f) else {
            continue;
        };
        let condition = condition_text(store, f, &q, name);
        return Some(Found {
            si: p_root,
            position: q_root,
            condition,
        });
    }
    None
}

/// How a condition is printed: its name for several coordinates or where
/// it depends on the position, else `EXPR = 0` simplified and expanded.
pub(crate) fn condition_text(store: &mut Store, f: Id, q: &[SymId], name: &str) -> String {
    let depends_on_position = q.iter().any(|&s| store.depends_on(f, s));
    if depends_on_position || q.len() > 1 {
        name.to_string()
    } else {
        let simplified = store.simplify(f);
        let expanded = store.expand(simplified);
        let expanded = store.simplify(expanded);
        format!("{} = 0", store.text(expanded))
    }
}

/// R(q, p) = 0 and one condition f(q, p) = 0, to be solved near a start.
struct Problem<'a> {
    residual: &'a [Id],
    q: &'a [SymId],
    p: SymId,
    /// The branch's positions and the parameter (SI) at the two sweep values.
    sweep: ([&'a [f64]; 2], [f64; 2]),
    start: (&'a [f64], f64),
    reach: f64,
}

impl Problem<'_> {
    /// Newton's method on [R; f] in (q, p) from the start where f changes
    /// sign between the sweep values; the root must lie between them,
    /// within `reach` of the start, and near the branch. Returns (p, q).
    fn solve(&self, store: &mut Store, f: Id) -> Option<(f64, Vec<f64>)> {
        let n = self.q.len();
        let mut unknowns: Vec<SymId> = self.q.to_vec();
        unknowns.push(self.p);
        let mut equations: Vec<Id> = self.residual.to_vec();
        equations.push(f);
        // Outputs: each equation, then its row of derivatives.
        let mut outputs = Vec::with_capacity((n + 1) * (n + 2));
        for &e in &equations {
            outputs.push(e);
            for &u in &unknowns {
                let d = store.diff(e, u);
                outputs.push(d);
            }
        }
        let tape = Tape::compile(store, &outputs, &unknowns).ok()?;
        let mut scratch = tape.scratch();
        let mut out = vec![0.0; outputs.len()];
        let width = n + 2;
        let mut eval = |x: &[f64]| {
            tape.eval(x, &mut scratch, &mut out);
            out.clone()
        };
        let ([q_lo, q_hi], [p_lo, p_hi]) = self.sweep;
        let point = |q: &[f64], p: f64| {
            q.iter()
                .copied()
                .chain(std::iter::once(p))
                .collect::<Vec<f64>>()
        };
        let f_lo = *eval(&point(q_lo, p_lo)).get(n * width)?;
        let f_hi = *eval(&point(q_hi, p_hi)).get(n * width)?;
        if (f_lo * f_hi).partial_cmp(&0.0) != Some(std::cmp::Ordering::Less) && f_lo * f_hi != 0.0 {
            return None;
        }
        // A branch that stays put: q is fixed, solve f in p alone.
        let fixed = q_lo == q_hi;
        let mut x = if fixed {
            point(q_lo, self.start.1)
        } else {
            point(self.start.0, self.start.1)
        };
        for _ in 0..MAX_NEWTON_STEPS {
            let values = eval(&x);
            if fixed {
                let (fv, f_p) = (*values.get(n * width)?, *values.get(n * width + n + 1)?);
                if f_p == 0.0 || !f_p.is_finite() {
                    return None;
                }
                let dp = -fv / f_p;
                *x.get_mut(n)? += dp;
                if dp == 0.0 || !x.get(n)?.is_finite() {
                    break;
                }
                continue;
            }
            let mut a = Vec::with_capacity(n + 1);
            let mut b = Vec::with_capacity(n + 1);
            for row in 0..=n {
                let base = row * width;
                b.push(-*values.get(base)?);
                a.push(values.get(base + 1..base + width)?.to_vec());
            }
            let step = solve_linear(a, b)?;
            let mut moved = false;
            for (xi, di) in x.iter_mut().zip(&step) {
                if *di != 0.0 {
                    moved = true;
                }
                *xi += di;
            }
            if x.iter().any(|v| !v.is_finite()) {
                return None;
            }
            if !moved {
                break;
            }
        }
        let values = eval(&x);
        if values.iter().step_by(width).any(|v| !v.is_finite()) {
            return None;
        }
        let pv = *x.get(n)?;
        let inside = pv >= p_lo.min(p_hi) && pv <= p_lo.max(p_hi);
        let close = (pv - self.start.1).abs() <= self.reach;
        let near = x
            .iter()
            .zip(self.start.0)
            .zip(q_lo.iter().zip(q_hi))
            .all(|((v, s), (a, b))| (v - s).abs() <= 1e-6 * (1.0 + s.abs()) + (a - b).abs());
        x.truncate(n);
        (inside && close && near).then_some((pv, x))
    }
}

/// Solves a x = b by elimination with partial pivoting; a zero multiplier
/// skips its row update, so an uncoupled equation's step stays exact.
pub(crate) fn solve_linear(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| {
            let x = a.get(i).and_then(|r| r.get(col)).map_or(0.0, |v| v.abs());
            let y = a.get(j).and_then(|r| r.get(col)).map_or(0.0, |v| v.abs());
            x.total_cmp(&y)
        })?;
        a.swap(col, pivot);
        b.swap(col, pivot);
        let diagonal = *a.get(col)?.get(col)?;
        if diagonal == 0.0 || !diagonal.is_finite() {
            return None;
        }
        let pivot_row = a.get(col)?.clone();
        let pivot_b = *b.get(col)?;
        for row in (col + 1)..n {
            let factor = *a.get(row)?.get(col)? / diagonal;
            if factor == 0.0 {
                continue;
            }
            if let Some(r) = a.get_mut(row) {
                for (v, p) in r.iter_mut().zip(&pivot_row).skip(col) {
                    *v -= factor * p;
                }
            }
            if let Some(v) = b.get_mut(row) {
                *v -= factor * pivot_b;
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let r = a.get(row)?;
        let mut sum = *b.get(row)?;
        for col in (row + 1)..n {
            let coefficient = *r.get(col)?;
            if coefficient != 0.0 {
                sum -= coefficient * x.get(col)?;
            }
        }
        *x.get_mut(row)? = sum / r.get(row)?;
    }
    Some(x)
}
