//! vib: mechanical vibrations from energies.
//!
//! A `.vib` file describes a system by its kinetic energy, potential energy,
//! Rayleigh dissipation and generalized forces. The pipeline, one module per
//! stage, lives in the `vib-core` crate (re-exported here under the same
//! names) and does no I/O:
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
//!   friction); [`report`] (this crate) prints text, JSON and SVG; [`cli`]
//!   (this crate) is the command. With the default feature `jit` the
//!   `vib-jit` crate generates machine code with Cranelift ([`install_jit`]).
//!
//! The library API is the crate root, which is vib-core's (see its docs for
//! the studies: sweep, frequency response, stability map, sampling): check a
//! model, derive its equations, analyse it, and integrate the compiled
//! system with any integrator. The stage modules stay public for finer work
//! (the symbolic core, the integrators' options); `cli` is the command
//! itself. The README's library example is this one (a test keeps the two
//! equal):
//!
//! ```
//! use vib::{CompiledSystem, Method, OdeSystem, Options, analyze, check_source, derive, integrate};
//!
//! let source = "param m = 49.2 g\nparam k = 857.8 N/m\ncoord x m\n\
//!               kinetic 1/2*m*x'^2\npotential 1/2*k*x^2\ninit x = 5 mm\n";
//! // Parse, resolve names, check dimensions; values in SI.
//! let model = match check_source(source, &[]) {
//!     Ok(model) => model,
//!     Err(errors) => panic!("{}", vib::render_diagnostics("model.vib", source, &errors)),
//! };
//! assert_eq!(model.params[0].value, 0.0492);
//! // Lagrange's equations.
//! let derived = derive(&model).expect("derivable");
//! assert_eq!(derived.equation_texts(), ["m*x'' + k*x = 0"]);
//! // Equilibria, modes, damping, stability.
//! let analysis = analyze(&model, &[]).expect("analysable");
//! let omega_n = analysis.equilibria[0].modes[0].omega_n.expect("oscillates");
//! assert!((omega_n - (857.8f64 / 0.0492).sqrt()).abs() < 1e-9);
//! // The compiled system: state [q.., q'..], rhs(t, &state, &mut rate).
//! let mut system = CompiledSystem::new(&derived, &model).expect("compilable");
//! let start = system.initial_state();
//! let mut options = Options::new(1.0);
//! options.method = Method::Rk45;
//! let mut last = start.clone();
//! integrate(&mut system, 0.0, &start, &options, &mut |_t, y| last = y.to_vec())
//!     .expect("integrates");
//! let (kinetic, potential) = system.energy(1.0, &last);
//! let (_, potential_at_start) = system.energy(0.0, &start);
//! assert!((kinetic + potential - potential_at_start).abs() < 1e-6 * potential_at_start);
//! assert_eq!(system.dim(), 2);
//! ```

#![warn(missing_docs)]

#[doc(hidden)]
pub mod cli;
pub(crate) mod lsp;
pub mod report;

// The core's API is vib's: its stage modules under their own names
// (`vib::analysis` is `vib_core::analysis`) and its root items (parse,
// check, derive, analyze, simulate, sweep, frequency_sweep, map, sample,
// backbone, identify, with their results and errors).
pub use vib_core::*;

/// Installs the Cranelift code generator (feature `jit`, on by default), so
/// that `Backend::Native` evaluators run machine code; without the feature
/// the tape interpreter, which gives the same numbers to the bit, runs
/// instead. True when the generator is installed after the call.
pub fn install_jit() -> bool {
    #[cfg(feature = "jit")]
    {
        vib_jit::install();
    }
    vib_core::symbolic::code_generator().is_some()
}
