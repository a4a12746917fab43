//! The checker's errors as data: [`CheckProblem`], one variant per kind of
//! error with its names, dimensions and spans (the span of a "first
//! declared" is a field, rendered as a [`crate::diagnostics::Label`]); its
//! `Display` is the message. [`ModelError`] is a problem of a model file,
//! syntax or check; [`CheckWarning`] a warning about a model that checks.
//! [`CheckProblem::to_diagnostic`] gives what `cli` renders.

use std::fmt;

use super::types::MAX_EXPR_DEPTH;
use crate::diagnostics::Diagnostic;
use crate::function::Func;
use crate::rational::Ratio;
use crate::span::Span;
use crate::syntax::{FoundHint, SyntaxError};
use crate::units::{self, Dimension, describe, describe_long};

pub use super::warning::CheckWarning;

/// Why a name cannot be declared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reserved {
    /// A statement keyword or `in`.
    Keyword,
    /// A built-in function.
    Function,
    /// `t`.
    Time,
    /// `pi`.
    Pi,
}

impl fmt::Display for Reserved {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Reserved::Keyword => "a keyword",
            Reserved::Function => "a function name",
            Reserved::Time => "time",
            Reserved::Pi => "the constant π",
        })
    }
}

/// The three energy statements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Energy {
    /// `kinetic`
    Kinetic,
    /// `potential`
    Potential,
    /// `dissipation`
    Dissipation,
}

impl Energy {
    /// The dimension a term of this kind has: an energy, or a power.
    pub fn dimension(self) -> Dimension {
        match self {
            Energy::Dissipation => Dimension::POWER,
            Energy::Kinetic | Energy::Potential => Dimension::ENERGY,
        }
    }

    fn rule(self) -> &'static str {
        match self {
            Energy::Kinetic => "a kinetic term must be an energy (J)",
            Energy::Potential => "a potential term must be an energy (J)",
            Energy::Dissipation => "a dissipation term must be a power (W)",
        }
    }
}

/// What a constant quantity is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum QuantityRole {
    /// A bound of a coordinate's range.
    RangeBound,
    /// An initial position.
    InitialPosition,
    /// An initial velocity.
    InitialVelocity,
}

impl fmt::Display for QuantityRole {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            QuantityRole::RangeBound => "a range bound",
            QuantityRole::InitialPosition => "an initial position",
            QuantityRole::InitialVelocity => "an initial velocity",
        })
    }
}

/// A suggestion for an unknown name.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum NameHint {
    /// A declared name near it.
    DidYouMean(String),
    /// `ẋ` for a coordinate: its velocity is written `x'`.
    Velocity(String),
    /// `ẍ` for a coordinate: accelerations are not written.
    FirstDerivativesOnly(String),
    /// `time`: time is written `t`.
    Time,
    /// An undeclared `omega` or `ω`: a frequency to declare.
    Frequency(String),
    /// The declaration the name needs, with the SI unit of the dimension
    /// its use implies (`N*s/m` for `-c*x'` in a force on `x`), if known.
    Declare {
        /// The name.
        name: String,
        /// The unit, `None` where the use does not tell (or no unit is
        /// written anywhere in the model).
        unit: Option<String>,
    },
}

impl fmt::Display for NameHint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NameHint::DidYouMean(name) => write!(f, "did you mean '{name}'?"),
            NameHint::Velocity(coord) => write!(f, "a velocity is written with a prime: {coord}'"),
            NameHint::FirstDerivativesOnly(coord) => write!(
                f,
                "only first derivatives are written: {coord}' is the velocity, and vib derives {coord}'' from the energies"
            ),
            NameHint::Time => f.write_str("time is written `t`"),
            NameHint::Frequency(name) => write!(
                f,
                "declare the frequency first: `param {name} = … rad/s` (one in Hz, `param f = … Hz`, is written `2*pi*f*t`)"
            ),
            NameHint::Declare {
                name,
                unit: Some(unit),
            } => write!(f, "declare it first: `param {name} = … {unit}`"),
            NameHint::Declare { name, unit: None } => {
                write!(
                    f,
                    "declare it first: `param {name} = …` (or `let {name} = …`)"
                )
            }
        }
    }
}

