//! The abstract syntax tree of a `.vib` file, as written: names are strings,
//! numbers are exact decimal digits, every node carries its byte span.
//! Sums and products are flat lists so that a 200 000-term line is shallow.

use crate::span::Span;

/// A whole file: its statements in source order.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// Statements in source order.
    pub statements: Vec<Statement>,
}

/// A name as written, with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Name {
    /// The identifier.
    pub text: String,
    /// Where it is.
    pub span: Span,
}

/// A statement with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Statement {
    /// What it says.
    pub kind: StatementKind,
    /// The whole statement.
    pub span: Span,
}

/// The statements of spec §1.
#[derive(Debug, Clone, PartialEq)]
pub enum StatementKind {
    /// `model "TITLE"`
    Model {
        /// The title without quotes.
        title: String,
    },
    /// `param NAME = [-]NUMBER [UNIT]`
    Param {
        /// The parameter's name.
        name: Name,
        /// True when written with a leading `-`.
        negative: bool,
        /// The literal.
        number: NumberLit,
        /// Span of the signed literal.
        number_span: Span,
        /// The unit, if any.
        unit: Option<Unit>,
    },
    /// `let NAME = EXPR`
    Let {
        /// The let's name.
        name: Name,
        /// Its definition.
        expr: Expr,
    },
    /// `coord NAME [UNIT] [in [LO, HI]]`
    Coord {
        /// The coordinate's name.
        name: Name,
        /// Its unit, if any.
        unit: Option<Unit>,
        /// Its range, if given.
        range: Option<(Quantity, Quantity)>,
    },
    /// `kinetic EXPR`
    Kinetic(Expr),
    /// `potential EXPR`
    Potential(Expr),
    /// `dissipation EXPR`
    Dissipation(Expr),
    /// `force NAME = EXPR`
    Force {
        /// The coordinate the force acts on.
        coord: Name,
        /// The generalized force.
        expr: Expr,
    },
    /// `init NAME = Q, NAME' = Q, ...`
    Init(Vec<InitItem>),
}

/// One entry of an `init` statement.
#[derive(Debug, Clone, PartialEq)]
pub struct InitItem {
    /// The coordinate's name (without the prime).
    pub name: Name,
    /// True for `NAME' = Q` (a velocity).
    pub velocity: bool,
    /// The value.
    pub value: Quantity,
}

/// A constant expression with an optional unit (`10 mm`, `l/2`).
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// The expression.
    pub expr: Expr,
    /// The unit after it, if any.
    pub unit: Option<Unit>,
    /// Expression and unit together.
    pub span: Span,
}

/// An exact decimal literal: `digits × 10^exponent`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct NumberLit {
    /// Decimal digits without leading zeros (`"0"` for zero).
    pub digits: String,
    /// Power of ten (saturated at the i64 range).
    pub exponent: i64,
}

/// A unit as written: factors joined by `*` and `/`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The factors; the first one's `divide` is false.
    pub factors: Vec<UnitFactor>,
    /// The whole unit.
    pub span: Span,
}

/// One factor of a unit: `NAME^POWER`, divided when written after `/`.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitFactor {
    /// The unit name (`"1"` for the dimensionless unit).
    pub name: String,
    /// The written power (1 when none).
    pub power: i64,
    /// True when the factor follows a `/`.
    pub divide: bool,
    /// Where the name is.
    pub span: Span,
}

/// `+` or `-` in a sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AddOp {
    /// `+`
    Add,
    /// `-`
    Sub,
}

/// `*` or `/` in a product.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MulOp {
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// An expression with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where it is.
    pub span: Span,
}

/// Expression nodes.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A number literal.
    Number(NumberLit),
    /// A name.
    Ident(String),
    /// `NAME'`
    Primed(String),
    /// Unary minus.
    Neg(Box<Expr>),
    /// `first (op term)*`, at least one `rest` entry.
    Sum(Box<Expr>, Vec<(AddOp, Expr)>),
    /// `first (op factor)*`, at least one `rest` entry.
    Product(Box<Expr>, Vec<(MulOp, Expr)>),
    /// `base ^ exponent`
    Pow(Box<Expr>, Box<Expr>),
    /// `NAME(ARG)`
    Call(Name, Box<Expr>),
}
