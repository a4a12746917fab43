//! The fixed-step integrators: explicit Euler, classical RK4 and velocity
//! Verlet. Step n ends at t0 + n*dt (computed, not accumulated); the last
//! step is shortened to end at t_end exactly.

use super::rows::RowSchedule;
use super::{MAX_STEPS, Method, NumericError, OdeSystem, Options, OptionsError, Stats};

/// Relative tolerance for "whole multiple" and "ends on a step" decisions.
const MULTIPLE_TOLERANCE: f64 = 1e-9;

/// Returns an error when any entry of `values` is not finite.
pub(crate) fn check_finite(t: f64, state: &[f64], values: &[f64]) -> Result<(), NumericError> {
    if values.iter().all(|value| value.is_finite()) {
        Ok(())
    } else {
        Err(NumericError::NonFinite {
            t,
            state: state.to_vec(),
        })
    }
}

/// Evaluates `sys.rhs`, counts it, and checks the result is finite.
pub(crate) fn evaluate(
    sys: &mut dyn OdeSystem,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    stats: &mut Stats,
) -> Result<(), NumericError> {
    stats.evaluations += 1;
    sys.rhs(t, y, dy)?;
    check_finite(t, y, dy)
}

/// Number of steps (the last possibly shorter) and rows-per-`every` of a
/// fixed-step run.
fn step_plan(t0: f64, options: &Options, dt: f64) -> Result<(u64, u64), NumericError> {
    let span = options.t_end - t0;
    let ratio = span / dt;
    let nearest = ratio.round();
    let steps = if (ratio - nearest).abs() <= MULTIPLE_TOLERANCE * ratio.max(1.0) {
        nearest.max(1.0)
    } else {
        ratio.ceil()
    };
    if steps > MAX_STEPS as f64 {
        return Err(NumericError::TooManySteps {
            t: t0,
            limit: MAX_STEPS,
        });
    }
    // `steps` is a whole number in [1, MAX_STEPS], so the cast is exact.
    let steps = steps as u64;
    let steps_per_row = match options.every {
        None => 1,
        Some(every) => {
            let multiple = every / dt;
            let whole = multiple.round();
            if whole < 1.0 || (multiple - whole).abs() > MULTIPLE_TOLERANCE * multiple {
                return Err(NumericError::EveryNotMultiple { every, dt });
            }
            // Beyond the step count the exact value does not matter.
            whole.min(u64::MAX as f64 / 2.0) as u64
        }
    };
    Ok((steps, steps_per_row))
}

/// Scratch vectors of the fixed-step methods.
struct Work {
    y: Vec<f64>,
    next: Vec<f64>,
    stage: Vec<f64>,
    k: [Vec<f64>; 4],
}

/// Runs Euler, RK4 or Verlet (per `options.method`).
pub(crate) fn integrate_fixed(
    sys: &mut dyn OdeSystem,
    t0: f64,
    y0: &[f64],
    options: &Options,
    out: &mut dyn FnMut(f64, &[f64]),
) -> Result<Stats, NumericError> {
    let dt = options.dt.ok_or(NumericError::MissingStep)?;
    let (steps, steps_per_row) = step_plan(t0, options, dt)?;
    let dim = y0.len();
    let mut stats = Stats::default();
    let mut work = Work {
        y: y0.to_vec(),
        next: vec![0.0; dim],
        stage: vec![0.0; dim],
        k: [
            vec![0.0; dim],
            vec![0.0; dim],
            vec![0.0; dim],
            vec![0.0; dim],
        ],
    };
    let mut rows = RowSchedule::new(t0, options.t_end, options.every);
    out(t0, y0);
    if options.method == Method::Verlet {
        // k[0] holds the acceleration at the start of the current step.
        evaluate(sys, t0, &work.y, &mut work.k[0], &mut stats)?;
    }
    let mut t = t0;
    for step_index in 1..=steps {
        let t_next = if step_index == steps {
            options.t_end
        } else {
            // u64 -> f64 exact below 2^53.
            t0 + step_index as f64 * dt
        };
        let h = t_next - t;
        match options.method {
            Method::Euler => euler_step(sys, t, h, &mut work, &mut stats)?,
            Method::Rk4 => rk4_step(sys, t, h, &mut work, &mut stats)?,
            Method::Verlet => verlet_step(sys, t, h, &mut work, &mut stats)?,
            Method::Rk45 => {
                return Err(OptionsError::NotFixedStep {
                    method: options.method,
                }
                .into());
            }
        }
        check_finite(t_next, &work.next, &work.next)?;
        if sys.project(t_next, &mut work.next)? && options.method == Method::Verlet {
            // Verlet's stored acceleration belongs to the unprojected state.
            evaluate(sys, t_next, &work.next, &mut work.k[0], &mut stats)?;
        }
        std::mem::swap(&mut work.y, &mut work.next);
        t = t_next;
        stats.steps += 1;
        rows.emit_fixed(step_index, steps_per_row, t, &work.y, out);
    }
    rows.finish(&work.y, out);
    Ok(stats)
}