/// One error the checker finds in a parsed model (spec §1), with its data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckProblem {
    /// A declaration of a reserved word.
    #[error("'{name}' is a reserved word ({why})")]
    ReservedWord {
        /// The name.
        name: String,
        /// What it is.
        why: Reserved,
        /// The name's span.
        span: Span,
    },
    /// A second declaration of a name.
    #[error("'{name}' is declared twice")]
    DeclaredTwice {
        /// The name.
        name: String,
        /// The second declaration.
        span: Span,
        /// The first declaration.
        first: Option<Span>,
    },
    /// A name used before the statement that declares it.
    #[error("'{name}' is used before its declaration")]
    UsedBeforeDeclaration {
        /// The name.
        name: String,
        /// The use.
        span: Span,
        /// The declaration.
        declared: Span,
    },
    /// A `force` or `init` of a name declared further down.
    #[error("'{name}' is used before its declaration")]
    CoordinateUsedBeforeDeclaration {
        /// The name.
        name: String,
        /// The use.
        span: Span,
        /// A coordinate near the name, if any.
        suggestion: Option<String>,
        /// The declaration.
        declared: Span,
    },
    /// A `force` or `init` of a name that is not declared.
    #[error("unknown coordinate '{name}'")]
    UnknownCoordinate {
        /// The name.
        name: String,
        /// The use.
        span: Span,
        /// A coordinate near the name, if any.
        suggestion: Option<String>,
    },
    /// A `force` on a parameter or let.
    #[error("'{name}' is not a coordinate")]
    ForceOnNonCoordinate {
        /// The name.
        name: String,
        /// The use.
        span: Span,
    },
    /// An initial value of a parameter or let.
    #[error("'{name}' is not a coordinate")]
    InitOfNonCoordinate {
        /// The name.
        name: String,
        /// The use.
        span: Span,
    },
    /// A call of a declared name: `k(x - y)`.
    #[error("'{name}' is not a function")]
    NotAFunction {
        /// The name.
        name: String,
        /// The name's span.
        span: Span,
    },
    /// A call of an unknown name.
    #[error("unknown function '{name}'")]
    UnknownFunction {
        /// The name.
        name: String,
        /// The name's span.
        span: Span,
        /// A function near the name, if any.
        suggestion: Option<String>,
    },
    /// A let that uses itself.
    #[error("'{name}' is used in its own definition")]
    OwnDefinition {
        /// The name.
        name: String,
        /// The use.
        span: Span,
    },
    /// A function's name used as a value.
    #[error("'{name}' is a function")]
    FunctionAsValue {
        /// The name.
        name: String,
        /// The use.
        span: Span,
    },
    /// A keyword used as a value.
    #[error("'{name}' is a keyword, not a value")]
    KeywordAsValue {
        /// The keyword.
        name: String,
        /// The use.
        span: Span,
    },
    /// A name declared nowhere.
    #[error("unknown name '{name}'")]
    UnknownName {
        /// The name.
        name: String,
        /// The use.
        span: Span,
        /// A suggestion, if one helps.
        hint: Option<NameHint>,
    },
    /// A unit name not in the table.
    #[error("unknown unit '{name}'")]
    UnknownUnit {
        /// The unit as written.
        name: String,
        /// The unit's span.
        span: Span,
    },
    /// A unit's power beyond ±12.
    #[error("this unit's power is too large")]
    UnitPowerTooLarge {
        /// The unit factor.
        span: Span,
    },
    /// A literal beyond the finite f64 range.
    #[error("this number does not fit a finite 64-bit float")]
    NumberNotFinite {
        /// The literal.
        span: Span,
    },
    /// A second `model` statement.
    #[error("the model has a second title")]
    SecondTitle {
        /// The second statement.
        span: Span,
        /// The first.
        first: Span,
    },
    /// A range bound or initial value that is not constant.
    #[error("{role} must be a constant")]
    NotConstant {
        /// What the value is for.
        role: QuantityRole,
        /// The expression.
        span: Span,
    },
    /// A range bound or initial value of the wrong dimension.
    #[error("{role} must be {} but this is {}", describe(*.expected), describe(*.found))]
    QuantityDimension {
        /// What the value is for.
        role: QuantityRole,
        /// The dimension it must have.
        expected: Dimension,
        /// The dimension it has.
        found: Dimension,
        /// The value with its unit.
        span: Span,
    },
    /// A potential term with a velocity in it; `power` when the term is a
    /// power (a damper written as a potential).
    #[error("a potential term cannot depend on a velocity")]
    PotentialVelocity {
        /// The velocity.
        span: Span,
        /// True when the term has the dimension of a power.
        power: bool,
    },
    /// An energy term that is not an energy (a dissipation term: a power).
    #[error("{} but this is {}", .energy.rule(), describe_long(*.found))]
    EnergyDimension {
        /// The statement.
        energy: Energy,
        /// The term's dimension.
        found: Dimension,
        /// The term.
        span: Span,
    },
    /// A force whose dimension is not energy over its coordinate's.
    #[error(
        "a force on '{coord}' must be {} (energy over {}) but this is {}",
        force_unit(*.coord_dimension),
        coordinate_unit(*.coord_dimension),
        describe_long(*.found)
    )]
    ForceDimension {
        /// The coordinate.
        coord: String,
        /// Its dimension.
        coord_dimension: Dimension,
        /// The force's dimension.
        found: Dimension,
        /// The force.
        span: Span,
    },
    /// A second initial position (or velocity) of a coordinate.
    #[error(
        "the initial {} of '{name}' is given twice",
        if *.velocity { "velocity" } else { "position" }
    )]
    InitialGivenTwice {
        /// The coordinate.
        name: String,
        /// True for the velocity.
        velocity: bool,
        /// The second one.
        span: Span,
        /// The first one.
        first: Span,
    },
    /// No `coord` statement.
    #[error("the model has no coordinate")]
    NoCoordinate,
    /// No `kinetic` statement.
    #[error("the model has no kinetic term")]
    NoKinetic,
    /// A coordinate whose velocity is in no kinetic term.
    #[error("coordinate '{name}' has no inertia: its velocity {name}' appears in no kinetic term")]
    NoInertia {
        /// The coordinate.
        name: String,
        /// Its declaration.
        span: Span,
    },
    /// An expression deeper than [`MAX_EXPR_DEPTH`].
    #[error("this expression is nested more than {MAX_EXPR_DEPTH} deep")]
    ExpressionTooDeep {
        /// The statement's expression.
        span: Span,
    },
    /// `a + b` or `a - b` of different dimensions.
    #[error(
        "cannot {} {} and {}: both sides of '{}' must have the same dimension",
        if *.subtract { "subtract" } else { "add" },
        describe(*.left),
        describe(*.right),
        if *.subtract { '-' } else { '+' }
    )]
    SumDimension {
        /// True for `-`.
        subtract: bool,
        /// The dimension of the terms before.
        left: Dimension,
        /// The dimension of this term.
        right: Dimension,
        /// This term.
        span: Span,
    },
    /// A product whose dimension's exponents overflow.
    #[error("the dimension of this product is out of range")]
    ProductDimensionOutOfRange {
        /// The product.
        span: Span,
    },
    /// The rate of a constant let.
    #[error("'{name}' is a constant; it has no rate {name}'")]
    ConstantRate {
        /// The let.
        name: String,
        /// The primed name.
        span: Span,
    },
    /// The rate of a let that has a velocity in it.
    #[error("'{name}' depends on a velocity, so {name}' would need an acceleration")]
    RateNeedsAcceleration {
        /// The let.
        name: String,
        /// The primed name.
        span: Span,
    },
    /// The rate of a parameter.
    #[error("'{name}' is a parameter; it has no rate {name}'")]
    ParameterRate {
        /// The parameter.
        name: String,
        /// The primed name.
        span: Span,
    },
    /// `t'` or `pi'`.
    #[error("'{name}' has no rate {name}'")]
    BuiltinRate {
        /// `t` or `pi`.
        name: String,
        /// The primed name.
        span: Span,
    },
    /// An exponent that depends on a coordinate, a velocity or `t`.
    #[error("an exponent must be a constant")]
    ExponentNotConstant {
        /// The exponent.
        span: Span,
    },
    /// An exponent with a dimension.
    #[error("an exponent must be dimensionless but this is {}", describe(*.found))]
    ExponentDimension {
        /// The exponent's dimension.
        found: Dimension,
        /// The exponent.
        span: Span,
    },
    /// A dimensioned base with an exponent that is not a number.
    #[error(
        "the exponent of a dimensioned base ({}) must be a number",
        describe(*.base)
    )]
    ExponentNotNumber {
        /// The base's dimension.
        base: Dimension,
        /// The exponent.
        span: Span,
    },
    /// A dimensioned base to a power that leaves a fractional dimension.
    #[error("{} to the power {exponent} has a fractional dimension", describe(*.base))]
    FractionalPower {
        /// The base's dimension.
        base: Dimension,
        /// The exponent.
        exponent: Ratio,
        /// The power.
        span: Span,
    },
    /// `sqrt` of a dimension with an odd exponent.
    #[error("the square root of {} has a fractional dimension", describe(*.found))]
    FractionalSqrt {
        /// The argument's dimension.
        found: Dimension,
        /// The argument.
        span: Span,
    },
    /// A function other than `abs`, `sign`, `sqrt` of a dimensioned value.
    #[error(
        "the argument of {function} must be dimensionless but this is {}",
        describe(*.found)
    )]
    ArgumentDimension {
        /// The function's name.
        function: &'static str,
        /// The argument's dimension.
        found: Dimension,
        /// The argument.
        span: Span,
    },
    /// A constant let that is not finite with the final parameters.
    #[error("'{name}' does not evaluate to a finite number")]
    LetNotFinite {
        /// The let.
        name: String,
        /// Its name's span.
        span: Span,
    },
    /// A range bound or initial value that is not finite.
    #[error("this value does not evaluate to a finite number")]
    ValueNotFinite {
        /// The value.
        span: Span,
    },
    /// A velocity in a constraint (holonomic constraints relate positions).
    #[error("constraint '{name}' uses a velocity: a constraint relates positions only")]
    ConstraintVelocity {
        /// The constraint.
        name: String,
        /// The velocity.
        span: Span,
    },
    /// The two sides of a constraint differ in dimension.
    #[error("the two sides of constraint '{name}' must have the same dimension")]
    ConstraintDimension {
        /// The constraint.
        name: String,
        /// The left side's dimension.
        left: Dimension,
        /// The right side's dimension.
        right: Dimension,
        /// The right side.
        span: Span,
    },
    /// A constraint with no coordinate in it.
    #[error("constraint '{name}' involves no coordinate")]
    ConstraintWithoutCoordinate {
        /// The constraint.
        name: String,
        /// Its name.
        span: Span,
    },
    /// A constraint's name used as a value.
    #[error("'{name}' is a constraint, not a value")]
    ConstraintAsValue {
        /// The constraint.
        name: String,
        /// The use.
        span: Span,
    },
    /// As many constraints as coordinates (or more).
    #[error(
        "{constraints} constraint(s) on {coordinates} coordinate(s) leave no degree of freedom"
    )]
    NoDegreeOfFreedom {
        /// How many constraints.
        constraints: usize,
        /// How many coordinates.
        coordinates: usize,
        /// The last constraint's name.
        span: Span,
    },
    /// A range whose lower bound is not below its upper bound (in SI).
    #[error("the range's lower bound must be below its upper bound")]
    RangeReversed {
        /// The lower bound in SI.
        lo: f64,
        /// The upper bound in SI.
        hi: f64,
        /// Both bounds.
        span: Span,
    },
}

