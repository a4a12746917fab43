//! The whole linearisation (spec §3.2, §3.3, §3.5) on the examples of
//! gyroscopic, circulatory and non-proportionally damped systems, each
//! checked against its closed form or an independent computation made here
//! (characteristic polynomials, a hand-written RK4 of the linear equations).

use crate::common::{example_model, value};

use vib::analysis::driver::Equilibrium;
use vib::analysis::{Analysis, Stability, analyze};

fn analysis(name: &str, overrides: &[&str]) -> Analysis {
    let model = example_model(name, overrides);
    analyze(&model, &[]).unwrap_or_else(|e| panic!("{name} {overrides:?}: {e}"))
}

fn only(analysis: &Analysis) -> &Equilibrium {
    assert_eq!(analysis.equilibria.len(), 1, "{:?}", analysis.equilibria);
    &analysis.equilibria[0]
}

fn omegas(e: &Equilibrium) -> Vec<f64> {
    e.modes
        .iter()
        .map(|m| m.omega_n.unwrap_or(f64::NAN))
        .collect()
}

fn close(a: f64, b: f64, relative: f64) -> bool {
    (a - b).abs() <= relative * b.abs().max(1e-300)
}

fn has_note(analysis: &Analysis, words: &[&str]) -> bool {
    analysis
        .notes
        .iter()
        .any(|n| words.iter().all(|w| n.contains(w)))
}

#[test]
fn rotating_frame_frequencies_are_root_k_over_m_plus_minus_w() {
    let model = example_model("rotating_frame.vib", &[]);
    let root = (value(&model, "k") / value(&model, "m")).sqrt();
    for w in [0.5, 2.0, 4.9, 5.1, 8.0, 20.0] {
        let a = analysis("rotating_frame.vib", &[&format!("W={w}")]);
        let e = only(&a);
        assert!(e.parts.gyroscopic && !e.parts.circulatory, "W = {w}");
        let mut expected = [(root - w).abs(), root + w];
        expected.sort_by(f64::total_cmp);
        let found = omegas(e);
        assert_eq!(found.len(), 2, "W = {w}");
        for (f, x) in found.iter().zip(expected) {
            assert!(close(*f, x, 1e-9), "W = {w}: {found:?} vs {expected:?}");
        }
        assert_eq!(e.stability, Stability::Stable, "W = {w}");
        // Above √(k/m) the stiffness k − m W² is negative: held gyroscopically.
        assert_eq!(
            has_note(&a, &["gyroscopic stabilisation"]),
            w > root,
            "W = {w}"
        );
        assert!(e.modes.iter().all(|m| m.zeta == Some(0.0)));
    }
    // At W = √(k/m) exactly, K = 0: a double zero eigenvalue, undetermined.
    let a = analysis("rotating_frame.vib", &["W=5"]);
    assert_eq!(only(&a).stability, Stability::Undetermined);
}

#[test]
fn sleeping_top_is_stable_above_the_critical_spin() {
    let model = example_model("sleeping_top.vib", &[]);
    let (a, c, m, g, l) = (
        value(&model, "A"),
        value(&model, "C"),
        value(&model, "m"),
        value(&model, "g"),
        value(&model, "l"),
    );
    let critical = 2.0 * (a * m * g * l).sqrt() / c;
    assert!((critical - 31.321).abs() < 1e-3);
    for factor in [0.5, 0.95, 1.05, 2.0] {
        let spin = factor * critical;
        let result = analysis("sleeping_top.vib", &[&format!("Ω={spin}")]);
        let e = only(&result);
        if factor < 1.0 {
            assert_eq!(e.stability, Stability::UnstableFlutter, "Ω = {spin}");
        } else {
            assert_eq!(e.stability, Stability::Stable, "Ω = {spin}");
            // A ω² − C Ω ω + m g l = 0 (upright top, small tilt).
            let disc = (c * spin).powi(2) - 4.0 * a * m * g * l;
            let slow = (c * spin - disc.sqrt()) / (2.0 * a);
            let fast = (c * spin + disc.sqrt()) / (2.0 * a);
            let found = omegas(e);
            assert!(close(found[0], slow, 1e-9) && close(found[1], fast, 1e-9));
            assert!(has_note(&result, &["gyroscopic stabilisation"]));
        }
    }
}

