//! Every example of the course chapter (Mechanical Vibrations, ch. 1) gives
//! the course's numbers through the library: `check_source` + `analyze`.
//! Each number is checked twice where it helps: against the closed form
//! computed here from the model's parameter values (tight tolerance), and
//! against the rounded value printed in the course (its rounding).

use crate::common::{example_model, value};

use serde_json::Value;
use std::f64::consts::PI;
use vib::analysis::{Analysis, Equilibrium, Mode, ResponseForm, analyze};
use vib::model::Model;

fn analysis_with(name: &str, overrides: &[&str]) -> (Model, Analysis) {
    let model = example_model(name, overrides);
    let analysis = analyze(&model, &[]).unwrap_or_else(|e| panic!("{name}: analyze failed: {e}"));
    (model, analysis)
}

fn analysis_of(name: &str) -> (Model, Analysis) {
    analysis_with(name, &[])
}

fn assert_rel(actual: f64, expected: f64, rel: f64, what: &str) {
    let error = (actual - expected).abs();
    assert!(
        error <= rel * expected.abs(),
        "{what}: got {actual}, expected {expected} (relative error {:e} > {rel:e})",
        error / expected.abs()
    );
}

fn assert_abs(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual}, expected {expected} ± {tol}"
    );
}

/// The single equilibrium of a model (asserts there is exactly one).
fn only_equilibrium(analysis: &Analysis) -> &Equilibrium {
    assert_eq!(
        analysis.equilibria.len(),
        1,
        "expected one equilibrium, got {:?}",
        analysis
            .equilibria
            .iter()
            .map(|e| &e.values)
            .collect::<Vec<_>>()
    );
    &analysis.equilibria[0]
}

fn first_mode(analysis: &Analysis) -> &Mode {
    let eq = only_equilibrium(analysis);
    assert_eq!(eq.modes.len(), 1);
    &eq.modes[0]
}

fn omega_n(analysis: &Analysis) -> f64 {
    first_mode(analysis)
        .omega_n
        .unwrap_or_else(|| panic!("no ω_n"))
}

fn some(value: Option<f64>, what: &str) -> f64 {
    value.unwrap_or_else(|| panic!("{what} is missing"))
}

// ---------------------------------------------------------------- bolt

#[test]
fn bolt_natural_frequency_period_and_peaks_example_1_2_1() {
    let (model, analysis) = analysis_of("bolt.vib");
    let (m, k) = (value(&model, "m"), value(&model, "k"));
    assert_eq!(m, 0.0492);
    let mode = first_mode(&analysis);
    let wn = some(mode.omega_n, "ω_n");
    assert_rel(wn, (k / m).sqrt(), 1e-12, "ω_n = √(k/m)");
    assert_abs(wn, 132.0, 0.05, "course ω_n ≈ 132 rad/s");
    assert_rel(some(mode.f_n, "f_n"), wn / (2.0 * PI), 1e-12, "f_n");
    assert_abs(some(mode.f_n, "f_n"), 21.0, 0.02, "course f_n ≈ 21 Hz");
    assert_rel(some(mode.period, "T"), 2.0 * PI / wn, 1e-12, "T");
    assert_abs(some(mode.period, "T"), 0.0476, 5e-5, "course T ≈ 0.0476 s");
    assert_eq!(some(mode.zeta, "ζ"), 0.0);
    let free = analysis
        .free_response
        .as_ref()
        .unwrap_or_else(|| panic!("no free response"));
    assert_eq!(free.form, ResponseForm::Undamped);
    let amplitude = some(free.amplitude, "A");
    assert_rel(amplitude, 0.01, 1e-12, "A = x0 = 10 mm");
    assert_rel(some(free.phase, "φ"), PI / 2.0, 1e-12, "φ = π/2");
    let v_max = some(free.v_max, "v_max");
    let a_max = some(free.a_max, "a_max");
    assert_rel(v_max, wn * amplitude, 1e-12, "v_max = ω_n A");
    assert_rel(a_max, wn * wn * amplitude, 1e-12, "a_max = ω_n² A");
    assert_abs(v_max, 1.32, 0.001, "course v_max ≈ 1.32 m/s");
    // The course squares the rounded 132 rad/s: 174.24; exact 174.35.
    assert_abs(a_max, 174.24, 0.15, "course a_max ≈ 174 m/s²");
}

