//! vib-core: vib's pipeline from a `.vib` source to its analysis, without
//! the command, the plots or a code generator (those are the `vib` crate
//! and `vib-jit`). No module does I/O.
//!
//! - [`syntax`] parses (pest) into an AST with byte spans; [`units`] holds
//!   dimensions and the unit table; [`model`] resolves names, checks
//!   dimensions and gives a checked [`Model`] with SI values;
//!   [`diagnostics`] renders errors as `FILE:LINE:COL: error: …`.
//! - [`symbolic`] is the expression store (shared subterms, canonical forms
//!   over exact rationals, ∂ and d/dt, simplification, printing, compilation
//!   to tapes; machine code through an installed `CodeGenerator`).
//! - [`mechanics`] forms Lagrange's equations, the mass-matrix form, the
//!   equilibrium conditions and the linearised M, C, K, and compiles the
//!   system for integration.
//! - [`analysis`] finds equilibria, modes, damping, stability and its
//!   condition, the free and forced response, sweeps and identification.
//! - [`numeric`] integrates (Euler, RK4, Dormand–Prince, Verlet, stick–slip
//!   friction, variational equations) and holds the eigensolver.
//!
//! The everyday API is the crate root (re-exported by `vib`): check a model,
//! derive its equations, analyse it, integrate the compiled system.

#![warn(missing_docs)]

pub mod analysis;
pub mod diagnostics;
pub mod format;
pub mod function;
pub mod mechanics;
pub mod model;
pub mod numeric;
pub mod rational;
pub mod setting;
pub mod span;
#[doc(hidden)]
pub mod stack;
pub mod symbolic;
pub mod syntax;
pub mod units;

pub use analysis::{Analysis, AnalyzeError, Equilibrium, Mode, Stability, analyze};
pub use diagnostics::{Diagnostic, render as render_diagnostics};
pub use mechanics::{CompiledSystem, Derived, MechanicsError, derive};
pub use model::{Model, Override, check_source};
pub use numeric::{Method, NumericError, OdeSystem, Options, Stats, integrate};
