//! Syntax errors as data: [`SyntaxError`], one variant per kind of error
//! with what it found and where, and its hint ([`FoundHint`]). The
//! `Display` of an error is its message; [`SyntaxError::to_diagnostic`]
//! gives the located [`Diagnostic`] that `cli` renders.

use std::fmt;

use super::limits::{MAX_AST_DEPTH, MAX_NESTING};
use crate::diagnostics::Diagnostic;
use crate::span::Span;

/// Why a source (or a unit written on the command line) does not parse.
#[derive(Debug, Clone, PartialEq, Eq, Hash, thiserror::Error)]
pub enum SyntaxError {
    /// `(`/`[` nested deeper than [`MAX_NESTING`]; the span is the opening
    /// bracket that goes too deep.
    #[error("parentheses nested more than {MAX_NESTING} deep")]
    NestedTooDeep {
        /// The bracket.
        span: Span,
    },
    /// An expression (a power chain) deeper than [`MAX_AST_DEPTH`].
    #[error("expression nested more than {MAX_AST_DEPTH} deep")]
    ExpressionTooDeep {
        /// The expression.
        span: Span,
    },
    /// A statement's text has no statement.
    #[error("expected a statement")]
    NoStatement {
        /// Where the statement would start.
        span: Span,
    },
    /// A token that does not fit: `expected a unit, found '+'`.
    #[error("expected {expected}, found '{found}'")]
    Unexpected {
        /// What would fit.
        expected: Expected,
        /// The token found, as written.
        found: String,
        /// The token.
        span: Span,
        /// How to fix a common mistake, if this is one.
        hint: Option<FoundHint>,
    },
    /// The statement ends where more is needed.
    #[error("expected {expected}, found {end}")]
    UnexpectedEnd {
        /// What would fit.
        expected: Expected,
        /// The end of the file or the next statement.
        end: StatementEnd,
        /// The point just past the statement's last token.
        span: Span,
        /// True when the statement has a `(` that is not closed.
        unclosed_paren: bool,
    },
    /// A unit's power that does not fit 64 bits.
    #[error("this power is too large")]
    PowerTooLarge {
        /// The power.
        span: Span,
    },
    /// The grammar and the AST builder disagree (a bug, never user input).
    #[error("unexpected syntax (internal parser mismatch)")]
    Internal {
        /// Where.
        span: Span,
    },
    /// A unit on the command line nested deeper than [`MAX_NESTING`].
    #[error("the unit is nested too deeply")]
    UnitNestedTooDeep,
    /// A text on the command line that is not a unit (trimmed).
    #[error("'{0}' is not a unit")]
    NotAUnit(String),
}

/// What pest expected, in words.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Expected {
    /// Alternatives (`a name`, `a number`, …); none is "something else".
    OneOf(Vec<&'static str>),
    /// A message of the grammar's own.
    Custom(String),
}

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expected::OneOf(words) => match words.as_slice() {
                [] => f.write_str("something else"),
                [one] => f.write_str(one),
                [init @ .., last] => write!(f, "{} or {}", init.join(", "), last),
            },
            Expected::Custom(message) => f.write_str(message),
        }
    }
}

/// Where a statement's text ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StatementEnd {
    /// The file ends.
    FileEnd,
    /// Another statement starts.
    NextStatement,
}

impl fmt::Display for StatementEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            StatementEnd::FileEnd => "the end of the file",
            StatementEnd::NextStatement => "the next statement",
        })
    }
}

