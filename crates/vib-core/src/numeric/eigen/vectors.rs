//! Eigenvectors from the real Schur form (the back-substitution of EISPACK
//! `hqr2`, as in JAMA): eigenvectors of the quasi-triangular `T`, turned
//! into eigenvectors of the Hessenberg matrix's original by `V`, and read
//! out as complex columns (a complex pair from a real and an imaginary
//! part).

use nalgebra::DMatrix;
use num_complex::Complex64;

use super::schur::SchurValues;
use super::square::Square;

/// Overwrites `v` with the eigenvectors of `V T Vᵀ` in real storage: for a
/// real eigenvalue `k` column `k`; for a complex pair `k, k+1` (positive
/// imaginary part first) the real and imaginary parts of the vector of
/// `values[k]` in columns `k` and `k+1`. `t` (the Schur form) is consumed
/// as workspace.
pub(super) fn schur_vectors(
    t: &mut Square,
    v: &mut Square,
    values: &SchurValues,
    low: usize,
    high: usize,
) {
    let nn = t.size();
    let norm = values.norm;
    if norm == 0.0 {
        return;
    }
    let (d, e) = (&values.re, &values.im);
    for n in (0..nn).rev() {
        let q = e[n];
        if q == 0.0 {
            real_vector(t, d, e, n, norm);
        } else if q < 0.0 && n > 0 {
            complex_vector(t, d, e, n, norm);
        }
    }
    // Vectors of the roots isolated by balancing.
    for i in (0..nn).filter(|&i| i < low || i > high) {
        for j in i..nn {
            v[(i, j)] = t[(i, j)];
        }
    }
    // Back-transformation: V times the vectors of T.
    for j in (low..nn).rev() {
        for i in low..=high {
            let z: f64 = (low..=j.min(high)).map(|k| v[(i, k)] * t[(k, j)]).sum();
            v[(i, j)] = z;
        }
    }
}

/// Column `n` of `t` becomes the eigenvector of the real eigenvalue `d[n]`.
fn real_vector(t: &mut Square, d: &[f64], e: &[f64], n: usize, norm: f64) {
    let eps = f64::EPSILON;
    let p = d[n];
    let mut l = n;
    t[(n, n)] = 1.0;
    // (w, r) of the row below, when it is the second row of a 2×2 block.
    let (mut z, mut s) = (0.0, 0.0);
    for i in (0..n).rev() {
        let w = t[(i, i)] - p;
        let r: f64 = (l..=n).map(|j| t[(i, j)] * t[(j, n)]).sum();
        if e[i] < 0.0 {
            z = w;
            s = r;
            continue;
        }
        l = i;
        if e[i] == 0.0 {
            t[(i, n)] = if w != 0.0 { -r / w } else { -r / (eps * norm) };
        } else {
            // Solve the real 2×2 system of a complex block.
            let x = t[(i, i + 1)];
            let y = t[(i + 1, i)];
            let q = (d[i] - p) * (d[i] - p) + e[i] * e[i];
            let value = (x * s - z * r) / q;
            t[(i, n)] = value;
            t[(i + 1, n)] = if x.abs() > z.abs() {
                (-r - w * value) / x
            } else {
                (-s - y * value) / z
            };
        }
        // Overflow control.
        let size = t[(i, n)].abs();
        if (eps * size) * size > 1.0 {
            for j in i..=n {
                t[(j, n)] /= size;
            }
        }
    }
}

