//! Eigenvalues of the state matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]` and the
//! stability label read from them (spec §3.3).

use std::cmp::Ordering;

use nalgebra::{DMatrix, Schur};
use num_complex::Complex64;
use serde::Serialize;

use super::modes::{MASS_DIAGONAL_TOLERANCE, MASS_PIVOT_TOLERANCE};
use super::{AnalysisError, MAX_EIGEN_ITERATIONS, check_matrix, cholesky_lower, symmetric_part};

/// Parts of λ at most this times max|λ| are rounding noise and set to 0.
const SNAP_TOLERANCE: f64 = 1e-12;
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

/// The 2n eigenvalues of `[[0, I], [−M⁻¹K, −M⁻¹C]]`, sorted by real part
/// ascending, then imaginary part descending (a conjugate pair lists +im
/// first). Parts at most 1e-12·max|λ| are set to 0 and conjugate pairs are
/// made exactly conjugate. One coordinate uses the closed-form roots of
/// `m λ² + c λ + k`. A singular or non-positive-definite `M` is
/// [`AnalysisError::SingularMass`] with the first failing coordinate.
pub fn state_eigenvalues(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<Vec<Complex64>, AnalysisError> {
    let n = m.nrows();
    check_matrix("mass", m, n)?;
    check_matrix("damping", c, n)?;
    check_matrix("stiffness", k, n)?;
    if n == 0 {
        return Ok(Vec::new());
    }
    let lower = cholesky_lower(
        &symmetric_part(m),
        MASS_DIAGONAL_TOLERANCE,
        MASS_PIVOT_TOLERANCE,
    )
    .map_err(|index| AnalysisError::SingularMass { index })?;
    if n == 1 {
        let roots = quadratic_roots(m[(0, 0)], c[(0, 0)], k[(0, 0)]).to_vec();
        Ok(tidy_eigenvalues(roots, false))
    } else {
        Ok(tidy_eigenvalues(
            state_matrix_eigenvalues(&lower, c, k)?,
            true,
        ))
    }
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

/// Eigenvalues of the state matrix by a real Schur decomposition. Time is
/// rescaled by a typical frequency first so that the blocks are balanced.
fn state_matrix_eigenvalues(
    lower: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<Vec<Complex64>, AnalysisError> {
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
    let mut state = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        state[(i, n + i)] = 1.0;
        for j in 0..n {
            state[(n + i, j)] = -mass_inverse_k[(i, j)] / (rate * rate);
            state[(n + i, n + j)] = -mass_inverse_c[(i, j)] / rate;
        }
    }
    if state.iter().any(|value| !value.is_finite()) {
        return Err(AnalysisError::EigenSolverFailed);
    }
    let schur = Schur::try_new(state, f64::EPSILON, MAX_EIGEN_ITERATIONS)
        .ok_or(AnalysisError::EigenSolverFailed)?;
    Ok(schur
        .complex_eigenvalues()
        .iter()
        .map(|value| value * rate)
        .collect())
}

/// `M⁻¹ B` from the Cholesky factor `L` of `M`.
fn cholesky_solve(lower: &DMatrix<f64>, rhs: &DMatrix<f64>) -> Result<DMatrix<f64>, AnalysisError> {
    let half = lower
        .solve_lower_triangular(rhs)
        .ok_or(AnalysisError::EigenSolverFailed)?;
    lower
        .transpose()
        .solve_upper_triangular(&half)
        .ok_or(AnalysisError::EigenSolverFailed)
}

/// Snaps tiny imaginary parts to 0 (and tiny real parts of complex values,
/// or of every value when `snap_real`, for a Schur result whose accuracy is
/// relative to max|λ|), makes conjugate pairs exact and sorts.
fn tidy_eigenvalues(raw: Vec<Complex64>, snap_real: bool) -> Vec<Complex64> {
    let largest = raw.iter().fold(0.0_f64, |acc, value| acc.max(value.norm()));
    let tolerance = SNAP_TOLERANCE * largest;
    let snap = |part: f64| if part.abs() <= tolerance { 0.0 } else { part };
    let snapped: Vec<Complex64> = raw
        .iter()
        .map(|value| {
            let im = snap(value.im);
            let re = if snap_real || im != 0.0 {
                snap(value.re)
            } else {
                value.re
            };
            Complex64::new(re, im)
        })
        .collect();
    let mut upper: Vec<Complex64> = snapped
        .iter()
        .copied()
        .filter(|value| value.im > 0.0)
        .collect();
    let mut lower: Vec<Complex64> = snapped
        .iter()
        .copied()
        .filter(|value| value.im < 0.0)
        .collect();
    let mut result: Vec<Complex64> = snapped
        .iter()
        .copied()
        .filter(|value| value.im == 0.0)
        .collect();
    upper.sort_by(eigenvalue_order);
    // Pair each +im value with the nearest conjugate of a −im value.
    for value in upper {
        let partner = lower
            .iter()
            .enumerate()
            .map(|(index, other)| (index, (other.conj() - value).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(index, _)| index);
        match partner {
            Some(index) => {
                let other = lower.swap_remove(index);
                let re = 0.5 * (value.re + other.re);
                let im = 0.5 * (value.im - other.im);
                result.push(Complex64::new(re, im));
                result.push(Complex64::new(re, -im));
            }
            None => result.push(value),
        }
    }
    result.extend(lower);
    result.sort_by(eigenvalue_order);
    result
}

/// Real part ascending, then imaginary part descending.
fn eigenvalue_order(a: &Complex64, b: &Complex64) -> Ordering {
    a.re.total_cmp(&b.re).then(b.im.total_cmp(&a.im))
}

/// The stability label of spec §3.3: the first row of the table that
/// applies, with a tolerance of 1e-9·max|λ| (all λ zero, none given, or a
/// non-finite λ: `undetermined`). "K positive definite" is a Cholesky test of
/// the symmetric part of `k` with the same relative tolerance.
pub fn classify_stability(eigenvalues: &[Complex64], k: &DMatrix<f64>) -> Stability {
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
    } else if eigenvalues.iter().any(|value| value.norm() <= tolerance) {
        Stability::Undetermined
    } else if eigenvalues.iter().all(|value| value.re < -tolerance) {
        Stability::AsymptoticallyStable
    } else if stiffness_positive_definite(k) {
        Stability::Stable
    } else {
        Stability::Undetermined
    }
}

/// Whether the symmetric part of `k` is positive definite within the
/// stability tolerance.
fn stiffness_positive_definite(k: &DMatrix<f64>) -> bool {
    k.is_square()
        && k.nrows() > 0
        && k.iter().all(|value| value.is_finite())
        && cholesky_lower(&symmetric_part(k), STABILITY_TOLERANCE, STABILITY_TOLERANCE).is_ok()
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
        classify_stability(&eigenvalues, &one(k))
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
        assert_eq!(classify_stability(&eigenvalues, &k), Stability::Stable);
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
            classify_stability(&eigenvalues, &k),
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
