//! Machine code for a compiled [`Tape`], generated with Cranelift: one
//! function `(inputs: *const f64, outputs: *mut f64)` in which every tape
//! register is an SSA value (no scratch memory, no dispatch), constants are
//! immediates, and the elementary functions are calls of the same Rust
//! functions the interpreter calls (registered as symbols), so the two give
//! the same numbers. The interpreter stays the reference and the fallback
//! where Cranelift has no backend for the host.
//!
//! The crate implements `vib_core::symbolic::CodeGenerator`; [`install`]
//! makes it the process's generator, so that `Backend::Native` evaluators
//! of the core run machine code. It knows tapes only, nothing of mechanics.

mod object;

use std::fmt;
use std::sync::{Arc, OnceLock};

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{
    AbiParam, FuncRef, InstBuilder, MemFlagsData, Signature, Value, types,
};
use cranelift_codegen::isa::OwnedTargetIsa;
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module};

pub use object::CodeObject;

use vib_core::symbolic::{
    CodeGenerator, Fun, Generation, NativeError, Op, RhsCode, RhsOutputs, Tape, TapeCode,
};

/// Cranelift as vib's code generator.
#[derive(Debug, Clone, Copy, Default)]
pub struct Cranelift;

/// The generator [`install`] installs.
pub static CRANELIFT: Cranelift = Cranelift;

/// Installs Cranelift as the process's code generator; false when a
/// generator was installed already.
pub fn install() -> bool {
    vib_core::symbolic::install_code_generator(&CRANELIFT)
}

impl CodeGenerator for Cranelift {
    fn tape(&self, tape: &Tape, generation: Generation) -> Result<Arc<dyn TapeCode>, NativeError> {
        Ok(Arc::new(NativeTape::compile(tape, generation)?))
    }

    fn rhs(
        &self,
        tape: &Tape,
        n: usize,
        outputs: RhsOutputs,
        generation: Generation,
    ) -> Result<Arc<dyn RhsCode>, NativeError> {
        Ok(Arc::new(NativeRhs::compile(tape, n, outputs, generation)?))
    }
}

impl TapeCode for NativeTape {
    fn eval(&self, inputs: &[f64], out: &mut [f64]) {
        NativeTape::eval(self, inputs, out)
    }
}

impl RhsCode for NativeRhs {
    fn eval(&self, y: &[f64], t: f64, extra: &[f64], dy: &mut [f64]) -> bool {
        NativeRhs::eval(self, y, t, extra, dy)
    }
}

/// A tape's function: inputs, outputs.
type Entry = unsafe extern "C" fn(*const f64, *mut f64);

/// A right-hand side's function: state, time, extra inputs, derivative;
/// returns 1 when the mass matrix was positive definite, 0 otherwise.
type RhsEntry = unsafe extern "C" fn(*const f64, f64, *const f64, *mut f64) -> u8;

/// The generated code and the module that owns its memory.
struct Code {
    module: Option<JITModule>,
    entry: *const u8,
}

/// A function's entry and, where asked for and relocatable, its object.
type Defined = (*const u8, Option<CodeObject>);

impl Code {
    /// Generates one function with `generate` in a fresh module.
    fn new(
        generation: Generation,
        generate: impl FnOnce(&mut JITModule) -> Result<Defined, NativeError>,
    ) -> Result<(Code, Option<CodeObject>), NativeError> {
        let mut module = new_module(generation)?;
        match generate(&mut module) {
            Ok((entry, object)) => Ok((
                Code {
                    module: Some(module),
                    entry,
                },
                object,
            )),
            Err(e) => {
                // SAFETY: no pointer into the module escaped.
                unsafe { module.free_memory() };
                Err(e)
            }
        }
    }
}

// SAFETY: after `finalize_definitions` the module is never touched again
// except to free it in `drop` (which needs `&mut`, so no other reference
// exists); the code it owns is immutable and reads and writes only the
// slices it is given, so calling it from several threads is sound.
unsafe impl Send for Code {}
// SAFETY: as above; shared references only call `entry`.
unsafe impl Sync for Code {}

impl Drop for Code {
    fn drop(&mut self) {
        if let Some(module) = self.module.take() {
            // SAFETY: the entry pointer dies with `self`; no call can be running
            // because `drop` has exclusive access.
            unsafe { module.free_memory() };
        }
    }
}

