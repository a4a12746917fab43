//! Machine code for a compiled [`Tape`], generated with Cranelift: one
//! function `(inputs: *const f64, outputs: *mut f64)` in which every tape
//! register is an SSA value (no scratch memory, no dispatch), constants are
//! immediates, and the elementary functions are calls of the same Rust
//! functions the interpreter calls (registered as symbols), so the two give
//! the same numbers. The interpreter stays the reference and the fallback
//! where Cranelift has no backend for the host.
//!
//! It lives in the symbolic layer beside the tape because it is another way
//! to evaluate a tape and knows nothing of mechanics; `mechanics` picks it.

use std::fmt;
use std::sync::Arc;

use cranelift_codegen::ir::{AbiParam, InstBuilder, MemFlagsData, Value, types};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module};

use super::compile::{Op, Tape};
use super::store::Fun;

/// Why a tape could not be turned into machine code (the caller falls back
/// to the interpreter).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NativeError(pub String);

impl fmt::Display for NativeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "native code generation failed: {}", self.0)
    }
}

type Entry = unsafe extern "C" fn(*const f64, *mut f64);

/// The generated code and the module that owns its memory.
struct Code {
    module: Option<JITModule>,
    entry: Entry,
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
    /// Generates the code for `tape`.
    pub fn compile(tape: &Tape) -> Result<NativeTape, NativeError> {
        let mut flags = settings::builder();
        flags.set("opt_level", "speed").map_err(error)?;
        flags.set("is_pic", "false").map_err(error)?;
        flags
            .set("use_colocated_libcalls", "false")
            .map_err(error)?;
        let isa = cranelift_native::builder()
            .map_err(error)?
            .finish(settings::Flags::new(flags))
            .map_err(error)?;
        let mut builder = JITBuilder::with_isa(isa, cranelift_module::default_libcall_names());
        builder.symbol("vib_pow", native_pow as *const u8);
        for &fun in FUNCTIONS {
            let (name, address) = function_symbol(fun);
            builder.symbol(name, address);
        }
        let mut module = JITModule::new(builder);
        match generate(&mut module, tape) {
            Ok(entry) => Ok(NativeTape {
                code: Arc::new(Code {
                    module: Some(module),
                    entry,
                }),
                inputs: tape.inputs(),
                outputs: tape.outputs(),
            }),
            Err(e) => {
                // SAFETY: no pointer into the module escaped.
                unsafe { module.free_memory() };
                Err(e)
            }
        }
    }

    /// Evaluates every output, as [`Tape::eval`] does; NaN everywhere when
    /// a slice is too short.
    pub fn eval(&self, inputs: &[f64], out: &mut [f64]) {
        if inputs.len() < self.inputs || out.len() < self.outputs {
            out.fill(f64::NAN);
            return;
        }
        // SAFETY: the code reads `self.inputs` values from `inputs` and writes
        // `self.outputs` values to `out`; both lengths were checked above.
        unsafe { (self.code.entry)(inputs.as_ptr(), out.as_mut_ptr()) }
    }
}

