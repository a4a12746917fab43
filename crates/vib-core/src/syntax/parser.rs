//! Source text → AST. The only module that uses pest, the one parser. The
//! source is first scanned (nesting depth, statement boundaries), then each
//! statement is parsed on its own with the rule its first word names, so
//! every statement's first syntax error is reported.

use pest::Parser as _;
use pest::iterators::{Pair, Pairs};

use super::ast::*;
use super::error::{Expected, FoundHint, StatementEnd, SyntaxError};
#[cfg(test)]
use super::ident::is_identifier;
use super::ident::{is_ident_continue, is_ident_start};
use super::lookalikes::LOOKALIKES;
use super::number::build_number;
use super::statements::{KEYWORDS, Keyword, STATEMENTS, keyword_list, statement};
use crate::span::Span;

use super::limits::{MAX_AST_DEPTH, MAX_NESTING};

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/vib.pest"]
struct VibParser;

/// True when `word` starts a statement.
fn is_statement_keyword(word: &str) -> bool {
    statement(word).is_some()
}

/// True when the word after `word` is a name, not a new statement.
fn names_next(word: &str) -> bool {
    statement(word).is_some_and(|s| s.names_next)
}

/// The grammar's rules of a statement kind: its keyword token, its entry
/// rule (`NAME_only`) and its statement rule. The one place where the
/// parser spells out each statement (the compiler checks it is complete).
fn rules_of(kind: Keyword) -> [Rule; 3] {
    match kind {
        Keyword::Model => [Rule::kw_model, Rule::model_only, Rule::model_stmt],
        Keyword::Param => [Rule::kw_param, Rule::param_only, Rule::param_stmt],
        Keyword::Let => [Rule::kw_let, Rule::let_only, Rule::let_stmt],
        Keyword::Coord => [Rule::kw_coord, Rule::coord_only, Rule::coord_stmt],
        Keyword::Kinetic => [Rule::kw_kinetic, Rule::kinetic_only, Rule::kinetic_stmt],
        Keyword::Potential => [
            Rule::kw_potential,
            Rule::potential_only,
            Rule::potential_stmt,
        ],
        Keyword::Dissipation => [
            Rule::kw_dissipation,
            Rule::dissipation_only,
            Rule::dissipation_stmt,
        ],
        Keyword::Force => [Rule::kw_force, Rule::force_only, Rule::force_stmt],
        Keyword::Constraint => [
            Rule::kw_constraint,
            Rule::constraint_only,
            Rule::constraint_stmt,
        ],
        Keyword::Init => [Rule::kw_init, Rule::init_only, Rule::init_stmt],
    }
}

/// "a statement (model, param, … or init)", for "expected …" messages.
fn statement_words() -> &'static str {
    static WORDS: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    WORDS.get_or_init(|| format!("a statement ({})", keyword_list()))
}

/// A source cut into statements, each with its nesting checked: what
/// [`parse_scanned`] parses, and how deep it goes.
pub(crate) struct Scanned {
    /// Byte ranges of the statements with content, and each one's nesting
    /// error (deeper than [`MAX_NESTING`]).
    chunks: Vec<(usize, usize, Option<SyntaxError>)>,
    /// Nested parentheses plus chained powers of the deepest statement: a
    /// bound on the recursion that parsing and checking need
    /// ([`crate::stack::for_depth`]).
    pub depth: usize,
}

/// Cuts `source` into statements and measures their nesting (one byte scan
/// of each).
pub(crate) fn scan(source: &str) -> Scanned {
    let mut chunks = Vec::new();
    let mut depth = 0;
    for (start, end) in split_statements(source) {
        let Some(chunk) = source.get(start..end) else {
            continue;
        };
        if !has_content(chunk) {
            continue;
        }
        let nesting = measure_nesting(chunk, start);
        depth = depth.max(nesting.as_ref().map_or(0, |&d| d));
        chunks.push((start, end, nesting.err()));
    }
    Scanned { chunks, depth }
}

/// Parses a whole file. Errors: one per statement that fails, in order.
/// Deep input runs on a large stack ([`crate::stack::for_depth`]).
pub fn parse(source: &str) -> Result<File<'_>, Vec<SyntaxError>> {
    let scanned = scan(source);
    crate::stack::for_depth(scanned.depth, || parse_scanned(source, &scanned))
}

