//! One period of the full equations in the normalised time τ = t/T ∈ [0, 1],
//! with the unknowns of a shooting problem appended to the state as
//! constants, so that the flow's sensitivity Φ also gives the derivatives
//! with respect to them (the variational equations carry them exactly):
//!
//! - free motion: z = [q, v, T, ε], q' = T v, v' = T (q'' − ε v); ε is the
//!   unfolding dissipation that makes the conservative family's periodic
//!   boundary problem regular (a periodic orbit exists only at ε = 0);
//! - forced motion: z = [q, v, Ω], T = 2π/Ω, t = τ T, q' = T v, v' = T q''.
//!
//! The appended entries are held scaled (physical = factor × entry) so that
//! they are of the state's size and the flow's relative tolerance applies
//! to the state itself. Also here: the extremes of a coordinate over the
//! orbit (quintic Hermite interpolation between the flow's steps, from q,
//! q' and q'' at both ends) and its first harmonic.

use num_complex::Complex64;

use crate::mechanics::full_jacobian::FullEquations;
use crate::numeric::NumericError;
use crate::numeric::variational::{
    Flow, FlowError, FlowOptions, JacobianSystem, flow, flow_error, flow_unchecked,
};

/// Which periodic problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OrbitKind {
    /// Free motion: the appended entries are T and ε.
    Free,
    /// Forced motion: the appended entry is Ω (also the equations' parameter).
    Forced,
}

/// The full equations as a [`JacobianSystem`] in τ.
pub struct OrbitSystem<'e> {
    equations: &'e mut FullEquations,
    kind: OrbitKind,
    n: usize,
    /// physical = factor × entry for each appended entry.
    pub factors: [f64; 2],
    motion: Vec<f64>,
    mass: Vec<f64>,
    derivatives: Vec<f64>,
    acceleration: Vec<f64>,
    /// Scratch of the solves with M: its factors and ∂q''/∂x.
    factors_work: Vec<f64>,
    da: Vec<f64>,
    /// The last few solved accelerations (a step's Jacobians are taken at
    /// the stages its right-hand side was last evaluated at).
    recent: Recent,
    /// The steps the last flow needed (the next starts at half of them).
    pub(crate) steps: usize,
}

impl<'e> OrbitSystem<'e> {
    /// The system of `equations` for `kind` with the appended entries'
    /// factors.
    pub fn new(equations: &'e mut FullEquations, kind: OrbitKind, factors: [f64; 2]) -> Self {
        let n = equations.n();
        OrbitSystem {
            equations,
            kind,
            n,
            factors,
            motion: vec![0.0; n * n + n],
            mass: vec![0.0; n * n],
            derivatives: vec![0.0; 2 * n * n + 2 * n],
            acceleration: vec![0.0; n],
            factors_work: vec![0.0; n * n],
            da: vec![0.0; n * (2 * n + 2)],
            recent: Recent::new(n),
            steps: 64,
        }
    }

    /// The number of appended entries.
    pub fn extras(&self) -> usize {
        match self.kind {
            OrbitKind::Free => 2,
            OrbitKind::Forced => 1,
        }
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.n
    }

    /// (T, ε, Ω) of an augmented state.
    fn constants(&self, z: &[f64]) -> (f64, f64, f64) {
        let n = self.n;
        match self.kind {
            OrbitKind::Free => (
                self.factors[0] * z[2 * n],
                self.factors[1] * z[2 * n + 1],
                0.0,
            ),
            OrbitKind::Forced => {
                let omega = self.factors[0] * z[2 * n];
                (2.0 * std::f64::consts::PI / omega, 0.0, omega)
            }
        }
    }

    /// Solves M q'' = f at (t, q, v) into `self.acceleration`, leaving M
    /// in `self.mass`.
    fn accelerate(&mut self, t: f64, q: &[f64], v: &[f64], p: f64) -> Result<(), NumericError> {
        let n = self.n;
        self.equations.motion(t, q, v, p, &mut self.motion);
        self.mass.copy_from_slice(&self.motion[..n * n]);
        self.acceleration.copy_from_slice(&self.motion[n * n..]);
        self.factors_work.copy_from_slice(&self.mass);
        if !solve_in_place(n, &mut self.factors_work, &mut self.acceleration, 1)
            || self.acceleration.iter().any(|x| !x.is_finite())
        {
            return Err(NumericError::SingularMassMatrix {
                t,
                state: q.iter().chain(v).copied().collect(),
            });
        }
        Ok(())
    }