/// Columns `n − 1` and `n` of `t` become the real and imaginary parts of
/// the eigenvector of `d[n−1] + i·e[n−1]` (the pair's positive member).
fn complex_vector(t: &mut Square, d: &[f64], e: &[f64], n: usize, norm: f64) {
    let eps = f64::EPSILON;
    let p = d[n];
    let q = e[n];
    let mut l = n - 1;
    // The last component is imaginary, so the block is triangular.
    if t[(n, n - 1)].abs() > t[(n - 1, n)].abs() {
        t[(n - 1, n - 1)] = q / t[(n, n - 1)];
        t[(n - 1, n)] = -(t[(n, n)] - p) / t[(n, n - 1)];
    } else {
        let c = cdiv(0.0, -t[(n - 1, n)], t[(n - 1, n - 1)] - p, q);
        t[(n - 1, n - 1)] = c.0;
        t[(n - 1, n)] = c.1;
    }
    t[(n, n - 1)] = 0.0;
    t[(n, n)] = 1.0;
    let (mut z, mut r, mut s) = (0.0, 0.0, 0.0);
    for i in (0..n - 1).rev() {
        let mut ra = 0.0;
        let mut sa = 0.0;
        for j in l..=n {
            ra += t[(i, j)] * t[(j, n - 1)];
            sa += t[(i, j)] * t[(j, n)];
        }
        let w = t[(i, i)] - p;
        if e[i] < 0.0 {
            z = w;
            r = ra;
            s = sa;
            continue;
        }
        l = i;
        if e[i] == 0.0 {
            let c = cdiv(-ra, -sa, w, q);
            t[(i, n - 1)] = c.0;
            t[(i, n)] = c.1;
        } else {
            // Solve the complex 2×2 system of a complex block.
            let x = t[(i, i + 1)];
            let y = t[(i + 1, i)];
            let mut vr = (d[i] - p) * (d[i] - p) + e[i] * e[i] - q * q;
            let vi = (d[i] - p) * 2.0 * q;
            if vr == 0.0 && vi == 0.0 {
                vr = eps * norm * (w.abs() + q.abs() + x.abs() + y.abs() + z.abs());
            }
            let c = cdiv(x * r - z * ra + q * sa, x * s - z * sa - q * ra, vr, vi);
            t[(i, n - 1)] = c.0;
            t[(i, n)] = c.1;
            if x.abs() > z.abs() + q.abs() {
                t[(i + 1, n - 1)] = (-ra - w * t[(i, n - 1)] + q * t[(i, n)]) / x;
                t[(i + 1, n)] = (-sa - w * t[(i, n)] - q * t[(i, n - 1)]) / x;
            } else {
                let c = cdiv(-r - y * t[(i, n - 1)], -s - y * t[(i, n)], z, q);
                t[(i + 1, n - 1)] = c.0;
                t[(i + 1, n)] = c.1;
            }
        }
        // Overflow control.
        let size = t[(i, n - 1)].abs().max(t[(i, n)].abs());
        if (eps * size) * size > 1.0 {
            for j in i..=n {
                t[(j, n - 1)] /= size;
                t[(j, n)] /= size;
            }
        }
    }
}

/// The complex quotient (xr + i·xi) / (yr + i·yi) by Smith's method.
fn cdiv(xr: f64, xi: f64, yr: f64, yi: f64) -> (f64, f64) {
    if yr.abs() > yi.abs() {
        let r = yi / yr;
        let d = yr + r * yi;
        ((xr + r * xi) / d, (xi - r * xr) / d)
    } else {
        let r = yr / yi;
        let d = yi + r * yr;
        ((r * xr + xi) / d, (r * xi - xr) / d)
    }
}

/// The eigenvectors as complex columns from their real storage (see
/// [`schur_vectors`]): a complex pair `k, k+1` gets `u + i·w` and `u − i·w`.
pub(super) fn complex_columns(v: &Square, im: &[f64]) -> DMatrix<Complex64> {
    let n = v.size();
    let mut columns = DMatrix::<Complex64>::zeros(n, n);
    let mut k = 0;
    while k < n {
        let positive = im.get(k).is_some_and(|&value| value > 0.0) && k + 1 < n;
        if positive {
            for i in 0..n {
                let z = Complex64::new(v[(i, k)], v[(i, k + 1)]);
                columns[(i, k)] = z;
                columns[(i, k + 1)] = z.conj();
            }
            k += 2;
        } else {
            for i in 0..n {
                columns[(i, k)] = Complex64::new(v[(i, k)], 0.0);
            }
            k += 1;
        }
    }
    columns
}
