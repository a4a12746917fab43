//! The switch from the tape interpreter to the machine code in the middle
//! of a run (`CompiledSystem::generate_native_in_background`) changes no
//! bit of the result, because the two give the same bits: the right-hand
//! side compared with `to_bits` at every state a run visits and at random
//! states, on every example and the 1-, 5- and 10-link pendulums; runs that
//! switch at chosen steps against runs that never switch; and `simulate`'s
//! rows with the background code against the interpreter's. The code
//! generated on the background thread (Cranelift's single-pass register
//! allocator there) and the code generated in place (the backtracking one)
//! are both compared.

use proptest::prelude::*;
use vib::analysis::simulation::{CollectedRows, Settings, simulate};
use vib::mechanics::{CompiledSystem, derive};
use vib::numeric::{Method, NumericError, OdeSystem, Options, integrate};
use vib::symbolic::Backend;

/// Every example that `CompiledSystem` compiles (constrained ones included:
/// their unconstrained equations are a right-hand side too), and the
/// pendulums, with their native (all code generated in place), background
/// (the rhs generated on the background thread) and interpreted systems.
fn systems() -> Vec<(String, CompiledSystem, CompiledSystem, CompiledSystem)> {
    assert!(vib::install_jit(), "the jit feature installs Cranelift");
    let mut systems = Vec::new();
    for (name, source) in crate::native::sources() {
        let model = vib::model::check_source(&source, &[])
            .unwrap_or_else(|errors| panic!("{name} does not check: {errors:?}"));
        let Ok(derived) = derive(&model) else {
            continue;
        };
        let (Ok(mut native), Ok(mut background), Ok(interpreted)) = (
            CompiledSystem::with_backend(&derived, &model, Backend::Native),
            CompiledSystem::with_backend(&derived, &model, Backend::Native),
            CompiledSystem::with_backend(&derived, &model, Backend::Interpreter),
        ) else {
            continue;
        };
        native.generate_native();
        assert!(native.is_native(), "{name}: the rhs runs as machine code");
        background.generate_native_in_background();
        // (waits for the background thread's code)
        background.generate_native();
        assert!(
            background.is_native(),
            "{name}: the background code is there"
        );
        systems.push((name, native, background, interpreted));
    }
    assert!(systems.len() > 40, "the examples are found and compile");
    systems
}

/// The outcome of one rhs evaluation, as bits.
fn bits(result: Result<(), NumericError>, dy: &[f64]) -> Result<Vec<u64>, ()> {
    result
        .map(|()| dy.iter().map(|x| x.to_bits()).collect())
        .map_err(|_| ())
}

/// An ODE system that evaluates both and asserts they agree to the bit,
/// returning the interpreter's values.
struct Both<'a> {
    name: &'a str,
    native: &'a mut CompiledSystem,
    background: &'a mut CompiledSystem,
    interpreted: &'a mut CompiledSystem,
    scratch: Vec<f64>,
    compared: usize,
}

impl OdeSystem for Both<'_> {
    fn dim(&self) -> usize {
        self.interpreted.dim()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        let by_code = self.native.rhs(t, y, &mut self.scratch);
        let by_code = bits(by_code, &self.scratch);
        let by_background = self.background.rhs(t, y, &mut self.scratch);
        let by_background = bits(by_background, &self.scratch);
        assert_eq!(
            by_code, by_background,
            "{}: background rhs at t = {t}",
            self.name
        );
        let by_tape = self.interpreted.rhs(t, y, dy);
        let failed = by_tape.is_err();
        assert_eq!(
            by_code,
            bits(by_tape, dy),
            "{}: rhs at t = {t}, y = {y:?}",
            self.name
        );
        self.compared += 1;
        // Stiff models take many short steps: 2000 states each are enough.
        if failed || self.compared >= 2000 {
            return Err(NumericError::SingularMassMatrix {
                t,
                state: y.to_vec(),
            });
        }
        Ok(())
    }
}

#[test]
fn the_rhs_has_the_same_bits_at_every_state_of_a_run() {
    let mut compared = 0;
    for (name, mut native, mut background, mut interpreted) in systems() {
        let start = interpreted.initial_state();
        let mut both = Both {
            name: &name,
            native: &mut native,
            background: &mut background,
            interpreted: &mut interpreted,
            scratch: vec![0.0; start.len()],
            compared: 0,
        };
        let mut options = Options::new(1.0);
        options.every = Some(0.05);
        // A run may stop (a model that diverges); the states up to there count.
        let _ = integrate(&mut both, 0.0, &start, &options, &mut |_, _| {});
        assert!(both.compared > 10, "{name}: a run evaluated the rhs");
        compared += both.compared;
    }
    assert!(compared > 20_000, "{compared} states compared");
}

#[test]
fn the_rhs_has_the_same_bits_at_random_states() {
    for (name, mut native, mut background, mut interpreted) in systems() {
        let dim = interpreted.dim();
        let mut runner = proptest::test_runner::TestRunner::new(crate::config(32));
        let pair = std::cell::RefCell::new((&mut native, &mut background, &mut interpreted));
        let result = runner.run(
            &(proptest::collection::vec(-3.0f64..3.0, dim), 0.0f64..10.0),
            |(y, t)| {
                let (native, background, interpreted) = &mut *pair.borrow_mut();
                let (mut a, mut b) = (vec![0.0; dim], vec![0.0; dim]);
                let by_background = bits(background.rhs(t, &y, &mut a), &a);
                let by_code = bits(native.rhs(t, &y, &mut a), &a);
                prop_assert_eq!(
                    &by_code,
                    &by_background,
                    "{} (background) at t = {}",
                    &name,
                    t
                );
                let by_tape = bits(interpreted.rhs(t, &y, &mut b), &b);
                prop_assert_eq!(by_code, by_tape, "{} at t = {}, y = {:?}", &name, t, &y);
                Ok(())
            },
        );
        assert!(result.is_ok(), "{name}: {result:?}");
    }
}

