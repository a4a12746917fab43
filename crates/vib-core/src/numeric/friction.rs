//! Coulomb contacts (spec §3.4): piecewise DOPRI5 integration of a
//! [`MechanicalSystem`] with a stick/slip mode per contact, switches
//! located on the dense output, and seamless output rows across the pieces.
//!
//! A contact k has the relative velocity w_k = c_k·v + b_k. Slipping, its
//! sign is held at s = ±1 and its event is s·w_k reaching 0 (sampled on the
//! dense output at 4 points per step, cheap: w is linear in the state).
//! Stuck, w_k is held and its friction multiplier σ_k solved in every
//! evaluation (see [`MechanicalOde`]); its event is |σ_k| reaching 1. The
//! stage evaluations of each step already give σ_k at six points of the
//! step, so the dense output is searched (with evaluations) only when one
//! of them reached the limit: a contact that stays stuck costs nothing per
//! step beyond the reduced system.
//!
//! A located event (refined by the Illinois method to 1e-12 relative in
//! time) ends the step exactly there (the step is retaken: no step crosses
//! a switch). Then every contact at zero relative velocity — the stuck ones
//! and those whose velocity just reached zero — has its w set to exactly 0
//! (an impulse in the kinetic-energy metric of the size of the event
//! tolerance) and all of them are decided together ([`stick_set`]): the
//! consistent set of stuck contacts with their forces within their limits,
//! the others slipping the way they are pushed. A contact whose force
//! reached its limit slips the way it was pushed.
//!
//! Only [`Method::Rk45`] is supported with contacts (the fixed-step methods
//! return [`NumericError::FrictionNeedsRk45`]); without contacts every
//! method runs through [`integrate`].

mod stick_set;

use super::dopri::Dopri5;
use super::mechanical::{ContactMode, MechanicalOde};
use super::roots::illinois;
use super::rows::RowSchedule;
use super::{
    MAX_SWITCHES, MechanicalSystem, Method, NumericError, Options, OptionsError, Stats, integrate,
    validate,
};
use stick_set::{StickProblem, decide};

/// Interior samples per step (plus the step's end) searched for a sign change.
const SAMPLES: usize = 4;
/// Relative time accuracy of a located event.
const EVENT_TOLERANCE: f64 = 1e-12;

/// What one contact did over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactHistory {
    /// Phases in which it slipped (a reversal through zero starts a new one).
    pub slip_phases: u64,
    /// Phases in which it was stuck.
    pub stick_phases: u64,
    /// When it stuck for the last time, if it was stuck at the end.
    pub stuck_since: Option<f64>,
}

/// Integrates `sys` from `(t0, q0, v0)` with state rows `[q, v]`, like
/// [`integrate`], deciding the contacts' stick and slip (see the module
/// documentation); the statistics only. See [`integrate_contacts`].
pub fn integrate_mechanical(
    sys: &mut dyn MechanicalSystem,
    t0: f64,
    q0: &[f64],
    v0: &[f64],
    options: &Options,
    out: &mut dyn FnMut(f64, &[f64]),
) -> Result<Stats, NumericError> {
    integrate_contacts(sys, t0, q0, v0, options, out).map(|(stats, _)| stats)
}

/// [`integrate_mechanical`], with what each contact did. Without contacts
/// this is [`integrate`] on a [`MechanicalOde`] for any method; with
/// contacts it needs [`Method::Rk45`] and returns
/// [`NumericError::FrictionNeedsRk45`] otherwise.
/// [`NumericError::TooManySwitches`] bounds chattering.
pub fn integrate_contacts(
    sys: &mut dyn MechanicalSystem,
    t0: f64,
    q0: &[f64],
    v0: &[f64],
    options: &Options,
    out: &mut dyn FnMut(f64, &[f64]),
) -> Result<(Stats, Vec<ContactHistory>), NumericError> {
    let mut ode = MechanicalOde::new(sys)?;
    let n = ode.n();
    if q0.len() != n || v0.len() != n {
        return Err(OptionsError::InitialPositions {
            positions: q0.len(),
            velocities: v0.len(),
            coordinates: n,
        }
        .into());
    }
    let y0: Vec<f64> = q0.iter().chain(v0).copied().collect();
    let count = ode.contacts().len();
    if count == 0 {
        return integrate(&mut ode, t0, &y0, options, out).map(|stats| (stats, Vec::new()));
    }
    validate(t0, &y0, 2 * n, options)?;
    if options.method != Method::Rk45 {
        return Err(NumericError::FrictionNeedsRk45);
    }
    let mut run = ContactRun {
        ode,
        n,
        stats: Stats::default(),
        history: vec![ContactHistory::default(); count],
        sample: vec![0.0; 2 * n],
    };
    run.run(t0, y0, options, out)?;
    Ok((run.stats, run.history))
}