#[test]
fn jeffcott_rotor_whirls_above_omega_n_times_one_plus_c_over_ci() {
    let model = example_model("jeffcott_rotor.vib", &[]);
    let omega_n = (value(&model, "k") / value(&model, "m")).sqrt();
    let threshold = omega_n * (1.0 + value(&model, "c") / value(&model, "ci"));
    let below = analysis("jeffcott_rotor.vib", &[&format!("W={}", threshold * 0.99)]);
    let e = only(&below);
    assert!(e.parts.gyroscopic && e.parts.circulatory);
    assert_eq!(e.stability, Stability::AsymptoticallyStable);
    let above = analysis("jeffcott_rotor.vib", &[&format!("W={}", threshold * 1.01)]);
    assert_eq!(only(&above).stability, Stability::UnstableFlutter);
    // At the threshold one eigenvalue crosses the imaginary axis: its real
    // part, interpolated between ±0.1 %, vanishes there.
    let growth = |w: f64| {
        let a = analysis("jeffcott_rotor.vib", &[&format!("W={w}")]);
        only(&a)
            .eigenvalues
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (lo, hi) = (threshold * 0.999, threshold * 1.001);
    let (g_lo, g_hi) = (growth(lo), growth(hi));
    assert!(g_lo < 0.0 && g_hi > 0.0);
    let crossing = lo - g_lo * (hi - lo) / (g_hi - g_lo);
    assert!(
        close(crossing, threshold, 1e-6),
        "{crossing} vs {threshold}"
    );
}

#[test]
fn ziegler_pendulum_flutters_at_the_classic_load_and_diverges_above() {
    // det(K − s M) = 2 s² + (2P − 7) s + 1 with M = [[3, 1], [1, 1]],
    // K = [[2 − P, P − 1], [−1, 1]] (m = l = k = 1): flutter where the
    // discriminant (2P − 7)² − 8 is negative.
    let low = 3.5 - 2f64.sqrt();
    let high = 3.5 + 2f64.sqrt();
    for p in [0.0f64, 1.0, 2.0] {
        let a = analysis("ziegler.vib", &[&format!("P={p}")]);
        let e = only(&a);
        assert_eq!(e.stability, Stability::Stable, "P = {p}");
        let b = 2.0 * p - 7.0;
        let disc = (b * b - 8.0).sqrt();
        let mut expected = [((-b - disc) / 4.0).sqrt(), ((-b + disc) / 4.0).sqrt()];
        expected.sort_by(f64::total_cmp);
        let found = omegas(e);
        for (f, x) in found.iter().zip(expected) {
            assert!(close(*f, x, 1e-9), "P = {p}: {found:?} vs {expected:?}");
        }
        assert_eq!(e.parts.circulatory, p != 0.0, "P = {p}");
    }
    let just_below = analysis("ziegler.vib", &[&format!("P={}", low * 0.999)]);
    assert_eq!(only(&just_below).stability, Stability::Stable);
    let just_above = analysis("ziegler.vib", &[&format!("P={}", low * 1.001)]);
    assert_eq!(only(&just_above).stability, Stability::UnstableFlutter);
    let beyond = analysis("ziegler.vib", &[&format!("P={}", high * 1.01)]);
    assert_eq!(only(&beyond).stability, Stability::UnstableDivergent);
}

/// det(M λ² + C λ + K) for 2×2 matrices at a complex λ.
fn quadratic_det(
    m: &[Vec<f64>],
    c: &[Vec<f64>],
    k: &[Vec<f64>],
    lambda: num_complex::Complex64,
) -> num_complex::Complex64 {
    let entry = |i: usize, j: usize| lambda * lambda * m[i][j] + lambda * c[i][j] + k[i][j];
    entry(0, 0) * entry(1, 1) - entry(0, 1) * entry(1, 0)
}

#[test]
fn quarter_car_modes_are_the_state_eigenvalues() {
    let a = analysis("quarter_car.vib", &[]);
    let e = only(&a);
    assert!(e.parts.non_proportional_damping && !e.parts.gyroscopic);
    assert_eq!(e.stability, Stability::AsymptoticallyStable);
    assert_eq!(e.eigenvalues.len(), 4);
    let scale = 250.0 * 40.0 * 64.85f64.powi(4);
    for l in &e.eigenvalues {
        let lambda = num_complex::Complex64::new(l.re, l.im);
        let det = quadratic_det(
            &e.mass_matrix,
            &e.damping_matrix,
            &e.stiffness_matrix,
            lambda,
        );
        assert!(det.norm() <= 1e-9 * scale, "λ = {lambda}: det = {det}");
    }
    // Each mode's ω_n and ζ give back one eigenvalue pair exactly.
    assert_eq!(e.modes.len(), 2);
    for mode in &e.modes {
        let (omega, zeta) = (mode.omega_n.unwrap(), mode.zeta.unwrap());
        let lambda = num_complex::Complex64::new(-zeta * omega, omega * (1.0 - zeta * zeta).sqrt());
        assert!(
            e.eigenvalues
                .iter()
                .any(|l| (num_complex::Complex64::new(l.re, l.im) - lambda).norm() <= 1e-9 * omega),
            "{lambda}"
        );
        assert!(close(mode.omega_d.unwrap(), lambda.im, 1e-12));
        assert!(mode.phase.is_some() && mode.omega_sq.is_none());
    }
    // Known values (numpy.linalg.eig of the state matrix): ζ = 0.330149, 0.295668.
    assert!(close(e.modes[0].zeta.unwrap(), 0.33014882, 1e-6));
    assert!(close(e.modes[1].zeta.unwrap(), 0.29566784, 1e-6));
}

/// Evaluates the sums of `A*exp(r*t)*sin(w*t + p)`, `A*sin(w*t + p)` and
/// `a*exp(r*t)` terms that the modal free response prints.
fn evaluate_modal(expression: &str, t: f64) -> f64 {
    let mut total = 0.0;
    // Split on the operators between terms (with spaces around them, outside
    // parentheses).
    let mut depth = 0;
    let mut terms = Vec::new();
    let mut current = String::new();
    let chars: Vec<char> = expression.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let ch = chars[i];
        if ch == '(' {
            depth += 1;
        } else if ch == ')' {
            depth -= 1;
        }
        if depth == 0
            && ch == ' '
            && i + 2 < chars.len()
            && (chars[i + 1] == '+' || chars[i + 1] == '-')
        {
            terms.push(current.clone());
            current = chars[i + 1].to_string();
            i += 3;
            continue;
        }
        current.push(ch);
        i += 1;
    }
    terms.push(current);
    for term in terms {
        let (negative, body) = match term.strip_prefix('-') {
            Some(rest) => (true, rest.to_string()),
            None => (false, term.trim_start_matches('+').to_string()),
        };
        let mut product = 1.0;
        for factor in split_factors(&body) {
            product *= evaluate_factor(&factor, t);
        }
        total += if negative { -product } else { product };
    }
    total
}

