//! The checked model: [`check_source`] turns source text into a [`Model`]
//! (parse, resolve names, check dimensions, apply `--set` overrides, compute
//! constant values). The contract types live in [`types`] and are
//! re-exported here.

mod checker;
mod eval;
mod overrides;
pub mod types;

pub use crate::syntax::KEYWORDS;
pub use checker::{FUNCTIONS, MAX_EXPR_DEPTH};
pub use eval::{apply_func, eval_constant, sign};
pub use overrides::{
    Override, apply_overrides, override_value, parse_override, resolve_unit_text, split_number,
};
pub use types::*;

use crate::diagnostics::Diagnostic;

/// Why a source did not give a model.
#[derive(Debug, Clone, PartialEq)]
pub enum CheckError {
    /// Errors in the model file (exit status 1), each located.
    Model(Vec<Diagnostic>),
    /// A usage error such as an override of an unknown parameter (exit status 2).
    Usage(String),
}

/// Parses and checks `source`, applies `overrides`, and computes the
/// constant lets, ranges and initial state. A usage error (bad override)
/// comes back as one diagnostic whose [`Diagnostic::is_usage`] is true; use
/// [`check_source_detailed`] to get it as a separate variant.
pub fn check_source(source: &str, overrides: &[Override]) -> Result<Model, Vec<Diagnostic>> {
    check_source_detailed(source, overrides).map_err(|error| match error {
        CheckError::Model(diagnostics) => diagnostics,
        CheckError::Usage(message) => vec![Diagnostic::usage(message)],
    })
}

/// Like [`check_source`], with model and usage errors kept apart.
/// Runs on a thread with a large stack ([`crate::syntax::with_large_stack`]).
pub fn check_source_detailed(source: &str, overrides: &[Override]) -> Result<Model, CheckError> {
    crate::syntax::with_large_stack(|| check_here(source, overrides))
}

fn check_here(source: &str, overrides: &[Override]) -> Result<Model, CheckError> {
    let file = crate::syntax::parse_here(source).map_err(CheckError::Model)?;
    let (mut model, deferred) = checker::check_file(source, &file).map_err(CheckError::Model)?;
    apply_overrides(&mut model, overrides).map_err(CheckError::Usage)?;
    checker::finalize(&mut model, &deferred).map_err(CheckError::Model)?;
    Ok(model)
}