/// A tape as machine code.
#[derive(Clone)]
pub struct NativeTape {
    code: Arc<Code>,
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

extern "C" fn native_pow(x: f64, y: f64) -> f64 {
    x.powf(y)
}

/// Two `f64`s returned in two registers (xmm0, xmm1 in the System V ABI,
/// as Cranelift returns two floats).
#[repr(C)]
struct Pair(f64, f64);

/// sin and cos of one argument with one call, as the interpreter's `sin_cos`.
extern "C" fn native_sin_cos(x: f64) -> Pair {
    let (s, c) = x.sin_cos();
    Pair(s, c)
}

macro_rules! unary_symbols {
    ($($fun:ident => $name:ident),* $(,)?) => {
        $(extern "C" fn $name(x: f64) -> f64 { Fun::$fun.apply(x) })*
        /// The symbol name and address of each function's implementation.
        fn function_symbol(fun: Fun) -> (&'static str, *const u8) {
            match fun {
                $(Fun::$fun => (stringify!($name), $name as *const u8),)*
            }
        }
        const FUNCTIONS: &[Fun] = &[$(Fun::$fun),*];
    };
}

unary_symbols! {
    Sin => vib_sin,
    Cos => vib_cos,
    Tan => vib_tan,
    Asin => vib_asin,
    Acos => vib_acos,
    Atan => vib_atan,
    Sinh => vib_sinh,
    Cosh => vib_cosh,
    Tanh => vib_tanh,
    Exp => vib_exp,
    Ln => vib_ln,
    Abs => vib_abs,
    Sign => vib_sign,
}

fn error(e: impl fmt::Display) -> NativeError {
    NativeError(e.to_string())
}

impl NativeTape {
    /// Generates the code for `tape`, for `generation`.
    pub fn compile(tape: &Tape, generation: Generation) -> Result<NativeTape, NativeError> {
        Ok(NativeTape::generate(tape, generation, false)?.0)
    }

    /// [`NativeTape::compile`], with the code's object for [`NativeTape::load`]
    /// (None where it is not relocatable as an object holds it).
    pub fn compile_keeping(
        tape: &Tape,
        generation: Generation,
    ) -> Result<(NativeTape, Option<CodeObject>), NativeError> {
        NativeTape::generate(tape, generation, true)
    }

    fn generate(
        tape: &Tape,
        generation: Generation,
        keep: bool,
    ) -> Result<(NativeTape, Option<CodeObject>), NativeError> {
        let (code, object) = Code::new(generation, |module| generate(module, tape, keep))?;
        let shape = tape_shape(tape);
        Ok((NativeTape::of(code, tape), object.map(|o| o.shaped(shape))))
    }

    fn of(code: Code, tape: &Tape) -> NativeTape {
        NativeTape {
            code: Arc::new(code),
            inputs: tape.inputs(),
            outputs: tape.outputs(),
        }
    }

    /// The code of `object`, generated earlier from `tape` (the caller
    /// found it under [`tape_key`] of `tape`): the same machine code.
    pub fn load(object: &CodeObject, tape: &Tape) -> Result<NativeTape, NativeError> {
        if object.shape() != tape_shape(tape) {
            return Err(NativeError("the object is not of this tape's size".into()));
        }
        let code = load(object, TAPE_NAME, tape_signature)?;
        Ok(NativeTape::of(code, tape))
    }

    /// Evaluates every output, as [`Tape::eval`] does; NaN everywhere when
    /// a slice is too short.
    pub fn eval(&self, inputs: &[f64], out: &mut [f64]) {
        if inputs.len() < self.inputs || out.len() < self.outputs {
            out.fill(f64::NAN);
            return;
        }
        // SAFETY: `entry` is the finalized code of `generate`, a function of
        // exactly the signature `Entry` in the platform's C calling convention.
        let entry = unsafe { std::mem::transmute::<*const u8, Entry>(self.code.entry) };
        // SAFETY: the code reads `self.inputs` values from `inputs` and writes
        // `self.outputs` values to `out`; both lengths were checked above.
        unsafe { entry(inputs.as_ptr(), out.as_mut_ptr()) }
    }
}

/// The right-hand side y' = [v, a] of a second-order system with the
/// state y = [q, v] (2n entries) as one machine-code function: tape input
/// k < 2n is y[k], input 2n is t and input 2n + 1 + j is `extra[j]`; the
/// velocities are copied and the accelerations are the tape's outputs or
/// M⁻¹ f, factored straight-line on the output registers with the same
/// operations in the same order as [`vib_core::symbolic::solve_mass_force`].
#[derive(Clone)]
pub struct NativeRhs {
    /// Owns the code `entry` points into.
    code: Arc<Code>,
    entry: RhsEntry,
    n: usize,
    extra: usize,
}

impl fmt::Debug for NativeRhs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("NativeRhs")
            .field("n", &self.n)
            .field("extra", &self.extra)
            .field("code", &self.code.entry)
            .finish()
    }
}