    /// As [`OrbitSystem::accelerate`], remembered for [`OrbitSystem::recall`].
    fn accelerate_and_keep(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: f64,
    ) -> Result<(), NumericError> {
        self.accelerate(t, q, v, p)?;
        self.recent.keep(t, q, v, p, &self.mass, &self.acceleration);
        Ok(())
    }

    /// As [`OrbitSystem::accelerate`], from what the right-hand side last
    /// solved where it was at the same inputs.
    fn recall(&mut self, t: f64, q: &[f64], v: &[f64], p: f64) -> Result<(), NumericError> {
        if self
            .recent
            .find(t, q, v, p, &mut self.mass, &mut self.acceleration)
        {
            return Ok(());
        }
        self.accelerate(t, q, v, p)
    }

    /// The flow options of one period: `min_steps` half the last flow's steps.
    fn period_options(&self) -> FlowOptions {
        FlowOptions {
            rtol: 1e-10,
            atol: 1e-14,
            min_steps: (self.steps / 2).max(64),
            max_steps: 1 << 17,
            keep_states: true,
        }
    }

    /// The flow over one period from `z0`, keeping the states.
    pub fn period(&mut self, z0: &[f64]) -> Result<Flow, FlowError> {
        let options = self.period_options();
        let result = flow(self, 0.0, 1.0, z0, &options)?;
        self.steps = result.steps;
        Ok(result)
    }

    /// [`OrbitSystem::period`]'s finer pass alone (the steps it would try
    /// first), without the error estimate: for Newton's iterates, the one
    /// kept checked by [`OrbitSystem::period_accurate`].
    pub fn period_unchecked(&mut self, z0: &[f64]) -> Result<Flow, FlowError> {
        let options = self.period_options();
        let result = flow_unchecked(self, 0.0, 1.0, z0, 2 * options.min_steps, &options)?;
        self.steps = result.steps;
        Ok(result)
    }

    /// Whether `fine`, a flow from `z0` of [`OrbitSystem::period_unchecked`],
    /// passes [`OrbitSystem::period`]'s error estimate; where not, the next
    /// period takes twice the steps (as `period` would have).
    pub fn period_accurate(&mut self, z0: &[f64], fine: &Flow) -> Result<bool, FlowError> {
        let options = self.period_options();
        let error = flow_error(self, 0.0, 1.0, z0, fine, &options)?;
        if error <= options.rtol {
            return Ok(true);
        }
        if fine.steps * 2 > options.max_steps {
            return Err(FlowError::Tolerance {
                rtol: options.rtol,
                steps: fine.steps,
                error,
            });
        }
        self.steps = fine.steps * 2;
        Ok(false)
    }

    /// q, dq/dτ and d²q/dτ² of coordinate j at an augmented state.
    pub fn derivatives_of(
        &mut self,
        tau: f64,
        z: &[f64],
        j: usize,
    ) -> Result<[f64; 3], NumericError> {
        let n = self.n;
        let (period, epsilon, omega) = self.constants(z);
        let (q, rest) = z.split_at(n);
        let v = &rest[..n];
        self.accelerate(tau * period, q, v, omega)?;
        let velocity = period * v[j];
        let acceleration = period * period * (self.acceleration[j] - epsilon * v[j]);
        Ok([q[j], velocity, acceleration])
    }
}

