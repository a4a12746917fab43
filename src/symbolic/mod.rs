//! The symbolic core: an expression store with shared subterms and
//! canonical forms over exact rationals, calculus (∂, d/dt, substitution,
//! expansion), simplification (trigonometric identities, collection,
//! factoring), printing (text, LaTeX), parsing of the printed form, and
//! compilation to a fast f64 evaluator.

mod calculus;
mod compile;
mod native;
mod number;
mod parse;
mod print;
mod simplify;
mod store;

pub use calculus::EXPANSION_LIMIT;
pub use compile::{Tape, UnboundSymbol};
pub use native::{
    Backend, Evaluator, NativeError, NativeRhs, NativeTape, RhsOutputs, solve_mass_force,
};
pub use number::Num;
pub use parse::ParseError;
pub use print::{Syntax, format_float, latex_decorated, latex_name};
pub use store::{Fun, FxMap, Id, Node, Store, SymId, SymKind, Symbol};
