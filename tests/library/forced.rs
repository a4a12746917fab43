//! Forced harmonic response (spec §3.6) against closed forms computed here:
//! base-excitation transmissibility, rotating unbalance, the undamped tuned
//! absorber, a damped 2-DOF receptance against a direct complex inverse, the
//! analyze steady state against the SDOF formulas, and a long simulation
//! that settles onto that steady state.

use crate::common::{example_model, value};
use nalgebra::DMatrix;
use num_complex::Complex64;
use vib::analysis::forced::{Drive, FrequencySweep, frequency_sweep};
use vib::analysis::{Stability, analyze};
use vib::mechanics::{CompiledSystem, derive};
use vib::model::{Model, check_source};
use vib::numeric::{Options, integrate};

fn sweep(model: &Model, drive: Drive, values: &[f64], output: Option<usize>) -> FrequencySweep {
    let mut derived = derive(model).expect("derivable");
    frequency_sweep(model, &mut derived, &drive, values, output).expect("a stable equilibrium")
}

fn parameter(model: &Model, name: &str) -> Drive {
    Drive::Parameter(
        model
            .params
            .iter()
            .position(|p| p.name == name)
            .expect("a parameter"),
    )
}

fn amplitude(sweep: &FrequencySweep, row: usize, name: &str) -> f64 {
    sweep.rows.amplitude_of(row, name).expect("finite")
}

fn lag(sweep: &FrequencySweep, row: usize, name: &str) -> f64 {
    sweep.rows.phase_lag_of(row, name).expect("finite")
}

fn range(start: f64, stop: f64, count: usize) -> Vec<f64> {
    (0..=count)
        .map(|i| start + (stop - start) * i as f64 / count as f64)
        .collect()
}

#[test]
fn base_excitation_follows_the_transmissibility() {
    let model = example_model("base_excitation.vib", &[]);
    let (m, k, c, y) = (
        value(&model, "m"),
        value(&model, "k"),
        value(&model, "c"),
        value(&model, "Y"),
    );
    let omegas = range(1.0, 80.0, 790);
    let result = sweep(&model, parameter(&model, "w"), &omegas, None);
    for (i, &w) in omegas.iter().enumerate() {
        let transmissibility =
            ((k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2))).sqrt();
        let x = amplitude(&result, i, "x");
        assert!(
            (x / y - transmissibility).abs() <= 1e-12 * transmissibility,
            "ω = {w}"
        );
    }
}

#[test]
fn a_support_moving_inside_the_energies_drives_like_its_forces() {
    // The example's support as a force, and the same support inside V and D.
    let energies = "param m = 1 kg\nparam k = 400 N/m\nparam c = 4 N*s/m\nparam Y = 5 mm\n\
                    param w = 25 rad/s\nlet y = Y*sin(w*t)\ncoord x m in [-1, 1]\n\
                    kinetic 1/2*m*x'^2\npotential 1/2*k*(x - y)^2\n\
                    dissipation 1/2*c*(x' - y')^2\n";
    let inside = check_source(energies, &[]).expect("valid");
    let outside = example_model("base_excitation.vib", &[]);
    let omegas = range(1.0, 80.0, 158);
    let a = sweep(&inside, parameter(&inside, "w"), &omegas, None);
    let b = sweep(&outside, parameter(&outside, "w"), &omegas, None);
    for (i, w) in omegas.iter().enumerate() {
        let (xa, xb) = (amplitude(&a, i, "x"), amplitude(&b, i, "x"));
        assert!((xa - xb).abs() <= 1e-13 * xb, "ω = {w}");
        assert!((lag(&a, i, "x") - lag(&b, i, "x")).abs() < 1e-12);
    }
    let state = analyze(&inside, &[])
        .expect("analyzable")
        .steady_state
        .expect("driven");
    let expected = analyze(&outside, &[])
        .expect("analyzable")
        .steady_state
        .expect("driven");
    assert_eq!(state.expressions, expected.expressions);
}

#[test]
fn rotating_unbalance_grows_with_the_square_of_the_speed() {
    let model = example_model("unbalance.vib", &[]);
    let (big_m, m0, e, k, c) = (
        value(&model, "M"),
        value(&model, "m0"),
        value(&model, "e"),
        value(&model, "k"),
        value(&model, "c"),
    );
    let omegas = range(2.0, 120.0, 590);
    let result = sweep(&model, parameter(&model, "w"), &omegas, None);
    for (i, &w) in omegas.iter().enumerate() {
        let z = ((k - big_m * w * w).powi(2) + (c * w).powi(2)).sqrt();
        let expected = m0 * e * w * w / z;
        assert!(
            (amplitude(&result, i, "x") - expected).abs() <= 1e-12 * expected,
            "ω = {w}"
        );
        // The force is m0 e ω² sin(ωt): the textbook lag behind it.
        let textbook = (c * w).atan2(k - big_m * w * w);
        assert!((lag(&result, i, "x") - textbook).abs() < 1e-12, "ω = {w}");
    }
    assert_eq!(result.peaks.len(), 1);
    // |X| = m0 e r²/(M √((1 − r²)² + (2ζr)²)) peaks at r = 1/√(1 − 2ζ²).
    let omega_n = (k / big_m).sqrt();
    let zeta = c / (2.0 * (k * big_m).sqrt());
    let expected = omega_n / (1.0 - 2.0 * zeta * zeta).sqrt();
    assert!((result.peaks[0].omega - expected).abs() < 1e-6 * omega_n);
}

