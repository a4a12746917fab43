//! Generated code as data, for a cache of code between runs: a function's
//! relocatable machine code ([`CodeObject`]: its bytes and its relocations
//! against the elementary functions, by name), the key that says what it
//! was generated from ([`rhs_key`], [`tape_key`]: this crate's build, the
//! Cranelift version and flags, the host's ISA and every field of the tape
//! the generator reads), as bytes ([`CodeObject::to_bytes`],
//! [`CodeObject::from_bytes`]). Loading an object
//! defines its bytes in a fresh module, which applies the relocations to
//! this process's addresses: the code is the generated code, byte for byte.
//! No I/O here: the caller keeps the bytes (with their key) in files.

use cranelift_codegen::binemit::Reloc;
use cranelift_codegen::ir::Function;
use cranelift_codegen::isa::TargetIsa;
use cranelift_jit::JITModule;
use cranelift_module::{FuncId, Module, ModuleReloc, ModuleRelocTarget};

use vib_core::symbolic::{Generation, Op, RhsOutputs, Tape};

/// The machine code of one function with its relocations, as generated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodeObject {
    /// What the function reads and writes: a tape's inputs and outputs, or
    /// a right-hand side's inputs, coordinates and kind of outputs; loading
    /// checks it against the tape the caller has (the code reads and writes
    /// as many values as the tape it was generated from).
    shape: [u64; 3],
    alignment: u64,
    bytes: Vec<u8>,
    relocs: Vec<ObjectReloc>,
}

/// One relocation: at `offset`, the address of import `symbol` (an index
/// into [`IMPORTS`]) plus `addend`, written as [`RELOC_KINDS`]`[kind]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct ObjectReloc {
    offset: u32,
    kind: u8,
    symbol: u8,
    addend: i64,
}

/// The relocations an object may hold, with the bytes each writes: the
/// ones a non-PIC module applies itself (any other kind makes the code
/// uncacheable).
const RELOC_KINDS: [(Reloc, u32); 5] = [
    (Reloc::Abs8, 8),
    (Reloc::Abs4, 4),
    (Reloc::X86PCRel4, 4),
    (Reloc::X86CallPCRel4, 4),
    (Reloc::Arm64Call, 4),
];

/// Addends beyond this are no relocation this crate generates.
const MAX_ADDEND: i64 = 1 << 20;

/// The symbols generated code may call, in the order of their indices.
pub(crate) fn imports() -> impl Iterator<Item = &'static str> {
    super::FUNCTIONS
        .iter()
        .map(|&fun| super::function_symbol(fun).0)
        .chain(["vib_pow", "vib_sin_cos"])
}

impl CodeObject {
    /// The object of the function `id` just compiled in `module` (its
    /// `code` and `func`); None when a relocation is of a kind or target an
    /// object does not hold.
    pub(crate) fn capture(
        module: &JITModule,
        func: &Function,
        id: FuncId,
        code: &cranelift_codegen::CompiledCode,
    ) -> Option<CodeObject> {
        let mut relocs = Vec::new();
        for reloc in code.buffer.relocs() {
            let reloc = ModuleReloc::from_mach_reloc(reloc, func, id);
            let ModuleRelocTarget::User { index, .. } = reloc.name else {
                return None;
            };
            let name = module
                .declarations()
                .get_function_decl(FuncId::from_u32(index))
                .name
                .as_deref()?;
            let symbol = imports().position(|import| import == name)?;
            let kind = RELOC_KINDS.iter().position(|(k, _)| *k == reloc.kind)?;
            relocs.push(ObjectReloc {
                offset: reloc.offset,
                kind: u8::try_from(kind).ok()?,
                symbol: u8::try_from(symbol).ok()?,
                addend: reloc.addend,
            });
        }
        let object = CodeObject {
            shape: [0; 3],
            alignment: u64::from(code.buffer.alignment),
            bytes: code.code_buffer().to_vec(),
            relocs,
        };
        object.is_sound().then_some(object)
    }

