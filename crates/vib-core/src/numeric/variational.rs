//! The flow of y' = f(t, y) over a fixed interval together with its
//! sensitivity to the initial state, Φ(t) = ∂y(t)/∂y(t0) (the variational
//! equations Φ' = J Φ). Over one period of a periodic system Φ is the
//! monodromy matrix whose eigenvalues are the Floquet multipliers; in
//! shooting it is the Jacobian of the boundary conditions.
//!
//! The method is the three-stage Gauss–Legendre collocation (order 6) with
//! fixed steps: symplectic, so the multipliers of an undamped system keep
//! their pairing (det Φ = 1 to round-off for a Hamiltonian linear system),
//! and A-stable. Φ is the exact derivative of the discrete map, so Newton
//! iterations built on it converge quadratically. The error is controlled
//! by step doubling: the interval is integrated with N and 2N steps, and N
//! doubles until the two agree to the requested tolerance (the finer result
//! is returned, with its estimated error).

// Stage and block indices are the tableau's: loops over them read as the formulas.
#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;

use super::NumericError;

mod step;
use step::{Work, step};

/// A system y' = f(t, y) that also gives its Jacobian J = ∂f/∂y.
pub trait JacobianSystem {
    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// Writes f(t, y) into `dy`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError>;
    /// Writes J(t, y) row-major (dim × dim) into `jacobian`.
    fn jacobian(&mut self, t: f64, y: &[f64], jacobian: &mut [f64]) -> Result<(), NumericError>;
    /// How many trailing entries of the state are constants carried along
    /// (a shooting problem's period or frequency): f is 0 there and so are
    /// their rows of J. Only a hint for speed: where those rows are not
    /// exactly 0 the step does the full work.
    fn constant_entries(&self) -> usize {
        0
    }
}

/// How accurately to integrate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowOptions {
    /// Relative tolerance on the end state and on Φ.
    pub rtol: f64,
    /// Absolute floor of the state's scale (where the state passes near 0).
    pub atol: f64,
    /// The first N tried (the number of steps of the coarse pass).
    pub min_steps: usize,
    /// The largest number of steps of one pass before giving up.
    pub max_steps: usize,
    /// Keep the state after every step of the returned pass.
    pub keep_states: bool,
}

impl Default for FlowOptions {
    fn default() -> Self {
        FlowOptions {
            rtol: 1e-11,
            atol: 1e-12,
            min_steps: 16,
            max_steps: 1 << 20,
            keep_states: false,
        }
    }
}

/// The flow over [t0, t1].
#[derive(Debug, Clone, PartialEq)]
pub struct Flow {
    /// y(t1).
    pub end: Vec<f64>,
    /// Φ(t1) = ∂y(t1)/∂y(t0).
    pub sensitivity: DMatrix<f64>,
    /// The number of steps of the returned pass.
    pub steps: usize,
    /// The estimated relative error of `end` and `sensitivity`.
    pub error: f64,
    /// With [`FlowOptions::keep_states`]: (t, y) at t0 and after each step.
    pub states: Vec<(f64, Vec<f64>)>,
}

/// Why a flow could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlowError {
    /// The system's evaluation failed.
    #[error(transparent)]
    Evaluation(#[from] NumericError),
    /// The state, the interval or the options are not usable.
    #[error("invalid flow request: {0}")]
    Invalid(&'static str),
    /// A state or Jacobian became NaN or infinite at time `t`.
    #[error("the state became non-finite at t = {t}")]
    NonFinite {
        /// Where it happened.
        t: f64,
    },
    /// The tolerance was not met within the step bound.
    #[error(
        "the flow did not reach the tolerance {rtol:e} within {steps} steps (estimated error {error:e})"
    )]
    Tolerance {
        /// The requested tolerance.
        rtol: f64,
        /// The steps of the last pass.
        steps: usize,
        /// The error estimate reached.
        error: f64,
    },
}

