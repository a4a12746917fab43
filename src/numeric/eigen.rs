//! Eigenvalues and eigenvectors of a general real square matrix (the state
//! matrix of a linearisation), by faer's Hessenberg–QR eigendecomposition.
//! The solver does not give up on a well-posed matrix: where the QR
//! iteration does not converge it is retried on the matrix scaled to unit
//! size and then on a shifted copy (the eigenvalues shifted back exactly,
//! the eigenvectors unchanged).

use nalgebra::DMatrix;
use num_complex::Complex64;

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

fn faer_eigen(a: &DMatrix<f64>) -> Option<(Vec<Complex64>, DMatrix<Complex64>)> {
    let n = a.nrows();
    let matrix = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let decomposition = matrix.eigen().ok()?;
    let s = decomposition.S();
    let u = decomposition.U();
    let values: Vec<Complex64> = (0..n).map(|k| s.column_vector()[k]).collect();
    let vectors = DMatrix::from_fn(n, n, |i, j| u[(i, j)]);
    let finite = values.iter().all(|v| v.re.is_finite() && v.im.is_finite())
        && vectors.iter().all(|v| v.re.is_finite() && v.im.is_finite());
    finite.then_some((values, vectors))
}

/// Eigenvalues and unit eigenvectors of the real square matrix `a`.
pub fn eigensystem(a: &DMatrix<f64>) -> Result<Eigensystem, EigenError> {
    if !a.is_square() || a.iter().any(|v| !v.is_finite()) {
        return Err(EigenError::BadMatrix);
    }
    let n = a.nrows();
    if n == 0 {
        return Ok(Eigensystem {
            values: Vec::new(),
            vectors: DMatrix::zeros(0, 0),
        });
    }
    let size = a.amax();
    let unit = if size > 0.0 { size } else { 1.0 };
    // (scale, shift): as given, scaled to unit size, then shifted by an
    // irrational fraction of the size so that no eigenvalue lands on it.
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
        if let Some((values, mut vectors)) = faer_eigen(&trial) {
            let values = values
                .into_iter()
                .map(|v| (v - Complex64::new(shift, 0.0)) * scale)
                .collect();
            for mut column in vectors.column_iter_mut() {
                let norm = column.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                if norm > 0.0 {
                    column /= Complex64::new(norm, 0.0);
                }
            }
            return Ok(Eigensystem { values, vectors });
        }
    }
    Err(EigenError::NoConvergence)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn rotation_generator_has_imaginary_pair() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, -2.0, 2.0, 0.0]);
        let e = eigensystem(&a).unwrap();
        let mut ims: Vec<f64> = e.values.iter().map(|v| v.im).collect();
        ims.sort_by(f64::total_cmp);
        assert!((ims[0] + 2.0).abs() < 1e-14 && (ims[1] - 2.0).abs() < 1e-14);
        assert!(e.values.iter().all(|v| v.re.abs() < 1e-14));
    }

    #[test]
    fn jordan_block_is_answered() {
        // Defective: one eigenvector for the double eigenvalue 3.
        let a = DMatrix::from_row_slice(2, 2, &[3.0, 1.0, 0.0, 3.0]);
        let e = eigensystem(&a).unwrap();
        assert!(
            e.values
                .iter()
                .all(|v| (v - Complex64::new(3.0, 0.0)).norm() < 1e-7)
        );
    }

    proptest! {
        /// A v = λ v for every pair, to rounding relative to the matrix size.
        #[test]
        fn pairs_satisfy_the_definition(
            n in 1usize..8,
            entries in proptest::collection::vec(-5.0f64..5.0, 64),
        ) {
            let a = DMatrix::from_fn(n, n, |i, j| entries[i * 8 + j]);
            let e = eigensystem(&a).unwrap();
            let ac = a.map(|x| Complex64::new(x, 0.0));
            let size = a.amax().max(1.0);
            for k in 0..n {
                let v = e.vectors.column(k);
                let residual = &ac * v - v * e.values[k];
                prop_assert!(residual.camax() <= 1e-10 * size, "residual {}", residual.camax());
            }
            let trace: f64 = (0..n).map(|i| a[(i, i)]).sum();
            let sum: Complex64 = e.values.iter().sum();
            prop_assert!((sum.re - trace).abs() <= 1e-10 * size * n as f64 && sum.im.abs() <= 1e-10 * size * n as f64);
        }
    }
}