impl NativeRhs {
    /// Generates the right-hand side of `n` coordinates from `tape`, for
    /// `generation`.
    pub fn compile(
        tape: &Tape,
        n: usize,
        outputs: RhsOutputs,
        generation: Generation,
    ) -> Result<NativeRhs, NativeError> {
        Ok(NativeRhs::generate(tape, n, outputs, generation, false)?.0)
    }

    /// [`NativeRhs::compile`], with the code's object for [`NativeRhs::load`]
    /// (None where it is not relocatable as an object holds it).
    pub fn compile_keeping(
        tape: &Tape,
        n: usize,
        outputs: RhsOutputs,
        generation: Generation,
    ) -> Result<(NativeRhs, Option<CodeObject>), NativeError> {
        NativeRhs::generate(tape, n, outputs, generation, true)
    }

    fn generate(
        tape: &Tape,
        n: usize,
        outputs: RhsOutputs,
        generation: Generation,
        keep: bool,
    ) -> Result<(NativeRhs, Option<CodeObject>), NativeError> {
        outputs.check(tape, n)?;
        let (code, object) = Code::new(generation, |module| {
            generate_rhs(module, tape, n, outputs, keep)
        })?;
        let shape = rhs_shape(tape, n, outputs);
        Ok((
            NativeRhs::of(code, tape, n),
            object.map(|o| o.shaped(shape)),
        ))
    }

    /// The code of `object`, generated earlier from `tape` of `n`
    /// coordinates with `outputs` (the caller found it under [`rhs_key`]):
    /// the same machine code.
    pub fn load(
        object: &CodeObject,
        tape: &Tape,
        n: usize,
        outputs: RhsOutputs,
    ) -> Result<NativeRhs, NativeError> {
        outputs.check(tape, n)?;
        if object.shape() != rhs_shape(tape, n, outputs) {
            return Err(NativeError("the object is not of this rhs's size".into()));
        }
        let code = load(object, RHS_NAME, rhs_signature)?;
        Ok(NativeRhs::of(code, tape, n))
    }

    fn of(code: Code, tape: &Tape, n: usize) -> NativeRhs {
        // SAFETY: `entry` is the finalized code of `generate_rhs` (or its
        // object), a function of exactly the signature `RhsEntry` in the C
        // calling convention.
        let entry = unsafe { std::mem::transmute::<*const u8, RhsEntry>(code.entry) };
        NativeRhs {
            code: Arc::new(code),
            entry,
            n,
            extra: tape.inputs() - (2 * n + 1),
        }
    }

    /// Writes y' into `dy`. False when the mass matrix is not positive
    /// definite (a pivot not above 1e-300 or not finite; `dy` then holds
    /// nothing meaningful) or when a slice has the wrong length (`dy` NaN).
    #[inline]
    pub fn eval(&self, y: &[f64], t: f64, extra: &[f64], dy: &mut [f64]) -> bool {
        if y.len() != 2 * self.n || dy.len() != 2 * self.n || extra.len() < self.extra {
            dy.fill(f64::NAN);
            return false;
        }
        // SAFETY: the code (kept alive by `self.code`) reads 2n values of
        // `y`, `self.extra` of `extra` and writes 2n values of `dy`; the
        // lengths were checked above.
        unsafe { (self.entry)(y.as_ptr(), t, extra.as_ptr(), dy.as_mut_ptr()) != 0 }
    }
}

/// The imported functions, declared in the function being built.
struct Imports {
    unary: Vec<(Fun, FuncRef)>,
    pow: FuncRef,
    sin_cos: FuncRef,
}

/// Cranelift's register allocator for `generation`: the single-pass one for
/// code generated while the interpreter runs, where generation time is what
/// delays the switch (the 5-link pendulum's rhs: 0.56 instead of 1.25 ms to
/// generate, 181 instead of 144 ns per call), the backtracking one (better
/// code) where the caller waits for the code anyway. Both give the same
/// bits: they place the same instructions' values.
fn register_allocator(generation: Generation) -> &'static str {
    match generation {
        Generation::Soon => "single_pass",
        Generation::FastCode => "backtracking",
    }
}

