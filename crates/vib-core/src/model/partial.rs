//! A model checked as far as it goes, for editors: what parses is checked,
//! and the declarations are kept even where the file has errors, so that
//! hovers and symbols work while the file is being written. `vib check`
//! and every command use [`super::check_source`], never this.

use super::check;
use super::problem::{CheckProblem, ModelError};
use super::types::Model;
use crate::diagnostics::Diagnostic;
use crate::syntax::{SyntaxError, ast};

/// What a source gives so far.
#[derive(Debug, Clone)]
pub struct PartialModel<'src> {
    /// The statements that parse.
    pub file: ast::File<'src>,
    /// The syntax errors of the others.
    pub syntax_errors: Vec<SyntaxError>,
    /// The model of the statements that parse: a declaration with an error
    /// is left out or holds a placeholder value.
    pub model: Model,
    /// The checker's errors on those statements.
    pub problems: Vec<CheckProblem>,
}

impl PartialModel<'_> {
    /// Every error found, as diagnostics (syntax first).
    pub fn diagnostics(&self) -> Vec<Diagnostic> {
        let syntax = self
            .syntax_errors
            .iter()
            .map(|e| Diagnostic::from(&ModelError::Syntax(e.clone())));
        let problems = self
            .problems
            .iter()
            .map(|p| Diagnostic::from(&ModelError::Check(p.clone())));
        syntax.chain(problems).collect()
    }
}

/// Parses what parses and checks it (no overrides), keeping the model
/// whatever the errors. Deep input runs on a large stack.
pub fn check_partial(source: &str) -> PartialModel<'_> {
    let scanned = crate::syntax::scan(source);
    crate::stack::for_depth(scanned.depth, || {
        let (file, syntax_errors) = crate::syntax::parse_scanned_partial(source, &scanned);
        let (mut model, deferred, mut problems) = check::check_file_collecting(source, &file);
        if let Err(more) = check::finalize(&mut model, &deferred) {
            problems.extend(more);
        }
        PartialModel {
            file,
            syntax_errors,
            model,
            problems,
        }
    })
}
