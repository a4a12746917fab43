//! The compiled system: M(q), f(q, q', t), T and V as instruction tapes,
//! ready for any integrator. State layout `[q_0..q_{n-1}, q_0'..q_{n-1}']`.
//!
//! ```
//! use vib_core::mechanics::{derive, CompiledSystem};
//! use vib_core::numeric::OdeSystem;
//! let source = "param m = 2 kg\nparam k = 8 N/m\ncoord x m\n\
//!               kinetic 1/2*m*x'^2\npotential 1/2*k*x^2\ninit x = 0.1\n";
//! let model = vib_core::model::check_source(source, &[]).expect("valid");
//! let derived = derive(&model).expect("derivable");
//! let mut system = CompiledSystem::new(&derived, &model).expect("compiles");
//! let state = system.initial_state();
//! let mut rate = vec![0.0; system.dim()];
//! system.rhs(0.0, &state, &mut rate).expect("finite");
//! assert_eq!(rate, vec![0.0, -0.4]); // x' = 0, x'' = -k x / m
//! let (kinetic, potential) = system.energy(0.0, &state);
//! assert!((potential - 0.04).abs() < 1e-15 && kinetic == 0.0);
//! ```

use super::contacts::{Contact, find_contacts, substitute_contacts};
use super::derive::{Derived, MechanicsError};
use crate::model::Model;
use crate::numeric::{MechanicalSystem, NumericError, OdeSystem, OptionsError, check_state_length};
use crate::symbolic::{
    Backend, Evaluator, NativeRhs, PendingRhs, RhsOutputs, SymId, Tape, code_generator,
    solve_mass_force,
};

/// A model compiled for numeric integration.
#[derive(Debug, Clone)]
pub struct CompiledSystem {
    n: usize,
    mass_force: MassForce,
    /// The accelerations' tape: M and f in one tape, so shared subterms
    /// (q_i − q_j, sin, cos) are computed once per step; or, for one
    /// coordinate with a constant positive mass, q'' = f/M compiled as one
    /// expression (m and l cancel symbolically in m*g*l*sin(θ)/(m*l^2)).
    rhs_tape: Tape,
    rhs_outputs: RhsOutputs,
    backend: Backend,
    /// The whole right-hand side as machine code, generated at the first
    /// evaluation (None with the interpreter or where generation failed).
    native_rhs: Option<NativeRhs>,
    generated: bool,
    /// The machine code being generated on a thread of its own
    /// ([`CompiledSystem::generate_native_in_background`]); the interpreter
    /// runs until a step boundary finds it done.
    pending: Option<PendingRhs>,
    /// The interpreter's registers and the tape's outputs.
    scratch: Vec<f64>,
    rhs_values: Vec<f64>,
    energy: Evaluator,
    /// ∂f/∂σ_k of each contact k, n entries per contact.
    contact_force: Evaluator,
    contacts: Vec<Contact>,
    /// Sign terms that are not contacts, in words.
    contact_notes: Vec<String>,
    inputs: Vec<f64>,
    names: Vec<String>,
    initial: Vec<f64>,
}

/// The mass matrix and the forces for the [`MechanicalSystem`] driver.
#[derive(Debug, Clone)]
enum MassForce {
    /// Without contacts: one tape of [M (n×n), f (n)], which shares their
    /// subterms, compiled once (the rhs's tape itself where the addition
    /// formulas save nothing); `values` holds its outputs.
    Shared { both: Evaluator, values: Vec<f64> },
    /// With contacts the forces take each contact's sign as an input and
    /// the contact driver asks for M and f at different signs: two tapes.
    Separate { mass: Evaluator, force: Evaluator },
}

impl MassForce {
    fn evaluators(&mut self) -> Vec<&mut Evaluator> {
        match self {
            MassForce::Shared { both, .. } => vec![both],
            MassForce::Separate { mass, force } => vec![mass, force],
        }
    }

    fn is_native(&self) -> bool {
        match self {
            MassForce::Shared { both, .. } => both.is_native(),
            MassForce::Separate { mass, force } => mass.is_native() && force.is_native(),
        }
    }

    /// M into `m`.
    fn mass(&mut self, n: usize, inputs: &[f64], m: &mut [f64]) {
        match self {
            MassForce::Shared { both, values } => {
                both.eval(inputs, values);
                for (out, &x) in m.iter_mut().zip(&values[..n * n]) {
                    *out = x;
                }
            }
            MassForce::Separate { mass, .. } => mass.eval(inputs, m),
        }
    }

