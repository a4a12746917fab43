//! `vib fmt`: a model's source in canonical layout. Only white space changes:
//! every token and every comment stays, in order, so the parse (and so the
//! equations) cannot change. The layout:
//!
//! - one statement a line, each starting at column 0; a statement written
//!   over several lines is joined, except after a comment inside it, where
//!   the statement goes on on the next line indented by [`CONTINUATION`];
//! - single spaces around `=`, binary `+` and `-`, after `,` and between
//!   words; none around `*`, `/`, `^`, inside brackets, after a unary sign
//!   or before `'`;
//! - consecutive `param`/`let` lines align their names and `=`; consecutive
//!   `kinetic`/`potential`/`dissipation` lines align their expressions;
//!   consecutive `force` lines align their `=`;
//! - comments stay where they were: a comment after code stays on its line,
//!   and in each paragraph (lines between blank lines) those comments start
//!   in one column, two spaces past the longest line that has one; a comment
//!   line indented under such a comment continues it in the same column;
//!   other comment lines start at column 0;
//! - runs of blank lines become one; none at the start or the end; `\n` line
//!   ends and one at the end of the file.
//!
//! [`format_source`] checks its own result: the output parses to the same
//! AST with the same tokens and comments, or it is refused.

use unicode_width::UnicodeWidthStr;

use super::ast::{File, StatementKind};
use super::{SyntaxError, parse_scanned, print_file, scan};

/// Indentation of the lines a statement goes on over.
pub const CONTINUATION: usize = 4;

/// Why a source was not formatted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LayoutError {
    /// The source does not parse: its syntax errors, as `vib check` gives them.
    #[error("the model does not parse")]
    Syntax(Vec<SyntaxError>),
    /// The layout would have changed what the source says (a bug in the
    /// formatter, never the user's): nothing is formatted.
    #[error("internal error: the canonical layout would change the model ({0}); please report it")]
    Changed(&'static str),
}

/// The source in canonical layout. Deep input runs on a large stack
/// ([`crate::stack::for_depth`]).
pub fn format_source(source: &str) -> Result<String, LayoutError> {
    let scanned = scan(source);
    crate::stack::for_depth(scanned.depth, || {
        let file = parse_scanned(source, &scanned).map_err(LayoutError::Syntax)?;
        let formatted = layout(source, &file)?;
        verify(source, &file, &formatted)?;
        Ok(formatted)
    })
}

/// The output must say what the input said: same AST (by its printed form,
/// which spans do not enter), same tokens, same comments.
fn verify(source: &str, file: &File, formatted: &str) -> Result<(), LayoutError> {
    let reparsed =
        super::parse(formatted).map_err(|_| LayoutError::Changed("it does not parse"))?;
    if print_file(&reparsed) != print_file(file) {
        return Err(LayoutError::Changed("the syntax tree differs"));
    }
    let texts = |text: &str| -> Vec<String> {
        lex(text)
            .into_iter()
            .map(|t| {
                text.get(t.start..t.end)
                    .unwrap_or("")
                    .trim_end()
                    .to_string()
            })
            .collect()
    };
    if texts(source) != texts(formatted) {
        return Err(LayoutError::Changed("the tokens or comments differ"));
    }
    Ok(())
}

/// What a token is, as far as spacing goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// A name, keyword or unit name.
    Word,
    /// A number literal (`49.2`, `1e-3`).
    Number,
    /// `"…"`
    Text,
    /// `'` after a name.
    Prime,
    /// One punctuation character: `+ - * / ^ = , ( ) [ ] :` and any other.
    Punct(char),
    /// `# …` to the end of the line.
    Comment,
}

/// A token of the source with where it is.
#[derive(Debug, Clone, Copy)]
struct Token {
    kind: Kind,
    start: usize,
    end: usize,
    /// Line breaks between the previous token and this one.
    breaks: usize,
    /// Its column in the source (characters); computed for comments only.
    column: usize,
}

/// White space as the grammar has it.
fn is_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\n' | '\r' | '\u{FEFF}')
}

fn is_word_char(c: char) -> bool {
    c == '_' || (!is_space(c) && !matches!(c, '#' | '"' | '\'') && !c.is_ascii_punctuation())
}

