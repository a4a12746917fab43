//! The mechanical systems of the integrator tests: a constant mass matrix
//! and forces of q and the friction signs, each test giving only those.

use super::{MechanicalSystem, NumericError};

/// Forces `f(q, signs, out)` of a test system.
type Forces = Box<dyn FnMut(&[f64], &[f64], &mut [f64])>;

/// M q'' = f(q, signs) with M constant.
pub(crate) struct ConstantMass {
    /// Row-major n×n mass matrix.
    mass: Vec<f64>,
    /// Which coordinates carry Coulomb friction; its length is n.
    friction: Vec<bool>,
    forces: Forces,
}

impl ConstantMass {
    /// A system of `friction.len()` coordinates.
    pub(crate) fn new(
        mass: &[f64],
        friction: &[bool],
        forces: impl FnMut(&[f64], &[f64], &mut [f64]) + 'static,
    ) -> ConstantMass {
        ConstantMass {
            mass: mass.to_vec(),
            friction: friction.to_vec(),
            forces: Box::new(forces),
        }
    }
}

impl MechanicalSystem for ConstantMass {
    fn n(&self) -> usize {
        self.friction.len()
    }

    fn mass_matrix(
        &mut self,
        _t: f64,
        _q: &[f64],
        _v: &[f64],
        m: &mut [f64],
    ) -> Result<(), NumericError> {
        m.copy_from_slice(&self.mass);
        Ok(())
    }

    fn forces(
        &mut self,
        _t: f64,
        q: &[f64],
        _v: &[f64],
        signs: &[f64],
        f: &mut [f64],
    ) -> Result<(), NumericError> {
        (self.forces)(q, signs, f);
        Ok(())
    }

    fn friction(&self) -> &[bool] {
        &self.friction
    }
}