/// A native system whose background code takes over at the first step
/// boundary after `switch_at` steps (it waits for the code there), so that
/// the switch falls at a step the test chooses.
struct SwitchAt {
    system: CompiledSystem,
    steps: usize,
    switch_at: usize,
}

impl OdeSystem for SwitchAt {
    fn dim(&self) -> usize {
        self.system.dim()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        self.system.rhs(t, y, dy)
    }

    fn project(&mut self, t: f64, y: &mut [f64]) -> Result<bool, NumericError> {
        self.steps += 1;
        if self.steps == self.switch_at {
            assert!(!self.system.is_native(), "interpreted until the switch");
            self.system.generate_native();
            assert!(self.system.is_native(), "the code takes over");
        }
        if self.steps < self.switch_at {
            return Ok(false);
        }
        self.system.project(t, y)
    }
}

/// The rows of a run of `system` over 0..3 s, a row every 0.01 s, as bits.
fn rows(system: &mut dyn OdeSystem, start: &[f64], method: Method) -> Vec<Vec<u64>> {
    let mut options = Options::new(3.0);
    options.every = Some(0.01);
    options.method = method;
    if method.is_fixed_step() {
        options.dt = Some(0.001);
    }
    let mut rows = Vec::new();
    let _ = integrate(system, 0.0, start, &options, &mut |t, y| {
        let mut row = vec![t.to_bits()];
        row.extend(y.iter().map(|x| x.to_bits()));
        rows.push(row);
    });
    rows
}

#[test]
fn a_run_that_switches_at_any_step_has_the_bits_of_one_that_never_does() {
    let names = [
        "double_pendulum.vib",
        "jeffcott_rotor.vib",
        "duffing_hardening.vib",
        "spherical_pendulum.vib",
        "5-link pendulum",
        "10-link pendulum",
    ];
    let mut checked = 0;
    for (name, native, _, interpreted) in systems() {
        if !names.contains(&name.as_str()) {
            continue;
        }
        checked += 1;
        let start = interpreted.initial_state();
        for method in [Method::Rk45, Method::Rk4] {
            let mut never = interpreted.clone();
            let reference = rows(&mut never, &start, method);
            assert!(reference.len() > 100, "{name}: the run went on");
            let mut always = native.clone();
            assert_eq!(
                rows(&mut always, &start, method),
                reference,
                "{name}: native"
            );
            for switch_at in [1, 2, 7, 50] {
                let (derived, model) = rebuild(&name);
                let mut system = CompiledSystem::with_backend(&derived, &model, Backend::Native)
                    .unwrap_or_else(|e| panic!("{e}"));
                system.generate_native_in_background();
                let mut switching = SwitchAt {
                    system,
                    steps: 0,
                    switch_at,
                };
                assert_eq!(
                    rows(&mut switching, &start, method),
                    reference,
                    "{name}: switched after {switch_at} steps ({method:?})"
                );
                // (a run of fewer steps ends before the switch)
                assert_eq!(
                    switching.system.is_native(),
                    switching.steps >= switch_at,
                    "{name}: native from the switch on"
                );
            }
        }
    }
    assert_eq!(checked, names.len(), "every model chosen was run");
}

/// The derivation and model of an example or a pendulum of [`systems`].
fn rebuild(name: &str) -> (vib::mechanics::Derived, vib::model::Model) {
    let source = match name.split_once("-link pendulum") {
        Some((links, _)) => {
            crate::models::uniform_pendulum(links.parse().unwrap_or_else(|e| panic!("{e}")))
        }
        None => crate::common::example_source(name),
    };
    let model = vib::model::check_source(&source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let derived = derive(&model).unwrap_or_else(|e| panic!("{e}"));
    (derived, model)
}

#[test]
fn simulate_writes_the_interpreters_bits_with_the_background_code() {
    assert!(vib::install_jit(), "the jit feature installs Cranelift");
    for name in [
        "double_pendulum.vib",
        "jeffcott_rotor.vib",
        "pendulum_nonlinear.vib",
        "quarter_car.vib",
    ] {
        let model = crate::common::example_model(name, &[]);
        let run = |backend| {
            let settings = Settings {
                method: Method::Rk45,
                dt: None,
                rtol: 1e-8,
                atol: 1e-10,
                t_end: Some(3.0),
                every: Some(0.01),
                linear_about: None,
                backend,
            };
            let mut rows = CollectedRows::default();
            simulate(&model, &settings, &mut rows).unwrap_or_else(|e| panic!("{name}: {e}"));
            let bits: Vec<Vec<u64>> = rows
                .rows
                .iter()
                .map(|row| row.iter().map(|x| x.to_bits()).collect())
                .collect();
            bits
        };
        let interpreted = run(Backend::Interpreter);
        assert_eq!(interpreted.len(), 301, "{name}: rows at 0, 0.01, …, 3");
        assert_eq!(run(Backend::Native), interpreted, "{name}");
    }
}