/// Cuts the source into tokens and comments (white space dropped). Numbers
/// are cut as the grammar reads them, so `10mm` is `10` and `mm`.
fn lex(source: &str) -> Vec<Token> {
    let bytes = source.as_bytes();
    let mut tokens = Vec::new();
    let mut breaks = 0;
    let mut line_start = 0;
    let mut i = 0;
    while let Some(c) = source.get(i..).and_then(|rest| rest.chars().next()) {
        if is_space(c) {
            if c == '\n' {
                breaks += 1;
                line_start = i + 1;
            }
            i += c.len_utf8();
            continue;
        }
        let start = i;
        let digit_at = |at: usize| bytes.get(at).is_some_and(u8::is_ascii_digit);
        let kind = if c == '#' {
            i = source[i..].find('\n').map_or(source.len(), |n| i + n);
            Kind::Comment
        } else if c == '"' {
            let rest = &source[i + 1..];
            i = match rest.find(['"', '\n']) {
                Some(n) if rest.as_bytes().get(n) == Some(&b'"') => i + 1 + n + 1,
                Some(n) => i + 1 + n,
                None => source.len(),
            };
            Kind::Text
        } else if c == '\'' {
            i += 1;
            Kind::Prime
        } else if c.is_ascii_digit() || (c == '.' && digit_at(i + 1)) {
            i = number_end(bytes, i);
            Kind::Number
        } else if c.is_ascii_punctuation() && c != '_' {
            i += 1;
            Kind::Punct(c)
        } else {
            i += source[i..]
                .char_indices()
                .find(|&(_, c)| !is_word_char(c))
                .map_or(source.len() - i, |(n, _)| n);
            Kind::Word
        };
        // Only comments need their column (one a line at most: linear).
        let column = if kind == Kind::Comment {
            source
                .get(line_start..start)
                .map_or(0, |text| text.chars().count())
        } else {
            0
        };
        tokens.push(Token {
            kind,
            start,
            end: i,
            breaks,
            column,
        });
        breaks = 0;
    }
    tokens
}

/// End of the number literal at `start`: digits, an optional fraction, an
/// optional exponent (grammar rule `number`).
fn number_end(bytes: &[u8], start: usize) -> usize {
    let digits = |mut at: usize| {
        while bytes.get(at).is_some_and(u8::is_ascii_digit) {
            at += 1;
        }
        at
    };
    let mut end = digits(start);
    if bytes.get(end) == Some(&b'.') {
        end = digits(end + 1);
    }
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let mut at = end + 1;
        if matches!(bytes.get(at), Some(b'+' | b'-')) {
            at += 1;
        }
        if bytes.get(at).is_some_and(u8::is_ascii_digit) {
            end = digits(at);
        }
    }
    end
}

/// How a statement's first line lines up with its neighbours': statements
/// of one family on consecutive lines pad their first `cells` tokens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Family {
    /// `param NAME =` and `let NAME =`: keyword and name padded.
    Declaration,
    /// `kinetic`, `potential`, `dissipation`: the keyword padded.
    Energy,
    /// `force NAME =`: keyword and name padded.
    Force,
}

impl Family {
    /// The family of a statement kind; `None` for a statement that aligns
    /// with nothing. A new statement kind is one arm here.
    fn of(kind: &StatementKind) -> Option<Family> {
        match kind {
            StatementKind::Param { .. } | StatementKind::Let { .. } => Some(Family::Declaration),
            StatementKind::Kinetic(_)
            | StatementKind::Potential(_)
            | StatementKind::Dissipation(_) => Some(Family::Energy),
            StatementKind::Force { .. } => Some(Family::Force),
            StatementKind::Model { .. }
            | StatementKind::Coord { .. }
            | StatementKind::Init(_)
            | StatementKind::Constraint { .. } => None,
        }
    }

    /// How many leading tokens are padded.
    fn cells(self) -> usize {
        match self {
            Family::Declaration | Family::Force => 2,
            Family::Energy => 1,
        }
    }
}

/// One output line.
#[derive(Debug, Default)]
struct Line {
    /// Spaces before the code.
    indent: usize,
    /// The code tokens on the line (indices into the code tokens).
    items: Vec<usize>,
    /// The family of the statement whose first line this is.
    family: Option<Family>,
    /// The widths its leading tokens are padded to (set by [`align_heads`]).
    pads: Vec<usize>,
    /// A comment after the code, or the whole line's comment.
    comment: Option<String>,
    /// True for a comment line that continues the comment above, in its column.
    continues_comment: bool,
    /// A blank line.
    blank: bool,
}

/// Whether a `+` or `-` at `index` is binary: it follows an operand.
fn is_binary(tokens: &[(Token, &str)], index: usize) -> bool {
    let Some((previous, text)) = index.checked_sub(1).and_then(|i| tokens.get(i)) else {
        return false;
    };
    match previous.kind {
        Kind::Word => !super::KEYWORDS.contains(text),
        Kind::Number | Kind::Text | Kind::Prime => true,
        Kind::Punct(c) => matches!(c, ')' | ']'),
        Kind::Comment => false,
    }
}

