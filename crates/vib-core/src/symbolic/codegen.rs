//! How a tape becomes machine code, as the core sees it: the
//! [`CodeGenerator`] interface a code generator implements (the `vib-jit`
//! crate, with Cranelift), the one generator installed for the process,
//! and the evaluators that use it — [`NativeTape`], [`NativeRhs`] and the
//! tiered [`Evaluator`] — each falling back to the tape interpreter (the
//! reference) when no generator is installed or generation fails — and
//! [`PendingRhs`], a right-hand side generated on a thread of its own while
//! the caller interprets. The core generates no code itself, so it builds
//! without a compiler backend.

use std::fmt;
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;

use super::compile::Tape;

/// Why a tape could not be turned into machine code (the caller falls back
/// to the interpreter).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NativeError(pub String);

impl fmt::Display for NativeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "native code generation failed: {}", self.0)
    }
}

/// A tape as machine code: evaluates every output as [`Tape::eval`] does,
/// to the bit. An implementation fills `out` with NaN when a slice is too
/// short.
pub trait TapeCode: Send + Sync {
    /// Evaluates the tape's outputs from its inputs.
    fn eval(&self, inputs: &[f64], out: &mut [f64]);
}

/// A right-hand side y' = [v, a] as machine code (see [`NativeRhs`]).
pub trait RhsCode: Send + Sync {
    /// Writes y' into `dy`; false when the mass matrix is not positive
    /// definite or a slice has the wrong length (`dy` then NaN).
    fn eval(&self, y: &[f64], t: f64, extra: &[f64], dy: &mut [f64]) -> bool;
}

/// What generated code is to be good at. Both give the same bits: they
/// differ in how the values are placed in registers, not in the operations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Generation {
    /// The caller waits for the code: the fastest code.
    #[default]
    FastCode,
    /// The interpreter runs while the code is generated (on a thread of its
    /// own): generated sooner, so the switch comes earlier, slightly slower
    /// code (Cranelift's single-pass register allocator).
    Soon,
}

/// Turns tapes into machine code.
pub trait CodeGenerator: Send + Sync {
    /// The code of `tape`.
    fn tape(&self, tape: &Tape, generation: Generation) -> Result<Arc<dyn TapeCode>, NativeError>;
    /// The right-hand side of `n` coordinates from `tape`, whose outputs
    /// are described by `outputs` (the sizes are checked by the caller).
    fn rhs(
        &self,
        tape: &Tape,
        n: usize,
        outputs: RhsOutputs,
        generation: Generation,
    ) -> Result<Arc<dyn RhsCode>, NativeError>;
    /// The code of `tape` generated before (by an earlier run) and kept by
    /// the generator, if it has it: a generator that keeps code (the
    /// binary's cache) keeps what it generates [`Generation::Soon`], the code
    /// a run generates beside itself, under a key of everything the code
    /// depends on. None by default.
    fn kept_tape(&self, _tape: &Tape) -> Option<Arc<dyn TapeCode>> {
        None
    }
    /// The right-hand side's code kept from an earlier run (see
    /// [`CodeGenerator::kept_tape`]); the sizes are checked by the caller.
    fn kept_rhs(&self, _tape: &Tape, _n: usize, _outputs: RhsOutputs) -> Option<Arc<dyn RhsCode>> {
        None
    }
    /// Keeps the code generated [`Generation::Soon`] so far (a cache writes
    /// its entries): called by the thread that generated it beside a run,
    /// once the run has the code. Nothing by default.
    fn keep_generated(&self) {}
}

/// [`CodeGenerator::keep_generated`] of the installed generator.
pub fn keep_generated() {
    if let Some(generator) = code_generator() {
        generator.keep_generated();
    }
}

static GENERATOR: OnceLock<&'static dyn CodeGenerator> = OnceLock::new();

/// Installs the process's code generator; false when one was installed
/// already (the first stays). Without one, [`Backend::Native`] interprets.
pub fn install_code_generator(generator: &'static dyn CodeGenerator) -> bool {
    GENERATOR.set(generator).is_ok()
}

