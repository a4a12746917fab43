//! The checked model: [`check_source`] turns source text into a [`Model`]
//! (parse, resolve names, check dimensions, apply overrides, compute
//! constant values). The contract types live in [`types`] and are
//! re-exported here; the errors are typed ([`ModelError`]: a
//! [`SyntaxError`] or a [`CheckProblem`]) and become [`Diagnostic`]s to render.

mod check;
mod eval;
mod overrides;
mod partial;
mod problem;
pub mod types;
mod warning;

pub use crate::syntax::KEYWORDS;
pub use eval::{apply_func, eval_constant, sign};
pub use overrides::{
    Override, OverrideError, apply_overrides, override_value, parse_override, resolve_unit_text,
    split_number,
};
pub use partial::{PartialModel, check_partial};
pub use problem::{
    CheckProblem, CheckWarning, Energy, ModelError, NameHint, QuantityRole, Reserved,
};
pub use types::*;

use crate::diagnostics::Diagnostic;
pub use crate::syntax::SyntaxError;

/// Why a source did not give a model.
#[derive(Debug, Clone, PartialEq)]
pub enum CheckError {
    /// Errors in the model file (exit status 1), each located: the syntax
    /// errors of the statements that do not parse, else the checker's.
    Model(Vec<ModelError>),
    /// An override that cannot be applied, such as one of an unknown
    /// parameter (a usage error, exit status 2).
    Usage(OverrideError),
}

/// Parses and checks `source`, applies `overrides`, and computes the
/// constant lets, ranges and initial state. A usage error (bad override)
/// comes back as one diagnostic whose [`Diagnostic::is_usage`] is true; use
/// [`check_source_detailed`] to get it as a separate variant.
pub fn check_source(source: &str, overrides: &[Override]) -> Result<Model, Vec<Diagnostic>> {
    check_source_detailed(source, overrides).map_err(|error| match error {
        CheckError::Model(errors) => errors.iter().map(Diagnostic::from).collect(),
        CheckError::Usage(error) => vec![Diagnostic::usage(error.to_string())],
    })
}

impl CheckError {
    /// The diagnostics that render the errors (a usage error as one
    /// [`Diagnostic::usage`]).
    pub fn diagnostics(&self) -> Vec<Diagnostic> {
        match self {
            CheckError::Model(errors) => errors.iter().map(Diagnostic::from).collect(),
            CheckError::Usage(error) => vec![Diagnostic::usage(error.to_string())],
        }
    }
}

fn syntax_errors(errors: Vec<SyntaxError>) -> CheckError {
    CheckError::Model(errors.into_iter().map(ModelError::Syntax).collect())
}

fn check_problems(problems: Vec<CheckProblem>) -> CheckError {
    CheckError::Model(problems.into_iter().map(ModelError::Check).collect())
}

/// Like [`check_source`], with model and usage errors kept apart.
/// Deep input runs on a large stack ([`crate::stack::for_depth`]).
pub fn check_source_detailed(source: &str, overrides: &[Override]) -> Result<Model, CheckError> {
    let source = one_micro(source);
    let source = source.as_ref();
    let scanned = crate::syntax::scan(source);
    crate::stack::for_depth(scanned.depth, || check_scanned(source, &scanned, overrides))
}

/// The source with the micro sign `µ` (U+00B5) written as the Greek `μ`
/// (U+03BC), its NFKC form: one letter in names and unit prefixes (§1).
/// Both are two bytes in UTF-8, so every span stays where it was.
fn one_micro(source: &str) -> std::borrow::Cow<'_, str> {
    if source.contains('\u{B5}') {
        std::borrow::Cow::Owned(source.replace('\u{B5}', "\u{3BC}"))
    } else {
        std::borrow::Cow::Borrowed(source)
    }
}

fn check_scanned(
    source: &str,
    scanned: &crate::syntax::Scanned,
    overrides: &[Override],
) -> Result<Model, CheckError> {
    let file = crate::syntax::parse_scanned(source, scanned).map_err(syntax_errors)?;
    let (mut model, deferred) = check::check_file(source, &file).map_err(check_problems)?;
    apply_overrides(&mut model, overrides).map_err(CheckError::Usage)?;
    check::finalize(&mut model, &deferred).map_err(check_problems)?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A potential nested `parens` parentheses deep with `powers` chained powers.
    fn nested_model(parens: usize, powers: usize) -> String {
        let mut expr = "x".to_string();
        for _ in 0..powers {
            expr.push_str("^1");
        }
        for _ in 0..parens {
            expr = format!("k*({expr}+x)/k");
        }
        format!(
            "param m = 1 kg\nparam k = 1 N/m\ncoord x m\nkinetic 1/2*m*x'^2\npotential k*{expr}*x\n"
        )
    }

    /// The margin under [`crate::stack::SHALLOW_DEPTH`]: input four times as
    /// deep checks without the large-stack thread on 2 MiB, a test thread's
    /// stack, in the build under test (a debug build needs about 30 KiB a
    /// level; 64 levels is its limit on 2 MiB).
    #[test]
    fn shallow_depth_has_a_fourfold_margin_on_a_test_threads_stack() {
        let depth = 4 * crate::stack::SHALLOW_DEPTH;
        let source = nested_model(depth / 2, depth / 2);
        let scanned = crate::syntax::scan(&source);
        assert!(scanned.depth >= depth, "{}", scanned.depth);
        let checked = std::thread::Builder::new()
            .stack_size(2 << 20)
            .spawn(move || check_scanned(&source, &scanned, &[]).map(|m| m.coords.len()))
            .map(|handle| handle.join());
        assert!(matches!(checked, Ok(Ok(Ok(1)))), "{checked:?}");
    }
}