#[test]
fn damped_bolt_damping_ratio_example_1_3_1() {
    let (model, analysis) = analysis_of("damped_bolt.vib");
    let (m, k, c) = (value(&model, "m"), value(&model, "k"), value(&model, "c"));
    assert_eq!(c, 0.11);
    let mode = first_mode(&analysis);
    let zeta = some(mode.zeta, "ζ");
    assert_rel(zeta, c / (2.0 * (k * m).sqrt()), 1e-12, "ζ = c/(2√(km))");
    assert_abs(zeta, 0.0085, 5e-5, "course ζ ≈ 0.0085");
    assert_rel(value(&model, "c_cr"), 12.993, 1e-4, "course c_cr");
    assert_eq!(
        mode.damping.map(|d| format!("{d:?}")),
        Some("Underdamped".into())
    );
    let wn = (k / m).sqrt();
    assert_rel(some(mode.omega_n, "ω_n"), wn, 1e-12, "ω_n");
    assert_rel(
        some(mode.omega_d, "ω_d"),
        wn * (1.0 - zeta * zeta).sqrt(),
        1e-12,
        "ω_d",
    );
    let eq = only_equilibrium(&analysis);
    assert_eq!(eq.stability.label(), "asymptotically_stable");
    assert_eq!(eq.stability_condition.as_deref(), Some("k > 0"));
    // Eigenvalues −ζω_n ± iω_d.
    assert_eq!(eq.eigenvalues.len(), 2);
    for lambda in &eq.eigenvalues {
        assert_rel(lambda.re, -c / (2.0 * m), 1e-10, "Re λ = −c/2m");
        assert_rel(
            lambda.im.abs(),
            wn * (1.0 - zeta * zeta).sqrt(),
            1e-10,
            "|Im λ|",
        );
    }
}

// ---------------------------------------------------------------- leg

#[test]
fn leg_free_response_example_1_3_2() {
    let (model, analysis) = analysis_of("leg.vib");
    let m = value(&model, "m");
    let k = value(&model, "k");
    let zeta_param = value(&model, "zeta");
    let wn = (k / m).sqrt();
    assert_rel(wn, 2.0 * PI * 20.0, 1e-12, "ω_n = 2π·20");
    let mode = first_mode(&analysis);
    let wd = some(mode.omega_d, "ω_d");
    assert_rel(wd, wn * (1.0 - zeta_param.powi(2)).sqrt(), 1e-12, "ω_d");
    assert_abs(wd, 122.467, 0.005, "course ω_d ≈ 122.47 rad/s");
    assert_rel(some(mode.zeta, "ζ"), 0.224, 1e-12, "ζ");
    let free = analysis
        .free_response
        .as_ref()
        .unwrap_or_else(|| panic!("no free response"));
    assert_eq!(free.form, ResponseForm::Underdamped);
    let amplitude = some(free.amplitude, "A");
    // x0 = 0: A = v0/ω_d.
    assert_rel(amplitude, 0.6 / wd, 1e-12, "A = v0/ω_d");
    assert_abs(amplitude, 0.0049, 5e-5, "course A ≈ 0.005 m (0.0049)");
    assert_abs(some(free.phase, "φ"), 0.0, 1e-12, "φ = 0");
    assert_abs(free.zeta * free.omega_n, 28.15, 0.01, "ζω_n ≈ 28.15");
    assert!(
        free.expression.contains("exp(-28.1487*t)") && free.expression.contains("sin(122.47*t"),
        "expression {}",
        free.expression
    );
}

#[test]
fn leg_maximum_acceleration_without_damping() {
    let (_, analysis) = analysis_with("leg.vib", &["zeta=0"]);
    let free = analysis
        .free_response
        .as_ref()
        .unwrap_or_else(|| panic!("no free response"));
    assert_eq!(free.form, ResponseForm::Undamped);
    let wn = 2.0 * PI * 20.0;
    let a_max = some(free.a_max, "a_max");
    assert_rel(a_max, 0.6 * wn, 1e-12, "a_max = ω_n² (v0/ω_n) = v0 ω_n");
    assert_abs(a_max, 75.4, 0.01, "course a_max ≈ 75.4 m/s²");
}

// ---------------------------------------------------------------- stiffness

#[test]
fn shaft_torsion_example_1_5_1() {
    let (model, analysis) = analysis_of("shaft.vib");
    let (g, d, l, j) = (
        value(&model, "G"),
        value(&model, "d"),
        value(&model, "l"),
        value(&model, "J"),
    );
    let j_p = PI * d.powi(4) / 32.0;
    let wn = omega_n(&analysis);
    assert_rel(
        wn,
        (g * j_p / (l * j)).sqrt(),
        1e-12,
        "ω_n = √(G J_p/(l J))",
    );
    assert_abs(wn, 2.2, 0.02, "course ω_n ≈ 2.2 rad/s");
}