/// The installed code generator, if any.
pub fn code_generator() -> Option<&'static dyn CodeGenerator> {
    GENERATOR.get().copied()
}

fn generator() -> Result<&'static dyn CodeGenerator, NativeError> {
    code_generator().ok_or_else(|| NativeError("no code generator is installed".to_string()))
}

/// A tape as machine code.
#[derive(Clone)]
pub struct NativeTape {
    code: Arc<dyn TapeCode>,
    inputs: usize,
    outputs: usize,
}

impl fmt::Debug for NativeTape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("NativeTape")
            .field("inputs", &self.inputs)
            .field("outputs", &self.outputs)
            .finish()
    }
}

impl NativeTape {
    /// Generates the code for `tape` with the installed generator.
    pub fn compile(tape: &Tape) -> Result<NativeTape, NativeError> {
        NativeTape::compile_for(tape, Generation::FastCode)
    }

    /// [`NativeTape::compile`], generated for `generation`.
    pub fn compile_for(tape: &Tape, generation: Generation) -> Result<NativeTape, NativeError> {
        Ok(NativeTape {
            code: generator()?.tape(tape, generation)?,
            inputs: tape.inputs(),
            outputs: tape.outputs(),
        })
    }

    /// Evaluates every output, as [`Tape::eval`] does; NaN everywhere when
    /// a slice is too short.
    pub fn eval(&self, inputs: &[f64], out: &mut [f64]) {
        self.code.eval(inputs, out)
    }
}

/// What the outputs of a right-hand side's tape are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RhsOutputs {
    /// The n accelerations themselves.
    Accelerations,
    /// An n×n symmetric positive definite matrix M (row-major; its lower
    /// triangle is read) and then n forces f: the accelerations solve
    /// M a = f, as [`solve_mass_force`] solves it.
    MassAndForce,
}

impl RhsOutputs {
    /// Whether `tape` is the right-hand side of `n` coordinates with these
    /// outputs (inputs y, t and extras; outputs a, or M and f).
    pub fn check(self, tape: &Tape, n: usize) -> Result<(), NativeError> {
        let expected = match self {
            RhsOutputs::Accelerations => n,
            RhsOutputs::MassAndForce => n * n + n,
        };
        if tape.outputs() != expected || tape.inputs() < 2 * n + 1 {
            return Err(NativeError(format!(
                "a tape of {} inputs and {} outputs for {n} coordinates",
                tape.inputs(),
                tape.outputs()
            )));
        }
        Ok(())
    }
}

/// The right-hand side y' = [v, a] of a second-order system with the
/// state y = [q, v] (2n entries) as one machine-code function: tape input
/// k < 2n is y[k], input 2n is t and input 2n + 1 + j is `extra[j]`; the
/// velocities are copied and the accelerations are the tape's outputs or
/// M⁻¹ f, with the same operations in the same order as
/// [`solve_mass_force`].
#[derive(Clone)]
pub struct NativeRhs {
    code: Arc<dyn RhsCode>,
    n: usize,
    extra: usize,
}

impl fmt::Debug for NativeRhs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("NativeRhs")
            .field("n", &self.n)
            .field("extra", &self.extra)
            .finish()
    }
}

impl NativeRhs {
    /// Generates the right-hand side of `n` coordinates from `tape`.
    pub fn compile(tape: &Tape, n: usize, outputs: RhsOutputs) -> Result<NativeRhs, NativeError> {
        NativeRhs::compile_for(tape, n, outputs, Generation::FastCode)
    }

    /// [`NativeRhs::compile`], generated for `generation`.
    pub fn compile_for(
        tape: &Tape,
        n: usize,
        outputs: RhsOutputs,
        generation: Generation,
    ) -> Result<NativeRhs, NativeError> {
        outputs.check(tape, n)?;
        Ok(NativeRhs {
            code: generator()?.rhs(tape, n, outputs, generation)?,
            n,
            extra: tape.inputs() - (2 * n + 1),
        })
    }

