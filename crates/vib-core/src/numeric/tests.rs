//! Tests of [`integrate`] against closed forms and independent computations.

use super::*;
use proptest::prelude::*;

/// m x'' + c x' + k x = 0 as y = [x, v].
struct Oscillator {
    m: f64,
    c: f64,
    k: f64,
}

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        dy[0] = y[1];
        dy[1] = (-self.c * y[1] - self.k * y[0]) / self.m;
        Ok(())
    }
}

/// A scalar x' = f(t, x) given by a function.
struct Scalar(fn(f64, f64) -> f64);

impl OdeSystem for Scalar {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        dy[0] = (self.0)(t, y[0]);
        Ok(())
    }
}

/// The pendulum θ'' + (g/l) sin θ = 0.
struct Pendulum {
    g_over_l: f64,
}

impl OdeSystem for Pendulum {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        dy[0] = y[1];
        dy[1] = -self.g_over_l * y[0].sin();
        Ok(())
    }
}

type Rows = Vec<(f64, Vec<f64>)>;

fn run(
    sys: &mut dyn OdeSystem,
    y0: &[f64],
    options: &Options,
) -> Result<(Rows, Stats), NumericError> {
    let mut rows = Vec::new();
    let stats = integrate(sys, 0.0, y0, options, &mut |t, y| {
        rows.push((t, y.to_vec()))
    })?;
    Ok((rows, stats))
}

fn fixed(method: Method, dt: f64, t_end: f64) -> Options {
    Options {
        method,
        dt: Some(dt),
        ..Options::new(t_end)
    }
}

/// Closed-form x(t) of m x'' + c x' + k x = 0 from (x0, v0).
fn closed_form(o: &Oscillator, x0: f64, v0: f64, t: f64) -> f64 {
    let omega_n = (o.k / o.m).sqrt();
    let zeta = o.c / (2.0 * (o.k * o.m).sqrt());
    if zeta < 1.0 {
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        (-zeta * omega_n * t).exp()
            * (x0 * (omega_d * t).cos()
                + (v0 + zeta * omega_n * x0) / omega_d * (omega_d * t).sin())
    } else if zeta == 1.0 {
        (x0 + (v0 + omega_n * x0) * t) * (-omega_n * t).exp()
    } else {
        let root = omega_n * (zeta * zeta - 1.0).sqrt();
        let (r1, r2) = (-zeta * omega_n + root, -zeta * omega_n - root);
        let a = (v0 - r2 * x0) / (r1 - r2);
        a * (r1 * t).exp() + (x0 - a) * (r2 * t).exp()
    }
}

#[test]
fn rk45_matches_closed_forms_of_the_damped_oscillator() -> Result<(), NumericError> {
    // m = 1, k = 4: ω_n = 2; c = 0, 0.4, 4 (critical), 10 (ζ = 2.5).
    for c in [0.0, 0.4, 4.0, 10.0] {
        let mut oscillator = Oscillator { m: 1.0, c, k: 4.0 };
        let (x0, v0) = (1.0, 0.5);
        let options = Options {
            every: Some(0.05),
            ..Options::new(20.0)
        };
        let (rows, _) = run(&mut oscillator, &[x0, v0], &options)?;
        let amplitude = rows
            .iter()
            .map(|(t, _)| closed_form(&oscillator, x0, v0, *t).abs())
            .fold(0.0, f64::max);
        let worst = rows
            .iter()
            .map(|(t, y)| (y[0] - closed_form(&oscillator, x0, v0, *t)).abs() / amplitude)
            .fold(0.0, f64::max);
        assert!(worst <= 1e-7, "c = {c}: relative error {worst:e}");
    }
    Ok(())
}

