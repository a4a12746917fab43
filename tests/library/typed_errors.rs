//! The typed errors of the library: `check_source_detailed` gives each
//! error as a `ModelError` (a `SyntaxError` or a `CheckProblem`) with its
//! data, and the diagnostic of each carries the same stable code.

use vib::Diagnostic;
use vib::model::{
    CheckError, CheckProblem, Energy, ModelError, NameHint, check_source, check_source_detailed,
};
use vib::syntax::{FoundHint, StatementEnd, SyntaxError};
use vib::units::Dimension;

const HEAD: &str = "param m = 1 kg\nparam k = 1 N/m\ncoord x m\nkinetic 1/2*m*x'^2\n";

fn model_errors(source: &str) -> Vec<ModelError> {
    match check_source_detailed(source, &[]) {
        Err(CheckError::Model(errors)) => errors,
        Err(CheckError::Usage(error)) => panic!("a usage error: {error}"),
        Ok(_) => panic!("expected errors in {source:?}"),
    }
}

/// The slice of `source` an error points at.
fn at(source: &str, error: &ModelError) -> String {
    let span = error.span();
    source.get(span.start..span.end).unwrap_or("").to_string()
}

#[test]
fn an_unknown_name_carries_the_name_and_its_suggestion() {
    let source = format!("{HEAD}potential 1/2*kk*x^2\n");
    let errors = model_errors(&source);
    let [error] = errors.as_slice() else {
        panic!("{errors:?}")
    };
    match error {
        ModelError::Check(CheckProblem::UnknownName { name, hint, .. }) => {
            assert_eq!(name, "kk");
            assert_eq!(hint, &Some(NameHint::DidYouMean("k".to_string())));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(at(&source, error), "kk");
    assert_eq!(error.code(), "unknown-name");
    assert_eq!(error.to_string(), "unknown name 'kk'");
}

#[test]
fn a_second_declaration_points_at_the_first() {
    let source = format!("{HEAD}param k = 2 N/m\n");
    let errors = model_errors(&source);
    let first = source.find("k =").unwrap_or(0);
    match errors.as_slice() {
        [
            ModelError::Check(CheckProblem::DeclaredTwice {
                name,
                first: Some(span),
                ..
            }),
        ] => {
            assert_eq!(name, "k");
            assert_eq!(span.start, first);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_energy_of_the_wrong_dimension_carries_both_dimensions() {
    let source = format!("{HEAD}potential k*x\n");
    match model_errors(&source).as_slice() {
        [ModelError::Check(CheckProblem::EnergyDimension { energy, found, .. })] => {
            assert_eq!(*energy, Energy::Potential);
            assert_eq!(*found, Dimension::ENERGY / Dimension::LENGTH);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn syntax_errors_are_typed_with_what_was_found() {
    let source = format!("{HEAD}potential 1/2*k*x^2\ninit x = 2,5 m\n");
    let errors = model_errors(&source);
    match errors.as_slice() {
        [ModelError::Syntax(SyntaxError::Unexpected { found, hint, .. })] => {
            assert_eq!(found, "5");
            assert_eq!(hint, &Some(FoundHint::DecimalComma));
        }
        other => panic!("{other:?}"),
    }
    let source = format!("{HEAD}potential 1/2*k*(x^2\n");
    match model_errors(&source).as_slice() {
        [
            ModelError::Syntax(SyntaxError::UnexpectedEnd {
                end,
                unclosed_paren,
                ..
            }),
        ] => {
            assert_eq!(*end, StatementEnd::FileEnd);
            assert!(unclosed_paren);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn diagnostics_render_the_typed_errors_and_carry_their_codes() {
    let source = format!("{HEAD}potential 1/2*kk*x^2 + k*x\nforce y = 1\n");
    let errors = model_errors(&source);
    let from_typed: Vec<Diagnostic> = errors.iter().map(ModelError::to_diagnostic).collect();
    let Err(diagnostics) = check_source(&source, &[]) else {
        panic!("expected errors")
    };
    assert_eq!(diagnostics, from_typed);
    let codes: Vec<&str> = diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, ["unknown-name", "unknown-coordinate"]);
    for (error, diagnostic) in errors.iter().zip(&diagnostics) {
        assert_eq!(diagnostic.message, error.to_string());
        assert_eq!(diagnostic.span, error.span());
    }
}
