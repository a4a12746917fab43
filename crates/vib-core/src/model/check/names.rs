//! The problems of names that are unknown, misplaced or misused, with
//! their did-you-mean suggestions.

use super::{Checker, function};
use crate::diagnostics::{self, plausible_name, suggest, suggest_name};
use crate::function::Func;
use crate::model::problem::{CheckProblem, NameHint};
use crate::model::types::Span;
use crate::syntax::{KEYWORDS, ast};

impl Checker<'_> {
    pub(super) fn unknown_coordinate(&self, name: &ast::Name) -> CheckProblem {
        let coords: Vec<&str> = self.model.coords.iter().map(|c| c.name.as_str()).collect();
        let suggestion = suggest_name(name.text, coords.iter().copied());
        match self.declarations.get(name.text) {
            Some(declared) => CheckProblem::CoordinateUsedBeforeDeclaration {
                name: name.text.to_string(),
                span: name.span,
                suggestion,
                declared: *declared,
            },
            None => CheckProblem::UnknownCoordinate {
                name: name.text.to_string(),
                span: name.span,
                suggestion,
            },
        }
    }

    pub(super) fn unknown_function(&self, name: &ast::Name) -> CheckProblem {
        if self.scope.contains_key(name.text) {
            return CheckProblem::NotAFunction {
                name: name.text.to_string(),
                span: name.span,
            };
        }
        CheckProblem::UnknownFunction {
            name: name.text.to_string(),
            span: name.span,
            suggestion: suggest(name.text, Func::ALL.iter().map(|f| f.name())),
        }
    }

    pub(super) fn unknown_name(
        &self,
        name: &str,
        span: Span,
        defining: Option<&ast::Name>,
    ) -> CheckProblem {
        let owned = || name.to_string();
        if defining.is_some_and(|d| d.text == name) {
            return CheckProblem::OwnDefinition {
                name: owned(),
                span,
            };
        }
        if function(name).is_some() {
            return CheckProblem::FunctionAsValue {
                name: owned(),
                span,
            };
        }
        if KEYWORDS.contains(&name) {
            return CheckProblem::KeywordAsValue {
                name: owned(),
                span,
            };
        }
        if let Some(declared) = self.declarations.get(name) {
            return CheckProblem::UsedBeforeDeclaration {
                name: owned(),
                span,
                declared: *declared,
            };
        }
        // A did-you-mean only where plausible (§4); the declaration the
        // name needs is added once the file is read (`infer`).
        let hint = self
            .dot_notation_hint(name)
            .or_else(|| {
                let mut names: Vec<&str> = self.scope.keys().copied().collect();
                names.sort_unstable();
                names.extend(["t", "pi"]);
                plausible_name(name, names.iter().copied()).map(NameHint::DidYouMean)
            })
            .or_else(|| self.spelling_hint(name));
        CheckProblem::UnknownName {
            name: owned(),
            span,
            hint,
        }
    }

    /// For what other notations write: `x_dot` and `xdot` (a velocity),
    /// `x_ddot` (an acceleration), `time`, and an undeclared `omega`/`ω`.
    fn spelling_hint(&self, name: &str) -> Option<NameHint> {
        if name == "time" {
            return Some(NameHint::Time);
        }
        if matches!(name, "omega" | "ω" | "Omega" | "Ω") {
            return Some(NameHint::Frequency(name.to_string()));
        }
        let is_coord = |base: &str| self.model.coords.iter().any(|c| c.name == base);
        for (suffix, dots) in [("_ddot", 2), ("ddot", 2), ("_dot", 1), ("dot", 1)] {
            if let Some(base) = name.strip_suffix(suffix)
                && is_coord(base)
            {
                let coord = base.to_string();
                return Some(if dots == 1 {
                    NameHint::Velocity(coord)
                } else {
                    NameHint::FirstDerivativesOnly(coord)
                });
            }
        }
        None
    }

    /// For `ẋ`, `ẍ`, `θ̇` naming a coordinate (in any spelling of its Greek
    /// letters): how vib writes a velocity, and that accelerations are not
    /// written.
    pub(super) fn dot_notation_hint(&self, name: &str) -> Option<NameHint> {
        let (base, dots) = diagnostics::dot_notation(name)?;
        let coords = self.model.coords.iter().map(|c| c.name.as_str());
        let coord = if coords.clone().any(|c| c == base) {
            base
        } else {
            diagnostics::same_name_in_greek_or_latin(&base, coords)?
        };
        Some(if dots == 1 {
            NameHint::Velocity(coord)
        } else {
            NameHint::FirstDerivativesOnly(coord)
        })
    }
}
