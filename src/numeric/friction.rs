//! Coulomb friction (spec §3.4): piecewise DOPRI5 integration of a
//! [`MechanicalSystem`] with a stick/slip mode per friction coordinate,
//! located switches, and seamless output rows across the pieces.
//!
//! Modes: `Slip(s)` holds sign(v_i) = s (±1) in the forces; `Stick` holds
//! v_i = 0 and q_i fixed, the other coordinates solving the reduced
//! mass-matrix system, and the reaction needed to hold coordinate i is
//! λ_i = (M a)_i − f_i with sign 0. The capacity is
//! |f_i(sign +1) − f_i(sign 0)|.
//!
//! Events, located on the dense output of each accepted step (sampled at 4
//! points, then refined by the Illinois method to 1e-12 relative in time):
//! while slipping, s·v_i reaching 0; while sticking, |λ_i| exceeding the
//! capacity. The step is then retaken to end exactly at the event (no step
//! crosses a switch), v_i is set to exactly 0, and the new mode decided:
//! at a velocity zero (and at t0 with v_i = 0), Stick when |λ_i| ≤ capacity,
//! else Slip with the sign −sign(λ_i) in which the other forces push; a
//! stick → slip event always slips that way. A slip whose acceleration
//! would not point in its direction sticks instead. Coordinates are decided
//! one at a time with the others in their current modes.
//!
//! Only [`Method::Rk45`] is supported with friction (the fixed-step
//! methods return [`NumericError::FrictionNeedsRk45`]); without friction
//! every method runs through [`integrate`].

use super::dopri::Dopri5;
use super::mechanical::MechanicalOde;
use super::roots::illinois;
use super::rows::RowSchedule;
use super::{
    MAX_SWITCHES, MechanicalSystem, Method, NumericError, OdeSystem, Options, Stats, integrate,
    validate,
};

/// Interior samples per step (plus the step's end) searched for a sign change.
const SAMPLES: usize = 4;
/// Relative time accuracy of a located event.
const EVENT_TOLERANCE: f64 = 1e-12;

/// The state of one friction coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    /// Slipping with sign(v_i) held at the given ±1.
    Slip(f64),
    /// Stuck: v_i = 0, q_i fixed.
    Stick,
}

/// Integrates `sys` from `(t0, q0, v0)` with state rows `[q, v]`, like
/// [`integrate`], handling Coulomb friction by stick/slip switching (see
/// the module documentation). Without friction coordinates this is
/// [`integrate`] on a [`MechanicalOde`] for any method; with friction it
/// needs [`Method::Rk45`] and returns [`NumericError::FrictionNeedsRk45`]
/// otherwise. [`NumericError::TooManySwitches`] bounds chattering.
pub fn integrate_mechanical(
    sys: &mut dyn MechanicalSystem,
    t0: f64,
    q0: &[f64],
    v0: &[f64],
    options: &Options,
    out: &mut dyn FnMut(f64, &[f64]),
) -> Result<Stats, NumericError> {
    let mut ode = MechanicalOde::new(sys)?;
    let n = ode.n();
    if q0.len() != n || v0.len() != n {
        return Err(NumericError::InvalidOptions(format!(
            "the initial state has {} positions and {} velocities, the system has {n} coordinates",
            q0.len(),
            v0.len()
        )));
    }
    let y0: Vec<f64> = q0.iter().chain(v0).copied().collect();
    let friction: Vec<usize> = (0..n).filter(|&i| ode.friction()[i]).collect();
    if friction.is_empty() {
        return integrate(&mut ode, t0, &y0, options, out);
    }
    validate(t0, &y0, 2 * n, options)?;
    if options.method != Method::Rk45 {
        return Err(NumericError::FrictionNeedsRk45);
    }
    FrictionRun {
        ode,
        n,
        coordinates: friction.iter().map(|&i| (i, Mode::Stick)).collect(),
        stats: Stats::default(),
        sample: vec![0.0; 2 * n],
        derivative: vec![0.0; 2 * n],
    }
    .run(t0, y0, options, out)
}

