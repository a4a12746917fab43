//! Eigenvalues and eigenvectors of a general real square matrix (the state
//! matrix of a linearisation), by the classic EISPACK/JAMA route: balancing
//! (`balance`), Householder reduction to Hessenberg form (`hessenberg`),
//! the Francis double-shift QR iteration to real Schur form (`schur`) and
//! back-substitution for the eigenvectors (`vectors`), on a small row-major
//! matrix type (`square`).
//! The solver does not give up on a well-posed matrix: where the QR
//! iteration does not converge it is retried on the matrix scaled to unit
//! size and then on a shifted copy (the eigenvalues shifted back exactly,
//! the eigenvectors unchanged).

use nalgebra::DMatrix;
use num_complex::Complex64;

use square::Square;

mod balance;
mod hessenberg;
mod schur;
mod square;
mod vectors;

/// The eigenvalues of a matrix and, column by column, its eigenvectors
/// (each of unit Euclidean norm).
#[derive(Debug, Clone, PartialEq)]
pub struct Eigensystem {
    /// The eigenvalues, in the solver's order.
    pub values: Vec<Complex64>,
    /// Column `k` is an eigenvector of `values[k]`.
    pub vectors: DMatrix<Complex64>,
}

/// Why no eigendecomposition was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenError {
    /// The matrix holds a NaN or an infinity, or is not square.
    #[error("the matrix is not square or has a non-finite entry")]
    BadMatrix,
    /// Every attempt failed to converge.
    #[error("the eigenvalue computation did not converge")]
    NoConvergence,
}

/// The eigenvalues (in Schur-form order, a complex pair with its positive
/// imaginary part first) and eigenvectors of `a`, not yet normalised;
/// `None` where the QR iteration does not converge or the result is not
/// finite.
fn decompose(a: &DMatrix<f64>) -> Option<(Vec<Complex64>, DMatrix<Complex64>)> {
    let n = a.nrows();
    if a.iter().all(|&value| value == 0.0) {
        let values = vec![Complex64::new(0.0, 0.0); n];
        return Some((values, DMatrix::identity(n, n)));
    }
    let mut h = Square::from_matrix(a);
    let balanced = balance::balance(&mut h);
    let (low, high) = (balanced.low, balanced.high);
    let mut v = hessenberg::reduce(&mut h, low, high);
    let schur = schur::real_schur(&mut h, Some(&mut v), low, high)?;
    vectors::schur_vectors(&mut h, &mut v, &schur, low, high);
    balanced.back_transform(&mut v);
    let values: Vec<Complex64> = schur
        .re
        .iter()
        .zip(&schur.im)
        .map(|(&re, &im)| Complex64::new(re, im))
        .collect();
    let vectors = vectors::complex_columns(&v, &schur.im);
    let finite = values.iter().all(|v| v.re.is_finite() && v.im.is_finite())
        && vectors.iter().all(|v| v.re.is_finite() && v.im.is_finite());
    finite.then_some((values, vectors))
}

/// The eigenvalues of `a` alone, in Schur-form order: [`decompose`]
/// without accumulating the transforms or solving for the vectors (the
/// Schur form does not depend on them, so the values are the same bits).
fn decompose_values(a: &DMatrix<f64>) -> Option<Vec<Complex64>> {
    let n = a.nrows();
    if a.iter().all(|&value| value == 0.0) {
        return Some(vec![Complex64::new(0.0, 0.0); n]);
    }
    let mut h = Square::from_matrix(a);
    let balanced = balance::balance(&mut h);
    let (low, high) = (balanced.low, balanced.high);
    hessenberg::reduce_values(&mut h, low, high);
    let schur = schur::real_schur(&mut h, None, low, high)?;
    let values: Vec<Complex64> = schur
        .re
        .iter()
        .zip(&schur.im)
        .map(|(&re, &im)| Complex64::new(re, im))
        .collect();
    values
        .iter()
        .all(|v| v.re.is_finite() && v.im.is_finite())
        .then_some(values)
}

/// Runs `solve` on `a` as given, scaled to unit size, then shifted by an
/// irrational fraction of the size so that no eigenvalue lands on it, until
/// one succeeds; gives its values shifted and scaled back, with what else
/// it found. `None` when the matrix is empty.
fn attempts<T>(
    a: &DMatrix<f64>,
    mut solve: impl FnMut(&DMatrix<f64>) -> Option<(Vec<Complex64>, T)>,
) -> Result<Option<(Vec<Complex64>, T)>, EigenError> {
    if !a.is_square() || a.iter().any(|v| !v.is_finite()) {
        return Err(EigenError::BadMatrix);
    }
    let n = a.nrows();
    if n == 0 {
        return Ok(None);
    }
    let size = a.amax();
    let unit = if size > 0.0 { size } else { 1.0 };
    // (scale, shift)
    let attempts = [
        (1.0, 0.0),
        (unit, 0.0),
        (unit, 0.37 * std::f64::consts::FRAC_1_SQRT_2),
    ];
    for (scale, shift) in attempts {
        let mut trial = a / scale;
        for i in 0..n {
            trial[(i, i)] += shift;
        }
        if let Some((values, rest)) = solve(&trial) {
            let values = values
                .into_iter()
                .map(|v| (v - Complex64::new(shift, 0.0)) * scale)
                .collect();
            return Ok(Some((values, rest)));
        }
    }
    Err(EigenError::NoConvergence)
}

/// Eigenvalues and unit eigenvectors of the real square matrix `a`.
pub fn eigensystem(a: &DMatrix<f64>) -> Result<Eigensystem, EigenError> {
    let Some((values, mut vectors)) = attempts(a, decompose)? else {
        return Ok(Eigensystem {
            values: Vec::new(),
            vectors: DMatrix::zeros(0, 0),
        });
    };
    for mut column in vectors.column_iter_mut() {
        let norm = column.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if norm > 0.0 {
            column /= Complex64::new(norm, 0.0);
        }
    }
    Ok(Eigensystem { values, vectors })
}

/// The eigenvalues of the real square matrix `a`, without its vectors: the
/// values of [`eigensystem`] bit for bit wherever its first attempt's
/// vectors are finite (they are for a matrix whose entries are at most 1,
/// as the state matrices' scaled form: the back-substitution rescales
/// against overflow), at about half its cost.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex64>, EigenError> {
    let found = attempts(a, |trial| {
        decompose_values(trial).map(|values| (values, ()))
    })?;
    Ok(found.map(|(values, ())| values).unwrap_or_default())
}

#[cfg(test)]
mod tests;
