//! The machine code (Cranelift) against the tape interpreter, its reference:
//! random expressions, every elementary function and power, and the right-hand
//! side, forces, mass matrix and energies of every example and of the 1-, 5-
//! and 10-link pendulums on random states, within 1e-12 relative.

use proptest::prelude::*;
use vib::mechanics::{CompiledSystem, derive};
use vib::numeric::{MechanicalSystem, OdeSystem};
use vib::symbolic::{Backend, Fun, NativeTape, Store, Tape};

use crate::symbolic::{ast, build, fixture};

/// Equal within `1e-12` relative, or both NaN.
fn agree(native: f64, interpreted: f64) -> bool {
    (native.is_nan() && interpreted.is_nan())
        || native == interpreted
        || (native - interpreted).abs() <= 1e-12 * native.abs().max(interpreted.abs())
}

fn assert_all_agree(what: &str, native: &[f64], interpreted: &[f64]) {
    for (i, (&p, &q)) in native.iter().zip(interpreted).enumerate() {
        assert!(agree(p, q), "{what}[{i}]: native {p:e}, interpreter {q:e}");
    }
}

/// Both evaluations of one tape.
fn both(tape: &Tape, inputs: &[f64]) -> (Vec<f64>, Vec<f64>) {
    assert!(vib::install_jit(), "the jit feature installs Cranelift");
    let native = NativeTape::compile(tape).unwrap_or_else(|e| panic!("{e}"));
    let mut by_code = vec![0.0; tape.outputs()];
    native.eval(inputs, &mut by_code);
    let mut by_tape = vec![0.0; tape.outputs()];
    tape.eval(inputs, &mut tape.scratch(), &mut by_tape);
    (by_code, by_tape)
}

#[test]
fn every_function_and_power_agrees() {
    let mut store = Store::new();
    let [x, _, _] = store.coordinate("x");
    let [y, _, _] = store.coordinate("y");
    let (xs, ys) = (store.sym(x), store.sym(y));
    let mut outputs = Vec::new();
    for fun in Fun::ALL {
        outputs.push(store.call(fun, xs));
    }
    for n in [-7, -3, -2, -1, 2, 3, 5, 13] {
        outputs.push(store.powi(xs, n));
    }
    let third = store.rational(1, 3);
    outputs.push(store.pow(xs, third));
    outputs.push(store.sqrt(xs));
    outputs.push(store.pow(xs, ys));
    let sum = store.add2(xs, ys);
    let sine = store.call(Fun::Sin, sum);
    let cosine = store.call(Fun::Cos, sum);
    outputs.extend([sine, cosine]);
    let tape = Tape::compile(&store, &outputs, &[x, y]).unwrap_or_else(|e| panic!("{e:?}"));
    for &(a, b) in &[
        (0.3, 1.7),
        (-0.9, 2.5),
        (0.0, -1.0),
        (2.0, 0.5),
        (-0.0, 0.0),
    ] {
        let (native, interpreted) = both(&tape, &[a, b]);
        assert_all_agree("functions", &native, &interpreted);
    }
}

#[test]
fn too_short_slices_give_nan_not_a_read_past_the_end() {
    let mut store = Store::new();
    let [x, _, _] = store.coordinate("x");
    let xs = store.sym(x);
    let tape = Tape::compile(&store, &[xs], &[x]).unwrap_or_else(|e| panic!("{e:?}"));
    assert!(vib::install_jit(), "the jit feature installs Cranelift");
    let native = NativeTape::compile(&tape).unwrap_or_else(|e| panic!("{e}"));
    let mut out = [0.0];
    native.eval(&[], &mut out);
    assert!(out[0].is_nan());
}