/// Parses the statements of a [`scan`] on the current thread's stack.
pub(crate) fn parse_scanned<'src>(
    source: &'src str,
    scanned: &Scanned,
) -> Result<File<'src>, Vec<SyntaxError>> {
    let (file, errors) = parse_scanned_partial(source, scanned);
    if errors.is_empty() {
        Ok(file)
    } else {
        Err(errors)
    }
}

/// Parses what parses: every statement without a syntax error, and the
/// errors of the others (for editors, which still show the rest).
/// Deep input runs on a large stack ([`crate::stack::for_depth`]).
pub fn parse_partial(source: &str) -> (File<'_>, Vec<SyntaxError>) {
    let scanned = scan(source);
    crate::stack::for_depth(scanned.depth, || parse_scanned_partial(source, &scanned))
}

/// [`parse_partial`] of a [`scan`] on the current thread's stack.
pub(crate) fn parse_scanned_partial<'src>(
    source: &'src str,
    scanned: &Scanned,
) -> (File<'src>, Vec<SyntaxError>) {
    let mut statements = Vec::with_capacity(scanned.chunks.len());
    let mut errors = Vec::new();
    for (start, end, nesting_error) in &scanned.chunks {
        if let Some(error) = nesting_error {
            errors.push(error.clone());
            continue;
        }
        let Some(chunk) = source.get(*start..*end) else {
            continue;
        };
        match parse_statement(chunk, *start, *end == source.len()) {
            Ok(statement) => statements.push(statement),
            Err(error) => errors.push(error),
        }
    }
    (File { statements }, errors)
}

/// Parses a unit written on the command line (`mm`, `N*s/m`).
pub fn parse_unit(text: &str) -> Result<Unit<'_>, SyntaxError> {
    if measure_nesting(text, 0).is_err() {
        return Err(SyntaxError::UnitNestedTooDeep);
    }
    let not_a_unit = || SyntaxError::NotAUnit(text.trim().to_string());
    let mut pairs = VibParser::parse(Rule::unit_only, text).map_err(|_| not_a_unit())?;
    let pair = pairs
        .find(|p| p.as_rule() == Rule::unit)
        .ok_or_else(not_a_unit)?;
    build_unit(pair, 0)
}

/// True when the text holds anything but white space and comments.
fn has_content(chunk: &str) -> bool {
    let mut in_comment = false;
    for c in chunk.chars() {
        match c {
            '\n' => in_comment = false,
            _ if in_comment => {}
            '#' => in_comment = true,
            c if c.is_whitespace() || c == '\u{FEFF}' => {}
            _ => return true,
        }
    }
    false
}

/// Byte ranges of the statements: the text is cut before every statement
/// keyword outside comments and strings (white space and comments between
/// statements stay with the previous one).
fn split_statements(source: &str) -> Vec<(usize, usize)> {
    let mut cuts = vec![0];
    let mut chars = source.char_indices().peekable();
    let mut in_comment = false;
    let mut in_string = false;
    let mut after_declaring = false;
    let mut previous: Option<char> = None;
    while let Some((index, c)) = chars.next() {
        if in_comment {
            if c == '\n' {
                in_comment = false;
            }
            previous = Some(c);
            continue;
        }
        if in_string {
            if c == '"' || c == '\n' {
                in_string = false;
            }
            previous = Some(c);
            continue;
        }
        match c {
            '#' => in_comment = true,
            '"' => {
                in_string = true;
                after_declaring = false;
            }
            c if is_ident_start(c) && !previous.is_some_and(is_ident_continue) => {
                let mut end = index + c.len_utf8();
                let mut last = c;
                while let Some(&(i, next)) = chars.peek() {
                    if !is_ident_continue(next) {
                        break;
                    }
                    end = i + next.len_utf8();
                    last = next;
                    chars.next();
                }
                let word = source.get(index..end).unwrap_or("");
                if is_statement_keyword(word) && !after_declaring && index > 0 {
                    cuts.push(index);
                }
                after_declaring = names_next(word);
                previous = Some(last);
                continue;
            }
            c if c.is_whitespace() => {}
            _ => after_declaring = false,
        }
        previous = Some(c);
    }
    let mut ranges = Vec::with_capacity(cuts.len());
    for (i, &start) in cuts.iter().enumerate() {
        let end = cuts.get(i + 1).copied().unwrap_or(source.len());
        ranges.push((start, end));
    }
    ranges
}