    /// The object with its function's `shape` (see [`CodeObject::shape`]).
    pub(crate) fn shaped(mut self, shape: [u64; 3]) -> CodeObject {
        self.shape = shape;
        self
    }

    /// What the function reads and writes, for the caller to compare.
    pub(crate) fn shape(&self) -> [u64; 3] {
        self.shape
    }

    /// Every relocation inside the bytes, of a known kind and symbol, with
    /// a small addend; a power-of-two alignment.
    fn is_sound(&self) -> bool {
        let symbols = imports().count();
        self.alignment.is_power_of_two()
            && self.alignment <= 4096
            && !self.bytes.is_empty()
            && self.relocs.iter().all(|r| {
                RELOC_KINDS
                    .get(usize::from(r.kind))
                    .is_some_and(|(_, size)| {
                        r.offset
                            .checked_add(*size)
                            .is_some_and(|end| end as usize <= self.bytes.len())
                    })
                    && usize::from(r.symbol) < symbols
                    && r.addend.abs() <= MAX_ADDEND
            })
    }

    /// Defines the object as function `id` of `module` (whose imports are
    /// `imported`, by index): the bytes with their relocations, applied when
    /// the module finalizes.
    pub(crate) fn define(
        &self,
        module: &mut JITModule,
        id: FuncId,
        imported: &[FuncId],
    ) -> Result<(), super::NativeError> {
        let relocs = self
            .relocs
            .iter()
            .map(|r| {
                let symbol = imported.get(usize::from(r.symbol)).ok_or_else(|| {
                    super::NativeError("a relocation to an unknown symbol".into())
                })?;
                let (kind, _) = RELOC_KINDS[usize::from(r.kind) % RELOC_KINDS.len()];
                Ok(ModuleReloc {
                    offset: r.offset,
                    kind,
                    name: ModuleRelocTarget::user(0, symbol.as_u32()),
                    addend: r.addend,
                })
            })
            .collect::<Result<Vec<_>, super::NativeError>>()?;
        module
            .define_function_bytes(id, self.alignment, &self.bytes, &relocs)
            .map_err(super::error)
    }

    /// The object as bytes (for a cache's file, which adds its key and a
    /// checksum).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.bytes.len() + 14 * self.relocs.len() + 56);
        for part in self.shape {
            put(&mut out, &part.to_le_bytes());
        }
        put(&mut out, &self.alignment.to_le_bytes());
        put_bytes(&mut out, &self.bytes);
        put(&mut out, &(self.relocs.len() as u64).to_le_bytes());
        for r in &self.relocs {
            put(&mut out, &r.offset.to_le_bytes());
            out.extend([r.kind, r.symbol]);
            put(&mut out, &r.addend.to_le_bytes());
        }
        out
    }

    /// The object [`CodeObject::to_bytes`] wrote, when `bytes` are exactly
    /// that and its relocations are sound; None otherwise.
    pub fn from_bytes(bytes: &[u8]) -> Option<CodeObject> {
        let mut reader = Reader(bytes);
        let shape = [reader.u64()?, reader.u64()?, reader.u64()?];
        let alignment = reader.u64()?;
        let code = reader.bytes()?.to_vec();
        let count = usize::try_from(reader.u64()?).ok()?;
        let mut relocs = Vec::with_capacity(count.min(bytes.len() / 14));
        for _ in 0..count {
            let offset = u32::from_le_bytes(reader.take(4)?.try_into().ok()?);
            let (kind, symbol) = match reader.take(2)? {
                &[kind, symbol] => (kind, symbol),
                _ => return None,
            };
            let addend = i64::from_le_bytes(reader.take(8)?.try_into().ok()?);
            relocs.push(ObjectReloc {
                offset,
                kind,
                symbol,
                addend,
            });
        }
        let object = CodeObject {
            shape,
            alignment,
            bytes: code,
            relocs,
        };
        (reader.0.is_empty() && object.is_sound()).then_some(object)
    }
}

