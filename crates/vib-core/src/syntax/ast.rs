//! The abstract syntax tree of a `.vib` file, as written: names, unit names
//! and the title are slices of the source (`'src`, no allocation per token),
//! numbers are exact decimal digits (borrowed too unless the literal has
//! digits on both sides of its point), every node carries its byte span.
//! Sums and products are flat lists so that a 200 000-term line is shallow.

use std::borrow::Cow;

use crate::span::Span;

/// A whole file: its statements in source order.
#[derive(Debug, Clone, PartialEq)]
pub struct File<'src> {
    /// Statements in source order.
    pub statements: Vec<Statement<'src>>,
}

/// A name as written, with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Name<'src> {
    /// The identifier.
    pub text: &'src str,
    /// Where it is.
    pub span: Span,
}

/// A statement with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Statement<'src> {
    /// What it says.
    pub kind: StatementKind<'src>,
    /// The whole statement.
    pub span: Span,
}

/// The statements of spec §1.
#[derive(Debug, Clone, PartialEq)]
pub enum StatementKind<'src> {
    /// `model "TITLE"`
    Model {
        /// The title without quotes.
        title: &'src str,
    },
    /// `param NAME = [-]NUMBER [UNIT]`
    Param {
        /// The parameter's name.
        name: Name<'src>,
        /// True when written with a leading `-`.
        negative: bool,
        /// The literal.
        number: NumberLit<'src>,
        /// Span of the signed literal.
        number_span: Span,
        /// The unit, if any.
        unit: Option<Unit<'src>>,
    },
    /// `let NAME = EXPR`
    Let {
        /// The let's name.
        name: Name<'src>,
        /// Its definition.
        expr: Expr<'src>,
    },
    /// `coord NAME [UNIT] [in [LO, HI]]`
    Coord {
        /// The coordinate's name.
        name: Name<'src>,
        /// Its unit, if any.
        unit: Option<Unit<'src>>,
        /// Its range, if given.
        range: Option<(Quantity<'src>, Quantity<'src>)>,
    },
    /// `kinetic EXPR`
    Kinetic(Expr<'src>),
    /// `potential EXPR`
    Potential(Expr<'src>),
    /// `dissipation EXPR`
    Dissipation(Expr<'src>),
    /// `force NAME = EXPR`
    Force {
        /// The coordinate the force acts on.
        coord: Name<'src>,
        /// The generalized force.
        expr: Expr<'src>,
    },
    /// `init NAME = Q, NAME' = Q, ...`
    Init(Vec<InitItem<'src>>),
    /// `constraint NAME: LHS = RHS`
    Constraint {
        /// The constraint's name (its multiplier is `λ_NAME`).
        name: Name<'src>,
        /// The left side.
        lhs: Expr<'src>,
        /// The right side.
        rhs: Expr<'src>,
    },
}

/// One entry of an `init` statement.
#[derive(Debug, Clone, PartialEq)]
pub struct InitItem<'src> {
    /// The coordinate's name (without the prime).
    pub name: Name<'src>,
    /// True for `NAME' = Q` (a velocity).
    pub velocity: bool,
    /// The value.
    pub value: Quantity<'src>,
}

/// A constant expression with an optional unit (`10 mm`, `l/2`).
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity<'src> {
    /// The expression.
    pub expr: Expr<'src>,
    /// The unit after it, if any.
    pub unit: Option<Unit<'src>>,
    /// Expression and unit together.
    pub span: Span,
}

/// An exact decimal literal: `digits × 10^exponent`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct NumberLit<'src> {
    /// Decimal digits without leading zeros (`"0"` for zero).
    pub digits: Cow<'src, str>,
    /// Power of ten (saturated at the i64 range).
    pub exponent: i64,
}

/// A unit as written: factors joined by `*` and `/`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit<'src> {
    /// The factors; the first one's `divide` is false.
    pub factors: Vec<UnitFactor<'src>>,
    /// The whole unit.
    pub span: Span,
}

/// One factor of a unit: `NAME^POWER`, divided when written after `/`.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitFactor<'src> {
    /// The unit name (`"1"` for the dimensionless unit).
    pub name: &'src str,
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
pub struct Expr<'src> {
    /// What it is.
    pub kind: ExprKind<'src>,
    /// Where it is.
    pub span: Span,
}

/// Expression nodes.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind<'src> {
    /// A number literal.
    Number(NumberLit<'src>),
    /// A name.
    Ident(&'src str),
    /// `NAME'`
    Primed(&'src str),
    /// Unary minus.
    Neg(Box<Expr<'src>>),
    /// `first (op term)*`, at least one `rest` entry.
    Sum(Box<Expr<'src>>, Vec<(AddOp, Expr<'src>)>),
    /// `first (op factor)*`, at least one `rest` entry.
    Product(Box<Expr<'src>>, Vec<(MulOp, Expr<'src>)>),
    /// `base ^ exponent`
    Pow(Box<Expr<'src>>, Box<Expr<'src>>),
    /// `NAME(ARG)`
    Call(Name<'src>, Box<Expr<'src>>),
}
