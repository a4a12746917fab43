//! Numeric time integration of vib's equations of motion: the system
//! interfaces ([`OdeSystem`], [`MechanicalSystem`]), the integrators (explicit
//! Euler, classical RK4, Dormand–Prince 5(4) with dense output, velocity
//! Verlet) behind one entry point [`integrate`], and Coulomb contacts with
//! stick/slip switching decided jointly in [`integrate_mechanical`].
//!
//! Output rows: `out(t, y)` is called at `t0`, then at every exact multiple
//! `t0 + k*every` (computed by multiplication, never by accumulation) before
//! `t_end`, and finally at `t_end` exactly. Without `every`, a row follows
//! every accepted step (the last one ends at `t_end` exactly).

mod contact;
pub mod continuation;
mod dense_lu;
mod dopri;
pub mod eigen;
mod error;
mod fixed;
mod friction;
mod mechanical;
pub(crate) mod roots;
mod rows;
pub mod variational;
use crate::setting::Setting;
pub use contact::Contact;
pub use error::{EvaluationError, NumericError, OptionsError};
pub use friction::{ContactHistory, integrate_contacts, integrate_mechanical};
pub use mechanical::MechanicalOde;

/// Upper bound on the number of steps (accepted plus rejected) of one run.
pub const MAX_STEPS: u64 = 50_000_000;

/// Upper bound on the number of stick/slip switches of one run.
pub const MAX_SWITCHES: u64 = 1_000_000;

/// A first-order system y' = f(t, y).
///
/// State layout for mechanical systems: `[q_0..q_{n-1}, v_0..v_{n-1}]`.
pub trait OdeSystem {
    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// Writes f(t, y) into `dy` (both of length [`OdeSystem::dim`]).
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError>;
    /// Moves an accepted state back onto the system's invariant manifold
    /// (a constrained system's Φ = 0 and Φ_q q' + Φ_t = 0), called after
    /// every accepted step; true when `y` changed. Systems without
    /// constraints keep the default, which changes nothing.
    fn project(&mut self, _t: f64, _y: &mut [f64]) -> Result<bool, NumericError> {
        Ok(false)
    }
}

/// Checks that a state `[q, v]` and its derivative both hold `2 n` numbers.
pub(crate) fn check_state_length(n: usize, y: &[f64], dy: &[f64]) -> Result<(), NumericError> {
    if y.len() != 2 * n || dy.len() != 2 * n {
        return Err(OptionsError::StateLength {
            length: y.len(),
            coordinates: n,
        }
        .into());
    }
    Ok(())
}

/// A mechanical system M(q) q'' = f(t, q, v) with optional Coulomb contacts.
pub trait MechanicalSystem {
    /// Number of coordinates n.
    fn n(&self) -> usize;
    /// Writes the mass matrix (row-major n*n, symmetric positive definite) into `m`.
    fn mass_matrix(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        m: &mut [f64],
    ) -> Result<(), NumericError>;
    /// Writes the generalized forces f (everything except M q'') into `f`,
    /// with the sign of each contact k's relative velocity replaced by
    /// `signs[k]` (one entry per [`MechanicalSystem::contacts`]; the forces
    /// are affine in each of them).
    fn forces(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        signs: &[f64],
        f: &mut [f64],
    ) -> Result<(), NumericError>;
    /// The Coulomb contacts (spec §3.4): relative velocities whose sign the
    /// forces hold.
    fn contacts(&self) -> &[Contact];
    /// Writes ∂f/∂sign_k, the generalized force of contact k per unit sign
    /// (its friction force), into `g[k*n..(k+1)*n]` for every contact k.
    /// The default takes differences of [`MechanicalSystem::forces`], exact
    /// because the forces are affine in the signs.
    fn contact_forces(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        g: &mut [f64],
    ) -> Result<(), NumericError> {
        let n = self.n();
        let count = self.contacts().len();
        let entries = g.len();
        let mut signs = vec![0.0; count];
        let mut base = vec![0.0; n];
        self.forces(t, q, v, &signs, &mut base)?;
        for k in 0..count {
            signs[k] = 1.0;
            let column = g
                .get_mut(k * n..(k + 1) * n)
                .ok_or(OptionsError::ContactForces {
                    entries,
                    contacts: count,
                })?;
            self.forces(t, q, v, &signs, column)?;
            for (value, at_zero) in column.iter_mut().zip(&base) {
                *value -= at_zero;
            }
            signs[k] = 0.0;
        }
        Ok(())
    }
}

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Explicit (forward) Euler with fixed step, order 1.
    Euler,
    /// Classical fourth-order Runge–Kutta with fixed step.
    Rk4,
    /// Dormand–Prince 5(4) with error control, FSAL and 4th-order dense output.
    Rk45,
    /// Störmer–Verlet (velocity Verlet) with fixed step for the `[q, v]` layout.
    Verlet,
}

impl Method {
    /// True for the methods with a fixed step (all but [`Method::Rk45`]).
    pub fn is_fixed_step(self) -> bool {
        !matches!(self, Method::Rk45)
    }

    /// The method's name (the spec's: `rk45`, `rk4`, `euler`, `verlet`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Euler => "euler",
            Method::Rk4 => "rk4",
            Method::Rk45 => "rk45",
            Method::Verlet => "verlet",
        }
    }
}