/// The error of the finer of two passes is about (coarse − fine)/(2⁶ − 1).
const RICHARDSON: f64 = 63.0;

/// Integrates y and Φ from `t0` to `t1` (t1 > t0) starting at `y0`.
pub fn flow(
    system: &mut dyn JacobianSystem,
    t0: f64,
    t1: f64,
    y0: &[f64],
    options: &FlowOptions,
) -> Result<Flow, FlowError> {
    let d = validate(system, t0, t1, y0, options)?;
    let mut work = Work::new(d, system.constant_entries().min(d));
    let (mut coarse, mut steps) =
        first_pass(system, &mut work, t0, t1, y0, options.min_steps, options)?;
    loop {
        if steps * 2 > options.max_steps {
            return Err(FlowError::Tolerance {
                rtol: options.rtol,
                steps,
                error: f64::INFINITY,
            });
        }
        steps *= 2;
        let fine = match integrate(system, &mut work, t0, t1, y0, steps, options.keep_states) {
            Ok(pass) => pass,
            Err(PassError::Stages) => continue,
            Err(PassError::Failed(e)) => return Err(e),
        };
        let error = difference(
            (&coarse.end, &coarse.sensitivity),
            (&fine.end, &fine.sensitivity),
            options.atol,
        ) / RICHARDSON;
        if error <= options.rtol {
            return Ok(Flow {
                end: fine.end,
                sensitivity: fine.sensitivity,
                steps,
                error,
                states: fine.states,
            });
        }
        if steps * 2 > options.max_steps {
            return Err(FlowError::Tolerance {
                rtol: options.rtol,
                steps,
                error,
            });
        }
        coarse = fine;
    }
}

/// One pass of `steps` equal steps (doubled where the stage equations do
/// not converge, up to `options.max_steps`) without the error estimate:
/// `error` is NaN. For Newton iterations on the flow, whose iterates need no
/// accuracy of their own: the caller checks the flow it keeps with
/// [`flow_error`], the same estimate [`flow`] makes (so a kept flow is
/// [`flow`]'s, bit for bit, where that estimate passes at these steps).
pub fn flow_unchecked(
    system: &mut dyn JacobianSystem,
    t0: f64,
    t1: f64,
    y0: &[f64],
    steps: usize,
    options: &FlowOptions,
) -> Result<Flow, FlowError> {
    let d = validate(system, t0, t1, y0, options)?;
    let mut work = Work::new(d, system.constant_entries().min(d));
    let (pass, steps) = first_pass(system, &mut work, t0, t1, y0, steps, options)?;
    Ok(Flow {
        end: pass.end,
        sensitivity: pass.sensitivity,
        steps,
        error: f64::NAN,
        states: pass.states,
    })
}

/// A pass of `steps` steps, doubled while the stage equations do not
/// converge (the step is too long), up to `options.max_steps`; with the
/// steps it took.
fn first_pass(
    system: &mut dyn JacobianSystem,
    work: &mut Work,
    t0: f64,
    t1: f64,
    y0: &[f64],
    steps: usize,
    options: &FlowOptions,
) -> Result<(Pass, usize), FlowError> {
    let mut steps = steps.max(1);
    loop {
        match integrate(system, work, t0, t1, y0, steps, options.keep_states) {
            Ok(pass) => return Ok((pass, steps)),
            Err(PassError::Stages) if steps * 2 <= options.max_steps => steps *= 2,
            Err(PassError::Stages) => {
                return Err(FlowError::Tolerance {
                    rtol: options.rtol,
                    steps,
                    error: f64::INFINITY,
                });
            }
            Err(PassError::Failed(e)) => return Err(e),
        }
    }
}