    /// f into `f`.
    fn force(&mut self, n: usize, inputs: &[f64], f: &mut [f64]) {
        match self {
            MassForce::Shared { both, values } => {
                both.eval(inputs, values);
                for (out, &x) in f.iter_mut().zip(&values[n * n..]) {
                    *out = x;
                }
            }
            MassForce::Separate { force, .. } => force.eval(inputs, f),
        }
    }
}

/// Evaluations of the energies, the mass matrix, the forces or the contact
/// forces by the interpreter before their machine code is generated
/// (generating it costs about as much as a few thousand interpreted
/// evaluations of the 5-link pendulum's energies; a simulation evaluates
/// the energies once per row).
pub const NATIVE_AFTER: u32 = 4096;

fn compile_error(e: crate::symbolic::UnboundSymbol) -> MechanicsError {
    MechanicsError::NotNumeric { symbol: e.0 }
}

impl CompiledSystem {
    /// Compiles the mass-matrix form, the forces (with the sign of each
    /// contact's relative velocity made an input, for the contact driver),
    /// the contacts' forces per unit sign and the energies, evaluated as
    /// machine code where the host allows.
    pub fn new(derived: &Derived, model: &Model) -> Result<CompiledSystem, MechanicsError> {
        CompiledSystem::with_backend(derived, model, Backend::Native)
    }

    /// As [`CompiledSystem::new`], with the tapes evaluated by `backend`.
    pub fn with_backend(
        derived: &Derived,
        model: &Model,
        backend: Backend,
    ) -> Result<CompiledSystem, MechanicsError> {
        let mass_form = derived.complete_mass_form()?;
        let mut store = derived.store.clone();
        let n = derived.coordinates.len();
        let t = store.time();
        let mut inputs: Vec<SymId> = derived.coordinates.iter().map(|c| c[0]).collect();
        inputs.extend(derived.coordinates.iter().map(|c| c[1]));
        inputs.push(t);
        // The collected forms sum each coefficient once (Σ m_k becomes one
        // constant), which makes the tapes much shorter than the expanded ones.
        let mut forces: Vec<_> = mass_form
            .rhs
            .iter()
            .map(|&f| store.collect_motion(f))
            .collect();
        let masses: Vec<_> = mass_form
            .mass
            .iter()
            .map(|&m| store.collect_motion(m))
            .collect();
        let mut found = find_contacts(&mut store, &forces, &derived.coordinates);
        let mut sigmas: Vec<SymId> = (0..found.contacts.len())
            .map(|k| store.constant(&format!("sign#{k}"), 0.0))
            .collect();
        forces = substitute_contacts(&mut store, &forces, &mut found, &mut sigmas);
        inputs.extend(&sigmas);
        let mut slopes = Vec::with_capacity(n * sigmas.len());
        for &sigma in &sigmas {
            for &f in &forces {
                let slope = store.diff(f, sigma);
                slopes.push(store.simplify(slope));
            }
        }
        let contact_force = Tape::compile(&store, &slopes, &inputs).map_err(compile_error)?;
        let mut both = masses.clone();
        both.extend_from_slice(&forces);
        // Without contacts, [M, f] compiled plainly (for the driver) and for
        // speed (for the rhs) in one pass, the same tape where the addition
        // formulas save nothing.
        let (plain, faster) = if found.contacts.is_empty() {
            let (plain, faster) =
                Tape::compile_both(&store, &both, &inputs).map_err(compile_error)?;
            (Some(plain), faster)
        } else {
            (None, None)
        };
        let direct = match (n, masses.first()) {
            (1, Some(&m)) if store.is_constant(m) => {
                let positive = Tape::compile(&store, &[m], &inputs).is_ok_and(|t| {
                    let mut out = [0.0];
                    t.eval(&vec![0.0; inputs.len()], &mut t.scratch(), &mut out);
                    out[0] > 0.0 && out[0].is_finite()
                });
                if positive {
                    let a = store.div(forces[0], m);
                    let a = store.simplify(a);
                    let a = store.collect_motion(a);
                    Some(Tape::compile_for_speed(&store, &[a], &inputs).map_err(compile_error)?)
                } else {
                    None
                }
            }
            _ => None,
        };
        let (rhs_tape, rhs_outputs) = match direct {
            Some(tape) => (tape, RhsOutputs::Accelerations),
            None => {
                let tape = match (faster, &plain) {
                    (Some(tape), _) => tape,
                    (None, Some(tape)) => tape.clone(),
                    (None, None) => {
                        Tape::compile_for_speed(&store, &both, &inputs).map_err(compile_error)?
                    }
                };
                (tape, RhsOutputs::MassAndForce)
            }
        };
        let energies = [derived.energies.kinetic, derived.energies.potential];
        let energy = Tape::compile(&store, &energies, &inputs).map_err(compile_error)?;
        let mut initial = vec![0.0; 2 * n];
        if let Some(init) = &model.init {
            for (i, v) in init.iter().enumerate().take(n) {
                initial[i] = v.position;
                initial[n + i] = v.velocity;
            }
        }
        // The energies (one evaluation per output row) and the tapes of the
        // contact driver are interpreted until they prove hot.
        let evaluator = |tape: Tape| Evaluator::tiered(tape, backend, NATIVE_AFTER);
        let mass_force = match plain {
            Some(tape) => MassForce::Shared {
                values: vec![0.0; tape.outputs()],
                both: evaluator(tape),
            },
            None => MassForce::Separate {
                mass: evaluator(Tape::compile(&store, &masses, &inputs).map_err(compile_error)?),
                force: evaluator(Tape::compile(&store, &forces, &inputs).map_err(compile_error)?),
            },
        };
        Ok(CompiledSystem {
            n,
            scratch: match backend {
                Backend::Interpreter => rhs_tape.scratch(),
                Backend::Native => Vec::new(),
            },
            rhs_values: vec![0.0; rhs_tape.outputs()],
            rhs_tape,
            rhs_outputs,
            backend,
            native_rhs: None,
            generated: false,
            pending: None,
            mass_force,
            energy: evaluator(energy),
            contact_force: evaluator(contact_force),
            inputs: vec![0.0; 2 * n + 1 + found.contacts.len()],
            contacts: found.contacts,
            contact_notes: found.notes,
            names: model.coords.iter().map(|c| c.name.clone()).collect(),
            initial,
        })
    }

