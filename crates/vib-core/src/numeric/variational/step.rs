//! One step of the three-stage Gauss–Legendre collocation (order 6) with
//! its derivative ∂y₁/∂y₀, for the passes of [`super`]. The stage equations
//! are solved by simplified Newton. A step after a converged one starts
//! from that step's collocation polynomial extrapolated over this step, the
//! standard starting guess of implicit Runge–Kutta methods (Hairer &
//! Wanner II, §IV.8), with that step's stage matrix (its factors are left
//! from its derivative): no Jacobian or factorisation of its own. Where
//! that does not converge, the step starts again from zero with the
//! Jacobian at its start. The increment is taken from the stages' last
//! evaluation (a negligible Newton update from the converged stages).
//!
//! A state's trailing constant entries ([`JacobianSystem::constant_entries`])
//! whose f and rows of J are exactly 0 have zero stages and identity rows
//! in the step's derivative: the stage systems leave them out.

// Stage and block indices are the tableau's: loops over them read as the formulas.
#![allow(clippy::needless_range_loop)]

use super::{FlowError, JacobianSystem, PassError};
use crate::numeric::dense_lu::DenseLu;

const SQRT15: f64 = 3.872_983_346_207_417;
/// Gauss–Legendre nodes.
const C: [f64; 3] = [0.5 - SQRT15 / 10.0, 0.5, 0.5 + SQRT15 / 10.0];
/// Gauss–Legendre weights.
const B: [f64; 3] = [5.0 / 18.0, 4.0 / 9.0, 5.0 / 18.0];
/// Gauss–Legendre coefficients.
const A: [[f64; 3]; 3] = [
    [
        5.0 / 36.0,
        2.0 / 9.0 - SQRT15 / 15.0,
        5.0 / 36.0 - SQRT15 / 30.0,
    ],
    [
        5.0 / 36.0 + SQRT15 / 24.0,
        2.0 / 9.0,
        5.0 / 36.0 - SQRT15 / 24.0,
    ],
    [
        5.0 / 36.0 + SQRT15 / 30.0,
        2.0 / 9.0 + SQRT15 / 15.0,
        5.0 / 36.0,
    ],
];
/// The previous step's collocation polynomial extrapolated to this step's
/// stages: Z_i ≈ Σ_j E_ij Z_j^prev with E_ij = ℓ_j(1 + c_i) − ℓ_j(1), ℓ_j the
/// Lagrange basis on the nodes 0, c_1, c_2, c_3 (u(0) = 0 at the step's start).
const EXTRAPOLATION: [[f64; 3]; 3] = extrapolation();
/// Newton iterations of one step's stage equations.
const MAX_NEWTON: usize = 40;

const fn extrapolation() -> [[f64; 3]; 3] {
    let mut e = [[0.0; 3]; 3];
    let mut i = 0;
    while i < 3 {
        let mut j = 0;
        while j < 3 {
            e[i][j] = lagrange(j, 1.0 + C[i]) - lagrange(j, 1.0);
            j += 1;
        }
        i += 1;
    }
    e
}

/// ℓ_j(s) on the nodes 0, c_1, c_2, c_3 (1 at c_j, 0 at the others).
const fn lagrange(j: usize, s: f64) -> f64 {
    let mut value = s / C[j];
    let mut m = 0;
    while m < 3 {
        if m != j {
            value *= (s - C[m]) / (C[j] - C[m]);
        }
        m += 1;
    }
    value
}

/// Scratch space of the steps of a flow, allocated once per flow; after a
/// step, its increment and derivative.
pub(super) struct Work {
    d: usize,
    /// The trailing constant entries of the state.
    constants: usize,
    /// False once a constant entry's f was not 0 in this pass: the stage
    /// systems then keep every entry.
    compact: bool,
    /// The entries the stage matrix in the factors covers (the first m),
    /// when it is the previous step's and usable for this one.
    factored: Option<usize>,
    /// The system's Jacobian at a step's start, row-major.
    jacobian: Vec<f64>,
    /// The Jacobians at the three stages, row-major.
    stage_jacobians: [Vec<f64>; 3],
    /// The stage matrices without and with the constants (3m × 3m).
    lu_compact: DenseLu,
    lu_full: DenseLu,
    /// The stages (3d), the previous step's, f at the last evaluated
    /// stages and those stages' points.
    z: Vec<f64>,
    previous: Vec<f64>,
    f: Vec<f64>,
    points: Vec<f64>,
    residual: Vec<f64>,
    /// The stages' sensitivities ∂Z_i/∂y (3m × d, column-major).
    right: Vec<f64>,
    /// The step's increment of y.
    pub(super) increment: Vec<f64>,
    /// The step's derivative ∂y₁/∂y₀, row-major.
    pub(super) derivative: Vec<f64>,
}