/// Options of one integration run (see the `simulate` options of the spec).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The integration method.
    pub method: Method,
    /// The fixed step (Euler, RK4, Verlet; required) or the first step of
    /// RK45 (optional: an automatic initial step otherwise).
    pub dt: Option<f64>,
    /// Relative tolerance of RK45 (default 1e-8).
    pub rtol: f64,
    /// Absolute tolerance of RK45 (default 1e-10).
    pub atol: f64,
    /// End time; must exceed the start time.
    pub t_end: f64,
    /// Output interval; `None` gives a row at every step.
    pub every: Option<f64>,
}

impl Options {
    /// RK45 with the default tolerances, automatic first step and a row per step.
    pub fn new(t_end: f64) -> Self {
        Options {
            method: Method::Rk45,
            dt: None,
            rtol: 1e-8,
            atol: 1e-10,
            t_end,
            every: None,
        }
    }
}

/// Work done by one integration run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (RK45 only).
    pub rejected: u64,
    /// Right-hand-side evaluations (calls of [`OdeSystem::rhs`]; friction
    /// reaction checks count one each).
    pub evaluations: u64,
    /// Stick/slip switches of the contacts ([`integrate_mechanical`] only).
    pub switches: u64,
}

/// Integrates `sys` from `(t0, y0)` to `options.t_end`, calling `out(t, y)`
/// for each output row (see the module documentation for which rows).
///
/// Errors: [`NumericError::InvalidOptions`] for inconsistent options or a
/// `y0` of the wrong length, [`NumericError::MissingStep`] for a fixed-step
/// method without `dt`, [`NumericError::EveryNotMultiple`],
/// [`NumericError::NonFinite`], [`NumericError::StepSizeUnderflow`],
/// [`NumericError::TooManySteps`], and any error of the system itself.
pub fn integrate(
    sys: &mut dyn OdeSystem,
    t0: f64,
    y0: &[f64],
    options: &Options,
    out: &mut dyn FnMut(f64, &[f64]),
) -> Result<Stats, NumericError> {
    validate(t0, y0, sys.dim(), options)?;
    match options.method {
        Method::Rk45 => dopri::integrate_dopri5(sys, t0, y0, options, out),
        Method::Euler | Method::Rk4 | Method::Verlet => {
            fixed::integrate_fixed(sys, t0, y0, options, out)
        }
    }
}

/// Checks the options and the initial state shared by every method.
fn validate(t0: f64, y0: &[f64], dim: usize, options: &Options) -> Result<(), NumericError> {
    let t_end = options.t_end;
    if y0.len() != dim {
        return Err(OptionsError::InitialState {
            entries: y0.len(),
            dim,
        }
        .into());
    }
    if !t0.is_finite() || !t_end.is_finite() {
        return Err(OptionsError::NonFiniteTimes { t0, t_end }.into());
    }
    if t_end <= t0 {
        return Err(OptionsError::EndBeforeStart { t0, t_end }.into());
    }
    if let Some(dt) = options.dt
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(NumericError::OutOfRange {
            setting: Setting::Dt,
            value: dt,
        });
    }
    if let Some(every) = options.every
        && !(every.is_finite() && every > 0.0)
    {
        return Err(NumericError::OutOfRange {
            setting: Setting::Every,
            value: every,
        });
    }
    if let Some(every) = options.every
        && (options.t_end - t0) / every > MAX_STEPS as f64
    {
        return Err(NumericError::TooManyRows {
            every,
            limit: MAX_STEPS,
        });
    }
    if !(options.rtol.is_finite() && options.rtol > 0.0) {
        return Err(NumericError::OutOfRange {
            setting: Setting::Rtol,
            value: options.rtol,
        });
    }
    if !(options.atol.is_finite() && options.atol >= 0.0) {
        return Err(NumericError::OutOfRange {
            setting: Setting::Atol,
            value: options.atol,
        });
    }
    if options.method == Method::Verlet && !dim.is_multiple_of(2) {
        return Err(OptionsError::OddVerletState { dim }.into());
    }
    if y0.iter().any(|value| !value.is_finite()) {
        return Err(NumericError::NonFinite {
            t: t0,
            state: y0.to_vec(),
        });
    }
    Ok(())
}

/// A default step for the fixed-step methods: a hundredth of the period
/// 2π/ω of the fastest mode when one is known (but at most `t_end/100`, so
/// a run has at least 100 steps), else `t_end/10000`. `t_end` is the length
/// of the run (from t0 = 0). The result is not positive for a non-positive
/// `t_end`; [`integrate`] then reports invalid options.
pub fn default_fixed_step(fastest_omega: Option<f64>, t_end: f64) -> f64 {
    match fastest_omega {
        Some(omega) if omega.is_finite() && omega > 0.0 => {
            let from_period = std::f64::consts::TAU / omega / 100.0;
            if t_end.is_finite() && t_end > 0.0 {
                from_period.min(t_end / 100.0)
            } else {
                from_period
            }
        }
        _ => t_end / 10_000.0,
    }
}

#[cfg(test)]
mod test_systems;
#[cfg(test)]
mod tests;