fn generate(module: &mut JITModule, tape: &Tape) -> Result<Entry, NativeError> {
    let pointer = module.target_config().pointer_type();
    let mut context = module.make_context();
    context.func.signature.params.push(AbiParam::new(pointer));
    context.func.signature.params.push(AbiParam::new(pointer));
    let mut unary = module.make_signature();
    unary.params.push(AbiParam::new(types::F64));
    unary.returns.push(AbiParam::new(types::F64));
    let mut binary = unary.clone();
    binary.params.push(AbiParam::new(types::F64));
    let mut declared: Vec<(Fun, FuncId)> = Vec::new();
    for &fun in FUNCTIONS {
        let id = module
            .declare_function(function_symbol(fun).0, Linkage::Import, &unary)
            .map_err(error)?;
        declared.push((fun, id));
    }
    let pow_id = module
        .declare_function("vib_pow", Linkage::Import, &binary)
        .map_err(error)?;

    let mut builder_context = FunctionBuilderContext::new();
    let mut b = FunctionBuilder::new(&mut context.func, &mut builder_context);
    let references: Vec<(Fun, _)> = declared
        .iter()
        .map(|&(fun, id)| (fun, module.declare_func_in_func(id, b.func)))
        .collect();
    let pow_ref = module.declare_func_in_func(pow_id, b.func);
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    let (input_base, output_base) = match b.block_params(block) {
        &[i, o] => (i, o),
        _ => return Err(NativeError("unexpected entry parameters".into())),
    };
    let memory = MemFlagsData::trusted();
    let mut values: Vec<Option<Value>> = vec![None; tape.len()];
    let operand = |values: &[Option<Value>], r: u32| -> Result<Value, NativeError> {
        values
            .get(r as usize)
            .copied()
            .flatten()
            .ok_or_else(|| NativeError(format!("register {r} read before it is written")))
    };
    let call1 = |b: &mut FunctionBuilder, fun: Fun, x: Value| -> Result<Value, NativeError> {
        let reference = references
            .iter()
            .find(|(f, _)| *f == fun)
            .map(|(_, r)| *r)
            .ok_or_else(|| NativeError(format!("no symbol for {}", fun.name())))?;
        let call = b.ins().call(reference, &[x]);
        b.inst_results(call)
            .first()
            .copied()
            .ok_or_else(|| NativeError("a call without a result".into()))
    };
    for (i, op) in tape.ops().iter().enumerate() {
        let v = match *op {
            Op::Const(x) => b.ins().f64const(x),
            Op::Input(k) => {
                if k as usize >= tape.inputs() {
                    b.ins().f64const(f64::NAN)
                } else {
                    let offset = i32::try_from(8 * k as usize).map_err(error)?;
                    b.ins().load(types::F64, memory, input_base, offset)
                }
            }
            Op::Add2(x, y) => {
                let (x, y) = (operand(&values, x)?, operand(&values, y)?);
                b.ins().fadd(x, y)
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
                integer_power(&mut b, x, k)
            }
            Op::Sqrt(x) => {
                let x = operand(&values, x)?;
                b.ins().sqrt(x)
            }
            Op::PowF(x, y) => {
                let x = operand(&values, x)?;
                let y = b.ins().f64const(y);
                let call = b.ins().call(pow_ref, &[x, y]);
                b.inst_results(call)[0]
            }
            Op::Pow(x, y) => {
                let (x, y) = (operand(&values, x)?, operand(&values, y)?);
                let call = b.ins().call(pow_ref, &[x, y]);
                b.inst_results(call)[0]
            }
            Op::Sin(x) => call1(&mut b, Fun::Sin, operand(&values, x)?)?,
            Op::Cos(x) => call1(&mut b, Fun::Cos, operand(&values, x)?)?,
            Op::SinCos(x, other, first_is_sin) => {
                let x = operand(&values, x)?;
                let sine = call1(&mut b, Fun::Sin, x)?;
                let cosine = call1(&mut b, Fun::Cos, x)?;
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
                    fun => call1(&mut b, fun, x)?,
                }
            }
        };
        values[i] = Some(v);
    }
    for (k, &r) in tape.output_registers().iter().enumerate() {
        let v = operand(&values, r)?;
        let offset = i32::try_from(8 * k).map_err(error)?;
        b.ins().store(memory, v, output_base, offset);
    }
    b.ins().return_(&[]);
    b.finalize(module.target_config());
    let id = module
        .declare_function("vib_tape", Linkage::Export, &context.func.signature)
        .map_err(error)?;
    module.define_function(id, &mut context).map_err(error)?;
    module.clear_context(&mut context);
    module.finalize_definitions().map_err(error)?;
    let address = module.get_finalized_function(id);
    // SAFETY: `address` is the finalized code of a function with exactly the
    // signature (pointer, pointer) -> () in the platform's C calling convention.
    Ok(unsafe { std::mem::transmute::<*const u8, Entry>(address) })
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
/// generated at the first evaluation (a tape never evaluated costs
/// nothing) and shared by clones.
#[derive(Debug, Clone)]
pub struct Evaluator {
    tape: Tape,
    backend: Backend,
    native: Option<NativeTape>,
    generated: bool,
    scratch: Vec<f64>,
}

impl Evaluator {
    /// An evaluator of `tape` with `backend`.
    pub fn new(tape: Tape, backend: Backend) -> Evaluator {
        Evaluator {
            scratch: match backend {
                Backend::Interpreter => tape.scratch(),
                Backend::Native => Vec::new(),
            },
            tape,
            backend,
            native: None,
            generated: false,
        }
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
            self.generated = true;
            self.native = NativeTape::compile(&self.tape).ok();
            if self.native.is_none() {
                self.scratch = self.tape.scratch();
            }
        }
        match &self.native {
            Some(native) => native.eval(inputs, out),
            None => self.tape.eval(inputs, &mut self.scratch, out),
        }
    }
}
