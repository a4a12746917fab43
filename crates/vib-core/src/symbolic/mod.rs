//! The symbolic core: an expression store with shared subterms and
//! canonical forms over exact rationals, calculus (∂, d/dt, substitution,
//! expansion), simplification (trigonometric identities, collection,
//! factoring), printing (text, LaTeX), parsing of the printed form, and
//! compilation to a fast f64 evaluator (and, through an installed
//! [`CodeGenerator`], to machine code).

mod calculus;
mod codegen;
mod compile;
mod gradient;
mod number;
mod parse;
mod print;
mod simplify;
mod store;

pub use calculus::EXPANSION_LIMIT;
pub use codegen::{
    Backend, CodeGenerator, Evaluator, Generation, NativeError, NativeRhs, NativeTape, PendingRhs,
    RhsCode, RhsOutputs, TapeCode, code_generator, install_code_generator, keep_generated,
    solve_mass_force,
};
pub use compile::{Op, Tape, UnboundSymbol};
pub use number::Num;
pub use parse::ParseError;
pub use print::{Syntax, format_float, latex_decorated, latex_name, subscript_digit};
pub use store::{Fun, FxMap, Id, Node, Store, SymId, SymKind, Symbol};
