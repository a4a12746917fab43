//! The syntax of `.vib` files: the AST ([`ast`]), the parser that builds it
//! ([`parse`]: the pest grammar `grammar/vib.pest`, the one parser and the
//! only user of pest), its typed errors ([`SyntaxError`]) and a printer
//! ([`print_file`]) whose output parses back to the same AST.

pub mod ast;
mod error;
mod limits;
mod number;
mod parser;
mod printer;

pub use error::{Expected, FoundHint, StatementEnd, SyntaxError};
pub use limits::{MAX_AST_DEPTH, MAX_NESTING};
pub use parser::{KEYWORDS, parse, parse_unit};
pub(crate) use parser::{Scanned, parse_scanned, scan};
pub use printer::{print_expr, print_file, print_number, print_statement, print_unit};