/// Cranelift's optimisation level for `generation`: none for code generated
/// while the interpreter runs (its e-graph pass, about a quarter of the
/// generation time, mostly finds nothing in a tape whose shared subterms are
/// computed once already), speed where the caller waits for the code. Both
/// give the same bits: the e-graph rewrites only what IEEE arithmetic keeps.
fn optimisation(generation: Generation) -> &'static str {
    match generation {
        Generation::Soon => "none",
        Generation::FastCode => "speed",
    }
}

/// The host's ISA with the flags for `generation`, built once per process.
fn isa(generation: Generation) -> Result<OwnedTargetIsa, NativeError> {
    static FAST: OnceLock<Result<OwnedTargetIsa, NativeError>> = OnceLock::new();
    static SOON: OnceLock<Result<OwnedTargetIsa, NativeError>> = OnceLock::new();
    let cell = match generation {
        Generation::FastCode => &FAST,
        Generation::Soon => &SOON,
    };
    cell.get_or_init(|| build_isa(generation)).clone()
}

fn build_isa(generation: Generation) -> Result<OwnedTargetIsa, NativeError> {
    let mut flags = settings::builder();
    flags
        .set("opt_level", optimisation(generation))
        .map_err(error)?;
    flags
        .set("regalloc_algorithm", register_allocator(generation))
        .map_err(error)?;
    flags.set("is_pic", "false").map_err(error)?;
    flags
        .set("use_colocated_libcalls", "false")
        .map_err(error)?;
    // The IR is straight-line code built from a checked tape; the
    // verifier only costs time outside debug builds.
    let verify = if cfg!(debug_assertions) {
        "true"
    } else {
        "false"
    };
    flags.set("enable_verifier", verify).map_err(error)?;
    cranelift_native::builder()
        .map_err(error)?
        .finish(settings::Flags::new(flags))
        .map_err(error)
}

/// A fresh module with the host's ISA and the elementary functions as symbols.
fn new_module(generation: Generation) -> Result<JITModule, NativeError> {
    let mut builder =
        JITBuilder::with_isa(isa(generation)?, cranelift_module::default_libcall_names());
    builder.symbol("vib_pow", native_pow as *const u8);
    builder.symbol("vib_sin_cos", native_sin_cos as *const u8);
    for &fun in FUNCTIONS {
        let (name, address) = function_symbol(fun);
        builder.symbol(name, address);
    }
    Ok(JITModule::new(builder))
}

/// Declares the symbols generated code calls in the module, in the order
/// of [`object::imports`]: the unary functions, `vib_pow`, `vib_sin_cos`.
fn declare_symbols(module: &mut JITModule) -> Result<Vec<FuncId>, NativeError> {
    let mut unary = module.make_signature();
    unary.params.push(AbiParam::new(types::F64));
    unary.returns.push(AbiParam::new(types::F64));
    let mut binary = unary.clone();
    binary.params.push(AbiParam::new(types::F64));
    let mut pair = unary.clone();
    pair.returns.push(AbiParam::new(types::F64));
    let signature = |name: &str| match name {
        "vib_pow" => &binary,
        "vib_sin_cos" => &pair,
        _ => &unary,
    };
    object::imports()
        .map(|name| {
            module
                .declare_function(name, Linkage::Import, signature(name))
                .map_err(error)
        })
        .collect()
}

/// Declares the elementary functions in the module and in `func`.
fn declare_imports(
    module: &mut JITModule,
    func: &mut cranelift_codegen::ir::Function,
) -> Result<Imports, NativeError> {
    let ids = declare_symbols(module)?;
    let mut references = Vec::new();
    for (&fun, &id) in FUNCTIONS.iter().zip(&ids) {
        references.push((fun, module.declare_func_in_func(id, func)));
    }
    let (&pow, &sin_cos) = match ids.get(FUNCTIONS.len()..) {
        Some([pow, sin_cos]) => (pow, sin_cos),
        _ => return Err(NativeError("the imports are not declared".into())),
    };
    Ok(Imports {
        unary: references,
        pow: module.declare_func_in_func(pow, func),
        sin_cos: module.declare_func_in_func(sin_cos, func),
    })
}

/// A tape's function's shape: it reads the tape's inputs, writes its outputs.
fn tape_shape(tape: &Tape) -> [u64; 3] {
    [tape.inputs() as u64, tape.outputs() as u64, 0]
}

