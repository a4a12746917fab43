//! LU factorisation with partial pivoting of a small dense matrix in
//! storage that is reused from one factorisation to the next (the stage
//! systems of the Gauss–Legendre steps in [`super::variational`]). It
//! performs the same floating-point operations in the same order as
//! nalgebra's `LU::new` and `LU::solve` (the pivot is the first entry of
//! largest magnitude, the multipliers are scaled by the reciprocal of the
//! pivot, the updates are column axpys, the solves are column by column),
//! so its results are bit for bit nalgebra's; the property test compares
//! them.

/// A factorisation of an N × N matrix, column-major.
#[derive(Debug, Clone)]
pub(crate) struct DenseLu {
    size: usize,
    /// L (unit diagonal, below) and U (on and above), column-major.
    lu: Vec<f64>,
    /// The row swaps (i, pivot row) in the order they were made.
    swaps: Vec<(usize, usize)>,
}

impl DenseLu {
    /// Room for N × N matrices.
    pub(crate) fn new(size: usize) -> DenseLu {
        DenseLu {
            size,
            lu: vec![0.0; size * size],
            swaps: Vec::with_capacity(size),
        }
    }

    /// The matrix to factor, column-major (entry (r, c) at r + c N): fill
    /// it, then call [`DenseLu::factor`].
    pub(crate) fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.lu
    }

    /// Factors the matrix written through [`DenseLu::matrix_mut`] in place.
    pub(crate) fn factor(&mut self) {
        let n = self.size;
        let m = &mut self.lu;
        self.swaps.clear();
        for i in 0..n {
            let Some((pivot, diagonal)) = pivot_row(m, n, i, &mut self.swaps) else {
                // The column is zero below the diagonal: nothing to eliminate.
                continue;
            };
            let inverse = 1.0 / diagonal;
            let (done, rest) = m.split_at_mut((i + 1) * n);
            let multipliers = &mut done[i * n + i + 1..];
            for l in multipliers.iter_mut() {
                *l *= inverse;
            }
            for column in rest.chunks_exact_mut(n) {
                if pivot != i {
                    column.swap(i, pivot);
                }
                let factor = -column[i];
                for (entry, l) in column[i + 1..].iter_mut().zip(multipliers.iter()) {
                    *entry += factor * l;
                }
            }
        }
    }

    /// Solves A X = B in place for the `columns` columns of `b`
    /// (column-major, N rows); false where U has a zero on its diagonal
    /// (`b` is then left part-solved).
    pub(crate) fn solve(&self, b: &mut [f64], columns: usize) -> bool {
        let n = self.size;
        let m = &self.lu;
        let b = &mut b[..n * columns];
        for &(i, pivot) in &self.swaps {
            for column in b.chunks_exact_mut(n) {
                column.swap(i, pivot);
            }
        }
        for column in b.chunks_exact_mut(n) {
            for (i, l) in m.chunks_exact(n).enumerate().take(n.saturating_sub(1)) {
                let (head, tail) = column.split_at_mut(i + 1);
                let factor = -head[i];
                for (entry, l) in tail.iter_mut().zip(&l[i + 1..]) {
                    *entry += factor * l;
                }
            }
        }
        for column in b.chunks_exact_mut(n) {
            for (i, u) in m.chunks_exact(n).enumerate().rev() {
                let diagonal = u[i];
                if diagonal == 0.0 {
                    return false;
                }
                let (head, tail) = column.split_at_mut(i);
                let value = tail[0] / diagonal;
                tail[0] = value;
                let factor = -value;
                for (entry, u) in head.iter_mut().zip(&u[..i]) {
                    *entry += factor * u;
                }
            }
        }
        true
    }
}

/// Column i's pivot: the first entry of largest magnitude on or below the
/// diagonal, its row swapped into row i in the columns 0..=i (the swap
/// recorded) and its value; None where the column is zero there.
fn pivot_row(
    m: &mut [f64],
    n: usize,
    i: usize,
    swaps: &mut Vec<(usize, usize)>,
) -> Option<(usize, f64)> {
    let column = &m[i * n..(i + 1) * n];
    let mut largest = column[i].abs();
    let mut pivot = i;
    for (r, value) in column.iter().enumerate().skip(i + 1) {
        if value.abs() > largest {
            largest = value.abs();
            pivot = r;
        }
    }
    let diagonal = column[pivot];
    if diagonal == 0.0 {
        return None;
    }
    if pivot != i {
        swaps.push((i, pivot));
        for column in m[..(i + 1) * n].chunks_exact_mut(n) {
            column.swap(i, pivot);
        }
    }
    Some((pivot, diagonal))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// Solves with nalgebra and with DenseLu: the same bits.
    fn solve_both(n: usize, entries: &[f64], right: &[f64], columns: usize) {
        let a = DMatrix::from_column_slice(n, n, &entries[..n * n]);
        let b = DMatrix::from_column_slice(n, columns, &right[..n * columns]);
        let expected = a.clone().lu().solve(&b);
        let mut lu = DenseLu::new(n);
        lu.matrix_mut().copy_from_slice(&entries[..n * n]);
        lu.factor();
        let mut x = right[..n * columns].to_vec();
        let solved = lu.solve(&mut x, columns);
        match expected {
            Some(e) => {
                assert!(solved);
                let same = e
                    .as_slice()
                    .iter()
                    .zip(&x)
                    .all(|(p, q)| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()));
                assert!(same, "nalgebra {:?}\nours {:?}", e.as_slice(), x);
            }
            None => assert!(!solved),
        }
    }

    #[test]
    fn singular_and_zero_columns_fail_as_nalgebra_does() {
        solve_both(2, &[0.0, 0.0, 1.0, 2.0], &[1.0, 1.0], 1);
        let a = [1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 5.0];
        solve_both(3, &a, &[1.0; 3], 1);
        solve_both(1, &[0.0], &[1.0], 1);
    }

    fn entry() -> impl proptest::strategy::Strategy<Value = f64> {
        proptest::prop_oneof![
            4 => -3.0f64..3.0,
            1 => proptest::strategy::Just(0.0),
            1 => proptest::strategy::Just(-0.0),
        ]
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Random matrices up to 12 × 12 (some entries exactly 0, some
        /// signed zeros) with up to 4 right-hand sides: the same bits as
        /// nalgebra's LU.
        #[test]
        fn solves_bit_for_bit_as_nalgebra(
            n in 1usize..=12,
            columns in 1usize..=4,
            entries in proptest::collection::vec(entry(), 144),
            right in proptest::collection::vec(-5.0f64..5.0, 48),
        ) {
            solve_both(n, &entries, &right, columns);
        }
    }
}
