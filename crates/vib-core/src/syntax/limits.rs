//! The bounds on nesting that keep parsing and every recursion after it
//! finite (the parser enforces them; its errors quote them).

/// Deepest nesting of `(`/`[` accepted before pest runs.
pub const MAX_NESTING: usize = 200;
/// Deepest AST accepted (a power chain `x^x^x^…` nests without parentheses).
pub const MAX_AST_DEPTH: usize = 1000;