/// The nesting of a statement: its deepest `(`/`[` plus its `^` count (a
/// power chain nests without parentheses). An error when the parentheses
/// nest deeper than [`MAX_NESTING`], before pest recurses into them.
fn measure_nesting(chunk: &str, offset: usize) -> Result<usize, SyntaxError> {
    let mut depth = 0usize;
    let mut deepest = 0usize;
    let mut powers = 0usize;
    let mut in_comment = false;
    let mut in_string = false;
    // Bytes, not characters: every byte looked at is ASCII, and in UTF-8 an
    // ASCII byte is never part of another character.
    for (index, &byte) in chunk.as_bytes().iter().enumerate() {
        if in_comment {
            in_comment = byte != b'\n';
            continue;
        }
        if in_string {
            in_string = !(byte == b'"' || byte == b'\n');
            continue;
        }
        match byte {
            b'#' => in_comment = true,
            b'"' => in_string = true,
            b'^' => powers += 1,
            b'(' | b'[' => {
                depth += 1;
                deepest = deepest.max(depth);
                if depth > MAX_NESTING {
                    let start = offset + index;
                    return Err(SyntaxError::NestedTooDeep {
                        span: Span {
                            start,
                            end: start + 1,
                        },
                    });
                }
            }
            b')' | b']' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(deepest.saturating_add(powers))
}

/// Parses one statement with pest and words its syntax error.
fn parse_statement<'src>(
    chunk: &'src str,
    offset: usize,
    at_file_end: bool,
) -> Result<Statement<'src>, SyntaxError> {
    let pairs = VibParser::parse(statement_rule(chunk), chunk)
        .map_err(|e| syntax_error(&e, chunk, offset, at_file_end))?;
    for pair in pairs {
        if pair.as_rule() != Rule::EOI {
            return build_statement(pair, offset);
        }
    }
    Err(SyntaxError::NoStatement {
        span: Span {
            start: offset,
            end: offset,
        },
    })
}

/// The rule for a chunk, chosen by its first word.
fn statement_rule(chunk: &str) -> Rule {
    let text = chunk.trim_start_matches(|c: char| c.is_whitespace() || c == '\u{FEFF}');
    let word_end = text
        .char_indices()
        .find(|&(_, c)| !is_ident_continue(c))
        .map_or(text.len(), |(i, _)| i);
    match statement(text.get(..word_end).unwrap_or("")) {
        Some(s) => rules_of(s.kind)[1],
        None => Rule::statement_only,
    }
}

/// Words for pest's rule names in "expected …" messages.
fn describe(rule: Rule) -> &'static str {
    match rule {
        Rule::ident => "a name",
        Rule::number | Rule::signed_number | Rule::sign => "a number",
        Rule::expr
        | Rule::term
        | Rule::power
        | Rule::paren
        | Rule::call
        | Rule::primed
        | Rule::neg
        | Rule::quantity => "an expression",
        Rule::add_op | Rule::mul_op => "an operator",
        Rule::unit | Rule::unit_factor | Rule::unit_name | Rule::unit_one => "a unit",
        Rule::unit_op => "a unit",
        Rule::unit_power => "an integer power",
        Rule::string | Rule::string_body => "a quoted title",
        Rule::range => "'in [LO, HI]'",
        Rule::init_item => "an initial value 'NAME = VALUE'",
        Rule::EOI => "the end of the statement",
        Rule::kw_in => "'in [LO, HI]'",
        Rule::statement_only => statement_words(),
        rule if STATEMENTS
            .iter()
            .any(|s| rules_of(s.kind)[1..].contains(&rule)) =>
        {
            statement_words()
        }
        _ => "something else",
    }
}