/// The compiled system of a source with both backends, every tape of the
/// native one generated at once (the energies and the contact driver's
/// tapes are otherwise interpreted until they prove hot).
fn systems(source: &str) -> (CompiledSystem, CompiledSystem) {
    assert!(vib::install_jit(), "the jit feature installs Cranelift");
    let model = vib::model::check_source(source, &[])
        .unwrap_or_else(|errors| panic!("does not check: {errors:?}"));
    let derived = derive(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut native = CompiledSystem::with_backend(&derived, &model, Backend::Native)
        .unwrap_or_else(|e| panic!("{e}"));
    native.generate_native();
    let interpreted = CompiledSystem::with_backend(&derived, &model, Backend::Interpreter)
        .unwrap_or_else(|e| panic!("{e}"));
    (native, interpreted)
}

pub(crate) fn sources() -> Vec<(String, String)> {
    let mut sources: Vec<(String, String)> = crate::common::example_names()
        .into_iter()
        .map(|name| {
            let source = crate::common::example_source(&name);
            (name, source)
        })
        .collect();
    assert!(sources.len() > 10, "the examples are found");
    for links in [1, 5, 10] {
        sources.push((
            format!("{links}-link pendulum"),
            crate::models::uniform_pendulum(links),
        ));
    }
    sources
}

/// Compares rhs, energies, mass matrix and forces (with random friction
/// signs) of one system at one random state.
fn compare_at(
    name: &str,
    native: &mut CompiledSystem,
    interpreted: &mut CompiledSystem,
    unit: &[f64],
) {
    let n = native.coordinates();
    let state: Vec<f64> = (0..2 * n)
        .map(|i| 2.0 * unit[i % unit.len()] - 1.0)
        .collect();
    let t = 10.0 * unit[0];
    let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    let ra = native.rhs(t, &state, &mut a);
    let rb = interpreted.rhs(t, &state, &mut b);
    assert_eq!(ra.is_ok(), rb.is_ok(), "{name}: one backend failed alone");
    if ra.is_ok() {
        assert_all_agree(&format!("{name} rhs"), &a, &b);
    }
    let (ta, va) = native.energy(t, &state);
    let (tb, vb) = interpreted.energy(t, &state);
    assert_all_agree(&format!("{name} energy"), &[ta, va], &[tb, vb]);
    let (q, v) = state.split_at(n);
    let (mut ma, mut mb) = (vec![0.0; n * n], vec![0.0; n * n]);
    let _ = native.mass_matrix(t, q, v, &mut ma);
    let _ = interpreted.mass_matrix(t, q, v, &mut mb);
    assert_all_agree(&format!("{name} mass"), &ma, &mb);
    let signs: Vec<f64> = (0..n)
        .map(|i| {
            if unit[i % unit.len()] < 0.5 {
                -1.0
            } else {
                1.0
            }
        })
        .collect();
    let (mut fa, mut fb) = (vec![0.0; n], vec![0.0; n]);
    let _ = native.forces(t, q, v, &signs, &mut fa);
    let _ = interpreted.forces(t, q, v, &signs, &mut fb);
    assert_all_agree(&format!("{name} forces"), &fa, &fb);
}

#[test]
fn every_example_and_pendulum_agrees_on_random_states() {
    for (name, source) in sources() {
        // A runner per model: one runner counts its cases across runs.
        let mut runner = proptest::test_runner::TestRunner::new(crate::config(64));
        let (native, interpreted) = systems(&source);
        let pair = std::cell::RefCell::new((native, interpreted));
        let result = runner.run(&proptest::collection::vec(0.0f64..1.0, 8), |unit| {
            let (native, interpreted) = &mut *pair.borrow_mut();
            compare_at(&name, native, interpreted, &unit);
            Ok(())
        });
        assert!(result.is_ok(), "{name}: {result:?}");
        assert!(
            pair.borrow().0.is_all_native(),
            "{name} ran as machine code"
        );
    }
}

proptest! {
    #![proptest_config(crate::config(300))]

    #[test]
    fn random_expressions_agree(es in proptest::collection::vec(ast(), 1..6), x in -2.0f64..2.0, v in -2.0f64..2.0) {
        let mut f = fixture();
        let ids: Vec<_> = es.iter().map(|e| build(&mut f, e)).collect();
        let tape = Tape::compile(&f.store, &ids, &[f.x, f.v, f.a, f.b])
            .unwrap_or_else(|e| panic!("{e:?}"));
        let (native, interpreted) = both(&tape, &[x, v, 1.3, -0.7]);
        for (p, q) in native.iter().zip(&interpreted) {
            prop_assert!(agree(*p, *q), "native {:e}, interpreter {:e}", p, q);
        }
    }
}

proptest! {
    #![proptest_config(crate::config(200))]

    /// sin and cos of every sum and difference of four angles (more of
    /// them than angles, so `compile_for_speed` takes the addition
    /// formulas): the same within 1e-14 as sin and cos taken directly, and
    /// native and interpreted agree on that tape.
    #[test]
    fn addition_formulas_agree_with_direct_sin_and_cos(
        angles in proptest::collection::vec(-4.0f64..4.0, 4),
    ) {
        let mut store = Store::new();
        let symbols: Vec<_> = ["a", "b", "c", "d"].iter().map(|n| store.coordinate(n)[0]).collect();
        let xs: Vec<_> = symbols.iter().map(|&s| store.sym(s)).collect();
        let mut outputs = Vec::new();
        for (i, &x) in xs.iter().enumerate() {
            for &y in &xs[i + 1..] {
                let sum = store.add2(x, y);
                let difference = store.sub(x, y);
                let negated = store.neg(x);
                let reversed = store.sub(negated, y);
                for angle in [sum, difference, reversed] {
                    outputs.push(store.call(Fun::Sin, angle));
                    outputs.push(store.call(Fun::Cos, angle));
                }
            }
        }
        let direct = Tape::compile(&store, &outputs, &symbols).unwrap_or_else(|e| panic!("{e:?}"));
        let fast = Tape::compile_for_speed(&store, &outputs, &symbols)
            .unwrap_or_else(|e| panic!("{e:?}"));
        prop_assert!(fast.len() != direct.len(), "the addition formulas were taken");
        let mut exact = vec![0.0; direct.outputs()];
        direct.eval(&angles, &mut direct.scratch(), &mut exact);
        let (native, interpreted) = both(&fast, &angles);
        for ((p, q), e) in native.iter().zip(&interpreted).zip(&exact) {
            prop_assert!(agree(*p, *q), "native {:e}, interpreter {:e}", p, q);
            prop_assert!((q - e).abs() <= 1e-14, "formula {:e}, direct {:e}", q, e);
        }
    }
}
