//! The checked model: the output of name resolution and dimension checking.
//! Every value is in SI. Expressions are resolved: identifiers are indices.

use crate::rational::Ratio;
use crate::units::Dimension;

pub use crate::function::Func;
pub use crate::span::Span;

/// A number from the source. `exact` is its exact rational when the literal
/// fits 64-bit integers, else `None`; `value` is always the nearest finite f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number {
    /// Nearest f64.
    pub value: f64,
    /// Exact rational when it fits i64/i64.
    pub exact: Option<Ratio>,
}

/// Deepest [`Expr`] the checker hands on; downstream recursion may rely on it.
pub const MAX_EXPR_DEPTH: usize = 512;

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinOp {
    /// +
    Add,
    /// -
    Sub,
    /// *
    Mul,
    /// /
    Div,
    /// ^
    Pow,
}

/// A resolved expression node.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A literal number.
    Number(Number),
    /// `params[i]`
    Param(usize),
    /// `lets[i]` (constant or coordinate-dependent; see `Let::constant`)
    Let(usize),
    /// `lets[i]'`, the time derivative of a coordinate-dependent let
    LetRate(usize),
    /// `coords[i]`
    Coord(usize),
    /// `coords[i]'`
    Velocity(usize),
    /// `t`
    Time,
    /// `pi`
    Pi,
    /// unary minus
    Neg(Box<Expr>),
    /// binary operation
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// function call
    Call(Func, Box<Expr>),
}

/// A resolved expression with its source span.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where it is.
    pub span: Span,
}

/// `param NAME = NUMBER [UNIT]`
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Name as written.
    pub name: String,
    /// Value in SI.
    pub value: f64,
    /// Dimension.
    pub dimension: Dimension,
    /// The unit as written (`"N/m"`), empty when none.
    pub unit: String,
    /// Factor from the written unit to SI (`g` → 1e-3); used by `--set` without a unit.
    pub unit_scale: f64,
    /// Span of the statement's name.
    pub span: Span,
}

/// `let NAME = EXPR`
#[derive(Debug, Clone, PartialEq)]
pub struct Let {
    /// Name.
    pub name: String,
    /// Definition (may refer to earlier lets).
    pub expr: Expr,
    /// True when it depends on no coordinate, velocity or `t`.
    pub constant: bool,
    /// For a constant let, its value in SI (evaluated from the params).
    pub value: Option<f64>,
    /// Dimension.
    pub dimension: Dimension,
    /// The unit reports print its value in: a let declares none, so this is
    /// the SI name of its dimension (`"N/m"`, `"kg*m^3*s^-2"`), empty when
    /// dimensionless; the value in it is the SI value.
    pub unit: String,
    /// Span of the name.
    pub span: Span,
}

/// `coord NAME [UNIT] [in [LO, HI]]`
#[derive(Debug, Clone, PartialEq)]
pub struct Coord {
    /// Name.
    pub name: String,
    /// Unit as written; empty for none. For `deg` the coordinate is still held in rad.
    pub unit: String,
    /// The SI unit name printed in reports and JSON (`"m"`, `"rad"`, `""`).
    pub si_unit: String,
    /// Dimension (rad and deg are dimensionless).
    pub dimension: Dimension,
    /// True for `rad` or `deg`.
    pub angle: bool,
    /// Factor from the written unit to SI (`mm` → 1e-3, `deg` → π/180): a
    /// position in the written unit is `si_value / unit_scale`.
    pub unit_scale: f64,
    /// Search range for equilibria in SI (default per spec §1).
    pub range: (f64, f64),
    /// Span of the name.
    pub span: Span,
}

/// A term of T, V or D.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// The expression.
    pub expr: Expr,
}

/// `force NAME = EXPR`
#[derive(Debug, Clone, PartialEq)]
pub struct Force {
    /// Index into `coords`.
    pub coord: usize,
    /// The generalized force.
    pub expr: Expr,
}

/// `constraint NAME: LHS = RHS`: the holonomic constraint Φ = LHS − RHS = 0,
/// held by the multiplier `λ_NAME` (spec §3.8).
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// The constraint's name as written.
    pub name: String,
    /// Φ(q, t) = LHS − RHS (no velocities).
    pub expr: Expr,
    /// The dimension of Φ.
    pub dimension: Dimension,
    /// Span of the name.
    pub span: Span,
}

impl Constraint {
    /// The multiplier's name, `λ_NAME`.
    pub fn multiplier(&self) -> String {
        format!("λ_{}", self.name)
    }
}

/// Initial value of a coordinate, in SI.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Initial {
    /// Position.
    pub position: f64,
    /// Velocity.
    pub velocity: f64,
}

/// A checked model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// `model "TITLE"`, if given.
    pub title: Option<String>,
    /// Parameters in declaration order.
    pub params: Vec<Param>,
    /// Lets in declaration order.
    pub lets: Vec<Let>,
    /// Coordinates in declaration order.
    pub coords: Vec<Coord>,
    /// Kinetic terms.
    pub kinetic: Vec<Term>,
    /// Potential terms.
    pub potential: Vec<Term>,
    /// Dissipation terms.
    pub dissipation: Vec<Term>,
    /// Forces.
    pub forces: Vec<Force>,
    /// Holonomic constraints in declaration order (spec §3.8).
    pub constraints: Vec<Constraint>,
    /// One entry per coordinate (zeros where not given); `None` when the model has no `init`.
    pub init: Option<Vec<Initial>>,
    /// Warnings about a model that checks (an initial angle over 2π without
    /// a unit), to print on stderr; never a reason to stop.
    pub warnings: Vec<crate::diagnostics::Diagnostic>,
}