/// The state of a piecewise integration with friction.
struct FrictionRun<'s> {
    ode: MechanicalOde<'s>,
    n: usize,
    /// Friction coordinates and their modes.
    coordinates: Vec<(usize, Mode)>,
    stats: Stats,
    sample: Vec<f64>,
    derivative: Vec<f64>,
}

impl FrictionRun<'_> {
    /// Sets the mode of coordinate `index` in the adapter.
    fn apply(&mut self, index: usize, mode: Mode) {
        match mode {
            Mode::Slip(sign) => {
                self.ode.set_sign(index, sign);
                self.ode.set_held(index, false);
            }
            Mode::Stick => {
                self.ode.set_sign(index, 0.0);
                self.ode.set_held(index, true);
            }
        }
        if let Some(entry) = self.coordinates.iter_mut().find(|(i, _)| *i == index) {
            entry.1 = mode;
        }
    }

    /// Decides the mode of coordinate `index` at rest (y has v_i = 0):
    /// Stick if the friction can hold it (unless `must_slip`), else Slip in
    /// the direction the other forces push, if the acceleration agrees.
    fn decide(
        &mut self,
        t: f64,
        y: &[f64],
        index: usize,
        must_slip: bool,
    ) -> Result<Mode, NumericError> {
        self.stats.evaluations += 1;
        let (reaction, capacity) = self.ode.reaction(t, y, index)?;
        if (!must_slip && reaction.abs() <= capacity) || reaction == 0.0 {
            return Ok(Mode::Stick);
        }
        let sign = -reaction.signum();
        let previous = self
            .coordinates
            .iter()
            .find(|(i, _)| *i == index)
            .map_or(Mode::Stick, |entry| entry.1);
        self.apply(index, Mode::Slip(sign));
        self.stats.evaluations += 1;
        let result = self.ode.rhs(t, y, &mut self.derivative);
        self.apply(index, previous);
        result?;
        let acceleration = self.ode.acceleration().get(index).copied().unwrap_or(0.0);
        Ok(if acceleration * sign > 0.0 {
            Mode::Slip(sign)
        } else {
            Mode::Stick
        })
    }

    /// The event function of a coordinate at `t` on the dense output
    /// (positive while its mode holds).
    fn event_value(
        &mut self,
        stepper: &Dopri5,
        t: f64,
        index: usize,
        mode: Mode,
    ) -> Result<f64, NumericError> {
        stepper.dense_at(t, &mut self.sample);
        match mode {
            Mode::Slip(sign) => Ok(sign * self.sample[self.n + index]),
            Mode::Stick => {
                self.stats.evaluations += 1;
                let (reaction, capacity) = self.ode.reaction(t, &self.sample, index)?;
                Ok(capacity - reaction.abs())
            }
        }
    }

    /// The first event of coordinate `index` in the last accepted step, if any.
    fn locate(
        &mut self,
        stepper: &Dopri5,
        index: usize,
        mode: Mode,
    ) -> Result<Option<f64>, NumericError> {
        let triggered = |before: f64, after: f64| match mode {
            Mode::Slip(_) => before > 0.0 && after <= 0.0,
            Mode::Stick => before >= 0.0 && after < 0.0,
        };
        let (t_start, t_stop) = (stepper.t_old(), stepper.t());
        let mut t_before = t_start;
        let mut before = self.event_value(stepper, t_start, index, mode)?;
        for sample in 1..=SAMPLES {
            let t_after = if sample == SAMPLES {
                t_stop
            } else {
                t_start + (t_stop - t_start) * sample as f64 / SAMPLES as f64
            };
            let after = self.event_value(stepper, t_after, index, mode)?;
            if triggered(before, after) {
                let tolerance = EVENT_TOLERANCE * t_after.abs().max(t_after - t_before);
                let root = illinois(
                    |t| self.event_value(stepper, t, index, mode),
                    t_before,
                    before,
                    t_after,
                    after,
                    tolerance,
                )?;
                return Ok(Some(root));
            }
            t_before = t_after;
            before = after;
        }
        Ok(None)
    }

    /// Runs the piecewise integration.
    fn run(
        mut self,
        t0: f64,
        mut y: Vec<f64>,
        options: &Options,
        out: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<Stats, NumericError> {
        let n = self.n;
        let t_end = options.t_end;
        // Initial modes: moving coordinates slip; those at rest are decided.
        let coordinates = self.coordinates.clone();
        for &(index, _) in &coordinates {
            let velocity = y[n + index];
            let mode = if velocity != 0.0 {
                Mode::Slip(velocity.signum())
            } else {
                Mode::Stick
            };
            self.apply(index, mode);
        }
        for &(index, _) in &coordinates {
            if y[n + index] == 0.0 {
                let mode = self.decide(t0, &y, index, false)?;
                self.apply(index, mode);
            }
        }
        let mut rows = RowSchedule::new(t0, t_end, options.every);
        let mut buffer = vec![0.0; 2 * n];
        out(t0, &y);
        let mut t = t0;
        let mut first_step = options.dt;
        while t < t_end {
            let mut stepper =
                Dopri5::new(&mut self.ode, t, &y, first_step, options, &mut self.stats)?;
            first_step = None;
            loop {
                stepper.step(&mut self.ode, &mut self.stats)?;
                let mut events: Vec<(usize, Mode, f64)> = Vec::new();
                for &(index, mode) in &self.coordinates.clone() {
                    if let Some(time) = self.locate(&stepper, index, mode)? {
                        events.push((index, mode, time));
                    }
                }
                let earliest = events
                    .iter()
                    .map(|event| event.2)
                    .fold(f64::INFINITY, f64::min);
                if earliest.is_finite() && earliest < stepper.t() {
                    stepper.redo_to(&mut self.ode, earliest, &mut self.stats)?;
                }
                y.copy_from_slice(stepper.y());
                t = stepper.t();
                let together = EVENT_TOLERANCE * 10.0 * t.abs().max(stepper.last_step());
                events.retain(|event| event.2 <= t + together);
                for &(index, _, _) in &events {
                    y[n + index] = 0.0;
                }
                rows.emit_step(
                    t,
                    &y,
                    &mut buffer,
                    |time, state| stepper.dense_at(time, state),
                    out,
                );
                if events.is_empty() {
                    if t >= t_end {
                        break;
                    }
                    continue;
                }
                for &(index, mode, _) in &events {
                    let must_slip = mode == Mode::Stick;
                    let new_mode = self.decide(t, &y, index, must_slip)?;
                    self.apply(index, new_mode);
                }
                self.stats.switches += events.len() as u64;
                if self.stats.switches > MAX_SWITCHES {
                    return Err(NumericError::TooManySwitches {
                        t,
                        limit: MAX_SWITCHES,
                    });
                }
                break;
            }
        }
        rows.finish(&y, out);
        Ok(self.stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    use crate::numeric::test_systems::ConstantMass;

    /// m x'' + k x = −μ m g sign(x') with mass 1, stiffness 1 (ω_n = 1).
    fn block(friction_force: f64) -> ConstantMass {
        ConstantMass::new(&[1.0], &[true], move |q, signs, f| {
            f[0] = -q[0] - friction_force * signs[0];
        })
    }

    type Rows = Vec<(f64, Vec<f64>)>;

    /// RK45 with tolerances tight enough that the global error over ten
    /// half-cycles stays below the 1e-8 the tests demand (at the default
    /// rtol 1e-8 it is about 1.5e-8).
    fn tight(t_end: f64) -> Options {
        Options {
            rtol: 1e-10,
            atol: 1e-12,
            ..Options::new(t_end)
        }
    }

    fn run(
        sys: &mut dyn MechanicalSystem,
        q0: &[f64],
        v0: &[f64],
        options: &Options,
    ) -> Result<(Rows, Stats), NumericError> {
        let mut rows = Vec::new();
        let stats = integrate_mechanical(sys, 0.0, q0, v0, options, &mut |t, y| {
            rows.push((t, y.to_vec()))
        })?;
        Ok((rows, stats))
    }

    /// The analytic block motion from x0 at rest: half-cycle k starts at
    /// t = kπ at the extreme X_k = (−1)^k (x0 − 2 k μmg/k), oscillating about
    /// sign(X_k) μmg/k, until an extreme with |X_k| ≤ μmg/k, where it stays.
    fn block_position(x0: f64, friction: f64, t: f64) -> f64 {
        let mut extreme = x0;
        let mut start = 0.0;
        while extreme.abs() > friction {
            if t <= start + PI {
                let centre = extreme.signum() * friction;
                return centre + (extreme - centre) * (t - start).cos();
            }
            extreme = -(extreme - 2.0 * extreme.signum() * friction);
            start += PI;
        }
        extreme
    }

    #[test]
    fn block_amplitude_drops_linearly_and_sticks_at_the_analytic_time() -> Result<(), NumericError>
    {
        let (x0, friction) = (1.02, 0.05);
        let mut block = block(friction);
        let (rows, stats) = run(&mut block, &[x0], &[0.0], &tight(40.0))?;
        // The first row from which the block is at rest for good.
        let rest = rows
            .iter()
            .rposition(|(_, y)| y[1] != 0.0 || y[0] != rows[rows.len() - 1].1[0])
            .map_or(0, |index| index + 1);
        let (t_stick, y_stick) = &rows[rest];
        // Extremes 1.02, −0.92, …, +0.02: sticks at the 10th zero of x', t = 10π.
        assert!((t_stick - 10.0 * PI).abs() < 1e-8, "stuck at {t_stick}");
        assert!(
            (y_stick[0] - 0.02).abs() < 1e-8,
            "stuck at x = {}",
            y_stick[0]
        );
        assert!(
            rows[rest..]
                .iter()
                .all(|(_, y)| y[0] == y_stick[0] && y[1] == 0.0)
        );
        // Velocity zeros before sticking: reversals at kπ, extremes falling by 2μmg/k.
        let extremes: Vec<(f64, f64)> = rows[..rest]
            .iter()
            .skip(1)
            .filter(|(_, y)| y[1] == 0.0)
            .map(|(t, y)| (*t, y[0]))
            .collect();
        assert_eq!(extremes.len(), 9);
        for (k, (t, x)) in extremes.iter().enumerate() {
            let k = k as f64 + 1.0;
            assert!((t - k * PI).abs() < 1e-8, "reversal {k} at {t}");
            let expected = (-1f64).powf(k) * (x0 - 2.0 * friction * k);
            assert!(
                (x - expected).abs() < 1e-8,
                "extreme {k}: {x} vs {expected}"
            );
        }
        for pair in extremes.windows(2) {
            let drop = pair[0].1.abs() - pair[1].1.abs();
            assert!((drop - 2.0 * friction).abs() < 1e-8, "drop {drop}");
        }
        assert_eq!(stats.switches, 10);
        Ok(())
    }

    #[test]
    fn rows_at_every_follow_the_piecewise_solution() -> Result<(), NumericError> {
        let (x0, friction) = (1.02, 0.05);
        let mut block = block(friction);
        let every = PI / 7.0;
        let options = Options {
            every: Some(every),
            ..tight(37.0)
        };
        let (rows, _) = run(&mut block, &[x0], &[0.0], &options)?;
        assert_eq!(rows.last().map(|row| row.0), Some(37.0));
        for (k, (t, y)) in rows.iter().enumerate() {
            if k + 1 < rows.len() {
                assert_eq!(*t, k as f64 * every);
            }
            let expected = block_position(x0, friction, *t);
            assert!(
                (y[0] - expected).abs() < 1e-8,
                "t = {t}: {} vs {expected}",
                y[0]
            );
        }
        Ok(())
    }

    #[test]
    fn block_within_the_friction_band_never_moves() -> Result<(), NumericError> {
        let mut block = block(0.05);
        let (rows, stats) = run(&mut block, &[0.04], &[0.0], &Options::new(10.0))?;
        assert!(rows.iter().all(|(_, y)| y[0] == 0.04 && y[1] == 0.0));
        assert_eq!(stats.switches, 0);
        // A moving start slips first: from x = 0, v = 1 the block oscillates about
        // x = −μg with amplitude √(μg² + 1), so it first stops at √(1 + μg²) − μg.
        let (rows, _) = run(&mut block, &[0.0], &[1.0], &Options::new(3.0))?;
        let peak = rows.iter().map(|(_, y)| y[0]).fold(f64::MIN, f64::max);
        let expected = (1.0f64 + 0.05 * 0.05).sqrt() - 0.05;
        assert!((peak - expected).abs() < 1e-8, "{peak} vs {expected}");
        Ok(())
    }

    /// Two coupled masses with mass matrix [[1, 0.2], [0.2, 0.5]], springs
    /// k1 = 1 (wall–x1), k2 = 2 (x1–x2), friction 0.3 on x1 only.
    fn coupled() -> ConstantMass {
        ConstantMass::new(&MASS, &[true, false], |q, signs, f| {
            f.copy_from_slice(&coupled_force(q, signs[0]));
        })
    }

    const MASS: [f64; 4] = [1.0, 0.2, 0.2, 0.5];
    const FRICTION: f64 = 0.3;

    /// The coupled masses' forces with sign s for x1.
    fn coupled_force(q: &[f64], sign: f64) -> [f64; 2] {
        [
            -q[0] - 2.0 * (q[0] - q[1]) - FRICTION * sign,
            -2.0 * (q[1] - q[0]),
        ]
    }

    fn coupled_energy(y: &[f64]) -> f64 {
        let kinetic =
            0.5 * (MASS[0] * y[2] * y[2] + 2.0 * MASS[1] * y[2] * y[3] + MASS[3] * y[3] * y[3]);
        kinetic + 0.5 * y[0] * y[0] + (y[0] - y[1]).powi(2)
    }

    #[test]
    fn coupled_masses_keep_the_stick_rule_and_lose_energy() -> Result<(), NumericError> {
        let (rows, stats) = run(
            &mut coupled(),
            &[0.0, 1.0],
            &[0.0, 0.0],
            &Options::new(60.0),
        )?;
        assert!(stats.switches >= 2, "{stats:?}");
        let mut stuck_rows = 0;
        for pair in rows.windows(2) {
            let (before, after) = (&pair[0].1, &pair[1].1);
            // Stuck between the two rows: x1 fixed and at rest.
            if before[2] == 0.0 && after[2] == 0.0 && before[0] == after[0] {
                stuck_rows += 1;
                // λ1 = (M a)_1 − f_1(0) with a1 = 0, a2 = f2/M22.
                let force = coupled_force(after, 0.0);
                let reaction = MASS[1] * force[1] / MASS[3] - force[0];
                assert!(reaction.abs() <= FRICTION * (1.0 + 1e-9), "λ = {reaction}");
            }
            let (e0, e1) = (coupled_energy(before), coupled_energy(after));
            assert!(e1 <= e0 + 1e-9 * e0.max(1e-3), "energy rose {e0} -> {e1}");
        }
        assert!(stuck_rows > 0);
        Ok(())
    }

    #[test]
    fn friction_needs_rk45_and_frictionless_systems_use_any_method() -> Result<(), NumericError> {
        let mut block = block(0.05);
        let options = Options {
            method: Method::Rk4,
            dt: Some(0.01),
            ..Options::new(1.0)
        };
        assert!(matches!(
            run(&mut block, &[1.0], &[0.0], &options),
            Err(NumericError::FrictionNeedsRk45)
        ));
        let mut spring = ConstantMass::new(&[2.0], &[false], |q, _signs, f| f[0] = -8.0 * q[0]);
        // ω = 2: x = cos 2t; RK4 with dt = 0.01 is accurate to ~1e-9.
        let (rows, _) = run(&mut spring, &[1.0], &[0.0], &options)?;
        for (t, y) in &rows {
            assert!((y[0] - (2.0 * t).cos()).abs() < 1e-8);
        }
        assert!(matches!(
            run(&mut spring, &[1.0, 2.0], &[0.0], &options),
            Err(NumericError::InvalidOptions(_))
        ));
        Ok(())
    }
}