/// A right-hand side's shape: its inputs (y, t, extra), n, its outputs' kind.
fn rhs_shape(tape: &Tape, n: usize, outputs: RhsOutputs) -> [u64; 3] {
    let kind = match outputs {
        RhsOutputs::Accelerations => 1,
        RhsOutputs::MassAndForce => 2,
    };
    [tape.inputs() as u64, n as u64, kind]
}

/// The names of the generated functions (in `perf`'s map of the code).
const TAPE_NAME: &str = "vib_tape";
const RHS_NAME: &str = "vib_rhs";

/// A tape's signature: inputs, outputs (see [`Entry`]).
fn tape_signature(module: &JITModule) -> Signature {
    let pointer = module.target_config().pointer_type();
    let mut signature = module.make_signature();
    signature.params.push(AbiParam::new(pointer));
    signature.params.push(AbiParam::new(pointer));
    signature
}

/// A right-hand side's signature: state, time, extra inputs, derivative,
/// returning the flag (see [`RhsEntry`]).
fn rhs_signature(module: &JITModule) -> Signature {
    let pointer = module.target_config().pointer_type();
    let mut signature = module.make_signature();
    signature.params.push(AbiParam::new(pointer));
    signature.params.push(AbiParam::new(types::F64));
    signature.params.push(AbiParam::new(pointer));
    signature.params.push(AbiParam::new(pointer));
    signature.returns.push(AbiParam::new(types::I8));
    signature
}

/// The code of `object` in a fresh module, as function `name` of `signature`.
fn load(
    object: &CodeObject,
    name: &str,
    signature: fn(&JITModule) -> Signature,
) -> Result<Code, NativeError> {
    // A module's ISA decides only the alignment of what is defined in it.
    let (code, _) = Code::new(Generation::FastCode, |module| {
        let imported = declare_symbols(module)?;
        let id = module
            .declare_function(name, Linkage::Export, &signature(module))
            .map_err(error)?;
        object.define(module, id, &imported)?;
        module.finalize_definitions().map_err(error)?;
        Ok((module.get_finalized_function(id), None))
    })?;
    Ok(code)
}

/// The key under which a cache keeps the code [`NativeTape::compile`]
/// generates from `tape` for `generation` on this host: this build of the
/// generator, Cranelift's version, the ISA and its flags, and every field
/// of the tape the generator reads.
pub fn tape_key(tape: &Tape, generation: Generation) -> Result<Vec<u8>, NativeError> {
    Ok(object::tape_key(build_key(generation)?, tape))
}

/// The key of the code [`NativeRhs::compile`] generates (see [`tape_key`]).
pub fn rhs_key(
    tape: &Tape,
    n: usize,
    outputs: RhsOutputs,
    generation: Generation,
) -> Result<Vec<u8>, NativeError> {
    Ok(object::rhs_key(build_key(generation)?, tape, n, outputs))
}

/// [`object::build_key`] of the ISA for `generation`, once per process.
fn build_key(generation: Generation) -> Result<&'static [u8], NativeError> {
    static FAST: OnceLock<Result<Vec<u8>, NativeError>> = OnceLock::new();
    static SOON: OnceLock<Result<Vec<u8>, NativeError>> = OnceLock::new();
    let cell = match generation {
        Generation::FastCode => &FAST,
        Generation::Soon => &SOON,
    };
    cell.get_or_init(|| Ok(object::build_key(&*isa(generation)?, generation)))
        .as_ref()
        .map(Vec::as_slice)
        .map_err(Clone::clone)
}

/// Defines the function built in `context` and returns its code, with its
/// object when `keep` asks for it.
fn define(
    module: &mut JITModule,
    context: &mut cranelift_codegen::Context,
    name: &str,
    keep: bool,
) -> Result<Defined, NativeError> {
    let id = module
        .declare_function(name, Linkage::Export, &context.func.signature)
        .map_err(error)?;
    module.define_function(id, context).map_err(error)?;
    let object = match context.compiled_code() {
        Some(code) if keep => CodeObject::capture(module, &context.func, id, code),
        _ => None,
    };
    module.clear_context(context);
    module.finalize_definitions().map_err(error)?;
    Ok((module.get_finalized_function(id), object))
}

/// The value of register `r`.
fn operand(values: &[Option<Value>], r: u32) -> Result<Value, NativeError> {
    values
        .get(r as usize)
        .copied()
        .flatten()
        .ok_or_else(|| NativeError(format!("register {r} read before it is written")))
}

/// The first result of a call.
fn result(b: &FunctionBuilder, call: cranelift_codegen::ir::Inst) -> Result<Value, NativeError> {
    b.inst_results(call)
        .first()
        .copied()
        .ok_or_else(|| NativeError("a call without a result".into()))
}