#[test]
fn tuned_absorber_stills_the_machine_and_splits_the_resonance() {
    let model = example_model("tuned_absorber.vib", &[]);
    let (m1, k1, m2, k2) = (
        value(&model, "m1"),
        value(&model, "k1"),
        value(&model, "m2"),
        value(&model, "k2"),
    );
    let omegas = range(5.0, 40.0, 3500);
    let result = sweep(&model, parameter(&model, "w"), &omegas, None);
    let tuned = (k2 / m2).sqrt();
    let zeros: Vec<_> = result
        .antiresonances
        .iter()
        .filter(|a| a.output == "x1")
        .collect();
    assert_eq!(zeros.len(), 1, "{zeros:?}");
    assert!(
        (zeros[0].omega - tuned).abs() < 1e-7 * tuned,
        "{}",
        zeros[0].omega
    );
    assert!(zeros[0].amplitude < 1e-9);
    // m1 m2 ω⁴ − (m1 k2 + m2 (k1 + k2)) ω² + k1 k2 = 0
    let (a, b, c) = (m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2);
    let root = (b * b - 4.0 * a * c).sqrt();
    let natural = [
        ((-b - root) / (2.0 * a)).sqrt(),
        ((-b + root) / (2.0 * a)).sqrt(),
    ];
    for output in ["x1", "x2"] {
        let peaks: Vec<f64> = result
            .peaks
            .iter()
            .filter(|p| p.output == output)
            .map(|p| p.omega)
            .collect();
        assert_eq!(peaks.len(), 2, "{output}: {peaks:?}");
        for (found, expected) in peaks.iter().zip(natural) {
            assert!(
                (found - expected).abs() < 1e-7 * expected,
                "{output}: {found} vs {expected}"
            );
        }
    }
}

#[test]
fn a_damped_two_dof_receptance_is_the_inverse_dynamic_stiffness() {
    let source = "param m1 = 2 kg\nparam m2 = 1 kg\nparam k1 = 800 N/m\nparam k2 = 300 N/m\n\
                  param c1 = 3 N*s/m\nparam c2 = 1.5 N*s/m\ncoord x1 m\ncoord x2 m\n\
                  kinetic 1/2*m1*x1'^2 + 1/2*m2*x2'^2\n\
                  potential 1/2*k1*x1^2 + 1/2*k2*(x2 - x1)^2\n\
                  dissipation 1/2*c1*x1'^2 + 1/2*c2*(x2' - x1')^2\n";
    let model = check_source(source, &[]).expect("valid");
    let omegas = range(0.5, 60.0, 119);
    let result = sweep(&model, Drive::Input(1), &omegas, None);
    assert_eq!(result.input.as_deref(), Some("x2"));
    let (m1, m2, k1, k2, c1, c2) = (2.0, 1.0, 800.0, 300.0, 3.0, 1.5);
    for (i, &w) in omegas.iter().enumerate() {
        let entry = |kk: f64, mm: f64, cc: f64| Complex64::new(kk - w * w * mm, w * cc);
        let z = DMatrix::from_row_slice(
            2,
            2,
            &[
                entry(k1 + k2, m1, c1 + c2),
                entry(-k2, 0.0, -c2),
                entry(-k2, 0.0, -c2),
                entry(k2, m2, c2),
            ],
        );
        let h = z.try_inverse().expect("regular");
        for (j, name) in ["x1", "x2"].iter().enumerate() {
            let expected = h[(j, 1)];
            assert!(
                (amplitude(&result, i, name) - expected.norm()).abs() <= 1e-12 * expected.norm()
            );
            let expected_lag = (-expected.arg()).rem_euclid(std::f64::consts::TAU);
            let found = lag(&result, i, name);
            let difference = (found - expected_lag).abs();
            assert!(
                difference.min(std::f64::consts::TAU - difference) < 1e-10,
                "ω = {w}, {name}"
            );
        }
    }
}

#[test]
fn analyze_gives_the_sdof_steady_state_and_magnification() {
    for w in [3.0, 15.0, 19.0, 20.0, 21.5, 40.0] {
        let model = example_model("forced_oscillator.vib", &[&format!("w={w}")]);
        let (m, k, c, f0) = (
            value(&model, "m"),
            value(&model, "k"),
            value(&model, "c"),
            value(&model, "F0"),
        );
        let analysis = analyze(&model, &[]).expect("analyzable");
        let state = analysis.steady_state.expect("a steady state");
        let row = &state.frequencies[0];
        assert_eq!(row.omega, w);
        let expected = f0 / ((k - m * w * w).powi(2) + (c * w).powi(2)).sqrt();
        let x = row.amplitude.get("x").copied().expect("number");
        assert!((x - expected).abs() <= 1e-13 * expected, "ω = {w}");
        let lag = row.phase_lag.get("x").copied().expect("number");
        assert!(
            (lag - (c * w).atan2(k - m * w * w)).abs() < 1e-12,
            "ω = {w}"
        );
        let omega_n = (k / m).sqrt();
        let (r, zeta) = (w / omega_n, c / (2.0 * (k * m).sqrt()));
        let magnification = 1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt();
        let found = state.magnification.as_ref().expect("one coordinate")[0];
        assert!((found - magnification).abs() <= 1e-12 * magnification);
    }
}