#[test]
fn wing_pod_full_and_empty_example_1_5_2() {
    let frequency = |overrides: &[&str]| {
        let (model, analysis) = analysis_with("wing_pod.vib", overrides);
        let (e, i, l, m) = (
            value(&model, "E"),
            value(&model, "I"),
            value(&model, "l"),
            value(&model, "m"),
        );
        let wn = omega_n(&analysis);
        assert_rel(
            wn,
            (3.0 * e * i / (m * l.powi(3))).sqrt(),
            1e-12,
            "√(3EI/(m l³))",
        );
        (m, wn)
    };
    let (m_full, full) = frequency(&[]);
    assert_eq!(m_full, 1000.0);
    assert_abs(full, 11.6, 0.01, "course full ω_n ≈ 11.6 rad/s");
    assert_abs(full / (2.0 * PI), 1.8, 0.05, "course full f_n ≈ 1.8 Hz");
    let (m_empty, empty) = frequency(&["m=10"]);
    assert_eq!(m_empty, 10.0);
    // The course prints 115 for √13455 = 115.996 (it truncates).
    assert_abs(empty, 115.5, 0.5, "course empty ω_n ≈ 115 rad/s");
    assert_abs(empty / (2.0 * PI), 18.5, 0.05, "course empty f_n ≈ 18.5 Hz");
    assert_rel(empty / full, 10.0, 1e-12, "an order of magnitude");
}

#[test]
fn helical_spring_stiffness() {
    let (model, analysis) = analysis_of("helical_spring.vib");
    let (g, d, n, r, m) = (
        value(&model, "G"),
        value(&model, "d"),
        value(&model, "n"),
        value(&model, "R"),
        value(&model, "m"),
    );
    let k = g * d.powi(4) / (64.0 * n * r.powi(3));
    assert_rel(k, 2000.0, 1e-12, "k = G d⁴/(64 n R³) with these numbers");
    assert_rel(value(&model, "k"), k, 1e-12, "the let k");
    let eq = only_equilibrium(&analysis);
    assert_rel(eq.stiffness_matrix[0][0], k, 1e-12, "K");
    assert_rel(omega_n(&analysis), (k / m).sqrt(), 1e-12, "ω_n");
}

#[test]
fn springs_in_series_and_parallel() {
    let (model, analysis) = analysis_of("springs_series.vib");
    let (k1, k2, m) = (value(&model, "k1"), value(&model, "k2"), value(&model, "m"));
    let series = k1 * k2 / (k1 + k2);
    assert!(series < k1 && series < k2);
    assert_rel(
        only_equilibrium(&analysis).stiffness_matrix[0][0],
        series,
        1e-12,
        "series K",
    );
    assert_rel(omega_n(&analysis), (series / m).sqrt(), 1e-12, "series ω_n");

    let (model, analysis) = analysis_of("springs_parallel.vib");
    let (k1, k2, m) = (value(&model, "k1"), value(&model, "k2"), value(&model, "m"));
    assert_rel(
        only_equilibrium(&analysis).stiffness_matrix[0][0],
        k1 + k2,
        1e-12,
        "parallel K",
    );
    assert_rel(
        omega_n(&analysis),
        ((k1 + k2) / m).sqrt(),
        1e-12,
        "parallel ω_n",
    );
}

// ---------------------------------------------------------------- energy method

#[test]
fn rolling_disk_example_1_4_1() {
    let (model, analysis) = analysis_of("rolling_disk.vib");
    let (j, m, k, r) = (
        value(&model, "J"),
        value(&model, "m"),
        value(&model, "k"),
        value(&model, "r"),
    );
    assert_rel(
        omega_n(&analysis),
        (k / (m + j / (r * r))).sqrt(),
        1e-12,
        "ω_n = √(k/(m + J/r²))",
    );
    let eq = only_equilibrium(&analysis);
    assert_rel(eq.mass_matrix[0][0], j + m * r * r, 1e-12, "M = J + m r²");
}

#[test]
fn massive_spring_example_1_4_4() {
    let (model, analysis) = analysis_of("massive_spring.vib");
    let (m, m_s, k) = (value(&model, "m"), value(&model, "m_s"), value(&model, "k"));
    assert_rel(
        omega_n(&analysis),
        (k / (m + m_s / 3.0)).sqrt(),
        1e-12,
        "ω_n = √(k/(m + m_s/3))",
    );
}

