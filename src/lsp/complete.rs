//! Completion: after a number (or in a unit being written after one, or
//! after `coord NAME`) the unit names; elsewhere the names declared before
//! the cursor (and the velocities of the coordinates), the keywords, the
//! functions, `t` and `pi`.

use lsp_types::{CompletionItem, CompletionItemKind};

use super::Analysis;
use super::index::{Declares, Role};
use crate::format::format_number;
use crate::function::Func;
use crate::syntax::KEYWORDS;
use crate::units;

/// The items at a byte offset.
pub(super) fn completion(analysis: &Analysis, offset: usize) -> Vec<CompletionItem> {
    let before = analysis.source.get(..offset).unwrap_or("");
    let line = before.rsplit('\n').next().unwrap_or("");
    let word_start = line
        .char_indices()
        .rev()
        .take_while(|&(_, c)| c.is_alphanumeric() || c == '_')
        .last()
        .map_or(line.len(), |(i, _)| i);
    let head = line.get(..word_start).unwrap_or("");
    if wants_unit(head) {
        return unit_items();
    }
    let mut items = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for occurrence in &analysis.index.occurrences {
        let Role::Declaration(declares) = occurrence.role else {
            continue;
        };
        if occurrence.span.end > offset || !seen.insert(occurrence.text) {
            continue;
        }
        let (kind, detail) = match declares {
            Declares::Param => (CompletionItemKind::CONSTANT, "parameter"),
            Declares::Let => (CompletionItemKind::VARIABLE, "let"),
            Declares::Coord => (CompletionItemKind::VARIABLE, "coordinate"),
            // A constraint's name is no value: nothing to complete.
            Declares::Constraint => continue,
        };
        items.push(item(occurrence.text, kind, detail));
        if declares == Declares::Coord {
            items.push(item(
                &format!("{}'", occurrence.text),
                CompletionItemKind::VARIABLE,
                "velocity",
            ));
        }
    }
    for keyword in KEYWORDS {
        items.push(item(keyword, CompletionItemKind::KEYWORD, "keyword"));
    }
    for func in Func::ALL {
        items.push(item(func.name(), CompletionItemKind::FUNCTION, "function"));
    }
    items.push(item("t", CompletionItemKind::CONSTANT, "time (s)"));
    items.push(item("pi", CompletionItemKind::CONSTANT, "π"));
    items
}

fn item(label: &str, kind: CompletionItemKind, detail: &str) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail: Some(detail.to_string()),
        ..CompletionItem::default()
    }
}

/// True where a unit goes: after a number and a space (`49.2 `), inside a
/// unit written after one (`5 N*s/`), or after `coord NAME `.
fn wants_unit(head: &str) -> bool {
    // A unit being continued: strip `N*s/`-like text back to a space.
    let unit_start = head
        .char_indices()
        .rev()
        .take_while(|&(_, c)| c.is_alphanumeric() || matches!(c, '*' | '/' | '^' | '-'))
        .last()
        .map_or(head.len(), |(i, _)| i);
    let continuing = unit_start < head.len() && head.ends_with(['*', '/']);
    let rest = if continuing {
        head.get(..unit_start).unwrap_or("")
    } else {
        head
    };
    if !rest.ends_with([' ', '\t']) {
        return false;
    }
    let rest = rest.trim_end();
    let words: Vec<&str> = rest.split_whitespace().collect();
    if !continuing && words.len() == 2 && words.first() == Some(&"coord") {
        return true;
    }
    ends_with_number(rest)
}

/// True when the text ends with a number literal (not the digits of a name).
fn ends_with_number(text: &str) -> bool {
    let start = text
        .char_indices()
        .rev()
        .take_while(|&(_, c)| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'))
        .last()
        .map_or(text.len(), |(i, _)| i);
    let number = text.get(start..).unwrap_or("");
    let number = number.trim_start_matches(['+', '-']);
    let before = text.get(..start).unwrap_or("");
    number.starts_with(|c: char| c.is_ascii_digit() || c == '.')
        && number.ends_with(|c: char| c.is_ascii_digit() || c == '.')
        && !before.ends_with(|c: char| c.is_alphanumeric() || c == '_')
}

fn unit_items() -> Vec<CompletionItem> {
    units::all_names()
        .iter()
        .chain(std::iter::once(&"1".to_string()))
        .filter_map(|name| {
            let unit = units::lookup(name)?;
            let si = if unit.angle {
                "rad".to_string()
            } else if unit.dimension.is_dimensionless() {
                String::new()
            } else {
                units::describe(unit.dimension)
            };
            let detail = format!("= {} {si}", format_number(unit.scale));
            Some(item(name, CompletionItemKind::UNIT, detail.trim_end()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_go_after_numbers_and_coordinates() {
        assert!(wants_unit("param m = 49.2 "));
        assert!(wants_unit("param m = -1e-3 "));
        assert!(wants_unit("param c = 0.1 N*s/"));
        assert!(wants_unit("init x = 10 "));
        assert!(wants_unit("coord x "));
        assert!(!wants_unit("param m = 49.2"));
        assert!(!wants_unit("kinetic 1/2*m*x2 "));
        assert!(!wants_unit("kinetic "));
        assert!(!wants_unit("coord x m "));
    }
}
