//! Tests of the equilibrium search on closed-form roots.

use std::f64::consts::PI;

use super::*;
use nalgebra::{DMatrix, DVector};

/// Runs the one-coordinate search for g and its derivative.
fn search_line(
    range: (f64, f64),
    g: impl Fn(f64) -> f64,
    dg: impl Fn(f64) -> f64,
) -> EquilibriumSearch {
    let mut residual = |q: &[f64], out: &mut [f64]| {
        out[0] = g(q[0]);
        out[0].is_finite()
    };
    let mut jacobian = |q: &[f64], out: &mut [f64]| {
        out[0] = dg(q[0]);
        out[0].is_finite()
    };
    find_equilibria(&[range], &mut residual, &mut jacobian, DEFAULT_BUDGET)
}

fn assert_points(found: &EquilibriumSearch, expected: &[Vec<f64>], tolerance: f64) {
    assert_eq!(
        found.points.len(),
        expected.len(),
        "found {:?}",
        found.points
    );
    for (point, wanted) in found.points.iter().zip(expected) {
        for (value, target) in point.iter().zip(wanted) {
            assert!(
                (value - target).abs() <= tolerance,
                "found {:?}, expected {:?}",
                found.points,
                expected
            );
        }
    }
}

#[test]
fn pendulum_has_three_equilibria_including_both_endpoints() {
    let found = search_line((-PI, PI), f64::sin, f64::cos);
    assert_points(&found, &[vec![-PI], vec![0.0], vec![PI]], 1e-15);
    assert_eq!(found.points[1][0], 0.0);
    assert!(!found.truncated && !found.not_isolated);
}

#[test]
fn softening_spring_has_three_equilibria() {
    let beta_sq = 0.25;
    let found = search_line(
        (-10.0, 10.0),
        |x| x - beta_sq * x * x * x,
        |x| 1.0 - 3.0 * beta_sq * x * x,
    );
    assert_points(&found, &[vec![-2.0], vec![0.0], vec![2.0]], 1e-14);
}

#[test]
fn double_roots_are_found_once() {
    let found = search_line((-10.0, 10.0), |x| x * x, |x| 2.0 * x);
    assert_points(&found, &[vec![0.0]], 1e-12);
    // Off the grid: (x − 0.1234)² has no sign change at all.
    let found = search_line(
        (-10.0, 10.0),
        |x| (x - 0.1234).powi(2),
        |x| 2.0 * (x - 0.1234),
    );
    assert_points(&found, &[vec![0.1234]], 1e-6);
    assert!(!found.not_isolated);
}

#[test]
fn no_restoring_force_is_one_point_not_isolated() {
    let found = search_line((-10.0, 10.0), |_| 0.0, |_| 0.0);
    assert_eq!(found.points, vec![vec![0.0]]);
    assert!(found.not_isolated);
    // Origin out of range: the nearest point of the range.
    let found = search_line((2.0, 5.0), |_| 0.0, |_| 0.0);
    assert_eq!(found.points, vec![vec![2.0]]);
    assert!(found.not_isolated);
}

#[test]
fn no_root_is_empty_and_poles_are_not_roots() {
    let found = search_line((-10.0, 10.0), |x| x * x + 1.0, |x| 2.0 * x);
    assert!(found.points.is_empty() && !found.truncated && !found.not_isolated);
    // 1/x changes sign at its pole without a root.
    let found = search_line((-1.0, 2.0), |x| 1.0 / x, |x| -1.0 / (x * x));
    assert!(found.points.is_empty(), "{:?}", found.points);
}

#[test]
fn brent_reaches_machine_precision() {
    // Root at √2 between grid points.
    let found = search_line((-10.0, 10.0), |x| x * x - 2.0, |x| 2.0 * x);
    assert_points(
        &found,
        &[vec![-(2.0f64.sqrt())], vec![2.0f64.sqrt()]],
        4.0 * f64::EPSILON,
    );
}