#[test]
fn pendulum_natural_frequency_example_1_4_2() {
    let (model, analysis) = analysis_of("pendulum.vib");
    let (g, l) = (value(&model, "g"), value(&model, "l"));
    // Equilibria at −π, 0, π (default range of an angle); hanging down is 0.
    let down = analysis
        .equilibria
        .iter()
        .find(|e| e.values == [0.0])
        .unwrap_or_else(|| panic!("θ = 0 is not an equilibrium"));
    let wn = some(down.modes[0].omega_n, "ω_n");
    assert_rel(wn, (g / l).sqrt(), 1e-12, "ω_n = √(g/l)");
    assert_eq!(analysis.free_response.map(|f| f.equilibrium), Some(1));
}

// ---------------------------------------------------------------- stability

#[test]
fn pendulum_equilibria_example_1_10_3() {
    let (model, analysis) = analysis_of("pendulum_equilibria.vib");
    let points: Vec<f64> = analysis.equilibria.iter().map(|e| e.values[0]).collect();
    assert_eq!(points.len(), 3, "equilibria {points:?}");
    for (point, expected) in points.iter().zip([-PI, 0.0, PI]) {
        assert_abs(*point, expected, 1e-12, "equilibrium");
    }
    let labels: Vec<&str> = analysis
        .equilibria
        .iter()
        .map(|e| e.stability.label())
        .collect();
    assert_eq!(
        labels,
        ["unstable_divergent", "stable", "unstable_divergent"]
    );
    let (m, g, l) = (value(&model, "m"), value(&model, "g"), value(&model, "l"));
    for (eq, sign) in analysis.equilibria.iter().zip([-1.0, 1.0, -1.0]) {
        assert_rel(
            eq.stiffness_matrix[0][0],
            sign * m * g * l,
            1e-12,
            "K = m g l cos θ",
        );
    }
}

#[test]
fn inverted_pendulum_condition_example_1_8_1() {
    let (model, analysis) = analysis_of("inverted_pendulum.vib");
    let eq = only_equilibrium(&analysis);
    assert_abs(eq.values[0], 0.0, 0.0, "upright");
    assert_eq!(eq.stability_condition.as_deref(), Some("k*l^2 - m*g*l > 0"));
    assert_eq!(eq.stability.label(), "stable");
    let (m, g, k, l) = (
        value(&model, "m"),
        value(&model, "g"),
        value(&model, "k"),
        value(&model, "l"),
    );
    assert_rel(eq.stiffness_matrix[0][0], k * l * l - m * g * l, 1e-12, "K");
}

#[test]
fn inverted_pendulum_label_switches_where_k_crosses_m_g_over_l() {
    // m g / l = 98.1 N/m.
    let at_zero = |k: &str| {
        let (model, analysis) = analysis_with("inverted_pendulum.vib", &[k]);
        let eq = analysis
            .equilibria
            .iter()
            .find(|e| e.values[0] == 0.0)
            .unwrap_or_else(|| panic!("θ = 0 is not reported with {k}"))
            .clone();
        (model, analysis, eq)
    };
    let (_, _, below) = at_zero("k=98");
    assert_eq!(below.stability.label(), "unstable_divergent");
    assert_eq!(
        below.stability_condition.as_deref(),
        Some("k*l^2 - m*g*l > 0")
    );
    let (model, analysis, above) = at_zero("k=98.2");
    assert_eq!(above.stability.label(), "stable");
    // Just above, the spring also balances gravity at cos θ = m g/(k l), where
    // K = k l² (cos²θ − 1) < 0.
    let (m, g, k, l) = (
        value(&model, "m"),
        value(&model, "g"),
        value(&model, "k"),
        value(&model, "l"),
    );
    let side = (m * g / (k * l)).acos();
    let points: Vec<f64> = analysis.equilibria.iter().map(|e| e.values[0]).collect();
    assert_eq!(points.len(), 3, "equilibria {points:?}");
    assert_abs(points[0], -side, 1e-9, "left equilibrium");
    assert_abs(points[2], side, 1e-9, "right equilibrium");
    for index in [0, 2] {
        assert_eq!(
            analysis.equilibria[index].stability.label(),
            "unstable_divergent"
        );
    }
}