fn put(out: &mut Vec<u8>, bytes: &[u8]) {
    out.extend_from_slice(bytes);
}

/// A length, then the bytes.
fn put_bytes(out: &mut Vec<u8>, bytes: &[u8]) {
    put(out, &(bytes.len() as u64).to_le_bytes());
    put(out, bytes);
}

/// Reads bytes front to back; None past their end.
struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let (head, rest) = self.0.split_at_checked(n)?;
        self.0 = rest;
        Some(head)
    }

    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    fn bytes(&mut self) -> Option<&'a [u8]> {
        let n = usize::try_from(self.u64()?).ok()?;
        self.take(n)
    }
}

/// This crate's source, hashed when it is compiled: code generated by a
/// build whose generator differs is never loaded by this one.
const SOURCE_HASH: u64 = xxhash_rust::const_xxh3::xxh3_64_with_seed(
    include_bytes!("object.rs"),
    xxhash_rust::const_xxh3::xxh3_64(include_bytes!("lib.rs")),
);

/// The Cranelift release this crate generates with (its Cargo.toml).
const CRANELIFT_VERSION: &str = "cranelift 0.135.11";

/// What decides the code of a function besides its tape: this build of the
/// generator, Cranelift's version, the ISA with every flag, the generation.
pub(crate) fn build_key(isa: &dyn TargetIsa, generation: Generation) -> Vec<u8> {
    let mut key = Vec::new();
    let out = &mut key;
    put_bytes(out, env!("CARGO_PKG_VERSION").as_bytes());
    put(out, &SOURCE_HASH.to_le_bytes());
    put_bytes(out, CRANELIFT_VERSION.as_bytes());
    put_bytes(out, isa.triple().to_string().as_bytes());
    put_bytes(out, isa.flags().to_string().as_bytes());
    for flag in isa.isa_flags() {
        put_bytes(out, flag.to_string().as_bytes());
    }
    out.push(match generation {
        Generation::FastCode => 0,
        Generation::Soon => 1,
    });
    key
}

/// Every field of `tape` the generator reads: its sizes, each operation
/// with its operands (the bits of each constant), the output registers.
fn tape_fields(out: &mut Vec<u8>, tape: &Tape) {
    put(out, &(tape.inputs() as u64).to_le_bytes());
    put(out, &(tape.len() as u64).to_le_bytes());
    let register = |out: &mut Vec<u8>, r: u32| put(out, &r.to_le_bytes());
    let number = |out: &mut Vec<u8>, x: f64| put(out, &x.to_bits().to_le_bytes());
    for op in tape.ops() {
        match *op {
            Op::Const(x) => {
                out.push(0);
                number(out, x);
            }
            Op::Input(k) => {
                out.push(1);
                register(out, k);
            }
            Op::Add2(x, y) => {
                out.push(2);
                register(out, x);
                register(out, y);
            }
            Op::Sub2(x, y) => {
                out.push(3);
                register(out, x);
                register(out, y);
            }
            Op::AddConst(x, c) => {
                out.push(4);
                register(out, x);
                number(out, c);
            }
            Op::AddN(start, len, c) | Op::MulN(start, len, c) => {
                out.push(if matches!(op, Op::AddN(..)) { 5 } else { 6 });
                let operands = tape.operand_slice(start, len);
                put(out, &(operands.len() as u64).to_le_bytes());
                for &r in operands {
                    register(out, r);
                }
                number(out, c);
            }
            Op::Mul2(x, y) => {
                out.push(7);
                register(out, x);
                register(out, y);
            }
            Op::MulConst(x, c) => {
                out.push(8);
                register(out, x);
                number(out, c);
            }
            Op::Recip(x) => {
                out.push(9);
                register(out, x);
            }
            Op::Square(x) => {
                out.push(10);
                register(out, x);
            }
            Op::PowI(x, k) => {
                out.push(11);
                register(out, x);
                put(out, &k.to_le_bytes());
            }
            Op::Sqrt(x) => {
                out.push(12);
                register(out, x);
            }
            Op::PowF(x, y) => {
                out.push(13);
                register(out, x);
                number(out, y);
            }
            Op::Pow(x, y) => {
                out.push(14);
                register(out, x);
                register(out, y);
            }
            Op::Sin(x) => {
                out.push(15);
                register(out, x);
            }
            Op::Cos(x) => {
                out.push(16);
                register(out, x);
            }
            Op::SinCos(x, other, first_is_sin) => {
                out.push(17);
                register(out, x);
                register(out, other);
                out.push(u8::from(first_is_sin));
            }
            Op::Written => out.push(18),
            Op::Call(fun, x) => {
                out.push(19);
                put_bytes(out, fun.name().as_bytes());
                register(out, x);
            }
        }
    }
    put(out, &(tape.outputs() as u64).to_le_bytes());
    for &r in tape.output_registers() {
        register(out, r);
    }
}