/// Emits every instruction of `tape` as SSA values; `input(b, k)` gives the
/// value of input `k`. Returns the value of each register.
fn emit_tape(
    b: &mut FunctionBuilder,
    imports: &Imports,
    tape: &Tape,
    input: &mut dyn FnMut(&mut FunctionBuilder, u32) -> Result<Value, NativeError>,
) -> Result<Vec<Option<Value>>, NativeError> {
    let mut values: Vec<Option<Value>> = vec![None; tape.len()];
    let call1 = |b: &mut FunctionBuilder, fun: Fun, x: Value| -> Result<Value, NativeError> {
        let reference = imports
            .unary
            .iter()
            .find(|(f, _)| *f == fun)
            .map(|(_, r)| *r)
            .ok_or_else(|| NativeError(format!("no symbol for {}", fun.name())))?;
        let call = b.ins().call(reference, &[x]);
        result(b, call)
    };
    for (i, op) in tape.ops().iter().enumerate() {
        let v = match *op {
            Op::Const(x) => b.ins().f64const(x),
            Op::Input(k) => {
                if k as usize >= tape.inputs() {
                    b.ins().f64const(f64::NAN)
                } else {
                    input(b, k)?
                }
            }
            Op::Add2(x, y) => {
                let (x, y) = (operand(&values, x)?, operand(&values, y)?);
                b.ins().fadd(x, y)
            }
            Op::Sub2(x, y) => {
                let (x, y) = (operand(&values, x)?, operand(&values, y)?);
                b.ins().fsub(x, y)
            }
            Op::AddConst(x, c) => {
                let x = operand(&values, x)?;
                let c = b.ins().f64const(c);
                b.ins().fadd(x, c)
            }
            Op::AddN(start, len, c) => {
                let mut acc = b.ins().f64const(c);
                for &r in tape.operand_slice(start, len) {
                    let x = operand(&values, r)?;
                    acc = b.ins().fadd(acc, x);
                }
                acc
            }
            Op::Mul2(x, y) => {
                let (x, y) = (operand(&values, x)?, operand(&values, y)?);
                b.ins().fmul(x, y)
            }
            Op::MulConst(x, c) => {
                let x = operand(&values, x)?;
                let c = b.ins().f64const(c);
                b.ins().fmul(x, c)
            }
            Op::MulN(start, len, c) => {
                let mut acc = b.ins().f64const(c);
                for &r in tape.operand_slice(start, len) {
                    let x = operand(&values, r)?;
                    acc = b.ins().fmul(acc, x);
                }
                acc
            }
            Op::Recip(x) => {
                let x = operand(&values, x)?;
                let one = b.ins().f64const(1.0);
                b.ins().fdiv(one, x)
            }
            Op::Square(x) => {
                let x = operand(&values, x)?;
                b.ins().fmul(x, x)
            }
            Op::PowI(x, k) => {
                let x = operand(&values, x)?;
                integer_power(b, x, k)
            }
            Op::Sqrt(x) => {
                let x = operand(&values, x)?;
                b.ins().sqrt(x)
            }
            Op::PowF(x, y) => {
                let x = operand(&values, x)?;
                let y = b.ins().f64const(y);
                let call = b.ins().call(imports.pow, &[x, y]);
                result(b, call)?
            }
            Op::Pow(x, y) => {
                let (x, y) = (operand(&values, x)?, operand(&values, y)?);
                let call = b.ins().call(imports.pow, &[x, y]);
                result(b, call)?
            }
            Op::Sin(x) => call1(b, Fun::Sin, operand(&values, x)?)?,
            Op::Cos(x) => call1(b, Fun::Cos, operand(&values, x)?)?,
            Op::SinCos(x, other, first_is_sin) => {
                let x = operand(&values, x)?;
                let call = b.ins().call(imports.sin_cos, &[x]);
                let (sine, cosine) = match b.inst_results(call) {
                    &[s, c] => (s, c),
                    _ => return Err(NativeError("sin_cos without two results".into())),
                };
                let (mine, theirs) = if first_is_sin {
                    (sine, cosine)
                } else {
                    (cosine, sine)
                };
                match values.get_mut(other as usize) {
                    Some(slot) => *slot = Some(theirs),
                    None => return Err(NativeError(format!("no register {other}"))),
                }
                mine
            }
            Op::Written => operand(&values, i as u32)?,
            Op::Call(fun, x) => {
                let x = operand(&values, x)?;
                match fun {
                    Fun::Abs => b.ins().fabs(x),
                    fun => call1(b, fun, x)?,
                }
            }
        };
        values[i] = Some(v);
    }
    Ok(values)
}

