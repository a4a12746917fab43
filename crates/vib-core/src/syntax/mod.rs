//! The syntax of `.vib` files: the AST ([`ast`]), the parser that builds it
//! ([`parse`]: the pest grammar `grammar/vib.pest`, the one parser and the
//! only user of pest), its typed errors ([`SyntaxError`]) and a printer
//! ([`print_file`]) whose output parses back to the same AST; the one
//! table of statements ([`STATEMENTS`]) and the one identifier class
//! ([`is_ident_start`], [`is_ident_continue`]).

pub mod ast;
mod error;
mod ident;
mod layout;
mod limits;
mod lookalikes;
mod number;
mod parser;
mod printer;
mod statements;

pub use error::{Expected, FoundHint, StatementEnd, SyntaxError};
pub use ident::{is_ident_continue, is_ident_start, is_identifier};
pub use layout::{CONTINUATION, LayoutError, format_source};
pub use limits::{MAX_AST_DEPTH, MAX_NESTING};
pub(crate) use parser::{Scanned, parse_scanned, parse_scanned_partial, scan};
pub use parser::{parse, parse_partial, parse_unit};
pub use printer::{print_expr, print_file, print_number, print_statement, print_unit};
pub use statements::{KEYWORDS, Keyword, STATEMENTS, StatementDef, keyword_list, statement};
