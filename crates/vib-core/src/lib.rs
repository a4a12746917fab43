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
//! The everyday API is the crate root (and `vib`'s, which re-exports it):
//! one function per stage and per command's computation, with its result
//! and its error. The stage modules stay public for finer work.
//!
//! ```
//! use vib_core::{Drive, SweepParameter, analyze, check_source, derive, frequency_sweep, sweep};
//!
//! let source = "param m = 1 kg\nparam k = 100 N/m\nparam c = 0.4 N*s/m\ncoord x m\n\
//!               kinetic 1/2*m*x'^2\npotential 1/2*k*x^2\ndissipation 1/2*c*x'^2\n";
//! // Parse, resolve names, check dimensions; values in SI.
//! let model = check_source(source, &[]).expect("a valid model");
//! // Equilibria, modes, damping, stability.
//! let analysis = analyze(&model, &[]).expect("analysable");
//! let mode = &analysis.equilibria[0].modes[0];
//! assert_eq!(mode.omega_n, Some(10.0));
//! assert!((mode.zeta.unwrap_or(0.0) - 0.02).abs() < 1e-12);
//! // `vib sweep`: the model analysed at each value of k; ωn = √(k/m).
//! let k = SweepParameter {
//!     name: "k".to_string(),
//!     values: vec![25.0, 400.0],
//!     unit: None,
//!     text: "k=25:400:375".to_string(),
//! };
//! let swept = sweep(source, &[], &k, &|| {}).expect("sweeps");
//! let omega_n: Vec<Option<f64>> = swept
//!     .rows
//!     .iter()
//!     .map(|row| row.points()[0].equilibrium.modes[0].omega_n)
//!     .collect();
//! assert_eq!(omega_n, [Some(5.0), Some(20.0)]);
//! // `vib frf --input x`: the receptance's peak at ωn √(1 − 2ζ²).
//! let mut derived = derive(&model).expect("derivable");
//! let omegas: Vec<f64> = (1..=40).map(|i| 0.5 * f64::from(i)).collect();
//! let frf = frequency_sweep(&model, &mut derived, &Drive::Input(0), &omegas, None)
//!     .expect("a frequency response");
//! let peak = 10.0 * (1.0f64 - 2.0 * 0.02 * 0.02).sqrt();
//! assert!((frf.peaks[0].omega - peak).abs() < 1e-6 * peak);
//! ```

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

// Parse and check a model.
pub use diagnostics::{Diagnostic, render as render_diagnostics};
pub use model::{
    CheckError, CheckProblem, Model, ModelError, Override, OverrideError, check_source,
    check_source_detailed, parse_override,
};
pub use syntax::{SyntaxError, parse};

// Derive its equations and compile them.
pub use mechanics::{CompiledSystem, Derived, MechanicsError, derive};

// Analyse it: `vib analyze`.
pub use analysis::{Analysis, AnalyzeError, Equilibrium, Mode, Named, Stability, analyze};

// Simulate it: `vib simulate`, and any integrator on a compiled system.
pub use analysis::simulation::{
    RowSink, Run as SimulationRun, Settings as SimulationSettings, SimulateError, simulate,
};
pub use numeric::{Method, NumericError, OdeSystem, Options, Stats, integrate};

// The studies: `vib sweep`, `vib frf`, `vib map`, `vib sample`.
pub use analysis::forced::{Drive, FrequencySweep, SweepFailure, frequency_sweep};
pub use analysis::map::{MapError, StabilityMap, map};
pub use analysis::sample::{Distribution, SampleError, SampleRequest, SampleRun, sample};
pub use analysis::sweep::{Sweep, SweepError, SweepParameter, sweep};

// Periodic motions: `vib backbone`, `vib frf --nonlinear`.
pub use analysis::periodic::{
    Backbone, NonlinearResponse, PeriodicError, backbone, nonlinear_response,
};

// Identification from measured samples: `vib identify`.
pub use analysis::identify::{Identification, IdentifyError, identify};