/// The state of a piecewise integration with contacts.
struct ContactRun<'s> {
    ode: MechanicalOde<'s>,
    n: usize,
    stats: Stats,
    history: Vec<ContactHistory>,
    sample: Vec<f64>,
}

impl ContactRun<'_> {
    /// Relative velocity of contact k at state y.
    fn relative_velocity(&self, k: usize, y: &[f64]) -> f64 {
        self.ode.contacts()[k].velocity(&y[self.n..])
    }

    /// Sets the modes of the contacts in `zero` (all at w = 0 in `y`, the
    /// others slipping) jointly, `forced[i]` the slip direction a contact
    /// must take. Counts phases and switches; `first` marks the start.
    fn settle(
        &mut self,
        t: f64,
        y: &mut [f64],
        zero: &[usize],
        forced: &[Option<f64>],
        first: bool,
    ) -> Result<(), NumericError> {
        self.ode.project(t, y, zero)?;
        self.stats.evaluations += 1;
        let (w, r) = self.ode.stick_problem(t, y, zero)?;
        let modes = decide(&StickProblem {
            w: &w,
            r: &r,
            forced,
        });
        for (&k, &mode) in zero.iter().zip(&modes) {
            let old = self.ode.modes()[k];
            if first || old != mode {
                if !first {
                    self.stats.switches += 1;
                }
                self.start_phase(k, mode, t);
            }
            self.ode.set_mode(k, mode);
        }
        Ok(())
    }

    /// Records the start of a phase of contact k.
    fn start_phase(&mut self, k: usize, mode: ContactMode, t: f64) {
        let entry = &mut self.history[k];
        match mode {
            ContactMode::Stick => {
                entry.stick_phases += 1;
                entry.stuck_since = Some(t);
            }
            ContactMode::Slip(_) => {
                entry.slip_phases += 1;
                entry.stuck_since = None;
            }
        }
    }

    /// The event function of contact k at `t` on the dense output
    /// (positive while its mode holds).
    fn event_value(&mut self, stepper: &Dopri5, t: f64, k: usize) -> Result<f64, NumericError> {
        stepper.dense_at(t, &mut self.sample);
        match self.ode.modes()[k] {
            ContactMode::Slip(sign) => Ok(sign * self.relative_velocity(k, &self.sample)),
            ContactMode::Stick => {
                self.stats.evaluations += 1;
                self.ode.evaluate(t, &self.sample)?;
                Ok(1.0 - self.ode.multipliers()[k].abs())
            }
        }
    }

    /// The first event of contact k in the last accepted step, if any.
    fn locate(&mut self, stepper: &Dopri5, k: usize) -> Result<Option<f64>, NumericError> {
        let mode = self.ode.modes()[k];
        if mode == ContactMode::Stick && self.ode.peaks()[k] < 1.0 {
            // No stage of the step came near the limit.
            return Ok(None);
        }
        let triggered = |before: f64, after: f64| match mode {
            ContactMode::Slip(_) => before > 0.0 && after <= 0.0,
            ContactMode::Stick => before >= 0.0 && after < 0.0,
        };
        let (t_start, t_stop) = (stepper.t_old(), stepper.t());
        let mut t_before = t_start;
        let mut before = self.event_value(stepper, t_start, k)?;
        for sample in 1..=SAMPLES {
            let t_after = if sample == SAMPLES {
                t_stop
            } else {
                t_start + (t_stop - t_start) * sample as f64 / SAMPLES as f64
            };
            let after = self.event_value(stepper, t_after, k)?;
            if triggered(before, after) {
                let tolerance = EVENT_TOLERANCE * t_after.abs().max(t_after - t_before);
                let root = illinois(
                    |t| self.event_value(stepper, t, k),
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
        &mut self,
        t0: f64,
        mut y: Vec<f64>,
        options: &Options,
        out: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<(), NumericError> {
        let t_end = options.t_end;
        let count = self.history.len();
        // Moving contacts slip; those at rest are decided together.
        let mut zero = Vec::new();
        for k in 0..count {
            let w = self.relative_velocity(k, &y);
            if w == 0.0 {
                zero.push(k);
            } else {
                self.ode.set_mode(k, ContactMode::Slip(w.signum()));
                self.start_phase(k, ContactMode::Slip(w.signum()), t0);
            }
        }
        if !zero.is_empty() {
            self.settle(t0, &mut y, &zero, &vec![None; zero.len()], true)?;
        }
        let mut rows = RowSchedule::new(t0, t_end, options.every);
        let mut buffer = vec![0.0; y.len()];
        out(t0, &y);
        let mut t = t0;
        let mut first_step = options.dt;
        while t < t_end {
            let mut stepper =
                Dopri5::new(&mut self.ode, t, &y, first_step, options, &mut self.stats)?;
            first_step = None;
            loop {
                self.ode.reset_peaks();
                stepper.step(&mut self.ode, &mut self.stats)?;
                let mut events: Vec<(usize, f64)> = Vec::new();
                for k in 0..count {
                    if let Some(time) = self.locate(&stepper, k)? {
                        events.push((k, time));
                    }
                }
                let earliest = events
                    .iter()
                    .map(|event| event.1)
                    .fold(f64::INFINITY, f64::min);
                if earliest.is_finite() && earliest < stepper.t() {
                    stepper.redo_to(&mut self.ode, earliest, &mut self.stats)?;
                }
                y.copy_from_slice(stepper.y());
                t = stepper.t();
                let together = EVENT_TOLERANCE * 10.0 * t.abs().max(stepper.last_step());
                events.retain(|event| event.1 <= t + together);
                if events.is_empty() {
                    rows.emit_step(
                        t,
                        &y,
                        &mut buffer,
                        |time, state| stepper.dense_at(time, state),
                        out,
                    );
                    if t >= t_end {
                        break;
                    }
                    continue;
                }
                // The forces of the stuck contacts at the event, for the
                // direction a released one slips.
                self.stats.evaluations += 1;
                self.ode.evaluate(t, &y)?;
                let mut zero: Vec<usize> = Vec::new();
                let mut forced: Vec<Option<f64>> = Vec::new();
                for k in 0..count {
                    let event = events.iter().any(|e| e.0 == k);
                    match self.ode.modes()[k] {
                        ContactMode::Stick => {
                            zero.push(k);
                            forced.push(event.then(|| self.ode.multipliers()[k].signum()));
                        }
                        ContactMode::Slip(_) if event => {
                            zero.push(k);
                            forced.push(None);
                        }
                        ContactMode::Slip(_) => {}
                    }
                }
                let mut settled = y.clone();
                self.settle(t, &mut settled, &zero, &forced, false)?;
                y = settled;
                rows.emit_step(
                    t,
                    &y,
                    &mut buffer,
                    |time, state| stepper.dense_at(time, state),
                    out,
                );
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
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    use crate::numeric::test_systems::ConstantMass;

    /// m x'' + k x = −μ m g sign(x') with mass 1, stiffness 1 (ω_n = 1).
    fn block(friction_force: f64) -> ConstantMass {
        ConstantMass::new(&[1.0], &[&[1.0]], move |q, signs, f| {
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
        ConstantMass::new(&MASS, &[&[1.0, 0.0]], |q, signs, f| {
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
    fn a_belt_carries_the_block_until_the_spring_exceeds_the_friction() -> Result<(), NumericError>
    {
        // m = k = 1, F = 0.5, belt speed 0.2: x'' = −x + F from rest reaches
        // the belt's speed at F sin t = 0.2, x = F(1 − cos t) < F, and sticks;
        // carried at 0.2 until x = F/k, where it releases at the belt's speed.
        let (friction, belt) = (0.5, 0.2);
        let mut block = ConstantMass::new(&[1.0], &[&[1.0]], move |q, signs, f| {
            f[0] = -q[0] - friction * signs[0];
        })
        .with_offsets(&[-belt]);
        let (rows, stats) = run(&mut block, &[0.0], &[0.0], &tight(3.0))?;
        let t_stick = (belt / friction).asin();
        let x_stick = friction * (1.0 - t_stick.cos());
        let t_release = t_stick + (friction - x_stick) / belt;
        let carried: Vec<&(f64, Vec<f64>)> = rows.iter().filter(|(_, y)| y[1] == belt).collect();
        let (first, last) = (carried[0], carried[carried.len() - 1]);
        assert!((first.0 - t_stick).abs() < 1e-9, "stuck at {}", first.0);
        assert!((first.1[0] - x_stick).abs() < 1e-9);
        assert!((last.0 - t_release).abs() < 1e-9, "released at {}", last.0);
        assert!((last.1[0] - friction).abs() < 1e-9);
        assert!(stats.switches >= 2);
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
        let mut spring = ConstantMass::new(&[2.0], &[], |q, _signs, f| f[0] = -8.0 * q[0]);
        // ω = 2: x = cos 2t; RK4 with dt = 0.01 is accurate to ~1e-9.
        let (rows, _) = run(&mut spring, &[1.0], &[0.0], &options)?;
        for (t, y) in &rows {
            assert!((y[0] - (2.0 * t).cos()).abs() < 1e-8);
        }
        let error = run(&mut spring, &[1.0, 2.0], &[0.0], &options).expect_err("2 positions");
        assert_eq!(
            error,
            NumericError::InvalidOptions(OptionsError::InitialPositions {
                positions: 2,
                velocities: 1,
                coordinates: 1
            })
        );
        assert_eq!(
            error.to_string(),
            "invalid simulation options: the initial state has 2 positions and 1 velocities, the \
             system has 1 coordinates"
        );
        Ok(())
    }
}
