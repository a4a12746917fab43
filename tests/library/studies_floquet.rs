//! `vib map` of periodic models (§3.7 labels, §3.10 boundaries) against
//! independent computations: every grid label equals the one `analyze`
//! gives the re-checked, re-derived model there; the labels of Mathieu's
//! equation equal those of a direct monodromy (classical RK4, 4000 steps,
//! written here) wherever |tr Φ(T)| is not within 1e-6 of 2; the Strutt
//! boundaries lie on Mathieu's characteristic values a_n(q), b_n(q) to
//! 1e-8 (computed here as eigenvalues of the Fourier matrices of DLMF
//! 28.4, truncated at 40 harmonics, which agree with
//! scipy.special.mathieu_a/mathieu_b to their 1e-6 accuracy and with each
//! other to 1e-13); the damped boundaries satisfy |tr Φ| = 1 + det Φ by
//! the direct monodromy to 1e-7; Kapitza's inverted pendulum is stable
//! above w = √(−4g/(l·a_0(2a/l))) to 1e-8 relative.

use crate::common::example_model;
use crate::studies::{assert_labels_agree_at, axis};
use vib::analysis::Stability;
use vib::analysis::map::{StabilityMap, map};
use vib::analysis::study::PointLabel;

/// The lowest eigenvalues of the symmetric tridiagonal matrix with
/// `diagonal` and `off` (off[k] between k and k + 1), ascending.
fn tridiagonal_eigenvalues(diagonal: &[f64], off: &[f64]) -> Vec<f64> {
    let n = diagonal.len();
    let matrix = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            diagonal[i]
        } else if i + 1 == j {
            off[i]
        } else if j + 1 == i {
            off[j]
        } else {
            0.0
        }
    });
    let mut values: Vec<f64> = matrix
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    values.sort_by(f64::total_cmp);
    values
}

/// a_0, a_1, a_2, a_3 and b_1, b_2, b_3, b_4 of y'' + (a − 2q cos 2t) y = 0.
fn characteristic_values(q: f64) -> Vec<f64> {
    const N: usize = 40;
    let off = vec![q; N - 1];
    let mut even_cos_off = off.clone();
    even_cos_off[0] = std::f64::consts::SQRT_2 * q;
    let even_cos: Vec<f64> = (0..N).map(|k| 4.0 * (k * k) as f64).collect();
    let even_sin: Vec<f64> = (1..=N).map(|k| 4.0 * (k * k) as f64).collect();
    let odd = |sign: f64| -> Vec<f64> {
        let mut d: Vec<f64> = (0..N).map(|k| ((2 * k + 1) * (2 * k + 1)) as f64).collect();
        d[0] += sign * q;
        d
    };
    let a_even = tridiagonal_eigenvalues(&even_cos, &even_cos_off);
    let b_even = tridiagonal_eigenvalues(&even_sin, &off);
    let a_odd = tridiagonal_eigenvalues(&odd(1.0), &off);
    let b_odd = tridiagonal_eigenvalues(&odd(-1.0), &off);
    vec![
        a_even[0], a_odd[0], a_even[1], a_odd[1], b_odd[0], b_even[0], b_odd[1], b_even[1],
    ]
}

/// Φ(T) of x'' + c x' + (d + ε cos(wt)) x = 0 (m = 1) by classical
/// RK4 over one period with `steps` steps: (tr Φ, det Φ).
fn direct_monodromy(d: f64, eps: f64, c: f64, w: f64, steps: usize) -> (f64, f64) {
    let period = std::f64::consts::TAU / w;
    let h = period / steps as f64;
    let f = |t: f64, y: [f64; 2]| [y[1], -(d + eps * (w * t).cos()) * y[0] - c * y[1]];
    let mut columns = [[1.0, 0.0], [0.0, 1.0]];
    for column in &mut columns {
        let mut y = *column;
        for k in 0..steps {
            let t = k as f64 * h;
            let k1 = f(t, y);
            let k2 = f(
                t + h / 2.0,
                [y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]],
            );
            let k3 = f(
                t + h / 2.0,
                [y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]],
            );
            let k4 = f(t + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
            for i in 0..2 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        *column = y;
    }
    let [[a, c_], [b, d_]] = columns;
    (a + d_, a * d_ - b * c_)
}

fn mathieu_map(file: &str, d: (f64, f64, f64), eps: (f64, f64, f64)) -> StabilityMap {
    let model = example_model(file, &[]);
    map(
        &model,
        &axis("d", d.0, d.1, d.2),
        &axis("eps", eps.0, eps.1, eps.2),
        &[0.0],
    )
    .unwrap()
}

#[test]
fn mathieu_map_labels_agree_with_analyze_and_with_a_direct_monodromy() {
    let result = assert_labels_agree_at(
        "mathieu.vib",
        axis("d", -1.5, 6.5, 0.5),
        axis("eps", 0.0, 4.0, 0.5),
        &[0.0],
    );
    let parametric = PointLabel::Stability(Stability::UnstableParametric);
    let stable = PointLabel::Stability(Stability::Stable);
    let mut checked = 0;
    for (i, &d) in result.axes[0].values.iter().enumerate() {
        for (j, &eps) in result.axes[1].values.iter().enumerate() {
            let (trace, _) = direct_monodromy(d, eps, 0.0, 2.0, 4000);
            let label = result.labels[i][j];
            if trace.abs() > 2.0 + 1e-6 {
                assert_eq!(label, parametric, "d = {d}, eps = {eps}: tr Φ = {trace}");
                assert!(result.resonances[i][j].is_some());
                checked += 1;
            } else if trace.abs() < 2.0 - 1e-6 {
                assert_eq!(label, stable, "d = {d}, eps = {eps}: tr Φ = {trace}");
                checked += 1;
            }
        }
    }
    assert!(checked > 140, "{checked} labels checked");
    let present: Vec<&str> = result.areas.iter().map(|(l, _)| l.label()).collect();
    assert!(present.contains(&"stable") && present.contains(&"unstable_parametric"));
    // No "left out" note: the t-terms are in the labels.
    assert!(result.notes.is_empty(), "{:?}", result.notes);
}

