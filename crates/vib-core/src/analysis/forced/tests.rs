//! Tests of the forced response against closed forms.

use super::steady::harmonic_expression;
use super::*;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn sdof(m: f64, c: f64, k: f64) -> DynamicStiffness {
    DynamicStiffness::new(1, vec![m], vec![c], vec![k]).expect("valid")
}

fn response(system: &mut DynamicStiffness, omega: f64, force: &[Complex64]) -> Vec<Complex64> {
    let mut x = vec![Complex64::new(0.0, 0.0); system.n()];
    assert!(system.solve(omega, force, &mut x));
    x
}

#[test]
fn sdof_amplitude_and_lag_match_the_closed_form() {
    let (m, c, k, f0) = (2.0, 0.7, 800.0, 3.0);
    let mut system = sdof(m, c, k);
    for i in 1..400 {
        let omega = 0.25 * i as f64;
        let force = [complex_amplitude(f0, 0.0)];
        let x = response(&mut system, omega, &force)[0];
        let expected = f0 / ((k - m * omega * omega).powi(2) + (c * omega).powi(2)).sqrt();
        assert!(
            (x.norm() - expected).abs() <= 1e-13 * expected,
            "ω = {omega}"
        );
        let lag = phase_lag(reference_phase(&force), x);
        let textbook = (c * omega).atan2(k - m * omega * omega);
        assert!(
            (lag - textbook).abs() < 1e-12,
            "ω = {omega}: {lag} vs {textbook}"
        );
        // A sine force lags by the same angle.
        let force = [complex_amplitude(0.0, f0)];
        let x = response(&mut system, omega, &force)[0];
        assert!((phase_lag(reference_phase(&force), x) - textbook).abs() < 1e-12);
    }
}

#[test]
fn sdof_peak_height_and_half_power_points_are_exact() {
    let (m, k, f0): (f64, f64, f64) = (1.5, 600.0, 2.0);
    let omega_n = (k / m).sqrt();
    for zeta in [0.02, 0.05, 0.1, 0.3] {
        let c = 2.0 * zeta * (k * m).sqrt();
        let mut system = sdof(m, c, k);
        let omegas: Vec<f64> = (0..=300)
            .map(|i| omega_n * (0.2 + 1.8 * i as f64 / 300.0))
            .collect();
        let amplitude = |s: &mut DynamicStiffness, w: f64| {
            let mut x = [Complex64::new(0.0, 0.0)];
            s.solve(w, &[Complex64::new(f0, 0.0)], &mut x)
                .then(|| x[0].norm())
        };
        let samples: Vec<f64> = omegas
            .iter()
            .map(|&w| amplitude(&mut system, w).unwrap_or(f64::NAN))
            .collect();
        let (peaks, minima) = peaks_of("x", &omegas, &samples, &mut |w| amplitude(&mut system, w));
        assert_eq!(peaks.len(), 1, "ζ = {zeta}");
        assert!(minima.is_empty());
        let peak = &peaks[0];
        let expected_omega = omega_n * (1.0 - 2.0 * zeta * zeta).sqrt();
        let expected_height = f0 / (2.0 * zeta * k * (1.0 - zeta * zeta).sqrt());
        assert!(
            (peak.omega - expected_omega).abs() < 1e-6 * omega_n,
            "ζ = {zeta}"
        );
        assert!((peak.amplitude - expected_height).abs() < 1e-12 * expected_height);
        // (1 − r²)² + (2ζr)² = 8ζ²(1 − ζ²): r² = 1 − 2ζ² ∓ 2ζ√(1 − ζ²)
        let root = 2.0 * zeta * (1.0 - zeta * zeta).sqrt();
        let lower = omega_n * (1.0 - 2.0 * zeta * zeta - root).sqrt();
        let upper = omega_n * (1.0 - 2.0 * zeta * zeta + root).sqrt();
        let (a, b) = peak
            .half_power
            .expect("both half-power points in the sweep");
        assert!((a - lower).abs() < 1e-9 * omega_n, "{a} vs {lower}");
        assert!((b - upper).abs() < 1e-9 * omega_n, "{b} vs {upper}");
        if zeta <= 0.05 {
            let estimate = peak.zeta.unwrap_or(f64::NAN);
            assert!((estimate - zeta).abs() < 0.05 * zeta, "ζ ≈ {estimate}");
        }
    }
}

