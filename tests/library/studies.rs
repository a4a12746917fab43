//! `vib map` and `vib sample` through the library, against slower obvious
//! methods and closed forms: every grid label of the three example maps
//! equals the label `analyze` gives the re-checked, re-derived model at
//! that point (its equilibrium nearest the map's); the damped Ziegler
//! pendulum's flutter boundary is P = 41/28·k/l + c²/(2ml³) (derived from
//! the linearised M, C, K with numpy: Hurwitz's a1 a2 a3 = a0 a3² + a1² a4
//! solved by brentq agrees to 1e-12 for c = 1e-4…0.5 and other m, l, k);
//! the Jeffcott rotor's boundary is W = ω_n(1 + c/c_i); and the sample
//! quantiles of ω_n = √(k/m) under k ~ normal match the exact quantiles
//! √((μ + σ z_p)/m) within four standard errors of a sample quantile.

use crate::common::{example_model, example_source};
use vib::analysis::Stability;
use vib::analysis::analyze;
use vib::analysis::map::{StabilityMap, map};
use vib::analysis::sample::{Distribution, DistributionKind, SampleRequest, sample, summarise};
use vib::analysis::study::PointLabel;
use vib::analysis::sweep::SweepParameter;
use vib::model::{check_source, parse_override};

pub(crate) fn axis(name: &str, start: f64, stop: f64, step: f64) -> SweepParameter {
    let count = ((stop - start) / step + 1e-9).floor() as usize;
    SweepParameter {
        name: name.to_string(),
        values: (0..=count).map(|i| start + i as f64 * step).collect(),
        unit: None,
        text: format!("{name}={start}:{stop}:{step}"),
    }
}

/// The label `analyze` gives at one grid point: the model re-checked with
/// both values (declared units), re-derived, and its equilibrium nearest
/// the map's followed position classified.
fn analyze_label(file: &str, map: &StabilityMap, i: usize, j: usize) -> PointLabel {
    let [a, b] = &map.axes;
    let overrides = [
        parse_override(&format!("{}={}", a.name, a.declared(a.values[i]))).unwrap(),
        parse_override(&format!("{}={}", b.name, b.declared(b.values[j]))).unwrap(),
    ];
    let model = check_source(&example_source(file), &overrides).unwrap();
    let analysis = analyze(&model, &[]).unwrap();
    let Some(position) = map.positions[i][j].as_ref() else {
        return PointLabel::NoEquilibrium;
    };
    analysis
        .equilibria
        .iter()
        .min_by(|x, y| {
            let d = |e: &vib::analysis::Equilibrium| {
                e.values
                    .iter()
                    .zip(position)
                    .map(|(p, q)| (p - q).powi(2))
                    .sum::<f64>()
            };
            d(x).total_cmp(&d(y))
        })
        .map_or(PointLabel::NoEquilibrium, |e| {
            PointLabel::Stability(e.stability)
        })
}

fn assert_labels_agree(file: &str, a: SweepParameter, b: SweepParameter) -> StabilityMap {
    let model = example_model(file, &[]);
    assert_labels_agree_at(file, a, b, &vec![0.0; model.coords.len()])
}

/// As [`assert_labels_agree`], for the branch nearest `at` (SI).
pub(crate) fn assert_labels_agree_at(
    file: &str,
    a: SweepParameter,
    b: SweepParameter,
    at: &[f64],
) -> StabilityMap {
    let model = example_model(file, &[]);
    let result = map(&model, &a, &b, at).unwrap();
    for i in 0..result.axes[0].values.len() {
        for j in 0..result.axes[1].values.len() {
            let direct = analyze_label(file, &result, i, j);
            assert_eq!(
                result.labels[i][j], direct,
                "{file}: label at ({i}, {j}) differs from analyze"
            );
        }
    }
    result
}

#[test]
fn ziegler_map_labels_agree_with_analyze_at_every_grid_point() {
    let result = assert_labels_agree(
        "ziegler_damped.vib",
        axis("P", 0.0, 3.0, 0.25),
        axis("c", 0.0, 0.5, 0.1),
    );
    let present: Vec<&str> = result.areas.iter().map(|(l, _)| l.label()).collect();
    assert_eq!(
        present,
        ["asymptotically_stable", "stable", "unstable_flutter"]
    );
}

#[test]
fn jeffcott_map_labels_agree_with_analyze_at_every_grid_point() {
    assert_labels_agree(
        "jeffcott_rotor.vib",
        axis("W", 0.0, 40.0, 2.5),
        axis("ci", 0.25, 2.5, 0.25),
    );
}

#[test]
fn cart_pendulum_map_labels_agree_with_analyze_at_every_grid_point() {
    let result = assert_labels_agree(
        "cart_pendulum_pd.vib",
        axis("kp", 0.0, 4.0, 0.4),
        axis("kd", 0.0, 1.0, 0.1),
    );
    assert!(
        result
            .areas
            .iter()
            .any(|(l, _)| *l == PointLabel::Stability(Stability::UnstableFlutter))
    );
    assert!(
        result
            .areas
            .iter()
            .any(|(l, _)| *l == PointLabel::Stability(Stability::UnstableDivergent))
    );
}