#[test]
fn strutt_boundaries_lie_on_the_characteristic_values() {
    // x'' + (d + eps cos 2t) x = 0 is Mathieu's with a = d, q = −eps/2;
    // the curves of −q are those of q (a_2n, b_2n kept, a_2n+1 ↔ b_2n+1).
    let result = mathieu_map("mathieu.vib", (-1.5, 6.5, 0.25), (0.0, 4.0, 0.25));
    let mut hit = [0usize; 8];
    let mut points = 0;
    for boundary in &result.boundaries {
        assert_eq!(boundary.condition.as_deref(), Some("|tr Φ(T)| = 2"));
        assert!(boundary.resonance.is_some());
        for &[d, eps] in &boundary.points {
            let values = characteristic_values(eps / 2.0);
            let (n, distance) = values
                .iter()
                .map(|v| (v - d).abs())
                .enumerate()
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            // The tongues' tips at eps = 0 are double roots, grid nodes.
            if eps > 0.0 {
                assert!(
                    distance <= 1e-8,
                    "(d, eps) = ({d}, {eps}) is {distance:e} from curve {n}"
                );
            }
            hit[n] += 1;
            points += 1;
        }
    }
    // a_0, a_1, a_2, b_1, b_2 reach into the grid (a_3, b_3 start at d = 9).
    for n in [0, 1, 2, 4, 5] {
        assert!(hit[n] > 5, "curve {n} has {} points: {hit:?}", hit[n]);
    }
    assert!(points > 80, "{points} points");
}

#[test]
fn damped_mathieu_boundaries_satisfy_the_general_floquet_condition() {
    let result = assert_labels_agree_at(
        "damped_mathieu.vib",
        axis("d", -1.0, 6.0, 0.5),
        axis("eps", 0.0, 4.0, 0.5),
        &[0.0],
    );
    let present: Vec<&str> = result.areas.iter().map(|(l, _)| l.label()).collect();
    assert!(present.contains(&"asymptotically_stable"));
    assert!(present.contains(&"unstable_parametric"));
    let mut checked = 0;
    for boundary in &result.boundaries {
        assert_eq!(
            boundary.condition.as_deref(),
            Some("|tr Φ(T)| = 1 + det Φ(T)")
        );
        for &[d, eps] in &boundary.points {
            let (trace, det) = direct_monodromy(d, eps, 0.3, 2.0, 4000);
            assert!(
                (trace.abs() - 1.0 - det).abs() < 1e-7,
                "(d, eps) = ({d}, {eps}): |tr| − 1 − det = {:e}",
                trace.abs() - 1.0 - det
            );
            checked += 1;
        }
    }
    assert!(checked > 20);
}

#[test]
fn kapitza_inverted_position_is_stable_above_the_mathieu_threshold() {
    let model = example_model("kapitza.vib", &[]);
    let (g, l) = (9.81, 0.2);
    let result = map(
        &model,
        &axis("w", 100.0, 400.0, 25.0),
        &axis("a", 0.5, 2.0, 0.25),
        &[std::f64::consts::PI],
    )
    .unwrap();
    assert_labels_agree_at(
        "kapitza.vib",
        axis("w", 100.0, 400.0, 50.0),
        axis("a", 0.5, 2.0, 0.5),
        &[std::f64::consts::PI],
    );
    assert_eq!(result.boundaries.len(), 1);
    let boundary = &result.boundaries[0];
    assert_eq!(boundary.from, PointLabel::Stability(Stability::Stable));
    assert_eq!(
        boundary.to,
        PointLabel::Stability(Stability::UnstableParametric)
    );
    assert!(boundary.points.len() > 8);
    for &[w, a] in &boundary.points {
        // θ = π + φ: φ'' + (−4g/(l w²) + (4a/l) cos 2τ) φ = 0 in τ = wt/2,
        // stable from a_0(2a/l) upwards.
        let a0 = characteristic_values(2.0 * a / l)[0];
        let threshold = (-4.0 * g / (l * a0)).sqrt();
        assert!(
            (w - threshold).abs() <= 1e-8 * threshold,
            "a = {a}: w = {w}, threshold {threshold}"
        );
        // First order: a²w² = 2gl, within the next order's 7q²/64 (q = 2a/l).
        let q = 2.0 * a / l;
        assert!(((a * w).powi(2) / (2.0 * g * l) - 1.0).abs() < 7.0 * q * q / 64.0 + 1e-3);
    }
    // The hanging position stays stable over the whole grid.
    let hanging = map(
        &model,
        &axis("w", 100.0, 400.0, 100.0),
        &axis("a", 0.5, 2.0, 0.5),
        &[0.0],
    )
    .unwrap();
    assert!(hanging.labels.iter().flatten().all(|l| l.is_stable()));
}