#[test]
fn softening_spring_equilibria_example_1_10_2() {
    let (model, analysis) = analysis_of("softening_spring.vib");
    let beta = value(&model, "β");
    let points: Vec<f64> = analysis.equilibria.iter().map(|e| e.values[0]).collect();
    assert_eq!(points.len(), 3, "equilibria {points:?}");
    assert_eq!(1.0 / beta, 2.0);
    for (point, expected) in points.iter().zip([-1.0 / beta, 0.0, 1.0 / beta]) {
        assert_abs(*point, expected, 1e-12, "equilibrium ±1/β");
    }
    let labels: Vec<&str> = analysis
        .equilibria
        .iter()
        .map(|e| e.stability.label())
        .collect();
    assert_eq!(
        labels,
        ["unstable_divergent", "stable", "unstable_divergent"]
    );
    // K = 1 − 3β²x²: 1 at 0, −2 at ±2.
    for (eq, expected) in analysis.equilibria.iter().zip([-2.0, 1.0, -2.0]) {
        assert_rel(eq.stiffness_matrix[0][0], expected, 1e-12, "K");
    }
}

#[test]
fn flutter_and_divergence_section_1_8() {
    let (model, analysis) = analysis_of("flutter.vib");
    let eq = only_equilibrium(&analysis);
    assert_eq!(eq.stability.label(), "unstable_flutter");
    let (m, c) = (value(&model, "m"), value(&model, "c"));
    for lambda in &eq.eigenvalues {
        assert_rel(lambda.re, -c / (2.0 * m), 1e-10, "Re λ = −c/2m > 0");
        assert!(lambda.im != 0.0);
    }
    let mode = &eq.modes[0];
    assert_eq!(
        mode.damping.map(|d| format!("{d:?}")),
        Some("NegativelyDamped".into())
    );

    let (model, analysis) = analysis_of("divergent.vib");
    let eq = only_equilibrium(&analysis);
    assert_eq!(eq.stability.label(), "unstable_divergent");
    let (m, k, c) = (value(&model, "m"), value(&model, "k"), value(&model, "c"));
    // λ = (−c ± √(c² − 4 m k)) / 2m, both real.
    let root = (c * c - 4.0 * m * k).sqrt();
    let mut expected = [(-c - root) / (2.0 * m), (-c + root) / (2.0 * m)];
    let mut actual: Vec<f64> = eq.eigenvalues.iter().map(|l| l.re).collect();
    actual.sort_by(f64::total_cmp);
    expected.sort_by(f64::total_cmp);
    for (a, e) in actual.iter().zip(expected) {
        assert_rel(*a, e, 1e-10, "real eigenvalue");
    }
    assert!(eq.eigenvalues.iter().all(|l| l.im == 0.0));
    assert!(
        analysis.free_response.is_none(),
        "unstable: no free response"
    );
}

// ---------------------------------------------------------------- damping cases

#[test]
fn critically_damped_free_response() {
    let (model, analysis) = analysis_of("critically_damped.vib");
    let (m, k, c) = (value(&model, "m"), value(&model, "k"), value(&model, "c"));
    assert_eq!(c * c, 4.0 * k * m);
    let mode = first_mode(&analysis);
    assert_eq!(
        mode.damping.map(|d| format!("{d:?}")),
        Some("CriticallyDamped".into())
    );
    assert_rel(some(mode.zeta, "ζ"), 1.0, 1e-12, "ζ = 1");
    let free = analysis
        .free_response
        .as_ref()
        .unwrap_or_else(|| panic!("no free response"));
    assert_eq!(free.form, ResponseForm::CriticallyDamped);
    let (x0, v0) = (0.4e-3, 1e-3);
    let wn = (k / m).sqrt();
    assert_rel(some(free.a1, "a1"), x0, 1e-12, "a1 = x0");
    assert_rel(some(free.a2, "a2"), v0 + wn * x0, 1e-12, "a2 = v0 + ω_n x0");
    assert!(free.amplitude.is_none() && free.phase.is_none());
    assert_eq!(
        only_equilibrium(&analysis).stability.label(),
        "asymptotically_stable"
    );
}