#[test]
fn euler_reproduces_the_matrix_power_exactly() -> Result<(), NumericError> {
    // Dyadic m, c, k, Δt keep every product exact, so (I + Δt A)^n x0 and
    // Euler agree to the last bit.
    let (m, c, k, dt) = (1.0, 0.5, 4.0, 0.125);
    let mut oscillator = Oscillator { m, c, k };
    let steps = 8;
    let (rows, stats) = run(
        &mut oscillator,
        &[1.0, 0.0],
        &fixed(Method::Euler, dt, dt * steps as f64),
    )?;
    assert_eq!(stats.steps, steps);
    let step_matrix = nalgebra::Matrix2::new(1.0, dt, -dt * k / m, 1.0 - dt * c / m);
    let mut x = nalgebra::Vector2::new(1.0, 0.0);
    for (index, (t, y)) in rows.iter().enumerate() {
        assert_eq!(*t, index as f64 * dt);
        let scale = x.norm();
        assert!((y[0] - x[0]).abs() <= 1e-15 * scale && (y[1] - x[1]).abs() <= 1e-15 * scale);
        x = step_matrix * x;
    }
    Ok(())
}

#[test]
fn euler_on_exponential_decay_matches_example_1_9_1() -> Result<(), NumericError> {
    // x' = a x, a = −3, Δt = 0.5, x0 = 1: x1 = −0.5, x2 = 0.25.
    let mut decay = Scalar(|_, x| -3.0 * x);
    let (rows, _) = run(&mut decay, &[1.0], &fixed(Method::Euler, 0.5, 1.0))?;
    let values: Vec<f64> = rows.iter().map(|(_, y)| y[0]).collect();
    assert_eq!(values, vec![1.0, -0.5, 0.25]);
    Ok(())
}

fn rk4_error(dt: f64) -> Result<f64, NumericError> {
    let mut oscillator = Oscillator {
        m: 1.0,
        c: 0.3,
        k: 4.0,
    };
    let (rows, _) = run(&mut oscillator, &[1.0, 0.0], &fixed(Method::Rk4, dt, 5.0))?;
    Ok(rows
        .iter()
        .map(|(t, y)| (y[0] - closed_form(&oscillator, 1.0, 0.0, *t)).abs())
        .fold(0.0, f64::max))
}

#[test]
fn rk4_global_error_falls_as_dt_to_the_fourth() -> Result<(), NumericError> {
    let ratio = rk4_error(0.05)? / rk4_error(0.025)?;
    assert!((12.0..=20.0).contains(&ratio), "ratio {ratio}");
    Ok(())
}

#[test]
fn pendulum_of_example_1_10_4_goes_over_the_top() -> Result<(), NumericError> {
    let mut pendulum = Pendulum { g_over_l: 0.01 };
    let every = Options {
        every: Some(0.5),
        ..Options::new(50.0)
    };
    let (rows, _) = run(&mut pendulum, &[0.3, 0.3], &every)?;
    assert!(rows.iter().any(|(_, y)| y[0] > std::f64::consts::PI));
    let reference_options = Options {
        rtol: 1e-12,
        atol: 1e-14,
        ..every.clone()
    };
    let (reference, _) = run(&mut pendulum, &[0.3, 0.3], &reference_options)?;
    assert_eq!(rows.len(), reference.len());
    for ((t, y), (t_ref, y_ref)) in rows.iter().zip(&reference) {
        assert_eq!(t, t_ref);
        assert!((y[0] - y_ref[0]).abs() < 1e-6 && (y[1] - y_ref[1]).abs() < 1e-6);
    }
    Ok(())
}

/// Largest relative energy error of the unit-mass oscillator over the first
/// 10 and over all 1000 periods.
fn energy_drift(method: Method) -> Result<(f64, f64), NumericError> {
    let mut oscillator = Oscillator {
        m: 1.0,
        c: 0.0,
        k: 4.0,
    };
    let period = std::f64::consts::PI;
    let options = Options {
        method,
        dt: method.is_fixed_step().then_some(period / 100.0),
        ..Options::new(1000.0 * period)
    };
    let energy = |y: &[f64]| 0.5 * y[1] * y[1] + 2.0 * y[0] * y[0];
    let initial = energy(&[1.0, 0.0]);
    let mut worst: f64 = 0.0;
    let mut worst_early: f64 = 0.0;
    integrate(&mut oscillator, 0.0, &[1.0, 0.0], &options, &mut |t, y| {
        worst = worst.max((energy(y) - initial).abs() / initial);
        if t <= 10.0 * period {
            worst_early = worst;
        }
    })?;
    Ok((worst_early, worst))
}