#[test]
fn small_budget_truncates() {
    let mut residual = |q: &[f64], out: &mut [f64]| {
        out[0] = q[0].sin();
        true
    };
    let mut jacobian = |q: &[f64], out: &mut [f64]| {
        out[0] = q[0].cos();
        true
    };
    let found = find_equilibria(&[(-PI, PI)], &mut residual, &mut jacobian, 100);
    assert!(found.truncated);
}

#[test]
fn degenerate_range_is_a_single_candidate() {
    let found = search_line((0.0, 0.0), |x| x, |_| 1.0);
    assert_eq!(found.points, vec![vec![0.0]]);
    assert!(!found.not_isolated);
    let found = search_line((1.0, 1.0), |x| x, |_| 1.0);
    assert!(found.points.is_empty());
}

proptest::proptest! {
    /// A cubic with three distinct roots in range: exactly those, sorted.
    #[test]
    fn cubic_roots_are_found(
        a in -9.0f64..-3.5,
        b in -3.0f64..3.0,
        c in 3.5f64..9.0,
        gain in 0.01f64..100.0,
    ) {
        let g = |x: f64| gain * (x - a) * (x - b) * (x - c);
        let dg = |x: f64| gain * ((x - b) * (x - c) + (x - a) * (x - c) + (x - a) * (x - b));
        let found = search_line((-10.0, 10.0), g, dg);
        proptest::prop_assert_eq!(found.points.len(), 3, "{:?}", found.points);
        for (point, root) in found.points.iter().zip([a, b, c]) {
            proptest::prop_assert!((point[0] - root).abs() <= 1e-12 * 10.0, "{:?}", found.points);
        }
    }

    /// A separable two-coordinate system: the product of the 1-D roots.
    #[test]
    fn separable_roots_are_the_product(
        a in -0.9f64..-0.1,
        b in 0.1f64..0.9,
        c in -0.9f64..0.9,
        stiffness_ratio in 0.001f64..1000.0,
    ) {
        let mut residual = |q: &[f64], out: &mut [f64]| {
            out[0] = (q[0] - a) * (q[0] - b);
            out[1] = stiffness_ratio * (q[1] - c);
            true
        };
        let mut jacobian = |q: &[f64], out: &mut [f64]| {
            out.copy_from_slice(&[2.0 * q[0] - a - b, 0.0, 0.0, stiffness_ratio]);
            true
        };
        let found = find_equilibria(&[(-1.0, 1.0), (-1.0, 1.0)], &mut residual, &mut jacobian, DEFAULT_BUDGET);
        proptest::prop_assert_eq!(found.points.len(), 2, "{:?}", found.points);
        for (point, root) in found.points.iter().zip([a, b]) {
            proptest::prop_assert!((point[0] - root).abs() <= 1e-12 && (point[1] - c).abs() <= 1e-12);
        }
    }
}

#[test]
fn double_pendulum_has_nine_equilibria() {
    let (m1, m2, l1, l2, g) = (1.0, 0.5, 1.0, 0.7, 9.81);
    let mut residual = |q: &[f64], out: &mut [f64]| {
        out[0] = (m1 + m2) * g * l1 * q[0].sin();
        out[1] = m2 * g * l2 * q[1].sin();
        true
    };
    let mut jacobian = |q: &[f64], out: &mut [f64]| {
        out.copy_from_slice(&[
            (m1 + m2) * g * l1 * q[0].cos(),
            0.0,
            0.0,
            m2 * g * l2 * q[1].cos(),
        ]);
        true
    };
    let range = (-PI, PI);
    let found = find_equilibria(
        &[range, range],
        &mut residual,
        &mut jacobian,
        DEFAULT_BUDGET,
    );
    let mut expected = Vec::new();
    for a in [-PI, 0.0, PI] {
        for b in [-PI, 0.0, PI] {
            expected.push(vec![a, b]);
        }
    }
    assert_points(&found, &expected, 1e-12);
    assert!(!found.truncated && !found.not_isolated);
}