    /// The initial state from `init` (zeros where not given).
    pub fn initial_state(&self) -> Vec<f64> {
        self.initial.clone()
    }

    /// The names of the state's entries: `x`, …, `x'`, ….
    pub fn state_names(&self) -> Vec<String> {
        let mut names = self.names.clone();
        names.extend(self.names.iter().map(|n| format!("{n}'")));
        names
    }

    /// Number of coordinates.
    pub fn coordinates(&self) -> usize {
        self.n
    }

    /// True when some force holds a Coulomb contact (spec §3.4).
    pub fn has_friction(&self) -> bool {
        !self.contacts.is_empty()
    }

    /// The Coulomb contacts of the forces.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// One note per `sign(·)` term of the forces that is not a contact.
    pub fn contact_notes(&self) -> &[String] {
        &self.contact_notes
    }

    fn load(&mut self, t: f64, q: &[f64], v: &[f64], signs: Option<&[f64]>) {
        let n = self.n;
        self.inputs[..n].copy_from_slice(&q[..n]);
        self.inputs[n..2 * n].copy_from_slice(&v[..n]);
        self.inputs[2 * n] = t;
        for (k, contact) in self.contacts.iter().enumerate() {
            self.inputs[2 * n + 1 + k] = match signs {
                Some(s) => s.get(k).copied().unwrap_or(0.0),
                None => crate::symbolic::Fun::Sign.apply(contact.velocity(v)),
            };
        }
    }

    /// Kinetic and potential energy at a state.
    pub fn energy(&mut self, t: f64, state: &[f64]) -> (f64, f64) {
        let n = self.n;
        if state.len() < 2 * n {
            return (f64::NAN, f64::NAN);
        }
        let (q, v) = state.split_at(n);
        self.load(t, q, v, None);
        let mut out = [0.0; 2];
        self.energy.eval(&self.inputs, &mut out);
        (out[0], out[1])
    }

    /// The rhs's machine code being generated on its own thread
    /// ([`CompiledSystem::generate_native_in_background`]), until a step
    /// takes it: a caller can wait for it before it starts more work
    /// beside the run.
    pub fn rhs_generation(&self) -> Option<PendingRhs> {
        self.pending.clone()
    }

    /// How the tapes are evaluated.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The energies' evaluator, to generate its machine code elsewhere
    /// (a clone: [`CompiledSystem::set_energy_evaluator`] puts it back).
    pub fn energy_evaluator(&self) -> Evaluator {
        self.energy.clone()
    }

    /// Takes the energies' machine code kept from an earlier run by the
    /// generator, if it has it; true when the energies run as machine code.
    pub fn use_kept_energy_code(&mut self) -> bool {
        self.energy.use_kept()
    }

