//! vib: mechanical vibrations from energies.
//!
//! A `.vib` file describes a system by its kinetic energy, potential energy,
//! Rayleigh dissipation and generalized forces. The pipeline, one module per
//! stage, does no I/O:
//!
//! - [`syntax`] parses (pest) into an AST with byte spans; [`units`] holds
//!   dimensions and the unit table; [`model`] resolves names, checks
//!   dimensions and gives a checked [`model::Model`] with SI values;
//!   [`diagnostics`] renders errors as `FILE:LINE:COL: error: …`.
//! - [`symbolic`] is the expression store (shared subterms, canonical forms
//!   over exact rationals, ∂ and d/dt, simplification, printing, compilation).
//! - [`mechanics`] forms Lagrange's equations, the mass-matrix form
//!   M(q) q'' = f(q, q', t), the equilibrium conditions and the linearised
//!   M, C, K, and compiles the system for integration.
//! - [`analysis`] finds equilibria, modes, damping, stability and its
//!   condition, the free response, sweeps and identification.
//! - [`numeric`] integrates (Euler, RK4, Dormand–Prince, Verlet, stick–slip
//!   friction); [`report`] prints text, JSON and SVG; [`cli`] is the command.
//!
//! ```
//! let source = "param m = 49.2 g\nparam k = 857.8 N/m\ncoord x m\n\
//!               kinetic 1/2*m*x'^2\npotential 1/2*k*x^2\n";
//! let model = vib::model::check_source(source, &[]).expect("a valid model");
//! assert_eq!(model.params[0].value, 0.0492);
//! let derived = vib::mechanics::derive(&model).expect("derivable");
//! assert_eq!(derived.equation_texts(), ["m*x'' + k*x = 0"]);
//! let analysis = vib::analysis::analyze(&model, &[]).expect("analysable");
//! let omega_n = analysis.equilibria[0].modes[0].omega_n.expect("oscillates");
//! assert!((omega_n - (857.8f64 / 0.0492).sqrt()).abs() < 1e-9);
//! ```
//!
//! Any integrator can run the compiled system: [`mechanics::CompiledSystem`]
//! implements [`numeric::OdeSystem`] (`rhs(t, &state, &mut rate)` with the
//! state `[q.., q'..]`) and gives `energy(t, &state)` and `initial_state()`.

#![warn(missing_docs)]

pub mod analysis;
pub mod cli;
pub mod diagnostics;
mod fxhash;
pub mod mechanics;
pub mod model;
pub mod numeric;
pub mod report;
pub mod span;
pub mod stack;
pub mod symbolic;
pub mod syntax;
pub mod units;