/// The token at `pos` for "found …": a word, a number, or one character.
fn token_at(chunk: &str, pos: usize) -> Option<(usize, String)> {
    let rest = chunk.get(pos..)?;
    let first = rest.chars().next()?;
    let len = if is_ident_continue(first) {
        rest.char_indices()
            .find(|&(_, c)| !is_ident_continue(c))
            .map_or(rest.len(), |(i, _)| i)
    } else {
        first.len_utf8()
    };
    let text = rest.get(..len)?;
    Some((len, text.to_string()))
}

fn syntax_error(
    error: &pest::error::Error<Rule>,
    chunk: &str,
    offset: usize,
    at_file_end: bool,
) -> SyntaxError {
    let pos = match error.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    };
    // Skip trailing white space/comments: an error at the end of the chunk
    // belongs to the end of the statement's text.
    let content_end = last_content_end(chunk);
    let pos = pos.min(chunk.len());
    let expected = match &error.variant {
        pest::error::ErrorVariant::ParsingError { positives, .. } => {
            let mut words: Vec<&str> = Vec::new();
            for rule in positives {
                let word = describe(*rule);
                if !words.contains(&word) {
                    words.push(word);
                }
            }
            Expected::OneOf(words)
        }
        pest::error::ErrorVariant::CustomError { message } => Expected::Custom(message.clone()),
    };
    let found = if pos >= content_end {
        None
    } else {
        token_at(chunk, pos)
    };
    match found {
        Some((len, text)) => SyntaxError::Unexpected {
            expected,
            hint: found_hint(chunk, pos, &text),
            found: text,
            span: Span {
                start: offset + pos,
                end: offset + pos + len,
            },
        },
        None => {
            let at = offset + content_end;
            SyntaxError::UnexpectedEnd {
                expected,
                end: if at_file_end {
                    StatementEnd::FileEnd
                } else {
                    StatementEnd::NextStatement
                },
                span: Span { start: at, end: at },
                unclosed_paren: chunk.matches('(').count() > chunk.matches(')').count(),
            }
        }
    }
}

/// A hint for a syntax error that found `text` at byte `pos` of `chunk`.
fn found_hint(chunk: &str, pos: usize, text: &str) -> Option<FoundHint> {
    let before = chunk.get(..pos).unwrap_or("");
    let after = chunk.get(pos + text.len()..).unwrap_or("");
    if let Some(hint) = other_language_hint(chunk, before, after, text) {
        return Some(hint);
    }
    if let Some((_, fix)) = LOOKALIKES.iter().find(|(c, _)| *c == text) {
        return Some(FoundHint::Lookalike(fix));
    }
    let digit_before = |s: &str| s.chars().next_back().is_some_and(|c| c.is_ascii_digit());
    let starts_with_digit = |s: &str| s.chars().next().is_some_and(|c| c.is_ascii_digit());
    // `2,5 kg`: a decimal comma (found at the comma, or in `init` at the digits after it).
    if (text == "," && digit_before(before) && starts_with_digit(after))
        || (starts_with_digit(text)
            && before.ends_with(',')
            && digit_before(&before[..before.len() - 1]))
    {
        return Some(FoundHint::DecimalComma);
    }
    // `m/s2`: a unit's power without '^'.
    if starts_with_digit(text)
        && let Some(last) = before.chars().next_back()
        && last.is_alphabetic()
    {
        let unit: String = before
            .chars()
            .rev()
            .take_while(|c| c.is_alphabetic())
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        let power: String = text.chars().take_while(char::is_ascii_digit).collect();
        return Some(FoundHint::UnitPowerWithoutCaret { unit, power });
    }
    if text == "'" {
        return Some(FoundHint::SecondDerivative);
    }
    if text == "\"" {
        return Some(FoundHint::UnclosedTitle);
    }
    let statement = chunk.trim_start();
    if statement.starts_with("param") && matches!(text, "*" | "/" | "+" | "-" | "^" | "(") {
        return Some(FoundHint::ParamExpression);
    }
    if statement.starts_with("init")
        && text.chars().next().is_some_and(is_ident_start)
        && KEYWORDS.iter().all(|k| *k != text)
    {
        return Some(FoundHint::InitComma {
            name: text.to_string(),
        });
    }
    if text.chars().next().is_some_and(is_ident_start) {
        let keywords = STATEMENTS.iter().map(|s| s.keyword);
        let suggested = crate::diagnostics::suggest(text, keywords);
        if let Some(s) = STATEMENTS
            .iter()
            .find(|s| suggested.as_deref() == Some(s.keyword))
        {
            return Some(FoundHint::Keyword(s.keyword));
        }
        let number = trailing_number(before.trim_end());
        if !number.is_empty() && before.ends_with(char::is_whitespace) {
            return Some(FoundHint::NumberThenWord {
                number: number.to_string(),
            });
        }
        return Some(FoundHint::Juxtaposition);
    }
    None
}

