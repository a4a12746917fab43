//! The adapter from a [`MechanicalSystem`] M(q) q'' = f(t, q, v, σ) to a
//! first-order [`OdeSystem`] on `[q, v]`, with each Coulomb contact either
//! slipping (its sign σ_k fixed at ±1) or stuck. A stuck contact is the
//! constraint c_k·q'' = 0 (its relative velocity w_k = c_k·q' + b_k held)
//! with its friction multiplier σ_k unknown: with the stuck set S, u =
//! M⁻¹f(σ_S = 0), Y = M⁻¹G_S (G_S the contacts' forces per unit sign), the
//! multipliers solve (C_S Y) σ_S = −C_S u and q'' = u + Y σ_S. The reduced
//! system is thus the mass-matrix form with the constraints eliminated
//! through their Schur complement, one small solve per evaluation; no
//! storage is allocated per evaluation.

use super::{
    Contact, EvaluationError, MechanicalSystem, NumericError, OdeSystem, OptionsError,
    check_state_length,
};

/// A pivot whose square is below this fraction of its diagonal entry of M
/// marks the mass matrix as numerically singular.
const SINGULAR_PIVOT: f64 = 1e-12;
/// A pivot of a dense solve below this fraction of the largest entry marks
/// the matrix as singular.
const SINGULAR_DENSE: f64 = 1e-12;

/// The state of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ContactMode {
    /// Slipping with the sign of its relative velocity held at ±1.
    Slip(f64),
    /// Stuck: its relative velocity held, its friction force solved for.
    Stick,
}

/// Solves `a x = b` in place (`a` row-major m×m, overwritten; the answer in
/// `b`) by Gaussian elimination with partial pivoting. False when `a` is
/// singular (a pivot below [`SINGULAR_DENSE`] of the largest entry).
pub(crate) fn solve_dense(a: &mut [f64], b: &mut [f64], m: usize) -> bool {
    if a.len() != m * m || b.len() != m {
        return false;
    }
    let largest = a.iter().fold(0.0f64, |x, y| x.max(y.abs()));
    if !(largest > 0.0 && largest.is_finite()) {
        return m == 0;
    }
    for column in 0..m {
        let Some(pivot_row) = (column..m)
            .max_by(|&i, &j| a[i * m + column].abs().total_cmp(&a[j * m + column].abs()))
        else {
            return false;
        };
        let pivot = a[pivot_row * m + column];
        if pivot.is_nan() || pivot.abs() <= SINGULAR_DENSE * largest {
            return false;
        }
        if pivot_row != column {
            for j in 0..m {
                a.swap(column * m + j, pivot_row * m + j);
            }
            b.swap(column, pivot_row);
        }
        for row in column + 1..m {
            let factor = a[row * m + column] / pivot;
            if factor != 0.0 {
                for j in column..m {
                    a[row * m + j] -= factor * a[column * m + j];
                }
                b[row] -= factor * b[column];
            }
        }
    }
    for row in (0..m).rev() {
        let mut sum = b[row];
        for j in row + 1..m {
            sum -= a[row * m + j] * b[j];
        }
        b[row] = sum / a[row * m + row];
    }
    b.iter().all(|x| x.is_finite())
}

/// A [`MechanicalSystem`] seen as an [`OdeSystem`] with state `[q, v]`:
/// q' = v, q'' from the mass-matrix form with the current contact modes.
pub struct MechanicalOde<'s> {
    sys: &'s mut dyn MechanicalSystem,
    n: usize,
    contacts: Vec<Contact>,
    modes: Vec<ContactMode>,
    /// The sign input of each contact: ±1 slipping, 0 stuck.
    signs: Vec<f64>,
    mass: Vec<f64>,
    /// The Cholesky factor L of the last mass matrix (lower, row-major).
    factor: Vec<f64>,
    force: Vec<f64>,
    /// Forces per unit sign, contact k at `[k*n..(k+1)*n]`.
    contact_force: Vec<f64>,
    acceleration: Vec<f64>,
    /// The stuck contacts of the last evaluation.
    stuck: Vec<usize>,
    /// M⁻¹ g_k of each stuck contact, column j at `[j*n..(j+1)*n]`.
    responses: Vec<f64>,
    schur: Vec<f64>,
    multiplier_work: Vec<f64>,
    /// σ_k of each stuck contact at the last evaluation (0 when slipping).
    multipliers: Vec<f64>,
    /// The largest |σ_k| since [`MechanicalOde::reset_peaks`].
    peaks: Vec<f64>,
}

