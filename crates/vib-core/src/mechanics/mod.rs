//! Mechanics: from a checked model to Lagrange's equations, the mass-matrix
//! form M(q) q'' = f(q, q', t), the equilibrium conditions and the
//! linearised matrices, and the compiled system the integrators run.

pub mod constrained_system;
pub mod constraints;
pub mod contacts;
pub mod derive;
pub mod forcing;
pub mod full_jacobian;
pub mod lagrange;
pub mod linearize;
pub mod periodic;
pub mod system;

pub use derive::{Derived, MechanicsError, derive, derive_equations};
pub use system::CompiledSystem;
