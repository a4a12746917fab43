//! Closed forms for the periodic motions.

use super::*;
use crate::analysis::periodic::forced::{JumpDirection, OrbitStability};

fn model(source: &str) -> (crate::model::Model, crate::mechanics::Derived) {
    let model = crate::model::check_source(source, &[]).expect("valid model");
    let derived = crate::mechanics::derive(&model).expect("derivable");
    (model, derived)
}

const PENDULUM: &str = "param m = 1 kg\nparam g = 9.81 m/s^2\nparam l = 1 m\ncoord θ rad\n\
    kinetic 1/2*m*l^2*θ'^2\npotential m*g*l*(1 - cos(θ))\n";

#[test]
fn pendulum_period_at_90_degrees_is_the_elliptic_integrals() {
    let (model, mut derived) = model(PENDULUM);
    let b = backbone(&model, &mut derived, 1, Some(std::f64::consts::FRAC_PI_2)).unwrap();
    assert_eq!(b.end, BackboneEnd::To);
    let last = b.points.last().unwrap();
    assert!((last.amplitude - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // 4 sqrt(l/g) K(sin 45°), K(m = 1/2) = 1.854074677301372.
    let exact = 4.0 * (1.0f64 / 9.81).sqrt() * 1.854_074_677_301_372;
    let error = (last.period - exact).abs() / exact;
    eprintln!(
        "pendulum 90°: T = {} vs {exact}: {error:e}, {} points",
        last.period,
        b.points.len()
    );
    assert!(error < 1e-8, "T = {} vs {exact}: {error:e}", last.period);
    // 1.18034 times the linear period.
    assert!((1.0 / last.ratio - 1.18034).abs() < 5e-6);
}

const DUFFING: &str = "param m = 1 kg\nparam k = 1 N/m\nparam a = 0.5 N/m^3\n\
    param c = 0.05 N*s/m\nparam F0 = 0.1 N\nparam w = 1 rad/s\ncoord x m\n\
    kinetic 1/2*m*x'^2\npotential 1/2*k*x^2 + 1/4*a*x^4\ndissipation 1/2*c*x'^2\n\
    force x = F0*cos(w*t)\n";

#[test]
fn duffing_backbone_follows_the_first_order_formula_at_small_amplitude() {
    // ω = ω0 (1 + 3aA²/(8k)) + O(A⁴): the next term is −(15/256)(aA²/k)² ω0.
    let (model, mut derived) = model(DUFFING);
    let b = backbone(&model, &mut derived, 1, Some(0.2)).unwrap();
    assert_eq!(b.left_out.len(), 2, "dissipation and forcing left out");
    for p in &b.points {
        let eps = 0.5 * p.amplitude * p.amplitude;
        let first = 1.0 + 3.0 * eps / 8.0;
        // The next term of the expansion is of order (aA²/k)²: within 0.1 of it.
        assert!(
            (p.omega - first).abs() <= 0.1 * eps * eps + 1e-12,
            "A = {}: ω = {} against {first}",
            p.amplitude,
            p.omega
        );
        // The exact period: T = 4 K(μ)/√(1 + εA²), μ = εA²/(2(1 + εA²)), ε = a/k.
        let exact = 4.0 * elliptic_k(eps / (2.0 * (1.0 + eps))) / (1.0 + eps).sqrt();
        assert!(
            (p.period - exact).abs() < 1e-8 * exact,
            "A = {}: T = {} against {exact}",
            p.amplitude,
            p.period
        );
    }
}

/// The complete elliptic integral K(m) = π / (2 AGM(1, √(1 − m))).
fn elliptic_k(m: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..40 {
        let next = (0.5 * (a + b), (a * b).sqrt());
        a = next.0;
        b = next.1;
    }
    std::f64::consts::PI / (2.0 * a)
}

/// One period of the free motion from `state` by vib's Dormand–Prince at
/// rtol 1e-12 (another integrator than the shooting's Gauss–Legendre).
fn return_after(
    model: &crate::model::Model,
    derived: &crate::mechanics::Derived,
    state: &[f64],
    period: f64,
) -> Vec<f64> {
    let mut system = crate::mechanics::CompiledSystem::new(derived, model).unwrap();
    let mut options = crate::numeric::Options::new(period);
    options.rtol = 1e-12;
    options.atol = 1e-14;
    let mut last = state.to_vec();
    crate::numeric::integrate(&mut system, 0.0, state, &options, &mut |_, y| {
        last = y.to_vec()
    })
    .unwrap();
    last
}

#[test]
fn two_dof_nonlinear_normal_modes_close_under_direct_simulation() {
    let source = "param m = 1 kg\nparam k = 1 N/m\nparam k2 = 1 N/m\nparam a = 0.5 N/m^3\n\
        coord x1 m\ncoord x2 m\nkinetic 1/2*m*x1'^2 + 1/2*m*x2'^2\n\
        potential 1/2*k*x1^2 + 1/4*a*x1^4 + 1/2*k2*(x2 - x1)^2\n";
    let (model, mut derived) = model(source);
    for mode in [1, 2] {
        let b = backbone(&model, &mut derived, mode, Some(1.0)).unwrap();
        let last = b.points.last().unwrap();
        assert!((last.amplitude - 1.0).abs() < 1e-10);
        // Hardening: both frequencies rise.
        assert!(last.ratio > 1.01, "mode {mode}: {}", last.ratio);
        let end = return_after(&model, &derived, &last.start, last.period);
        let error = end
            .iter()
            .zip(&last.start)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f64, f64::max);
        assert!(
            error < 1e-8,
            "mode {mode}: the orbit returns to within {error:e}"
        );
    }
}

#[test]
fn duffing_folds_agree_with_an_independent_shooting() {
    // Reference: SciPy, the extended system [y(T) − y0 = 0, det(Φ − I) = 0]
    // in (x0, v0, Ω) by Newton, DOP853 at rtol 1e-13 with the variational
    // equations (a throw-away script): Ω = 1.353282434866 and 1.133792812182.
    let (model, mut derived) = model(DUFFING);
    let w = model.params.iter().position(|p| p.name == "w").unwrap();
    let r = nonlinear_response(&model, &mut derived, w, 1.0, 1.6, 0.05).unwrap();
    assert_eq!(r.folds.len(), 2);
    for (fold, reference) in r.folds.iter().zip([1.353_282_434_866, 1.133_792_812_182]) {
        let error = (fold.omega - reference).abs() / reference;
        assert!(
            error < 1e-10,
            "fold at {} against {reference}: {error:e}",
            fold.omega
        );
    }
    // Sweeping up the response jumps down at the upper fold, sweeping down up at the lower.
    assert_eq!(r.jumps.len(), 2);
    assert!(r.jumps[0].sweeping_up && r.jumps[0].direction == JumpDirection::Down);
    assert!(!r.jumps[1].sweeping_up && r.jumps[1].direction == JumpDirection::Up);
    // Between the folds the middle branch is unstable, with a multiplier above 1.
    let points = &r.branches[0].points;
    let middle = points
        .iter()
        .filter(|p| p.omega > 1.2 && p.omega < 1.3)
        .map(|p| p.stability)
        .collect::<Vec<_>>();
    assert!(middle.contains(&OrbitStability::Stable) && middle.contains(&OrbitStability::Unstable));
    // The first point (Ω = 1) against a long direct simulation: vib's
    // Dormand–Prince from rest over 600 s (the transient decays as
    // exp(−0.025 t): 3e-7 of it is left), max |x| over the last period.
    let first = &points[0];
    let mut system = crate::mechanics::CompiledSystem::new(&derived, &model).unwrap();
    let mut options = crate::numeric::Options::new(600.0);
    options.rtol = 1e-10;
    options.atol = 1e-12;
    options.every = Some(0.001);
    let mut largest = 0.0f64;
    let period = 2.0 * std::f64::consts::PI;
    crate::numeric::integrate(&mut system, 0.0, &[0.0, 0.0], &options, &mut |t, y| {
        if t > 600.0 - period {
            largest = largest.max(y[0].abs());
        }
    })
    .unwrap();
    let shooting = first.amplitude.get("x").copied().unwrap();
    assert!((first.omega - 1.0).abs() < 1e-12);
    assert!(
        (shooting - largest).abs() < 2e-6,
        "{shooting} against {largest}"
    );
    assert!((shooting - 0.635).abs() < 5e-4);
}

/// The source of an example.
fn example(file: &str) -> String {
    let path = format!("{}/../../examples/{file}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path).unwrap()
}

/// The notes `vib analyze` adds to the analysis of an example.
fn honesty_notes_of(file: &str) -> Vec<crate::analysis::driver::Note> {
    honesty_notes_in(&example(file))
}

/// The notes `vib analyze` adds to the analysis of a model.
fn honesty_notes_in(source: &str) -> Vec<crate::analysis::driver::Note> {
    let model = crate::model::check_source(source, &[]).unwrap();
    let mut analysis = crate::analysis::analyze(&model, &[]).unwrap();
    let before = analysis.notes.len();
    add_honesty_notes(&model, &mut analysis);
    analysis.notes.split_off(before)
}

#[test]
fn softening_duffing_steady_state_is_reached_sweeping_down() {
    use crate::analysis::driver::{Note, Sweep};
    // Sweeping up, the branch turns back at its fold (w = 0.84356) and
    // escapes over the saddles at x = ±√2; sweeping down from w = 2 it
    // reaches w = 1. Reference: SciPy, 400 periods from rest (DOP853, rtol
    // 1e-12) then shooting (fsolve on y(T) − y0): max |x| = 0.6298598261,
    // multipliers 0.855 in modulus (stable): `python3 benches/scipy/honesty.py`.
    let notes = honesty_notes_of("duffing_softening.vib");
    let [
        Note::NonlinearSteadyState {
            omega,
            sweep,
            amplitudes,
        },
    ] = notes.as_slice()
    else {
        panic!("{notes:?}");
    };
    assert_eq!((*omega, *sweep), (1.0, Sweep::Down));
    let x = amplitudes[0].nonlinear[0];
    assert!((x - 0.629_859_826_1).abs() < 1e-7, "{x}");
    assert!((amplitudes[0].linear - 2.0).abs() < 1e-9);
}

#[test]
fn escape_oscillator_is_driven_inside_its_hysteresis_band() {
    use crate::analysis::driver::Note;
    // Two stable periodic states at w = 0.8: SciPy, 300 periods from rest
    // and from (x, x') = (−0.5, 0) (DOP853, rtol 1e-12) then shooting:
    // max |x| = 0.2153903620 and 0.7963622412 (benches/scipy/honesty.py).
    let notes = honesty_notes_of("escape_oscillator.vib");
    let [Note::NonlinearSteadyStateBistable { omega, amplitudes }] = notes.as_slice() else {
        panic!("{notes:?}");
    };
    assert_eq!(*omega, 0.8);
    let x = &amplitudes[0].nonlinear;
    assert!((x[0] - 0.215_390_362_0).abs() < 1e-7, "{x:?}");
    assert!((x[1] - 0.796_362_241_2).abs() < 1e-7, "{x:?}");
}

#[test]
fn coupled_pendulums_in_one_mode_get_its_nonlinear_normal_modes_period() {
    use crate::analysis::driver::Note;
    // In phase the coupling spring never stretches: each pendulum swings
    // alone, T = 4√(l/g)·K(sin²(θ0/2)) (SciPy ellipk: 2.152874666881 s at
    // 60°). Out of phase (θ1 = −θ2 = θ), I θ'' = −mgl sin θ − 2kc θ: T =
    // 4∫₀^θ0 dθ/√(2(U(θ0) − U(θ))/I), U = mgl(1 − cos θ) + kc θ² (SciPy quad
    // with θ = θ0 sin φ, 1.711506094132 s at 30°; benches/scipy/honesty.py).
    let source = example("coupled_pendulums.vib");
    for (init, mode, exact) in [
        ("init θ1 = 60 deg, θ2 = 60 deg", 1, 2.152_874_666_881),
        ("init θ1 = 30 deg, θ2 = -30 deg", 2, 1.711_506_094_132),
    ] {
        let source = source.replace("init θ1 = 60 deg, θ2 = 60 deg", init);
        let notes = honesty_notes_in(&source);
        let [
            Note::NonlinearModalPeriod {
                mode: found,
                share,
                period,
                ..
            },
        ] = notes.as_slice()
        else {
            panic!("{init}: {notes:?}");
        };
        assert_eq!(*found, mode);
        assert!((share - 1.0).abs() < 1e-12, "{share}");
        assert!(
            (period - exact).abs() < 1e-8 * exact,
            "{init}: {period} against {exact}"
        );
    }
}

#[test]
fn coupled_pendulums_mixing_modes_are_said_not_periodic() {
    use crate::analysis::driver::Note;
    // θ1 = 60°, θ2 = 0 splits between the two modes; mode 1's share s of
    // the energy E = mgl(1 − cos 60°) + ½kc(π/3)² puts each pendulum of the
    // in-phase mode at the energy sE/2 = mgl(1 − cos θa): its period is the
    // pendulum's 4√(l/g)·K(sin²(θa/2)).
    let source = example("coupled_pendulums.vib").replace(
        "init θ1 = 60 deg, θ2 = 60 deg",
        "init θ1 = 60 deg, θ2 = 0 deg",
    );
    let notes = honesty_notes_in(&source);
    let [
        Note::NonlinearModesMixed {
            shares,
            mode,
            period,
            linear_period,
        },
    ] = notes.as_slice()
    else {
        panic!("{notes:?}");
    };
    assert_eq!(shares.len(), 2);
    assert!((shares[0].1 + shares[1].1 - 1.0).abs() < 1e-9);
    assert_eq!(*mode, 1);
    let (g, kc) = (9.81f64, 2.0f64);
    let third = std::f64::consts::FRAC_PI_3;
    let energy = g * 0.5 + 0.5 * kc * third * third;
    let theta = (1.0 - shares[0].1 * energy / (2.0 * g)).acos();
    let half = (theta / 2.0).sin();
    let exact = 4.0 / g.sqrt() * elliptic_k(half * half);
    assert!(
        (period - exact).abs() < 1e-8 * exact,
        "{period} against {exact}"
    );
    assert!((linear_period - 2.0 * std::f64::consts::PI / g.sqrt()).abs() < 1e-12);
}