#[test]
fn a_long_simulation_settles_onto_the_steady_state() {
    for name in [
        "forced_oscillator.vib",
        "base_excitation.vib",
        "unbalance.vib",
        "shear_building.vib",
    ] {
        let model = example_model(name, &[]);
        let analysis = analyze(&model, &[]).expect("analyzable");
        let state = analysis.steady_state.clone().expect("a steady state");
        let omega = state.frequencies[0].omega;
        let slowest_decay = analysis.equilibria[0]
            .eigenvalues
            .iter()
            .map(|l| -l.re)
            .fold(f64::INFINITY, f64::min);
        assert!(slowest_decay > 0.0);
        let derived = derive(&model).expect("derivable");
        let mut system = CompiledSystem::new(&derived, &model).expect("compiles");
        let n = model.coords.len();
        // Long enough for the transient to fall below 1e-12 of itself.
        let settle = 28.0 / slowest_decay;
        let period = std::f64::consts::TAU / omega;
        let mut options = Options::new(settle + period);
        options.rtol = 1e-12;
        options.atol = 1e-15;
        let start = vec![0.0; 2 * n];
        let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
        integrate(&mut system, 0.0, &start, &options, &mut |t, y| {
            if t >= settle {
                rows.push((t, y[..n].to_vec()));
            }
        })
        .expect("integrates");
        assert!(rows.len() > 10, "{name}");
        // Fit a cos Ωt + b sin Ωt to each coordinate over the last period
        // (least squares), then compare amplitude and phase with X.
        for (j, coordinate) in model.coords.iter().enumerate() {
            let (mut scc, mut sss, mut scs, mut sxc, mut sxs) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (t, q) in &rows {
                let (s, c) = (omega * t).sin_cos();
                scc += c * c;
                sss += s * s;
                scs += c * s;
                sxc += q[j] * c;
                sxs += q[j] * s;
            }
            let det = scc * sss - scs * scs;
            let a = (sxc * sss - sxs * scs) / det;
            let b = (sxs * scc - sxc * scs) / det;
            // q = a cos − … : X = a − i b
            let fitted = Complex64::new(a, -b);
            let x = state.amplitudes[0][j];
            assert!(
                (fitted.norm() - x.norm()).abs() <= 1e-6 * x.norm(),
                "{name} {}: amplitude {} vs {}",
                coordinate.name,
                fitted.norm(),
                x.norm()
            );
            let phase = (fitted.arg() - x.arg() + std::f64::consts::PI)
                .rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            assert!(
                phase.abs() <= 1e-6,
                "{name} {}: phase off by {phase}",
                coordinate.name
            );
        }
    }
}

#[test]
fn parametric_excitation_is_a_note_not_a_failure() {
    let source = "param m = 1 kg\nparam k = 100 N/m\nparam c = 1 N*s/m\nparam e = 0.2\n\
                  param w = 20 rad/s\ncoord x m\nkinetic 1/2*m*x'^2\n\
                  potential 1/2*k*(1 + e*cos(w*t))*x^2\ndissipation 1/2*c*x'^2\n";
    let model = check_source(source, &[]).expect("valid");
    let analysis = analyze(&model, &[]).expect("no failure");
    assert!(analysis.steady_state.is_none());
    // Periodic coefficients: judged by the Floquet multipliers (§3.7), nothing left out.
    assert!(analysis.notes.is_empty(), "{:?}", analysis.notes);
    assert!(analysis.equilibria[0].floquet.is_some());
    assert_eq!(
        analysis.equilibria[0].stability,
        Stability::AsymptoticallyStable
    );
}

#[test]
fn several_frequencies_are_several_components() {
    let source = "param m = 1 kg\nparam k = 100 N/m\nparam c = 2 N*s/m\nparam F = 1 N\n\
                  param w = 5 rad/s\ncoord x m\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2\n\
                  dissipation 1/2*c*x'^2\nforce x = F*cos(w*t) + 2*F*sin(3*w*t)\n";
    let model = check_source(source, &[]).expect("valid");
    let state = analyze(&model, &[])
        .expect("analyzable")
        .steady_state
        .expect("driven");
    assert_eq!(state.frequencies.len(), 2);
    for (row, (w, f)) in state.frequencies.iter().zip([(5.0, 1.0), (15.0, 2.0)]) {
        assert_eq!(row.omega, w);
        let expected = f / ((100.0 - w * w).powi(2) + (2.0 * w).powi(2)).sqrt();
        let found = row.amplitude.get("x").copied().expect("number");
        assert!((found - expected).abs() <= 1e-13 * expected);
    }
}