/// A common mistake behind an unexpected token, and its fix (the hint).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum FoundHint {
    /// A character that looks like an ASCII one (`’`, `½`, `×`): the fix.
    Lookalike(&'static str),
    /// `2,5`: a decimal comma.
    DecimalComma,
    /// `m/s2`: a unit's power without `^`.
    UnitPowerWithoutCaret {
        /// The unit's letters before the digits.
        unit: String,
        /// The digits.
        power: String,
    },
    /// `x''`: a second derivative.
    SecondDerivative,
    /// A title without its closing quote.
    UnclosedTitle,
    /// An operator in a `param`'s literal.
    ParamExpression,
    /// Two `init` items without a comma between them.
    InitComma {
        /// The name of the second item.
        name: String,
    },
    /// A misspelt statement keyword.
    Keyword(&'static str),
    /// `2 x`: juxtaposition.
    Juxtaposition,
    /// `3 N` in an expression: a number then a word (a unit, when the
    /// checker knows the word as one; else juxtaposition).
    NumberThenWord {
        /// The number as written (the word is the error's `found`).
        number: String,
    },
    /// `10°`: the degree sign.
    DegreeSign {
        /// The number before it, if any.
        number: String,
    },
    /// `x**2`: Fortran's and Python's power.
    DoubleStar,
    /// `// text`: a C++ comment.
    DoubleSlash,
    /// `;` at the end of a statement.
    Semicolon,
    /// `kinetic = …`: an energy statement written as an assignment.
    EnergyEquals(&'static str),
    /// `coord x [m]`: the unit in brackets.
    CoordUnitBrackets {
        /// The statement as it is written: `coord x m`.
        fix: String,
    },
}

impl fmt::Display for FoundHint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FoundHint::Lookalike(fix) => f.write_str(fix),
            FoundHint::DecimalComma => {
                f.write_str("numbers are written with a decimal point: 2.5, not 2,5")
            }
            FoundHint::UnitPowerWithoutCaret { unit, power } => {
                write!(f, "a unit's power is written with '^': {unit}^{power}")
            }
            FoundHint::SecondDerivative => f.write_str(
                "only first derivatives (x') can be written; vib derives the accelerations",
            ),
            FoundHint::UnclosedTitle => {
                f.write_str("the title needs a closing '\"' on the same line")
            }
            FoundHint::ParamExpression => {
                f.write_str("a param is a literal number; write a derived value with `let`")
            }
            FoundHint::InitComma { name } => write!(
                f,
                "the items of `init` are separated by commas: put ',' before '{name}'"
            ),
            FoundHint::Keyword(keyword) => write!(f, "did you mean '{keyword}'?"),
            FoundHint::Juxtaposition | FoundHint::NumberThenWord { .. } => {
                f.write_str("juxtaposition is not multiplication: write '*'")
            }
            FoundHint::DegreeSign { number } => {
                let number = if number.is_empty() { "10" } else { number };
                write!(
                    f,
                    "an angle in degrees is written with the unit deg, in `param` or `init`: `{number} deg`"
                )
            }
            FoundHint::DoubleStar => {
                f.write_str("a power is written with '^': x^2 ('**' is no operator)")
            }
            FoundHint::DoubleSlash => f.write_str(
                "a comment starts with '#' and runs to the end of the line ('//' is no operator)",
            ),
            FoundHint::Semicolon => {
                f.write_str("statements end where the next keyword starts: remove the ';'")
            }
            FoundHint::EnergyEquals(keyword) => write!(
                f,
                "`{keyword}` is followed by its expression, with no '=': {keyword} 1/2*m*x'^2"
            ),
            FoundHint::CoordUnitBrackets { fix } => write!(
                f,
                "a coordinate's unit follows its name without brackets: {fix}"
            ),
        }
    }
}

impl SyntaxError {
    /// Where the error is (the default span for a command-line unit).
    pub fn span(&self) -> Span {
        match self {
            SyntaxError::NestedTooDeep { span }
            | SyntaxError::ExpressionTooDeep { span }
            | SyntaxError::NoStatement { span }
            | SyntaxError::Unexpected { span, .. }
            | SyntaxError::UnexpectedEnd { span, .. }
            | SyntaxError::PowerTooLarge { span }
            | SyntaxError::Internal { span } => *span,
            SyntaxError::UnitNestedTooDeep | SyntaxError::NotAUnit(_) => Span::default(),
        }
    }

    /// The suggestion shown under the error, if any.
    pub fn hint(&self) -> Option<String> {
        match self {
            SyntaxError::NestedTooDeep { .. } | SyntaxError::ExpressionTooDeep { .. } => {
                Some("split the expression with `let`".to_string())
            }
            SyntaxError::Unexpected { hint, .. } => hint.as_ref().map(ToString::to_string),
            SyntaxError::UnexpectedEnd {
                unclosed_paren: true,
                ..
            } => Some("a '(' in this statement is not closed".to_string()),
            _ => None,
        }
    }

    /// A stable name of the kind of error (`syntax-unexpected`), the same
    /// as [`Diagnostic::code`] of its diagnostic.
    pub fn code(&self) -> &'static str {
        match self {
            SyntaxError::NestedTooDeep { .. } => "syntax-nested-too-deep",
            SyntaxError::ExpressionTooDeep { .. } => "syntax-expression-too-deep",
            SyntaxError::NoStatement { .. } => "syntax-no-statement",
            SyntaxError::Unexpected { .. } => "syntax-unexpected",
            SyntaxError::UnexpectedEnd { .. } => "syntax-unexpected-end",
            SyntaxError::PowerTooLarge { .. } => "syntax-power-too-large",
            SyntaxError::Internal { .. } => "syntax-internal",
            SyntaxError::UnitNestedTooDeep => "syntax-unit-nested-too-deep",
            SyntaxError::NotAUnit(_) => "syntax-not-a-unit",
        }
    }

    /// The located diagnostic: message, span, hint, code.
    pub fn to_diagnostic(&self) -> Diagnostic {
        let diagnostic = Diagnostic::error(self.to_string(), self.span()).with_code(self.code());
        match self.hint() {
            Some(hint) => diagnostic.with_hint(hint),
            None => diagnostic,
        }
    }
}

impl From<&SyntaxError> for Diagnostic {
    fn from(error: &SyntaxError) -> Diagnostic {
        error.to_diagnostic()
    }
}