#[test]
fn overdamped_free_response() {
    let (model, analysis) = analysis_of("overdamped.vib");
    let (m, k, c) = (value(&model, "m"), value(&model, "k"), value(&model, "c"));
    let mode = first_mode(&analysis);
    let zeta = c / (2.0 * (k * m).sqrt());
    assert_rel(zeta, 2.0, 1e-12, "ζ = 2");
    assert_rel(some(mode.zeta, "ζ"), zeta, 1e-12, "ζ");
    assert_eq!(
        mode.damping.map(|d| format!("{d:?}")),
        Some("Overdamped".into())
    );
    assert!(mode.omega_d.is_none(), "no ω_d when ζ > 1");
    let free = analysis
        .free_response
        .as_ref()
        .unwrap_or_else(|| panic!("no free response"));
    assert_eq!(free.form, ResponseForm::Overdamped);
    let (x0, v0) = (0.4e-3, 1e-3);
    let wn = (k / m).sqrt();
    let root = (zeta * zeta - 1.0).sqrt();
    let a1 = (-v0 + (-zeta + root) * wn * x0) / (2.0 * wn * root);
    let a2 = (v0 + (zeta + root) * wn * x0) / (2.0 * wn * root);
    assert_rel(some(free.a1, "a1"), a1, 1e-12, "course a1");
    assert_rel(some(free.a2, "a2"), a2, 1e-12, "course a2");
    assert_rel(a1 + a2, x0, 1e-12, "a1 + a2 = x0");
}

#[test]
fn ode_of_example_1_9() {
    let (_, analysis) = analysis_of("ode_1_9.vib");
    let mode = first_mode(&analysis);
    assert_rel(
        some(mode.omega_n, "ω_n"),
        (2.0_f64 / 3.0).sqrt(),
        1e-12,
        "ω_n",
    );
    assert_rel(
        some(mode.zeta, "ζ"),
        1.0 / (2.0 * 6.0_f64.sqrt()),
        1e-12,
        "ζ = 1/(2√6)",
    );
    let eq = only_equilibrium(&analysis);
    assert_eq!(eq.mass_matrix, vec![vec![3.0]]);
    assert_eq!(eq.damping_matrix, vec![vec![1.0]]);
    assert_eq!(eq.stiffness_matrix, vec![vec![2.0]]);
}

#[test]
fn coulomb_equilibrium_is_the_origin() {
    let (model, analysis) = analysis_of("coulomb.vib");
    let eq = only_equilibrium(&analysis);
    assert_eq!(eq.values, vec![0.0]);
    // sign terms contribute nothing to C.
    assert_eq!(eq.damping_matrix, vec![vec![0.0]]);
    let (m, k) = (value(&model, "m"), value(&model, "k"));
    assert_rel(omega_n(&analysis), (k / m).sqrt(), 1e-12, "ω_n");
}

// ---------------------------------------------------------------- two coordinates

/// Roots of a ω⁴ + b ω² + c = 0 in ω², ascending.
fn quadratic_roots(a: f64, b: f64, c: f64) -> [f64; 2] {
    let disc = (b * b - 4.0 * a * c).sqrt();
    // Stable form: avoid cancellation.
    let q = -0.5 * (b + b.signum() * disc);
    let mut roots = [q / a, c / q];
    roots.sort_by(f64::total_cmp);
    roots
}

#[test]
fn two_mass_chain_modes_against_the_2x2_eigenproblem() {
    let (model, analysis) = analysis_of("two_mass_chain.vib");
    let (m1, m2, k1, k2, k3) = (
        value(&model, "m1"),
        value(&model, "m2"),
        value(&model, "k1"),
        value(&model, "k2"),
        value(&model, "k3"),
    );
    let eq = only_equilibrium(&analysis);
    assert_eq!(eq.values, vec![0.0, 0.0]);
    assert_eq!(eq.mass_matrix, vec![vec![m1, 0.0], vec![0.0, m2]]);
    assert_eq!(
        eq.stiffness_matrix,
        vec![vec![k1 + k2, -k2], vec![-k2, k2 + k3]]
    );
    // det(K − ω² M) = m1 m2 ω⁴ − (m1 (k2+k3) + m2 (k1+k2)) ω² + (k1+k2)(k2+k3) − k2².
    let roots = quadratic_roots(
        m1 * m2,
        -(m1 * (k2 + k3) + m2 * (k1 + k2)),
        (k1 + k2) * (k2 + k3) - k2 * k2,
    );
    assert_eq!(eq.modes.len(), 2);
    for (mode, omega_sq) in eq.modes.iter().zip(roots) {
        assert_rel(some(mode.omega_sq, "ω²"), omega_sq, 1e-12, "ω²");
        assert_rel(some(mode.omega_n, "ω_n"), omega_sq.sqrt(), 1e-12, "ω_n");
        // First row of (K − ω² M) φ = 0: φ2/φ1 = (k1 + k2 − ω² m1)/k2.
        let ratio = (k1 + k2 - omega_sq * m1) / k2;
        // Normalised to largest component +1.
        let largest = if ratio.abs() > 1.0 { ratio } else { 1.0 };
        let (phi1, phi2) = (1.0 / largest, ratio / largest);
        let shape: Vec<(&str, f64)> = mode.shape.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        assert_eq!(shape.len(), 2);
        assert_eq!((shape[0].0, shape[1].0), ("x1", "x2"));
        assert_abs(shape[0].1, phi1, 1e-10, "φ1");
        assert_abs(shape[1].1, phi2, 1e-10, "φ2");
        assert_eq!(some(mode.zeta, "ζ"), 0.0);
    }
    assert_eq!(eq.stability.label(), "stable");
    // Sylvester's criterion on K = [[k1 + k2, -k2], [-k2, k2 + k3]].
    assert_eq!(
        eq.stability_condition.as_deref(),
        Some("k1 + k2 > 0 and k1*k2 + k1*k3 + k2*k3 > 0")
    );
    let free = analysis
        .free_response
        .as_ref()
        .unwrap_or_else(|| panic!("two coordinates: modal superposition"));
    assert_eq!(free.form, ResponseForm::Modal);
    assert_eq!(free.expressions.len(), 2);
}