impl JacobianSystem for OrbitSystem<'_> {
    fn dim(&self) -> usize {
        2 * self.n + self.extras()
    }

    fn constant_entries(&self) -> usize {
        self.extras()
    }

    fn rhs(&mut self, tau: f64, z: &[f64], dz: &mut [f64]) -> Result<(), NumericError> {
        let n = self.n;
        let (period, epsilon, omega) = self.constants(z);
        let (q, rest) = z.split_at(n);
        let v = &rest[..n];
        self.accelerate_and_keep(tau * period, q, v, omega)?;
        for i in 0..n {
            dz[i] = period * v[i];
            dz[n + i] = period * (self.acceleration[i] - epsilon * v[i]);
        }
        for e in &mut dz[2 * n..] {
            *e = 0.0;
        }
        Ok(())
    }

    fn jacobian(&mut self, tau: f64, z: &[f64], jacobian: &mut [f64]) -> Result<(), NumericError> {
        let n = self.n;
        let d = self.dim();
        let (period, epsilon, omega) = self.constants(z);
        let t = tau * period;
        let (q, rest) = z.split_at(n);
        let v = &rest[..n];
        self.recall(t, q, v, omega)?;
        self.equations
            .derivatives(t, q, v, &self.acceleration, omega, &mut self.derivatives);
        let nn = n * n;
        // ∂q''/∂x = −M⁻¹ ∂E/∂x, column blocks q (n), v (n), t, p.
        let width = 2 * n + 2;
        let da = &mut self.da;
        for i in 0..n {
            for k in 0..n {
                da[i * width + k] = -self.derivatives[i * n + k];
                da[i * width + n + k] = -self.derivatives[nn + i * n + k];
            }
            da[i * width + 2 * n] = -self.derivatives[2 * nn + i];
            da[i * width + 2 * n + 1] = -self.derivatives[2 * nn + n + i];
        }
        self.factors_work.copy_from_slice(&self.mass);
        if !solve_in_place(n, &mut self.factors_work, da, width) {
            return Err(NumericError::SingularMassMatrix {
                t,
                state: z[..2 * n].to_vec(),
            });
        }
        let da = |i: usize, c: usize| da[i * width + c];
        jacobian.fill(0.0);
        for i in 0..n {
            jacobian[i * d + n + i] = period;
            for k in 0..n {
                jacobian[(n + i) * d + k] = period * da(i, k);
                jacobian[(n + i) * d + n + k] = period * da(i, n + k);
            }
            jacobian[(n + i) * d + n + i] -= period * epsilon;
        }
        let a = &self.acceleration;
        match self.kind {
            OrbitKind::Free => {
                let [f_period, f_epsilon] = self.factors;
                for i in 0..n {
                    jacobian[i * d + 2 * n] = f_period * v[i];
                    jacobian[(n + i) * d + 2 * n] = f_period * (a[i] - epsilon * v[i]);
                    jacobian[(n + i) * d + 2 * n + 1] = -f_epsilon * period * v[i];
                }
            }
            OrbitKind::Forced => {
                // T = 2π/Ω, t = τT: dT/dΩ = −T/Ω, ∂t/∂Ω = −t/Ω.
                let f = self.factors[0];
                let dperiod = -period / omega;
                for i in 0..n {
                    jacobian[i * d + 2 * n] = f * dperiod * v[i];
                    let da_domega = da(i, 2 * n) * (-t / omega) + da(i, 2 * n + 1);
                    jacobian[(n + i) * d + 2 * n] = f * (dperiod * a[i] + period * da_domega);
                }
            }
        }
        Ok(())
    }
}

/// How many solved accelerations [`Recent`] keeps: a Gauss–Legendre step's stages.
const RECENT: usize = 3;

/// The last [`RECENT`] solutions of M q'' = f, by their inputs (t, q, v, p)
/// compared bit for bit, so that a hit gives exactly what solving again would.
struct Recent {
    n: usize,
    /// Per slot: t, q, v, p (2n + 2).
    keys: Vec<f64>,
    mass: Vec<f64>,
    acceleration: Vec<f64>,
    filled: usize,
    next: usize,
}

impl Recent {
    fn new(n: usize) -> Recent {
        Recent {
            n,
            keys: vec![0.0; RECENT * (2 * n + 2)],
            mass: vec![0.0; RECENT * n * n],
            acceleration: vec![0.0; RECENT * n],
            filled: 0,
            next: 0,
        }
    }

