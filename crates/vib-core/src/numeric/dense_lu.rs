//! LU factorisation with partial pivoting of a small dense matrix in
//! storage that is reused from one factorisation to the next (the stage
//! systems of the Gauss–Legendre steps in [`super::variational`], factored
//! twice per step). It performs the same floating-point operations in the
//! same order as nalgebra's `LU::new` and `LU::solve` (the pivot is the
//! first entry of largest magnitude, the multipliers are scaled by the
//! reciprocal of the pivot, the updates are column axpys (x + f·l, the
//! sum in either order the same bits), the solves are
//! column by column), so its results are bit for bit nalgebra's.
//!
//! Rows that are rows of the identity (the stage equations of a state's
//! constant entries, such as a shooting problem's period or frequency)
//! make part of that work multiplications by an exact zero: where every
//! entry is finite, such a row stays the pivot of its column (no entry
//! below it exceeds 1) and a right-hand side is zero in it, skipping that
//! work changes nothing but the sign of some zeros. The factorisation
//! finds such rows, checks those conditions and falls back to the full
//! work where one fails; the property tests compare both with nalgebra.

/// A factorisation of an N × N matrix, column-major.
#[derive(Debug, Clone)]
pub(crate) struct DenseLu {
    size: usize,
    /// L (unit diagonal, below) and U (on and above), column-major.
    lu: Vec<f64>,
    /// The row swaps (i, pivot row) in the order they were made.
    swaps: Vec<(usize, usize)>,
    /// True for a row declared an identity row ([`DenseLu::with_identity_rows`]).
    unit: Vec<bool>,
    /// The declared identity rows and the other rows, ascending.
    identity: Vec<usize>,
    active: Vec<usize>,
    /// True when the last factorisation skipped the identity rows' work.
    skipped: bool,
}

impl DenseLu {
    /// Room for N × N matrices whose rows `identity` (indices below N) may
    /// be rows of the identity, for [`DenseLu::factor_skipping`].
    pub(crate) fn with_identity_rows(size: usize, identity: &[usize]) -> DenseLu {
        let mut unit = vec![false; size];
        for &k in identity {
            if let Some(u) = unit.get_mut(k) {
                *u = true;
            }
        }
        let active = (0..size).filter(|&k| !unit[k]).collect();
        let identity = (0..size).filter(|&k| unit[k]).collect();
        DenseLu {
            size,
            lu: vec![0.0; size * size],
            swaps: Vec::with_capacity(size),
            unit,
            identity,
            active,
            skipped: false,
        }
    }

