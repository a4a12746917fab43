//! Undamped modes of `M q'' + C q' + K q = 0` (spec §3.3): the generalized
//! symmetric eigenproblem `K φ = ω² M φ` by Cholesky reduction of `M`, with
//! natural frequencies, periods, modal damping ratios, damped frequencies,
//! the damping class and normalised mode shapes.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use serde::{Serialize, Serializer, ser::SerializeMap};

use super::{
    AnalysisError, MASS_DIAGONAL_TOLERANCE, MASS_PIVOT_TOLERANCE, check_matrix, cholesky_lower,
    symmetric_part,
};

/// `|ω²| ≤ this × max|ω²|` is treated as exactly 0 (a rigid-body mode).
const ZERO_EIGENVALUE_TOLERANCE: f64 = 1e-12;
/// `|ζ| ≤ this` is undamped.
const UNDAMPED_TOLERANCE: f64 = 1e-12;
/// `|ζ − 1| ≤ this` is critically damped.
const CRITICAL_TOLERANCE: f64 = 1e-9;
/// Mode-shape components within this fraction of the largest are ties; the
/// first of them is the one made +1 (so `[1, -1]` does not flip with rounding).
const SHAPE_TIE_TOLERANCE: f64 = 1e-9;
/// Mode-shape components below this (after normalisation) print as 0.
const SHAPE_ZERO_TOLERANCE: f64 = 1e-12;

/// How a mode is damped, from its modal damping ratio ζ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingClass {
    /// ζ = 0 (|ζ| ≤ 1e-12).
    Undamped,
    /// 0 < ζ < 1.
    Underdamped,
    /// |ζ − 1| ≤ 1e-9.
    CriticallyDamped,
    /// ζ > 1.
    Overdamped,
    /// ζ < 0.
    NegativelyDamped,
}

impl DampingClass {
    /// The class of a damping ratio, tested in the order undamped,
    /// critically damped, negatively damped, underdamped, overdamped.
    pub fn from_zeta(zeta: f64) -> DampingClass {
        if zeta.abs() <= UNDAMPED_TOLERANCE {
            DampingClass::Undamped
        } else if (zeta - 1.0).abs() <= CRITICAL_TOLERANCE {
            DampingClass::CriticallyDamped
        } else if zeta < 0.0 {
            DampingClass::NegativelyDamped
        } else if zeta < 1.0 {
            DampingClass::Underdamped
        } else {
            DampingClass::Overdamped
        }
    }

    /// The snake_case label used in JSON and reports.
    pub fn label(&self) -> &'static str {
        match self {
            DampingClass::Undamped => "undamped",
            DampingClass::Underdamped => "underdamped",
            DampingClass::CriticallyDamped => "critically_damped",
            DampingClass::Overdamped => "overdamped",
            DampingClass::NegativelyDamped => "negatively_damped",
        }
    }
}

/// One undamped mode with its modal damping. Serializes with the keys of
/// spec §4.1 in order; `None` is `null`, `shape` is an object in coordinate
/// order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Eigenvalue ω² of `K φ = ω² M φ` (1/s²); values within 1e-12 of the
    /// largest |ω²| are exactly 0. `None` for a complex mode.
    pub omega_sq: Option<f64>,
    /// Natural frequency √ω² (rad/s); `None` where ω² < 0.
    pub omega_n: Option<f64>,
    /// ω_n / 2π (Hz).
    pub f_n: Option<f64>,
    /// 2π / ω_n (s); `None` where ω_n is 0 or `None`.
    pub period: Option<f64>,
    /// Modal damping ratio φᵀCφ / (2 ω_n φᵀMφ); `None` where ω_n is 0 or `None`.
    pub zeta: Option<f64>,
    /// Damped frequency ω_n √(1 − ζ²) where |ζ| < 1.
    pub omega_d: Option<f64>,
    /// Damped period 2π/ω_d (s); `None` where ω_d is 0 or `None`.
    pub damped_period: Option<f64>,
    /// The damping class; `None` where ζ is `None`.
    pub damping: Option<DampingClass>,
    /// Mode shape, largest |component| = +1, in coordinate order (for a
    /// complex mode the magnitudes).
    #[serde(serialize_with = "serialize_shape")]
    pub shape: Vec<(String, f64)>,
    /// For a complex mode the phase of each component (rad, in (−π, π]);
    /// `None` (null) for a normal mode.
    #[serde(serialize_with = "serialize_phase")]
    pub phase: Option<Vec<(String, f64)>>,
}

