//! The adapter from a [`MechanicalSystem`] M(q) q'' = f(t, q, v) to a
//! first-order [`OdeSystem`] on `[q, v]`, solving for q'' with a Cholesky
//! factorisation on preallocated storage, optionally with some coordinates
//! held at rest (friction sticking) and fixed friction signs.

use nalgebra::{Cholesky, DMatrix, DVector};

use super::{MechanicalSystem, NumericError, OdeSystem, check_state_length};

/// A pivot whose square is below this fraction of its diagonal entry of M
/// marks the mass matrix as numerically singular.
const SINGULAR_PIVOT: f64 = 1e-12;

/// A [`MechanicalSystem`] seen as an [`OdeSystem`] with state `[q, v]`:
/// q' = v, M(q) v' = f(t, q, v). Held coordinates (see the friction driver)
/// have q' = v' = 0 and the others solve the reduced system
/// M_ff a_f = f_f. Evaluations allocate nothing once each size of the
/// free set has been used once.
pub struct MechanicalOde<'s> {
    sys: &'s mut dyn MechanicalSystem,
    n: usize,
    friction: Vec<bool>,
    signs: Vec<f64>,
    held: Vec<bool>,
    mass: Vec<f64>,
    force: Vec<f64>,
    force_other: Vec<f64>,
    acceleration: Vec<f64>,
    free: Vec<usize>,
    /// Storage of the reduced system M_ff a_f = f_f, one per size of the
    /// free set (index = size), allocated on first use.
    workspaces: Vec<(DMatrix<f64>, DVector<f64>)>,
}

