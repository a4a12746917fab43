//! Forced harmonic response of a linearisation (spec §3.6): the steady
//! state X = (K − Ω²M + iΩC)⁻¹F of one harmonic load, amplitudes and phase
//! lags, a frequency sweep (one complex n×n solve per frequency), and the
//! resonance peaks (refined between samples, with half-power bandwidth and
//! damping estimate) and antiresonances of each output coordinate.
//!
//! The dynamic stiffness and its solve are here; the steady state of
//! `analyze` is [`steady`], the peaks and antiresonances [`peaks`], the
//! frequency sweep of `vib frf` [`sweep`].

mod peaks;
mod steady;
mod sweep;
mod table;
#[cfg(test)]
mod tests;

pub use peaks::{Antiresonance, Peak, peaks_of};
pub use steady::{
    HarmonicLoad, SteadyNote, SteadyState, analyze_steady_state, numeric_loads, steady_state,
};
pub use sweep::{Drive, FrequencySweep, SweepFailure, frequency_sweep};
pub use table::ResponseTable;

use crate::analysis::Named;
use num_complex::Complex64;
use serde::Serialize;

/// M, C, K of a linearisation, row-major, with a work buffer for solves.
#[derive(Debug, Clone)]
pub struct DynamicStiffness {
    n: usize,
    mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    work: Vec<Complex64>,
}

impl DynamicStiffness {
    /// From n×n row-major matrices; `None` when a matrix has the wrong size
    /// or a non-finite entry.
    pub fn new(
        n: usize,
        mass: Vec<f64>,
        damping: Vec<f64>,
        stiffness: Vec<f64>,
    ) -> Option<DynamicStiffness> {
        let size_ok = [&mass, &damping, &stiffness]
            .iter()
            .all(|m| m.len() == n * n && m.iter().all(|v| v.is_finite()));
        size_ok.then(|| DynamicStiffness {
            n,
            mass,
            damping,
            stiffness,
            work: vec![Complex64::new(0.0, 0.0); n * (n + 1)],
        })
    }

    /// From nested rows (as in [`super::Equilibrium`]).
    pub fn from_rows(
        mass: &[Vec<f64>],
        damping: &[Vec<f64>],
        stiffness: &[Vec<f64>],
    ) -> Option<DynamicStiffness> {
        let n = mass.len();
        let flat = |m: &[Vec<f64>]| m.iter().flatten().copied().collect::<Vec<f64>>();
        DynamicStiffness::new(n, flat(mass), flat(damping), flat(stiffness))
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Replaces the matrices (same size), for a linearisation that changes
    /// with the swept parameter.
    pub fn set_matrices(&mut self, mass: &[f64], damping: &[f64], stiffness: &[f64]) {
        let nn = self.n * self.n;
        if mass.len() == nn && damping.len() == nn && stiffness.len() == nn {
            self.mass.copy_from_slice(mass);
            self.damping.copy_from_slice(damping);
            self.stiffness.copy_from_slice(stiffness);
        }
    }

    /// Solves (K − Ω²M + iΩC) X = F into `x` by Gaussian elimination with
    /// partial pivoting; false when the matrix is singular (an undamped
    /// resonance hit exactly) or a value is not finite.
    pub fn solve(&mut self, omega: f64, force: &[Complex64], x: &mut [Complex64]) -> bool {
        let n = self.n;
        if force.len() != n || x.len() != n {
            return false;
        }
        let matrices = (&self.mass[..], &self.damping[..], &self.stiffness[..]);
        let zero = Complex64::new(0.0, 0.0);
        // Small systems work on the stack with their size known to the
        // compiler (unrolled, no bounds checks): the same operations in the
        // same order as any other size, so the same bits.
        match n {
            1 => solve_into(1, matrices, &mut [zero; 2], omega, force, x),
            2 => solve_into(2, matrices, &mut [zero; 6], omega, force, x),
            3 => solve_into(3, matrices, &mut [zero; 12], omega, force, x),
            4 => solve_into(4, matrices, &mut [zero; 20], omega, force, x),
            _ => solve_into(n, matrices, &mut self.work, omega, force, x),
        }
    }
}

/// M, C, K row-major.
type Matrices<'a> = (&'a [f64], &'a [f64], &'a [f64]);

