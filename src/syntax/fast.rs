//! A hand-written reader of one statement, the fast path of the parser.
//!
//! It follows `grammar/vib.pest` rule by rule (the same character classes,
//! the same ordered choices, the same spans) but builds the AST directly from
//! the bytes, without pest's pair queue. It is deliberately partial: on
//! anything it is not sure of — any syntax error, an over-deep expression, an
//! over-long unit power — it gives up and returns `None`, and the statement is
//! parsed again by pest, which stays the grammar of record and the author of
//! every syntax error message. The unit tests below hold the two to the same
//! AST on the examples and on random statements.

use super::ast::*;
use super::parser::{KEYWORDS, MAX_AST_DEPTH, MAX_NESTING, build_number, negate};
use crate::model::Span;

/// Reads one statement chunk (the text between two statement keywords) that
/// starts at byte `offset` of the file. `None`: not certainly valid; ask pest.
pub(super) fn parse_statement(chunk: &str, offset: usize) -> Option<Statement> {
    let mut reader = Reader {
        text: chunk,
        bytes: chunk.as_bytes(),
        pos: 0,
        offset,
        nesting: 0,
        last_skip: (usize::MAX, 0),
    };
    reader.skip();
    let statement = reader.statement()?;
    reader.skip();
    (reader.pos == reader.bytes.len()).then_some(statement)
}

/// `ident`'s first character: `ASCII_ALPHA | LETTER | '_'`.
fn is_ident_start(c: char) -> bool {
    if c.is_ascii() {
        c.is_ascii_alphabetic() || c == '_'
    } else {
        pest::unicode::LETTER(c)
    }
}

/// `ident_char`: `ASCII_ALPHANUMERIC | LETTER | MARK | NUMBER | '_'`.
fn is_ident_char(c: char) -> bool {
    if c.is_ascii() {
        c.is_ascii_alphanumeric() || c == '_'
    } else {
        pest::unicode::LETTER(c) || pest::unicode::MARK(c) || pest::unicode::NUMBER(c)
    }
}

/// A character of `unit_name`: `ASCII_ALPHA | LETTER`.
fn is_unit_char(c: char) -> bool {
    if c.is_ascii() {
        c.is_ascii_alphabetic()
    } else {
        pest::unicode::LETTER(c)
    }
}

struct Reader<'a> {
    text: &'a str,
    bytes: &'a [u8],
    /// The next byte to read. Every reading method leaves it just past its
    /// last token, so a node's span ends at `pos`.
    pos: usize,
    /// Where the chunk starts in the file.
    offset: usize,
    /// Parentheses and calls open around the current position.
    nesting: usize,
    /// The last run of white space skipped (from, to): looking ahead for an
    /// operator skips the same run several times, and a long comment must
    /// not be scanned once per nesting level.
    last_skip: (usize, usize),
}