/// The flags of a load from an input slice: aligned, in bounds, and not
/// written while the function runs.
fn input_flags() -> MemFlagsData {
    MemFlagsData::trusted().with_readonly()
}

fn generate(module: &mut JITModule, tape: &Tape, keep: bool) -> Result<Defined, NativeError> {
    let mut context = module.make_context();
    context.func.signature = tape_signature(module);
    let imports = declare_imports(module, &mut context.func)?;
    let mut builder_context = FunctionBuilderContext::new();
    let mut b = FunctionBuilder::new(&mut context.func, &mut builder_context);
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    let (input_base, output_base) = match b.block_params(block) {
        &[i, o] => (i, o),
        _ => return Err(NativeError("unexpected entry parameters".into())),
    };
    let values = emit_tape(&mut b, &imports, tape, &mut |b, k| {
        let offset = i32::try_from(8 * k as usize).map_err(error)?;
        Ok(b.ins().load(types::F64, input_flags(), input_base, offset))
    })?;
    for (k, &r) in tape.output_registers().iter().enumerate() {
        let v = operand(&values, r)?;
        let offset = i32::try_from(8 * k).map_err(error)?;
        b.ins()
            .store(MemFlagsData::trusted(), v, output_base, offset);
    }
    b.ins().return_(&[]);
    b.finalize(module.target_config());
    define(module, &mut context, TAPE_NAME, keep)
}

/// x^k by the square-and-multiply loop of `f64::powi` (compiler-rt's
/// `__powidf2`), unrolled, so the rounding is the interpreter's.
fn integer_power(b: &mut FunctionBuilder, x: Value, k: i32) -> Value {
    let mut exponent = k.unsigned_abs();
    let mut base = x;
    let mut result: Option<Value> = None;
    loop {
        if exponent & 1 == 1 {
            result = Some(match result {
                None => base,
                Some(r) => b.ins().fmul(r, base),
            });
        }
        exponent /= 2;
        if exponent == 0 {
            break;
        }
        base = b.ins().fmul(base, base);
    }
    let result = match result {
        Some(r) => r,
        None => b.ins().f64const(1.0),
    };
    if k < 0 {
        let one = b.ins().f64const(1.0);
        b.ins().fdiv(one, result)
    } else {
        result
    }
}

/// The straight-line [`vib_core::symbolic::solve_mass_force`] on SSA values: the accelerations
/// and the flag (i8, 1 when every pivot was above 1e-300 and finite).
fn emit_solve(b: &mut FunctionBuilder, n: usize, outputs: &[Value]) -> (Vec<Value>, Value) {
    let (l, force) = outputs.split_at(n * n);
    let infinity = b.ins().f64const(f64::INFINITY);
    if n == 1 {
        let m = l[0];
        let a = b.ins().fdiv(force[0], m);
        let zero = b.ins().f64const(0.0);
        let positive = b.ins().fcmp(FloatCC::GreaterThan, m, zero);
        let finite = b.ins().fcmp(FloatCC::LessThan, m, infinity);
        return (vec![a], b.ins().band(positive, finite));
    }
    let mut factor = l.to_vec();
    let tiny = b.ins().f64const(1e-300);
    let one = b.ins().f64const(1.0);
    let mut ok = b.ins().iconst(types::I8, 1);
    for j in 0..n {
        let mut d = factor[j * n + j];
        for k in 0..j {
            let square = b.ins().fmul(factor[j * n + k], factor[j * n + k]);
            d = b.ins().fsub(d, square);
        }
        let above = b.ins().fcmp(FloatCC::GreaterThan, d, tiny);
        let finite = b.ins().fcmp(FloatCC::LessThan, d, infinity);
        let pivot = b.ins().band(above, finite);
        ok = b.ins().band(ok, pivot);
        let root = b.ins().sqrt(d);
        let reciprocal = b.ins().fdiv(one, root);
        factor[j * n + j] = reciprocal;
        for i in (j + 1)..n {
            let mut s = factor[i * n + j];
            for k in 0..j {
                let p = b.ins().fmul(factor[i * n + k], factor[j * n + k]);
                s = b.ins().fsub(s, p);
            }
            factor[i * n + j] = b.ins().fmul(s, reciprocal);
        }
    }
    let mut a: Vec<Value> = Vec::with_capacity(n);
    for i in 0..n {
        let mut s = force[i];
        for (k, &z) in a.iter().enumerate() {
            let p = b.ins().fmul(factor[i * n + k], z);
            s = b.ins().fsub(s, p);
        }
        a.push(b.ins().fmul(s, factor[i * n + i]));
    }
    for i in (0..n).rev() {
        let mut s = a[i];
        for k in (i + 1)..n {
            let p = b.ins().fmul(factor[k * n + i], a[k]);
            s = b.ins().fsub(s, p);
        }
        a[i] = b.ins().fmul(s, factor[i * n + i]);
    }
    (a, ok)
}