/// y_next = y + h f(t, y).
fn euler_step(
    sys: &mut dyn OdeSystem,
    t: f64,
    h: f64,
    work: &mut Work,
    stats: &mut Stats,
) -> Result<(), NumericError> {
    evaluate(sys, t, &work.y, &mut work.k[0], stats)?;
    for ((next, y), k) in work.next.iter_mut().zip(&work.y).zip(&work.k[0]) {
        *next = y + h * k;
    }
    Ok(())
}

/// One classical Runge–Kutta step (Butcher tableau 0, 1/2, 1/2, 1; weights 1/6, 1/3, 1/3, 1/6).
fn rk4_step(
    sys: &mut dyn OdeSystem,
    t: f64,
    h: f64,
    work: &mut Work,
    stats: &mut Stats,
) -> Result<(), NumericError> {
    let Work { y, next, stage, k } = work;
    let [k1, k2, k3, k4] = k;
    evaluate(sys, t, y, k1, stats)?;
    for ((s, y), k) in stage.iter_mut().zip(y.iter()).zip(k1.iter()) {
        *s = y + 0.5 * h * k;
    }
    evaluate(sys, t + 0.5 * h, stage, k2, stats)?;
    for ((s, y), k) in stage.iter_mut().zip(y.iter()).zip(k2.iter()) {
        *s = y + 0.5 * h * k;
    }
    evaluate(sys, t + 0.5 * h, stage, k3, stats)?;
    for ((s, y), k) in stage.iter_mut().zip(y.iter()).zip(k3.iter()) {
        *s = y + h * k;
    }
    evaluate(sys, t + h, stage, k4, stats)?;
    for (index, value) in next.iter_mut().enumerate() {
        *value = y[index] + h / 6.0 * (k1[index] + 2.0 * (k2[index] + k3[index]) + k4[index]);
    }
    Ok(())
}

/// One velocity-Verlet step for y = [q, v] with a = dy[n..2n] of `sys.rhs`
/// (the q-part of the right-hand side is assumed to be v and not used):
///
/// v_half = v + h/2 a_n; q_next = q + h v_half;
/// a_next = a(t + h, q_next, v_half); v_next = v_half + h/2 a_next.
///
/// a_next is reused as a_n of the following step (one evaluation per step).
/// For velocity-independent forces this is the symplectic, second-order
/// Störmer–Verlet scheme; a velocity-dependent force (damping) is evaluated
/// with the half-step velocity, which makes that part first order.
fn verlet_step(
    sys: &mut dyn OdeSystem,
    t: f64,
    h: f64,
    work: &mut Work,
    stats: &mut Stats,
) -> Result<(), NumericError> {
    let Work { y, next, k, .. } = work;
    let n = y.len() / 2;
    let [acceleration, acceleration_next, ..] = k;
    for index in 0..n {
        let v_half = y[n + index] + 0.5 * h * acceleration[n + index];
        next[n + index] = v_half;
        next[index] = y[index] + h * v_half;
    }
    evaluate(sys, t + h, next, acceleration_next, stats)?;
    for (v, a) in next[n..].iter_mut().zip(&acceleration_next[n..]) {
        *v += 0.5 * h * a;
    }
    std::mem::swap(acceleration, acceleration_next);
    Ok(())
}
