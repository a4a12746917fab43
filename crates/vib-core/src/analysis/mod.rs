//! Numeric analysis of a linearised model `M q'' + C q' + K q = 0` and of the
//! equilibrium equations: undamped modes and modal damping, state-space
//! eigenvalues and the stability label, the closed-form free response of one
//! coordinate, the equilibrium search, and the number format used in printed
//! expressions. Everything here works on `f64` matrices and closures; the
//! symbolic side lives elsewhere.

pub mod constrained;
pub(crate) mod constrained_condition;
pub(crate) mod constrained_follow;
pub mod constrained_linear;
pub(crate) mod constrained_simulation;
pub mod driver;
pub(crate) mod equilibria;
pub mod export_plan;
pub mod floquet;
pub mod forced;
pub(crate) mod free_response;
pub(crate) mod held_rows;
pub mod identify;
pub mod map;
pub mod modes;
pub(crate) mod named;
pub(crate) mod note;
pub mod periodic;
mod point;
pub mod sample;
pub(crate) mod signs;
pub mod simulation;
pub(crate) mod stability;
pub mod study;
pub mod sweep;

pub use crate::format::{self, format_number};
pub use constrained_simulation::ConstrainedStartError;
pub use driver::{Analysis, analyze, analyze_derived};
pub use equilibria::{DEFAULT_BUDGET, EquilibriumSearch, find_equilibria};
pub use free_response::{FreeResponse, ResponseForm, free_response};
pub use modes::{DampingClass, Mode, modes};
pub use named::Named;
pub use point::{AnalyzeError, Equilibrium};
pub use stability::{ComplexValue, Stability, StateEigen, classify_stability, state_eigenvalues};

use nalgebra::DMatrix;

/// Shared by the modes and the stability test: a mass diagonal at most this times the largest one counts as zero.
pub(crate) const MASS_DIAGONAL_TOLERANCE: f64 = 1e-14;
/// A Cholesky pivot of `M` at most this times its diagonal counts as zero.
pub(crate) const MASS_PIVOT_TOLERANCE: f64 = 1e-12;

/// Why a numeric analysis could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The mass matrix is singular or not positive definite; `coordinate` is
    /// the first coordinate whose diagonal entry (checked first) or Cholesky
    /// pivot fails.
    #[error("coordinate '{coordinate}' has no inertia: the mass matrix is not positive definite")]
    NoInertia {
        /// Name of the offending coordinate.
        coordinate: String,
    },
    /// Like [`AnalysisError::NoInertia`], for functions that are not given
    /// coordinate names: `index` is the coordinate's 0-based position.
    #[error("coordinate number {} has no inertia: the mass matrix is not positive definite", index + 1)]
    SingularMass {
        /// 0-based index of the offending coordinate.
        index: usize,
    },
    /// A matrix is not square or does not match the number of coordinates.
    #[error("the {matrix} matrix is {rows}x{cols}, expected {expected}x{expected}")]
    DimensionMismatch {
        /// Which matrix (`mass`, `damping`, `stiffness`).
        matrix: &'static str,
        /// Its number of rows.
        rows: usize,
        /// Its number of columns.
        cols: usize,
        /// The number of coordinates.
        expected: usize,
    },
    /// A matrix holds a NaN or an infinity.
    #[error("the {matrix} matrix has a non-finite entry")]
    NonFinite {
        /// Which matrix (`mass`, `damping`, `stiffness`).
        matrix: &'static str,
    },
    /// An eigenvalue iteration did not converge within its iteration bound.
    #[error("the eigenvalue computation did not converge")]
    EigenSolverFailed,
}

/// Iteration bound for nalgebra's eigen/Schur/SVD iterations (they loop
/// forever with a bound of 0, which we never pass).
pub(crate) const MAX_EIGEN_ITERATIONS: usize = 10_000;

/// Checks that `matrix` is `expected`×`expected` and finite.
pub(crate) fn check_matrix(
    name: &'static str,
    matrix: &DMatrix<f64>,
    expected: usize,
) -> Result<(), AnalysisError> {
    if matrix.nrows() != expected || matrix.ncols() != expected {
        return Err(AnalysisError::DimensionMismatch {
            matrix: name,
            rows: matrix.nrows(),
            cols: matrix.ncols(),
            expected,
        });
    }
    if matrix.iter().any(|value| !value.is_finite()) {
        return Err(AnalysisError::NonFinite { matrix: name });
    }
    Ok(())
}

/// `(A + Aᵀ)/2`: linearised matrices are symmetric up to rounding.
pub(crate) fn symmetric_part(matrix: &DMatrix<f64>) -> DMatrix<f64> {
    (matrix + matrix.transpose()) * 0.5
}

/// Cholesky factor `L` (lower) of a symmetric matrix, or the index of the
/// first coordinate that fails: first any diagonal entry that is not
/// positive or is at most `diagonal_tolerance` times the largest diagonal
/// entry, then any pivot that is at most `pivot_tolerance` times its
/// diagonal entry.
pub(crate) fn cholesky_lower(
    matrix: &DMatrix<f64>,
    diagonal_tolerance: f64,
    pivot_tolerance: f64,
) -> Result<DMatrix<f64>, usize> {
    let n = matrix.nrows();
    let largest_diagonal = (0..n).map(|i| matrix[(i, i)]).fold(0.0_f64, f64::max);
    if let Some(bad) = (0..n).find(|&i| {
        let diagonal = matrix[(i, i)];
        diagonal.is_nan() || diagonal <= 0.0 || diagonal <= diagonal_tolerance * largest_diagonal
    }) {
        return Err(bad);
    }
    let mut lower = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let mut pivot = matrix[(j, j)];
        for p in 0..j {
            pivot -= lower[(j, p)] * lower[(j, p)];
        }
        if pivot.is_nan() || pivot <= pivot_tolerance * matrix[(j, j)] {
            return Err(j);
        }
        let root = pivot.sqrt();
        lower[(j, j)] = root;
        for i in (j + 1)..n {
            let mut sum = matrix[(i, j)];
            for p in 0..j {
                sum -= lower[(i, p)] * lower[(j, p)];
            }
            lower[(i, j)] = sum / root;
        }
    }
    Ok(lower)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_reproduces_the_matrix() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.4, 2.0, 5.0, 1.0, 0.4, 1.0, 3.0]);
        let l = cholesky_lower(&a, 1e-14, 1e-12).unwrap();
        let back = &l * l.transpose();
        assert!((back - &a).abs().max() <= 1e-14 * a.abs().max());
    }

    #[test]
    fn cholesky_names_the_first_bad_diagonal_then_pivot() {
        // Third diagonal is zero: reported even though the second pivot also fails.
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(cholesky_lower(&a, 1e-14, 1e-12), Err(2));
        let b = DMatrix::from_row_slice(2, 2, &[2.0, 2.0, 2.0, 2.0]);
        assert_eq!(cholesky_lower(&b, 1e-14, 1e-12), Err(1));
        let c = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -3.0]);
        assert_eq!(cholesky_lower(&c, 1e-14, 1e-12), Err(1));
    }

    #[test]
    fn check_matrix_rejects_wrong_shape_and_nan() {
        let a = DMatrix::from_row_slice(1, 2, &[1.0, 2.0]);
        assert!(matches!(
            check_matrix("mass", &a, 1),
            Err(AnalysisError::DimensionMismatch {
                rows: 1,
                cols: 2,
                ..
            })
        ));
        let b = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
        assert_eq!(
            check_matrix("damping", &b, 1),
            Err(AnalysisError::NonFinite { matrix: "damping" })
        );
    }
}
