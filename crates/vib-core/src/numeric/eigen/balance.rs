//! Balancing (EISPACK `balanc` and `balbak`): a permutation that isolates
//! eigenvalues already exposed by zero rows and columns, then a diagonal
//! similarity by powers of 2 (exact in floating point) that makes each
//! remaining row and column of comparable size. State matrices such as
//! `[0 I; -M⁻¹K -M⁻¹C]` with k = 1e6 and m = 1e3 are badly scaled, and the
//! QR iteration's accuracy is relative to the matrix norm.

use super::square::Square;

/// At most this many balancing sweeps; the scaling is only a
/// preconditioner, so stopping early is harmless.
const MAX_SWEEPS: usize = 200;
/// A scale factor stays within [SMALLEST, 1/SMALLEST] (LAPACK's guard).
const SMALLEST: f64 = f64::MIN_POSITIVE / f64::EPSILON;

/// How a matrix was balanced: rows and columns `low..=high` hold the part
/// left for the QR iteration (the others are in triangular position), with
/// the diagonal scale of each row and the exchange made at each position.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Balance {
    /// The first row of the unreduced part.
    pub(super) low: usize,
    /// The last row of the unreduced part.
    pub(super) high: usize,
    /// The scale of row `i` (1 outside `low..=high`).
    scale: Vec<f64>,
    /// Position `i` outside `low..=high` was exchanged with `exchanged[i]`.
    exchanged: Vec<usize>,
}

/// Balances the non-empty square matrix `a` in place.
pub(super) fn balance(a: &mut Square) -> Balance {
    let n = a.size();
    let mut scale = vec![1.0; n];
    let mut exchanged: Vec<usize> = (0..n).collect();
    let mut low = 0;
    let mut high = n.saturating_sub(1);
    // Rows whose off-diagonal entries in columns 0..=high are all zero
    // isolate an eigenvalue: push them to the bottom.
    loop {
        let isolated = (0..=high)
            .rev()
            .find(|&j| (0..=high).all(|i| i == j || a[(j, i)] == 0.0));
        let Some(j) = isolated else { break };
        exchanged[high] = j;
        exchange(a, j, high, low, high);
        if high == 0 {
            return Balance {
                low,
                high,
                scale,
                exchanged,
            };
        }
        high -= 1;
    }
    // Columns whose off-diagonal entries in rows low..=high are all zero:
    // push them to the left.
    while low < high {
        let isolated = (low..=high).find(|&j| (low..=high).all(|i| i == j || a[(i, j)] == 0.0));
        let Some(j) = isolated else { break };
        exchanged[low] = j;
        exchange(a, j, low, low, high);
        low += 1;
    }
    // Scale rows and columns low..=high by powers of 2 until no row's and
    // column's summed sizes improve by 5 %.
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in low..=high {
            let mut column = 0.0;
            let mut row = 0.0;
            for j in low..=high {
                if j != i {
                    column += a[(j, i)].abs();
                    row += a[(i, j)].abs();
                }
            }
            // Zero sums need no balance; sums that overflow cannot be
            // balanced by the loops below (they would never end).
            if column == 0.0 || row == 0.0 || !(column + row).is_finite() {
                continue;
            }
            let sum = column + row;
            let mut factor = 1.0;
            let mut scaled_column = column;
            while scaled_column < row / 2.0 {
                factor *= 2.0;
                scaled_column *= 4.0;
            }
            while scaled_column >= row * 2.0 {
                factor /= 2.0;
                scaled_column /= 4.0;
            }
            if (scaled_column + row) / factor >= 0.95 * sum {
                continue;
            }
            if factor < 1.0 && scale[i] < 1.0 && factor * scale[i] <= SMALLEST {
                continue;
            }
            if factor > 1.0 && scale[i] > 1.0 && scale[i] >= 1.0 / (SMALLEST * factor) {
                continue;
            }
            scale[i] *= factor;
            changed = true;
            for j in low..n {
                a[(i, j)] /= factor;
            }
            for j in 0..=high {
                a[(j, i)] *= factor;
            }
        }
        if !changed {
            break;
        }
    }
    Balance {
        low,
        high,
        scale,
        exchanged,
    }
}

/// Exchanges row and column `j` with `m`, in the part of the matrix that is
/// not already zero (rows 0..=high of the columns, columns low.. of the rows).
fn exchange(a: &mut Square, j: usize, m: usize, low: usize, high: usize) {
    let n = a.size();
    a.swap_columns(j, m, 0..high + 1);
    a.swap_rows(j, m, low..n);
}

impl Balance {
    /// Turns eigenvectors (columns of `vectors`, real storage) of the
    /// balanced matrix into eigenvectors of the original (EISPACK `balbak`).
    pub(super) fn back_transform(&self, vectors: &mut Square) {
        let n = vectors.size();
        for i in self.low..=self.high {
            let Some(&factor) = self.scale.get(i) else {
                continue;
            };
            for j in 0..n {
                vectors[(i, j)] *= factor;
            }
        }
        let positions = (0..self.low).rev().chain(self.high + 1..n);
        for i in positions {
            if let Some(&k) = self.exchanged.get(i) {
                vectors.swap_rows(i, k, 0..n);
            }
        }
    }
}
