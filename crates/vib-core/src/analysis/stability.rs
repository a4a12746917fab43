//! Eigenvalues of the state matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]` and the
//! stability label read from them (spec §3.3).

use std::cmp::Ordering;

use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::Serialize;

use super::{AnalysisError, MAX_EIGEN_ITERATIONS, check_matrix, cholesky_lower, symmetric_part};
use super::{MASS_DIAGONAL_TOLERANCE, MASS_PIVOT_TOLERANCE};

/// Parts of λ at most this times max|λ| are rounding noise and set to 0 (§3.3).
const SNAP_TOLERANCE: f64 = 1e-9;
/// The stability tolerance of spec §3.3, relative to max|λ|.
const STABILITY_TOLERANCE: f64 = 1e-9;

/// The stability of an equilibrium, from the state eigenvalues. Serializes
/// as its snake_case label.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// Some real λ > 0.
    UnstableDivergent,
    /// Some λ with Re λ > 0 and Im λ ≠ 0.
    UnstableFlutter,
    /// Periodic coefficients (§3.7): some Floquet multiplier |μ| > 1.
    UnstableParametric,
    /// The linearisation cannot decide.
    Undetermined,
    /// Every Re λ < 0.
    AsymptoticallyStable,
    /// K positive definite: bounded oscillation (marginally stable).
    Stable,
}

impl Stability {
    /// The snake_case label of spec §3.3.
    pub fn label(&self) -> &'static str {
        match self {
            Stability::UnstableDivergent => "unstable_divergent",
            Stability::UnstableFlutter => "unstable_flutter",
            Stability::UnstableParametric => "unstable_parametric",
            Stability::Undetermined => "undetermined",
            Stability::AsymptoticallyStable => "asymptotically_stable",
            Stability::Stable => "stable",
        }
    }

    /// A sentence for a student saying what the label means.
    pub fn describe(&self) -> &'static str {
        match self {
            Stability::UnstableDivergent => {
                "unstable (divergent): a small disturbance grows without oscillating"
            }
            Stability::UnstableFlutter => {
                "unstable (flutter): a small disturbance grows while oscillating"
            }
            Stability::UnstableParametric => {
                "unstable (parametric resonance): the periodic coefficients pump a small \
                 disturbance up"
            }
            Stability::Undetermined => {
                "undetermined: the linearisation alone cannot decide; the nonlinear terms do"
            }
            Stability::AsymptoticallyStable => {
                "asymptotically stable: every motion decays to the equilibrium"
            }
            Stability::Stable => {
                "stable (marginally): motions stay bounded and oscillate without decaying"
            }
        }
    }
}

/// A complex number as the JSON object `{"re": .., "im": ..}` of spec §4.1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ComplexValue {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl From<Complex64> for ComplexValue {
    fn from(value: Complex64) -> Self {
        ComplexValue {
            re: value.re,
            im: value.im,
        }
    }
}

/// The eigenvalues and eigenvectors of the state matrix of one
/// linearisation, tidied (§3.3): parts at most 1e-9·max|λ| are 0, conjugate
/// pairs are exact conjugates (with conjugate vectors), eigenvalues the
/// null space of K makes zero are exactly 0, sorted by real part ascending
/// then imaginary part descending.
#[derive(Debug, Clone, PartialEq)]
pub struct StateEigen {
    /// The 2n eigenvalues.
    pub values: Vec<Complex64>,
    /// Column `k`: the state eigenvector `[φ, λφ]` of `values[k]`, unit norm.
    pub vectors: DMatrix<Complex64>,
    /// True when an eigenvalue on the imaginary axis (not 0) is repeated
    /// without a full set of eigenvectors (its motion grows like t).
    pub defective_imaginary: bool,
}