/// The unit a force on a coordinate of `coord` has (`N*m` on an angle).
fn force_unit(coord: Dimension) -> String {
    if coord.is_dimensionless() {
        "N*m".to_string()
    } else {
        describe(Dimension::ENERGY / coord)
    }
}

/// A coordinate's unit in a force's message (`rad` when dimensionless).
fn coordinate_unit(coord: Dimension) -> String {
    if coord.is_dimensionless() {
        "rad".to_string()
    } else {
        describe(coord)
    }
}

/// The start of the file: where errors about the whole model point.
const ORIGIN: Span = Span { start: 0, end: 0 };

impl CheckProblem {
    /// Where the error is.
    pub fn span(&self) -> Span {
        use CheckProblem as P;
        match self {
            P::NoCoordinate | P::NoKinetic => ORIGIN,
            P::ReservedWord { span, .. }
            | P::DeclaredTwice { span, .. }
            | P::UsedBeforeDeclaration { span, .. }
            | P::CoordinateUsedBeforeDeclaration { span, .. }
            | P::UnknownCoordinate { span, .. }
            | P::ForceOnNonCoordinate { span, .. }
            | P::InitOfNonCoordinate { span, .. }
            | P::NotAFunction { span, .. }
            | P::UnknownFunction { span, .. }
            | P::OwnDefinition { span, .. }
            | P::FunctionAsValue { span, .. }
            | P::KeywordAsValue { span, .. }
            | P::UnknownName { span, .. }
            | P::UnknownUnit { span, .. }
            | P::UnitPowerTooLarge { span }
            | P::NumberNotFinite { span }
            | P::SecondTitle { span, .. }
            | P::NotConstant { span, .. }
            | P::QuantityDimension { span, .. }
            | P::PotentialVelocity { span, .. }
            | P::EnergyDimension { span, .. }
            | P::ForceDimension { span, .. }
            | P::InitialGivenTwice { span, .. }
            | P::NoInertia { span, .. }
            | P::ExpressionTooDeep { span }
            | P::SumDimension { span, .. }
            | P::ProductDimensionOutOfRange { span }
            | P::ConstantRate { span, .. }
            | P::RateNeedsAcceleration { span, .. }
            | P::ParameterRate { span, .. }
            | P::BuiltinRate { span, .. }
            | P::ExponentNotConstant { span }
            | P::ExponentDimension { span, .. }
            | P::ExponentNotNumber { span, .. }
            | P::FractionalPower { span, .. }
            | P::FractionalSqrt { span, .. }
            | P::ArgumentDimension { span, .. }
            | P::LetNotFinite { span, .. }
            | P::ValueNotFinite { span }
            | P::RangeReversed { span, .. }
            | P::ConstraintVelocity { span, .. }
            | P::ConstraintDimension { span, .. }
            | P::ConstraintWithoutCoordinate { span, .. }
            | P::ConstraintAsValue { span, .. }
            | P::NoDegreeOfFreedom { span, .. } => *span,
        }
    }

