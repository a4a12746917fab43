//! Document symbols: the params, lets and coordinates, each with the
//! statement as its range and the name as its selection. A new declaring
//! statement is one arm of [`kind_and_detail`].

use lsp_types::{DocumentSymbol, SymbolKind};

use super::Analysis;
use super::index::{Declares, Role};
use crate::syntax::ast::StatementKind;

/// The declarations of the document, in source order.
pub(super) fn symbols(analysis: &Analysis) -> Vec<DocumentSymbol> {
    let statements = &analysis.partial.file.statements;
    analysis
        .index
        .occurrences
        .iter()
        .filter_map(|occurrence| {
            let Role::Declaration(declares) = occurrence.role else {
                return None;
            };
            let statement = statements.get(occurrence.statement)?;
            let (kind, detail) = kind_and_detail(analysis, declares, &statement.kind);
            #[allow(deprecated)] // `deprecated` is a required field of the type
            Some(DocumentSymbol {
                name: occurrence.text.to_string(),
                detail: (!detail.is_empty()).then_some(detail),
                kind,
                tags: None,
                deprecated: None,
                range: analysis.lines.range(statement.span),
                selection_range: analysis.lines.range(occurrence.span),
                children: None,
            })
        })
        .collect()
}

/// The symbol kind and a one-line detail of a declaration.
fn kind_and_detail(
    analysis: &Analysis,
    declares: Declares,
    statement: &StatementKind,
) -> (SymbolKind, String) {
    match (declares, statement) {
        (
            Declares::Param,
            StatementKind::Param {
                number_span, unit, ..
            },
        ) => {
            let mut detail = analysis.text(*number_span).to_string();
            if let Some(unit) = unit {
                detail.push(' ');
                detail.push_str(analysis.text(unit.span));
            }
            (SymbolKind::CONSTANT, format!("param = {detail}"))
        }
        (Declares::Let, StatementKind::Let { expr, .. }) => (
            SymbolKind::VARIABLE,
            format!("let = {}", analysis.text(expr.span)),
        ),
        (Declares::Coord, StatementKind::Coord { unit, .. }) => {
            let unit = unit.as_ref().map_or("", |u| analysis.text(u.span));
            (
                SymbolKind::FIELD,
                format!("coord {unit}").trim_end().to_string(),
            )
        }
        (Declares::Constraint, StatementKind::Constraint { lhs, rhs, .. }) => (
            SymbolKind::EVENT,
            format!(
                "constraint: {} = {}",
                analysis.text(lhs.span),
                analysis.text(rhs.span)
            ),
        ),
        _ => (SymbolKind::VARIABLE, String::new()),
    }
}
