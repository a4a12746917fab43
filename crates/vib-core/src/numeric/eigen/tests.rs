//! Tests of the eigensolver: closed forms, and properties against slower
//! obvious methods (LU determinant, trace, nalgebra's symmetric solver).

use super::*;
use proptest::prelude::*;

#[test]
fn rotation_generator_has_imaginary_pair() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, -2.0, 2.0, 0.0]);
    let e = eigensystem(&a).unwrap();
    let mut ims: Vec<f64> = e.values.iter().map(|v| v.im).collect();
    ims.sort_by(f64::total_cmp);
    assert!((ims[0] + 2.0).abs() < 1e-14 && (ims[1] - 2.0).abs() < 1e-14);
    assert!(e.values.iter().all(|v| v.re.abs() < 1e-14));
}

#[test]
fn jordan_block_is_answered() {
    // Defective: one eigenvector for the double eigenvalue 3.
    let a = DMatrix::from_row_slice(2, 2, &[3.0, 1.0, 0.0, 3.0]);
    let e = eigensystem(&a).unwrap();
    assert!(
        e.values
            .iter()
            .all(|v| (v - Complex64::new(3.0, 0.0)).norm() < 1e-7)
    );
}

proptest! {
    /// A v = λ v for every pair, to rounding relative to the matrix size.
    #[test]
    fn pairs_satisfy_the_definition(
        n in 1usize..8,
        entries in proptest::collection::vec(-5.0f64..5.0, 64),
    ) {
        let a = DMatrix::from_fn(n, n, |i, j| entries[i * 8 + j]);
        let e = eigensystem(&a).unwrap();
        let ac = a.map(|x| Complex64::new(x, 0.0));
        let size = a.amax().max(1.0);
        for k in 0..n {
            let v = e.vectors.column(k);
            let residual = &ac * v - v * e.values[k];
            prop_assert!(residual.camax() <= 1e-10 * size, "residual {}", residual.camax());
        }
        let trace: f64 = (0..n).map(|i| a[(i, i)]).sum();
        let sum: Complex64 = e.values.iter().sum();
        prop_assert!((sum.re - trace).abs() <= 1e-10 * size * n as f64 && sum.im.abs() <= 1e-10 * size * n as f64);
    }
}

/// The Frobenius norm ‖A‖.
fn norm(a: &DMatrix<f64>) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Every pair satisfies ‖A v − λ v‖ ≤ 1e-10·‖A‖ with ‖v‖ = 1; the
/// eigenvalues come in exact conjugate pairs; Σλ = trace and Πλ = det (by
/// nalgebra's LU) to rounding: |Σλ − tr A| ≤ 1e-10·n·‖A‖ and
/// |Πλ − det A| ≤ 1e-9·n·max(‖A‖, 1)ⁿ (the eigenvalue errors ε‖A‖ times
/// the product of the others, Hadamard's bound |det| ≤ ‖A‖ⁿ).
fn check_decomposition(a: &DMatrix<f64>) -> Result<Eigensystem, TestCaseError> {
    let n = a.nrows();
    let e = eigensystem(a).map_err(|error| TestCaseError::fail(error.to_string()))?;
    prop_assert_eq!(e.values.len(), n);
    prop_assert_eq!(e.vectors.shape(), (n, n));
    let size = norm(a);
    let ac = a.map(|x| Complex64::new(x, 0.0));
    for k in 0..n {
        let v = e.vectors.column(k);
        let length = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        prop_assert!((length - 1.0).abs() < 1e-12, "‖v‖ = {length}");
        let residual = (&ac * v - v * e.values[k]).norm();
        prop_assert!(
            residual <= 1e-10 * size,
            "pair {k}: residual {residual:e}, ‖A‖ {size:e}, λ {}",
            e.values[k]
        );
    }
    for (k, value) in e.values.iter().enumerate() {
        if value.im != 0.0 {
            let partners = e
                .values
                .iter()
                .filter(|other| **other == value.conj())
                .count();
            let same = e.values.iter().filter(|other| *other == value).count();
            prop_assert_eq!(partners, same, "λ{} = {} has no conjugate", k, value);
        }
    }
    let trace: f64 = (0..n).map(|i| a[(i, i)]).sum();
    let sum: Complex64 = e.values.iter().sum();
    let tolerance = 1e-10 * n as f64 * size;
    prop_assert!((sum.re - trace).abs() <= tolerance && sum.im.abs() <= tolerance);
    let determinant = a.clone().lu().determinant();
    let product: Complex64 = e.values.iter().product();
    let tolerance = 1e-9 * n as f64 * size.max(1.0).powi(n as i32);
    prop_assert!(
        (product - Complex64::new(determinant, 0.0)).norm() <= tolerance,
        "Πλ = {product}, det = {determinant:e}"
    );
    Ok(e)
}