    /// The second place the error points at (`first declared`), if any.
    pub fn label(&self) -> Option<(Span, &'static str)> {
        use CheckProblem as P;
        match self {
            P::DeclaredTwice {
                first: Some(first), ..
            } => Some((*first, "first declared")),
            P::UsedBeforeDeclaration { declared, .. } => Some((*declared, "it is declared")),
            P::CoordinateUsedBeforeDeclaration {
                suggestion: None,
                declared,
                ..
            } => Some((*declared, "it is declared later,")),
            P::SecondTitle { first, .. } => Some((*first, "the first title is")),
            P::InitialGivenTwice { first, .. } => Some((*first, "first given")),
            _ => None,
        }
    }

    /// The suggestion shown under the error, if any.
    pub fn hint(&self) -> Option<String> {
        use CheckProblem as P;
        let text = |s: &str| Some(s.to_string());
        match self {
            P::ReservedWord { .. } => text("choose another name"),
            P::UsedBeforeDeclaration { .. } => text("move that statement up"),
            P::CoordinateUsedBeforeDeclaration { suggestion, .. }
            | P::UnknownCoordinate { suggestion, .. } => suggestion
                .as_ref()
                .map(|better| format!("did you mean '{better}'?")),
            P::ForceOnNonCoordinate { .. } => {
                text("a force acts on a coordinate declared with `coord`")
            }
            P::InitOfNonCoordinate { .. } => text("initial values are given for coordinates"),
            P::NotAFunction { .. } => text("write '*' for a product: k*(x - y)"),
            P::UnknownFunction { suggestion, .. } => Some(match suggestion {
                Some(better) => format!("did you mean '{better}'?"),
                None => {
                    let names: Vec<&str> = Func::ALL.iter().map(|f| f.name()).collect();
                    format!("the functions are {}", names.join(" "))
                }
            }),
            P::FunctionAsValue { name, .. } => Some(format!("call it: {name}(...)")),
            P::UnknownName { hint, .. } => hint.as_ref().map(ToString::to_string),
            P::UnknownUnit { name, .. } => units::unknown_unit_hint(name),
            P::NumberNotFinite { .. } => text("the largest is about 1.8e308"),
            P::NotConstant { .. } => text("it may use numbers, parameters and constant lets"),
            P::QuantityDimension {
                expected, found, ..
            } => Some(format!(
                "the coordinate is {}, the value is {}",
                describe_long(*expected),
                describe_long(*found)
            )),
            P::PotentialVelocity { power: true, .. } => {
                text("this is a power (W), like a damper's ½c·x'^2: write it as `dissipation`")
            }
            P::PotentialVelocity { power: false, .. } => {
                text("velocity-dependent energy belongs in a kinetic term")
            }
            P::EnergyDimension { energy, found, .. } => {
                let missing = energy.dimension() / *found;
                (!missing.is_dimensionless()).then(|| {
                    format!(
                        "it is missing a factor of {} (check the units of the parameters)",
                        describe(missing)
                    )
                })
            }
            P::ForceDimension {
                coord_dimension,
                found,
                ..
            } => Some(format!(
                "the left side is {}, the right side is {}",
                force_unit(*coord_dimension),
                describe(*found)
            )),
            P::NoCoordinate => text("declare one, e.g. `coord x m`"),
            P::NoKinetic => text("add the kinetic energy, e.g. `kinetic 1/2*m*x'^2`"),
            P::NoInertia { name, .. } => Some(format!(
                "add a kinetic term in {name}', e.g. `kinetic 1/2*m*{name}'^2`"
            )),
            P::ExpressionTooDeep { .. } => text("split it with `let`"),
            P::SumDimension { left, right, .. } => Some(format!(
                "the left side is {}, the right side is {}",
                describe(*left),
                describe(*right)
            )),
            P::ConstantRate { .. } | P::ParameterRate { .. } => {
                text("only coordinates and lets that depend on them have a rate")
            }
            P::RateNeedsAcceleration { .. } => {
                text("write the rate only of lets of coordinates and t")
            }
            P::ExponentNotConstant { .. } => {
                text("it may not depend on a coordinate, a velocity or t")
            }
            P::ExponentNotNumber { .. } => text("write a number or a fraction such as 2 or 1/2"),
            P::FractionalPower { base, .. } => {
                Some(format!("the base is {}", describe_long(*base)))
            }
            P::FractionalSqrt { found, .. } | P::ArgumentDimension { found, .. } => {
                Some(format!("the argument is {}", describe_long(*found)))
            }
            P::LetNotFinite { .. } => {
                text("check for a division by zero or a root of a negative number")
            }
            P::RangeReversed { lo, hi, .. } => Some(format!("the range is [{lo}, {hi}] in SI")),
            P::ConstraintVelocity { .. } => text(
                "write it in the positions (x = r*θ, not x' = r*θ'); vib differentiates it itself",
            ),
            P::ConstraintDimension { left, right, .. } => Some(format!(
                "the left side is {}, the right side is {}",
                describe(*left),
                describe(*right)
            )),
            P::ConstraintWithoutCoordinate { .. } => {
                text("a constraint relates coordinates, e.g. `constraint rod: x^2 + y^2 = l^2`")
            }
            P::ConstraintAsValue { name, .. } => Some(format!(
                "its multiplier λ_{name} is solved for by vib and cannot be written in an expression"
            )),
            P::NoDegreeOfFreedom { .. } => {
                text("each constraint removes one coordinate's freedom: declare more coordinates")
            }
            P::DeclaredTwice { .. }
            | P::OwnDefinition { .. }
            | P::KeywordAsValue { .. }
            | P::UnitPowerTooLarge { .. }
            | P::SecondTitle { .. }
            | P::InitialGivenTwice { .. }
            | P::ProductDimensionOutOfRange { .. }
            | P::BuiltinRate { .. }
            | P::ExponentDimension { .. }
            | P::ValueNotFinite { .. } => None,
        }
    }

