//! The language features of `vib lsp` (spec §4.2), as pure functions of a
//! document's text: diagnostics (those of `vib check`), hover, definition,
//! references, completion, document symbols and formatting (`vib fmt`).
//! Positions are converted at the edge ([`position`]); everything inside
//! works on byte spans of the source, the syntax AST
//! ([`crate::syntax::ast`]) and the model checked as far as it goes
//! ([`crate::model::check_partial`]), so a file that does not parse still
//! gets hovers and symbols for the statements that do. The protocol (the
//! message loop over stdio) is `cli::lsp`.

mod complete;
mod diagnostics;
mod hover;
pub mod index;
pub mod position;
mod symbols;

use lsp_types::{CompletionItem, DocumentSymbol, Hover, Location, Position, Range, TextEdit, Uri};

use crate::model::{PartialModel, check_partial};
use crate::span::Span;
pub use diagnostics::diagnostics;
use index::Index;
pub use position::{Encoding, LineIndex};

/// A document's text analysed for the requests about it.
pub struct Analysis<'src> {
    source: &'src str,
    partial: PartialModel<'src>,
    index: Index<'src>,
    lines: LineIndex<'src>,
    /// Where the errors of the partial check are (a statement holding one
    /// may show placeholder values).
    error_spans: Vec<Span>,
}

impl<'src> Analysis<'src> {
    /// Parses and checks what parses of `source`.
    pub fn new(source: &'src str, encoding: Encoding) -> Analysis<'src> {
        let partial = check_partial(source);
        let index = Index::new(&partial.file);
        let error_spans = partial.diagnostics().iter().map(|d| d.span).collect();
        Analysis {
            source,
            partial,
            index,
            lines: LineIndex::new(source, encoding),
            error_spans,
        }
    }

    fn offset(&self, position: Position) -> usize {
        self.lines.offset(position)
    }

    fn text(&self, span: Span) -> &'src str {
        self.source.get(span.start..span.end).unwrap_or("")
    }

    /// True when an error of the partial check lies in the statement.
    fn statement_has_errors(&self, statement: usize) -> bool {
        self.partial
            .file
            .statements
            .get(statement)
            .is_some_and(|s| {
                self.error_spans
                    .iter()
                    .any(|e| e.start >= s.span.start && e.start <= s.span.end)
            })
    }

    /// Hover at a position.
    pub fn hover(&self, position: Position) -> Option<Hover> {
        hover::hover(self, self.offset(position))
    }

    /// Where the name at a position is declared.
    pub fn definition(&self, uri: &Uri, position: Position) -> Option<Location> {
        let occurrence = self.index.at(self.offset(position))?;
        let declaration = self.index.declaration_of(occurrence)?;
        Some(Location::new(
            uri.clone(),
            self.lines.range(declaration.span),
        ))
    }

    /// Every place the name at a position refers to its declaration.
    pub fn references(
        &self,
        uri: &Uri,
        position: Position,
        with_declaration: bool,
    ) -> Vec<Location> {
        let Some(declaration) = self
            .index
            .at(self.offset(position))
            .and_then(|o| self.index.declaration_of(o))
        else {
            return Vec::new();
        };
        self.index
            .references(declaration)
            .into_iter()
            .filter(|o| with_declaration || o.span != declaration.span)
            .map(|o| Location::new(uri.clone(), self.lines.range(o.span)))
            .collect()
    }

    /// Completion items at a position.
    pub fn completion(&self, position: Position) -> Vec<CompletionItem> {
        complete::completion(self, self.offset(position))
    }

    /// The params, lets and coordinates, in source order.
    pub fn symbols(&self) -> Vec<DocumentSymbol> {
        symbols::symbols(self)
    }
}

/// The edits that put the document in canonical layout (`vib fmt`): one
/// edit replacing the whole text, none when it is already so; `None` when
/// it does not parse.
pub fn formatting(source: &str, encoding: Encoding) -> Option<Vec<TextEdit>> {
    let formatted = crate::syntax::format_source(source).ok()?;
    if formatted == source {
        return Some(Vec::new());
    }
    let lines = LineIndex::new(source, encoding);
    let whole = Range::new(Position::new(0, 0), lines.end());
    Some(vec![TextEdit::new(whole, formatted)])
}