/// Whether a space goes between the code tokens at `index - 1` and `index`.
fn gap(tokens: &[(Token, &str)], index: usize) -> bool {
    let (Some((a, a_text)), Some((b, _))) = (
        index.checked_sub(1).and_then(|i| tokens.get(i)),
        tokens.get(index),
    ) else {
        return false;
    };
    let sign = |c: char| c == '+' || c == '-';
    match (a.kind, b.kind) {
        (_, Kind::Prime) => false,
        (Kind::Punct('(' | '['), _) => false,
        (_, Kind::Punct(')' | ']' | ',' | ':')) => false,
        (Kind::Punct(',' | ':'), _) => true,
        (Kind::Punct('='), _) | (_, Kind::Punct('=')) => true,
        (_, Kind::Punct(c)) if sign(c) && is_binary(tokens, index) => true,
        (Kind::Punct(c), _) if sign(c) => is_binary(tokens, index - 1),
        (Kind::Punct('*' | '/' | '^'), _) | (_, Kind::Punct('*' | '/' | '^')) => false,
        (_, Kind::Punct(c)) if sign(c) => true,
        (Kind::Word, Kind::Punct('(')) => super::KEYWORDS.contains(a_text),
        _ => true,
    }
}

/// Lays the source out; `file` is its parse.
fn layout(source: &str, file: &File) -> Result<String, LayoutError> {
    let tokens = lex(source);
    // The code tokens alone, for spacing decisions across comments.
    let code: Vec<(Token, &str)> = tokens
        .iter()
        .filter(|t| t.kind != Kind::Comment)
        .map(|t| (*t, source.get(t.start..t.end).unwrap_or("")))
        .collect();
    let mut statements = file.statements.iter();
    // The end of the statement being laid out.
    let mut statement_end: Option<usize> = None;
    let mut lines: Vec<Line> = Vec::new();
    let mut open: Option<Line> = None;
    let mut code_index = 0;
    for token in &tokens {
        if statement_end.is_some_and(|end| token.start >= end) {
            statement_end = None;
        }
        if token.kind == Kind::Comment {
            let text = source
                .get(token.start..token.end)
                .unwrap_or("")
                .trim_end()
                .to_string();
            if token.breaks == 0
                && let Some(mut line) = open.take()
            {
                line.comment = Some(text);
                lines.push(line);
                continue;
            }
            lines.extend(open.take());
            push_blank(&mut lines, token.breaks);
            let indent = if statement_end.is_some() {
                CONTINUATION
            } else {
                0
            };
            let under_comment = lines.last().is_some_and(|l| {
                l.comment.is_some() && (!l.items.is_empty() || l.continues_comment)
            });
            lines.push(Line {
                indent,
                comment: Some(text),
                continues_comment: under_comment && token.column > indent && token.breaks == 1,
                ..Line::default()
            });
            continue;
        }
        if statement_end.is_none() {
            // The first code token after a statement starts the next one.
            let Some(statement) = statements.next() else {
                return Err(LayoutError::Changed("code outside the statements"));
            };
            if token.start != statement.span.start {
                return Err(LayoutError::Changed("a statement starts inside a token"));
            }
            lines.extend(open.take());
            push_blank(&mut lines, token.breaks);
            statement_end = Some(statement.span.end);
            open = Some(Line {
                family: Family::of(&statement.kind),
                ..Line::default()
            });
        }
        open.get_or_insert_with(|| Line {
            indent: CONTINUATION,
            ..Line::default()
        })
        .items
        .push(code_index);
        code_index += 1;
    }
    lines.extend(open.take());
    if statements.next().is_some() {
        return Err(LayoutError::Changed("a statement has no tokens"));
    }
    align_heads(&mut lines, &code);
    Ok(render(&lines, &code))
}

/// A blank line for two or more line breaks, never first.
fn push_blank(lines: &mut Vec<Line>, breaks: usize) {
    if breaks >= 2 && lines.last().is_some_and(|l| !l.blank) {
        lines.push(Line {
            blank: true,
            ..Line::default()
        });
    }
}

/// The family of a line whose head can be aligned: more tokens than cells.
fn aligned_family(line: &Line) -> Option<Family> {
    line.family.filter(|f| line.items.len() > f.cells())
}

/// Sets the pads of the heads of consecutive first lines of one family.
fn align_heads(lines: &mut [Line], code: &[(Token, &str)]) {
    let width = |index: usize| code.get(index).map_or(0, |(_, text)| text.width());
    let mut start = 0;
    while start < lines.len() {
        let mut end = start + 1;
        if let Some(family) = aligned_family(&lines[start]) {
            while lines
                .get(end)
                .is_some_and(|l| aligned_family(l) == Some(family))
            {
                end += 1;
            }
            let mut pads = vec![0; family.cells()];
            for line in &lines[start..end] {
                for (pad, &item) in pads.iter_mut().zip(&line.items) {
                    *pad = (*pad).max(width(item));
                }
            }
            for line in &mut lines[start..end] {
                line.pads = pads.clone();
            }
        }
        start = end;
    }
}