    /// A stable name of the kind of error (`unknown-name`), the same as
    /// [`Diagnostic::code`] of its diagnostic.
    pub fn code(&self) -> &'static str {
        use CheckProblem as P;
        match self {
            P::ReservedWord { .. } => "reserved-word",
            P::DeclaredTwice { .. } => "declared-twice",
            P::UsedBeforeDeclaration { .. } => "used-before-declaration",
            P::CoordinateUsedBeforeDeclaration { .. } => "coordinate-used-before-declaration",
            P::UnknownCoordinate { .. } => "unknown-coordinate",
            P::ForceOnNonCoordinate { .. } => "force-on-non-coordinate",
            P::InitOfNonCoordinate { .. } => "init-of-non-coordinate",
            P::NotAFunction { .. } => "not-a-function",
            P::UnknownFunction { .. } => "unknown-function",
            P::OwnDefinition { .. } => "own-definition",
            P::FunctionAsValue { .. } => "function-as-value",
            P::KeywordAsValue { .. } => "keyword-as-value",
            P::UnknownName { .. } => "unknown-name",
            P::UnknownUnit { .. } => "unknown-unit",
            P::UnitPowerTooLarge { .. } => "unit-power-too-large",
            P::NumberNotFinite { .. } => "number-not-finite",
            P::SecondTitle { .. } => "second-title",
            P::NotConstant { .. } => "not-constant",
            P::QuantityDimension { .. } => "quantity-dimension",
            P::PotentialVelocity { .. } => "potential-velocity",
            P::EnergyDimension { .. } => "energy-dimension",
            P::ForceDimension { .. } => "force-dimension",
            P::InitialGivenTwice { .. } => "initial-given-twice",
            P::NoCoordinate => "no-coordinate",
            P::NoKinetic => "no-kinetic",
            P::NoInertia { .. } => "no-inertia",
            P::ExpressionTooDeep { .. } => "expression-too-deep",
            P::SumDimension { .. } => "sum-dimension",
            P::ProductDimensionOutOfRange { .. } => "product-dimension-out-of-range",
            P::ConstantRate { .. } => "constant-rate",
            P::RateNeedsAcceleration { .. } => "rate-needs-acceleration",
            P::ParameterRate { .. } => "parameter-rate",
            P::BuiltinRate { .. } => "builtin-rate",
            P::ExponentNotConstant { .. } => "exponent-not-constant",
            P::ExponentDimension { .. } => "exponent-dimension",
            P::ExponentNotNumber { .. } => "exponent-not-number",
            P::FractionalPower { .. } => "fractional-power",
            P::FractionalSqrt { .. } => "fractional-sqrt",
            P::ArgumentDimension { .. } => "argument-dimension",
            P::LetNotFinite { .. } => "let-not-finite",
            P::ValueNotFinite { .. } => "value-not-finite",
            P::RangeReversed { .. } => "range-reversed",
            P::ConstraintVelocity { .. } => "constraint-velocity",
            P::ConstraintDimension { .. } => "constraint-dimension",
            P::ConstraintWithoutCoordinate { .. } => "constraint-without-coordinate",
            P::ConstraintAsValue { .. } => "constraint-as-value",
            P::NoDegreeOfFreedom { .. } => "no-degree-of-freedom",
        }
    }

    /// The located diagnostic: message, span, label, hint, code.
    pub fn to_diagnostic(&self) -> Diagnostic {
        let mut diagnostic =
            Diagnostic::error(self.to_string(), self.span()).with_code(self.code());
        if let Some((span, message)) = self.label() {
            diagnostic = diagnostic.with_label(span, message);
        }
        match self.hint() {
            Some(hint) => diagnostic.with_hint(hint),
            None => diagnostic,
        }
    }
}

