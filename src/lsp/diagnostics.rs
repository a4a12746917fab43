//! The diagnostics of a document: exactly those of `vib check` (the same
//! check, messages and codes), as LSP diagnostics. Warnings stay warnings;
//! the hint and the secondary labels ("first declared") become related
//! information.

use lsp_types::{
    Diagnostic as LspDiagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, Location,
    NumberOrString, Uri,
};

use super::{Encoding, LineIndex};
use crate::diagnostics::{Diagnostic, DiagnosticKind};
use crate::model::{CheckError, check_source_detailed};

/// The diagnostics `vib check` gives for `source` (no overrides).
pub fn diagnostics(uri: &Uri, source: &str, encoding: Encoding) -> Vec<LspDiagnostic> {
    let found = match check_source_detailed(source, &[]) {
        Ok(model) => model.warnings,
        Err(error @ CheckError::Model(_)) => error.diagnostics(),
        // No overrides, so never; kept total.
        Err(CheckError::Usage(error)) => vec![Diagnostic::usage(error.to_string())],
    };
    let lines = LineIndex::new(source, encoding);
    let mut sorted: Vec<&Diagnostic> = found.iter().collect();
    sorted.sort_by_key(|d| (d.span.start, d.span.end));
    sorted
        .into_iter()
        .map(|d| convert(uri, &lines, d))
        .collect()
}

fn convert(uri: &Uri, lines: &LineIndex, diagnostic: &Diagnostic) -> LspDiagnostic {
    let range = lines.range(diagnostic.span);
    let mut related: Vec<DiagnosticRelatedInformation> = diagnostic
        .labels
        .iter()
        .map(|label| DiagnosticRelatedInformation {
            location: Location::new(uri.clone(), lines.range(label.span)),
            message: label.message.clone(),
        })
        .collect();
    if let Some(hint) = &diagnostic.hint {
        related.push(DiagnosticRelatedInformation {
            location: Location::new(uri.clone(), range),
            message: format!("hint: {hint}"),
        });
    }
    LspDiagnostic {
        range,
        severity: Some(match diagnostic.kind {
            DiagnosticKind::Warning => DiagnosticSeverity::WARNING,
            DiagnosticKind::Model | DiagnosticKind::Usage => DiagnosticSeverity::ERROR,
        }),
        code: (!diagnostic.code.is_empty())
            .then(|| NumberOrString::String(diagnostic.code.to_string())),
        source: Some("vib".to_string()),
        message: diagnostic.message.clone(),
        related_information: (!related.is_empty()).then_some(related),
        ..LspDiagnostic::default()
    }
}