/// The estimated relative error of `fine`, a flow of `fine.steps` steps from
/// `y0` over [t0, t1], from a pass of half its steps, as [`flow`] estimates
/// it; infinite where that pass's stage equations do not converge.
pub fn flow_error(
    system: &mut dyn JacobianSystem,
    t0: f64,
    t1: f64,
    y0: &[f64],
    fine: &Flow,
    options: &FlowOptions,
) -> Result<f64, FlowError> {
    let d = validate(system, t0, t1, y0, options)?;
    let mut work = Work::new(d, system.constant_entries().min(d));
    match integrate(
        system,
        &mut work,
        t0,
        t1,
        y0,
        (fine.steps / 2).max(1),
        false,
    ) {
        Ok(coarse) => Ok(difference(
            (&coarse.end, &coarse.sensitivity),
            (&fine.end, &fine.sensitivity),
            options.atol,
        ) / RICHARDSON),
        Err(PassError::Stages) => Ok(f64::INFINITY),
        Err(PassError::Failed(e)) => Err(e),
    }
}

/// The dimension, once the arguments are checked.
fn validate(
    system: &mut dyn JacobianSystem,
    t0: f64,
    t1: f64,
    y0: &[f64],
    options: &FlowOptions,
) -> Result<usize, FlowError> {
    let d = system.dim();
    if y0.len() != d || d == 0 {
        return Err(FlowError::Invalid(
            "the initial state does not fit the system",
        ));
    }
    if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
        return Err(FlowError::Invalid(
            "the interval must be finite and increasing",
        ));
    }
    if !(options.rtol > 0.0 && options.atol >= 0.0) || y0.iter().any(|v| !v.is_finite()) {
        return Err(FlowError::Invalid(
            "tolerances must be positive and the state finite",
        ));
    }
    Ok(d)
}

/// The largest relative difference of two passes' end states and Φ.
fn difference(
    (coarse_end, coarse_phi): (&[f64], &DMatrix<f64>),
    (fine_end, fine_phi): (&[f64], &DMatrix<f64>),
    atol: f64,
) -> f64 {
    let scale = fine_end.iter().fold(atol, |s, v| s.max(v.abs()));
    let state = coarse_end
        .iter()
        .zip(fine_end)
        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
    let phi_scale = fine_phi.amax().max(1.0);
    let phi = (coarse_phi - fine_phi).amax();
    let mut error = (state / scale.max(f64::MIN_POSITIVE)).max(phi / phi_scale);
    if error.is_nan() {
        error = f64::INFINITY;
    }
    error
}

struct Pass {
    end: Vec<f64>,
    sensitivity: DMatrix<f64>,
    states: Vec<(f64, Vec<f64>)>,
}

enum PassError {
    Stages,
    Failed(FlowError),
}

impl From<NumericError> for PassError {
    fn from(e: NumericError) -> Self {
        PassError::Failed(FlowError::Evaluation(e))
    }
}