#[test]
fn verlet_keeps_the_energy_bounded_over_1000_periods() -> Result<(), NumericError> {
    let (verlet_early, verlet) = energy_drift(Method::Verlet)?;
    assert!(verlet < 1e-3, "Verlet energy error {verlet:e}");
    // Bounded, not growing: 1000 periods are no worse than the first 10.
    assert!(
        verlet <= verlet_early * 1.01,
        "{verlet_early:e} -> {verlet:e}"
    );
    // Reported figure (run with --nocapture); loose bound as a regression check.
    let (_, rk45) = energy_drift(Method::Rk45)?;
    println!("energy error over 1000 periods: verlet {verlet:e}, rk45 {rk45:e}");
    assert!(rk45 < 1e-4, "rk45 energy drift {rk45:e}");
    Ok(())
}

#[test]
fn rows_land_on_exact_multiples_and_end_at_t_end() -> Result<(), NumericError> {
    let mut oscillator = Oscillator {
        m: 1.0,
        c: 0.1,
        k: 1.0,
    };
    for method in [Method::Euler, Method::Rk4, Method::Verlet, Method::Rk45] {
        let options = Options {
            method,
            dt: Some(0.1),
            every: Some(0.3),
            ..Options::new(1.0)
        };
        let (rows, _) = run(&mut oscillator, &[1.0, 0.0], &options)?;
        let times: Vec<f64> = rows.iter().map(|row| row.0).collect();
        assert_eq!(
            times,
            vec![0.0, 0.3, 2.0 * 0.3, 3.0 * 0.3, 1.0],
            "{method:?}"
        );
        // The fixed-step rows are the states after 3, 6, 9 steps of 0.1.
        if method.is_fixed_step() {
            let (steps, _) = run(
                &mut oscillator,
                &[1.0, 0.0],
                &Options {
                    every: None,
                    ..options.clone()
                },
            )?;
            assert_eq!(steps.len(), 11);
            for (k, row) in rows.iter().enumerate().take(4) {
                assert_eq!(row.1, steps[3 * k].1);
            }
            assert_eq!(rows[4].1, steps[10].1);
        }
    }
    // Without `every`, a row per step, the last one at t_end exactly even
    // when the last step is shortened.
    let (rows, stats) = run(&mut oscillator, &[1.0, 0.0], &fixed(Method::Rk4, 0.3, 1.0))?;
    let times: Vec<f64> = rows.iter().map(|row| row.0).collect();
    assert_eq!(times, vec![0.0, 0.3, 2.0 * 0.3, 3.0 * 0.3, 1.0]);
    assert_eq!(stats.steps, 4);
    let (rows, stats) = run(&mut oscillator, &[1.0, 0.0], &Options::new(1.0))?;
    assert_eq!(rows.len() as u64, stats.steps + 1);
    assert_eq!(rows.last().map(|row| row.0), Some(1.0));
    Ok(())
}

#[test]
fn fixed_step_option_errors() {
    let mut oscillator = Oscillator {
        m: 1.0,
        c: 0.0,
        k: 1.0,
    };
    let not_multiple = Options {
        every: Some(0.25),
        ..fixed(Method::Rk4, 0.1, 1.0)
    };
    assert!(matches!(
        run(&mut oscillator, &[1.0, 0.0], &not_multiple),
        Err(NumericError::EveryNotMultiple { .. })
    ));
    let missing = Options {
        method: Method::Euler,
        ..Options::new(1.0)
    };
    assert!(matches!(
        run(&mut oscillator, &[1.0, 0.0], &missing),
        Err(NumericError::MissingStep)
    ));
    assert!(matches!(
        run(
            &mut oscillator,
            &[1.0, 0.0],
            &fixed(Method::Euler, 1e-9, 1.0)
        ),
        Err(NumericError::TooManySteps { .. })
    ));
}