#[test]
fn ziegler_flutter_boundary_is_41_28_k_over_l_plus_c_squared_over_2ml3() {
    let model = example_model("ziegler_damped.vib", &["m=1.5", "l=0.8", "k=2"]);
    let (m, l, k): (f64, f64, f64) = (1.5, 0.8, 2.0);
    let result = map(
        &model,
        &axis("P", 0.0, 8.0, 0.25),
        &axis("c", 0.0, 1.0, 0.05),
        &[0.0, 0.0],
    )
    .unwrap();
    let flutter = PointLabel::Stability(Stability::UnstableFlutter);
    let stable = PointLabel::Stability(Stability::AsymptoticallyStable);
    let curves: Vec<_> = result
        .boundaries
        .iter()
        .filter(|b| b.from == stable && b.to == flutter)
        .collect();
    assert!(!curves.is_empty(), "no flutter boundary");
    let mut checked = 0;
    for curve in curves {
        assert!(
            curve
                .condition
                .as_deref()
                .is_some_and(|c| c.contains("Hurwitz")),
            "{:?}",
            curve.condition
        );
        for &[p, c] in &curve.points {
            let exact = 41.0 / 28.0 * k / l + c * c / (2.0 * m * l.powi(3));
            assert!(
                (p - exact).abs() <= 1e-6 * exact,
                "P = {p} at c = {c}, expected {exact}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} boundary points");
    // Ziegler's paradox: the limit 41/28·k/l differs from the undamped
    // (7/2 − √2)·k/l.
    let paradox = result
        .notes
        .iter()
        .find_map(|n| match n {
            vib::analysis::map::MapNote::Paradox(p) => Some(p.clone()),
            _ => None,
        })
        .expect("the paradox note");
    assert!((paradox.limit - 41.0 / 28.0 * k / l).abs() <= 1e-6 * paradox.limit);
    let undamped = (3.5 - 2f64.sqrt()) * k / l;
    let at_zero = paradox.at_zero.expect("the undamped boundary");
    assert!((at_zero - undamped).abs() <= 1e-9 * undamped, "{at_zero}");
}

#[test]
fn jeffcott_boundary_is_the_speed_omega_n_times_one_plus_c_over_ci() {
    let model = example_model("jeffcott_rotor.vib", &[]);
    let result = map(
        &model,
        &axis("W", 0.0, 40.0, 1.0),
        &axis("ci", 0.25, 2.5, 0.125),
        &[0.0, 0.0],
    )
    .unwrap();
    assert_eq!(result.boundaries.len(), 1, "{:?}", result.boundaries);
    for &[w, ci] in &result.boundaries[0].points {
        let exact = 10.0 * (1.0 + 0.5 / ci);
        assert!((w - exact).abs() <= 1e-9 * exact, "W = {w} at ci = {ci}");
    }
}

/// The standard normal quantile (Acklam's rational approximation, good to
/// 1.2e-9, far below the sampling error it is compared with).
fn normal_quantile(p: f64) -> f64 {
    let a = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.383_577_518_672_69e2,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    let b = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    let c = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549_671_010_337_62,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    let d = [
        7.784695709041462e-03,
        3.224671290700398e-01,
        2.445134137142996e+00,
        3.754408661907416e+00,
    ];
    let tail = |q: f64| {
        (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
            / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0)
    }
}

#[test]
fn sample_quantiles_of_sqrt_k_over_m_match_the_exact_ones() {
    let model = example_model("damped_bolt.vib", &[]);
    let m = model.params.iter().find(|p| p.name == "m").unwrap().value;
    let k_param = model.params.iter().find(|p| p.name == "k").unwrap();
    let (mean, sd) = (
        k_param.value / k_param.unit_scale,
        0.1 * k_param.value / k_param.unit_scale,
    );
    let distributions = [Distribution {
        name: "k".to_string(),
        kind: DistributionKind::Normal { mean, sd },
    }];
    let n = 20_000u64;
    let run = sample(
        &model,
        &SampleRequest {
            distributions: &distributions,
            n,
            seed: 7,
            shard: None,
            at: &[0.0],
        },
    )
    .unwrap();
    let summary = summarise(&run);
    let omega = summary.modes[0].omega_n.unwrap();
    let scale = k_param.unit_scale;
    for (p, estimate) in [(0.05, omega.q05), (0.5, omega.q50), (0.95, omega.q95)] {
        let z = normal_quantile(p);
        let k_p = (mean + sd * z) * scale;
        let exact = (k_p / m).sqrt();
        // sd of a sample quantile: √(p(1−p)/n) / f(k_p), carried through
        // ω = √(k/m): dω/dk = 1/(2√(k m)).
        let density = (-z * z / 2.0).exp() / ((2.0 * std::f64::consts::PI).sqrt() * sd * scale);
        let k_error = (p * (1.0 - p) / n as f64).sqrt() / density;
        let error = k_error / (2.0 * (k_p * m).sqrt());
        assert!(
            (estimate - exact).abs() <= 4.0 * error,
            "q{p}: {estimate} against {exact} ± {error}"
        );
    }
    // The probability of a label: all stable, its Wilson interval closed at 1.
    assert_eq!(summary.labels.len(), 1);
    assert_eq!(summary.labels[0].p, 1.0);
    assert_eq!(summary.labels[0].ci[1], 1.0);
}