/// One pass of `steps` equal steps.
fn integrate(
    system: &mut dyn JacobianSystem,
    work: &mut Work,
    t0: f64,
    t1: f64,
    y0: &[f64],
    steps: usize,
    keep: bool,
) -> Result<Pass, PassError> {
    let d = y0.len();
    let h = (t1 - t0) / steps as f64;
    let mut y = y0.to_vec();
    // Φ row-major.
    let mut phi = vec![0.0; d * d];
    for r in 0..d {
        phi[r * d + r] = 1.0;
    }
    let mut next = vec![0.0; d * d];
    let mut states = Vec::new();
    if keep {
        states.reserve(steps + 1);
        states.push((t0, y.clone()));
    }
    work.start_pass();
    for k in 0..steps {
        // t by multiplication, never by accumulation.
        let t = if k + 1 == steps {
            t1 - h
        } else {
            t0 + k as f64 * h
        };
        step(system, work, t, h, &y, k > 0)?;
        for (yi, dyi) in y.iter_mut().zip(&work.increment) {
            *yi += dyi;
        }
        // Φ ← ∂y₁/∂y₀ Φ, summed in the order of nalgebra's small products.
        for r in 0..d {
            let row = &work.derivative[r * d..(r + 1) * d];
            for c in 0..d {
                let mut sum = row[0] * phi[c];
                for k in 1..d {
                    sum += row[k] * phi[k * d + c];
                }
                next[r * d + c] = sum;
            }
        }
        std::mem::swap(&mut phi, &mut next);
        if y.iter().any(|v| !v.is_finite()) || phi.iter().any(|v| !v.is_finite()) {
            return Err(PassError::Failed(FlowError::NonFinite { t: t + h }));
        }
        if keep {
            let time = if k + 1 == steps {
                t1
            } else {
                t0 + (k + 1) as f64 * h
            };
            states.push((time, y.clone()));
        }
    }
    Ok(Pass {
        end: y,
        sensitivity: DMatrix::from_row_slice(d, d, &phi),
        states,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = A(t) y with a closure for A.
    struct Linear<F: Fn(f64) -> DMatrix<f64>>(usize, F);

    impl<F: Fn(f64) -> DMatrix<f64>> JacobianSystem for Linear<F> {
        fn dim(&self) -> usize {
            self.0
        }
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
            let a = (self.1)(t);
            for (r, out) in dy.iter_mut().enumerate() {
                *out = (0..self.0).map(|c| a[(r, c)] * y[c]).sum();
            }
            Ok(())
        }
        fn jacobian(&mut self, t: f64, _y: &[f64], j: &mut [f64]) -> Result<(), NumericError> {
            let a = (self.1)(t);
            for r in 0..self.0 {
                for c in 0..self.0 {
                    j[r * self.0 + c] = a[(r, c)];
                }
            }
            Ok(())
        }
    }

    /// The single pass at flow's steps is flow's result, bit for bit, and
    /// flow_error is the estimate flow made (what the shooting's deferred
    /// check relies on).
    #[test]
    fn the_unchecked_pass_and_its_error_are_the_checked_flows() -> Result<(), FlowError> {
        for (theta, period) in [(0.3, 6.4), (2.5, 8.7), (3.0, 11.0)] {
            let options = FlowOptions {
                keep_states: true,
                ..FlowOptions::default()
            };
            let checked = flow(&mut Pendulum, 0.0, period, &[theta, 0.0], &options)?;
            let single = flow_unchecked(
                &mut Pendulum,
                0.0,
                period,
                &[theta, 0.0],
                checked.steps,
                &options,
            )?;
            assert_eq!(single.steps, checked.steps);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&single.end), bits(&checked.end));
            assert_eq!(
                bits(single.sensitivity.as_slice()),
                bits(checked.sensitivity.as_slice())
            );
            assert_eq!(single.states.len(), checked.states.len());
            let error = flow_error(&mut Pendulum, 0.0, period, &[theta, 0.0], &single, &options)?;
            assert_eq!(error.to_bits(), checked.error.to_bits());
            assert!(error <= options.rtol);
        }
        Ok(())
    }

    /// The pendulum θ'' = −sin θ.
    struct Pendulum;

    impl JacobianSystem for Pendulum {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
            dy[0] = y[1];
            dy[1] = -y[0].sin();
            Ok(())
        }
        fn jacobian(&mut self, _t: f64, y: &[f64], j: &mut [f64]) -> Result<(), NumericError> {
            j.copy_from_slice(&[0.0, 1.0, -y[0].cos(), 0.0]);
            Ok(())
        }
    }

    /// Classical RK4 with many steps on y and Φ together: the slow,
    /// obvious method.
    fn rk4_reference(
        system: &mut dyn JacobianSystem,
        t0: f64,
        t1: f64,
        y0: &[f64],
        steps: usize,
    ) -> (Vec<f64>, DMatrix<f64>) {
        let d = system.dim();
        let rate = |system: &mut dyn JacobianSystem, t: f64, s: &[f64]| -> Vec<f64> {
            let mut out = vec![0.0; d + d * d];
            let mut j = vec![0.0; d * d];
            system.rhs(t, &s[..d], &mut out[..d]).ok();
            system.jacobian(t, &s[..d], &mut j).ok();
            for r in 0..d {
                for c in 0..d {
                    out[d + r * d + c] = (0..d).map(|k| j[r * d + k] * s[d + k * d + c]).sum();
                }
            }
            out
        };
        let mut s = y0.to_vec();
        for r in 0..d {
            for c in 0..d {
                s.push(if r == c { 1.0 } else { 0.0 });
            }
        }
        let h = (t1 - t0) / steps as f64;
        for k in 0..steps {
            let t = t0 + k as f64 * h;
            let k1 = rate(system, t, &s);
            let p: Vec<f64> = s.iter().zip(&k1).map(|(a, b)| a + 0.5 * h * b).collect();
            let k2 = rate(system, t + 0.5 * h, &p);
            let p: Vec<f64> = s.iter().zip(&k2).map(|(a, b)| a + 0.5 * h * b).collect();
            let k3 = rate(system, t + 0.5 * h, &p);
            let p: Vec<f64> = s.iter().zip(&k3).map(|(a, b)| a + h * b).collect();
            let k4 = rate(system, t + h, &p);
            for i in 0..s.len() {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        (s[..d].to_vec(), DMatrix::from_row_slice(d, d, &s[d..]))
    }

    #[test]
    fn harmonic_oscillator_matches_its_closed_form() -> Result<(), FlowError> {
        let w = 3.0;
        let mut system = Linear(2, |_| {
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, 0.0])
        });
        let t1 = 1.7;
        let flow = flow(&mut system, 0.0, t1, &[1.0, 0.0], &FlowOptions::default())?;
        let (c, s) = ((w * t1).cos(), (w * t1).sin());
        let exact = DMatrix::from_row_slice(2, 2, &[c, s / w, -w * s, c]);
        assert!(
            (&flow.sensitivity - &exact).amax() < 1e-10,
            "{}",
            flow.sensitivity
        );
        assert!((flow.end[0] - c).abs() < 1e-10);
        // Symplectic: det Φ = 1 to round-off.
        assert!((flow.sensitivity.determinant() - 1.0).abs() < 1e-12);
        Ok(())
    }

    #[test]
    fn mathieu_monodromy_agrees_with_fine_rk4_and_keeps_det_one() -> Result<(), FlowError> {
        // x'' + (δ + ε cos t) x = 0 over T = 2π.
        let (delta, eps) = (0.8, 0.4);
        let a =
            move |t: f64| DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -(delta + eps * t.cos()), 0.0]);
        let period = 2.0 * std::f64::consts::PI;
        let mut system = Linear(2, a);
        let flow = flow(
            &mut system,
            0.0,
            period,
            &[0.0, 0.0],
            &FlowOptions::default(),
        )?;
        let (_, reference) = rk4_reference(&mut Linear(2, a), 0.0, period, &[0.0, 0.0], 20_000);
        assert!((&flow.sensitivity - &reference).amax() < 1e-10 * reference.amax());
        assert!((flow.sensitivity.determinant() - 1.0).abs() < 1e-12);
        assert!(flow.error <= 1e-11);
        Ok(())
    }

    #[test]
    fn pendulum_half_period_from_the_elliptic_integral() -> Result<(), FlowError> {
        // From θ = 90° at rest, θ reaches −90° after T/2 = 2 K(sin 45°).
        // K(1/√2) = 1.854074677301372 (complete elliptic integral, m = 1/2).
        let half = 2.0 * 1.854_074_677_301_372;
        let options = FlowOptions {
            rtol: 1e-12,
            ..FlowOptions::default()
        };
        let start = [std::f64::consts::FRAC_PI_2, 0.0];
        let flow = flow(&mut Pendulum, 0.0, half, &start, &options)?;
        assert!((flow.end[0] + std::f64::consts::FRAC_PI_2).abs() < 1e-10);
        assert!(flow.end[1].abs() < 1e-10);
        let (_, reference) = rk4_reference(&mut Pendulum, 0.0, half, &start, 40_000);
        assert!((&flow.sensitivity - &reference).amax() < 1e-9 * reference.amax());
        Ok(())
    }

    #[test]
    fn damped_constant_system_matches_its_eigen_solution() -> Result<(), FlowError> {
        // x'' + 2ζω x' + ω² x = 0: det Φ(t) = exp(tr A t) = exp(−2ζω t).
        let (w, z) = (2.0, 0.1);
        let mut system = Linear(2, |_| {
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w])
        });
        let flow = flow(&mut system, 0.0, 3.0, &[1.0, 0.0], &FlowOptions::default())?;
        let expected = (-2.0 * z * w * 3.0f64).exp();
        assert!((flow.sensitivity.determinant() - expected).abs() < 1e-10 * expected);
        Ok(())
    }

    #[test]
    fn bad_requests_are_errors_not_panics() {
        let options = FlowOptions::default();
        assert!(matches!(
            flow(&mut Pendulum, 0.0, 1.0, &[1.0], &options),
            Err(FlowError::Invalid(_))
        ));
        assert!(matches!(
            flow(&mut Pendulum, 1.0, 1.0, &[1.0, 0.0], &options),
            Err(FlowError::Invalid(_))
        ));
        assert!(matches!(
            flow(&mut Pendulum, 0.0, f64::NAN, &[1.0, 0.0], &options),
            Err(FlowError::Invalid(_))
        ));
        // An explosive system runs out of steps or goes non-finite, never hangs.
        let mut blow_up = Linear(1, |_| DMatrix::from_element(1, 1, 1e4));
        let tight = FlowOptions {
            max_steps: 1 << 12,
            ..options
        };
        assert!(flow(&mut blow_up, 0.0, 10.0, &[1.0], &tight).is_err());
    }

    /// x'' + c x' + k x + a x³ = f0 cos(w t) with w carried as a third
    /// entry of the state, declared a constant entry or not; `drift` makes
    /// that entry change (f ≠ 0 there, its Jacobian row still 0), which a
    /// declared constant must not do.
    struct ForcedDuffing {
        k: f64,
        a: f64,
        c: f64,
        f0: f64,
        constants: usize,
        drift: f64,
    }

    impl JacobianSystem for ForcedDuffing {
        fn dim(&self) -> usize {
            3
        }
        fn constant_entries(&self) -> usize {
            self.constants
        }
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
            let (x, v, w) = (y[0], y[1], y[2]);
            dy[0] = v;
            dy[1] = -self.k * x - self.a * x * x * x - self.c * v + self.f0 * (w * t).cos();
            dy[2] = self.drift;
            Ok(())
        }
        fn jacobian(&mut self, t: f64, y: &[f64], j: &mut [f64]) -> Result<(), NumericError> {
            let (x, w) = (y[0], y[2]);
            let forcing = -self.f0 * t * (w * t).sin();
            let stiffness = -self.k - 3.0 * self.a * x * x;
            j.copy_from_slice(&[0.0, 1.0, 0.0, stiffness, -self.c, forcing, 0.0, 0.0, 0.0]);
            Ok(())
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(16))]
        /// Forced Duffing oscillators from random starts over one forcing
        /// period (the stages nonzero, so every step after the first starts
        /// from the previous one's): y and Φ agree with fine RK4, and the
        /// stage systems without the constant w give the full systems'
        /// results to round-off, as does a "constant" that drifts (the step
        /// notices its f and keeps every entry).
        #[test]
        fn forced_duffing_flows_agree_with_rk4_and_the_full_stage_systems(
            k in 0.5f64..2.0,
            a in -0.3f64..1.0,
            c in 0.0f64..0.3,
            f0 in 0.0f64..0.5,
            w in 0.5f64..2.0,
            x0 in -1.0f64..1.0,
            v0 in -1.0f64..1.0,
        ) {
            let period = 2.0 * std::f64::consts::PI / w;
            let start = [x0, v0, w];
            let options = FlowOptions::default();
            let system = |constants, drift| ForcedDuffing { k, a, c, f0, constants, drift };
            let (end, reference) = rk4_reference(&mut system(0, 0.0), 0.0, period, &start, 20_000);
            // A softening spring's start above its barrier (or one the force
            // pumps over it) runs off to infinity within the period: no flow
            // is then the right answer, and the case says nothing.
            let escapes = !end.iter().all(|x| x.is_finite())
                || (a < 0.0 && end[0].abs() > (k / -a).sqrt());
            let compact = flow(&mut system(1, 0.0), 0.0, period, &start, &options);
            let full = flow(&mut system(0, 0.0), 0.0, period, &start, &options);
            let (Ok(compact), Ok(full)) = (compact, full) else {
                proptest::prop_assume!(!escapes, "the motion leaves the well");
                return Err(proptest::test_runner::TestCaseError::fail("no flow"));
            };
            let size = |m: &DMatrix<f64>| m.amax().max(1.0);
            let apart = |a: &[f64], b: &[f64]| {
                a.iter().zip(b).fold(0.0f64, |e, (p, q)| e.max((p - q).abs()))
            };
            proptest::prop_assert!((&compact.sensitivity - &reference).amax() < 1e-8 * size(&reference));
            proptest::prop_assert!(apart(&compact.end, &end) < 1e-8 * size(&reference));
            proptest::prop_assert_eq!(compact.steps, full.steps);
            let scale = size(&full.sensitivity);
            proptest::prop_assert!((&compact.sensitivity - &full.sensitivity).amax() < 1e-12 * scale);
            proptest::prop_assert!(apart(&compact.end, &full.end) < 1e-12 * scale);
            // A drifting entry declared constant: the full systems' flow.
            let drifting = flow(&mut system(1, 1e-3), 0.0, period, &start, &options);
            let honest = flow(&mut system(0, 1e-3), 0.0, period, &start, &options);
            let (Ok(drifting), Ok(honest)) = (drifting, honest) else {
                return Err(proptest::test_runner::TestCaseError::fail("no flow"));
            };
            proptest::prop_assert!((drifting.end[2] - (w + 1e-3 * period)).abs() < 1e-12);
            proptest::prop_assert!((&drifting.sensitivity - &honest.sensitivity).amax() < 1e-12 * scale);
            proptest::prop_assert!(apart(&drifting.end, &honest.end) < 1e-12 * scale);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Random periodic 2×2 and 3×3 systems A(t) = A0 + A1 cos(t): Φ over
        /// a period agrees with fine RK4.
        #[test]
        fn random_periodic_systems_agree_with_fine_rk4(
            entries in proptest::collection::vec(-1.5f64..1.5, 18),
            three in proptest::bool::ANY,
        ) {
            let d = if three { 3 } else { 2 };
            let a0 = DMatrix::from_row_slice(d, d, &entries[..d * d]);
            let a1 = DMatrix::from_row_slice(d, d, &entries[9..9 + d * d]);
            let a = move |t: f64| &a0 + &a1 * t.cos();
            let period = 2.0 * std::f64::consts::PI;
            let start = vec![0.0; d];
            let flow = flow(&mut Linear(d, a.clone()), 0.0, period, &start, &FlowOptions::default());
            proptest::prop_assert!(flow.is_ok());
            let (_, reference) = rk4_reference(&mut Linear(d, a), 0.0, period, &start, 8_000);
            if let Ok(flow) = flow {
                let scale = reference.amax().max(1.0);
                proptest::prop_assert!((&flow.sensitivity - &reference).amax() < 1e-8 * scale);
            }
        }
    }
}