impl<'s> MechanicalOde<'s> {
    /// Wraps `sys`; every friction sign starts at 0 and no coordinate is held.
    /// Fails with [`NumericError::InvalidOptions`] when `sys.friction()` does
    /// not have `sys.n()` entries.
    pub fn new(sys: &'s mut dyn MechanicalSystem) -> Result<Self, NumericError> {
        let n = sys.n();
        let friction = sys.friction().to_vec();
        if friction.len() != n {
            return Err(NumericError::InvalidOptions(format!(
                "the system has {n} coordinates but {} friction flags",
                friction.len()
            )));
        }
        Ok(MechanicalOde {
            sys,
            n,
            friction,
            signs: vec![0.0; n],
            held: vec![false; n],
            mass: vec![0.0; n * n],
            force: vec![0.0; n],
            force_other: vec![0.0; n],
            acceleration: vec![0.0; n],
            free: Vec::with_capacity(n),
            workspaces: (0..=n)
                .map(|_| (DMatrix::zeros(0, 0), DVector::zeros(0)))
                .collect(),
        })
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Which coordinates carry Coulomb friction.
    pub fn friction(&self) -> &[bool] {
        &self.friction
    }

    /// Sets the sign that replaces sign(v_i) in the forces (friction coordinates only).
    pub(crate) fn set_sign(&mut self, index: usize, sign: f64) {
        if let Some(slot) = self.signs.get_mut(index) {
            *slot = sign;
        }
    }

    /// Holds coordinate `index` at rest (or releases it).
    pub(crate) fn set_held(&mut self, index: usize, held: bool) {
        if let Some(slot) = self.held.get_mut(index) {
            *slot = held;
        }
    }

    /// The accelerations of the last evaluation.
    pub(crate) fn acceleration(&self) -> &[f64] {
        &self.acceleration
    }

    /// The state `[q, v]` as one vector, for error reports.
    fn state(q: &[f64], v: &[f64]) -> Vec<f64> {
        q.iter().chain(v).copied().collect()
    }

    /// Evaluates M and f with the current signs and solves for the
    /// accelerations (0 for held coordinates) into `self.acceleration`.
    fn solve_accelerations(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<(), NumericError> {
        let n = self.n;
        self.sys.mass_matrix(t, q, v, &mut self.mass)?;
        self.sys.forces(t, q, v, &self.signs, &mut self.force)?;
        if !self.mass.iter().chain(&self.force).all(|x| x.is_finite()) {
            return Err(NumericError::NonFinite {
                t,
                state: Self::state(q, v),
            });
        }
        self.free.clear();
        self.free.extend((0..n).filter(|&i| !self.held[i]));
        let free_count = self.free.len();
        let Some((reduced, reduced_rhs)) = self.workspaces.get_mut(free_count) else {
            return Err(NumericError::InvalidOptions(format!(
                "{free_count} free coordinates of {n}"
            )));
        };
        if reduced.nrows() != free_count {
            *reduced = DMatrix::zeros(free_count, free_count);
            *reduced_rhs = DVector::zeros(free_count);
        }
        for (row, &i) in self.free.iter().enumerate() {
            for (column, &j) in self.free.iter().enumerate() {
                reduced[(row, column)] = self.mass[i * n + j];
            }
            reduced_rhs[row] = self.force[i];
        }
        let matrix = std::mem::replace(reduced, DMatrix::zeros(0, 0));
        let singular = || NumericError::SingularMassMatrix {
            t,
            state: Self::state(q, v),
        };
        let cholesky = Cholesky::new(matrix).ok_or_else(singular)?;
        let well_conditioned = self.free.iter().enumerate().all(|(row, &i)| {
            let pivot = cholesky.l_dirty()[(row, row)];
            pivot * pivot > SINGULAR_PIVOT * self.mass[i * n + i]
        });
        cholesky.solve_mut(reduced_rhs);
        *reduced = cholesky.unpack_dirty();
        if !well_conditioned {
            return Err(singular());
        }
        self.acceleration.fill(0.0);
        for (row, &i) in self.free.iter().enumerate() {
            self.acceleration[i] = reduced_rhs[row];
        }
        Ok(())
    }

    /// The friction reaction λ_i = (M a)_i − f_i(signs[i] = 0) needed to
    /// hold coordinate `index` at rest (with the coordinates already held),
    /// and the friction capacity |f_i(signs[i] = +1) − f_i(signs[i] = 0)|.
    /// Leaves the signs and the held set as they were.
    pub(crate) fn reaction(
        &mut self,
        t: f64,
        y: &[f64],
        index: usize,
    ) -> Result<(f64, f64), NumericError> {
        let (Some(&held), Some(&sign)) = (self.held.get(index), self.signs.get(index)) else {
            return Err(NumericError::InvalidOptions(format!(
                "no coordinate {index}"
            )));
        };
        self.held[index] = true;
        self.signs[index] = 0.0;
        let result = self.reaction_held(t, y, index);
        self.held[index] = held;
        self.signs[index] = sign;
        result
    }

    /// [`MechanicalOde::reaction`] with `index` already held and its sign 0.
    fn reaction_held(
        &mut self,
        t: f64,
        y: &[f64],
        index: usize,
    ) -> Result<(f64, f64), NumericError> {
        let n = self.n;
        let (q, v) = y.split_at(n);
        self.solve_accelerations(t, q, v)?;
        let inertia: f64 = (0..n)
            .map(|j| self.mass[index * n + j] * self.acceleration[j])
            .sum();
        let free_force = self.force[index];
        self.signs[index] = 1.0;
        self.sys
            .forces(t, q, v, &self.signs, &mut self.force_other)?;
        let capacity = (self.force_other[index] - free_force).abs();
        let reaction = inertia - free_force;
        if !(reaction.is_finite() && capacity.is_finite()) {
            return Err(NumericError::NonFinite {
                t,
                state: y.to_vec(),
            });
        }
        Ok((reaction, capacity))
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
        for i in 0..n {
            dq[i] = if self.held[i] { 0.0 } else { v[i] };
        }
        dv.copy_from_slice(&self.acceleration);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::numeric::test_systems::ConstantMass;

    /// Two masses with the mass matrix `mass`, friction on x1 only, and
    /// forces [1 − 0.5 sign(x1'), 2].
    fn coupled(mass: [f64; 4]) -> ConstantMass {
        ConstantMass::new(&mass, &[true, false], |_q, signs, f| {
            f[0] = 1.0 - 0.5 * signs[0];
            f[1] = 2.0;
        })
    }

    #[test]
    fn solves_full_and_reduced_systems() -> Result<(), NumericError> {
        let mut system = coupled([2.0, 1.0, 1.0, 3.0]);
        let mut ode = MechanicalOde::new(&mut system)?;
        let mut dy = [0.0; 4];
        ode.rhs(0.0, &[0.0, 0.0, 0.5, -1.0], &mut dy)?;
        // [[2,1],[1,3]] a = [1, 2] -> a = [1/5, 3/5].
        assert!((dy[2] - 0.2).abs() < 1e-15 && (dy[3] - 0.6).abs() < 1e-15);
        assert_eq!(&dy[..2], &[0.5, -1.0]);
        // Holding x1: a1 = 0, 3 a2 = 2; λ1 = (M a)_1 − f_1 = 2/3 − 1; capacity 0.5.
        let (reaction, capacity) = ode.reaction(0.0, &[0.0, 0.0, 0.0, 0.0], 0)?;
        assert!((reaction - (2.0 / 3.0 - 1.0)).abs() < 1e-15);
        assert!((capacity - 0.5).abs() < 1e-15);
        ode.set_held(0, true);
        ode.rhs(0.0, &[0.0, 0.0, 0.0, 0.0], &mut dy)?;
        assert_eq!(dy[2], 0.0);
        assert!((dy[3] - 2.0 / 3.0).abs() < 1e-15);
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
}
