//! Diagnostics for names that are unknown, misplaced or misused, with their
//! did-you-mean hints.

use super::{Checker, FUNCTIONS, function};
use crate::diagnostics::{self, Diagnostic, suggest, suggest_name};
use crate::model::types::Span;
use crate::syntax::{KEYWORDS, ast};

impl Checker<'_> {
    pub(super) fn unknown_coordinate(&self, name: &ast::Name) -> Diagnostic {
        let message = if self.declarations.contains_key(name.text.as_str()) {
            format!("'{}' is used before its declaration", name.text)
        } else {
            format!("unknown coordinate '{}'", name.text)
        };
        let mut diagnostic = Diagnostic::error(message, name.span);
        let coords: Vec<&str> = self.model.coords.iter().map(|c| c.name.as_str()).collect();
        if let Some(better) = suggest_name(&name.text, coords.iter().copied()) {
            diagnostic = diagnostic.with_hint(format!("did you mean '{better}'?"));
        } else if let Some(span) = self.declarations.get(name.text.as_str()) {
            diagnostic = diagnostic.with_label(*span, "it is declared later,");
        }
        diagnostic
    }

    pub(super) fn unknown_function(&self, name: &ast::Name) -> Diagnostic {
        if self.scope.contains_key(name.text.as_str()) {
            return Diagnostic::error(format!("'{}' is not a function", name.text), name.span)
                .with_hint("write '*' for a product: k*(x - y)");
        }
        let mut diagnostic =
            Diagnostic::error(format!("unknown function '{}'", name.text), name.span);
        if let Some(better) = suggest(&name.text, FUNCTIONS.iter().map(|(n, _)| *n)) {
            diagnostic = diagnostic.with_hint(format!("did you mean '{better}'?"));
        } else {
            diagnostic = diagnostic.with_hint(
                "the functions are sin cos tan asin acos atan sinh cosh tanh exp ln sqrt abs sign",
            );
        }
        diagnostic
    }

    pub(super) fn unknown_name(
        &self,
        name: &str,
        span: Span,
        defining: Option<&ast::Name>,
    ) -> Diagnostic {
        if defining.is_some_and(|d| d.text == name) {
            return Diagnostic::error(format!("'{name}' is used in its own definition"), span);
        }
        if function(name).is_some() {
            return Diagnostic::error(format!("'{name}' is a function"), span)
                .with_hint(format!("call it: {name}(...)"));
        }
        if KEYWORDS.contains(&name) {
            return Diagnostic::error(format!("'{name}' is a keyword, not a value"), span);
        }
        if let Some(declared) = self.declarations.get(name) {
            return Diagnostic::error(format!("'{name}' is used before its declaration"), span)
                .with_label(*declared, "it is declared")
                .with_hint("move that statement up");
        }
        let mut diagnostic = Diagnostic::error(format!("unknown name '{name}'"), span);
        if let Some(hint) = self.dot_notation_hint(name) {
            return diagnostic.with_hint(hint);
        }
        let mut names: Vec<&str> = self.scope.keys().copied().collect();
        names.sort_unstable();
        names.extend(["t", "pi"]);
        if let Some(better) = suggest_name(name, names.iter().copied()) {
            diagnostic = diagnostic.with_hint(format!("did you mean '{better}'?"));
        }
        diagnostic
    }

    /// For `ẋ`, `ẍ`, `θ̇` naming a coordinate (in any spelling of its Greek
    /// letters): how vib writes a velocity, and that accelerations are not
    /// written.
    pub(super) fn dot_notation_hint(&self, name: &str) -> Option<String> {
        let (base, dots) = diagnostics::dot_notation(name)?;
        let coords = self.model.coords.iter().map(|c| c.name.as_str());
        let coord = if coords.clone().any(|c| c == base) {
            base
        } else {
            diagnostics::same_name_in_greek_or_latin(&base, coords)?
        };
        Some(if dots == 1 {
            format!("a velocity is written with a prime: {coord}'")
        } else {
            format!(
                "only first derivatives are written: {coord}' is the velocity, and vib derives {coord}'' from the energies"
            )
        })
    }
}