impl Reader<'_> {
    fn span(&self, start: usize) -> Span {
        Span {
            start: self.offset + start,
            end: self.offset + self.pos,
        }
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    fn peek_char(&self) -> Option<char> {
        self.text.get(self.pos..)?.chars().next()
    }

    /// White space and comments (`WHITESPACE`, `COMMENT`).
    fn skip(&mut self) {
        if self.pos == self.last_skip.0 {
            self.pos = self.last_skip.1;
            return;
        }
        let from = self.pos;
        while let Some(byte) = self.peek() {
            match byte {
                b' ' | b'\t' | b'\n' | b'\r' => self.pos += 1,
                // U+FEFF, the byte order mark, in UTF-8.
                0xEF if self.bytes.get(self.pos + 1..self.pos + 3) == Some(&[0xBB, 0xBF]) => {
                    self.pos += 3;
                }
                b'#' => {
                    while self.peek().is_some_and(|b| b != b'\n') {
                        self.pos += 1;
                    }
                }
                _ => break,
            }
        }
        self.last_skip = (from, self.pos);
    }

    /// Skips white space, then consumes `byte` if it is next; otherwise
    /// leaves the position where it was.
    fn eat(&mut self, byte: u8) -> bool {
        let save = self.pos;
        self.skip();
        if self.peek() == Some(byte) {
            self.pos += 1;
            true
        } else {
            self.pos = save;
            false
        }
    }

    /// Skips white space and requires `byte`.
    fn expect(&mut self, byte: u8) -> Option<()> {
        self.eat(byte).then_some(())
    }

    /// The longest run of `ident_char`s at the position, not consumed.
    fn word_end(&self) -> usize {
        let Some(rest) = self.text.get(self.pos..) else {
            return self.pos;
        };
        let length = rest
            .char_indices()
            .find(|&(_, c)| !is_ident_char(c))
            .map_or(rest.len(), |(i, _)| i);
        self.pos + length
    }

    /// `ident`: a name starting here (no white space skipped).
    fn ident(&mut self) -> Option<Name> {
        if !self.peek_char().is_some_and(is_ident_start) {
            return None;
        }
        let start = self.pos;
        self.pos = self.word_end();
        Some(Name {
            text: self.text.get(start..self.pos)?.to_string(),
            span: self.span(start),
        })
    }

    /// Skips white space and reads a name.
    fn next_ident(&mut self) -> Option<Name> {
        self.skip();
        self.ident()
    }

    fn statement(&mut self) -> Option<Statement> {
        let start = self.pos;
        let word_end = self.word_end();
        let keyword = self.text.get(start..word_end)?;
        self.pos = word_end;
        let kind = match keyword {
            "model" => {
                self.skip();
                StatementKind::Model {
                    title: self.string()?,
                }
            }
            "param" => self.param()?,
            "let" => {
                let name = self.next_ident()?;
                self.expect(b'=')?;
                StatementKind::Let {
                    name,
                    expr: self.next_expr()?,
                }
            }
            "coord" => self.coord()?,
            "kinetic" => StatementKind::Kinetic(self.next_expr()?),
            "potential" => StatementKind::Potential(self.next_expr()?),
            "dissipation" => StatementKind::Dissipation(self.next_expr()?),
            "force" => {
                let coord = self.next_ident()?;
                self.expect(b'=')?;
                StatementKind::Force {
                    coord,
                    expr: self.next_expr()?,
                }
            }
            "init" => self.init()?,
            _ => return None,
        };
        Some(Statement {
            kind,
            span: self.span(start),
        })
    }

    /// `string`: the title between double quotes on one line.
    fn string(&mut self) -> Option<String> {
        if self.peek() != Some(b'"') {
            return None;
        }
        let body_start = self.pos + 1;
        let length = self
            .bytes
            .get(body_start..)?
            .iter()
            .position(|&b| b == b'"' || b == b'\n')?;
        let body_end = body_start + length;
        if self.bytes.get(body_end) != Some(&b'"') {
            return None;
        }
        self.pos = body_end + 1;
        Some(self.text.get(body_start..body_end)?.to_string())
    }

    /// `param_stmt` after its keyword.
    fn param(&mut self) -> Option<StatementKind> {
        let name = self.next_ident()?;
        self.expect(b'=')?;
        self.skip();
        // `signed_number` is compound-atomic: no space after the sign.
        let number_start = self.pos;
        let negative = match self.peek() {
            Some(b'-') => {
                self.pos += 1;
                true
            }
            Some(b'+') => {
                self.pos += 1;
                false
            }
            _ => false,
        };
        let number = self.number()?;
        let number_span = self.span(number_start);
        let unit = self.optional_unit()?;
        Some(StatementKind::Param {
            name,
            negative,
            number,
            number_span,
            unit,
        })
    }

    /// `coord_stmt` after its keyword.
    fn coord(&mut self) -> Option<StatementKind> {
        let name = self.next_ident()?;
        let unit = self.optional_unit()?;
        let save = self.pos;
        self.skip();
        let range = if self.text.get(self.pos..self.word_end()) == Some("in") {
            self.pos = self.word_end();
            self.expect(b'[')?;
            let lo = self.quantity()?;
            self.expect(b',')?;
            let hi = self.quantity()?;
            self.expect(b']')?;
            Some((lo, hi))
        } else {
            self.pos = save;
            None
        };
        Some(StatementKind::Coord { name, unit, range })
    }

    /// `init_stmt` after its keyword.
    fn init(&mut self) -> Option<StatementKind> {
        let mut items = Vec::new();
        loop {
            let name = self.next_ident()?;
            // `primed` is compound-atomic: the prime follows the name directly.
            let velocity = self.peek() == Some(b'\'');
            if velocity {
                self.pos += 1;
            }
            self.expect(b'=')?;
            let value = self.quantity()?;
            items.push(InitItem {
                name,
                velocity,
                value,
            });
            if !self.eat(b',') {
                return Some(StatementKind::Init(items));
            }
        }
    }

    /// `quantity`: an expression and an optional unit, after white space.
    fn quantity(&mut self) -> Option<Quantity> {
        self.skip();
        let start = self.pos;
        let expr = self.expr()?;
        let unit = self.optional_unit()?;
        Some(Quantity {
            expr,
            unit,
            span: self.span(start),
        })
    }

    /// `unit?` after white space: `Some(None)` when no unit starts here,
    /// `None` when one starts but is not certainly valid.
    fn optional_unit(&mut self) -> Option<Option<Unit>> {
        let save = self.pos;
        self.skip();
        if !self.unit_factor_starts() {
            self.pos = save;
            return Some(None);
        }
        let start = self.pos;
        let mut factors = vec![self.unit_factor(false)?];
        loop {
            let divide = if self.eat(b'*') {
                false
            } else if self.eat(b'/') {
                true
            } else {
                break;
            };
            self.skip();
            factors.push(self.unit_factor(divide)?);
        }
        Some(Some(Unit {
            factors,
            span: self.span(start),
        }))
    }

    /// True when `unit_name` or `unit_one` matches here.
    fn unit_factor_starts(&self) -> bool {
        match self.peek() {
            Some(b'1') => !self.bytes.get(self.pos + 1).is_some_and(u8::is_ascii_digit),
            _ => {
                self.peek_char().is_some_and(is_unit_char)
                    && !KEYWORDS.contains(&self.text.get(self.pos..self.word_end()).unwrap_or(""))
            }
        }
    }

    /// `unit_factor`: a unit name or `1`, with an optional integer power.
    fn unit_factor(&mut self, divide: bool) -> Option<UnitFactor> {
        if !self.unit_factor_starts() {
            return None;
        }
        let start = self.pos;
        if self.peek() == Some(b'1') {
            self.pos += 1;
        } else {
            let rest = self.text.get(start..)?;
            let length = rest
                .char_indices()
                .find(|&(_, c)| !is_unit_char(c))
                .map_or(rest.len(), |(i, _)| i);
            self.pos += length;
        }
        let name_end = self.pos;
        let span = self.span(start);
        let power = if self.eat(b'^') {
            self.skip();
            // `unit_power` is atomic: `-` then digits, nothing between.
            let power_start = self.pos;
            if self.peek() == Some(b'-') {
                self.pos += 1;
            }
            let digits = self.digits();
            if digits == 0 {
                return None;
            }
            self.text.get(power_start..self.pos)?.parse::<i64>().ok()?
        } else {
            1
        };
        Some(UnitFactor {
            name: self.text.get(start..name_end)?.to_string(),
            power,
            divide,
            span,
        })
    }

    /// Consumes ASCII digits; returns how many.
    fn digits(&mut self) -> usize {
        let start = self.pos;
        while self.peek().is_some_and(|b| b.is_ascii_digit()) {
            self.pos += 1;
        }
        self.pos - start
    }

    /// `number`, here (no white space skipped).
    fn number(&mut self) -> Option<NumberLit> {
        let start = self.pos;
        let int_digits = self.digits();
        if int_digits > 0 {
            if self.peek() == Some(b'.') {
                self.pos += 1;
                self.digits();
            }
        } else {
            if self.peek() != Some(b'.') {
                return None;
            }
            self.pos += 1;
            if self.digits() == 0 {
                return None;
            }
        }
        // `exponent?`: taken only when complete.
        if matches!(self.peek(), Some(b'e' | b'E')) {
            let save = self.pos;
            self.pos += 1;
            if matches!(self.peek(), Some(b'+' | b'-')) {
                self.pos += 1;
            }
            if self.digits() == 0 {
                self.pos = save;
            }
        }
        Some(build_number(self.text.get(start..self.pos)?))
    }

    /// Skips white space and reads an expression.
    fn next_expr(&mut self) -> Option<Expr> {
        self.skip();
        self.expr()
    }

    /// `expr`, checked against the depth limit as the pest path checks it.
    fn expr(&mut self) -> Option<Expr> {
        let (expr, depth) = self.sum()?;
        (depth <= MAX_AST_DEPTH).then_some(expr)
    }

    /// `expr`: terms joined by `+` and `-`; with its depth.
    fn sum(&mut self) -> Option<(Expr, usize)> {
        let start = self.pos;
        let (first, mut depth) = self.term()?;
        let mut rest = Vec::new();
        loop {
            let op = if self.eat(b'+') {
                AddOp::Add
            } else if self.eat(b'-') {
                AddOp::Sub
            } else {
                break;
            };
            self.skip();
            let (term, term_depth) = self.term()?;
            depth = depth.max(term_depth);
            rest.push((op, term));
        }
        if rest.is_empty() {
            return Some((first, depth));
        }
        // A long line's AST is large: keep no spare capacity in it.
        rest.shrink_to_fit();
        let expr = Expr {
            kind: ExprKind::Sum(Box::new(first), rest),
            span: self.span(start),
        };
        checked(expr, depth + 1)
    }

    /// `term`: factors joined by `*` and `/`.
    fn term(&mut self) -> Option<(Expr, usize)> {
        let start = self.pos;
        let (first, mut depth) = self.factor()?;
        let mut rest = Vec::new();
        loop {
            let op = if self.eat(b'*') {
                MulOp::Mul
            } else if self.eat(b'/') {
                MulOp::Div
            } else {
                break;
            };
            self.skip();
            let (factor, factor_depth) = self.factor()?;
            depth = depth.max(factor_depth);
            rest.push((op, factor));
        }
        if rest.is_empty() {
            return Some((first, depth));
        }
        // A long line's AST is large: keep no spare capacity in it.
        rest.shrink_to_fit();
        let expr = Expr {
            kind: ExprKind::Product(Box::new(first), rest),
            span: self.span(start),
        };
        checked(expr, depth + 1)
    }

    /// Unary minus signs; returns how many and where the first one is.
    fn negations(&mut self) -> (usize, usize) {
        let start = self.pos;
        let mut count = 0;
        while self.peek() == Some(b'-') {
            self.pos += 1;
            count += 1;
            self.skip();
        }
        (count, start)
    }

    /// `factor`: `neg* power`; a double negation folds away.
    fn factor(&mut self) -> Option<(Expr, usize)> {
        let (count, start) = self.negations();
        let (operand, depth) = self.power()?;
        if count.is_multiple_of(2) {
            return Some((operand, depth));
        }
        let expr = Expr {
            kind: ExprKind::Neg(Box::new(operand)),
            span: self.span(start),
        };
        checked(expr, depth + 1)
    }

    /// `power`: `primary (^ neg* primary)*`, folded right to left.
    fn power(&mut self) -> Option<(Expr, usize)> {
        let first = self.primary()?;
        // Most powers are a lone primary: no operand stack for them.
        if !self.eat(b'^') {
            return Some(first);
        }
        // (negations before the operand, where they start, operand, depth)
        let mut operands = vec![(0, 0, first.0, first.1)];
        loop {
            self.skip();
            let (count, start) = self.negations();
            let (operand, depth) = self.primary()?;
            let start = if count > 0 {
                self.offset + start
            } else {
                operand.span.start
            };
            operands.push((count, start, operand, depth));
            if !self.eat(b'^') {
                break;
            }
        }
        let (last_count, last_start, last, last_depth) = operands.pop()?;
        let mut depth = last_depth + last_count % 2;
        let mut acc = negate(last, last_count, last_start);
        while let Some((count, start, base, base_depth)) = operands.pop() {
            let span = Span {
                start: base.span.start.min(acc.span.start),
                end: base.span.end.max(acc.span.end),
            };
            depth = depth.max(base_depth) + 1 + count % 2;
            if depth > MAX_AST_DEPTH {
                return None;
            }
            let pow = Expr {
                kind: ExprKind::Pow(Box::new(base), Box::new(acc)),
                span,
            };
            acc = negate(pow, count, start);
        }
        Some((acc, depth))
    }

    /// `primary`: a number, call, parenthesis, primed name or name.
    fn primary(&mut self) -> Option<(Expr, usize)> {
        let start = self.pos;
        match self.peek()? {
            b'0'..=b'9' | b'.' => {
                let number = self.number()?;
                Some((
                    Expr {
                        kind: ExprKind::Number(number),
                        span: self.span(start),
                    },
                    1,
                ))
            }
            b'(' => {
                self.pos += 1;
                let (mut inner, depth) = self.nested(Self::sum)?;
                self.expect(b')')?;
                inner.span = self.span(start);
                Some((inner, depth))
            }
            _ => {
                let name = self.ident()?;
                if self.eat(b'(') {
                    let (argument, depth) = self.nested(Self::sum)?;
                    self.expect(b')')?;
                    let call = Expr {
                        kind: ExprKind::Call(name, Box::new(argument)),
                        span: self.span(start),
                    };
                    return checked(call, depth + 1);
                }
                let kind = if self.peek() == Some(b'\'') {
                    self.pos += 1;
                    ExprKind::Primed(name.text)
                } else {
                    ExprKind::Ident(name.text)
                };
                Some((
                    Expr {
                        kind,
                        span: self.span(start),
                    },
                    1,
                ))
            }
        }
    }

    /// Runs `read` one nesting level deeper (after white space), within
    /// [`MAX_NESTING`], so recursion stays bounded.
    fn nested(&mut self, read: fn(&mut Self) -> Option<(Expr, usize)>) -> Option<(Expr, usize)> {
        if self.nesting >= MAX_NESTING {
            return None;
        }
        self.nesting += 1;
        self.skip();
        let result = read(self);
        self.nesting -= 1;
        result
    }
}