impl From<&CheckProblem> for Diagnostic {
    fn from(problem: &CheckProblem) -> Diagnostic {
        problem.to_diagnostic()
    }
}

/// One error of a model file: in its syntax, or found by the checker.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A statement that does not parse.
    #[error(transparent)]
    Syntax(SyntaxError),
    /// A statement that parses but is wrong.
    #[error(transparent)]
    Check(CheckProblem),
}

impl ModelError {
    /// Where the error is.
    pub fn span(&self) -> Span {
        match self {
            ModelError::Syntax(error) => error.span(),
            ModelError::Check(problem) => problem.span(),
        }
    }

    /// The stable name of the kind of error.
    pub fn code(&self) -> &'static str {
        match self {
            ModelError::Syntax(error) => error.code(),
            ModelError::Check(problem) => problem.code(),
        }
    }

    /// The located diagnostic that renders it.
    pub fn to_diagnostic(&self) -> Diagnostic {
        match self {
            ModelError::Syntax(error) => match error {
                SyntaxError::Unexpected {
                    hint: Some(FoundHint::NumberThenWord { number }),
                    found,
                    ..
                } if units::lookup(found).is_some() => error
                    .to_diagnostic()
                    .with_hint(unit_in_expression_hint(number, found)),
                _ => error.to_diagnostic(),
            },
            ModelError::Check(problem) => problem.to_diagnostic(),
        }
    }
}

/// `force x = 3 N`: a unit is written in `param` and `init` only (§4,
/// "Hints"); the parameter it needs, named after what the unit measures.
fn unit_in_expression_hint(number: &str, word: &str) -> String {
    let dimension = units::lookup(word).map(|u| u.dimension);
    let name = match dimension {
        Some(Dimension::FORCE) => "F",
        Some(Dimension::ENERGY) => "E",
        Some(Dimension::LENGTH) => "d",
        Some(Dimension::MASS) => "m0",
        Some(Dimension::TIME) => "T",
        _ => "p",
    };
    format!(
        "units are written in `param` and `init` only: declare `param {name} = {number} {word}` and use `{name}`"
    )
}

impl From<&ModelError> for Diagnostic {
    fn from(error: &ModelError) -> Diagnostic {
        error.to_diagnostic()
    }
}