#[test]
fn double_pendulum_frequencies_and_equilibria() {
    let (model, analysis) = analysis_of("double_pendulum.vib");
    let (m1, m2, g, l1, l2) = (
        value(&model, "m1"),
        value(&model, "m2"),
        value(&model, "g"),
        value(&model, "l1"),
        value(&model, "l2"),
    );
    assert_eq!(analysis.equilibria.len(), 9);
    let mut stable = Vec::new();
    for (index, eq) in analysis.equilibria.iter().enumerate() {
        // Points on the grid {−π, 0, π}², in order.
        let expected = [[-PI, 0.0, PI][index / 3], [-PI, 0.0, PI][index % 3]];
        assert_abs(eq.values[0], expected[0], 1e-12, "θ1");
        assert_abs(eq.values[1], expected[1], 1e-12, "θ2");
        if eq.stability.label() == "stable" {
            stable.push(eq.values.clone());
        } else {
            assert_eq!(eq.stability.label(), "unstable_divergent");
        }
    }
    assert_eq!(stable, vec![vec![0.0, 0.0]]);
    let origin = &analysis.equilibria[4];
    let a = (m1 + m2) * l1 * l1;
    let b = m2 * l1 * l2;
    let d = m2 * l2 * l2;
    let p = (m1 + m2) * g * l1;
    let q = m2 * g * l2;
    for (row, expected) in origin.mass_matrix.iter().zip([[a, b], [b, d]]) {
        assert_rel(row[0], expected[0], 1e-12, "M");
        assert_rel(row[1], expected[1], 1e-12, "M");
    }
    assert_rel(origin.stiffness_matrix[0][0], p, 1e-12, "K11");
    assert_rel(origin.stiffness_matrix[1][1], q, 1e-12, "K22");
    assert_eq!(origin.stiffness_matrix[0][1], 0.0);
    // det(K − ω² M) = (AD − B²) ω⁴ − (P D + Q A) ω² + P Q.
    let roots = quadratic_roots(a * d - b * b, -(p * d + q * a), p * q);
    assert_eq!(origin.modes.len(), 2);
    for (mode, omega_sq) in origin.modes.iter().zip(roots) {
        assert_rel(some(mode.omega_sq, "ω²"), omega_sq, 1e-12, "ω²");
        assert_rel(some(mode.omega_n, "ω_n"), omega_sq.sqrt(), 1e-12, "ω_n");
    }
    // Unit masses and lengths: ω² = (2 ∓ √2) g.
    assert_rel(roots[0], (2.0 - 2f64.sqrt()) * g, 1e-12, "ω1²");
    assert_rel(roots[1], (2.0 + 2f64.sqrt()) * g, 1e-12, "ω2²");
}

// ---------------------------------------------------------------- JSON

const TOP_KEYS: [&str; 9] = [
    "model",
    "coordinates",
    "parameters",
    "constants",
    "equations",
    "equilibria",
    "free_response",
    "steady_state",
    "notes",
];
const EQUILIBRIUM_KEYS: [&str; 10] = [
    "point",
    "mass_matrix",
    "damping_matrix",
    "stiffness_matrix",
    "parts",
    "eigenvalues",
    "stability",
    "stability_condition",
    "modal_basis",
    "modes",
];
// §4.1 with the v3 addition: modes carry damped_period (after omega_d).
const MODE_KEYS: [&str; 10] = [
    "omega_sq",
    "omega_n",
    "f_n",
    "period",
    "zeta",
    "omega_d",
    "damped_period",
    "damping",
    "shape",
    "phase",
];
const FREE_KEYS: [&str; 8] = [
    "equilibrium",
    "form",
    "amplitude",
    "phase",
    "a1",
    "a2",
    "expression",
    "expressions",
];