    /// The code of the right-hand side kept by the installed generator
    /// from an earlier run ([`CodeGenerator::kept_rhs`]), if it has it.
    pub fn kept(tape: &Tape, n: usize, outputs: RhsOutputs) -> Option<NativeRhs> {
        outputs.check(tape, n).ok()?;
        Some(NativeRhs {
            code: code_generator()?.kept_rhs(tape, n, outputs)?,
            n,
            extra: tape.inputs() - (2 * n + 1),
        })
    }

    /// Writes y' into `dy`. False when the mass matrix is not positive
    /// definite (a pivot not above 1e-300 or not finite; `dy` then holds
    /// nothing meaningful) or when a slice has the wrong length (`dy` NaN).
    #[inline]
    pub fn eval(&self, y: &[f64], t: f64, extra: &[f64], dy: &mut [f64]) -> bool {
        self.code.eval(y, t, extra, dy)
    }
}

/// The machine code of a right-hand side being generated on a thread of
/// its own ([`PendingRhs::start`]), so that a caller interprets the tape
/// meanwhile and switches once the code is there: the interpreter and the
/// code give the same bits, so where the switch falls changes no result.
/// Clones share the one generation.
#[derive(Clone)]
pub struct PendingRhs {
    shared: Arc<Pending>,
}

struct Pending {
    /// Set by the generating thread when it is done (None: generation failed).
    done: OnceLock<Option<NativeRhs>>,
    /// The generating thread, joined by [`PendingRhs::wait`].
    thread: Mutex<Option<JoinHandle<()>>>,
}

impl fmt::Debug for PendingRhs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PendingRhs")
            .field("done", &self.shared.done.get().is_some())
            .finish()
    }
}

impl PendingRhs {
    /// Starts generating the right-hand side of `n` coordinates from `tape`
    /// (see [`NativeRhs::compile`]) on a new thread; generates it here when
    /// no thread can be started.
    pub fn start(tape: &Tape, n: usize, outputs: RhsOutputs) -> PendingRhs {
        let shared = Arc::new(Pending {
            done: OnceLock::new(),
            thread: Mutex::new(None),
        });
        let (theirs, tape_copy) = (Arc::clone(&shared), tape.clone());
        // The generator runs today on the caller's (large) stack; it keeps one as large.
        let spawned = std::thread::Builder::new()
            .name("vib-codegen".to_string())
            .stack_size(crate::stack::LARGE_STACK)
            .spawn(move || {
                let _ = theirs
                    .done
                    .set(NativeRhs::compile_for(&tape_copy, n, outputs, Generation::Soon).ok());
                keep_generated();
            });
        match spawned {
            Ok(handle) => {
                if let Ok(mut slot) = shared.thread.lock() {
                    *slot = Some(handle);
                }
            }
            Err(_) => {
                let _ = shared.done.set(NativeRhs::compile(tape, n, outputs).ok());
            }
        }
        PendingRhs { shared }
    }

    /// The outcome once generation has finished (`Some(None)`: it failed,
    /// interpret), `None` while it runs. Never waits.
    pub fn poll(&self) -> Option<Option<NativeRhs>> {
        self.shared.done.get().cloned()
    }

    /// Waits for generation to finish; None when it failed (or its thread
    /// panicked).
    pub fn wait(&self) -> Option<NativeRhs> {
        let handle = self.shared.thread.lock().ok().and_then(|mut h| h.take());
        if let Some(handle) = handle {
            let _ = handle.join();
        }
        self.shared.done.get().cloned().flatten()
    }
}

