//! Dormand–Prince 5(4) (DOPRI5, Hairer–Nørsett–Wanner) with error control in
//! the mixed norm, PI step-size control, FSAL, Hairer's automatic initial
//! step and the standard 4th-order continuous extension for dense output.

use super::fixed::check_finite;
use super::rows::RowSchedule;
use super::{MAX_STEPS, NumericError, OdeSystem, Options, Stats};

// Butcher tableau of Dormand–Prince 5(4).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th- minus 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's contd5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Step-size control: safety factor, bounds of h_new/h, PI exponent β.
const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 5.0;
const BETA: f64 = 0.04;
/// A step below this fraction of max(|t|, run length) is an underflow.
const UNDERFLOW: f64 = 1e-14;

/// What a stage evaluation found.
enum Attempt {
    /// The stages are finite; the scaled error norm.
    Error(f64),
    /// A stage was not finite: its time and state.
    NonFinite(f64, Vec<f64>),
}

/// A DOPRI5 stepper: the current point, the proposed step and the dense
/// output of the last accepted step.
pub(crate) struct Dopri5 {
    t: f64,
    y: Vec<f64>,
    t_end: f64,
    span: f64,
    rtol: f64,
    atol: f64,
    /// Proposed size of the next step.
    h: f64,
    /// k[0] = f(t, y) (FSAL); k[1..7] the stages of the last attempt.
    k: [Vec<f64>; 7],
    y_new: Vec<f64>,
    stage: Vec<f64>,
    facold: f64,
    rejected_last: bool,
    t_old: f64,
    h_old: f64,
    y_old: Vec<f64>,
    /// Coefficients of the continuous extension of the last accepted step.
    dense: [Vec<f64>; 4],
}

impl Dopri5 {
    /// Starts at `(t0, y0)` with the end time and tolerances of `options`;
    /// the first step is `first_step` or Hairer's initial-step heuristic, at
    /// most `t_end - t0`.
    pub(crate) fn new(
        sys: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
        first_step: Option<f64>,
        options: &Options,
        stats: &mut Stats,
    ) -> Result<Self, NumericError> {
        let (t_end, rtol, atol) = (options.t_end, options.rtol, options.atol);
        let dim = y0.len();
        let zeros = || vec![0.0; dim];
        let mut stepper = Dopri5 {
            t: t0,
            y: y0.to_vec(),
            t_end,
            span: t_end - t0,
            rtol,
            atol,
            h: 0.0,
            k: [
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
            ],
            y_new: zeros(),
            stage: zeros(),
            facold: 1e-4,
            rejected_last: false,
            t_old: t0,
            h_old: 0.0,
            y_old: y0.to_vec(),
            dense: [zeros(), zeros(), zeros(), zeros()],
        };
        stepper.evaluate_first(sys, stats)?;
        let h = match first_step {
            Some(h) => h,
            None => stepper.initial_step(sys, stats)?,
        };
        stepper.h = h.min(stepper.span);
        Ok(stepper)
    }

    /// Current time.
    pub(crate) fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub(crate) fn y(&self) -> &[f64] {
        &self.y
    }

    /// Start time of the last accepted step.
    pub(crate) fn t_old(&self) -> f64 {
        self.t_old
    }

    /// Size of the last accepted step (0 before the first).
    pub(crate) fn last_step(&self) -> f64 {
        self.h_old
    }

    /// k[0] = f(t, y), checked finite.
    fn evaluate_first(
        &mut self,
        sys: &mut dyn OdeSystem,
        stats: &mut Stats,
    ) -> Result<(), NumericError> {
        stats.evaluations += 1;
        sys.rhs(self.t, &self.y, &mut self.k[0])?;
        check_finite(self.t, &self.y, &self.k[0])
    }

