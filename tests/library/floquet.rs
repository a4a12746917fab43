//! Floquet stability of periodic models (spec §3.7) against closed forms
//! and published values.
//!
//! Mathieu's equation in the standard form y'' + (a − 2q cos 2t) y = 0 is
//! `examples/mathieu.vib` (m = 1 kg, w = 2 rad/s): a = d/m, q = −eps/(2m),
//! T = π. Its transition curves are the characteristic values a_n(q)
//! (even, and for odd n also of −q) and b_n(q); the references below are
//! SciPy's `scipy.special.mathieu_a(n, q)` / `mathieu_b(n, q)` (SciPy 1.x,
//! printed with repr):
//!
//! | q   | a_0                  | b_1                | a_1                | b_2                | a_2               |
//! |-----|----------------------|--------------------|--------------------|--------------------|-------------------|
//! | 0.2 | −0.019913296358437527 | 0.7951238680838633 | 1.1948740592044615 | 3.9966672451382044 | 4.016579152969467 |
//! | 0.5 | −0.1217655449410827  | 0.4706543549338391 | 1.4667668425160558 | 3.979189215751357  | 4.10090059556048  |
//!
//! Since a_{2n+1}(−q) = b_{2n+1}(q), the sign of q only swaps which of the
//! first tongue's edges is called a_1: the curves are the same.
//!
//! Kapitza's pendulum (`examples/kapitza.vib`, θ from the hanging
//! position, pivot a·cos(ωt)): about θ = π the linearisation is
//! φ'' + (−g/l + (aω²/l) cos ωt) φ = 0, with τ = ωt/2 Mathieu's equation
//! at A = −4g/(lω²), Q = −2a/l; the inverted pendulum is stable while
//! A > a_0(2a/l). With l = 0.2 m, a = 0.01 m, g = 9.81 m/s²:
//! a_0(0.1) = −0.00499454380053144 (SciPy), so ω_c = √(−4g/(l·a_0)) =
//! 198.1990591088775 rad/s; the first-order (Kapitza) threshold
//! a²ω² = 2gl gives 198.09088823063016 rad/s, low by 5.5e-4 relative
//! (the next term of a_0 = −q²/2 + 7q⁴/128 − …: 7q²/128 in ω, q = 0.1).

use crate::common::{example_model, example_source};
use vib::analysis::floquet::{Resonance, labels_at};
use vib::analysis::sweep::{Snapped, SweepParameter, sweep};
use vib::analysis::{Stability, analyze};
use vib::model::parse_override;

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The stability changes of a sweep of `name` over `values` with `--set`s.
fn transitions(file: &str, sets: &[&str], name: &str, values: Vec<f64>) -> Vec<(f64, String)> {
    let overrides: Vec<_> = sets
        .iter()
        .map(|s| parse_override(s).expect("override"))
        .collect();
    let parameter = SweepParameter {
        name: name.to_string(),
        values,
        unit: None,
        text: format!("{name}=…"),
    };
    let result = sweep(&example_source(file), &overrides, &parameter, &|| {}).expect("sweeps");
    result
        .transitions
        .iter()
        .map(|t| {
            let condition = match &t.snapped {
                Snapped::Exact(c) => c.clone(),
                other => format!("{other:?}"),
            };
            (t.value, condition)
        })
        .collect()
}

#[test]
fn mathieu_sweep_finds_the_characteristic_values() {
    // q = 0.5 (eps = −1): a_0, b_1, a_1, b_2, a_2.
    let expected = [
        -0.1217655449410827,
        0.4706543549338391,
        1.4667668425160558,
        3.979189215751357,
        4.10090059556048,
    ];
    let values: Vec<f64> = (0..=10).map(|i| -0.5 + 0.5 * f64::from(i)).collect();
    let found = transitions("mathieu.vib", &["eps=-1"], "d", values);
    assert_eq!(found.len(), expected.len(), "{found:?}");
    for ((value, condition), reference) in found.iter().zip(expected) {
        assert!(
            relative(*value, reference) <= 1e-8,
            "{value} vs a_n/b_n = {reference}"
        );
        assert_eq!(condition, "|tr Φ(T)| = 2");
    }
}

#[test]
fn points_either_side_of_the_first_tongues_get_their_labels() {
    // q = −0.2 (eps = 0.4), each edge ± 1e-4.
    let source = example_source("mathieu.vib");
    let label = |d: f64| {
        let overrides = [
            parse_override(&format!("d={d}")).expect("d"),
            parse_override("eps=0.4").expect("eps"),
        ];
        let labels = labels_at(&source, &overrides).expect("labels");
        assert_eq!(labels.len(), 1);
        labels[0].stability
    };
    let unstable = Stability::UnstableParametric;
    let stable = Stability::Stable;
    let edges = [
        (-0.019913296358437527, unstable, stable),
        (0.7951238680838633, stable, unstable),
        (1.1948740592044615, unstable, stable),
        (3.9966672451382044, stable, unstable),
        (4.016579152969467, unstable, stable),
    ];
    for (edge, below, above) in edges {
        assert_eq!(label(edge - 1e-4), below, "below {edge}");
        assert_eq!(label(edge + 1e-4), above, "above {edge}");
    }
}

