//! The syntax of `.vib` files: the AST ([`ast`]), the parser that builds it
//! ([`parse`]: a hand-written reader of valid statements, with the pest
//! grammar of record behind it for everything else and every syntax error;
//! the only user of pest) and a printer ([`print_file`]) whose output parses
//! back to the same AST.

pub mod ast;
mod fast;
mod parser;
mod printer;

pub(crate) use parser::parse_here;
pub use parser::{
    KEYWORDS, LARGE_STACK, MAX_AST_DEPTH, MAX_NESTING, parse, parse_unit, with_large_stack,
};
pub use printer::{print_expr, print_file, print_number, print_statement, print_unit};