    /// The matrix to factor, column-major (entry (r, c) at r + c N): fill
    /// it, then call [`DenseLu::factor`] or [`DenseLu::factor_skipping`].
    pub(crate) fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.lu
    }

    /// Factors the matrix written through [`DenseLu::matrix_mut`] in place.
    pub(crate) fn factor(&mut self) {
        self.skipped = false;
        self.factor_full();
    }

    /// Factors a finite matrix whose declared identity rows are rows of the
    /// identity, skipping the work their exact zeros make no-ops. False
    /// where the full work would differ by more than the sign of zeros (an
    /// entry below an identity row's 1 is larger, or an entry becomes
    /// non-finite): the matrix is then part-factored; write it again and
    /// call [`DenseLu::factor`].
    pub(crate) fn factor_skipping(&mut self) -> bool {
        let n = self.size;
        let m = &mut self.lu;
        self.swaps.clear();
        self.skipped = false;
        if self.active.len() == n {
            self.factor_full();
            return true;
        }
        debug_assert!((0..n).all(
            |k| !self.unit[k] || (0..n).all(|c| m[k + c * n] == if c == k { 1.0 } else { 0.0 })
        ));
        for i in 0..n {
            if self.unit[i] {
                // The full work keeps this row as the pivot (its 1 is the
                // first largest) unless an entry below is larger; the
                // multipliers are then scaled by 1 and the updates add
                // multiples of the row's exact zeros.
                if m[i * n + i + 1..(i + 1) * n].iter().any(|v| v.abs() > 1.0) {
                    return false;
                }
                continue;
            }
            let Some((pivot, diagonal)) = pivot_row(m, n, i, &mut self.swaps) else {
                // The column is zero below the diagonal: nothing to eliminate.
                continue;
            };
            let inverse = 1.0 / diagonal;
            if !inverse.is_finite() {
                return false;
            }
            let below = &self.active[self.active.partition_point(|&r| r <= i)..];
            let (done, rest) = m.split_at_mut((i + 1) * n);
            let multipliers = &mut done[i * n..];
            for &r in below {
                multipliers[r] *= inverse;
            }
            for column in rest.chunks_exact_mut(n) {
                if pivot != i {
                    column.swap(i, pivot);
                }
                let factor = -column[i];
                for &r in below {
                    column[r] += factor * multipliers[r];
                }
            }
        }
        // A non-finite entry would have made the skipped products NaN.
        self.skipped = m.iter().all(|v| v.is_finite());
        self.skipped
    }

    fn factor_full(&mut self) {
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
    pub(crate) fn solve(&mut self, b: &mut [f64], columns: usize) -> bool {
        let n = self.size;
        let b = &mut b[..n * columns];
        for &(i, pivot) in &self.swaps {
            for column in b.chunks_exact_mut(n) {
                column.swap(i, pivot);
            }
        }
        // Zero in the identity rows, the skipped work adds multiples of
        // exact zeros; a non-finite result is non-finite either way.
        if self.skipped
            && b.chunks_exact(n)
                .all(|column| self.identity.iter().all(|&k| column[k] == 0.0))
        {
            return self.solve_skipping(b);
        }
        self.solve_full(b)
    }

    /// The permuted solve with the identity rows' no-op work skipped.
    fn solve_skipping(&self, b: &mut [f64]) -> bool {
        let n = self.size;
        let m = &self.lu;
        for column in b.chunks_exact_mut(n) {
            for (a, &i) in self.active.iter().enumerate() {
                let factor = -column[i];
                let l = &m[i * n..(i + 1) * n];
                for &r in &self.active[a + 1..] {
                    column[r] += factor * l[r];
                }
            }
        }
        for column in b.chunks_exact_mut(n) {
            for (a, &i) in self.active.iter().enumerate().rev() {
                let u = &m[i * n..(i + 1) * n];
                if u[i] == 0.0 {
                    return false;
                }
                let value = column[i] / u[i];
                column[i] = value;
                let factor = -value;
                for &r in &self.active[..a] {
                    column[r] += factor * u[r];
                }
            }
        }
        true
    }

    fn solve_full(&self, b: &mut [f64]) -> bool {
        let n = self.size;
        let m = &self.lu;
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

    /// Solves with nalgebra and with DenseLu (its identity rows' work
    /// skipped where it allows, as the Gauss–Legendre step does); the
    /// results must be the same bits, or (`signed_zeros`) differ at most in
    /// the sign of a zero.
    fn solve_both(n: usize, entries: &[f64], right: &[f64], columns: usize, signed_zeros: bool) {
        let a = DMatrix::from_column_slice(n, n, &entries[..n * n]);
        let b = DMatrix::from_column_slice(n, columns, &right[..n * columns]);
        let expected = a.clone().lu().solve(&b);
        let identity: Vec<usize> = (0..n)
            .filter(|&k| (0..n).all(|c| entries[k + c * n] == if c == k { 1.0 } else { 0.0 }))
            .collect();
        let mut lu = DenseLu::with_identity_rows(n, &identity);
        lu.matrix_mut().copy_from_slice(&entries[..n * n]);
        if !lu.factor_skipping() {
            assert!(!identity.is_empty());
            lu.matrix_mut().copy_from_slice(&entries[..n * n]);
            lu.factor();
        }
        let mut x = right[..n * columns].to_vec();
        let solved = lu.solve(&mut x, columns);
        match expected {
            Some(e) => {
                assert!(solved);
                let same = e.as_slice().iter().zip(&x).all(|(p, q)| {
                    p.to_bits() == q.to_bits()
                        || (p.is_nan() && q.is_nan())
                        || (signed_zeros && *p == 0.0 && *q == 0.0)
                });
                assert!(same, "nalgebra {:?}\nours {:?}", e.as_slice(), x);
            }
            None => assert!(!solved),
        }
    }

    #[test]
    fn singular_and_zero_columns_fail_as_nalgebra_does() {
        solve_both(2, &[0.0, 0.0, 1.0, 2.0], &[1.0, 1.0], 1, false);
        let a = [1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 5.0];
        solve_both(3, &a, &[1.0; 3], 1, false);
        solve_both(1, &[0.0], &[1.0], 1, false);
    }

    #[test]
    fn an_identity_row_below_a_larger_entry_takes_the_full_work() {
        // Row 1 is e_1, but 3 below it in column 1 is the full work's pivot.
        let a = [2.0, 0.0, 1.0, 0.5, 1.0, 3.0, 1.0, 0.0, 4.0];
        solve_both(3, &a, &[1.0, 0.0, 2.0], 1, true);
        solve_both(3, &a, &[1.0, 5.0, 2.0], 1, true);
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
            solve_both(n, &entries, &right, columns, false);
        }

        /// Random matrices with identity rows (the stage equations of
        /// constant entries: the other rows' entries in their columns up to
        /// 1.6, so that some exceed the identity's 1 and the full work
        /// pivots elsewhere) and right-hand sides mostly zero there: the
        /// values of nalgebra's LU, the same bits but for the sign of zeros.
        #[test]
        fn identity_rows_change_at_most_the_sign_of_zeros(
            n in 2usize..=12,
            columns in 1usize..=4,
            units in proptest::collection::vec(proptest::bool::weighted(0.3), 12),
            entries in proptest::collection::vec(entry(), 144),
            right in proptest::collection::vec(-5.0f64..5.0, 48),
            nonzero_on_units in proptest::bool::weighted(0.2),
        ) {
            let mut entries = entries;
            let mut right = right;
            for k in 0..n {
                if !units[k] {
                    continue;
                }
                for c in 0..n {
                    entries[k + c * n] = if c == k { 1.0 } else { 0.0 };
                }
                for r in 0..n {
                    entries[r + k * n] *= 0.53;
                }
                entries[k + k * n] = 1.0;
                if !nonzero_on_units {
                    for c in 0..columns {
                        right[k + c * n] = 0.0;
                    }
                }
            }
            solve_both(n, &entries, &right, columns, true);
        }
    }
}