    /// Evaluates the energies with `evaluator` from now on: one of
    /// [`CompiledSystem::energy_evaluator`] (the same tape, so the same bits).
    pub fn set_energy_evaluator(&mut self, evaluator: Evaluator) {
        self.energy = evaluator;
    }

    /// The tape of the accelerations' right-hand side (M and f in one tape,
    /// or q'' itself for one coordinate of constant mass), for profiling.
    pub fn rhs_tape(&self) -> &Tape {
        &self.rhs_tape
    }

    /// Generates the machine code of every tape now (with
    /// [`Backend::Native`]), as tests and benchmarks of it need.
    pub fn generate_native(&mut self) {
        for evaluator in self.mass_force.evaluators() {
            evaluator.generate();
        }
        for evaluator in [&mut self.energy, &mut self.contact_force] {
            evaluator.generate();
        }
        if let Some(pending) = self.pending.take() {
            self.native_rhs = pending.wait();
        }
        self.generate_rhs();
    }

    /// Starts generating the right-hand side's machine code on a thread of
    /// its own (with [`Backend::Native`] and a code generator installed; a
    /// no-op otherwise or once generated). Until it is done the interpreter
    /// evaluates the rhs; the switch to the code happens after an accepted
    /// step ([`OdeSystem::project`]), and since both give the same bits the
    /// results do not depend on when it happens. A caller that integrates
    /// starts it first and does its other work (the modes, the energies'
    /// tape) while the code is generated.
    ///
    /// Code kept from an earlier run of the same tape by the generator
    /// ([`crate::symbolic::CodeGenerator::kept_rhs`]) is taken at once instead.
    pub fn generate_native_in_background(&mut self) {
        if self.backend != Backend::Native || self.generated || code_generator().is_none() {
            return;
        }
        self.generated = true;
        if let Some(code) = NativeRhs::kept(&self.rhs_tape, self.n, self.rhs_outputs) {
            self.native_rhs = Some(code);
            return;
        }
        self.scratch = self.rhs_tape.scratch();
        self.pending = Some(PendingRhs::start(&self.rhs_tape, self.n, self.rhs_outputs));
    }

    /// Takes the background code once it is done.
    fn take_pending(&mut self) {
        if let Some(outcome) = self.pending.as_ref().and_then(PendingRhs::poll) {
            self.native_rhs = outcome;
            self.pending = None;
        }
    }

    fn generate_rhs(&mut self) {
        if self.backend == Backend::Native && !self.generated {
            self.generated = true;
            self.native_rhs = NativeRhs::compile(&self.rhs_tape, self.n, self.rhs_outputs).ok();
            if self.native_rhs.is_none() {
                self.scratch = self.rhs_tape.scratch();
            }
        }
    }

    /// True when every tape of a native system runs as machine code (after
    /// [`CompiledSystem::generate_native`]).
    pub fn is_all_native(&self) -> bool {
        self.native_rhs.is_some()
            && self.mass_force.is_native()
            && self.energy.is_native()
            && self.contact_force.is_native()
    }

    /// True when the right-hand side runs as machine code (after a first evaluation).
    pub fn is_native(&self) -> bool {
        self.native_rhs.is_some()
    }

    /// The signs of the contacts' relative velocities into the inputs.
    fn load_signs(&mut self, v: &[f64]) {
        let n = self.n;
        for (k, contact) in self.contacts.iter().enumerate() {
            self.inputs[2 * n + 1 + k] = crate::symbolic::Fun::Sign.apply(contact.velocity(v));
        }
    }
}

impl OdeSystem for CompiledSystem {
    fn dim(&self) -> usize {
        2 * self.n
    }

    /// The machine code computes the whole y' (M factored in place on its
    /// registers); the interpreter evaluates the tape and solves M a = f
    /// with [`solve_mass_force`], the same operations in the same order.
    #[inline]
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        // The hot path: machine code without contacts checks the lengths itself.
        if let Some(code) = &self.native_rhs
            && self.contacts.is_empty()
        {
            if code.eval(y, t, &[], dy) {
                return Ok(());
            }
            return Err(self.failure(t, y, dy));
        }
        self.rhs_otherwise(t, y, dy)
    }

    /// A step boundary: where the background machine code, once done,
    /// takes over (the state is not changed).
    fn project(&mut self, _t: f64, _y: &mut [f64]) -> Result<bool, NumericError> {
        if self.pending.is_some() {
            self.take_pending();
        }
        Ok(false)
    }
}