/// The number at the end of `text` (`3`, `2.5`, `1e-3`), or "".
fn trailing_number(text: &str) -> &str {
    let start = text
        .char_indices()
        .rev()
        .take_while(|(_, c)| c.is_ascii_digit() || *c == '.')
        .last()
        .map_or(text.len(), |(i, _)| i);
    text.get(start..).unwrap_or("")
}

/// Hints for what another language or a textbook writes (spec §4,
/// "Hints"): `10°`, `**`, `//`, `;`, `kinetic = …`, `coord x [m]`.
fn other_language_hint(chunk: &str, before: &str, after: &str, text: &str) -> Option<FoundHint> {
    let statement = chunk.trim_start();
    let keyword = statement.split_whitespace().next().unwrap_or("");
    match text {
        "°" => Some(FoundHint::DegreeSign {
            number: trailing_number(before.trim_end()).to_string(),
        }),
        "*" if before.ends_with('*') || after.starts_with('*') => Some(FoundHint::DoubleStar),
        "/" if before.ends_with('/') || after.starts_with('/') => Some(FoundHint::DoubleSlash),
        ";" => Some(FoundHint::Semicolon),
        "=" => ["kinetic", "potential", "dissipation"]
            .into_iter()
            .find(|k| *k == keyword)
            .map(FoundHint::EnergyEquals),
        "[" if keyword == "coord" => {
            let name = statement.split_whitespace().nth(1).unwrap_or("x");
            let unit = after.split(']').next().unwrap_or("m").trim();
            Some(FoundHint::CoordUnitBrackets {
                fix: format!("coord {name} {unit}"),
            })
        }
        _ => None,
    }
}

/// Byte offset just past the last character that is not white space or a comment.
fn last_content_end(chunk: &str) -> usize {
    let mut end = 0;
    let mut in_comment = false;
    let mut in_string = false;
    for (index, c) in chunk.char_indices() {
        if in_comment {
            in_comment = c != '\n';
            continue;
        }
        if in_string {
            in_string = !(c == '"' || c == '\n');
            end = index + c.len_utf8();
            continue;
        }
        match c {
            '#' => in_comment = true,
            c if c.is_whitespace() || c == '\u{FEFF}' => {}
            c => {
                in_string = c == '"';
                end = index + c.len_utf8();
            }
        }
    }
    end
}

/// The pair's span without the white space and comments pest lets trail.
fn span_of(pair: &Pair<Rule>, offset: usize) -> Span {
    let span = pair.as_span();
    let text = pair.as_str();
    let last = text.chars().next_back();
    let end = if last.is_some_and(|c| c.is_whitespace() || c == '\u{FEFF}') || text.contains('#') {
        span.start() + last_content_end(text)
    } else {
        span.end()
    };
    Span {
        start: offset + span.start(),
        end: offset + end,
    }
}

fn join(a: Span, b: Span) -> Span {
    Span {
        start: a.start.min(b.start),
        end: a.end.max(b.end),
    }
}

fn internal(span: Span) -> SyntaxError {
    SyntaxError::Internal { span }
}

/// The keyword tokens, which carry nothing for the AST.
fn is_keyword(rule: Rule) -> bool {
    rule == Rule::kw_in || STATEMENTS.iter().any(|s| rules_of(s.kind)[0] == rule)
}

fn build_name<'src>(pair: Pair<'src, Rule>, offset: usize) -> Name<'src> {
    Name {
        text: pair.as_str(),
        span: span_of(&pair, offset),
    }
}