fn keys(value: &Value) -> Vec<String> {
    value
        .as_object()
        .unwrap_or_else(|| panic!("not an object: {value}"))
        .keys()
        .cloned()
        .collect()
}

fn json_of(name: &str) -> Value {
    let (_, analysis) = analysis_of(name);
    // Through text, so that the order is the one a reader of the output sees.
    let text = serde_json::to_string(&analysis).unwrap_or_else(|e| panic!("serialize: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("parse: {e}"))
}

#[test]
fn analyze_json_nested_keys_follow_spec_4_1() {
    for name in [
        "damped_bolt.vib",
        "critically_damped.vib",
        "double_pendulum.vib",
    ] {
        let json = json_of(name);
        let top = keys(&json);
        let spec_keys: Vec<&String> = top
            .iter()
            .filter(|k| TOP_KEYS.contains(&k.as_str()))
            .collect();
        assert_eq!(spec_keys, TOP_KEYS, "{name}: §4.1 keys in order");
        for eq in json["equilibria"].as_array().into_iter().flatten() {
            assert_eq!(keys(eq), EQUILIBRIUM_KEYS, "{name}: equilibrium keys");
            for mode in eq["modes"].as_array().into_iter().flatten() {
                assert_eq!(keys(mode), MODE_KEYS, "{name}: mode keys");
            }
            for lambda in eq["eigenvalues"].as_array().into_iter().flatten() {
                assert_eq!(keys(lambda), ["re", "im"]);
            }
        }
        if !json["free_response"].is_null() {
            assert_eq!(keys(&json["free_response"]), FREE_KEYS, "{name}");
        }
    }
}

#[test]
fn analyze_json_values_match_spec_4_1_sample() {
    let json = json_of("damped_bolt.vib");
    assert_eq!(json["model"], "Hardware-store spring and bolt");
    assert_eq!(
        json["coordinates"],
        serde_json::json!([{"name": "x", "unit": "m"}])
    );
    assert_eq!(
        json["parameters"],
        serde_json::json!({"m": 0.0492, "k": 857.8, "c": 0.11})
    );
    assert_eq!(
        json["equations"],
        serde_json::json!(["m*x'' + c*x' + k*x = 0"])
    );
    let eq = &json["equilibria"][0];
    assert_eq!(eq["point"], serde_json::json!({"x": 0.0}));
    assert_eq!(eq["stability"], "asymptotically_stable");
    assert_eq!(eq["stability_condition"], "k > 0");
    assert_eq!(eq["modes"][0]["damping"], "underdamped");
    assert_eq!(eq["modes"][0]["shape"], serde_json::json!({"x": 1.0}));
    let free = &json["free_response"];
    assert_eq!(free["equilibrium"], 0);
    assert_eq!(free["form"], "underdamped");
    assert!(free["a1"].is_null() && free["a2"].is_null());
    // Spec §4.1's sample, digit for digit (6 significant digits, §3.5).
    assert_eq!(
        free["expression"],
        "0.0100004*exp(-1.11789*t)*sin(132.037*t + 1.56233)"
    );
    assert_eq!(
        free["expressions"],
        serde_json::json!({"x": "0.0100004*exp(-1.11789*t)*sin(132.037*t + 1.56233)"})
    );
    assert_eq!(
        json["constants"]["c_cr"]
            .as_f64()
            .map(|v| (v * 1e3).round()),
        Some(12993.0)
    );
    assert!(json["steady_state"].is_null());
    assert_eq!(json["notes"], serde_json::json!([]));
    assert_eq!(eq["modal_basis"], "normal");
    assert_eq!(
        eq["parts"],
        serde_json::json!({"gyroscopic": false, "circulatory": false, "non_proportional_damping": false})
    );
    // A model without init: free_response is null.
    let json = json_of("wing_pod.vib");
    assert!(json["free_response"].is_null());
}

#[test]
fn analyze_json_has_exactly_the_top_level_keys_of_spec_4_1() {
    for name in ["damped_bolt.vib", "wing_pod.vib", "double_pendulum.vib"] {
        assert_eq!(keys(&json_of(name)), TOP_KEYS, "{name}");
    }
}