    fn matches(key: &[f64], t: f64, q: &[f64], v: &[f64], p: f64) -> bool {
        let same = |a: &f64, b: &f64| a.to_bits() == b.to_bits();
        let n = q.len();
        same(&key[0], &t)
            && same(&key[2 * n + 1], &p)
            && key[1..=n].iter().zip(q).all(|(a, b)| same(a, b))
            && key[n + 1..=2 * n].iter().zip(v).all(|(a, b)| same(a, b))
    }

    /// Copies the kept M and q'' of (t, q, v, p) out; false when not kept.
    fn find(&self, t: f64, q: &[f64], v: &[f64], p: f64, mass: &mut [f64], a: &mut [f64]) -> bool {
        let (n, width) = (self.n, 2 * self.n + 2);
        for slot in 0..self.filled {
            if Recent::matches(&self.keys[slot * width..(slot + 1) * width], t, q, v, p) {
                mass.copy_from_slice(&self.mass[slot * n * n..(slot + 1) * n * n]);
                a.copy_from_slice(&self.acceleration[slot * n..(slot + 1) * n]);
                return true;
            }
        }
        false
    }

    fn keep(&mut self, t: f64, q: &[f64], v: &[f64], p: f64, mass: &[f64], a: &[f64]) {
        let (n, width, slot) = (self.n, 2 * self.n + 2, self.next);
        let key = &mut self.keys[slot * width..(slot + 1) * width];
        key[0] = t;
        key[1..=n].copy_from_slice(q);
        key[n + 1..=2 * n].copy_from_slice(v);
        key[2 * n + 1] = p;
        self.mass[slot * n * n..(slot + 1) * n * n].copy_from_slice(mass);
        self.acceleration[slot * n..(slot + 1) * n].copy_from_slice(a);
        self.next = (slot + 1) % RECENT;
        self.filled = (self.filled + 1).min(RECENT);
    }
}

/// The largest |q_j − centre| over the orbit: the flow's states and the
/// extremes between them (quintic Hermite interpolation of q_j from its
/// value and first two τ-derivatives at both ends of each step, where
/// dq_j/dτ changes sign). `states` are one period's, equally spaced.
pub fn amplitude(
    system: &mut OrbitSystem,
    states: &[(f64, Vec<f64>)],
    j: usize,
    centre: f64,
) -> Result<f64, NumericError> {
    let n = system.n;
    let mut largest = 0.0f64;
    for (_, z) in states {
        largest = largest.max((z[j] - centre).abs());
    }
    // dq_j/dτ = T v_j: its sign is v_j's.
    for pair in states.windows(2) {
        let [(tau0, a), (tau1, b)] = pair else {
            continue;
        };
        let (va, vb) = (a[n + j], b[n + j]);
        if va != 0.0 && vb != 0.0 && va.signum() == vb.signum() {
            continue;
        }
        let before = system.derivatives_of(*tau0, a, j)?;
        let after = system.derivatives_of(*tau1, b, j)?;
        if let Some(extreme) = hermite_extreme(tau1 - tau0, before, after) {
            largest = largest.max((extreme - centre).abs());
        }
    }
    Ok(largest)
}

/// Solves A X = B in place by Gaussian elimination with partial pivoting
/// (A n×n and B n×k, both row-major; B becomes X); false where A is singular.
fn solve_in_place(n: usize, a: &mut [f64], b: &mut [f64], k: usize) -> bool {
    if n == 1 {
        // What the elimination below does for one coordinate.
        let d = a[0];
        if d == 0.0 || !d.is_finite() {
            return false;
        }
        for x in &mut b[..k] {
            *x /= d;
        }
        return true;
    }
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&r, &s| a[r * n + col].abs().total_cmp(&a[s * n + col].abs()))
            .unwrap_or(col);
        if a[pivot * n + col] == 0.0 || !a[pivot * n + col].is_finite() {
            return false;
        }
        if pivot != col {
            for c in 0..n {
                a.swap(col * n + c, pivot * n + c);
            }
            for c in 0..k {
                b.swap(col * k + c, pivot * k + c);
            }
        }
        let d = a[col * n + col];
        for r in col + 1..n {
            let factor = a[r * n + col] / d;
            if factor == 0.0 {
                continue;
            }
            for c in col..n {
                a[r * n + c] -= factor * a[col * n + c];
            }
            for c in 0..k {
                b[r * k + c] -= factor * b[col * k + c];
            }
        }
    }
    for col in (0..n).rev() {
        let d = a[col * n + col];
        for c in 0..k {
            let mut sum = b[col * k + c];
            for r in col + 1..n {
                sum -= a[col * n + r] * b[r * k + c];
            }
            b[col * k + c] = sum / d;
        }
    }
    true
}