/// Which modes a linearisation is described by (§3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModalBasis {
    /// The undamped normal modes (a classical system).
    Normal,
    /// The complex modes of the state matrix.
    Complex,
}

/// The parts of a linearisation that make it non-classical (§3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Parts {
    /// C has a skew-symmetric part G = (C − Cᵀ)/2.
    pub gyroscopic: bool,
    /// K has a skew-symmetric part N = (K − Kᵀ)/2.
    pub circulatory: bool,
    /// The symmetric damping is not diagonalised by the undamped modes.
    pub non_proportional_damping: bool,
}

impl Parts {
    /// True when none is present: the normal modes describe the system.
    pub fn classical(&self) -> bool {
        !self.gyroscopic && !self.circulatory && !self.non_proportional_damping
    }

    /// The names of the parts present, as the report prints them.
    pub fn names(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        if self.gyroscopic {
            names.push("gyroscopic");
        }
        if self.circulatory {
            names.push("circulatory");
        }
        if self.non_proportional_damping {
            names.push("non-proportional damping");
        }
        names
    }
}

/// Relative size below which a skew part or an off-diagonal modal damping
/// entry is rounding (§3.3: 1e-9).
const CLASSICAL_TOLERANCE: f64 = 1e-9;

/// True when `matrix` differs from its transpose by more than 1e-9 of its size.
fn has_skew_part(matrix: &DMatrix<f64>) -> bool {
    let skew = (matrix - matrix.transpose()).amax() * 0.5;
    skew > CLASSICAL_TOLERANCE * matrix.amax()
}

fn serialize_phase<S: Serializer>(
    phase: &Option<Vec<(String, f64)>>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    match phase {
        Some(values) => serialize_shape(values, serializer),
        None => serializer.serialize_none(),
    }
}

/// The modes of a linearisation with its basis and parts (§3.3): the normal
/// modes where the system is classical, else the complex modes of the
/// state matrix from `eigen` (one per conjugate pair, sorted by |λ|).
pub fn modal_analysis(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    names: &[String],
    eigen: &super::stability::StateEigen,
) -> Result<(ModalBasis, Parts, Vec<Mode>), AnalysisError> {
    let (normal, diagonal) = normal_modes(m, c, k, names)?;
    let gyroscopic = has_skew_part(c);
    let circulatory = has_skew_part(k);
    let symmetric_damping = symmetric_part(c);
    let parts = Parts {
        gyroscopic,
        circulatory,
        non_proportional_damping: symmetric_damping.amax() > 0.0 && !diagonal,
    };
    if parts.classical() {
        return Ok((ModalBasis::Normal, parts, normal));
    }
    Ok((ModalBasis::Complex, parts, complex_modes(eigen, names)))
}

/// One mode per eigenvalue with Im λ > 0, sorted by |λ| (MATLAB's `damp`).
pub fn complex_modes(eigen: &super::stability::StateEigen, names: &[String]) -> Vec<Mode> {
    let n = names.len();
    let mut chosen: Vec<usize> = (0..eigen.values.len())
        .filter(|&i| eigen.values[i].im > 0.0)
        .collect();
    chosen.sort_by(|&a, &b| {
        eigen.values[a]
            .norm()
            .total_cmp(&eigen.values[b].norm())
            .then(eigen.values[a].re.total_cmp(&eigen.values[b].re))
    });
    chosen
        .into_iter()
        .map(|index| {
            let lambda = eigen.values[index];
            let omega_n = lambda.norm();
            // −0 (an undamped pair) prints as 0.
            let zeta = -lambda.re / omega_n + 0.0;
            let top: Vec<num_complex::Complex64> =
                (0..n).map(|i| eigen.vectors[(i, index)]).collect();
            let largest = top.iter().fold(0.0_f64, |acc, z| acc.max(z.norm()));
            let reference = top
                .iter()
                .copied()
                .find(|z| z.norm() >= (1.0 - SHAPE_TIE_TOLERANCE) * largest)
                .filter(|z| z.norm() > 0.0)
                .unwrap_or(num_complex::Complex64::new(1.0, 0.0));
            let scaled: Vec<num_complex::Complex64> = top.iter().map(|z| z / reference).collect();
            let magnitude = |z: &num_complex::Complex64| {
                let r = z.norm();
                if r <= SHAPE_ZERO_TOLERANCE { 0.0 } else { r }
            };
            let phase = |z: &num_complex::Complex64| {
                if z.norm() <= SHAPE_ZERO_TOLERANCE {
                    return 0.0;
                }
                let a = z.arg();
                let a = if a.abs() <= 1e-12 { 0.0 } else { a };
                if a <= -PI + 1e-12 { PI } else { a }
            };
            Mode {
                omega_sq: None,
                omega_n: Some(omega_n),
                f_n: Some(omega_n / (2.0 * PI)),
                period: Some(2.0 * PI / omega_n),
                zeta: Some(zeta),
                omega_d: Some(lambda.im.abs()),
                damped_period: damped_period(Some(lambda.im.abs())),
                damping: Some(DampingClass::from_zeta(zeta)),
                shape: names
                    .iter()
                    .zip(&scaled)
                    .map(|(name, z)| (name.clone(), magnitude(z)))
                    .collect(),
                phase: Some(
                    names
                        .iter()
                        .zip(&scaled)
                        .map(|(name, z)| (name.clone(), phase(z)))
                        .collect(),
                ),
            }
        })
        .collect()
}