/// `n × n` entries from a flat list of 100.
fn square_of(n: usize, entries: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| entries[i * 10 + j])
}

/// A symmetric positive definite matrix B Bᵀ + n·I, times `scale`.
fn spd(n: usize, entries: &[f64], scale: f64) -> DMatrix<f64> {
    let b = square_of(n, entries);
    (&b * b.transpose() + DMatrix::identity(n, n) * n as f64) * scale
}

/// The state matrix [0 I; −M⁻¹K −M⁻¹C].
fn state_matrix(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    let inverse = m.clone().try_inverse().unwrap();
    let stiffness = -(&inverse * k);
    let damping = -(&inverse * c);
    DMatrix::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => stiffness[(i - n, j)],
        (false, false) => damping[(i - n, j - n)],
    })
}

/// Sorted by real part, then imaginary part.
fn sorted(mut values: Vec<Complex64>) -> Vec<Complex64> {
    values.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    values
}

/// The largest distance when each of `got` is matched to the nearest
/// unmatched value of `want` (`None` if the counts differ).
fn matched_distance(got: &[Complex64], want: &[Complex64]) -> Option<f64> {
    if got.len() != want.len() {
        return None;
    }
    let mut unmatched = want.to_vec();
    let mut largest = 0.0_f64;
    for value in got {
        let (position, distance) = unmatched
            .iter()
            .enumerate()
            .map(|(position, other)| (position, (other - value).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))?;
        largest = largest.max(distance);
        unmatched.swap_remove(position);
    }
    Some(largest)
}

#[test]
fn one_by_one() {
    let e = eigensystem(&DMatrix::from_element(1, 1, -7.5)).unwrap();
    assert_eq!(e.values, vec![Complex64::new(-7.5, 0.0)]);
    assert_eq!(e.vectors[(0, 0)].norm(), 1.0);
}

#[test]
fn zero_matrix_has_zero_eigenvalues_and_a_full_basis() {
    for n in 1..5 {
        let e = eigensystem(&DMatrix::zeros(n, n)).unwrap();
        assert!(e.values.iter().all(|v| *v == Complex64::new(0.0, 0.0)));
        assert_eq!(e.vectors, DMatrix::identity(n, n));
    }
}

#[test]
fn empty_matrix() {
    let e = eigensystem(&DMatrix::zeros(0, 0)).unwrap();
    assert!(e.values.is_empty());
}

#[test]
fn bad_matrices_are_rejected() {
    assert_eq!(
        eigensystem(&DMatrix::zeros(2, 3)),
        Err(EigenError::BadMatrix)
    );
    let a = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, 0.0, 1.0]);
    assert_eq!(eigensystem(&a), Err(EigenError::BadMatrix));
}

#[test]
fn non_finite_input_ends_without_an_answer() {
    // eigensystem rejects these; the solver itself must still return.
    for bad in [f64::NAN, f64::INFINITY] {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.5, bad, 1.0, 3.0, 0.25, 1.0, 2.0]);
        assert!(decompose(&a).is_none());
    }
}

#[test]
fn entries_near_overflow_are_answered() {
    // Sums of these overflow: the first attempt fails, the unit-scaled one
    // answers.
    let entries = [1.0, -1.5, 1.0, 1.7, 1.0, -1.0, 1.0, 1.0, 1.2];
    let a = DMatrix::from_row_slice(3, 3, &entries) * 5e307;
    let e = eigensystem(&a).unwrap();
    let unit = eigensystem(&(&a / 5e307)).unwrap();
    for (got, want) in sorted(e.values).iter().zip(sorted(unit.values)) {
        assert!((got / 5e307 - want).norm() < 1e-12, "{got} vs {want}");
    }
}

#[test]
fn companion_matrix_has_the_polynomial_roots() {
    // (x − 1)(x − 2)(x + 4)(x − 0.5)(x² − 2x + 5): roots 1, 2, −4, 0.5, 1 ± 2i.
    let roots = [
        Complex64::new(1.0, 0.0),
        Complex64::new(2.0, 0.0),
        Complex64::new(-4.0, 0.0),
        Complex64::new(0.5, 0.0),
        Complex64::new(1.0, 2.0),
        Complex64::new(1.0, -2.0),
    ];
    // Monic coefficients c[0] + c[1] x + … + x⁶.
    let mut coefficients = vec![Complex64::new(1.0, 0.0)];
    for root in roots {
        let mut next = vec![Complex64::new(0.0, 0.0); coefficients.len() + 1];
        for (power, c) in coefficients.iter().enumerate() {
            next[power + 1] += c;
            next[power] -= c * root;
        }
        coefficients = next;
    }
    let n = roots.len();
    let a = DMatrix::from_fn(n, n, |i, j| {
        if j == n - 1 {
            -coefficients[i].re
        } else {
            f64::from(u8::from(i == j + 1))
        }
    });
    let e = eigensystem(&a).unwrap();
    let distance = matched_distance(&e.values, &roots).unwrap();
    assert!(distance < 1e-12 * 8.0, "{:?}", e.values);
}