fn split_factors(body: &str) -> Vec<String> {
    let mut depth = 0;
    let mut out = Vec::new();
    let mut current = String::new();
    for ch in body.chars() {
        match ch {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ => {}
        }
        if ch == '*' && depth == 0 {
            out.push(std::mem::take(&mut current));
        } else {
            current.push(ch);
        }
    }
    out.push(current);
    out
}

/// `number`, `t`, `exp(r*t)`, `sin(w*t + p)`.
fn evaluate_factor(factor: &str, t: f64) -> f64 {
    let linear = |inside: &str| -> f64 {
        // `w*t + p`, `w*t - p`, `w*t`, `t`, `-r*t`
        let (rate_part, offset) = match inside.split_once(" + ") {
            Some((a, b)) => (a, b.parse::<f64>().unwrap()),
            None => match inside.split_once(" - ") {
                Some((a, b)) => (a, -b.parse::<f64>().unwrap()),
                None => (inside, 0.0),
            },
        };
        let rate = match rate_part.strip_suffix("*t") {
            Some(r) => r.parse::<f64>().unwrap(),
            None if rate_part == "t" => 1.0,
            None if rate_part == "-t" => -1.0,
            None => panic!("not linear in t: {rate_part}"),
        };
        rate * t + offset
    };
    if let Some(inside) = factor
        .strip_prefix("exp(")
        .and_then(|f| f.strip_suffix(')'))
    {
        linear(inside).exp()
    } else if let Some(inside) = factor
        .strip_prefix("sin(")
        .and_then(|f| f.strip_suffix(')'))
    {
        linear(inside).sin()
    } else if factor == "t" {
        t
    } else {
        factor
            .parse::<f64>()
            .unwrap_or_else(|_| panic!("factor {factor}"))
    }
}