impl Work {
    pub(super) fn new(d: usize, constants: usize) -> Work {
        Work {
            d,
            constants,
            compact: true,
            factored: None,
            jacobian: vec![0.0; d * d],
            stage_jacobians: [vec![0.0; d * d], vec![0.0; d * d], vec![0.0; d * d]],
            lu_compact: DenseLu::new(3 * (d - constants)),
            lu_full: DenseLu::new(3 * d),
            z: vec![0.0; 3 * d],
            previous: vec![0.0; 3 * d],
            f: vec![0.0; 3 * d],
            points: vec![0.0; 3 * d],
            residual: vec![0.0; 3 * d],
            right: vec![0.0; 3 * d * d],
            increment: vec![0.0; d],
            derivative: vec![0.0; d * d],
        }
    }

    /// Forgets the previous step (a pass starts).
    pub(super) fn start_pass(&mut self) {
        self.compact = true;
        self.factored = None;
    }
}

/// The entries the stage systems of `jacobians` cover: all but the
/// constants where their rows are exactly 0 in each, else all.
fn active(work: &Work, jacobians: &[&[f64]]) -> usize {
    let (d, constants) = (work.d, work.constants);
    let zero = |j: &[f64]| j[(d - constants) * d..].iter().all(|&v| v == 0.0);
    if work.compact && constants > 0 && jacobians.iter().all(|j| zero(j)) {
        d - constants
    } else {
        d
    }
}

/// Factors the 3m × 3m matrix with blocks δ_ij I − h a_ij J(i, j) (the
/// first m rows and columns of each d × d row-major J(i, j)).
fn factor_stages<'j>(
    lu: &mut DenseLu,
    d: usize,
    m: usize,
    h: f64,
    jacobian: impl Fn(usize, usize) -> &'j [f64],
) {
    let size = 3 * m;
    let matrix = lu.matrix_mut();
    matrix.fill(0.0);
    for k in 0..size {
        matrix[k + k * size] = 1.0;
    }
    for i in 0..3 {
        for (j, a) in A[i].iter().enumerate() {
            let factor = -h * a;
            let block = jacobian(i, j);
            for c in 0..m {
                let column = &mut matrix[(j * m + c) * size + i * m..][..m];
                for (r, entry) in column.iter_mut().enumerate() {
                    *entry += block[r * d + c] * factor;
                }
            }
        }
    }
    lu.factor();
}

/// One step from (t, y): the increment of y into `work.increment` and the
/// step's derivative into `work.derivative`. `warm`: the previous step of
/// the same pass converged.
pub(super) fn step(
    system: &mut dyn JacobianSystem,
    work: &mut Work,
    t: f64,
    h: f64,
    y: &[f64],
    warm: bool,
) -> Result<(), PassError> {
    let d = work.d;
    let scale = y.iter().fold(1e-300f64, |s, v| s.max(v.abs()));
    let mut converged = false;
    if let (true, Some(m)) = (warm, work.factored) {
        predict(work);
        converged = solve_stages(system, work, t, h, y, scale, m, true)?;
    }
    work.factored = None;
    if !converged {
        system.jacobian(t, y, &mut work.jacobian)?;
        if work.jacobian.iter().any(|v| !v.is_finite()) {
            return Err(PassError::Failed(FlowError::NonFinite { t }));
        }
        // Twice at most: a constant entry found changing keeps every entry.
        loop {
            let m = active(work, &[&work.jacobian]);
            let Work {
                lu_compact,
                lu_full,
                jacobian,
                ..
            } = &mut *work;
            let lu = if m == d { lu_full } else { lu_compact };
            factor_stages(lu, d, m, h, |_, _| jacobian);
            work.z.fill(0.0);
            if solve_stages(system, work, t, h, y, scale, m, false)? {
                break;
            }
            if m == d || work.compact {
                return Err(PassError::Stages);
            }
        }
    }
    work.increment.fill(0.0);
    for (i, b) in B.iter().enumerate() {
        for r in 0..d {
            work.increment[r] += h * b * work.f[i * d + r];
        }
    }
    // The step's derivative: D_i = ∂Z_i/∂y solves
    // D_i − h Σ_j a_ij J_j D_j = h Σ_j a_ij J_j, J_j at the same stages.
    for i in 0..3 {
        let point = &work.points[i * d..(i + 1) * d];
        system.jacobian(t + C[i] * h, point, &mut work.stage_jacobians[i])?;
    }
    let m = {
        let [j0, j1, j2] = &work.stage_jacobians;
        active(work, &[j0, j1, j2])
    };
    let Work {
        lu_compact,
        lu_full,
        stage_jacobians,
        right,
        derivative,
        ..
    } = &mut *work;
    let lu = if m == d { lu_full } else { lu_compact };
    factor_stages(lu, d, m, h, |_, j| &stage_jacobians[j]);
    let rows = 3 * m;
    for i in 0..3 {
        for r in 0..m {
            for c in 0..d {
                let mut sum = 0.0;
                for (j, a) in A[i].iter().enumerate() {
                    sum += stage_jacobians[j][r * d + c] * (h * a);
                }
                right[(i * m + r) + c * rows] = sum;
            }
        }
    }
    if !lu.solve(&mut right[..rows * d], d) {
        return Err(PassError::Stages);
    }
    // ∂y₁/∂y₀ = I + h Σ_i b_i J_i (I + D_i), each product summed in the
    // order of nalgebra's small products; the constants' rows of J_i are 0
    // where m < d.
    derivative.fill(0.0);
    for r in 0..d {
        derivative[r * d + r] = 1.0;
    }
    for (i, b) in B.iter().enumerate() {
        let (stage, factor) = (&stage_jacobians[i], h * b);
        let through = |k: usize, c: usize| {
            let identity = if k == c { 1.0 } else { 0.0 };
            let sensitivity = if k < m {
                right[(i * m + k) + c * rows]
            } else {
                0.0
            };
            identity + sensitivity
        };
        for r in 0..m {
            for c in 0..d {
                let mut p = stage[r * d] * through(0, c);
                for k in 1..d {
                    p += stage[r * d + k] * through(k, c);
                }
                derivative[r * d + c] += p * factor;
            }
        }
    }
    work.factored = Some(m);
    Ok(())
}

