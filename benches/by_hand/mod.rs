//! Hand-written Rust of the N-link planar pendulum, the anchor the compiled
//! right-hand side and the whole `vib simulate` process are measured
//! against: the textbook equations with the coefficients precomputed,
//! M_ij = μ_ij l_i l_j cos(q_i − q_j), f_i = −Σ_j μ_ij l_i l_j sin(q_i − q_j)
//! q_j'^2 − μ_ii g l_i sin q_i with μ_ij = Σ_{k ≥ max(i,j)} m_k, one
//! `sin_cos` per pair of links, solved by Cholesky.
#![allow(dead_code)]

use vib::numeric::{NumericError, OdeSystem};

/// Gravity of every benchmark model.
pub const GRAVITY: f64 = 9.81;

/// θ'' = −(g/l) sin θ: the 1-link pendulum with l = 1 m.
pub fn one_link(y: &[f64], dy: &mut [f64]) {
    const G_OVER_L: f64 = GRAVITY / 1.0;
    dy[0] = y[1];
    dy[1] = -G_OVER_L * y[0].sin();
}

/// The N-link pendulum with its constant coefficients.
pub struct Chain<const N: usize> {
    /// μ_ij l_i l_j.
    coefficients: [[f64; N]; N],
    /// μ_ii g l_i.
    gravity: [f64; N],
}

impl<const N: usize> Chain<N> {
    /// The chain of the given masses (kg) and lengths (m).
    pub fn new(masses: &[f64; N], lengths: &[f64; N]) -> Self {
        let mut tail_mass = [0.0; N];
        let mut sum = 0.0;
        for k in (0..N).rev() {
            sum += masses[k];
            tail_mass[k] = sum;
        }
        let mut coefficients = [[0.0; N]; N];
        let mut gravity = [0.0; N];
        for i in 0..N {
            for j in 0..N {
                coefficients[i][j] = tail_mass[i.max(j)] * lengths[i] * lengths[j];
            }
            gravity[i] = tail_mass[i] * GRAVITY * lengths[i];
        }
        Chain {
            coefficients,
            gravity,
        }
    }

    /// y' = f(y) for the state `[q, q']`.
    pub fn rhs(&self, y: &[f64], dy: &mut [f64]) {
        let (q, v) = y.split_at(N);
        let mut mass = [[0.0; N]; N];
        let mut force = [0.0; N];
        for i in 0..N {
            mass[i][i] = self.coefficients[i][i];
            force[i] -= self.gravity[i] * q[i].sin();
            for j in i + 1..N {
                let (sin, cos) = (q[i] - q[j]).sin_cos();
                let c = self.coefficients[i][j];
                mass[i][j] = c * cos;
                mass[j][i] = c * cos;
                force[i] -= c * sin * v[j] * v[j];
                force[j] += c * sin * v[i] * v[i];
            }
        }
        // Cholesky M = L Lᵀ in place (lower triangle), then L z = f, Lᵀ a = z.
        for j in 0..N {
            let d = mass[j][..j]
                .iter()
                .fold(mass[j][j], |d, l| d - l * l)
                .sqrt();
            mass[j][j] = d;
            for i in j + 1..N {
                let s = mass[i][..j]
                    .iter()
                    .zip(&mass[j][..j])
                    .fold(mass[i][j], |s, (a, b)| s - a * b);
                mass[i][j] = s / d;
            }
        }
        for i in 0..N {
            let mut s = force[i];
            for k in 0..i {
                s -= mass[i][k] * force[k];
            }
            force[i] = s / mass[i][i];
        }
        for i in (0..N).rev() {
            let mut s = force[i];
            for k in i + 1..N {
                s -= mass[k][i] * force[k];
            }
            force[i] = s / mass[i][i];
        }
        dy[..N].copy_from_slice(v);
        dy[N..2 * N].copy_from_slice(&force);
    }

    /// Kinetic energy ½ vᵀ M v and potential energy −Σ μ_ii g l_i cos q_i.
    pub fn energies(&self, y: &[f64]) -> (f64, f64) {
        let (q, v) = y.split_at(N);
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for i in 0..N {
            kinetic += 0.5 * self.coefficients[i][i] * v[i] * v[i];
            potential -= self.gravity[i] * q[i].cos();
            for j in i + 1..N {
                kinetic += self.coefficients[i][j] * (q[i] - q[j]).cos() * v[i] * v[j];
            }
        }
        (kinetic, potential)
    }
}

impl<const N: usize> OdeSystem for Chain<N> {
    fn dim(&self) -> usize {
        2 * N
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        Chain::rhs(self, y, dy);
        Ok(())
    }
}

pub mod simulate;