/// Writes the shape as a JSON object in coordinate order.
fn serialize_shape<S: Serializer>(
    shape: &[(String, f64)],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    let mut map = serializer.serialize_map(Some(shape.len()))?;
    for (name, value) in shape {
        map.serialize_entry(name, value)?;
    }
    map.end()
}

/// The undamped modes of `M q'' + C q' + K q = 0`, sorted by ω² ascending.
///
/// `names` gives the coordinates, in matrix order. The matrices are
/// symmetrised first (a non-symmetric `K` from circulatory forces is
/// represented by its symmetric part here; stability uses the full matrices).
/// A singular or non-positive-definite `M` is [`AnalysisError::NoInertia`]
/// naming the first coordinate whose diagonal entry or pivot fails.
pub fn modes(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    names: &[String],
) -> Result<Vec<Mode>, AnalysisError> {
    Ok(normal_modes(m, c, k, names)?.0)
}

/// The undamped modes (as [`modes`]) and whether they diagonalise the
/// symmetric part of C (Φᵀ C Φ diagonal within 1e-9 relative). Within a
/// repeated ω² (equal within 1e-9 relative) the basis is the one that
/// diagonalises C there, so ζ does not depend on an arbitrary choice.
pub fn normal_modes(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    names: &[String],
) -> Result<(Vec<Mode>, bool), AnalysisError> {
    let n = names.len();
    check_matrix("mass", m, n)?;
    check_matrix("damping", c, n)?;
    check_matrix("stiffness", k, n)?;
    if n == 0 {
        return Ok((Vec::new(), true));
    }
    let mass = symmetric_part(m);
    let damping = symmetric_part(c);
    let stiffness = symmetric_part(k);
    let lower =
        cholesky_lower(&mass, MASS_DIAGONAL_TOLERANCE, MASS_PIVOT_TOLERANCE).map_err(|index| {
            AnalysisError::NoInertia {
                coordinate: names.get(index).cloned().unwrap_or_default(),
            }
        })?;
    // A = L⁻¹ K L⁻ᵀ = L⁻¹ (L⁻¹ K)ᵀ because K is symmetric.
    let left = lower
        .solve_lower_triangular(&stiffness)
        .ok_or(AnalysisError::EigenSolverFailed)?;
    let reduced = lower
        .solve_lower_triangular(&left.transpose())
        .ok_or(AnalysisError::EigenSolverFailed)?;
    let reduced = symmetric_part(&reduced);
    let (eigenvalues, eigenvectors) =
        jacobi_eigen(reduced).ok_or(AnalysisError::EigenSolverFailed)?;

    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eigenvalues[a].total_cmp(&eigenvalues[b]));
    let largest = eigenvalues
        .iter()
        .fold(0.0_f64, |acc, value| acc.max(value.abs()));
    let upper = lower.transpose();
    let snapped = |raw: f64| {
        if raw.abs() <= ZERO_EIGENVALUE_TOLERANCE * largest {
            0.0
        } else {
            raw
        }
    };
    // M-normalised vectors φ = L⁻ᵀ y in ascending order of ω².
    let mut values = Vec::with_capacity(n);
    let mut vectors = DMatrix::<f64>::zeros(n, n);
    for (column, &index) in order.iter().enumerate() {
        values.push(snapped(eigenvalues[index]));
        let reduced_vector: DVector<f64> = eigenvectors.column(index).into_owned();
        let phi = upper
            .solve_upper_triangular(&reduced_vector)
            .ok_or(AnalysisError::EigenSolverFailed)?;
        vectors.set_column(column, &phi);
    }
    // Inside each group of equal ω², rotate to the eigenvectors of Φᵀ C Φ.
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n
            && (values[end] - values[start]).abs()
                <= CLASSICAL_TOLERANCE * largest.max(f64::MIN_POSITIVE)
        {
            end += 1;
        }
        if end - start > 1 {
            let group = vectors.columns(start, end - start).into_owned();
            let block = symmetric_part(&(group.transpose() * &damping * &group));
            if block.amax() > 0.0 {
                let (_, rotation) = jacobi_eigen(block).ok_or(AnalysisError::EigenSolverFailed)?;
                let rotated = &group * rotation;
                vectors.columns_mut(start, end - start).copy_from(&rotated);
            }
        }
        start = end;
    }
    let modal_damping = vectors.transpose() * &damping * &vectors;
    let diagonal_size = (0..n).fold(0.0_f64, |acc, i| acc.max(modal_damping[(i, i)].abs()));
    let off_diagonal = (0..n)
        .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
        .fold(0.0_f64, |acc, (i, j)| acc.max(modal_damping[(i, j)].abs()));
    let diagonalises =
        off_diagonal <= CLASSICAL_TOLERANCE * diagonal_size.max(modal_damping.amax());
    let mut result = Vec::with_capacity(n);
    for (column, &omega_sq) in values.iter().enumerate() {
        let phi: DVector<f64> = vectors.column(column).into_owned();
        result.push(mode_from_vector(omega_sq, &phi, &mass, &damping, names));
    }
    Ok((result, diagonalises))
}

