//! The working storage of the eigensolver: a dense square matrix of `f64`
//! stored row by row, indexed by `(row, column)`. Plain indexing keeps the
//! inner loops cheap in unoptimised builds; every index the solver uses is
//! below the size it was built with, never a value read from the input.

use std::ops::{Index, IndexMut};

use nalgebra::DMatrix;

/// A dense `n × n` matrix, row-major.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Square {
    size: usize,
    data: Vec<f64>,
}

impl Square {
    /// A copy of the square matrix `a`.
    pub(super) fn from_matrix(a: &DMatrix<f64>) -> Self {
        let size = a.nrows();
        let mut data = Vec::with_capacity(size * size);
        for row in a.row_iter() {
            data.extend(row.iter().copied());
        }
        Square { size, data }
    }

    /// The `size × size` identity.
    pub(super) fn identity(size: usize) -> Self {
        let mut data = vec![0.0; size * size];
        for i in 0..size {
            data[i * size + i] = 1.0;
        }
        Square { size, data }
    }

    /// The number of rows (and columns).
    pub(super) fn size(&self) -> usize {
        self.size
    }

    /// Exchanges rows `a` and `b` in the columns `columns`.
    pub(super) fn swap_rows(&mut self, a: usize, b: usize, columns: std::ops::Range<usize>) {
        if a != b {
            for j in columns {
                self.data.swap(a * self.size + j, b * self.size + j);
            }
        }
    }

    /// Exchanges columns `a` and `b` in the rows `rows`.
    pub(super) fn swap_columns(&mut self, a: usize, b: usize, rows: std::ops::Range<usize>) {
        if a != b {
            for i in rows {
                self.data.swap(i * self.size + a, i * self.size + b);
            }
        }
    }
}

impl Index<(usize, usize)> for Square {
    type Output = f64;

    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        &self.data[i * self.size + j]
    }
}

impl IndexMut<(usize, usize)> for Square {
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        &mut self.data[i * self.size + j]
    }
}
