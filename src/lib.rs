//! vib: mechanical vibrations from energies.
//!
//! A `.vib` file describes a system by its kinetic energy, potential energy,
//! Rayleigh dissipation and generalized forces. This crate parses and checks
//! it ([`syntax`], [`units`], [`model`]), reports errors in the format of the
//! spec ([`diagnostics`]) and provides the `vib` command line ([`cli`]).
//!
//! ```
//! let source = "param m = 49.2 g\nparam k = 857.8 N/m\ncoord x m\n\
//!               kinetic 1/2*m*x'^2\npotential 1/2*k*x^2\n";
//! let model = vib::model::check_source(source, &[]).expect("a valid model");
//! assert_eq!(model.params[0].value, 0.0492);
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod cli;
pub mod diagnostics;
pub mod mechanics;
pub mod model;
pub mod numeric;
pub mod report;
pub mod symbolic;
pub mod syntax;
pub mod units;