#[test]
fn coupled_nonlinear_system() {
    // g = (x² + y² − 1, x − y): roots ±(1/√2, 1/√2).
    let mut residual = |q: &[f64], out: &mut [f64]| {
        out[0] = q[0] * q[0] + q[1] * q[1] - 1.0;
        out[1] = q[0] - q[1];
        true
    };
    let mut jacobian = |q: &[f64], out: &mut [f64]| {
        out.copy_from_slice(&[2.0 * q[0], 2.0 * q[1], 1.0, -1.0]);
        true
    };
    let found = find_equilibria(
        &[(-2.0, 2.0), (-2.0, 2.0)],
        &mut residual,
        &mut jacobian,
        DEFAULT_BUDGET,
    );
    let r = 0.5f64.sqrt();
    assert_points(&found, &[vec![-r, -r], vec![r, r]], 1e-14);
}

#[test]
fn chain_of_ten_has_only_the_origin() {
    let n = 10;
    let stiffness = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 2.0 + 0.1 * i as f64,
        1 => -1.0,
        _ => 0.0,
    });
    let mut calls = 0usize;
    let mut residual = |q: &[f64], out: &mut [f64]| {
        calls += 1;
        let g = &stiffness * DVector::from_column_slice(q);
        out.copy_from_slice(g.as_slice());
        true
    };
    let mut jacobian = |_: &[f64], out: &mut [f64]| {
        out.copy_from_slice(stiffness.transpose().as_slice());
        true
    };
    let ranges = vec![(-1.0, 1.0); n];
    let found = find_equilibria(&ranges, &mut residual, &mut jacobian, DEFAULT_BUDGET);
    assert_eq!(found.points, vec![vec![0.0; n]]);
    assert!(!found.truncated && !found.not_isolated);
    assert!(calls < 20_000, "{calls} residual calls");
}

#[test]
fn free_drive_train_is_not_isolated() {
    // x on a spring, θ free: g = (k x, 0).
    let mut residual = |q: &[f64], out: &mut [f64]| {
        out[0] = 3.0 * q[0];
        out[1] = 0.0;
        true
    };
    let mut jacobian = |_: &[f64], out: &mut [f64]| {
        out.copy_from_slice(&[3.0, 0.0, 0.0, 0.0]);
        true
    };
    let found = find_equilibria(
        &[(-1.0, 1.0), (-PI, PI)],
        &mut residual,
        &mut jacobian,
        DEFAULT_BUDGET,
    );
    assert_eq!(found.points, vec![vec![0.0, 0.0]]);
    assert!(found.not_isolated);
    // Origin outside the θ range: the nearest equilibrium.
    let found = find_equilibria(
        &[(-1.0, 1.0), (1.0, 2.0)],
        &mut residual,
        &mut jacobian,
        DEFAULT_BUDGET,
    );
    assert_eq!(found.points, vec![vec![0.0, 1.0]]);
    assert!(found.not_isolated);
}

#[test]
fn non_finite_residuals_and_bad_ranges_do_not_panic() {
    let mut residual = |q: &[f64], out: &mut [f64]| {
        out[0] = (q[0] - 1.0).ln();
        out[0].is_finite()
    };
    let mut jacobian = |q: &[f64], out: &mut [f64]| {
        out[0] = 1.0 / (q[0] - 1.0);
        out[0].is_finite()
    };
    let found = find_equilibria(&[(-5.0, 5.0)], &mut residual, &mut jacobian, DEFAULT_BUDGET);
    assert_points(&found, &[vec![2.0]], 1e-14);
    let found = find_equilibria(
        &[(f64::NAN, 1.0)],
        &mut residual,
        &mut jacobian,
        DEFAULT_BUDGET,
    );
    assert!(found.points.is_empty());
    let found = find_equilibria(&[(5.0, -5.0)], &mut residual, &mut jacobian, DEFAULT_BUDGET);
    assert_points(&found, &[vec![2.0]], 1e-14);
}