/// Sweeps of the cyclic Jacobi method; it converges quadratically, so a
/// dozen suffice in practice.
const JACOBI_SWEEPS: usize = 100;

/// Eigenvalues and eigenvectors (columns) of a symmetric matrix by the cyclic
/// Jacobi method, accurate to rounding in every eigenpair. (nalgebra's
/// `SymmetricEigen` was found to leave residuals of 1e-7 on 5×5 matrices;
/// see nalgebra issue 1109.) `None` if it does not converge.
fn jacobi_eigen(mut a: DMatrix<f64>) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    let mut vectors = DMatrix::<f64>::identity(n, n);
    let total: f64 = a.iter().map(|value| value * value).sum();
    let target = (f64::EPSILON * f64::EPSILON) * total;
    for _ in 0..JACOBI_SWEEPS {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)] * a[(i, j)])
            .sum();
        if off <= target {
            let values = (0..n).map(|i| a[(i, i)]).collect();
            return Some((values, vectors));
        }
        for p in 0..n {
            for q in (p + 1)..n {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                // Rotation angle φ with cot 2φ = θ; t = tan φ, the smaller root.
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = if theta.abs() > 1e150 {
                    0.5 / theta
                } else {
                    let sign = if theta >= 0.0 { 1.0 } else { -1.0 };
                    sign / (theta.abs() + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                a[(p, q)] = 0.0;
                a[(q, p)] = 0.0;
                for k in 0..n {
                    let (vkp, vkq) = (vectors[(k, p)], vectors[(k, q)]);
                    vectors[(k, p)] = c * vkp - s * vkq;
                    vectors[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
        if a.iter().any(|value| !value.is_finite()) {
            return None;
        }
    }
    None
}

/// Derived quantities of one mode from ω² and its (unnormalised) vector.
fn mode_from_vector(
    omega_sq: f64,
    phi: &DVector<f64>,
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    names: &[String],
) -> Mode {
    let omega_n = (omega_sq >= 0.0).then(|| omega_sq.sqrt());
    let positive_omega = omega_n.filter(|&omega| omega > 0.0);
    let modal_mass = phi.dot(&(mass * phi));
    let modal_damping = phi.dot(&(damping * phi));
    let zeta = positive_omega
        .map(|omega| modal_damping / (2.0 * omega * modal_mass))
        .filter(|zeta| zeta.is_finite());
    let omega_d = match (positive_omega, zeta) {
        (Some(omega), Some(zeta)) if zeta.abs() < 1.0 => Some(omega * (1.0 - zeta * zeta).sqrt()),
        _ => None,
    };
    Mode {
        omega_sq: Some(omega_sq),
        omega_n,
        f_n: omega_n.map(|omega| omega / (2.0 * PI)),
        period: positive_omega.map(|omega| 2.0 * PI / omega),
        zeta,
        omega_d,
        damped_period: damped_period(omega_d),
        damping: zeta.map(DampingClass::from_zeta),
        shape: normalised_shape(phi, names),
        phase: None,
    }
}

/// 2π/ω_d where ω_d > 0.
fn damped_period(omega_d: Option<f64>) -> Option<f64> {
    omega_d.filter(|w| *w > 0.0).map(|w| 2.0 * PI / w)
}

/// Divides by the first component of largest magnitude, so that it is +1,
/// and zeroes components that are rounding noise.
fn normalised_shape(phi: &DVector<f64>, names: &[String]) -> Vec<(String, f64)> {
    let largest = phi.iter().fold(0.0_f64, |acc, value| acc.max(value.abs()));
    let reference = phi
        .iter()
        .copied()
        .find(|value| value.abs() >= (1.0 - SHAPE_TIE_TOLERANCE) * largest)
        .filter(|value| *value != 0.0)
        .unwrap_or(1.0);
    names
        .iter()
        .zip(phi.iter())
        .map(|(name, value)| {
            let scaled = value / reference;
            let cleaned = if scaled.abs() <= SHAPE_ZERO_TOLERANCE {
                0.0
            } else {
                scaled
            };
            (name.clone(), cleaned)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|name| name.to_string()).collect()
    }

    fn one(value: f64) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, value)
    }

    fn close(actual: f64, expected: f64, relative: f64) -> bool {
        (actual - expected).abs() <= relative * expected.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn bolt_matches_closed_forms() {
        let (m, k, c) = (0.0492, 857.8, 0.11);
        let found = modes(&one(m), &one(c), &one(k), &names(&["x"])).unwrap();
        assert_eq!(found.len(), 1);
        let mode = &found[0];
        let omega_n = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        assert!(close(mode.omega_sq.unwrap(), k / m, 1e-14));
        assert!(close(mode.omega_n.unwrap(), omega_n, 1e-14));
        assert!(close(mode.f_n.unwrap(), omega_n / (2.0 * PI), 1e-14));
        assert!(close(mode.period.unwrap(), 2.0 * PI / omega_n, 1e-14));
        assert!(close(mode.zeta.unwrap(), zeta, 1e-13));
        assert!(close(
            mode.omega_d.unwrap(),
            omega_n * (1.0 - zeta * zeta).sqrt(),
            1e-13
        ));
        // The course's numbers: ω_n ≈ 132.04 rad/s, ζ ≈ 0.0085.
        assert!((mode.omega_n.unwrap() - 132.04).abs() < 0.005);
        assert!((mode.zeta.unwrap() - 0.008466).abs() < 1e-6);
        assert_eq!(mode.damping, Some(DampingClass::Underdamped));
        assert_eq!(mode.shape, vec![("x".to_string(), 1.0)]);
    }

    #[test]
    fn two_mass_chain_matches_closed_form() {
        // m = 1, springs k to ground on both sides and k between:
        // ω² = k and 3k, shapes [1, 1] and [1, -1].
        let k = 4.0;
        let m = DMatrix::identity(2, 2);
        let c = DMatrix::from_row_slice(2, 2, &[0.2, 0.0, 0.0, 0.2]);
        let stiffness = DMatrix::from_row_slice(2, 2, &[2.0 * k, -k, -k, 2.0 * k]);
        let found = modes(&m, &c, &stiffness, &names(&["x1", "x2"])).unwrap();
        assert!(close(found[0].omega_sq.unwrap(), k, 1e-13));
        assert!(close(found[1].omega_sq.unwrap(), 3.0 * k, 1e-13));
        assert!(
            (found[0].shape[0].1 - 1.0).abs() < 1e-12 && (found[0].shape[1].1 - 1.0).abs() < 1e-12
        );
        assert_eq!(found[1].shape[0].1, 1.0);
        assert!((found[1].shape[1].1 + 1.0).abs() < 1e-12);
        // Proportional damping C = 0.2 M: ζ = 0.2 / (2 ω).
        assert!(close(found[0].zeta.unwrap(), 0.2 / (2.0 * k.sqrt()), 1e-12));
        assert!(close(
            found[1].zeta.unwrap(),
            0.2 / (2.0 * (3.0 * k).sqrt()),
            1e-12
        ));
    }

    #[test]
    fn negative_and_zero_stiffness_have_no_frequency() {
        let m = DMatrix::identity(2, 2);
        let c = DMatrix::zeros(2, 2);
        let k = DMatrix::from_row_slice(2, 2, &[-9.0, 0.0, 0.0, 0.0]);
        let found = modes(&m, &c, &k, &names(&["a", "b"])).unwrap();
        assert_eq!(found[0].omega_sq, Some(-9.0));
        assert_eq!(found[0].omega_n, None);
        assert_eq!(found[0].f_n, None);
        assert_eq!(found[0].zeta, None);
        assert_eq!(found[0].damping, None);
        assert_eq!(
            found[0].shape,
            vec![("a".to_string(), 1.0), ("b".to_string(), 0.0)]
        );
        assert_eq!(found[1].omega_sq, Some(0.0));
        assert_eq!(found[1].omega_n, Some(0.0));
        assert_eq!(found[1].period, None);
        assert_eq!(found[1].zeta, None);
    }

    #[test]
    fn damping_classes_follow_zeta() {
        let cases = [
            (0.0, DampingClass::Undamped),
            (1.0, DampingClass::Underdamped),
            (4.0, DampingClass::CriticallyDamped),
            (6.0, DampingClass::Overdamped),
            (-1.0, DampingClass::NegativelyDamped),
        ];
        // m = 1, k = 4: c_cr = 4.
        for (c, expected) in cases {
            let found = modes(&one(1.0), &one(c), &one(4.0), &names(&["x"])).unwrap();
            assert_eq!(found[0].damping, Some(expected), "c = {c}");
            assert_eq!(
                found[0].omega_d.is_some(),
                (c / 4.0_f64).abs() < 1.0,
                "c = {c}"
            );
        }
    }

    #[test]
    fn massless_coordinate_is_named() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        let k = DMatrix::identity(2, 2);
        let c = DMatrix::zeros(2, 2);
        assert_eq!(
            modes(&m, &c, &k, &names(&["x", "θ"])),
            Err(AnalysisError::NoInertia {
                coordinate: "θ".to_string()
            })
        );
        // Singular but with positive diagonal: T = ½ m (x' + y')².
        let singular = DMatrix::from_row_slice(2, 2, &[2.0, 2.0, 2.0, 2.0]);
        assert_eq!(
            modes(&singular, &c, &k, &names(&["x", "y"])),
            Err(AnalysisError::NoInertia {
                coordinate: "y".to_string()
            })
        );
    }

    #[test]
    fn serializes_the_spec_keys_in_order() {
        let found = modes(&one(0.0492), &one(0.11), &one(857.8), &names(&["x"])).unwrap();
        let json = serde_json::to_string(&found[0]).unwrap();
        let keys = [
            "\"omega_sq\":",
            "\"omega_n\":",
            "\"f_n\":",
            "\"period\":",
            "\"zeta\":",
            "\"omega_d\":",
            "\"damping\":\"underdamped\"",
            "\"shape\":{\"x\":1.0}",
        ];
        let positions: Vec<usize> = keys
            .iter()
            .map(|key| json.find(key).unwrap_or(usize::MAX))
            .collect();
        assert!(positions.windows(2).all(|pair| pair[0] < pair[1]), "{json}");
        assert!(
            positions.iter().all(|&position| position != usize::MAX),
            "{json}"
        );
        let unstable = modes(&one(1.0), &one(0.0), &one(-1.0), &names(&["x"])).unwrap();
        let json = serde_json::to_string(&unstable[0]).unwrap();
        assert!(
            json.contains("\"omega_n\":null") && json.contains("\"damping\":null"),
            "{json}"
        );
    }

    fn symmetric_positive_definite(n: usize, entries: &[f64], shift: f64) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |i, j| entries[(i * n + j) % entries.len()]);
        &a * a.transpose() + DMatrix::identity(n, n) * shift
    }

    proptest! {
        /// Each mode satisfies K φ = ω² M φ, modes are sorted, shapes are normalised.
        #[test]
        fn modes_solve_the_generalized_problem(
            n in 1usize..6,
            mass_entries in proptest::collection::vec(-2.0f64..2.0, 36),
            stiffness_entries in proptest::collection::vec(-3.0f64..3.0, 36),
        ) {
            let m = symmetric_positive_definite(n, &mass_entries, 0.5);
            let k = DMatrix::from_fn(n, n, |i, j| stiffness_entries[i * n + j] + stiffness_entries[j * n + i]);
            let c = DMatrix::zeros(n, n);
            let labels: Vec<String> = (0..n).map(|i| format!("q{i}")).collect();
            let found = modes(&m, &c, &k, &labels).unwrap();
            prop_assert_eq!(found.len(), n);
            prop_assert!(found.windows(2).all(|pair| pair[0].omega_sq <= pair[1].omega_sq));
            let scale = k.abs().max().max(1.0) * m.abs().max().max(1.0) * 10.0;
            for mode in &found {
                let phi = DVector::from_iterator(n, mode.shape.iter().map(|(_, value)| *value));
                let residual = &k * &phi - &m * &phi * mode.omega_sq.unwrap();
                prop_assert!(residual.amax() <= 1e-12 * scale, "residual {}", residual.amax());
                prop_assert!((phi.amax() - 1.0).abs() < 1e-12);
                prop_assert!(phi.iter().any(|value| *value == 1.0));
            }
        }

        /// For random M (symmetric positive definite), C and K the eigenvalues
        /// are roots of det(M λ² + C λ + K), and each mode's ω_n, ζ give
        /// back one eigenvalue with Im λ > 0 (complex basis) or, for a
        /// classical system, ω_n² is an ω² of K φ = ω² M φ.
        #[test]
        fn modes_reproduce_the_eigenvalues(
            n in 1usize..5,
            mass_entries in proptest::collection::vec(-2.0f64..2.0, 16),
            damping_entries in proptest::collection::vec(-1.0f64..1.0, 16),
            stiffness_entries in proptest::collection::vec(-3.0f64..3.0, 16),
        ) {
            let a = DMatrix::from_fn(n, n, |i, j| mass_entries[i * 4 + j]);
            let m = &a * a.transpose() + DMatrix::identity(n, n) * 0.5;
            let c = DMatrix::from_fn(n, n, |i, j| damping_entries[i * 4 + j]);
            let k = DMatrix::from_fn(n, n, |i, j| stiffness_entries[i * 4 + j]);
            let labels: Vec<String> = (0..n).map(|i| format!("q{i}")).collect();
            let eigen = crate::analysis::stability::state_eigen(&m, &c, &k).unwrap();
            let (basis, _, found) = modal_analysis(&m, &c, &k, &labels, &eigen).unwrap();
            let to_complex = |x: &DMatrix<f64>| x.map(|v| num_complex::Complex64::new(v, 0.0));
            for lambda in &eigen.values {
                let q = to_complex(&m) * (lambda * lambda) + to_complex(&c) * *lambda + to_complex(&k);
                let smallest = q.singular_values().min();
                let size = m.amax() * lambda.norm_sqr() + c.amax() * lambda.norm() + k.amax();
                prop_assert!(smallest <= 1e-8 * size, "λ = {}: σ_min = {}", lambda, smallest);
            }
            // One coordinate is always classical; several random ones never are.
            prop_assert_eq!(basis == ModalBasis::Normal, n == 1);
            if basis == ModalBasis::Complex {
                let pairs = eigen.values.iter().filter(|v| v.im > 0.0).count();
                prop_assert_eq!(found.len(), pairs);
            }
            for mode in &found {
                let (Some(omega), Some(zeta)) = (mode.omega_n, mode.zeta) else {
                    continue;
                };
                if omega == 0.0 || zeta.abs() >= 1.0 {
                    continue;
                }
                let lambda = num_complex::Complex64::new(-zeta * omega, omega * (1.0 - zeta * zeta).max(0.0).sqrt());
                prop_assert!(
                    eigen.values.iter().any(|v| (v - lambda).norm() <= 1e-9 * omega.max(1e-12)),
                    "mode ω_n = {}, ζ = {} is no eigenvalue", omega, zeta
                );
                prop_assert!((mode.omega_d.unwrap() - lambda.im).abs() <= 1e-9 * omega);
            }
        }
    }
}