impl<'s> MechanicalOde<'s> {
    /// Wraps `sys`; every contact starts stuck. Fails with
    /// [`OptionsError::ContactDirection`] (in
    /// [`NumericError::InvalidOptions`]) when a contact's direction does not
    /// have `sys.n()` entries.
    pub fn new(sys: &'s mut dyn MechanicalSystem) -> Result<Self, NumericError> {
        let n = sys.n();
        let contacts = sys.contacts().to_vec();
        if let Some(bad) = contacts.iter().find(|c| c.direction.len() != n) {
            return Err(OptionsError::ContactDirection {
                coordinates: n,
                label: bad.label.clone(),
                coefficients: bad.direction.len(),
            }
            .into());
        }
        let count = contacts.len();
        Ok(MechanicalOde {
            sys,
            n,
            contacts,
            modes: vec![ContactMode::Stick; count],
            signs: vec![0.0; count],
            mass: vec![0.0; n * n],
            factor: vec![0.0; n * n],
            force: vec![0.0; n],
            contact_force: vec![0.0; n * count],
            acceleration: vec![0.0; n],
            stuck: Vec::with_capacity(count),
            responses: vec![0.0; n * count],
            schur: vec![0.0; count * count],
            multiplier_work: vec![0.0; count],
            multipliers: vec![0.0; count],
            peaks: vec![0.0; count],
        })
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The contacts of the system.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The current mode of each contact.
    pub(crate) fn modes(&self) -> &[ContactMode] {
        &self.modes
    }

    /// Sets the mode of contact `k`.
    pub(crate) fn set_mode(&mut self, k: usize, mode: ContactMode) {
        if let (Some(slot), Some(sign)) = (self.modes.get_mut(k), self.signs.get_mut(k)) {
            *slot = mode;
            *sign = match mode {
                ContactMode::Slip(s) => s,
                ContactMode::Stick => 0.0,
            };
        }
    }

    /// The friction multiplier σ_k of each stuck contact at the last evaluation.
    pub(crate) fn multipliers(&self) -> &[f64] {
        &self.multipliers
    }

    /// The largest |σ_k| of each stuck contact since the last reset.
    pub(crate) fn peaks(&self) -> &[f64] {
        &self.peaks
    }

    /// Forgets the peaks of the multipliers.
    pub(crate) fn reset_peaks(&mut self) {
        self.peaks.fill(0.0);
    }

    /// The state `[q, v]` as one vector, for error reports.
    fn state(q: &[f64], v: &[f64]) -> Vec<f64> {
        q.iter().chain(v).copied().collect()
    }

    /// Factors the mass matrix at (t, q, v) into `self.factor`.
    fn factor_mass(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<(), NumericError> {
        let n = self.n;
        self.sys.mass_matrix(t, q, v, &mut self.mass)?;
        if !self.mass.iter().all(|x| x.is_finite()) {
            return Err(NumericError::NonFinite {
                t,
                state: Self::state(q, v),
            });
        }
        let l = &mut self.factor;
        l.copy_from_slice(&self.mass);
        for j in 0..n {
            let mut d = l[j * n + j];
            for k in 0..j {
                d -= l[j * n + k] * l[j * n + k];
            }
            if !(d > SINGULAR_PIVOT * self.mass[j * n + j] && d.is_finite() && d > 0.0) {
                return Err(NumericError::SingularMassMatrix {
                    t,
                    state: Self::state(q, v),
                });
            }
            let d = d.sqrt();
            l[j * n + j] = d;
            for i in (j + 1)..n {
                let mut s = l[i * n + j];
                for k in 0..j {
                    s -= l[i * n + k] * l[j * n + k];
                }
                l[i * n + j] = s / d;
            }
        }
        Ok(())
    }

    /// Solves M x = b in place with the last factor.
    fn solve_mass(factor: &[f64], n: usize, b: &mut [f64]) {
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= factor[i * n + k] * b[k];
            }
            b[i] = s / factor[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in (i + 1)..n {
                s -= factor[k * n + i] * b[k];
            }
            b[i] = s / factor[i * n + i];
        }
    }

    /// Factors M, evaluates f with the current signs into `self.force` and
    /// solves u = M⁻¹ f into `self.acceleration`; with `responses` also the
    /// contact forces and M⁻¹ g_k of every contact in `self.stuck`.
    fn free_motion(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        responses: bool,
    ) -> Result<(), NumericError> {
        let n = self.n;
        self.factor_mass(t, q, v)?;
        self.sys.forces(t, q, v, &self.signs, &mut self.force)?;
        if !self.force.iter().all(|x| x.is_finite()) {
            return Err(NumericError::NonFinite {
                t,
                state: Self::state(q, v),
            });
        }
        self.acceleration.copy_from_slice(&self.force);
        Self::solve_mass(&self.factor, n, &mut self.acceleration);
        if responses && !self.stuck.is_empty() {
            self.sys.contact_forces(t, q, v, &mut self.contact_force)?;
            if !self.contact_force.iter().all(|x| x.is_finite()) {
                return Err(NumericError::NonFinite {
                    t,
                    state: Self::state(q, v),
                });
            }
            for (j, &k) in self.stuck.iter().enumerate() {
                let column = &mut self.responses[j * n..(j + 1) * n];
                column.copy_from_slice(&self.contact_force[k * n..(k + 1) * n]);
                Self::solve_mass(&self.factor, n, column);
            }
        }
        Ok(())
    }

    /// c_k · x.
    fn along(&self, k: usize, x: &[f64]) -> f64 {
        self.contacts[k]
            .direction
            .iter()
            .zip(x)
            .map(|(c, x)| c * x)
            .sum()
    }

    /// The accelerations with the current modes into `self.acceleration`,
    /// and the multipliers of the stuck contacts.
    fn solve_accelerations(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<(), NumericError> {
        let n = self.n;
        self.stuck.clear();
        self.stuck.extend(
            self.modes
                .iter()
                .enumerate()
                .filter(|(_, m)| **m == ContactMode::Stick)
                .map(|(k, _)| k),
        );
        self.free_motion(t, q, v, true)?;
        let m = self.stuck.len();
        if m == 0 {
            return Ok(());
        }
        for i in 0..m {
            let ki = self.stuck[i];
            for j in 0..m {
                let value = self.along(ki, &self.responses[j * n..(j + 1) * n]);
                self.schur[i * m + j] = value;
            }
            self.multiplier_work[i] = -self.along(ki, &self.acceleration);
        }
        if !solve_dense(&mut self.schur[..m * m], &mut self.multiplier_work[..m], m) {
            let contacts = self
                .stuck
                .iter()
                .map(|&k| self.contacts[k].label.clone())
                .collect();
            return Err(NumericError::Evaluation {
                t,
                cause: EvaluationError::StuckContactsDependent { contacts },
            });
        }
        for j in 0..m {
            let sigma = self.multiplier_work[j];
            for i in 0..n {
                self.acceleration[i] += sigma * self.responses[j * n + i];
            }
            let k = self.stuck[j];
            self.multipliers[k] = sigma;
            self.peaks[k] = self.peaks[k].max(sigma.abs());
        }
        // Only once every multiplier is in: a coordinate held by a stuck
        // contact of its own gets exactly zero (its velocity stays what the
        // stick set it to); the constraint already makes it zero to rounding.
        for &k in &self.stuck {
            if let Some(i) = self.contacts[k].single_coordinate() {
                self.acceleration[i] = 0.0;
            }
        }
        Ok(())
    }

    /// Evaluates the accelerations and multipliers at state `y` with the
    /// current modes.
    pub(crate) fn evaluate(&mut self, t: f64, y: &[f64]) -> Result<(), NumericError> {
        let n = self.n;
        if y.len() != 2 * n {
            return Err(OptionsError::StateLength {
                length: y.len(),
                coordinates: n,
            }
            .into());
        }
        let (q, v) = y.split_at(n);
        self.solve_accelerations(t, q, v)
    }

    /// The stick problem of the contacts `zero` (all at zero relative
    /// velocity at `y`, the others slipping with their current signs):
    /// ẇ_zero = W σ_zero + r. Returns (W row-major, r). The modes are left
    /// as they were.
    pub(crate) fn stick_problem(
        &mut self,
        t: f64,
        y: &[f64],
        zero: &[usize],
    ) -> Result<(Vec<f64>, Vec<f64>), NumericError> {
        let n = self.n;
        if y.len() != 2 * n || zero.iter().any(|&k| k >= self.contacts.len()) {
            return Err(OptionsError::StickProblem.into());
        }
        let (q, v) = y.split_at(n);
        let saved = self.signs.clone();
        for &k in zero {
            self.signs[k] = 0.0;
        }
        self.stuck.clear();
        self.stuck.extend_from_slice(zero);
        let result = self.free_motion(t, q, v, true);
        self.signs = saved;
        result?;
        let m = zero.len();
        let mut w = vec![0.0; m * m];
        let mut r = vec![0.0; m];
        for (i, &ki) in zero.iter().enumerate() {
            for j in 0..m {
                w[i * m + j] = self.along(ki, &self.responses[j * n..(j + 1) * n]);
            }
            r[i] = self.along(ki, &self.acceleration);
        }
        Ok((w, r))
    }

    /// Sets the relative velocity of each contact in `set` to zero by the
    /// smallest change of v in the kinetic-energy metric (an impulse along
    /// the constraints); contacts that move one coordinate alone get it
    /// exactly. Dependent constraints are left to the exact settings.
    pub(crate) fn project(
        &mut self,
        t: f64,
        y: &mut [f64],
        set: &[usize],
    ) -> Result<(), NumericError> {
        let n = self.n;
        if y.len() != 2 * n || set.is_empty() {
            return Ok(());
        }
        let m = set.len();
        {
            let (q, v) = y.split_at(n);
            self.factor_mass(t, q, v)?;
        }
        // Columns M⁻¹ c_k.
        let mut columns = vec![0.0; n * m];
        for (j, &k) in set.iter().enumerate() {
            let column = &mut columns[j * n..(j + 1) * n];
            column.copy_from_slice(&self.contacts[k].direction);
            Self::solve_mass(&self.factor, n, column);
        }
        let mut gram = vec![0.0; m * m];
        let mut residual = vec![0.0; m];
        for (i, &ki) in set.iter().enumerate() {
            for j in 0..m {
                gram[i * m + j] = self.along(ki, &columns[j * n..(j + 1) * n]);
            }
            residual[i] = self.contacts[ki].velocity(&y[n..]);
        }
        if solve_dense(&mut gram, &mut residual, m) {
            for j in 0..m {
                for i in 0..n {
                    y[n + i] -= residual[j] * columns[j * n + i];
                }
            }
        }
        for &k in set {
            let contact = &self.contacts[k];
            if let Some(i) = contact.single_coordinate() {
                y[n + i] = -contact.offset / contact.direction[i];
            }
        }
        Ok(())
    }
}

impl OdeSystem for MechanicalOde<'_> {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        let n = self.n;
        check_state_length(n, y, dy)?;
        let (q, v) = y.split_at(n);
        self.solve_accelerations(t, q, v)?;
        let (dq, dv) = dy.split_at_mut(n);
        dq.copy_from_slice(v);
        dv.copy_from_slice(&self.acceleration);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::numeric::test_systems::ConstantMass;

    /// Two masses with the mass matrix `mass`, one contact on x1 and forces
    /// [1 − 0.5 σ, 2].
    fn coupled(mass: [f64; 4]) -> ConstantMass {
        ConstantMass::new(&mass, &[&[1.0, 0.0]], |_q, signs, f| {
            f[0] = 1.0 - 0.5 * signs[0];
            f[1] = 2.0;
        })
    }

    #[test]
    fn solves_free_and_stuck_systems() -> Result<(), NumericError> {
        let mut system = coupled([2.0, 1.0, 1.0, 3.0]);
        let mut ode = MechanicalOde::new(&mut system)?;
        ode.set_mode(0, ContactMode::Slip(0.0));
        let mut dy = [0.0; 4];
        ode.rhs(0.0, &[0.0, 0.0, 0.5, -1.0], &mut dy)?;
        // [[2,1],[1,3]] a = [1, 2] -> a = [1/5, 3/5].
        assert!((dy[2] - 0.2).abs() < 1e-15 && (dy[3] - 0.6).abs() < 1e-15);
        assert_eq!(&dy[..2], &[0.5, -1.0]);
        // Stuck x1: a1 = 0 needs M a = f + σ g with g = [−0.5, 0]:
        // a2 = 2/3, 2·0 + 1·(2/3) = 1 − 0.5σ → σ = 2/3.
        ode.set_mode(0, ContactMode::Stick);
        ode.rhs(0.0, &[0.0, 0.0, 0.0, 0.0], &mut dy)?;
        assert_eq!(dy[2], 0.0);
        assert!((dy[3] - 2.0 / 3.0).abs() < 1e-15);
        assert!((ode.multipliers()[0] - 2.0 / 3.0).abs() < 1e-15);
        let (w, r) = ode.stick_problem(0.0, &[0.0; 4], &[0])?;
        // ẇ = a1 = (M⁻¹(f0 + σ g))_1: M⁻¹ = [[3,−1],[−1,2]]/5.
        assert!((r[0] - (3.0 - 2.0) / 5.0).abs() < 1e-15);
        assert!((w[0] - (-1.5 / 5.0)).abs() < 1e-15);
        Ok(())
    }

    #[test]
    fn two_stuck_contacts_sharing_a_coordinate_hold_both() -> Result<(), NumericError> {
        // A block on the ground (contact x1') under a block (contact
        // x1' − x2'): f = [−1, 1] + σ_g [−2, 0] + σ_j [−2, 2], M = diag(1, 0.5).
        // Both stuck: a = 0 with σ_j = −1/2 (top block) and σ_g = 0.
        let mut system = ConstantMass::new(
            &[1.0, 0.0, 0.0, 0.5],
            &[&[1.0, 0.0], &[1.0, -1.0]],
            |_q, s, f| {
                f[0] = -1.0 - 2.0 * s[0] - 2.0 * s[1];
                f[1] = 1.0 + 2.0 * s[1];
            },
        );
        let mut ode = MechanicalOde::new(&mut system)?;
        let mut dy = [0.0; 4];
        ode.rhs(0.0, &[0.0; 4], &mut dy)?;
        assert_eq!(dy[2], 0.0);
        assert!(dy[3].abs() < 1e-15, "{dy:?}");
        assert!(ode.multipliers()[0].abs() < 1e-15);
        assert!((ode.multipliers()[1] + 0.5).abs() < 1e-15);
        Ok(())
    }

    #[test]
    fn singular_mass_matrix_is_an_error() -> Result<(), NumericError> {
        for mass in [[1.0, 1.0, 1.0, 1.0], [1.0, 0.0, 0.0, -1.0], [0.0; 4]] {
            let mut system = coupled(mass);
            let mut ode = MechanicalOde::new(&mut system)?;
            let mut dy = [0.0; 4];
            let result = ode.rhs(2.0, &[0.0; 4], &mut dy);
            assert!(
                matches!(result, Err(NumericError::SingularMassMatrix { t, .. }) if t == 2.0),
                "{mass:?}: {result:?}"
            );
        }
        Ok(())
    }

    #[test]
    fn dense_solve_agrees_with_the_product_and_refuses_singular_matrices() {
        let matrix = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| matrix[i * 3 + j] * x[j]).sum())
            .collect();
        let mut a = matrix.to_vec();
        assert!(solve_dense(&mut a, &mut b, 3));
        for (found, expected) in b.iter().zip(x) {
            assert!((found - expected).abs() < 1e-14);
        }
        let mut singular = [1.0, 2.0, 2.0, 4.0];
        assert!(!solve_dense(&mut singular, &mut [1.0, 2.0], 2));
    }

    #[test]
    fn size_mismatches_are_typed_option_errors() {
        let prefix = "invalid simulation options: ";
        let mut crooked = ConstantMass::new(&[1.0], &[&[1.0, 0.0]], |_q, _signs, f| f[0] = 0.0);
        let error = MechanicalOde::new(&mut crooked)
            .err()
            .expect("a direction of 2 coefficients for 1 coordinate");
        assert_eq!(
            error,
            NumericError::InvalidOptions(OptionsError::ContactDirection {
                coordinates: 1,
                label: "w0".to_string(),
                coefficients: 2
            })
        );
        assert_eq!(
            error.to_string(),
            format!("{prefix}the system has 1 coordinates but contact sign(w0) has 2 coefficients")
        );
        let mut g = [0.0; 1];
        let error = coupled([2.0, 1.0, 1.0, 3.0])
            .contact_forces(0.0, &[0.0; 2], &[0.0; 2], &mut g)
            .expect_err("one entry for a contact of two coordinates");
        assert_eq!(
            error,
            NumericError::InvalidOptions(OptionsError::ContactForces {
                entries: 1,
                contacts: 1
            })
        );
        assert_eq!(
            error.to_string(),
            format!("{prefix}1 contact force entries for 1 contacts")
        );
        let mut system = coupled([2.0, 1.0, 1.0, 3.0]);
        let Ok(mut ode) = MechanicalOde::new(&mut system) else {
            panic!("a valid system");
        };
        assert_eq!(
            ode.evaluate(0.0, &[0.0; 3]),
            Err(NumericError::InvalidOptions(OptionsError::StateLength {
                length: 3,
                coordinates: 2
            }))
        );
        let error = ode
            .stick_problem(0.0, &[0.0; 4], &[1])
            .expect_err("contact 1 of one contact");
        assert_eq!(
            error,
            NumericError::InvalidOptions(OptionsError::StickProblem)
        );
        assert_eq!(
            error.to_string(),
            format!("{prefix}a stick problem of an unknown contact or state")
        );
    }
}