#[test]
fn invalid_options_are_reported() {
    let mut oscillator = Oscillator {
        m: 1.0,
        c: 0.0,
        k: 1.0,
    };
    let base = Options::new(1.0);
    let cases = [
        Options {
            t_end: 0.0,
            ..base.clone()
        },
        Options {
            t_end: f64::NAN,
            ..base.clone()
        },
        Options {
            dt: Some(-0.1),
            ..base.clone()
        },
        Options {
            dt: Some(0.0),
            ..base.clone()
        },
        Options {
            rtol: 0.0,
            ..base.clone()
        },
        Options {
            atol: -1.0,
            ..base.clone()
        },
        Options {
            every: Some(f64::INFINITY),
            ..base.clone()
        },
        Options {
            every: Some(1e-12),
            ..base.clone()
        },
    ];
    for options in cases {
        let result = run(&mut oscillator, &[1.0, 0.0], &options);
        assert!(
            matches!(
                result,
                Err(NumericError::InvalidOptions(_)
                    | NumericError::OutOfRange { .. }
                    | NumericError::TooManyRows { .. })
            ),
            "{options:?}: {result:?}"
        );
    }
    assert!(matches!(
        run(&mut oscillator, &[1.0], &base),
        Err(NumericError::InvalidOptions(_))
    ));
    assert!(matches!(
        run(&mut oscillator, &[f64::NAN, 0.0], &base),
        Err(NumericError::NonFinite { t, .. }) if t == 0.0
    ));
}

/// The option error of `options` for `sys` from `y0`, with its message.
fn options_error(sys: &mut dyn OdeSystem, y0: &[f64], options: &Options) -> (OptionsError, String) {
    match run(sys, y0, options) {
        Err(error @ NumericError::InvalidOptions(_)) => {
            let source = std::error::Error::source(&error)
                .and_then(|s| s.downcast_ref::<OptionsError>())
                .cloned();
            match (error.clone(), source) {
                (NumericError::InvalidOptions(typed), Some(source)) if typed == source => {
                    (typed, error.to_string())
                }
                other => panic!("the source is not the option error: {other:?}"),
            }
        }
        other => panic!("{options:?}: {other:?}"),
    }
}

#[test]
fn option_errors_carry_their_data() {
    let mut oscillator = Oscillator {
        m: 1.0,
        c: 0.0,
        k: 1.0,
    };
    let base = Options::new(1.0);
    let prefix = "invalid simulation options: ";
    let cases = [
        (
            &[1.0, 0.0][..],
            Options {
                t_end: 0.0,
                ..base.clone()
            },
            OptionsError::EndBeforeStart {
                t0: 0.0,
                t_end: 0.0,
            },
            "the end time 0 s must be after the start time 0 s",
        ),
        (
            &[1.0, 0.0],
            Options {
                t_end: f64::INFINITY,
                ..base.clone()
            },
            OptionsError::NonFiniteTimes {
                t0: 0.0,
                t_end: f64::INFINITY,
            },
            "start time 0 and end time inf must be finite",
        ),
        (
            &[1.0],
            base.clone(),
            OptionsError::InitialState { entries: 1, dim: 2 },
            "the initial state has 1 entries, the system has 2",
        ),
    ];
    for (y0, options, expected, text) in cases {
        let (error, message) = options_error(&mut oscillator, y0, &options);
        assert_eq!(error, expected);
        assert_eq!(message, format!("{prefix}{text}"));
    }
    let mut scalar = Scalar(|_, x| -x);
    let (error, message) = options_error(&mut scalar, &[1.0], &fixed(Method::Verlet, 0.1, 1.0));
    assert_eq!(error, OptionsError::OddVerletState { dim: 1 });
    assert_eq!(
        message,
        format!("{prefix}velocity Verlet needs a [q, v] state of even length, not 1")
    );
    let rk45 = Options {
        dt: Some(0.1),
        ..base.clone()
    };
    let error = fixed::integrate_fixed(&mut oscillator, 0.0, &[1.0, 0.0], &rk45, &mut |_, _| {})
        .expect_err("rk45 has no fixed step");
    assert_eq!(
        error,
        NumericError::InvalidOptions(OptionsError::NotFixedStep {
            method: Method::Rk45
        })
    );
    assert_eq!(
        error.to_string(),
        format!("{prefix}rk45 is not a fixed-step method")
    );
    let error = check_state_length(2, &[0.0; 3], &[0.0; 4]).expect_err("3 is not 2 n");
    assert_eq!(
        error,
        NumericError::InvalidOptions(OptionsError::StateLength {
            length: 3,
            coordinates: 2
        })
    );
    assert_eq!(
        error.to_string(),
        format!("{prefix}a state of length 3 for a system of 2 coordinates")
    );
}

