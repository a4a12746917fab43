//! The mechanical systems of the integrator tests: a constant mass matrix,
//! forces of q and the contact signs, and the contacts' directions, each
//! test giving only those.

use super::{Contact, MechanicalSystem, NumericError};

/// Forces `f(q, signs, out)` of a test system.
type Forces = Box<dyn FnMut(&[f64], &[f64], &mut [f64])>;

/// M q'' = f(q, signs) with M constant.
pub(crate) struct ConstantMass {
    /// Row-major n×n mass matrix.
    mass: Vec<f64>,
    n: usize,
    contacts: Vec<Contact>,
    forces: Forces,
}

impl ConstantMass {
    /// A system with the row-major mass matrix `mass` (n² entries) and one
    /// contact per entry of `directions` (relative velocity direction·v).
    pub(crate) fn new(
        mass: &[f64],
        directions: &[&[f64]],
        forces: impl FnMut(&[f64], &[f64], &mut [f64]) + 'static,
    ) -> ConstantMass {
        let n = (mass.len() as f64).sqrt().round() as usize;
        ConstantMass {
            mass: mass.to_vec(),
            n,
            contacts: directions
                .iter()
                .enumerate()
                .map(|(k, d)| Contact {
                    direction: d.to_vec(),
                    offset: 0.0,
                    label: format!("w{k}"),
                })
                .collect(),
            forces: Box::new(forces),
        }
    }

    /// Sets the constant parts of the contacts' relative velocities.
    pub(crate) fn with_offsets(mut self, offsets: &[f64]) -> ConstantMass {
        for (contact, &offset) in self.contacts.iter_mut().zip(offsets) {
            contact.offset = offset;
        }
        self
    }
}

impl MechanicalSystem for ConstantMass {
    fn n(&self) -> usize {
        self.n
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

    fn contacts(&self) -> &[Contact] {
        &self.contacts
    }
}