/// RK4 of M q'' + C q' + K q = 0 for two coordinates (an independent check).
fn rk4_linear(e: &Equilibrium, q0: [f64; 2], t_end: f64) -> [f64; 2] {
    let m = &e.mass_matrix;
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let inverse = [
        [m[1][1] / det, -m[0][1] / det],
        [-m[1][0] / det, m[0][0] / det],
    ];
    let rate = |y: [f64; 4]| -> [f64; 4] {
        let force: [f64; 2] = std::array::from_fn(|i| {
            -(0..2)
                .map(|j| e.damping_matrix[i][j] * y[2 + j] + e.stiffness_matrix[i][j] * y[j])
                .sum::<f64>()
        });
        let acceleration = [
            inverse[0][0] * force[0] + inverse[0][1] * force[1],
            inverse[1][0] * force[0] + inverse[1][1] * force[1],
        ];
        [y[2], y[3], acceleration[0], acceleration[1]]
    };
    let steps = 20_000;
    let h = t_end / steps as f64;
    let mut y = [q0[0], q0[1], 0.0, 0.0];
    let add = |a: [f64; 4], b: [f64; 4], s: f64| {
        [
            a[0] + s * b[0],
            a[1] + s * b[1],
            a[2] + s * b[2],
            a[3] + s * b[3],
        ]
    };
    for _ in 0..steps {
        let k1 = rate(y);
        let k2 = rate(add(y, k1, h / 2.0));
        let k3 = rate(add(y, k2, h / 2.0));
        let k4 = rate(add(y, k3, h));
        for i in 0..4 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    [y[0], y[1]]
}

#[test]
fn modal_free_response_matches_an_independent_integration() {
    for (name, start) in [
        ("quarter_car.vib", [0.05, 0.0]),
        ("rotating_frame.vib", [0.01, 0.0]),
        // Classical: each normal mode's own closed form.
        ("two_mass_chain.vib", [0.01, 0.0]),
        ("jeffcott_rotor.vib", [0.01, 0.0]),
    ] {
        let a = analysis(name, &[]);
        let Some(free) = &a.free_response else {
            panic!("{name}: no free response");
        };
        let e = &a.equilibria[free.equilibrium];
        assert_eq!(free.expressions.len(), 2);
        for t_end in [0.1, 0.5, 1.3] {
            let expected = rk4_linear(e, start, t_end);
            for (j, (coordinate, expression)) in free.expressions.iter().enumerate() {
                let got = evaluate_modal(expression, t_end);
                // Six significant digits in the printed numbers: ω rounded by
                // up to 5e-6 relative shifts the phase by 5e-6·ω·t.
                assert!(
                    (got - expected[j]).abs() <= 1e-4 * start[0].abs(),
                    "{name} {coordinate}({t_end}) = {got} vs {}: {expression}",
                    expected[j]
                );
            }
        }
    }
}

#[test]
fn equal_frequencies_take_the_basis_that_diagonalises_c() {
    let a = analysis("equal_frequencies.vib", &[]);
    let e = only(&a);
    assert!(!e.parts.non_proportional_damping);
    let zetas: Vec<f64> = e.modes.iter().map(|m| m.zeta.unwrap()).collect();
    // c/(2√(km)) = 2/(2·10) along x, nothing along y.
    let mut sorted = zetas.clone();
    sorted.sort_by(f64::total_cmp);
    assert!(
        sorted[0].abs() < 1e-12 && close(sorted[1], 0.1, 1e-12),
        "{zetas:?}"
    );
    assert_eq!(e.stability, Stability::Stable);
}

#[test]
fn free_free_chain_has_a_rigid_body_mode_and_is_undetermined() {
    let a = analysis("free_chain.vib", &[]);
    let e = only(&a);
    assert_eq!(e.stability, Stability::Undetermined);
    let zeros = e
        .eigenvalues
        .iter()
        .filter(|l| l.re == 0.0 && l.im == 0.0)
        .count();
    assert_eq!(zeros, 2);
    assert_eq!(e.modes[0].omega_sq, Some(0.0));
    let expected = 100.0 * (1.0 / 1.0 + 1.0 / 2.0);
    assert!(close(e.modes[1].omega_sq.unwrap(), expected, 1e-12));
    assert!(has_note(&a, &["not isolated"]));
}

#[test]
fn spherical_pendulum_lowest_point_is_undetermined_with_a_note() {
    let a = analysis("spherical_pendulum.vib", &[]);
    let e = &a.equilibria[0];
    assert_eq!(e.values[0], 0.0);
    assert_eq!(e.stability, Stability::Undetermined);
    assert_eq!(e.singular_coordinates, vec!["φ".to_string()]);
    assert!(has_note(&a, &["singular", "φ"]));
}

#[test]
fn pivot_driven_pendulum_is_judged_by_its_multipliers() {
    // Kept out of examples/ (examples/kapitza.vib is its fast-drive sibling).
    // Y = 1 cm, w = 50 rad/s, l = 0.5 m: a slow drive, the inverted position
    // falls; the hanging one oscillates at about √(g/l + Y²w²/(2l²)) =
    // 4.4855 rad/s (Kapitza's averaged stiffness; first order in Y/l).
    let model = vib::model::check_source(include_str!("pivot_pendulum.vib"), &[])
        .expect("the pivot pendulum checks");
    let a = analyze(&model, &[]).expect("analyses");
    assert!(!has_note(&a, &["depend on t"]), "{:?}", a.notes);
    let lowest = a
        .equilibria
        .iter()
        .find(|e| e.values[0] == 0.0)
        .expect("the hanging position");
    assert_eq!(lowest.stability, Stability::Stable);
    let floquet = lowest.floquet.as_ref().expect("periodic");
    let averaged = (9.81f64 / 0.5 + 0.01f64.powi(2) * 2500.0 / (2.0 * 0.25)).sqrt();
    let omega = floquet.characteristic_exponents[0].im.abs();
    assert!(close(omega, averaged, 5e-3), "{omega} vs {averaged}");
    for e in a.equilibria.iter().filter(|e| e.values[0] != 0.0) {
        assert_eq!(e.stability, Stability::UnstableParametric);
    }
}

#[test]
fn parametric_spring_is_judged_by_its_multipliers() {
    // k = 4, e = 0.1, w = 3: Mathieu a = 4k/(m w²) = 1.78, |q| = 0.089, between
    // the first and second tongues: stable, oscillating near ω_n = 2 rad/s.
    let source = "param m = 1 kg\nparam k = 4 N/m\nparam e = 0.1\nparam w = 3 rad/s\ncoord x m\n\
                  kinetic 1/2*m*x'^2\npotential 1/2*k*(1 + e*cos(w*t))*x^2\n";
    let model = vib::model::check_source(source, &[]).expect("checks");
    let a = analyze(&model, &[]).expect("analyses");
    let e = only(&a);
    assert_eq!(e.stability, Stability::Stable);
    let floquet = e.floquet.as_ref().expect("periodic");
    // Im ρ is the response frequency modulo w = 3 rad/s: 2 or 3 − 2.
    let folded = floquet.characteristic_exponents[0].im.abs();
    assert!(
        close(folded, 2.0, 1e-2) || close(3.0 - folded, 2.0, 1e-2),
        "{folded}"
    );
    assert!(a.notes.is_empty(), "{:?}", a.notes);
}

#[test]
fn coulomb_friction_note_gives_the_decay_per_cycle() {
    let a = analysis("coulomb.vib", &[]);
    assert!(
        has_note(&a, &["Coulomb friction", "4F/K", "F/K"]),
        "{:?}",
        a.notes
    );
}

#[test]
fn sylvester_condition_for_two_conservative_coordinates() {
    let a = analysis("double_pendulum.vib", &[]);
    let hanging = a
        .equilibria
        .iter()
        .find(|e| e.values.iter().all(|v| *v == 0.0))
        .expect("hanging equilibrium");
    let condition = hanging.stability_condition.as_deref().expect("a condition");
    assert!(
        condition.contains(" and ") || condition == "true",
        "{condition}"
    );
}

#[test]
fn simulate_linear_integrates_the_gyroscopic_linearisation() {
    use vib::analysis::simulation::{CollectedRows, Settings, simulate};
    // Above √(k/m) = 5 rad/s: K is negative definite, the motion bounded.
    let model = example_model("rotating_frame.vib", &["W=8"]);
    let settings = Settings {
        method: vib::numeric::Method::Rk45,
        dt: None,
        rtol: 1e-10,
        atol: 1e-12,
        t_end: Some(20.0),
        every: Some(0.5),
        linear_about: Some(vec![0.0, 0.0]),
        backend: vib::symbolic::Backend::Native,
    };
    let mut run = CollectedRows::default();
    simulate(&model, &settings, &mut run).expect("simulates");
    // The integration of the linearisation follows the closed-form modal
    // response (frequencies W ∓ √(k/m) = 3 and 13 rad/s), itself checked by RK4 above.
    let a = analysis("rotating_frame.vib", &["W=8"]);
    let free = a.free_response.as_ref().expect("a free response");
    for row in &run.rows {
        let t = row[0];
        for (j, (_, expression)) in free.expressions.iter().enumerate() {
            let expected = evaluate_modal(expression, t);
            assert!(
                (row[1 + j] - expected).abs() <= 1e-6,
                "t = {t}: {} vs {expected}",
                row[1 + j]
            );
        }
        assert!(row[1].abs() <= 0.02 && row[2].abs() <= 0.02);
    }
}