#[test]
fn method_names_are_the_spec_names() {
    let names: Vec<&str> = [Method::Rk45, Method::Rk4, Method::Euler, Method::Verlet]
        .iter()
        .map(|m| m.name())
        .collect();
    assert_eq!(names, ["rk45", "rk4", "euler", "verlet"]);
}

#[test]
fn non_finite_derivatives_are_errors_for_every_method() {
    // x' = −1/sqrt(x) from x = 1 reaches x = 0 at t = 2/3; past it the
    // derivative is NaN.
    let mut sqrt_decay = Scalar(|_, x| -1.0 / x.sqrt());
    for method in [Method::Euler, Method::Rk4, Method::Rk45] {
        let options = Options {
            method,
            dt: Some(0.01),
            ..Options::new(2.0)
        };
        let result = run(&mut sqrt_decay, &[1.0], &options);
        match result {
            Err(NumericError::NonFinite { t, .. }) => assert!(t > 0.5 && t < 0.7, "{t}"),
            other => panic!("{method:?}: {other:?}"),
        }
    }
}

#[test]
fn blow_up_gives_step_size_underflow() {
    // x' = x², x(0) = 1 blows up at t = 1.
    let mut blow_up = Scalar(|_, x| x * x);
    let result = run(&mut blow_up, &[1.0], &Options::new(2.0));
    match result {
        Err(NumericError::StepSizeUnderflow { t, state }) => {
            assert!((t - 1.0).abs() < 1e-6, "{t}");
            assert!(state[0] > 1e6);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn system_errors_propagate() {
    struct Failing;
    impl OdeSystem for Failing {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, _y: &[f64], _dy: &mut [f64]) -> Result<(), NumericError> {
            Err(NumericError::Evaluation {
                t,
                cause: EvaluationError::StuckContactsDependent {
                    contacts: vec!["x'".to_string()],
                },
            })
        }
    }
    for method in [Method::Euler, Method::Rk4, Method::Rk45] {
        let options = Options {
            method,
            dt: Some(0.1),
            ..Options::new(1.0)
        };
        let error = run(&mut Failing, &[0.0], &options);
        assert!(
            matches!(
                &error,
                Err(NumericError::Evaluation {
                    cause: EvaluationError::StuckContactsDependent { contacts },
                    ..
                }) if contacts == &["x'"]
            ),
            "{error:?}"
        );
    }
}

#[test]
fn default_fixed_step_is_a_hundredth_of_the_fastest_period() {
    let period = std::f64::consts::TAU / 50.0;
    assert!((default_fixed_step(Some(50.0), 100.0) - period / 100.0).abs() < 1e-18);
    // A short run still gets 100 steps.
    assert_eq!(default_fixed_step(Some(50.0), 0.01), 0.01 / 100.0);
    assert_eq!(default_fixed_step(None, 10.0), 1e-3);
    assert_eq!(default_fixed_step(Some(f64::NAN), 10.0), 1e-3);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn rows_are_increasing_and_bracket_the_run(
        t_end in 0.01f64..20.0,
        every in 0.001f64..5.0,
        steps_per_row in 1u32..5,
        method_index in 0usize..4,
    ) {
        let method = [Method::Euler, Method::Rk4, Method::Verlet, Method::Rk45][method_index];
        let mut oscillator = Oscillator { m: 1.0, c: 0.2, k: 3.0 };
        let options = Options {
            method,
            dt: Some(every / f64::from(steps_per_row)),
            every: Some(every),
            ..Options::new(t_end)
        };
        let outcome = run(&mut oscillator, &[1.0, -1.0], &options);
        if let Err(NumericError::TooManySteps { .. }) = outcome {
            return Ok(());
        }
        let (rows, _) = outcome.map_err(|error| TestCaseError::fail(error.to_string()))?;
        prop_assert_eq!(rows.first().map(|row| row.0), Some(0.0));
        prop_assert_eq!(rows.last().map(|row| row.0), Some(t_end));
        for (k, row) in rows.iter().enumerate().take(rows.len() - 1) {
            prop_assert_eq!(row.0, k as f64 * every);
        }
        prop_assert!(rows.windows(2).all(|pair| pair[0].0 < pair[1].0));
    }
}