fn checked(expr: Expr, depth: usize) -> Option<(Expr, usize)> {
    (depth <= MAX_AST_DEPTH).then_some((expr, depth))
}

#[cfg(test)]
mod tests {
    //! The fast path against pest: whenever the fast path reads a statement,
    //! pest must read the same AST (spans included); on valid statements the
    //! fast path must not give up.

    use super::parse_statement;
    use crate::syntax::parser::{parse_statement_with_pest, split_statements};
    use proptest::prelude::*;

    /// Checks one chunk; returns whether the fast path read it.
    fn agree(chunk: &str, offset: usize) -> bool {
        let fast = parse_statement(chunk, offset);
        let pest = parse_statement_with_pest(chunk, offset, true);
        match (&fast, &pest) {
            (Some(fast), Ok(pest)) => assert_eq!(fast, pest, "{chunk:?}"),
            (Some(fast), Err(error)) => {
                panic!(
                    "fast path read {chunk:?} as {fast:?}; pest: {}",
                    error.message
                )
            }
            (None, _) => {}
        }
        fast.is_some()
    }

    fn vib_files(dir: &std::path::Path, found: &mut Vec<std::path::PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                vib_files(&path, found);
            } else if path.extension().is_some_and(|e| e == "vib") {
                found.push(path);
            }
        }
    }

    #[test]
    fn the_examples_and_bad_models_read_alike() {
        let mut files = Vec::new();
        vib_files(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"),
            &mut files,
        );
        files.sort();
        assert!(files.len() > 60, "{} files", files.len());
        let mut fast_statements = 0;
        for path in &files {
            let Ok(source) = std::fs::read_to_string(path) else {
                continue;
            };
            let valid_file = !path.components().any(|c| c.as_os_str() == "errors");
            for (start, end) in split_statements(&source) {
                let chunk = &source[start..end];
                if chunk.trim().is_empty() || chunk.trim_start().starts_with('#') && !valid_file {
                    continue;
                }
                let read = agree(chunk, start);
                let pest_reads = parse_statement_with_pest(chunk, start, true).is_ok();
                if valid_file && pest_reads {
                    assert!(
                        read,
                        "{}: the fast path gave up on {chunk:?}",
                        path.display()
                    );
                }
                fast_statements += usize::from(read);
            }
        }
        assert!(fast_statements > 300, "{fast_statements}");
    }

    #[test]
    fn edge_cases_read_alike() {
        for chunk in [
            "kinetic -x^-y^--z",
            "kinetic - - x",
            "kinetic ---x^2",
            "kinetic x^ - 2 ^ 3",
            "kinetic (((x)))",
            "kinetic sin (x)*cos(-(x))",
            "kinetic x'^2 # c\n",
            "\u{FEFF}kinetic\u{FEFF}x",
            "param k = -5.e3 N*m^-2/s ^ 2 # c",
            "param k = +.5",
            "param k = 5mm",
            "param k = 5em",
            "param k = 1e",
            "param k = - 5",
            "param k = 5 1/s",
            "param k = 5 m^99999999999999999999",
            "coord x in [-1, 2]",
            "coord x mm in[ -l/2 m ,2 deg ]",
            "coord x inch",
            "coord x in2",
            "coord θ̇1 rad",
            "init x = 10 mm, x' = -2 m/s",
            "init x' = 1, in = 2 in",
            "model \"a # b\"",
            "model \"a",
            "let a = 2 m",
            "let a = x'(",
            "let a = 1.2.3",
            "let a = 2x",
            "let a = x y",
            "kinetic x''",
            "kinetic",
            "kinetic x +",
            "kinetic x\u{0C}",
            "kinetic µ*Ω",
        ] {
            agree(chunk, 7);
        }
    }

    const SPACES: [&str; 7] = ["", " ", "  ", "\t", "\n", " # note\n", "\u{FEFF}"];

    fn space() -> impl Strategy<Value = &'static str> {
        prop::sample::select(&SPACES[..])
    }

    fn expression() -> impl Strategy<Value = String> {
        let leaf = prop::sample::select(
            &[
                "x", "θ1", "m_s", "k", "in", "µ", "x'", "θ'", "2", "0.5", ".5", "5.", "1e-3",
                "49.2E+3", "007",
            ][..],
        )
        .prop_map(str::to_string);
        leaf.prop_recursive(6, 64, 3, |inner| {
            prop_oneof![
                (
                    inner.clone(),
                    space(),
                    prop::sample::select(&["+", "-", "*", "/", "^"][..]),
                    space(),
                    inner.clone()
                )
                    .prop_map(|(a, s1, op, s2, b)| format!("{a}{s1}{op}{s2}{b}")),
                (space(), inner.clone()).prop_map(|(s, a)| format!("-{s}{a}")),
                (space(), inner.clone(), space()).prop_map(|(s1, a, s2)| format!("({s1}{a}{s2})")),
                (space(), inner.clone()).prop_map(|(s, a)| format!("sin{s}({a})")),
            ]
        })
    }

    fn unit() -> impl Strategy<Value = String> {
        let factor = (
            prop::sample::select(&["m", "kg", "N", "s", "1", "µm", "deg", "inch"][..]),
            prop::sample::select(&["", "^2", " ^ -1", "^-3"][..]),
        )
            .prop_map(|(name, power)| format!("{name}{power}"));
        prop::collection::vec(
            (
                factor,
                space(),
                prop::sample::select(&["*", "/"][..]),
                space(),
            ),
            1..4,
        )
        .prop_map(|parts| {
            let mut text = String::new();
            for (i, (factor, s1, op, s2)) in parts.iter().enumerate() {
                if i > 0 {
                    text.push_str(&format!("{s1}{op}{s2}"));
                }
                text.push_str(factor);
            }
            text
        })
    }

    fn quantity() -> impl Strategy<Value = String> {
        (expression(), prop::option::of(unit())).prop_map(|(e, u)| match u {
            Some(u) => format!("{e} {u}"),
            None => e,
        })
    }

    fn statement() -> impl Strategy<Value = String> {
        prop_oneof![
            (space(), expression()).prop_map(|(s, e)| format!("kinetic {s}{e}")),
            (space(), expression()).prop_map(|(s, e)| format!("potential{s} {e}")),
            (space(), expression()).prop_map(|(s, e)| format!("let a{s}={s}{e}")),
            (space(), expression()).prop_map(|(s, e)| format!("force x {s}= {e}")),
            (
                prop::sample::select(&["", "-", "+"][..]),
                prop::sample::select(&["5", "0.25", ".5e-3", "7."][..]),
                prop::option::of(unit())
            )
                .prop_map(|(sign, n, u)| format!("param k = {sign}{n} {}", u.unwrap_or_default())),
            (prop::option::of(unit()), quantity(), quantity(), space()).prop_map(
                |(u, lo, hi, s)| format!(
                    "coord x {} in{s}[{lo}{s},{s}{hi}]",
                    u.unwrap_or_default()
                )
            ),
            (quantity(), quantity(), space())
                .prop_map(|(a, b, s)| format!("init x{s}= {a}{s},{s}θ' = {b}")),
        ]
    }

    const NOISE: [&str; 24] = [
        "x", "'", "''", "e", ".", "1.", ".5e", "µm", "θ̇", "\u{FEFF}", "\t", "Nm", "in", "in2",
        "m^-2", "^-", "--", "1/s", "5mm", "(", ")", ",", "=", "\u{0C}",
    ];

    const KEYWORD_STARTS: [&str; 9] = [
        "model",
        "param k =",
        "let a =",
        "coord x",
        "kinetic",
        "potential",
        "dissipation",
        "force x =",
        "init",
    ];

    const SOUP: [&str; 36] = [
        "x", "θ1", "m", "k", "in", "x'", "=", "+", "-", "*", "/", "^", "(", ")", "[", "]", ",",
        "1", "0.5", ".5", "5.", "1e-3", "2e", "\"t\"", "sin", "sqrt", "N/m", "kg", "mm", "deg",
        "1/s", "#c\n", "\n", "'", "µm", "m^-2",
    ];

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn token_soups_read_alike(
            start in prop::sample::select(&KEYWORD_STARTS[..]),
            tokens in prop::collection::vec((prop::sample::select(&SOUP[..]), space()), 0..24),
        ) {
            let mut chunk = start.to_string();
            for (token, space) in tokens {
                chunk.push_str(space);
                chunk.push_str(token);
            }
            agree(&chunk, 1);
        }

        #[test]
        fn valid_statements_read_alike_and_fast(text in statement(), before in space(), after in space()) {
            let chunk = format!("{before}{text}{after}");
            prop_assert!(parse_statement_with_pest(&chunk, 3, true).is_ok(), "pest rejects {:?}", chunk);
            prop_assert!(agree(&chunk, 3), "the fast path gave up on {:?}", chunk);
        }

        #[test]
        fn damaged_statements_read_alike(
            text in statement(),
            cut in 0usize..200,
            noise in prop::sample::select(&NOISE[..]),
        ) {
            let mut chunk = text.clone();
            let mut at = cut.min(chunk.len());
            while !chunk.is_char_boundary(at) {
                at -= 1;
            }
            chunk.insert_str(at, noise);
            agree(&chunk, 0);
            agree(&text[..at], 0);
        }
    }
}