/// M a = f for `values` = [M (n×n row-major), f (n)], the reference of the
/// generated solve: Cholesky M = L Lᵀ in place in the lower triangle (with
/// 1/L_jj on the diagonal), L z = f and Lᵀ a = z into `out`. False when a
/// pivot is not above 1e-300 or not finite (M is not positive definite);
/// n = 1 is a = f/m, false unless m > 0 is finite.
pub fn solve_mass_force(n: usize, values: &mut [f64], out: &mut [f64]) -> bool {
    if values.len() < n * n + n || out.len() < n {
        return false;
    }
    let (l, force) = values.split_at_mut(n * n);
    if n == 1 {
        let m = l[0];
        out[0] = force[0] / m;
        return m > 0.0 && m < f64::INFINITY;
    }
    for j in 0..n {
        let mut d = l[j * n + j];
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        if !(d > 1e-300 && d < f64::INFINITY) {
            return false;
        }
        let reciprocal = 1.0 / d.sqrt();
        l[j * n + j] = reciprocal;
        for i in (j + 1)..n {
            let mut s = l[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s * reciprocal;
        }
    }
    for i in 0..n {
        let mut s = force[i];
        for k in 0..i {
            s -= l[i * n + k] * out[k];
        }
        out[i] = s * l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = out[i];
        for k in (i + 1)..n {
            s -= l[k * n + i] * out[k];
        }
        out[i] = s * l[i * n + i];
    }
    true
}

/// How a tape is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// Machine code (the interpreter where code generation fails).
    #[default]
    Native,
    /// The tape interpreter, the reference.
    Interpreter,
}

/// A tape with its evaluator. With [`Backend::Native`] the machine code is
/// generated at the first evaluation, or for a tiered evaluator once the
/// interpreter has evaluated it a given number of times (generating code
/// costs about as much as a thousand evaluations of a short tape, so a tape
/// evaluated a few times never pays it), and shared by clones.
#[derive(Debug, Clone)]
pub struct Evaluator {
    tape: Tape,
    backend: Backend,
    native: Option<NativeTape>,
    generated: bool,
    scratch: Vec<f64>,
    /// Interpreted evaluations before the machine code is generated.
    native_after: u32,
    interpreted: u32,
}

impl Evaluator {
    /// An evaluator of `tape` with `backend`.
    pub fn new(tape: Tape, backend: Backend) -> Evaluator {
        Evaluator::tiered(tape, backend, 0)
    }

    /// An evaluator that interprets the first `native_after` evaluations.
    pub fn tiered(tape: Tape, backend: Backend, native_after: u32) -> Evaluator {
        Evaluator {
            scratch: match (backend, native_after) {
                (Backend::Native, 0) => Vec::new(),
                _ => tape.scratch(),
            },
            tape,
            backend,
            native: None,
            generated: false,
            native_after,
            interpreted: 0,
        }
    }

    /// Generates the machine code now (with [`Backend::Native`]; a no-op
    /// once generated or with the interpreter).
    pub fn generate(&mut self) {
        self.generate_for(Generation::FastCode)
    }

    /// [`Evaluator::generate`], the code generated for `generation`.
    pub fn generate_for(&mut self, generation: Generation) {
        if self.backend == Backend::Native && !self.generated {
            self.generated = true;
            self.native = NativeTape::compile_for(&self.tape, generation).ok();
            if self.native.is_none() && self.scratch.is_empty() {
                self.scratch = self.tape.scratch();
            }
        }
    }

    /// Takes the machine code the installed generator kept from an earlier
    /// run ([`CodeGenerator::kept_tape`]), if it has it (with
    /// [`Backend::Native`], before any code is generated); true when the
    /// evaluator runs machine code after the call.
    pub fn use_kept(&mut self) -> bool {
        if self.backend == Backend::Native && !self.generated {
            let kept = code_generator().and_then(|generator| generator.kept_tape(&self.tape));
            if let Some(code) = kept {
                self.generated = true;
                self.native = Some(NativeTape {
                    code,
                    inputs: self.tape.inputs(),
                    outputs: self.tape.outputs(),
                });
            }
        }
        self.native.is_some()
    }

    /// The tape.
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// True once machine code evaluates the tape.
    pub fn is_native(&self) -> bool {
        self.native.is_some()
    }

    /// Evaluates every output (see [`Tape::eval`]).
    pub fn eval(&mut self, inputs: &[f64], out: &mut [f64]) {
        if self.backend == Backend::Native && !self.generated {
            if self.interpreted >= self.native_after {
                self.generate();
            } else {
                self.interpreted += 1;
            }
        }
        match &self.native {
            Some(native) => native.eval(inputs, out),
            None => self.tape.eval(inputs, &mut self.scratch, out),
        }
    }
}