/// The value at the zero of the derivative of the quintic Hermite
/// interpolant on a step of length h with (value, slope, curvature) at
/// both ends, the slope changing sign across it.
fn hermite_extreme(h: f64, a: [f64; 3], b: [f64; 3]) -> Option<f64> {
    // On s ∈ [0, 1]: p(s) with p, p', p'' (in s) matching at both ends.
    let (p0, d0, c0) = (a[0], a[1] * h, a[2] * h * h);
    let (p1, d1, c1) = (b[0], b[1] * h, b[2] * h * h);
    // Coefficients of p(s) = Σ k_i s^i.
    let k0 = p0;
    let k1 = d0;
    let k2 = c0 / 2.0;
    let k3 = 10.0 * (p1 - p0) - 6.0 * d0 - 4.0 * d1 - 1.5 * c0 + 0.5 * c1;
    let k4 = -15.0 * (p1 - p0) + 8.0 * d0 + 7.0 * d1 + 1.5 * c0 - c1;
    let k5 = 6.0 * (p1 - p0) - 3.0 * (d0 + d1) - 0.5 * c0 + 0.5 * c1;
    let value = |s: f64| k0 + s * (k1 + s * (k2 + s * (k3 + s * (k4 + s * k5))));
    let slope = |s: f64| k1 + s * (2.0 * k2 + s * (3.0 * k3 + s * (4.0 * k4 + s * 5.0 * k5)));
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (s_lo, s_hi) = (slope(lo), slope(hi));
    if s_lo == 0.0 {
        return Some(value(0.0));
    }
    if s_lo.signum() == s_hi.signum() {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if slope(mid).signum() == s_lo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    Some(value(0.5 * (lo + hi)))
}

/// The first harmonic X of q_j over one period of equally spaced states
/// (q_j ≈ mean + Re(X e^{2πiτ})): the trapezoid rule, exact for a
/// periodic band-limited signal.
pub fn first_harmonic(states: &[(f64, Vec<f64>)], j: usize) -> Complex64 {
    let samples = states.len().saturating_sub(1);
    if samples == 0 {
        return Complex64::new(0.0, 0.0);
    }
    let mut sum = Complex64::new(0.0, 0.0);
    for (k, (_, z)) in states.iter().take(samples).enumerate() {
        let angle = -2.0 * std::f64::consts::PI * k as f64 / samples as f64;
        sum += Complex64::from_polar(z[j], angle);
    }
    sum * (2.0 / samples as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hermite_extreme_of_a_cosine_is_its_crest() {
        // cos(2π s) near s = 1/2 on a step of 1/64 of the period: the trough −1.
        let w = 2.0 * std::f64::consts::PI;
        let at = |s: f64| [(w * s).cos(), -w * (w * s).sin(), -w * w * (w * s).cos()];
        let extreme =
            hermite_extreme(1.0 / 64.0, at(0.49), at(0.49 + 1.0 / 64.0)).unwrap_or(f64::NAN);
        assert!((extreme + 1.0).abs() < 1e-10, "{extreme}");
    }

    #[test]
    fn the_first_harmonic_of_samples_is_exact() {
        let states: Vec<(f64, Vec<f64>)> = (0..=32)
            .map(|k| {
                let tau = k as f64 / 32.0;
                let angle = 2.0 * std::f64::consts::PI * tau;
                (
                    tau,
                    vec![0.3 + 2.0 * (angle - 0.4).cos() + 0.1 * (3.0 * angle).sin()],
                )
            })
            .collect();
        let x = first_harmonic(&states, 0);
        assert!((x.norm() - 2.0).abs() < 1e-13 && (x.arg() + 0.4).abs() < 1e-13);
    }
}
