//! Reduction to upper Hessenberg form by Householder similarity
//! transformations (EISPACK `orthes` and `ortran`, as in JAMA), on rows and
//! columns `low..=high` of a balanced matrix, with the orthogonal transform
//! accumulated so that `A = V H Vᵀ`.

use super::square::Square;

/// Reduces `h` in place to upper Hessenberg form (entries below the first
/// subdiagonal set to zero) and returns the accumulated orthogonal `V`.
pub(super) fn reduce(h: &mut Square, low: usize, high: usize) -> Square {
    let mut ort = householder(h, low, high);
    let v = accumulate(h, &mut ort, low, high);
    clear_below_subdiagonal(h);
    v
}

/// [`reduce`] without `V` (for the eigenvalues alone): the same `h`.
pub(super) fn reduce_values(h: &mut Square, low: usize, high: usize) {
    householder(h, low, high);
    clear_below_subdiagonal(h);
}

/// The Householder sweeps: `h` Hessenberg above its subdiagonal, the
/// vectors kept below it and in the returned `ort`.
fn householder(h: &mut Square, low: usize, high: usize) -> Vec<f64> {
    let n = h.size();
    let mut ort = vec![0.0; n];
    for m in low + 1..high {
        // Scale the column below the subdiagonal to avoid under/overflow.
        let scale: f64 = (m..=high).map(|i| h[(i, m - 1)].abs()).sum();
        if scale == 0.0 {
            continue;
        }
        let mut sum = 0.0;
        for i in (m..=high).rev() {
            let u = h[(i, m - 1)] / scale;
            ort[i] = u;
            sum += u * u;
        }
        let mut g = sum.sqrt();
        if ort[m] > 0.0 {
            g = -g;
        }
        let norm = sum - ort[m] * g;
        ort[m] -= g;
        // H = (I − u uᵀ/norm) H (I − u uᵀ/norm).
        for j in m..n {
            let f = (m..=high).rev().map(|i| ort[i] * h[(i, j)]).sum::<f64>() / norm;
            for i in m..=high {
                h[(i, j)] -= f * ort[i];
            }
        }
        for i in 0..=high {
            let f = (m..=high).rev().map(|j| ort[j] * h[(i, j)]).sum::<f64>() / norm;
            for j in m..=high {
                h[(i, j)] -= f * ort[j];
            }
        }
        ort[m] *= scale;
        h[(m, m - 1)] = scale * g;
    }
    ort
}

/// The orthogonal `V` of the sweeps from their Householder vectors.
fn accumulate(h: &Square, ort: &mut [f64], low: usize, high: usize) -> Square {
    let n = h.size();
    // Accumulate the transformations (Wilkinson's Algorithm 1.2): the
    // Householder vectors are ort[m] and the original column below it.
    let mut v = Square::identity(n);
    for m in (low + 1..high).rev() {
        if h[(m, m - 1)] == 0.0 {
            continue;
        }
        for i in m + 1..=high {
            ort[i] = h[(i, m - 1)];
        }
        for j in m..=high {
            let g = (m..=high).map(|i| ort[i] * v[(i, j)]).sum::<f64>();
            // Double division avoids possible underflow.
            let g = (g / ort[m]) / h[(m, m - 1)];
            for i in m..=high {
                v[(i, j)] += g * ort[i];
            }
        }
    }
    v
}

fn clear_below_subdiagonal(h: &mut Square) {
    let n = h.size();
    for i in 0..n {
        for j in 0..i.saturating_sub(1) {
            h[(i, j)] = 0.0;
        }
    }
}