fn generate_rhs(
    module: &mut JITModule,
    tape: &Tape,
    n: usize,
    outputs: RhsOutputs,
    keep: bool,
) -> Result<Defined, NativeError> {
    let mut context = module.make_context();
    context.func.signature = rhs_signature(module);
    let imports = declare_imports(module, &mut context.func)?;
    let mut builder_context = FunctionBuilderContext::new();
    let mut b = FunctionBuilder::new(&mut context.func, &mut builder_context);
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    let (state, time, extra, derivative) = match b.block_params(block) {
        &[y, t, e, d] => (y, t, e, d),
        _ => return Err(NativeError("unexpected entry parameters".into())),
    };
    let mut loaded: Vec<Option<Value>> = vec![None; 2 * n];
    let load = |b: &mut FunctionBuilder, base: Value, index: usize| -> Result<Value, NativeError> {
        let offset = i32::try_from(8 * index).map_err(error)?;
        Ok(b.ins().load(types::F64, input_flags(), base, offset))
    };
    // q' = v first, before any call, so that no pointer has to survive a
    // call for it.
    for k in 0..n {
        let v = load(&mut b, state, n + k)?;
        loaded[n + k] = Some(v);
        let offset = i32::try_from(8 * k).map_err(error)?;
        b.ins()
            .store(MemFlagsData::trusted(), v, derivative, offset);
    }
    let values = emit_tape(&mut b, &imports, tape, &mut |b, k| {
        let k = k as usize;
        if k < 2 * n {
            match loaded[k] {
                Some(v) => Ok(v),
                None => {
                    let v = load(b, state, k)?;
                    loaded[k] = Some(v);
                    Ok(v)
                }
            }
        } else if k == 2 * n {
            Ok(time)
        } else {
            load(b, extra, k - 2 * n - 1)
        }
    })?;
    let results = tape
        .output_registers()
        .iter()
        .map(|&r| operand(&values, r))
        .collect::<Result<Vec<Value>, NativeError>>()?;
    let (accelerations, ok) = match outputs {
        RhsOutputs::Accelerations => (results, b.ins().iconst(types::I8, 1)),
        RhsOutputs::MassAndForce => emit_solve(&mut b, n, &results),
    };
    for (k, &a) in accelerations.iter().enumerate() {
        let offset = i32::try_from(8 * (n + k)).map_err(error)?;
        b.ins()
            .store(MemFlagsData::trusted(), a, derivative, offset);
    }
    b.ins().return_(&[ok]);
    b.finalize(module.target_config());
    define(module, &mut context, RHS_NAME, keep)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two allocators' code gives the same bits (the property tests
    /// compare both with the interpreter on every example).
    #[test]
    fn code_generated_soon_gives_the_bits_of_the_fast_code() {
        let mut store = vib_core::symbolic::Store::new();
        let x = store.constant("x", 0.0);
        let y = store.constant("y", 0.0);
        let Ok(sum) = store.parse("sin(x*y) + x/y") else {
            panic!("the expression parses")
        };
        let Ok(tape) = Tape::compile(&store, &[sum], &[x, y]) else {
            panic!("the tape compiles")
        };
        let (Ok(fast), Ok(soon)) = (
            NativeTape::compile(&tape, Generation::FastCode),
            NativeTape::compile(&tape, Generation::Soon),
        ) else {
            panic!("both generate")
        };
        for (a, b) in [(0.3, -1.7), (2.5, 0.125), (-4.0, 9.5)] {
            let (mut one, mut two) = ([0.0], [0.0]);
            fast.eval(&[a, b], &mut one);
            soon.eval(&[a, b], &mut two);
            assert_eq!(one[0].to_bits(), two[0].to_bits());
        }
        assert_eq!(register_allocator(Generation::Soon), "single_pass");
        assert_eq!(optimisation(Generation::Soon), "none");
    }
}