    /// Hairer's initial step (HINIT of DOPRI5, order 5), at most the run length.
    fn initial_step(
        &mut self,
        sys: &mut dyn OdeSystem,
        stats: &mut Stats,
    ) -> Result<f64, NumericError> {
        let scale = |y: f64| self.atol + self.rtol * y.abs();
        let mut norm_f = 0.0;
        let mut norm_y = 0.0;
        for (y, f) in self.y.iter().zip(&self.k[0]) {
            norm_f += (f / scale(*y)).powi(2);
            norm_y += (y / scale(*y)).powi(2);
        }
        let mut h = if norm_f <= 1e-10 || norm_y <= 1e-10 {
            1e-6
        } else {
            (norm_y / norm_f).sqrt() * 0.01
        };
        h = h.min(self.span);
        for ((stage, y), f) in self.stage.iter_mut().zip(&self.y).zip(&self.k[0]) {
            *stage = y + h * f;
        }
        stats.evaluations += 1;
        sys.rhs(self.t + h, &self.stage, &mut self.k[1])?;
        let mut second = 0.0;
        for ((y, f0), f1) in self.y.iter().zip(&self.k[0]).zip(&self.k[1]) {
            second += ((f1 - f0) / scale(*y)).powi(2);
        }
        let second = second.sqrt() / h;
        let larger = if second.is_finite() {
            second.max(norm_f.sqrt())
        } else {
            // The trial derivative was not finite: be cautious.
            return Ok((h * 1e-3).max(UNDERFLOW * self.span));
        };
        let from_derivatives = if larger <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / larger).powf(1.0 / 5.0)
        };
        Ok((100.0 * h).min(from_derivatives).min(self.span))
    }

    /// Computes the stages and y_new for step `h` from (t, y) with k[0] set.
    fn attempt(
        &mut self,
        sys: &mut dyn OdeSystem,
        h: f64,
        stats: &mut Stats,
    ) -> Result<Attempt, NumericError> {
        let t = self.t;
        let rows: [(f64, &[f64]); 5] = [
            (C2, &[A21]),
            (C3, &[A31, A32]),
            (C4, &[A41, A42, A43]),
            (C5, &[A51, A52, A53, A54]),
            (1.0, &[A61, A62, A63, A64, A65]),
        ];
        for (row, (c, weights)) in rows.iter().enumerate() {
            let (done, rest) = self.k.split_at_mut(row + 1);
            for (index, stage) in self.stage.iter_mut().enumerate() {
                let mut sum = 0.0;
                for (weight, k) in weights.iter().zip(done.iter()) {
                    sum += weight * k[index];
                }
                *stage = self.y[index] + h * sum;
            }
            let stage_time = t + c * h;
            stats.evaluations += 1;
            sys.rhs(stage_time, &self.stage, &mut rest[0])?;
            if !rest[0].iter().chain(&self.stage).all(|v| v.is_finite()) {
                return Ok(Attempt::NonFinite(stage_time, self.stage.clone()));
            }
        }
        for (index, y_new) in self.y_new.iter_mut().enumerate() {
            let k = &self.k;
            *y_new = self.y[index]
                + h * (A71 * k[0][index]
                    + A73 * k[2][index]
                    + A74 * k[3][index]
                    + A75 * k[4][index]
                    + A76 * k[5][index]);
        }
        stats.evaluations += 1;
        sys.rhs(t + h, &self.y_new, &mut self.k[6])?;
        if !self.k[6].iter().chain(&self.y_new).all(|v| v.is_finite()) {
            return Ok(Attempt::NonFinite(t + h, self.y_new.clone()));
        }
        let mut sum = 0.0;
        for index in 0..self.y.len() {
            let k = &self.k;
            let estimate = h
                * (E1 * k[0][index]
                    + E3 * k[2][index]
                    + E4 * k[3][index]
                    + E5 * k[4][index]
                    + E6 * k[5][index]
                    + E7 * k[6][index]);
            let scale = self.atol + self.rtol * self.y[index].abs().max(self.y_new[index].abs());
            sum += (estimate / scale).powi(2);
        }
        let dim = self.y.len().max(1) as f64;
        Ok(Attempt::Error((sum / dim).sqrt()))
    }

    /// Accepts the last attempt of size `h`, ending at `t_new`: stores the
    /// dense output, moves to y_new and keeps f(t_new, y_new) (FSAL).
    fn accept(&mut self, h: f64, t_new: f64) {
        let [ydiff, bspl, third, fourth] = &mut self.dense;
        for index in 0..self.y.len() {
            let k = &self.k;
            let difference = self.y_new[index] - self.y[index];
            let b = h * k[0][index] - difference;
            ydiff[index] = difference;
            bspl[index] = b;
            third[index] = difference - h * k[6][index] - b;
            fourth[index] = h
                * (D1 * k[0][index]
                    + D3 * k[2][index]
                    + D4 * k[3][index]
                    + D5 * k[4][index]
                    + D6 * k[5][index]
                    + D7 * k[6][index]);
        }
        std::mem::swap(&mut self.y_old, &mut self.y);
        std::mem::swap(&mut self.y, &mut self.y_new);
        self.k.swap(0, 6);
        self.t_old = self.t;
        self.h_old = h;
        self.t = t_new;
    }

    /// Takes one accepted step towards `t_end` (retrying rejected ones).
    pub(crate) fn step(
        &mut self,
        sys: &mut dyn OdeSystem,
        stats: &mut Stats,
    ) -> Result<(), NumericError> {
        let expo = 0.2 - BETA * 0.75;
        let mut non_finite: Option<(f64, Vec<f64>)> = None;
        loop {
            if stats.steps + stats.rejected >= MAX_STEPS {
                return Err(NumericError::TooManySteps {
                    t: self.t,
                    limit: MAX_STEPS,
                });
            }
            let mut h = self.h;
            let last = self.t + 1.01 * h >= self.t_end;
            if last {
                h = self.t_end - self.t;
            }
            if h.is_nan() || h <= UNDERFLOW * self.t.abs().max(self.span) {
                return Err(match non_finite {
                    Some((t, state)) => NumericError::NonFinite { t, state },
                    None => NumericError::StepSizeUnderflow {
                        t: self.t,
                        state: self.y.clone(),
                    },
                });
            }
            let error = match self.attempt(sys, h, stats)? {
                Attempt::Error(error) => error,
                Attempt::NonFinite(t, state) => {
                    non_finite = Some((t, state));
                    f64::INFINITY
                }
            };
            let growth = error.powf(expo);
            if error <= 1.0 {
                let factor = (growth / self.facold.powf(BETA) / SAFETY)
                    .clamp(1.0 / MAX_FACTOR, 1.0 / MIN_FACTOR);
                let mut h_next = h / factor;
                if self.rejected_last {
                    h_next = h_next.min(h);
                }
                self.facold = error.max(1e-4);
                self.rejected_last = false;
                let t_new = if last { self.t_end } else { self.t + h };
                self.accept(h, t_new);
                if sys.project(self.t, &mut self.y)? {
                    // The FSAL stage belongs to the unprojected state.
                    self.evaluate_first(sys, stats)?;
                }
                self.h = h_next;
                stats.steps += 1;
                return Ok(());
            }
            let shrink = if error.is_finite() {
                (growth / SAFETY).min(1.0 / MIN_FACTOR)
            } else {
                1.0 / MIN_FACTOR
            };
            self.h = h / shrink;
            self.rejected_last = true;
            stats.rejected += 1;
        }
    }

    /// Replaces the last accepted step by one from its start to `t_target`
    /// (in `(t_old, t]`), taken without error control: used to end a
    /// segment exactly at an event. The dense output then covers the new step.
    pub(crate) fn redo_to(
        &mut self,
        sys: &mut dyn OdeSystem,
        t_target: f64,
        stats: &mut Stats,
    ) -> Result<(), NumericError> {
        std::mem::swap(&mut self.y, &mut self.y_old);
        self.t = self.t_old;
        self.evaluate_first(sys, stats)?;
        let h = t_target - self.t;
        if let Attempt::NonFinite(t, state) = self.attempt(sys, h, stats)? {
            return Err(NumericError::NonFinite { t, state });
        }
        self.accept(h, t_target);
        Ok(())
    }

    /// The dense output of the last accepted step at `t` (in [t_old, t]).
    pub(crate) fn dense_at(&self, t: f64, out: &mut [f64]) {
        let theta = if self.h_old > 0.0 {
            (t - self.t_old) / self.h_old
        } else {
            1.0
        };
        let theta1 = 1.0 - theta;
        let [ydiff, bspl, third, fourth] = &self.dense;
        for (index, value) in out.iter_mut().enumerate() {
            *value = self.y_old[index]
                + theta
                    * (ydiff[index]
                        + theta1 * (bspl[index] + theta * (third[index] + theta1 * fourth[index])));
        }
    }
}

/// Runs DOPRI5 from `(t0, y0)` to `options.t_end`, emitting rows.
pub(crate) fn integrate_dopri5(
    sys: &mut dyn OdeSystem,
    t0: f64,
    y0: &[f64],
    options: &Options,
    out: &mut dyn FnMut(f64, &[f64]),
) -> Result<Stats, NumericError> {
    let mut stats = Stats::default();
    let mut stepper = Dopri5::new(sys, t0, y0, options.dt, options, &mut stats)?;
    let mut rows = RowSchedule::new(t0, options.t_end, options.every);
    let mut buffer = vec![0.0; y0.len()];
    out(t0, y0);
    while stepper.t() < options.t_end {
        stepper.step(sys, &mut stats)?;
        rows.emit_step(
            stepper.t(),
            stepper.y(),
            &mut buffer,
            |t, state| stepper.dense_at(t, state),
            out,
        );
    }
    rows.finish(stepper.y(), out);
    Ok(stats)
}