/// The 2n eigenvalues of `[[0, I], [−M⁻¹K, −M⁻¹C]]`, tidied as in
/// [`state_eigen`]. One coordinate uses the closed-form roots of
/// `m λ² + c λ + k`. A singular or non-positive-definite `M` is
/// [`AnalysisError::SingularMass`] with the first failing coordinate.
pub fn state_eigenvalues(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<Vec<Complex64>, AnalysisError> {
    Ok(state_eigen(m, c, k)?.values)
}

/// The eigenvalues and eigenvectors of the state matrix (see [`StateEigen`]).
pub fn state_eigen(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<StateEigen, AnalysisError> {
    let n = m.nrows();
    let Some(lower) = mass_factor(m, c, k)? else {
        return Ok(StateEigen {
            values: Vec::new(),
            vectors: DMatrix::zeros(0, 0),
            defective_imaginary: false,
        });
    };
    let (raw, vectors, state) = if n == 1 {
        let roots = quadratic_roots(m[(0, 0)], c[(0, 0)], k[(0, 0)]);
        let vectors = DMatrix::from_fn(2, 2, |i, j| {
            let v = if i == 0 {
                Complex64::new(1.0, 0.0)
            } else {
                roots[j]
            };
            v / (1.0 + roots[j].norm_sqr()).sqrt()
        });
        (roots.to_vec(), vectors, one_state(m, c, k))
    } else {
        state_matrix_eigen(&lower, c, k)?
    };
    let (values, vectors) = tidy_eigen(raw, vectors, || nullity_of_real(k));
    let defective_imaginary = defective_on_imaginary_axis(&values, &state);
    Ok(StateEigen {
        values,
        vectors,
        defective_imaginary,
    })
}

/// The eigenvalues of [`state_eigen`] (the same bits, tidied and sorted
/// alike) and its `defective_imaginary`, without the eigenvectors: what a
/// stability label needs, at about half the cost.
pub fn state_spectrum(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<(Vec<Complex64>, bool), AnalysisError> {
    let n = m.nrows();
    let Some(lower) = mass_factor(m, c, k)? else {
        return Ok((Vec::new(), false));
    };
    // The state matrix is built only where the defect test needs it (an
    // eigenvalue on the positive imaginary axis): most points have none.
    let (raw, inverses) = if n == 1 {
        let roots = quadratic_roots(m[(0, 0)], c[(0, 0)], k[(0, 0)]);
        (roots.to_vec(), None)
    } else {
        let (scaled, inverses, rate) = scaled_state(&lower, c, k)?;
        let values = crate::numeric::eigen::eigenvalues(&scaled)
            .map_err(|_| AnalysisError::EigenSolverFailed)?;
        (
            values.iter().map(|value| value * rate).collect(),
            Some(inverses),
        )
    };
    let order = tidy_order(&raw, || nullity_of_real(k));
    let values: Vec<Complex64> = order.iter().map(|(value, _)| *value).collect();
    let defective_imaginary = values.iter().any(|v| v.re == 0.0 && v.im > 0.0) && {
        let state = match &inverses {
            Some((k_inverse, c_inverse)) => unscaled_state(k_inverse, c_inverse),
            None => one_state(m, c, k),
        };
        defective_on_imaginary_axis(&values, &state)
    };
    Ok((values, defective_imaginary))
}

/// The checks shared by [`state_eigen`] and [`state_spectrum`], and the
/// Cholesky factor of M's symmetric part (`None`: no coordinates).
fn mass_factor(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<Option<DMatrix<f64>>, AnalysisError> {
    let n = m.nrows();
    check_matrix("mass", m, n)?;
    check_matrix("damping", c, n)?;
    check_matrix("stiffness", k, n)?;
    if n == 0 {
        return Ok(None);
    }
    cholesky_lower(
        &symmetric_part(m),
        MASS_DIAGONAL_TOLERANCE,
        MASS_PIVOT_TOLERANCE,
    )
    .map(Some)
    .map_err(|index| AnalysisError::SingularMass { index })
}

/// The state matrix of one coordinate.
fn one_state(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::from_row_slice(
        2,
        2,
        &[0.0, 1.0, -k[(0, 0)] / m[(0, 0)], -c[(0, 0)] / m[(0, 0)]],
    )
}

/// Roots of `m λ² + c λ + k` (m > 0), without cancellation.
fn quadratic_roots(m: f64, c: f64, k: f64) -> [Complex64; 2] {
    let discriminant = c * c - 4.0 * m * k;
    if discriminant < 0.0 {
        let re = -c / (2.0 * m);
        let im = (4.0 * m * k - c * c).sqrt() / (2.0 * m);
        return [Complex64::new(re, im), Complex64::new(re, -im)];
    }
    let root = discriminant.sqrt();
    // q = −(c + sign(c)√D)/2 has no cancellation; the roots are q/m and k/q.
    let q = -0.5 * (c + c.signum() * root);
    if q == 0.0 {
        // c = 0 and k = 0 (a double root at 0), or c = 0 with k ≤ 0.
        let half = root / (2.0 * m);
        return [Complex64::new(-half, 0.0), Complex64::new(half, 0.0)];
    }
    [Complex64::new(q / m, 0.0), Complex64::new(k / q, 0.0)]
}

/// The number of singular values of `k` at most 1e-10 times the largest
/// (all of them for a zero matrix).
fn nullity_of_real(k: &DMatrix<f64>) -> usize {
    let Some(svd) =
        nalgebra::linalg::SVD::try_new(k.clone(), false, false, f64::EPSILON, MAX_EIGEN_ITERATIONS)
    else {
        return 0;
    };
    let largest = svd.singular_values.max();
    svd.singular_values
        .iter()
        .filter(|&&s| s <= 1e-10 * largest)
        .count()
}

/// Eigenvalues, eigenvectors (columns) and the state matrix they belong to.
type RawEigen = (Vec<Complex64>, DMatrix<Complex64>, DMatrix<f64>);

/// Eigenvalues and state eigenvectors of the state matrix by the general
/// eigensolver `numeric::eigen`, with the unscaled state matrix.
fn state_matrix_eigen(
    lower: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<RawEigen, AnalysisError> {
    let n = lower.nrows();
    let (scaled, state, rate) = state_matrices(lower, c, k)?;
    let system = crate::numeric::eigen::eigensystem(&scaled)
        .map_err(|_| AnalysisError::EigenSolverFailed)?;
    let values = system.values.iter().map(|value| value * rate).collect();
    // A scaled eigenvector is [φ, (λ/rate) φ]: the velocity half times rate.
    let mut vectors = system.vectors;
    for mut column in vectors.column_iter_mut() {
        for i in n..2 * n {
            column[i] *= rate;
        }
        let norm = column.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if norm > 0.0 {
            column /= Complex64::new(norm, 0.0);
        }
    }
    Ok((values, vectors, state))
}

/// The state matrix with time rescaled by a typical frequency, so that the
/// blocks are balanced (every entry at most 1), the state matrix itself,
/// and the rate: (scaled, state, rate).
fn state_matrices(
    lower: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>, f64), AnalysisError> {
    let (scaled, (k_inverse, c_inverse), rate) = scaled_state(lower, c, k)?;
    Ok((scaled, unscaled_state(&k_inverse, &c_inverse), rate))
}

/// The scaled state matrix of [`state_matrices`], `M⁻¹K` and `M⁻¹C`, and
/// the rate.
type ScaledState = (DMatrix<f64>, (DMatrix<f64>, DMatrix<f64>), f64);

/// [`state_matrices`] without the state matrix: the scaled one, with
/// `M⁻¹K` and `M⁻¹C` to build the state matrix from.
fn scaled_state(
    lower: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<ScaledState, AnalysisError> {
    let n = lower.nrows();
    let mass_inverse_k = cholesky_solve(lower, k)?;
    let mass_inverse_c = cholesky_solve(lower, c)?;
    let stiffness_rate = mass_inverse_k.amax().sqrt();
    let damping_rate = mass_inverse_c.amax();
    let rate = stiffness_rate.max(damping_rate);
    let rate = if rate > 0.0 && rate.is_finite() {
        rate
    } else {
        1.0
    };
    let mut scaled = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        scaled[(i, n + i)] = 1.0;
        for j in 0..n {
            scaled[(n + i, j)] = -mass_inverse_k[(i, j)] / (rate * rate);
            scaled[(n + i, n + j)] = -mass_inverse_c[(i, j)] / rate;
        }
    }
    if scaled.iter().any(|value| !value.is_finite()) {
        return Err(AnalysisError::EigenSolverFailed);
    }
    Ok((scaled, (mass_inverse_k, mass_inverse_c), rate))
}

/// The state matrix `[0 I; −M⁻¹K −M⁻¹C]`.
fn unscaled_state(mass_inverse_k: &DMatrix<f64>, mass_inverse_c: &DMatrix<f64>) -> DMatrix<f64> {
    let n = mass_inverse_k.nrows();
    let mut state = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        state[(i, n + i)] = 1.0;
        for j in 0..n {
            state[(n + i, j)] = -mass_inverse_k[(i, j)];
            state[(n + i, n + j)] = -mass_inverse_c[(i, j)];
        }
    }
    state
}

/// `M⁻¹ B` from the Cholesky factor `L` of `M`: forward then back
/// substitution in place in one copy of `B` (nalgebra's `_mut` solves,
/// which its allocating solves call: the same bits).
fn cholesky_solve(lower: &DMatrix<f64>, rhs: &DMatrix<f64>) -> Result<DMatrix<f64>, AnalysisError> {
    if rhs.nrows() != lower.nrows() || lower.ncols() != lower.nrows() {
        return Err(AnalysisError::EigenSolverFailed);
    }
    let mut x = rhs.clone();
    let solved = lower.solve_lower_triangular_mut(&mut x)
        && lower.transpose().solve_upper_triangular_mut(&mut x);
    if solved {
        Ok(x)
    } else {
        Err(AnalysisError::EigenSolverFailed)
    }
}

/// |λ| at most this times max|λ| is the exact zero that a null space of K
/// gives (a double zero computes as ±√ε·scale).
const NULL_SPACE_ZERO: f64 = 1e-6;
/// Eigenvalues within this times max|λ| are one repeated eigenvalue.
const CLUSTER_TOLERANCE: f64 = 1e-6;
/// A singular value of `A − λI` at most this times max|A| counts as zero.
const RANK_TOLERANCE: f64 = 1e-7;

/// Where a tidied eigenvalue's vector comes from: a raw column, made real
/// (a real eigenvalue), as it is, or conjugated (the lower member of a
/// pair made exact).
#[derive(Debug, Clone, Copy)]
enum Column {
    Real(usize),
    Plain(usize),
    Conjugate(usize),
}

/// Snaps tiny parts of complex values to 0 (and eigenvalues to exactly 0
/// where K has a null space), makes conjugate pairs exact and sorts,
/// carrying the vectors.
fn tidy_eigen(
    raw: Vec<Complex64>,
    vectors: DMatrix<Complex64>,
    stiffness_nullity: impl FnOnce() -> usize,
) -> (Vec<Complex64>, DMatrix<Complex64>) {
    let result: Vec<(Complex64, nalgebra::DVector<Complex64>)> =
        tidy_order(&raw, stiffness_nullity)
            .into_iter()
            .map(|(value, from)| {
                let vector = match from {
                    Column::Real(k) => real_vector(vectors.column(k).into_owned()),
                    Column::Plain(k) => vectors.column(k).into_owned(),
                    Column::Conjugate(k) => vectors.column(k).map(|z| z.conj()),
                };
                (value, vector)
            })
            .collect();
    let size = result.len();
    let values = result.iter().map(|(value, _)| *value).collect();
    let vectors = DMatrix::from_fn(size, size, |i, j| result[j].1[i]);
    (values, vectors)
}

/// The tidied, sorted eigenvalues of [`tidy_eigen`], each with the raw
/// column its vector comes from. The nullity of K is asked for only where
/// some eigenvalue is small enough to be one of its zeros.
fn tidy_order(
    raw: &[Complex64],
    stiffness_nullity: impl FnOnce() -> usize,
) -> Vec<(Complex64, Column)> {
    let largest = raw.iter().fold(0.0_f64, |acc, value| acc.max(value.norm()));
    let tolerance = SNAP_TOLERANCE * largest;
    let snap = |part: f64| if part.abs() <= tolerance { 0.0 } else { part };
    // Complex values: parts below the tolerance are rounding. A real value
    // is 0 only where the null space of K makes it so: the smallest
    // 2·nullity values below 1e-6·max|λ| (a double zero computes as
    // ±√ε·scale); a real eigenvalue that is merely small stays.
    let zero_limit = NULL_SPACE_ZERO * largest;
    let zeroed: Vec<usize> = if raw.iter().any(|value| value.norm() <= zero_limit) {
        let mut by_size: Vec<usize> = (0..raw.len()).collect();
        by_size.sort_by(|&a, &b| raw[a].norm().total_cmp(&raw[b].norm()));
        by_size
            .into_iter()
            .take(2 * stiffness_nullity())
            .filter(|&i| raw[i].norm() <= zero_limit)
            .collect()
    } else {
        Vec::new()
    };
    let snapped: Vec<Complex64> = raw
        .iter()
        .enumerate()
        .map(|(i, value)| {
            if zeroed.contains(&i) {
                return Complex64::new(0.0, 0.0);
            }
            let im = snap(value.im);
            let re = if im == 0.0 { value.re } else { snap(value.re) };
            Complex64::new(re, im)
        })
        .collect();
    let mut upper: Vec<usize> = (0..snapped.len())
        .filter(|&i| snapped[i].im > 0.0)
        .collect();
    let mut lower: Vec<usize> = (0..snapped.len())
        .filter(|&i| snapped[i].im < 0.0)
        .collect();
    let mut result: Vec<(Complex64, Column)> = (0..snapped.len())
        .filter(|&i| snapped[i].im == 0.0)
        .map(|i| (snapped[i], Column::Real(i)))
        .collect();
    upper.sort_by(|&a, &b| eigenvalue_order(&snapped[a], &snapped[b]));
    for index in upper {
        let value = snapped[index];
        let partner = lower
            .iter()
            .enumerate()
            .map(|(position, &other)| (position, (snapped[other].conj() - value).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(position, _)| position);
        match partner {
            Some(position) => {
                let other = snapped[lower.swap_remove(position)];
                let re = 0.5 * (value.re + other.re);
                let im = 0.5 * (value.im - other.im);
                result.push((Complex64::new(re, im), Column::Plain(index)));
                result.push((Complex64::new(re, -im), Column::Conjugate(index)));
            }
            None => result.push((value, Column::Plain(index))),
        }
    }
    for index in lower {
        result.push((snapped[index], Column::Plain(index)));
    }
    result.sort_by(|a, b| eigenvalue_order(&a.0, &b.0));
    result
}

/// A real eigenvalue's eigenvector as a real vector: rotated so that its
/// largest component is real, imaginary parts (rounding) dropped, unit norm.
fn real_vector(v: nalgebra::DVector<Complex64>) -> nalgebra::DVector<Complex64> {
    let Some(reference) = v
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .filter(|z| z.norm() > 0.0)
    else {
        return v;
    };
    let rotation = reference.conj() / reference.norm();
    let rotated = v.map(|z| Complex64::new((z * rotation).re, 0.0));
    let norm = rotated.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    rotated / Complex64::new(norm, 0.0)
}

/// True when some non-zero eigenvalue on the imaginary axis is repeated
/// (within 1e-6·max|λ|) with fewer independent eigenvectors than its
/// multiplicity: the nullity of `A − λI` is below the cluster's size.
fn defective_on_imaginary_axis(values: &[Complex64], state: &DMatrix<f64>) -> bool {
    let largest = values
        .iter()
        .fold(0.0_f64, |acc, value| acc.max(value.norm()));
    let scale = state.amax().max(largest);
    values
        .iter()
        .filter(|value| value.re == 0.0 && value.im > 0.0)
        .any(|&value| {
            let cluster = values
                .iter()
                .filter(|other| (**other - value).norm() <= CLUSTER_TOLERANCE * largest)
                .count();
            if cluster < 2 {
                return false;
            }
            let size = state.nrows();
            let shifted = DMatrix::from_fn(size, size, |i, j| {
                let entry = Complex64::new(state[(i, j)], 0.0);
                if i == j { entry - value } else { entry }
            });
            let Some(svd) = nalgebra::linalg::SVD::try_new(
                shifted,
                false,
                false,
                f64::EPSILON,
                MAX_EIGEN_ITERATIONS,
            ) else {
                return true;
            };
            let nullity = svd
                .singular_values
                .iter()
                .filter(|&&s| s <= RANK_TOLERANCE * scale)
                .count();
            nullity < cluster
        })
}

/// Real part ascending, then imaginary part descending.
fn eigenvalue_order(a: &Complex64, b: &Complex64) -> Ordering {
    a.re.total_cmp(&b.re).then(b.im.total_cmp(&a.im))
}

/// The stability label of spec §3.3 from the eigenvalues alone: the first
/// row of the table that applies, with a tolerance of 1e-9·max|λ| (all λ
/// zero, none given, or a non-finite λ: `undetermined`).
/// `defective_imaginary` is [`StateEigen::defective_imaginary`].
pub fn classify_stability(eigenvalues: &[Complex64], defective_imaginary: bool) -> Stability {
    if eigenvalues
        .iter()
        .any(|value| !value.re.is_finite() || !value.im.is_finite())
    {
        return Stability::Undetermined;
    }
    let largest = eigenvalues
        .iter()
        .fold(0.0_f64, |acc, value| acc.max(value.norm()));
    if largest == 0.0 {
        return Stability::Undetermined;
    }
    let tolerance = STABILITY_TOLERANCE * largest;
    let is_real = |value: &Complex64| value.im.abs() <= tolerance;
    if eigenvalues
        .iter()
        .any(|value| value.re > tolerance && is_real(value))
    {
        Stability::UnstableDivergent
    } else if eigenvalues
        .iter()
        .any(|value| value.re > tolerance && !is_real(value))
    {
        Stability::UnstableFlutter
    } else if eigenvalues.iter().any(|value| value.norm() <= tolerance) || defective_imaginary {
        Stability::Undetermined
    } else if eigenvalues.iter().all(|value| value.re < -tolerance) {
        Stability::AsymptoticallyStable
    } else {
        Stability::Stable
    }
}

/// Whether the symmetric part of `k` is positive definite within the
/// stability tolerance.
pub fn stiffness_positive_definite(k: &DMatrix<f64>) -> bool {
    k.is_square()
        && k.nrows() > 0
        && k.iter().all(|value| value.is_finite())
        && cholesky_lower(&symmetric_part(k), STABILITY_TOLERANCE, STABILITY_TOLERANCE).is_ok()
}

/// Whether the gyroscopic part alone holds the system (§3.3, the last row
/// of the table): with the symmetric part of C removed, the conservative
/// gyroscopic system M q'' + G q' + K_s q = 0, G = (C − Cᵀ)/2, is still
/// stable. The circulatory part of K goes with the damping: in rotating
/// coordinates it is what a stationary damper becomes (the Jeffcott rotor
/// above its critical speed is held by its gyroscopic terms), and a
/// feedback's coupling is no gyroscopic effect either. A system held only
/// by its damping or feedback (a cart pendulum under state feedback) is not.
pub fn gyroscopic_part_alone_stabilises(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> bool {
    if !c.is_square() || !k.is_square() {
        return false;
    }
    let gyroscopic = (c - c.transpose()) / 2.0;
    state_eigen(m, &gyroscopic, &symmetric_part(k)).is_ok_and(|eigen| {
        matches!(
            classify_stability(&eigen.values, eigen.defective_imaginary),
            Stability::Stable | Stability::AsymptoticallyStable
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn one(value: f64) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, value)
    }

    fn stability_1d(m: f64, c: f64, k: f64) -> Stability {
        let eigenvalues = state_eigenvalues(&one(m), &one(c), &one(k)).unwrap();
        classify_stability(&eigenvalues, false)
    }

    #[test]
    fn bolt_eigenvalues_are_the_closed_form_pair() {
        let (m, c, k) = (0.0492, 0.11, 857.8);
        let eigenvalues = state_eigenvalues(&one(m), &one(c), &one(k)).unwrap();
        let re = -c / (2.0 * m);
        let im = (k / m - re * re).sqrt();
        assert_eq!(eigenvalues.len(), 2);
        assert!((eigenvalues[0].re - re).abs() <= 1e-14 * re.abs());
        assert!((eigenvalues[0].im - im).abs() <= 1e-13 * im);
        assert_eq!(eigenvalues[1], eigenvalues[0].conj());
        // Spec §4.1 prints re ≈ -1.1179.
        assert!((eigenvalues[0].re + 1.1179).abs() < 5e-5);
    }

    #[test]
    fn overdamped_roots_are_accurate() {
        // m λ² + c λ + k with a tiny root -k/c: naive formula loses it.
        let (m, c, k) = (1.0, 1e8, 1.0);
        let eigenvalues = state_eigenvalues(&one(m), &one(c), &one(k)).unwrap();
        assert!((eigenvalues[0].re + 1e8).abs() <= 1e-6);
        assert!((eigenvalues[1].re + 1e-8).abs() <= 1e-20);
        assert!(eigenvalues.iter().all(|value| value.im == 0.0));
    }

    #[test]
    fn one_coordinate_labels() {
        assert_eq!(stability_1d(1.0, 0.1, 4.0), Stability::AsymptoticallyStable);
        assert_eq!(stability_1d(1.0, 0.0, 4.0), Stability::Stable);
        assert_eq!(stability_1d(1.0, 0.0, -4.0), Stability::UnstableDivergent);
        assert_eq!(stability_1d(1.0, 0.3, -4.0), Stability::UnstableDivergent);
        assert_eq!(stability_1d(1.0, -0.1, 4.0), Stability::UnstableFlutter);
        assert_eq!(stability_1d(1.0, 0.0, 0.0), Stability::Undetermined);
        // k = 0 with damping: λ = 0 and λ = -c/m.
        assert_eq!(stability_1d(1.0, 2.0, 0.0), Stability::Undetermined);
        // Critically damped double root.
        assert_eq!(stability_1d(1.0, 4.0, 4.0), Stability::AsymptoticallyStable);
    }

    #[test]
    fn two_coordinates_match_the_decoupled_closed_forms() {
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 0.5]);
        let c = DMatrix::from_row_slice(2, 2, &[0.4, 0.0, 0.0, 0.0]);
        let k = DMatrix::from_row_slice(2, 2, &[50.0, 0.0, 0.0, 8.0]);
        let eigenvalues = state_eigenvalues(&m, &c, &k).unwrap();
        let mut expected: Vec<Complex64> = quadratic_roots(2.0, 0.4, 50.0)
            .into_iter()
            .chain(quadratic_roots(0.5, 0.0, 8.0))
            .collect();
        expected.sort_by(eigenvalue_order);
        assert_eq!(eigenvalues.len(), 4);
        for (actual, wanted) in eigenvalues.iter().zip(&expected) {
            assert!(
                (actual - wanted).norm() <= 1e-12 * 5.0,
                "{actual} vs {wanted}"
            );
        }
        // The undamped pair has an exactly zero real part and comes +im first.
        assert_eq!(eigenvalues[2].re, 0.0);
        assert!(eigenvalues[2].im > 0.0 && eigenvalues[3] == eigenvalues[2].conj());
        // One undamped mode, K positive definite: stable, not asymptotically.
        assert_eq!(classify_stability(&eigenvalues, false), Stability::Stable);
    }

    #[test]
    fn follower_force_flutters() {
        // Non-symmetric K (circulatory force): K = [[2, 1.5], [-1.5, 2]] with
        // M = I, C = 0 gives λ² = -2 ± 1.5 i, so a root with Re λ > 0.
        let m = DMatrix::identity(2, 2);
        let c = DMatrix::zeros(2, 2);
        let k = DMatrix::from_row_slice(2, 2, &[2.0, 1.5, -1.5, 2.0]);
        let eigenvalues = state_eigenvalues(&m, &c, &k).unwrap();
        assert_eq!(
            classify_stability(&eigenvalues, false),
            Stability::UnstableFlutter
        );
        for value in &eigenvalues {
            let lambda_sq = value * value;
            assert!((lambda_sq.re + 2.0).abs() < 1e-12 && (lambda_sq.im.abs() - 1.5).abs() < 1e-12);
        }
    }

    #[test]
    fn singular_mass_is_reported() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        let z = DMatrix::zeros(2, 2);
        assert_eq!(
            state_eigenvalues(&m, &z, &z),
            Err(AnalysisError::SingularMass { index: 1 })
        );
    }

    #[test]
    fn labels_and_serialization_agree() {
        for stability in [
            Stability::UnstableDivergent,
            Stability::UnstableFlutter,
            Stability::Undetermined,
            Stability::AsymptoticallyStable,
            Stability::Stable,
        ] {
            let json = serde_json::to_string(&stability).unwrap();
            assert_eq!(json, format!("\"{}\"", stability.label()));
            assert!(
                stability
                    .describe()
                    .contains(stability.label().split('_').next().unwrap())
            );
        }
        let value = ComplexValue::from(Complex64::new(-1.5, 2.0));
        assert_eq!(
            serde_json::to_string(&value).unwrap(),
            r#"{"re":-1.5,"im":2.0}"#
        );
    }

    proptest! {
        /// state_spectrum (the labels of map and sample) against
        /// state_eigen (analyze): the same bits and the same flag.
        #[test]
        fn spectrum_is_state_eigens_values_and_flag(
            n in 1usize..4,
            entries in proptest::collection::vec(prop_oneof![3 => -2.0f64..2.0, 1 => Just(0.0)], 48),
        ) {
            let a = DMatrix::from_fn(n, n, |i, j| entries[i * n + j]);
            let m = &a * a.transpose() + DMatrix::identity(n, n);
            let c = DMatrix::from_fn(n, n, |i, j| entries[16 + i * n + j]);
            let k = DMatrix::from_fn(n, n, |i, j| entries[32 + i * n + j]);
            let full = state_eigen(&m, &c, &k).unwrap();
            let (values, defective) = state_spectrum(&m, &c, &k).unwrap();
            let bits = |v: &[Complex64]| -> Vec<(u64, u64)> {
                v.iter().map(|z| (z.re.to_bits(), z.im.to_bits())).collect()
            };
            prop_assert_eq!(bits(&values), bits(&full.values));
            prop_assert_eq!(defective, full.defective_imaginary);
        }

        /// Every eigenvalue satisfies det(λ² M + λ C + K) ≈ 0, and the list is sorted.
        #[test]
        fn eigenvalues_solve_the_quadratic_problem(
            n in 1usize..5,
            entries in proptest::collection::vec(-2.0f64..2.0, 48),
        ) {
            let a = DMatrix::from_fn(n, n, |i, j| entries[i * n + j]);
            let m = &a * a.transpose() + DMatrix::identity(n, n);
            let c = DMatrix::from_fn(n, n, |i, j| entries[16 + i * n + j]);
            let k = DMatrix::from_fn(n, n, |i, j| entries[32 + i * n + j]);
            let eigenvalues = state_eigenvalues(&m, &c, &k).unwrap();
            prop_assert_eq!(eigenvalues.len(), 2 * n);
            prop_assert!(eigenvalues.windows(2).all(|pair| eigenvalue_order(&pair[0], &pair[1]) != Ordering::Greater));
            let to_complex = |matrix: &DMatrix<f64>| matrix.map(|value| Complex64::new(value, 0.0));
            for lambda in &eigenvalues {
                let quadratic = to_complex(&m) * (lambda * lambda) + to_complex(&c) * *lambda + to_complex(&k);
                let smallest = quadratic.singular_values().min();
                let size = m.amax() * lambda.norm_sqr() + c.amax() * lambda.norm() + k.amax();
                prop_assert!(smallest <= 1e-8 * size, "λ = {}: σ_min = {}", lambda, smallest);
            }
        }
    }
}