impl CompiledSystem {
    /// Why an evaluation failed: the lengths of the slices, else a mass
    /// matrix that is not positive definite.
    #[cold]
    fn failure(&self, t: f64, y: &[f64], dy: &[f64]) -> NumericError {
        match check_state_length(self.n, y, dy) {
            Err(e) => e,
            Ok(()) => NumericError::SingularMassMatrix {
                t,
                state: y.to_vec(),
            },
        }
    }

    /// The right-hand side with contacts, with the interpreter, or at the
    /// first evaluation (which generates the machine code).
    #[inline(never)]
    fn rhs_otherwise(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), NumericError> {
        let n = self.n;
        check_state_length(n, y, dy)?;
        self.generate_rhs();
        let (q, v) = y.split_at(n);
        let solved = if self.native_rhs.is_some() {
            self.load_signs(v);
            let extra = self.inputs.get(2 * n + 1..).unwrap_or(&[]);
            self.native_rhs
                .as_ref()
                .is_some_and(|code| code.eval(y, t, extra, dy))
        } else {
            self.load(t, q, v, None);
            self.rhs_tape
                .eval(&self.inputs, &mut self.scratch, &mut self.rhs_values);
            let (dq, dv) = dy.split_at_mut(n);
            dq.copy_from_slice(v);
            match self.rhs_outputs {
                RhsOutputs::Accelerations => {
                    dv.copy_from_slice(&self.rhs_values[..n]);
                    true
                }
                RhsOutputs::MassAndForce => solve_mass_force(n, &mut self.rhs_values, dv),
            }
        };
        if solved {
            Ok(())
        } else {
            Err(self.failure(t, y, dy))
        }
    }
}

impl MechanicalSystem for CompiledSystem {
    fn n(&self) -> usize {
        self.n
    }

    fn mass_matrix(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        m: &mut [f64],
    ) -> Result<(), NumericError> {
        self.load(t, q, v, None);
        self.mass_force.mass(self.n, &self.inputs, m);
        Ok(())
    }

    fn forces(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        signs: &[f64],
        f: &mut [f64],
    ) -> Result<(), NumericError> {
        self.load(t, q, v, Some(signs));
        self.mass_force.force(self.n, &self.inputs, f);
        Ok(())
    }

    fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    fn contact_forces(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        g: &mut [f64],
    ) -> Result<(), NumericError> {
        if g.len() != self.contact_force.tape().outputs() {
            return Err(OptionsError::ContactForces {
                entries: g.len(),
                contacts: self.contacts.len(),
            }
            .into());
        }
        self.load(t, q, v, None);
        self.contact_force.eval(&self.inputs, g);
        Ok(())
    }
}

/// The linearised model M q'' + C q' + K (q − q*) = 0 about an equilibrium q*.
#[derive(Debug, Clone)]
pub struct LinearSystem {
    n: usize,
    mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    point: Vec<f64>,
}

impl LinearSystem {
    /// From row-major matrices and the point linearised about.
    pub fn new(
        mass: Vec<f64>,
        damping: Vec<f64>,
        stiffness: Vec<f64>,
        point: Vec<f64>,
    ) -> LinearSystem {
        let n = point.len();
        LinearSystem {
            n,
            mass,
            damping,
            stiffness,
            point,
        }
    }

    /// ½ vᵀ M v and ½ (q − q*)ᵀ K (q − q*).
    pub fn energy(&self, state: &[f64]) -> (f64, f64) {
        let n = self.n;
        let (q, v) = state.split_at(n.min(state.len()));
        let mut t = 0.0;
        let mut u = 0.0;
        for i in 0..n {
            for j in 0..n {
                t += 0.5 * v[i] * self.mass[i * n + j] * v[j];
                u += 0.5
                    * (q[i] - self.point[i])
                    * self.stiffness[i * n + j]
                    * (q[j] - self.point[j]);
            }
        }
        (t, u)
    }
}

impl MechanicalSystem for LinearSystem {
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
        v: &[f64],
        _signs: &[f64],
        f: &mut [f64],
    ) -> Result<(), NumericError> {
        let n = self.n;
        for (i, out) in f.iter_mut().enumerate().take(n) {
            let mut s = 0.0;
            for j in 0..n {
                s -= self.damping[i * n + j] * v[j]
                    + self.stiffness[i * n + j] * (q[j] - self.point[j]);
            }
            *out = s;
        }
        Ok(())
    }

    fn contacts(&self) -> &[Contact] {
        &[]
    }
}