/// The code of a line: its tokens spaced, the head padded.
fn code_text(line: &Line, code: &[(Token, &str)]) -> String {
    let mut text = " ".repeat(line.indent);
    for (n, &item) in line.items.iter().enumerate() {
        let token_text = code.get(item).map_or("", |(_, t)| *t);
        if n > 0 {
            if let Some(&pad) = line.pads.get(n - 1) {
                let previous = code.get(item - 1).map_or(0, |(_, t)| t.width());
                text.push_str(&" ".repeat(pad.saturating_sub(previous)));
            }
            if gap(code, item) {
                text.push(' ');
            }
        }
        text.push_str(token_text);
    }
    text
}

/// Joins the lines, putting each paragraph's trailing comments in one column.
fn render(lines: &[Line], code: &[(Token, &str)]) -> String {
    let mut out = String::new();
    let mut start = 0;
    while start < lines.len() {
        let mut end = start;
        while lines.get(end).is_some_and(|l| !l.blank) {
            end += 1;
        }
        let paragraph = &lines[start..end];
        let texts: Vec<String> = paragraph.iter().map(|l| code_text(l, code)).collect();
        let column = paragraph
            .iter()
            .zip(&texts)
            .filter(|(l, _)| l.comment.is_some() && !l.items.is_empty())
            .map(|(_, text)| text.width() + 2)
            .max()
            .unwrap_or(0);
        for (line, code_part) in paragraph.iter().zip(texts) {
            let mut text = code_part;
            if let Some(comment) = &line.comment {
                if !line.items.is_empty() {
                    let pad = column.saturating_sub(text.width()).max(2);
                    text.push_str(&" ".repeat(pad));
                } else if line.continues_comment && column > 0 {
                    text = " ".repeat(column);
                }
                text.push_str(comment);
            }
            out.push_str(text.trim_end());
            out.push('\n');
        }
        if end < lines.len() {
            out.push('\n');
        }
        start = end + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(source: &str) -> String {
        match format_source(source) {
            Ok(text) => text,
            Err(error) => panic!("{error}: {source:?}"),
        }
    }

    #[test]
    fn spacing_is_normalised() {
        assert_eq!(
            fmt("kinetic 1 / 2 *m*x' ^ 2+ -  3*x'^2\npotential - x ^-2 * ( x+1 )"),
            "kinetic   1/2*m*x'^2 + -3*x'^2\npotential -x^-2*(x + 1)\n"
        );
        assert_eq!(
            fmt("coord x  m in[ -0.1 ,0.1 ]\ninit x=10mm,x'=0"),
            "coord x m in [-0.1, 0.1]\ninit x = 10 mm, x' = 0\n"
        );
        assert_eq!(
            fmt("param g=9.81 m/s^2 param f = 2 1/s"),
            "param g = 9.81 m/s^2\nparam f = 2 1/s\n"
        );
    }

    #[test]
    fn declarations_and_energies_align() {
        let source = "param m = 1 kg\nparam k0 = 2 N/m\nlet c_cr = 2*sqrt(k0*m)\n\nkinetic 1/2*m*x'^2\ndissipation 0\n";
        assert_eq!(
            fmt(source),
            "param m    = 1 kg\nparam k0   = 2 N/m\nlet   c_cr = 2*sqrt(k0*m)\n\nkinetic     1/2*m*x'^2\ndissipation 0\n"
        );
    }

    #[test]
    fn comments_stay_and_align_per_paragraph() {
        let source = "# head\nparam m = 1 kg # mass\nparam k = 2 N/m     # spring\n      # more on k\n\n\n# tail\n";
        assert_eq!(
            fmt(source),
            "# head\nparam m = 1 kg   # mass\nparam k = 2 N/m  # spring\n                 # more on k\n\n# tail\n"
        );
    }

    #[test]
    fn a_comment_inside_a_statement_breaks_it() {
        let source = "kinetic 1/2*m*x'^2 # body\n   + 1/2*J*y'^2\n# wheel\n + 0";
        assert_eq!(
            fmt(source),
            "kinetic 1/2*m*x'^2  # body\n    + 1/2*J*y'^2\n    # wheel\n    + 0\n"
        );
        let once = fmt(source);
        assert_eq!(fmt(&once), once);
    }

    #[test]
    fn multi_line_statements_are_joined() {
        assert_eq!(
            fmt("potential 1/2*k*x^2\n    + 1/2*k*y^2\ninit x = 1,\n  y = 2"),
            "potential 1/2*k*x^2 + 1/2*k*y^2\ninit x = 1, y = 2\n"
        );
    }

    #[test]
    fn syntax_errors_refuse() {
        assert!(matches!(
            format_source("param = 1"),
            Err(LayoutError::Syntax(_))
        ));
        assert_eq!(fmt(""), "");
        assert_eq!(fmt("\n\n# only\n\n"), "# only\n");
    }
}