#[test]
fn a_peak_at_the_end_of_the_sweep_has_no_bandwidth() {
    let mut system = sdof(1.0, 0.1, 100.0);
    let omegas: Vec<f64> = (0..=100).map(|i| 9.0 + 0.0102 * i as f64).collect();
    let mut amp = |w: f64| {
        let mut x = [Complex64::new(0.0, 0.0)];
        system
            .solve(w, &[Complex64::new(1.0, 0.0)], &mut x)
            .then(|| x[0].norm())
    };
    let samples: Vec<f64> = omegas.iter().map(|&w| amp(w).unwrap_or(0.0)).collect();
    let (peaks, _) = peaks_of("x", &omegas, &samples, &mut amp);
    assert_eq!(peaks.len(), 1);
    assert_eq!(peaks[0].bandwidth, None);
    assert_eq!(peaks[0].zeta, None);
}

#[test]
fn a_two_dof_receptance_matches_a_direct_complex_solve() {
    let m = [3.0, 0.2, 0.2, 1.0];
    let c = [0.5, -0.2, -0.2, 0.3];
    let k = [900.0, -300.0, -300.0, 300.0];
    let mut system = DynamicStiffness::new(2, m.to_vec(), c.to_vec(), k.to_vec()).expect("valid");
    for omega in [0.0, 3.0, 11.0, 17.5, 30.0, 120.0] {
        let z = DMatrix::from_fn(2, 2, |i, j| {
            Complex64::new(
                k[2 * i + j] - omega * omega * m[2 * i + j],
                omega * c[2 * i + j],
            )
        });
        let inverse = z.try_inverse().expect("regular");
        let x = response(
            &mut system,
            omega,
            &[Complex64::new(0.0, 0.0), Complex64::new(1.0, 0.0)],
        );
        for i in 0..2 {
            let expected = inverse[(i, 1)];
            assert!(
                (x[i] - expected).norm() <= 1e-13 * expected.norm().max(1e-300),
                "ω = {omega}"
            );
        }
    }
}

#[test]
fn an_exact_undamped_resonance_is_singular() {
    let mut system = sdof(1.0, 0.0, 4.0);
    let mut x = [Complex64::new(0.0, 0.0)];
    assert!(!system.solve(2.0, &[Complex64::new(1.0, 0.0)], &mut x));
}

#[test]
fn expressions_print_amplitude_frequency_and_phase() {
    assert_eq!(
        harmonic_expression(&[(0.25, 20.0, -1.5)]),
        "0.25*cos(20*t - 1.5)"
    );
    assert_eq!(
        harmonic_expression(&[(1.0, 1.0, 0.0), (0.5, 3.0, 0.25)]),
        "cos(t) + 0.5*cos(3*t + 0.25)"
    );
    assert_eq!(harmonic_expression(&[]), "0");
}

proptest! {
    #[test]
    fn elimination_agrees_with_nalgebra_lu(
        n in 1usize..5,
        seed in proptest::collection::vec(-10.0f64..10.0, 3 * 16 + 8),
        omega in 0.0f64..50.0,
    ) {
        let take = |offset: usize| seed[offset..offset + n * n].to_vec();
        // M = AᵀA + I keeps the mass positive definite.
        let a = DMatrix::from_row_slice(n, n, &take(0));
        let mass = a.transpose() * &a + DMatrix::identity(n, n);
        let mass: Vec<f64> = (0..n * n).map(|ij| mass[(ij / n, ij % n)]).collect();
        let damping = take(16);
        let stiffness = take(32);
        let force: Vec<Complex64> = (0..n).map(|i| Complex64::new(seed[48 + i], seed[48 + 4 + i % 4])).collect();
        let z = DMatrix::from_fn(n, n, |i, j| Complex64::new(
            stiffness[i * n + j] - omega * omega * mass[i * n + j], omega * damping[i * n + j]));
        let lu = z.clone().lu();
        prop_assume!(lu.determinant().norm() > 1e-6);
        let expected = lu.solve(&DVector::from_vec(force.clone())).expect("regular");
        let mut system = DynamicStiffness::new(n, mass, damping, stiffness).expect("valid");
        let mut x = vec![Complex64::new(0.0, 0.0); n];
        prop_assert!(system.solve(omega, &force, &mut x));
        let residual = &z * DVector::from_vec(x.clone()) - DVector::from_vec(force.clone());
        let size = z.iter().map(|v| v.norm()).fold(0.0, f64::max) * x.iter().map(|v| v.norm()).fold(0.0, f64::max) + 1.0;
        prop_assert!(residual.iter().all(|r| r.norm() <= 1e-9 * size));
        for i in 0..n {
            prop_assert!((x[i] - expected[i]).norm() <= 1e-6 * (1.0 + expected[i].norm()));
        }
    }
}