fn build_statement<'src>(
    pair: Pair<'src, Rule>,
    offset: usize,
) -> Result<Statement<'src>, SyntaxError> {
    let span = span_of(&pair, offset);
    let rule = pair.as_rule();
    let mut inner = pair.into_inner().filter(|p| !is_keyword(p.as_rule()));
    let mut next = || inner.next().ok_or_else(|| internal(span));
    let kind = match rule {
        Rule::model_stmt => {
            let string = next()?;
            let title = string.into_inner().next().map_or("", |p| p.as_str());
            StatementKind::Model { title }
        }
        Rule::param_stmt => {
            let name = build_name(next()?, offset);
            let signed = next()?;
            let number_span = span_of(&signed, offset);
            let mut negative = false;
            let mut number = None;
            for part in signed.into_inner() {
                match part.as_rule() {
                    Rule::sign => negative = part.as_str() == "-",
                    Rule::number => number = Some(build_number(part.as_str())),
                    _ => {}
                }
            }
            let number = number.ok_or_else(|| internal(number_span))?;
            let unit = match inner.next() {
                Some(unit) => Some(build_unit(unit, offset)?),
                None => None,
            };
            StatementKind::Param {
                name,
                negative,
                number,
                number_span,
                unit,
            }
        }
        Rule::let_stmt => {
            let name = build_name(next()?, offset);
            let expr = build_expr(next()?, offset)?.0;
            StatementKind::Let { name, expr }
        }
        Rule::coord_stmt => {
            let name = build_name(next()?, offset);
            let mut unit = None;
            let mut range = None;
            for part in inner {
                match part.as_rule() {
                    Rule::unit => unit = Some(build_unit(part, offset)?),
                    Rule::range => {
                        let range_span = span_of(&part, offset);
                        let mut bounds = part.into_inner().filter(|p| !is_keyword(p.as_rule()));
                        let lo = bounds.next().ok_or_else(|| internal(range_span))?;
                        let hi = bounds.next().ok_or_else(|| internal(range_span))?;
                        range = Some((build_quantity(lo, offset)?, build_quantity(hi, offset)?));
                    }
                    _ => return Err(internal(span_of(&part, offset))),
                }
            }
            StatementKind::Coord { name, unit, range }
        }
        Rule::kinetic_stmt => StatementKind::Kinetic(build_expr(next()?, offset)?.0),
        Rule::potential_stmt => StatementKind::Potential(build_expr(next()?, offset)?.0),
        Rule::dissipation_stmt => StatementKind::Dissipation(build_expr(next()?, offset)?.0),
        Rule::force_stmt => {
            let coord = build_name(next()?, offset);
            let expr = build_expr(next()?, offset)?.0;
            StatementKind::Force { coord, expr }
        }
        Rule::constraint_stmt => {
            let name = build_name(next()?, offset);
            let lhs = build_expr(next()?, offset)?.0;
            let rhs = build_expr(next()?, offset)?.0;
            StatementKind::Constraint { name, lhs, rhs }
        }
        Rule::init_stmt => {
            let mut items = Vec::new();
            for item in inner {
                let item_span = span_of(&item, offset);
                let mut parts = item.into_inner();
                let target = parts.next().ok_or_else(|| internal(item_span))?;
                let velocity = target.as_rule() == Rule::primed;
                let name = if velocity {
                    let ident = target
                        .into_inner()
                        .next()
                        .ok_or_else(|| internal(item_span))?;
                    build_name(ident, offset)
                } else {
                    build_name(target, offset)
                };
                let value =
                    build_quantity(parts.next().ok_or_else(|| internal(item_span))?, offset)?;
                items.push(InitItem {
                    name,
                    velocity,
                    value,
                });
            }
            StatementKind::Init(items)
        }
        _ => return Err(internal(span)),
    };
    Ok(Statement { kind, span })
}

fn build_quantity<'src>(
    pair: Pair<'src, Rule>,
    offset: usize,
) -> Result<Quantity<'src>, SyntaxError> {
    let span = span_of(&pair, offset);
    let mut inner = pair.into_inner();
    let expr = build_expr(inner.next().ok_or_else(|| internal(span))?, offset)?.0;
    let unit = match inner.next() {
        Some(unit) => Some(build_unit(unit, offset)?),
        None => None,
    };
    Ok(Quantity { expr, unit, span })
}

