//! The Francis double-shift QR iteration (EISPACK `hqr2`, as in JAMA,
//! public domain): an upper Hessenberg matrix to real Schur form (upper
//! quasi-triangular, with 2×2 blocks for complex pairs), the orthogonal
//! transforms accumulated into `V`. Exceptional shifts break cycles; a
//! bounded number of iterations per eigenvalue makes a failure an answer
//! (`None`) instead of a hang.

use super::square::Square;

/// QR sweeps allowed for one eigenvalue (or pair) before giving up.
const ITERATIONS_PER_EIGENVALUE: usize = 120;

/// The eigenvalues read off the real Schur form: `re[k] + i·im[k]`, a
/// complex pair at positions k, k+1 with `im[k] > 0` and `im[k+1] < 0`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct SchurValues {
    /// Real parts.
    pub(super) re: Vec<f64>,
    /// Imaginary parts.
    pub(super) im: Vec<f64>,
    /// The sum of the sizes of the Hessenberg entries (the scale of
    /// negligible quantities in the back-substitution).
    pub(super) norm: f64,
}

/// Reduces the Hessenberg matrix `h` (rows and columns outside
/// `low..=high` already triangular) to real Schur form in place, updating
/// `v` where given (`h` and the values do not depend on it). `None` where
/// the iteration does not converge.
pub(super) fn real_schur(
    h: &mut Square,
    mut v: Option<&mut Square>,
    low: usize,
    high: usize,
) -> Option<SchurValues> {
    let nn = h.size();
    let eps = f64::EPSILON;
    let mut re = vec![0.0; nn];
    let mut im = vec![0.0; nn];
    let mut exshift = 0.0;
    let mut norm = 0.0;
    for i in 0..nn {
        if i < low || i > high {
            re[i] = h[(i, i)];
        }
        for j in i.saturating_sub(1)..nn {
            norm += h[(i, j)].abs();
        }
    }
    let mut iter = 0;
    // The last row of the unreduced window.
    let mut n = high;
    loop {
        // Look for a single small subdiagonal element.
        let mut l = n;
        while l > low {
            let mut s = h[(l - 1, l - 1)].abs() + h[(l, l)].abs();
            if s == 0.0 {
                s = norm;
            }
            if h[(l, l - 1)].abs() < eps * s {
                break;
            }
            l -= 1;
        }
        if l == n {
            // One root.
            h[(n, n)] += exshift;
            re[n] = h[(n, n)];
            im[n] = 0.0;
            iter = 0;
            if n == low {
                break;
            }
            n -= 1;
        } else if l + 1 == n {
            // Two roots.
            let w = h[(n, n - 1)] * h[(n - 1, n)];
            let p = (h[(n - 1, n - 1)] - h[(n, n)]) / 2.0;
            let q = p * p + w;
            let mut z = q.abs().sqrt();
            h[(n, n)] += exshift;
            h[(n - 1, n - 1)] += exshift;
            let x = h[(n, n)];
            if q >= 0.0 {
                // A real pair: rotate the block to triangular form.
                z = if p >= 0.0 { p + z } else { p - z };
                re[n - 1] = x + z;
                re[n] = re[n - 1];
                if z != 0.0 {
                    re[n] = x - w / z;
                }
                im[n - 1] = 0.0;
                im[n] = 0.0;
                let x = h[(n, n - 1)];
                let s = x.abs() + z.abs();
                let (p, q) = (x / s, z / s);
                let r = (p * p + q * q).sqrt();
                let (p, q) = (p / r, q / r);
                for j in n - 1..nn {
                    let z = h[(n - 1, j)];
                    h[(n - 1, j)] = q * z + p * h[(n, j)];
                    h[(n, j)] = q * h[(n, j)] - p * z;
                }
                for i in 0..=n {
                    let z = h[(i, n - 1)];
                    h[(i, n - 1)] = q * z + p * h[(i, n)];
                    h[(i, n)] = q * h[(i, n)] - p * z;
                }
                if let Some(v) = v.as_deref_mut() {
                    for i in low..=high {
                        let z = v[(i, n - 1)];
                        v[(i, n - 1)] = q * z + p * v[(i, n)];
                        v[(i, n)] = q * v[(i, n)] - p * z;
                    }
                }
            } else {
                // A complex pair, kept as a 2×2 block.
                re[n - 1] = x + p;
                re[n] = x + p;
                im[n - 1] = z;
                im[n] = -z;
            }
            iter = 0;
            if n < low + 2 {
                break;
            }
            n -= 2;
        } else {
            // No convergence yet: form the shift.
            let mut x = h[(n, n)];
            let mut y = h[(n - 1, n - 1)];
            let mut w = h[(n, n - 1)] * h[(n - 1, n)];
            if iter % 40 == 10 {
                // Wilkinson's original ad hoc shift.
                exshift += x;
                for i in low..=n {
                    h[(i, i)] -= x;
                }
                let s = h[(n, n - 1)].abs() + h[(n - 1, n - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            if iter % 40 == 30 {
                // MATLAB's ad hoc shift.
                let s = (y - x) / 2.0;
                let s = s * s + w;
                if s > 0.0 {
                    let mut s = s.sqrt();
                    if y < x {
                        s = -s;
                    }
                    let s = x - w / ((y - x) / 2.0 + s);
                    for i in low..=n {
                        h[(i, i)] -= s;
                    }
                    exshift += s;
                    x = 0.964;
                    y = x;
                    w = x;
                }
            }
            iter += 1;
            if iter > ITERATIONS_PER_EIGENVALUE || !exshift.is_finite() {
                return None;
            }
            // Look for two consecutive small subdiagonal elements.
            let mut m = n - 2;
            let first = loop {
                let z = h[(m, m)];
                let r = x - z;
                let s = y - z;
                let p = (r * s - w) / h[(m + 1, m)] + h[(m, m + 1)];
                let q = h[(m + 1, m + 1)] - z - r - s;
                let r = h[(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                let (p, q, r) = (p / s, q / s, r / s);
                if m == l {
                    break [p, q, r];
                }
                let left = h[(m, m - 1)].abs() * (q.abs() + r.abs());
                let right =
                    eps * (p.abs() * (h[(m - 1, m - 1)].abs() + z.abs() + h[(m + 1, m + 1)].abs()));
                if left < right {
                    break [p, q, r];
                }
                m -= 1;
            };
            for i in m + 2..=n {
                h[(i, i - 2)] = 0.0;
                if i > m + 2 {
                    h[(i, i - 3)] = 0.0;
                }
            }
            double_step(h, v.as_deref_mut(), first, (l, m, n), (low, high));
        }
    }
    Some(SchurValues { re, im, norm })
}

/// One double-shift QR step on rows `l..=n`, starting at row `m` with the
/// first column `(p, q, r)` of the shifted product, by Householder
/// reflections of size 3 chasing the bulge down the subdiagonal.
fn double_step(
    h: &mut Square,
    mut v: Option<&mut Square>,
    first: [f64; 3],
    (l, m, n): (usize, usize, usize),
    (low, high): (usize, usize),
) {
    let nn = h.size();
    let [mut p, mut q, mut r] = first;
    let mut x = 0.0;
    for k in m..n {
        let notlast = k + 1 != n;
        if k != m {
            p = h[(k, k - 1)];
            q = h[(k + 1, k - 1)];
            r = if notlast { h[(k + 2, k - 1)] } else { 0.0 };
            x = p.abs() + q.abs() + r.abs();
            if x == 0.0 {
                continue;
            }
            p /= x;
            q /= x;
            r /= x;
        }
        let mut s = (p * p + q * q + r * r).sqrt();
        if p < 0.0 {
            s = -s;
        }
        if s == 0.0 {
            continue;
        }
        if k != m {
            h[(k, k - 1)] = -s * x;
        } else if l != m {
            h[(k, k - 1)] = -h[(k, k - 1)];
        }
        p += s;
        let x = p / s;
        let y = q / s;
        let z = r / s;
        q /= p;
        r /= p;
        // Row modification.
        for j in k..nn {
            let mut p = h[(k, j)] + q * h[(k + 1, j)];
            if notlast {
                p += r * h[(k + 2, j)];
                h[(k + 2, j)] -= p * z;
            }
            h[(k, j)] -= p * x;
            h[(k + 1, j)] -= p * y;
        }
        // Column modification.
        for i in 0..=n.min(k + 3) {
            let mut p = x * h[(i, k)] + y * h[(i, k + 1)];
            if notlast {
                p += z * h[(i, k + 2)];
                h[(i, k + 2)] -= p * r;
            }
            h[(i, k)] -= p;
            h[(i, k + 1)] -= p * q;
        }
        // Accumulate the transformation.
        if let Some(v) = v.as_deref_mut() {
            for i in low..=high {
                let mut p = x * v[(i, k)] + y * v[(i, k + 1)];
                if notlast {
                    p += z * v[(i, k + 2)];
                    v[(i, k + 2)] -= p * r;
                }
                v[(i, k)] -= p;
                v[(i, k + 1)] -= p * q;
            }
        }
    }
}