/// The start of the stage equations from the previous step's converged
/// stages: its collocation polynomial at 1 + c_i less its end, u(1).
fn predict(work: &mut Work) {
    let d = work.d;
    work.previous.copy_from_slice(&work.z);
    for i in 0..3 {
        for r in 0..d {
            let mut sum = 0.0;
            for (j, e) in EXTRAPOLATION[i].iter().enumerate() {
                sum += e * work.previous[j * d + r];
            }
            work.z[i * d + r] = sum;
        }
    }
}

/// Newton's iteration on the stage equations of the first m entries from
/// `work.z`, with the factors of that size: true when it converged,
/// `work.f` and `work.points` then the last evaluation's (the stages
/// before the last, negligible update). A `warm` start gives up where an
/// update grows.
#[allow(clippy::too_many_arguments)]
fn solve_stages(
    system: &mut dyn JacobianSystem,
    work: &mut Work,
    t: f64,
    h: f64,
    y: &[f64],
    scale: f64,
    m: usize,
    warm: bool,
) -> Result<bool, PassError> {
    let d = work.d;
    let mut previous = f64::INFINITY;
    for _ in 0..MAX_NEWTON {
        if !evaluate_stages(system, work, t, h, y)? {
            return Ok(false);
        }
        if m < d && (0..3).any(|i| work.f[i * d + m..(i + 1) * d].iter().any(|&v| v != 0.0)) {
            // A constant entry that changes: the full systems from here on.
            work.compact = false;
            return Ok(false);
        }
        for i in 0..3 {
            for r in 0..m {
                let mut sum = 0.0;
                for (j, a) in A[i].iter().enumerate() {
                    sum += a * work.f[j * d + r];
                }
                work.residual[i * m + r] = h * sum - work.z[i * d + r];
            }
        }
        let Work {
            residual,
            lu_full,
            lu_compact,
            z,
            ..
        } = &mut *work;
        let delta = &mut residual[..3 * m];
        let lu = if m == d { lu_full } else { lu_compact };
        if !lu.solve(delta, 1) {
            return Ok(false);
        }
        let mut size = 0.0f64;
        for i in 0..3 {
            for r in 0..m {
                let dz = delta[i * m + r];
                z[i * d + r] += dz;
                size = size.max(dz.abs());
            }
        }
        if !size.is_finite() || delta.iter().any(|v| v.is_nan()) {
            return Ok(false);
        }
        if size <= 1e-15 * scale || (size >= previous && size <= 1e-13 * scale) {
            return Ok(true);
        }
        if warm && size > previous {
            return Ok(false);
        }
        previous = size;
    }
    Ok(false)
}

/// f at the three stage points (kept in `work.points`) into `work.f`;
/// false where a value is not finite.
fn evaluate_stages(
    system: &mut dyn JacobianSystem,
    work: &mut Work,
    t: f64,
    h: f64,
    y: &[f64],
) -> Result<bool, PassError> {
    let d = work.d;
    for i in 0..3 {
        let point = &mut work.points[i * d..(i + 1) * d];
        for r in 0..d {
            point[r] = y[r] + work.z[i * d + r];
        }
        let (_, rest) = work.f.split_at_mut(i * d);
        system.rhs(t + C[i] * h, point, &mut rest[..d])?;
    }
    Ok(work.f.iter().all(|v| v.is_finite()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extrapolation_is_exact_for_cubics() {
        // The stages of p (p(0) = 0) at c_j give p(1 + c_i) − p(1).
        for [p1, p2, p3] in [[1.0, 0.0, 0.0], [0.3, -2.0, 0.7], [-1.5, 0.25, 4.0]] {
            let p = |s: f64| s * (p1 + s * (p2 + s * p3));
            for i in 0..3 {
                let predicted: f64 = (0..3).map(|j| EXTRAPOLATION[i][j] * p(C[j])).sum();
                let exact = p(1.0 + C[i]) - p(1.0);
                assert!((predicted - exact).abs() < 1e-13, "{predicted} {exact}");
            }
        }
    }
}