#[test]
fn rotation_generator_3d_has_zero_and_an_imaginary_pair() {
    // The generator of rotations about (1, 2, 2)/3 at rate 3: eigenvalues 0, ±3i.
    let a = DMatrix::from_row_slice(3, 3, &[0.0, -2.0, 2.0, 2.0, 0.0, -1.0, -2.0, 1.0, 0.0]);
    let e = eigensystem(&a).unwrap();
    let values = sorted(e.values.clone());
    let want = [
        Complex64::new(0.0, -3.0),
        Complex64::new(0.0, 0.0),
        Complex64::new(0.0, 3.0),
    ];
    for (got, want) in values.iter().zip(want) {
        assert!((got - want).norm() < 1e-14, "{got} vs {want}");
    }
    // The axis is the eigenvector of 0.
    let zero = e.values.iter().position(|v| v.norm() < 1e-14).unwrap();
    let axis = e.vectors.column(zero);
    let reference = axis[0] * 3.0;
    for (component, want) in axis.iter().zip([1.0, 2.0, 2.0]) {
        assert!((component * 3.0 - reference * want).norm() < 1e-14);
    }
}

#[test]
fn larger_jordan_blocks_are_answered() {
    for n in 2..7 {
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -2.0
            } else {
                f64::from(u8::from(j == i + 1))
            }
        });
        let e = eigensystem(&a).unwrap();
        // A defective eigenvalue of multiplicity n moves by ε^(1/n).
        let spread = f64::EPSILON.powf(1.0 / n as f64) * 4.0;
        assert!(e.values.iter().all(|v| (v + 2.0).norm() < spread));
        let sum: Complex64 = e.values.iter().sum();
        assert!((sum.re + 2.0 * n as f64).abs() < 1e-12 && sum.im.abs() < 1e-12);
    }
}

#[test]
fn badly_scaled_state_matrix() {
    // k = 1e6 N/m, m = 1e3 kg, c = 10 N·s/m in a two-mass chain.
    let m = DMatrix::from_row_slice(2, 2, &[1e3, 0.0, 0.0, 2e3]);
    let k = DMatrix::from_row_slice(2, 2, &[2e6, -1e6, -1e6, 1e6]);
    let c = DMatrix::from_row_slice(2, 2, &[20.0, -10.0, -10.0, 10.0]);
    let a = state_matrix(&m, &c, &k);
    let e = check_decomposition(&a).unwrap();
    assert!(e.values.iter().all(|v| v.re < 0.0 && v.im != 0.0));
}