fn build_unit<'src>(pair: Pair<'src, Rule>, offset: usize) -> Result<Unit<'src>, SyntaxError> {
    let span = span_of(&pair, offset);
    let mut factors = Vec::new();
    let mut divide = false;
    for part in pair.into_inner() {
        match part.as_rule() {
            Rule::unit_op => divide = part.as_str() == "/",
            Rule::unit_factor => {
                let factor_span = span_of(&part, offset);
                let mut inner = part.into_inner();
                let name_pair = inner.next().ok_or_else(|| internal(factor_span))?;
                let name_span = span_of(&name_pair, offset);
                let power = match inner.next() {
                    Some(p) => {
                        p.as_str()
                            .parse::<i64>()
                            .map_err(|_| SyntaxError::PowerTooLarge {
                                span: span_of(&p, offset),
                            })?
                    }
                    None => 1,
                };
                factors.push(UnitFactor {
                    name: name_pair.as_str(),
                    power,
                    divide,
                    span: name_span,
                });
            }
            _ => return Err(internal(span_of(&part, offset))),
        }
    }
    Ok(Unit { factors, span })
}

fn too_deep(span: Span) -> SyntaxError {
    SyntaxError::ExpressionTooDeep { span }
}

/// Builds an expression; returns it with its depth.
fn build_expr<'src>(
    pair: Pair<'src, Rule>,
    offset: usize,
) -> Result<(Expr<'src>, usize), SyntaxError> {
    let span = span_of(&pair, offset);
    match pair.as_rule() {
        Rule::expr => {
            let mut inner = pair.into_inner();
            let (first, mut depth) =
                build_expr(inner.next().ok_or_else(|| internal(span))?, offset)?;
            // What is left is `op term` pairs: sized once (a product's
            // default first growth would hold four).
            let mut rest = Vec::with_capacity(inner.len() / 2);
            while let Some(op) = inner.next() {
                let op = if op.as_str() == "-" {
                    AddOp::Sub
                } else {
                    AddOp::Add
                };
                let (term, d) = build_expr(inner.next().ok_or_else(|| internal(span))?, offset)?;
                depth = depth.max(d);
                rest.push((op, term));
            }
            if rest.is_empty() {
                return Ok((first, depth));
            }
            checked_depth(
                Expr {
                    kind: ExprKind::Sum(Box::new(first), rest),
                    span,
                },
                depth + 1,
            )
        }
        Rule::term => {
            let mut inner = pair.into_inner();
            let (first, mut depth) = build_factor(&mut inner, offset, span)?;
            // `op factor` pairs, each factor perhaps after signs: at most this many.
            let mut rest = Vec::with_capacity(inner.len() / 2);
            while let Some(op) = inner.next() {
                let op = if op.as_str() == "/" {
                    MulOp::Div
                } else {
                    MulOp::Mul
                };
                let (factor, d) = build_factor(&mut inner, offset, span)?;
                depth = depth.max(d);
                rest.push((op, factor));
            }
            if rest.is_empty() {
                return Ok((first, depth));
            }
            checked_depth(
                Expr {
                    kind: ExprKind::Product(Box::new(first), rest),
                    span,
                },
                depth + 1,
            )
        }
        Rule::power => build_power(pair, offset),
        Rule::paren => {
            let inner = pair.into_inner().next().ok_or_else(|| internal(span))?;
            let (mut expr, depth) = build_expr(inner, offset)?;
            expr.span = span;
            Ok((expr, depth))
        }
        Rule::call => {
            let mut inner = pair.into_inner();
            let name = build_name(inner.next().ok_or_else(|| internal(span))?, offset);
            let (arg, depth) = build_expr(inner.next().ok_or_else(|| internal(span))?, offset)?;
            checked_depth(
                Expr {
                    kind: ExprKind::Call(name, Box::new(arg)),
                    span,
                },
                depth + 1,
            )
        }
        Rule::primed => {
            let name = pair.as_str().trim_end_matches('\'');
            Ok((
                Expr {
                    kind: ExprKind::Primed(name),
                    span,
                },
                1,
            ))
        }
        Rule::ident => Ok((
            Expr {
                kind: ExprKind::Ident(pair.as_str()),
                span,
            },
            1,
        )),
        Rule::number => Ok((
            Expr {
                kind: ExprKind::Number(build_number(pair.as_str())),
                span,
            },
            1,
        )),
        _ => Err(internal(span)),
    }
}