/// [`DynamicStiffness::solve`] with `a` (n·(n + 1) entries) as the
/// augmented matrix [K − Ω²M + iΩC | F].
#[inline(always)]
fn solve_into(
    n: usize,
    (mass, damping, stiffness): Matrices,
    a: &mut [Complex64],
    omega: f64,
    force: &[Complex64],
    x: &mut [Complex64],
) -> bool {
    if a.len() != n * (n + 1)
        || mass.len() != n * n
        || damping.len() != n * n
        || stiffness.len() != n * n
    {
        return false;
    }
    let w = n + 1;
    let omega_sq = omega * omega;
    for i in 0..n {
        for j in 0..n {
            let ij = i * n + j;
            a[i * w + j] = Complex64::new(stiffness[ij] - omega_sq * mass[ij], omega * damping[ij]);
        }
        a[i * w + n] = force[i];
    }
    // |z|² orders the pivots as |z| does without a hypot per entry; a
    // square that overflows or underflows falls back to |z| itself.
    let largest_sq = a.iter().fold(0.0f64, |s, v| s.max(v.norm_sqr()));
    let scale = if largest_sq.is_finite() && largest_sq > 1e-290 {
        largest_sq.sqrt()
    } else {
        a.iter().fold(0.0f64, |s, v| s.max(v.norm()))
    };
    let squares_exact = largest_sq.is_finite() && largest_sq > 1e-290;
    for col in 0..n {
        let mut pivot = col;
        let size = |z: Complex64| {
            if squares_exact {
                z.norm_sqr()
            } else {
                z.norm()
            }
        };
        let mut best = size(a[col * w + col]);
        for row in (col + 1)..n {
            let candidate = size(a[row * w + col]);
            if candidate > best {
                best = candidate;
                pivot = row;
            }
        }
        if !usable_pivot(a[pivot * w + col], squares_exact, scale) {
            return false;
        }
        if pivot != col {
            for j in col..w {
                a.swap(col * w + j, pivot * w + j);
            }
        }
        let inverse = a[col * w + col].inv();
        for row in (col + 1)..n {
            let factor = a[row * w + col] * inverse;
            if factor == Complex64::new(0.0, 0.0) {
                continue;
            }
            for j in col..w {
                let upper = a[col * w + j];
                a[row * w + j] -= factor * upper;
            }
        }
    }
    for i in (0..n).rev() {
        let mut sum = a[i * w + n];
        for j in (i + 1)..n {
            sum -= a[i * w + j] * x[j];
        }
        x[i] = sum / a[i * w + i];
    }
    x.iter().all(|v| v.re.is_finite() && v.im.is_finite())
}

/// |z| > 10⁻³⁰⁰ and |z| > scale·ε: the pivot is not zero against the
/// matrix. Where the squares are exact and decide it with room to spare
/// (|z|² above four times the bound's square, so |z| is twice the bound
/// whatever the rounding), without computing |z|.
fn usable_pivot(z: Complex64, squares_exact: bool, scale: f64) -> bool {
    let bound = scale * f64::EPSILON;
    if squares_exact && bound >= 1e-150 {
        let square = z.norm_sqr();
        if square > 1e-200 && square > 4.0 * bound * bound {
            return true;
        }
    }
    let size = z.norm();
    size > 1e-300 && size > bound
}

/// The complex amplitude F of a·cos(Ωt) + b·sin(Ωt) = Re(F e^(iΩt)): a − ib.
pub fn complex_amplitude(cos: f64, sin: f64) -> Complex64 {
    Complex64::new(cos, -sin)
}

/// arg F_r of the largest component of F (the first of equal ones), the
/// reference of the phase lags.
pub fn reference_phase(force: &[Complex64]) -> f64 {
    let mut best = 0.0;
    let mut phase = 0.0;
    // A zero component is never the largest: no |f| for it.
    for f in force.iter().filter(|f| f.re != 0.0 || f.im != 0.0) {
        let size = f.norm();
        if size > best {
            best = size;
            phase = f.arg();
        }
    }
    phase
}

/// φ = arg F_r − arg X in [0, 2π) (0 where X = 0).
pub fn phase_lag(reference: f64, x: Complex64) -> f64 {
    phase_lag_of(reference, x, x.norm())
}

/// [`phase_lag`] with |X| (`norm`) already known.
pub fn phase_lag_of(reference: f64, x: Complex64, norm: f64) -> f64 {
    if norm == 0.0 {
        return 0.0;
    }
    let lag = (reference - x.arg()).rem_euclid(std::f64::consts::TAU);
    if lag >= std::f64::consts::TAU {
        0.0
    } else {
        lag
    }
}

/// The amplitude and phase lag of each coordinate at one frequency (the
/// `frequencies` entries of `steady_state` and the `rows` of `vib frf`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseRow {
    /// Ω in rad/s (with `frf --param`, the parameter's value in SI).
    pub omega: f64,
    /// |X| per coordinate.
    pub amplitude: Named<f64>,
    /// Phase lag per coordinate (rad, in [0, 2π)).
    pub phase_lag: Named<f64>,
}

impl ResponseRow {
    /// A row from (name, |X|, φ) triples, one per distinct coordinate.
    pub fn new<'a>(omega: f64, values: impl IntoIterator<Item = (&'a str, f64, f64)>) -> Self {
        let mut amplitude = Named::new();
        let mut phase_lag = Named::new();
        for (name, a, p) in values {
            // + 0.0: −0 is reported as 0.
            amplitude.push_distinct(name, a + 0.0);
            phase_lag.push_distinct(name, p + 0.0);
        }
        ResponseRow {
            omega,
            amplitude,
            phase_lag,
        }
    }
}