proptest! {
    /// Random general matrices up to 10 × 10, some entries exactly zero
    /// (so that balancing isolates eigenvalues).
    #[test]
    fn random_matrices(
        n in 1usize..=10,
        entries in proptest::collection::vec(prop_oneof![3 => -5.0f64..5.0, 1 => Just(0.0)], 100),
    ) {
        check_decomposition(&square_of(n, &entries))?;
    }

    /// Rows scaled by 1e6, 1 and 1e-3 in turn: diag(1e6, 1, 1e-3, …)·R.
    #[test]
    fn badly_scaled_rows(
        n in 1usize..=10,
        entries in proptest::collection::vec(-5.0f64..5.0, 100),
    ) {
        let scales = [1e6, 1.0, 1e-3];
        let a = DMatrix::from_fn(n, n, |i, j| scales[i % 3] * entries[i * 10 + j]);
        check_decomposition(&a)?;
    }

    /// D R D⁻¹ with D = diag(1e6, 1, 1e-3, …) has the eigenvalues of R.
    #[test]
    fn diagonal_similarity_keeps_the_eigenvalues(
        n in 1usize..=10,
        entries in proptest::collection::vec(-5.0f64..5.0, 100),
    ) {
        let scales = [1e6, 1.0, 1e-3];
        let r = square_of(n, &entries);
        let a = DMatrix::from_fn(n, n, |i, j| scales[i % 3] * r[(i, j)] / scales[j % 3]);
        check_decomposition(&a)?;
        let want = eigensystem(&r).unwrap().values;
        let got = eigensystem(&a).unwrap().values;
        // Simple eigenvalues are well conditioned; clusters move by √ε.
        let distance = matched_distance(&got, &want).unwrap_or(f64::INFINITY);
        prop_assert!(distance <= 1e-6 * norm(&r), "{got:?} against R's {want:?}");
    }

    /// State matrices [0 I; −M⁻¹K −M⁻¹C] of random SPD M, K (K stiff: 1e6
    /// against masses of 1e3) and positive semidefinite C.
    #[test]
    fn state_matrices(
        n in 1usize..=5,
        mass in proptest::collection::vec(-1.0f64..1.0, 100),
        stiffness in proptest::collection::vec(-1.0f64..1.0, 100),
        damping in proptest::collection::vec(-1.0f64..1.0, 100),
        damping_rank in 0usize..=5,
        stiff in proptest::bool::ANY,
    ) {
        let (mass_scale, stiffness_scale) = if stiff { (1e3, 1e6) } else { (1.0, 1.0) };
        let m = spd(n, &mass, mass_scale);
        let k = spd(n, &stiffness, stiffness_scale);
        let b = DMatrix::from_fn(n, damping_rank.min(n), |i, j| damping[i * 10 + j]);
        let c = &b * b.transpose() * (10.0 * mass_scale);
        let e = check_decomposition(&state_matrix(&m, &c, &k))?;
        // A damped elastic system is stable: no eigenvalue right of the axis.
        let largest = e.values.iter().fold(0.0_f64, |acc, v| acc.max(v.norm()));
        prop_assert!(e.values.iter().all(|v| v.re <= 1e-10 * largest));
    }

    /// Symmetric matrices: the eigenvalues of nalgebra's `SymmetricEigen`,
    /// to 1e-10 of the largest.
    #[test]
    fn symmetric_matrices_agree_with_nalgebra(
        n in 1usize..=10,
        entries in proptest::collection::vec(-5.0f64..5.0, 100),
    ) {
        let r = square_of(n, &entries);
        let a = (&r + r.transpose()) * 0.5;
        let e = check_decomposition(&a)?;
        prop_assert!(e.values.iter().all(|v| v.im == 0.0));
        let mut got: Vec<f64> = e.values.iter().map(|v| v.re).collect();
        got.sort_by(f64::total_cmp);
        let mut want: Vec<f64> = a.clone().symmetric_eigen().eigenvalues.iter().copied().collect();
        want.sort_by(f64::total_cmp);
        let largest = want.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
        for (got, want) in got.iter().zip(&want) {
            prop_assert!((got - want).abs() <= 1e-10 * largest, "{got} vs {want}");
        }
    }
}

/// The classic stalls of an unshifted or plainly shifted QR iteration:
/// cyclic permutations (every Wilkinson shift is zero) and the exchange
/// matrix. Their eigenvalues are the n-th roots of unity and ±1; only the
/// exceptional shifts get the iteration moving.
#[test]
fn permutation_matrices_that_stall_plain_qr_are_answered() {
    for n in 2..9 {
        let cyclic = DMatrix::from_fn(n, n, |i, j| if (i + 1) % n == j { 1.0 } else { 0.0 });
        let found = check_decomposition(&cyclic).unwrap();
        let roots: Vec<Complex64> = (0..n)
            .map(|k| Complex64::from_polar(1.0, std::f64::consts::TAU * k as f64 / n as f64))
            .collect();
        let distance = matched_distance(&found.values, &roots).unwrap();
        assert!(distance < 1e-12, "n = {n}: {:?}", found.values);
        let exchange = DMatrix::from_fn(n, n, |i, j| if i + j == n - 1 { 1.0 } else { 0.0 });
        let found = check_decomposition(&exchange).unwrap();
        assert!(
            found
                .values
                .iter()
                .all(|v| v.im.abs() < 1e-12 && (v.re.abs() - 1.0).abs() < 1e-12),
            "n = {n}: {:?}",
            found.values
        );
    }
}

proptest! {
    /// The eigenvalues alone are eigensystem's, bit for bit (balanced,
    /// isolated, real and complex cases; entries at most 1 in size as the
    /// state matrices' scaled form, some exactly zero).
    #[test]
    fn values_alone_are_the_eigensystems_bits(
        n in 1usize..=8,
        entries in proptest::collection::vec(prop_oneof![3 => -1.0f64..1.0, 1 => Just(0.0), 1 => Just(1.0)], 64),
    ) {
        let a = DMatrix::from_fn(n, n, |i, j| entries[i * 8 + j]);
        let full = eigensystem(&a).unwrap().values;
        let alone = eigenvalues(&a).unwrap();
        let bits = |v: &[Complex64]| -> Vec<(u64, u64)> {
            v.iter().map(|z| (z.re.to_bits(), z.im.to_bits())).collect()
        };
        prop_assert_eq!(bits(&alone), bits(&full));
    }
}