/// One factor of a term, `neg* power`, taken from the term's pairs (the
/// `factor` rule is silent, which saves a pest pair per factor).
fn build_factor<'src>(
    inner: &mut Pairs<'src, Rule>,
    offset: usize,
    term_span: Span,
) -> Result<(Expr<'src>, usize), SyntaxError> {
    let mut negations = 0usize;
    let mut neg_start: Option<usize> = None;
    loop {
        let part = inner.next().ok_or_else(|| internal(term_span))?;
        if part.as_rule() == Rule::neg {
            negations += 1;
            neg_start.get_or_insert(offset + part.as_span().start());
            continue;
        }
        // Double negation folds away, so a run of minus signs stays shallow.
        if negations.is_multiple_of(2) {
            return build_expr(part, offset);
        }
        let end = span_of(&part, offset).end;
        let (operand, depth) = build_expr(part, offset)?;
        let start = neg_start.unwrap_or(operand.span.start);
        return checked_depth(
            Expr {
                kind: ExprKind::Neg(Box::new(operand)),
                span: Span { start, end },
            },
            depth + 1,
        );
    }
}

fn checked_depth(expr: Expr<'_>, depth: usize) -> Result<(Expr<'_>, usize), SyntaxError> {
    if depth > MAX_AST_DEPTH {
        Err(too_deep(expr.span))
    } else {
        Ok((expr, depth))
    }
}

/// `p0 ^ N1 p1 ^ N2 p2 …`, folded right to left without recursion.
fn build_power<'src>(
    pair: Pair<'src, Rule>,
    offset: usize,
) -> Result<(Expr<'src>, usize), SyntaxError> {
    let span = span_of(&pair, offset);
    let parts = pair.into_inner();
    // Most powers are a lone primary (never a sign: a power starts with a
    // primary): build it without the operand stack.
    if let Some(first) = parts.peek()
        && parts.len() == 1
    {
        return build_expr(first, offset);
    }
    // (negation count before the operand, where its signs start, operand, depth)
    let mut operands: Vec<(usize, usize, Expr<'src>, usize)> = Vec::new();
    let mut negations = 0usize;
    let mut neg_start: Option<usize> = None;
    for part in parts {
        if part.as_rule() == Rule::neg {
            negations += 1;
            neg_start.get_or_insert(offset + part.as_span().start());
            continue;
        }
        let (expr, depth) = build_expr(part, offset)?;
        let start = neg_start.take().unwrap_or(expr.span.start);
        operands.push((negations, start, expr, depth));
        negations = 0;
    }
    let Some((last_negations, last_start, last_expr, last_depth)) = operands.pop() else {
        return Err(internal(span));
    };
    let mut depth = last_depth + last_negations % 2;
    let mut acc = negate(last_expr, last_negations, last_start);
    while let Some((negs, start, base, base_depth)) = operands.pop() {
        let pow_span = join(base.span, acc.span);
        depth = depth.max(base_depth) + 1 + negs % 2;
        let pow = Expr {
            kind: ExprKind::Pow(Box::new(base), Box::new(acc)),
            span: pow_span,
        };
        acc = negate(pow, negs, start);
        if depth > MAX_AST_DEPTH {
            return Err(too_deep(span));
        }
    }
    Ok((acc, depth))
}

/// `expr` under an odd number of minus signs starting at `start`.
fn negate(expr: Expr<'_>, negations: usize, start: usize) -> Expr<'_> {
    if negations % 2 == 1 {
        let span = Span {
            start: start.min(expr.span.start),
            end: expr.span.end,
        };
        Expr {
            kind: ExprKind::Neg(Box::new(expr)),
            span,
        }
    } else {
        expr
    }
}

#[cfg(test)]
#[path = "parser_tests.rs"]
mod tests;