/// The key of the code [`super::NativeTape::compile`] generates from
/// `tape` with the generator built as `build` ([`build_key`]).
pub(crate) fn tape_key(build: &[u8], tape: &Tape) -> Vec<u8> {
    let mut out = b"tape\n".to_vec();
    put(&mut out, build);
    tape_fields(&mut out, tape);
    out
}

/// The key of the code [`super::NativeRhs::compile`] generates from
/// `tape` of `n` coordinates with `outputs` with the generator built as
/// `build` ([`build_key`]).
pub(crate) fn rhs_key(build: &[u8], tape: &Tape, n: usize, outputs: RhsOutputs) -> Vec<u8> {
    let mut out = b"rhs\n".to_vec();
    put(&mut out, build);
    put(&mut out, &(n as u64).to_le_bytes());
    out.push(match outputs {
        RhsOutputs::Accelerations => 0,
        RhsOutputs::MassAndForce => 1,
    });
    tape_fields(&mut out, tape);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NativeTape;

    /// The tape of `expressions` in x and y.
    fn tape_of(expressions: &[&str]) -> Tape {
        let mut store = vib_core::symbolic::Store::new();
        let x = store.constant("x", 0.0);
        let y = store.constant("y", 0.0);
        let ids: Vec<_> = expressions
            .iter()
            .map(|e| store.parse(e).unwrap_or_else(|_| panic!("{e} parses")))
            .collect();
        Tape::compile(&store, &ids, &[x, y]).unwrap_or_else(|_| panic!("the tape compiles"))
    }

    #[test]
    fn a_loaded_object_gives_the_bits_of_the_code_it_was_kept_from() {
        let tape = tape_of(&["sin(x*y) + x/y + cos(x)*sin(x)", "x^y + exp(y) + abs(x)"]);
        let Ok((code, Some(object))) = NativeTape::compile_keeping(&tape, Generation::Soon) else {
            panic!("the code is generated with its object")
        };
        let Ok(key) = crate::tape_key(&tape, Generation::Soon) else {
            panic!("the key")
        };
        assert!(!key.is_empty());
        let Some(read) = CodeObject::from_bytes(&object.to_bytes()) else {
            panic!("the object reads back")
        };
        assert_eq!(read, object);
        let Ok(loaded) = NativeTape::load(&read, &tape) else {
            panic!("the object loads")
        };
        let other = tape_of(&["x + y"]);
        assert!(
            NativeTape::load(&read, &other).is_err(),
            "another size of tape"
        );
        for (a, b) in [(0.3, -1.7), (2.5, 0.125), (-4.0, 9.5)] {
            let (mut one, mut two) = ([0.0; 2], [0.0; 2]);
            code.eval(&[a, b], &mut one);
            loaded.eval(&[a, b], &mut two);
            assert_eq!(one.map(f64::to_bits), two.map(f64::to_bits));
        }
    }
}