#[test]
fn mathieu_example_is_in_the_principal_tongue() {
    let analysis = analyze(&example_model("mathieu.vib", &[]), &[]).expect("analyses");
    let e = &analysis.equilibria[0];
    let floquet = e.floquet.as_ref().expect("periodic");
    assert_eq!(e.stability, Stability::UnstableParametric);
    assert_eq!(floquet.resonance, Some(Resonance::Period2T));
    assert!((floquet.period - std::f64::consts::PI).abs() < 1e-15);
    assert!(e.modes.is_empty() && e.modal_basis.is_none());
    // Undamped: det Φ = μ1 μ2 = 1 (the symplectic pairing), to the monodromy's accuracy.
    let [m1, m2] = [floquet.multipliers[0], floquet.multipliers[1]];
    assert!((m1.re * m2.re - 1.0).abs() < 1e-10, "{m1:?} {m2:?}");
    assert!((floquet.exponent - m1.re.abs().ln() / floquet.period).abs() < 1e-15);
    assert!(analysis.notes.is_empty(), "{:?}", analysis.notes);
}

#[test]
fn damping_suppresses_the_resonance_and_sets_the_product() {
    let analysis = analyze(&example_model("damped_mathieu.vib", &[]), &[]).expect("analyses");
    let e = &analysis.equilibria[0];
    let floquet = e.floquet.as_ref().expect("periodic");
    assert_eq!(e.stability, Stability::AsymptoticallyStable);
    // Liouville: det Φ(T) = exp(−∫ c/m dt) = exp(−0.3 π).
    let expected = (-0.3 * std::f64::consts::PI).exp();
    assert!(relative(floquet.determinant, expected) < 1e-10);
    // The damped curve |tr Φ| = 1 + det Φ near a_0 (q = −0.2), by the sweep.
    // Reference: SciPy DOP853 monodromy (rtol 1e-13) of
    // x'' + 0.3 x' + (d − 0.4 cos 2t) x = 0 and brentq on the same margin.
    let found = transitions("damped_mathieu.vib", &[], "d", vec![-0.5, 0.0]);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].1, "|tr Φ(T)| = 1 + det Φ(T)");
    assert!(
        relative(found[0].0, -0.019480493894471772) <= 1e-8,
        "{}",
        found[0].0
    );
}

#[test]
fn kapitza_inverted_pendulum_flips_at_the_threshold() {
    let first_order = (2.0f64 * 9.81 * 0.2).sqrt() / 0.01;
    let inverted = |w: f64| {
        let analysis =
            analyze(&example_model("kapitza.vib", &[&format!("w={w}")]), &[]).expect("analyses");
        let e = analysis
            .equilibria
            .iter()
            .find(|e| (e.values[0] - std::f64::consts::PI).abs() < 1e-9)
            .expect("the inverted position");
        (e.stability, e.floquet.as_ref().and_then(|f| f.resonance))
    };
    // The first-order theory is good to ~5.5e-4 here: 1 % either side is decisive.
    assert_eq!(
        inverted(0.99 * first_order),
        (Stability::UnstableParametric, Some(Resonance::PeriodT))
    );
    assert_eq!(inverted(1.01 * first_order), (Stability::Stable, None));
    // The sweep puts the change on Mathieu's exact a_0 threshold.
    let found = transitions("kapitza.vib", &[], "w", vec![190.0, 200.0, 210.0]);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        relative(found[0].0, 198.1990591088775) <= 1e-8,
        "{}",
        found[0].0
    );
    assert!(relative(found[0].0, first_order) < 1e-3);
}

#[test]
fn a_forcing_on_a_pumped_spring_is_said() {
    let source = "param m = 1 kg\nparam k = 100 N/m\nparam c = 1 N*s/m\nparam e = 0.2\n\
                  param w = 20 rad/s\nparam F = 1 N\ncoord x m\nkinetic 1/2*m*x'^2\n\
                  potential 1/2*k*(1 + e*cos(w*t))*x^2\ndissipation 1/2*c*x'^2\n\
                  force x = F*cos(3*w*t)\n";
    let model = vib::model::check_source(source, &[]).expect("checks");
    let analysis = analyze(&model, &[]).expect("analyses");
    assert!(analysis.steady_state.is_none());
    assert!(analysis.equilibria[0].floquet.is_some());
    assert!(
        analysis
            .notes
            .iter()
            .any(|n| n.contains("do not vanish at equilibrium 1")),
        "{:?}",
        analysis.notes
    );
}

#[test]
fn non_periodic_time_terms_keep_the_left_out_note() {
    let source = "param m = 1 kg\nparam k = 4 N/m\nparam e = 0.1 1/s\ncoord x m\n\
                  kinetic 1/2*m*x'^2\npotential 1/2*k*(1 + e*t)*x^2\n";
    let model = vib::model::check_source(source, &[]).expect("checks");
    let analysis = analyze(&model, &[]).expect("analyses");
    assert!(analysis.equilibria[0].floquet.is_none());
    assert!(analysis.notes.iter().any(|n| n.contains("left out")));
}
