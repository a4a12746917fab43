//! AST → checked [`Model`]: name resolution, constness, dimensions (spec §1).
//! Every error of the pass is collected. Numeric values that depend on the
//! parameters (constant lets, ranges, initial values) are left as
//! [`Deferred`] work so that `--set` overrides apply before they are computed.

use std::collections::BTreeSet;

use super::eval::eval_constant;
use super::types::*;
use crate::diagnostics::{self, Diagnostic, line_col, suggest, suggest_name};
use crate::fxhash::FxMap;
use crate::syntax::{KEYWORDS, ast};
use crate::units::{self, Dimension, describe, describe_long};

/// Deepest [`Expr`] the checker hands on; downstream recursion may rely on it.
pub const MAX_EXPR_DEPTH: usize = 512;

/// Sums and products longer than this become balanced trees.
const BALANCE_ABOVE: usize = 4;

/// The built-in functions by name.
pub const FUNCTIONS: [(&str, Func); 14] = [
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("asin", Func::Asin),
    ("acos", Func::Acos),
    ("atan", Func::Atan),
    ("sinh", Func::Sinh),
    ("cosh", Func::Cosh),
    ("tanh", Func::Tanh),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("sqrt", Func::Sqrt),
    ("abs", Func::Abs),
    ("sign", Func::Sign),
];

fn function(name: &str) -> Option<Func> {
    FUNCTIONS.iter().find(|(n, _)| *n == name).map(|(_, f)| *f)
}

/// Why a name cannot be declared, if it is reserved.
fn reserved(name: &str) -> Option<&'static str> {
    if KEYWORDS.contains(&name) {
        Some("a keyword")
    } else if function(name).is_some() {
        Some("a function name")
    } else if name == "t" {
        Some("time")
    } else if name == "pi" {
        Some("the constant π")
    } else {
        None
    }
}

/// A value to compute once the parameters are final: `eval(expr) * scale`.
#[derive(Debug, Clone)]
pub(crate) struct DeferredValue {
    pub expr: Expr,
    pub scale: f64,
    pub span: Span,
}

/// Numeric work left for after the overrides.
#[derive(Debug, Clone, Default)]
pub(crate) struct Deferred {
    /// Per coordinate with a written range: (coord, lo, hi).
    pub ranges: Vec<(usize, DeferredValue, DeferredValue)>,
    /// (coord, velocity?, value)
    pub init: Vec<(usize, bool, DeferredValue)>,
    /// Initial positions of coordinates in `rad` written without a unit:
    /// (coord, span of the value), to warn about when over 2π.
    pub unitless_angles: Vec<(usize, Span)>,
}

#[derive(Debug, Clone, Copy)]
enum Symbol {
    Param(usize),
    Let(usize),
    Coord(usize),
}

/// A set of coordinate indices, iterated in increasing order. The first
/// [`IndexSet::INLINE`] indices are bits of a mask, so the sets of most
/// models never allocate; larger indices go to a sorted vector.
#[derive(Debug, Clone, Default)]
struct IndexSet {
    low: u128,
    high: Vec<usize>,
}

impl IndexSet {
    const INLINE: usize = 128;

    fn is_empty(&self) -> bool {
        self.low == 0 && self.high.is_empty()
    }

    fn insert(&mut self, index: usize) {
        if index < Self::INLINE {
            self.low |= 1u128 << index;
        } else if let Err(at) = self.high.binary_search(&index) {
            self.high.insert(at, index);
        }
    }

    fn union_with(&mut self, other: &IndexSet) {
        self.low |= other.low;
        for &index in &other.high {
            self.insert(index);
        }
    }

    fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        let mut bits = self.low;
        std::iter::from_fn(move || {
            if bits == 0 {
                return None;
            }
            let index = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            Some(index)
        })
        .chain(self.high.iter().copied())
    }
}

/// What an expression depends on.
#[derive(Debug, Clone, Default)]
struct Deps {
    coords: IndexSet,
    velocities: IndexSet,
    time: bool,
    /// Where a velocity first appears (directly or through a let).
    velocity_span: Option<Span>,
}

impl Deps {
    fn is_constant(&self) -> bool {
        self.coords.is_empty() && self.velocities.is_empty() && !self.time
    }

    fn merge(&mut self, other: &Deps) {
        self.coords.union_with(&other.coords);
        self.velocities.union_with(&other.velocities);
        self.time |= other.time;
        if self.velocity_span.is_none() {
            self.velocity_span = other.velocity_span;
        }
    }
}

/// A lowered expression with what the checker knows about it.
#[derive(Debug, Clone)]
struct Lowered {
    expr: Expr,
    /// `None` when unknown because of an error already reported.
    dim: Option<Dimension>,
    deps: Deps,
    /// The exact rational value when it is made of numbers only.
    exact: Option<Ratio>,
    depth: usize,
}

struct LetInfo {
    deps: Deps,
    dim: Option<Dimension>,
}

struct Checker<'a> {
    source: &'a str,
    errors: Vec<Diagnostic>,
    model: Model,
    deferred: Deferred,
    /// Names borrow from the AST, which outlives the checker.
    scope: FxMap<&'a str, Symbol>,
    /// Every declaration in the file (first one per name), for "declared later".
    declarations: FxMap<&'a str, Span>,
    param_dims: Vec<Option<Dimension>>,
    lets: Vec<LetInfo>,
    coord_scales: Vec<f64>,
    /// False for a coordinate whose unit had an error.
    coord_dim_known: Vec<bool>,
    /// False when no unit with a dimension is written anywhere.
    dimensional: bool,
    kinetic_velocities: BTreeSet<usize>,
    kinetic_failed: bool,
    init_seen: FxMap<(usize, bool), Span>,
    title_span: Option<Span>,
    /// True once a `coord` statement was seen (even one with errors).
    coord_declared: bool,
}

/// Checks a parsed file. On success returns the model with params from the
/// source and the numeric work still to do.
pub(crate) fn check_file<'a>(
    source: &'a str,
    file: &'a ast::File,
) -> Result<(Model, Deferred), Vec<Diagnostic>> {
    // Sized up front: growing these one statement at a time reallocates
    // large blocks over and over in big files.
    let counts = StatementCounts::of(file);
    let names = counts.params + counts.lets + counts.coords;
    let mut checker = Checker {
        source,
        errors: Vec::new(),
        model: Model {
            title: None,
            params: Vec::with_capacity(counts.params),
            lets: Vec::with_capacity(counts.lets),
            coords: Vec::with_capacity(counts.coords),
            kinetic: Vec::with_capacity(counts.kinetic),
            potential: Vec::with_capacity(counts.potential),
            dissipation: Vec::with_capacity(counts.dissipation),
            forces: Vec::with_capacity(counts.forces),
            init: None,
            warnings: Vec::new(),
        },
        deferred: Deferred::default(),
        scope: FxMap::with_capacity_and_hasher(names, Default::default()),
        declarations: FxMap::with_capacity_and_hasher(names, Default::default()),
        param_dims: Vec::with_capacity(counts.params),
        lets: Vec::with_capacity(counts.lets),
        coord_scales: Vec::with_capacity(counts.coords),
        coord_dim_known: Vec::with_capacity(counts.coords),
        dimensional: file_has_dimensioned_unit(file),
        kinetic_velocities: BTreeSet::new(),
        kinetic_failed: false,
        init_seen: FxMap::default(),
        title_span: None,
        coord_declared: false,
    };
    for statement in &file.statements {
        if let Some(name) = declared_name(statement) {
            checker
                .declarations
                .entry(name.text.as_str())
                .or_insert(name.span);
        }
    }
    for statement in &file.statements {
        checker.statement(statement);
    }
    checker.finish_structure();
    if checker.errors.is_empty() {
        Ok((checker.model, checker.deferred))
    } else {
        Err(checker.errors)
    }
}

/// How many statements of each kind a file has.
#[derive(Default)]
struct StatementCounts {
    params: usize,
    lets: usize,
    coords: usize,
    kinetic: usize,
    potential: usize,
    dissipation: usize,
    forces: usize,
}

impl StatementCounts {
    fn of(file: &ast::File) -> StatementCounts {
        let mut counts = StatementCounts::default();
        for statement in &file.statements {
            let slot = match &statement.kind {
                ast::StatementKind::Param { .. } => &mut counts.params,
                ast::StatementKind::Let { .. } => &mut counts.lets,
                ast::StatementKind::Coord { .. } => &mut counts.coords,
                ast::StatementKind::Kinetic(_) => &mut counts.kinetic,
                ast::StatementKind::Potential(_) => &mut counts.potential,
                ast::StatementKind::Dissipation(_) => &mut counts.dissipation,
                ast::StatementKind::Force { .. } => &mut counts.forces,
                ast::StatementKind::Model { .. } | ast::StatementKind::Init(_) => continue,
            };
            *slot += 1;
        }
        counts
    }
}

fn declared_name(statement: &ast::Statement) -> Option<&ast::Name> {
    match &statement.kind {
        ast::StatementKind::Param { name, .. }
        | ast::StatementKind::Let { name, .. }
        | ast::StatementKind::Coord { name, .. } => Some(name),
        _ => None,
    }
}

fn file_has_dimensioned_unit(file: &ast::File) -> bool {
    let dimensioned = |unit: &Option<ast::Unit>| {
        unit.as_ref().is_some_and(|u| {
            u.factors.iter().any(|f| {
                units::lookup(&f.name).is_none_or(|info| !info.dimension.is_dimensionless())
            })
        })
    };
    file.statements.iter().any(|s| match &s.kind {
        ast::StatementKind::Param { unit, .. } => dimensioned(unit),
        ast::StatementKind::Coord { unit, range, .. } => {
            dimensioned(unit)
                || range
                    .as_ref()
                    .is_some_and(|(lo, hi)| dimensioned(&lo.unit) || dimensioned(&hi.unit))
        }
        ast::StatementKind::Init(items) => items.iter().any(|i| dimensioned(&i.value.unit)),
        _ => false,
    })
}

fn join(a: Span, b: Span) -> Span {
    Span {
        start: a.start.min(b.start),
        end: a.end.max(b.end),
    }
}

/// Converts an exact literal to a [`Number`]; `None` when it is not a finite f64.
/// Exact powers of ten as `f64` (10^22 is the largest one).
const EXACT_POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The value of `digits × 10^exponent`, correctly rounded.
fn decimal_value(literal: &ast::NumberLit) -> Option<f64> {
    // Clinger's fast path: digits below 10^15 and a power of ten up to 10^22
    // are exact in f64, so one correctly rounded operation equals parsing.
    if literal.digits.len() <= 15
        && let Ok(digits) = literal.digits.parse::<u64>()
        && let Ok(power) = usize::try_from(literal.exponent.unsigned_abs())
        && let Some(&scale) = EXACT_POWERS_OF_TEN.get(power)
    {
        // Below 10^15, so the conversion is exact.
        #[allow(clippy::cast_precision_loss)]
        let digits = digits as f64;
        return Some(if literal.exponent >= 0 {
            digits * scale
        } else {
            digits / scale
        });
    }
    format!("{}e{}", literal.digits, literal.exponent)
        .parse()
        .ok()
}

pub(crate) fn to_number(literal: &ast::NumberLit) -> Option<Number> {
    let value = decimal_value(literal)?;
    if !value.is_finite() {
        return None;
    }
    Some(Number {
        value,
        exact: exact_rational(literal),
    })
}

/// An exact rational `(num, den)`, reduced, `den > 0`.
type Ratio = (i64, i64);

fn gcd(a: i128, b: i128) -> i128 {
    // Most operands fit 64 bits, where division is a machine instruction.
    if let (Ok(a), Ok(b)) = (
        u64::try_from(a.unsigned_abs()),
        u64::try_from(b.unsigned_abs()),
    ) {
        return i128::from(gcd_u64(a, b));
    }
    let (mut a, mut b) = (a, b);
    while b != 0 {
        let r = a % b;
        a = b;
        b = r;
    }
    a.abs()
}

fn gcd_u64(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        let r = a % b;
        a = b;
        b = r;
    }
    a
}

fn exact_rational(literal: &ast::NumberLit) -> Option<(i64, i64)> {
    if literal.digits.len() > 30 || literal.exponent.abs() > 30 {
        return None;
    }
    let digits: i128 = literal.digits.parse().ok()?;
    let power = 10i128.checked_pow(u32::try_from(literal.exponent.abs()).ok()?)?;
    let (num, den) = if literal.exponent >= 0 {
        (digits.checked_mul(power)?, 1)
    } else {
        (digits, power)
    };
    let g = gcd(num, den).max(1);
    Some((i64::try_from(num / g).ok()?, i64::try_from(den / g).ok()?))
}

fn reduce(num: i128, den: i128) -> Option<Ratio> {
    if den == 0 {
        return None;
    }
    let g = gcd(num, den).max(1);
    let (num, den) = (num / g, den / g);
    let bound = i128::from(i64::MAX);
    if num.abs() > bound || den.abs() > bound {
        return None;
    }
    let (num, den) = if den < 0 { (-num, -den) } else { (num, den) };
    Some((i64::try_from(num).ok()?, i64::try_from(den).ok()?))
}

fn exact_binary(op: BinOp, a: Ratio, b: Ratio) -> Option<Ratio> {
    let (an, ad) = (i128::from(a.0), i128::from(a.1));
    let (bn, bd) = (i128::from(b.0), i128::from(b.1));
    match op {
        BinOp::Add => reduce(
            an.checked_mul(bd)?.checked_add(bn.checked_mul(ad)?)?,
            ad.checked_mul(bd)?,
        ),
        BinOp::Sub => reduce(
            an.checked_mul(bd)?.checked_sub(bn.checked_mul(ad)?)?,
            ad.checked_mul(bd)?,
        ),
        BinOp::Mul => reduce(an.checked_mul(bn)?, ad.checked_mul(bd)?),
        BinOp::Div => reduce(an.checked_mul(bd)?, ad.checked_mul(bn)?),
        BinOp::Pow => {
            if bd != 1 || bn.abs() > 64 {
                return None;
            }
            let e = u32::try_from(bn.abs()).ok()?;
            let (n, d) = (an.checked_pow(e)?, ad.checked_pow(e)?);
            if bn >= 0 { reduce(n, d) } else { reduce(d, n) }
        }
    }
}

fn ratio_text(num: i64, den: i64) -> String {
    if den == 1 {
        num.to_string()
    } else {
        format!("{num}/{den}")
    }
}

impl<'a> Checker<'a> {
    fn coord_dim(&self, index: usize) -> Option<Dimension> {
        if self.coord_dim_known.get(index).copied().unwrap_or(false) {
            self.model.coords.get(index).map(|c| c.dimension)
        } else {
            None
        }
    }

    fn error(&mut self, diagnostic: Diagnostic) {
        self.errors.push(diagnostic);
    }

    fn at(&self, span: Span) -> String {
        let (line, col) = line_col(self.source, span.start);
        format!("{line}:{col}")
    }

    /// Checks a name being declared; returns false when it cannot be used.
    fn declare(&mut self, name: &'a ast::Name) -> bool {
        if let Some(why) = reserved(&name.text) {
            self.error(
                Diagnostic::error(
                    format!("'{}' is a reserved word ({why})", name.text),
                    name.span,
                )
                .with_hint("choose another name"),
            );
            return false;
        }
        if self.scope.contains_key(name.text.as_str()) {
            let first = self.declarations.get(name.text.as_str()).copied();
            let mut diagnostic =
                Diagnostic::error(format!("'{}' is declared twice", name.text), name.span);
            if let Some(first) = first {
                diagnostic = diagnostic.with_hint(format!("first declared at {}", self.at(first)));
            }
            self.error(diagnostic);
            return false;
        }
        true
    }

    fn statement(&mut self, statement: &'a ast::Statement) {
        match &statement.kind {
            ast::StatementKind::Model { title } => {
                if let Some(first) = self.title_span {
                    let hint = format!("the first title is at {}", self.at(first));
                    self.error(
                        Diagnostic::error("the model has a second title", statement.span)
                            .with_hint(hint),
                    );
                } else {
                    self.title_span = Some(statement.span);
                    self.model.title = Some(title.clone());
                }
            }
            ast::StatementKind::Param {
                name,
                negative,
                number,
                number_span,
                unit,
            } => self.param(name, *negative, number, *number_span, unit.as_ref()),
            ast::StatementKind::Let { name, expr } => self.let_statement(name, expr),
            ast::StatementKind::Coord { name, unit, range } => {
                self.coord(name, unit.as_ref(), range.as_ref())
            }
            ast::StatementKind::Kinetic(expr) => self.energy_term(expr, EnergyKind::Kinetic),
            ast::StatementKind::Potential(expr) => self.energy_term(expr, EnergyKind::Potential),
            ast::StatementKind::Dissipation(expr) => {
                self.energy_term(expr, EnergyKind::Dissipation)
            }
            ast::StatementKind::Force { coord, expr } => self.force(coord, expr),
            ast::StatementKind::Init(items) => self.init(items),
        }
    }

    fn resolve_unit(&mut self, unit: &ast::Unit) -> Option<units::ResolvedUnit> {
        match units::resolve(unit) {
            Ok(resolved) => Some(resolved),
            Err(errors) => {
                self.errors.extend(errors);
                None
            }
        }
    }

    fn param(
        &mut self,
        name: &'a ast::Name,
        negative: bool,
        number: &ast::NumberLit,
        number_span: Span,
        unit: Option<&ast::Unit>,
    ) {
        let usable = self.declare(name);
        let value = match to_number(number) {
            Some(n) => Some(if negative { -n.value } else { n.value }),
            None => {
                self.error(not_finite(number_span));
                None
            }
        };
        let resolved = match unit {
            Some(unit) => self.resolve_unit(unit),
            None => Some(units::ResolvedUnit {
                dimension: Dimension::NONE,
                scale: 1.0,
                angle: false,
            }),
        };
        if !usable {
            return;
        }
        let index = self.model.params.len();
        let (dimension, scale) = match &resolved {
            Some(r) => (Some(r.dimension), r.scale),
            None => (None, 1.0),
        };
        self.model.params.push(Param {
            name: name.text.clone(),
            value: value.unwrap_or(0.0) * scale,
            dimension: dimension.unwrap_or(Dimension::NONE),
            unit: unit
                .and_then(|u| self.source.get(u.span.start..u.span.end))
                .unwrap_or("")
                .to_string(),
            unit_scale: scale,
            span: name.span,
        });
        self.param_dims.push(dimension);
        self.scope.insert(&name.text, Symbol::Param(index));
    }

    fn let_statement(&mut self, name: &'a ast::Name, expr: &ast::Expr) {
        let usable = self.declare(name);
        let lowered = self.lower_top(expr, Some(name));
        if !usable {
            return;
        }
        let index = self.model.lets.len();
        let (expr, dim, deps) = match lowered {
            Some(l) => (l.expr, l.dim, l.deps),
            None => (placeholder(name.span), None, Deps::default()),
        };
        self.model.lets.push(Let {
            name: name.text.clone(),
            expr,
            constant: deps.is_constant(),
            value: None,
            dimension: dim.unwrap_or(Dimension::NONE),
            unit: dim
                .filter(|d| !d.is_dimensionless())
                .map(describe)
                .unwrap_or_default(),
            span: name.span,
        });
        self.lets.push(LetInfo { deps, dim });
        self.scope.insert(&name.text, Symbol::Let(index));
    }

    fn coord(
        &mut self,
        name: &'a ast::Name,
        unit: Option<&ast::Unit>,
        range: Option<&(ast::Quantity, ast::Quantity)>,
    ) {
        self.coord_declared = true;
        let usable = self.declare(name);
        let resolved = match unit {
            Some(unit) => self.resolve_unit(unit),
            None => Some(units::ResolvedUnit {
                dimension: Dimension::NONE,
                scale: 1.0,
                angle: false,
            }),
        };
        let dim_known = resolved.is_some();
        let resolved = resolved.unwrap_or(units::ResolvedUnit {
            dimension: Dimension::NONE,
            scale: 1.0,
            angle: false,
        });
        let index = self.model.coords.len();
        let default_range = if resolved.angle {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else {
            (-10.0, 10.0)
        };
        if let Some((lo, hi)) = range {
            let lo = self.quantity(lo, resolved.dimension, resolved.scale, "a range bound");
            let hi = self.quantity(hi, resolved.dimension, resolved.scale, "a range bound");
            if let (Some(lo), Some(hi)) = (lo, hi) {
                self.deferred.ranges.push((index, lo, hi));
            }
        }
        if !usable {
            return;
        }
        let si_unit = if resolved.angle {
            "rad".to_string()
        } else if resolved.dimension.is_dimensionless() {
            String::new()
        } else {
            describe(resolved.dimension)
        };
        self.model.coords.push(Coord {
            name: name.text.clone(),
            unit: unit
                .and_then(|u| self.source.get(u.span.start..u.span.end))
                .unwrap_or("")
                .to_string(),
            si_unit,
            dimension: resolved.dimension,
            angle: resolved.angle,
            unit_scale: resolved.scale,
            range: default_range,
            span: name.span,
        });
        self.coord_scales.push(resolved.scale);
        self.coord_dim_known.push(dim_known);
        self.scope.insert(&name.text, Symbol::Coord(index));
    }

    /// A constant quantity meant to have dimension `target`. Without a unit,
    /// a dimensionless expression is in the default unit (`default_scale`).
    fn quantity(
        &mut self,
        quantity: &ast::Quantity,
        target: Dimension,
        default_scale: f64,
        what: &str,
    ) -> Option<DeferredValue> {
        let lowered = self.lower_top(&quantity.expr, None)?;
        if !lowered.deps.is_constant() {
            self.error(
                Diagnostic::error(format!("{what} must be a constant"), quantity.expr.span)
                    .with_hint("it may use numbers, parameters and constant lets"),
            );
            return None;
        }
        let dim = lowered.dim?;
        let (dimension, scale) = match &quantity.unit {
            Some(unit) => {
                let resolved = self.resolve_unit(unit)?;
                (dim * resolved.dimension, resolved.scale)
            }
            None if dim.is_dimensionless() => (target, default_scale),
            None => (dim, 1.0),
        };
        if dimension != target && self.dimensional {
            self.error(
                Diagnostic::error(
                    format!(
                        "{what} must be {} but this is {}",
                        describe(target),
                        describe(dimension)
                    ),
                    quantity.span,
                )
                .with_hint(format!(
                    "the coordinate is {}, the value is {}",
                    describe_long(target),
                    describe_long(dimension)
                )),
            );
            return None;
        }
        Some(DeferredValue {
            expr: lowered.expr,
            scale,
            span: quantity.span,
        })
    }

    fn energy_term(&mut self, expr: &ast::Expr, kind: EnergyKind) {
        let first_error = self.errors.len();
        let Some(lowered) = self.lower_top(expr, None) else {
            if kind == EnergyKind::Kinetic {
                self.kinetic_failed = true;
            }
            return;
        };
        if kind == EnergyKind::Potential
            && let Some(span) = lowered.deps.velocity_span
        {
            // The root mistake: said first, and the unit complaint that
            // follows from it (a power, not an energy) is left out.
            let hint = if lowered.dim == Some(Dimension::POWER) {
                "this is a power (W), like a damper's ½c·x'^2: write it as `dissipation`"
            } else {
                "velocity-dependent energy belongs in a kinetic term"
            };
            self.errors.insert(
                first_error,
                Diagnostic::error("a potential term cannot depend on a velocity", span)
                    .with_hint(hint),
            );
            self.model.potential.push(Term { expr: lowered.expr });
            return;
        }
        let (expected, word) = match kind {
            EnergyKind::Kinetic => (Dimension::ENERGY, "a kinetic term must be an energy (J)"),
            EnergyKind::Potential => (Dimension::ENERGY, "a potential term must be an energy (J)"),
            EnergyKind::Dissipation => (Dimension::POWER, "a dissipation term must be a power (W)"),
        };
        if let Some(dim) = lowered.dim
            && dim != expected
            && self.dimensional
        {
            let hint = energy_hint(kind, dim);
            let mut diagnostic = Diagnostic::error(
                format!("{word} but this is {}", describe_long(dim)),
                expr.span,
            );
            if let Some(hint) = hint {
                diagnostic = diagnostic.with_hint(hint);
            }
            self.error(diagnostic);
        }
        let term = Term { expr: lowered.expr };
        match kind {
            EnergyKind::Kinetic => {
                self.kinetic_velocities
                    .extend(lowered.deps.velocities.iter());
                self.model.kinetic.push(term);
            }
            EnergyKind::Potential => self.model.potential.push(term),
            EnergyKind::Dissipation => self.model.dissipation.push(term),
        }
    }

    fn force(&mut self, coord: &ast::Name, expr: &ast::Expr) {
        let target = match self.scope.get(coord.text.as_str()) {
            Some(Symbol::Coord(i)) => Some(*i),
            Some(_) => {
                self.error(
                    Diagnostic::error(format!("'{}' is not a coordinate", coord.text), coord.span)
                        .with_hint("a force acts on a coordinate declared with `coord`"),
                );
                None
            }
            None => {
                let diagnostic = self.unknown_coordinate(coord);
                self.error(diagnostic);
                None
            }
        };
        let lowered = self.lower_top(expr, None);
        let (Some(index), Some(lowered)) = (target, lowered) else {
            return;
        };
        let coord_dim = self
            .model
            .coords
            .get(index)
            .map_or(Dimension::NONE, |c| c.dimension);
        let expected = Dimension::ENERGY / coord_dim;
        if let Some(dim) = lowered.dim
            && dim != expected
            && self.dimensional
        {
            let expected_name = if coord_dim.is_dimensionless() {
                "N*m".to_string()
            } else {
                describe(expected)
            };
            self.error(
                Diagnostic::error(
                    format!(
                        "a force on '{}' must be {expected_name} (energy over {}) but this is {}",
                        coord.text,
                        if coord_dim.is_dimensionless() {
                            "rad".to_string()
                        } else {
                            describe(coord_dim)
                        },
                        describe_long(dim)
                    ),
                    expr.span,
                )
                .with_hint(format!(
                    "the left side is {expected_name}, the right side is {}",
                    describe(dim)
                )),
            );
        }
        self.model.forces.push(Force {
            coord: index,
            expr: lowered.expr,
        });
    }

    fn unknown_coordinate(&self, name: &ast::Name) -> Diagnostic {
        let message = if self.declarations.contains_key(name.text.as_str()) {
            format!("'{}' is used before its declaration", name.text)
        } else {
            format!("unknown coordinate '{}'", name.text)
        };
        let mut diagnostic = Diagnostic::error(message, name.span);
        let coords: Vec<&str> = self.model.coords.iter().map(|c| c.name.as_str()).collect();
        if let Some(better) = suggest_name(&name.text, coords.iter().copied()) {
            diagnostic = diagnostic.with_hint(format!("did you mean '{better}'?"));
        } else if let Some(span) = self.declarations.get(name.text.as_str()) {
            diagnostic =
                diagnostic.with_hint(format!("it is declared later, at {}", self.at(*span)));
        }
        diagnostic
    }

    fn init(&mut self, items: &[ast::InitItem]) {
        if self.model.init.is_none() {
            self.model.init = Some(Vec::new());
        }
        for item in items {
            let index = match self.scope.get(item.name.text.as_str()) {
                Some(Symbol::Coord(i)) => Some(*i),
                Some(_) => {
                    self.error(
                        Diagnostic::error(
                            format!("'{}' is not a coordinate", item.name.text),
                            item.name.span,
                        )
                        .with_hint("initial values are given for coordinates"),
                    );
                    None
                }
                None => {
                    let diagnostic = self.unknown_coordinate(&item.name);
                    self.error(diagnostic);
                    None
                }
            };
            let Some(index) = index else {
                // Still check the value for errors of its own.
                let _ = self.lower_top(&item.value.expr, None);
                continue;
            };
            if let Some(first) = self.init_seen.get(&(index, item.velocity)).copied() {
                let what = if item.velocity {
                    "velocity"
                } else {
                    "position"
                };
                let hint = format!("first given at {}", self.at(first));
                self.error(
                    Diagnostic::error(
                        format!("the initial {what} of '{}' is given twice", item.name.text),
                        item.name.span,
                    )
                    .with_hint(hint),
                );
                continue;
            }
            self.init_seen
                .insert((index, item.velocity), item.name.span);
            let (dim, scale) = match (self.model.coords.get(index), self.coord_scales.get(index)) {
                (Some(c), Some(s)) => (c.dimension, *s),
                _ => (Dimension::NONE, 1.0),
            };
            let (target, what) = if item.velocity {
                (dim / Dimension::TIME, "an initial velocity")
            } else {
                (dim, "an initial position")
            };
            let unitless_radians = !item.velocity
                && item.value.unit.is_none()
                && self
                    .model
                    .coords
                    .get(index)
                    .is_some_and(|c| c.angle && scale == 1.0);
            if let Some(value) = self.quantity(&item.value, target, scale, what) {
                if unitless_radians {
                    self.deferred.unitless_angles.push((index, value.span));
                }
                self.deferred.init.push((index, item.velocity, value));
            }
        }
    }

    fn finish_structure(&mut self) {
        let origin = Span { start: 0, end: 0 };
        if self.model.coords.is_empty() && !self.coord_declared {
            self.error(
                Diagnostic::error("the model has no coordinate", origin)
                    .with_hint("declare one, e.g. `coord x m`"),
            );
        }
        if self.model.kinetic.is_empty() && !self.kinetic_failed {
            self.error(
                Diagnostic::error("the model has no kinetic term", origin)
                    .with_hint("add the kinetic energy, e.g. `kinetic 1/2*m*x'^2`"),
            );
        }
        if !self.model.kinetic.is_empty() && !self.kinetic_failed {
            let missing: Vec<(String, Span)> = self
                .model
                .coords
                .iter()
                .enumerate()
                .filter(|(i, _)| !self.kinetic_velocities.contains(i))
                .map(|(_, c)| (c.name.clone(), c.span))
                .collect();
            for (name, span) in missing {
                self.error(
                    Diagnostic::error(
                        format!("coordinate '{name}' has no inertia: its velocity {name}' appears in no kinetic term"),
                        span,
                    )
                    .with_hint(format!("add a kinetic term in {name}', e.g. `kinetic 1/2*m*{name}'^2`")),
                );
            }
        }
    }

    /// Lowers a statement's expression and checks its depth.
    fn lower_top(&mut self, expr: &ast::Expr, defining: Option<&ast::Name>) -> Option<Lowered> {
        let lowered = self.lower(expr, defining)?;
        if lowered.depth > MAX_EXPR_DEPTH {
            self.error(
                Diagnostic::error(
                    format!("this expression is nested more than {MAX_EXPR_DEPTH} deep"),
                    expr.span,
                )
                .with_hint("split it with `let`"),
            );
            return None;
        }
        Some(lowered)
    }

    fn leaf(&self, kind: ExprKind, span: Span, dim: Option<Dimension>, deps: Deps) -> Lowered {
        let exact = match &kind {
            ExprKind::Number(n) => n.exact,
            _ => None,
        };
        Lowered {
            expr: Expr { kind, span },
            dim,
            deps,
            exact,
            depth: 1,
        }
    }

    /// AST → model expression. Recursion follows the AST, whose depth the
    /// parser bounds by [`crate::syntax::MAX_AST_DEPTH`].
    fn lower(&mut self, expr: &ast::Expr, defining: Option<&ast::Name>) -> Option<Lowered> {
        let span = expr.span;
        match &expr.kind {
            ast::ExprKind::Number(literal) => match to_number(literal) {
                Some(number) => Some(self.leaf(
                    ExprKind::Number(number),
                    span,
                    Some(Dimension::NONE),
                    Deps::default(),
                )),
                None => {
                    self.error(not_finite(span));
                    None
                }
            },
            ast::ExprKind::Ident(name) => self.lower_ident(name, span, defining),
            ast::ExprKind::Primed(name) => self.lower_primed(name, span, defining),
            ast::ExprKind::Neg(operand) => {
                let inner = self.lower(operand, defining)?;
                Some(Lowered {
                    exact: inner
                        .exact
                        .and_then(|(n, d)| reduce(-i128::from(n), i128::from(d))),
                    depth: inner.depth + 1,
                    dim: inner.dim,
                    deps: inner.deps,
                    expr: Expr {
                        kind: ExprKind::Neg(Box::new(inner.expr)),
                        span,
                    },
                })
            }
            ast::ExprKind::Sum(first, rest) => {
                let mut chain = Chain::with_capacity(rest.len() + 1);
                let mut ok = true;
                let mut left_dim = None;
                match self.lower(first, defining) {
                    Some(l) => {
                        left_dim = l.dim;
                        chain.push(BinOp::Add, l);
                    }
                    None => ok = false,
                }
                for (op, term) in rest {
                    let Some(lowered) = self.lower(term, defining) else {
                        ok = false;
                        continue;
                    };
                    let op = match op {
                        ast::AddOp::Add => BinOp::Add,
                        ast::AddOp::Sub => BinOp::Sub,
                    };
                    if let (Some(left), Some(right)) = (left_dim, lowered.dim)
                        && left != right
                    {
                        let verb = if op == BinOp::Add { "add" } else { "subtract" };
                        self.error(
                            Diagnostic::error(
                                format!(
                                    "cannot {verb} {} and {}: both sides of '{}' must have the same dimension",
                                    describe(left),
                                    describe(right),
                                    if op == BinOp::Add { '+' } else { '-' }
                                ),
                                term.span,
                            )
                            .with_hint(format!(
                                "the left side is {}, the right side is {}",
                                describe(left),
                                describe(right)
                            )),
                        );
                        left_dim = None;
                    }
                    chain.push(op, lowered);
                }
                if !ok {
                    return None;
                }
                Some(chain.finish(span, left_dim))
            }
            ast::ExprKind::Product(first, rest) => {
                let mut chain = Chain::with_capacity(rest.len() + 1);
                let mut ok = true;
                let mut dim = Some(Dimension::NONE);
                match self.lower(first, defining) {
                    Some(l) => {
                        dim = l.dim;
                        chain.push(BinOp::Mul, l);
                    }
                    None => ok = false,
                }
                for (op, factor) in rest {
                    let Some(lowered) = self.lower(factor, defining) else {
                        ok = false;
                        continue;
                    };
                    let op = match op {
                        ast::MulOp::Mul => BinOp::Mul,
                        ast::MulOp::Div => BinOp::Div,
                    };
                    dim = match (dim, lowered.dim) {
                        (Some(a), Some(b)) => {
                            let next = if op == BinOp::Mul {
                                a.checked_mul(b)
                            } else {
                                a.checked_div(b)
                            };
                            if next.is_none() {
                                self.error(Diagnostic::error(
                                    "the dimension of this product is out of range",
                                    span,
                                ));
                                ok = false;
                            }
                            next
                        }
                        _ => None,
                    };
                    chain.push(op, lowered);
                }
                if !ok {
                    return None;
                }
                Some(chain.finish(span, dim))
            }
            ast::ExprKind::Pow(base, exponent) => {
                let base = self.lower(base, defining);
                let exponent = self.lower(exponent, defining);
                let (base, exponent) = (base?, exponent?);
                self.power(base, exponent, span)
            }
            ast::ExprKind::Call(name, arg) => {
                let func = function(&name.text);
                if func.is_none() {
                    let diagnostic = self.unknown_function(name);
                    self.error(diagnostic);
                }
                let arg = self.lower(arg, defining)?;
                self.call(func?, arg, span)
            }
        }
    }

    fn unknown_function(&self, name: &ast::Name) -> Diagnostic {
        if self.scope.contains_key(name.text.as_str()) {
            return Diagnostic::error(format!("'{}' is not a function", name.text), name.span)
                .with_hint("write '*' for a product: k*(x - y)");
        }
        let mut diagnostic =
            Diagnostic::error(format!("unknown function '{}'", name.text), name.span);
        if let Some(better) = suggest(&name.text, FUNCTIONS.iter().map(|(n, _)| *n)) {
            diagnostic = diagnostic.with_hint(format!("did you mean '{better}'?"));
        } else {
            diagnostic = diagnostic.with_hint(
                "the functions are sin cos tan asin acos atan sinh cosh tanh exp ln sqrt abs sign",
            );
        }
        diagnostic
    }

    fn lower_ident(
        &mut self,
        name: &str,
        span: Span,
        defining: Option<&ast::Name>,
    ) -> Option<Lowered> {
        match name {
            "t" => {
                let deps = Deps {
                    time: true,
                    ..Deps::default()
                };
                return Some(self.leaf(ExprKind::Time, span, Some(Dimension::TIME), deps));
            }
            "pi" => {
                return Some(self.leaf(ExprKind::Pi, span, Some(Dimension::NONE), Deps::default()));
            }
            _ => {}
        }
        match self.scope.get(name).copied() {
            Some(Symbol::Param(i)) => {
                let dim = self.param_dims.get(i).copied().flatten();
                Some(self.leaf(ExprKind::Param(i), span, dim, Deps::default()))
            }
            Some(Symbol::Let(i)) => {
                let (dim, deps) = match self.lets.get(i) {
                    Some(info) => (info.dim, info.deps.clone()),
                    None => (None, Deps::default()),
                };
                let mut deps = deps;
                if deps.velocity_span.is_some() {
                    deps.velocity_span = Some(span);
                }
                Some(self.leaf(ExprKind::Let(i), span, dim, deps))
            }
            Some(Symbol::Coord(i)) => {
                let dim = self.coord_dim(i);
                let mut deps = Deps::default();
                deps.coords.insert(i);
                Some(self.leaf(ExprKind::Coord(i), span, dim, deps))
            }
            None => {
                let diagnostic = self.unknown_name(name, span, defining);
                self.error(diagnostic);
                None
            }
        }
    }

    fn unknown_name(&self, name: &str, span: Span, defining: Option<&ast::Name>) -> Diagnostic {
        if defining.is_some_and(|d| d.text == name) {
            return Diagnostic::error(format!("'{name}' is used in its own definition"), span);
        }
        if function(name).is_some() {
            return Diagnostic::error(format!("'{name}' is a function"), span)
                .with_hint(format!("call it: {name}(...)"));
        }
        if KEYWORDS.contains(&name) {
            return Diagnostic::error(format!("'{name}' is a keyword, not a value"), span);
        }
        if let Some(declared) = self.declarations.get(name) {
            return Diagnostic::error(format!("'{name}' is used before its declaration"), span)
                .with_hint(format!(
                    "it is declared at {}; move that statement up",
                    self.at(*declared)
                ));
        }
        let mut diagnostic = Diagnostic::error(format!("unknown name '{name}'"), span);
        if let Some(hint) = self.dot_notation_hint(name) {
            return diagnostic.with_hint(hint);
        }
        let mut names: Vec<&str> = self.scope.keys().copied().collect();
        names.sort_unstable();
        names.extend(["t", "pi"]);
        if let Some(better) = suggest_name(name, names.iter().copied()) {
            diagnostic = diagnostic.with_hint(format!("did you mean '{better}'?"));
        }
        diagnostic
    }

    /// For `ẋ`, `ẍ`, `θ̇` naming a coordinate (in any spelling of its Greek
    /// letters): how vib writes a velocity, and that accelerations are not
    /// written.
    fn dot_notation_hint(&self, name: &str) -> Option<String> {
        let (base, dots) = diagnostics::dot_notation(name)?;
        let coords = self.model.coords.iter().map(|c| c.name.as_str());
        let coord = if coords.clone().any(|c| c == base) {
            base
        } else {
            diagnostics::same_name_in_greek_or_latin(&base, coords)?
        };
        Some(if dots == 1 {
            format!("a velocity is written with a prime: {coord}'")
        } else {
            format!(
                "only first derivatives are written: {coord}' is the velocity, and vib derives {coord}'' from the energies"
            )
        })
    }

    fn lower_primed(
        &mut self,
        name: &str,
        span: Span,
        defining: Option<&ast::Name>,
    ) -> Option<Lowered> {
        match self.scope.get(name).copied() {
            Some(Symbol::Coord(i)) => {
                let dim = self.coord_dim(i).map(|d| d / Dimension::TIME);
                let mut deps = Deps::default();
                deps.velocities.insert(i);
                deps.velocity_span = Some(span);
                Some(self.leaf(ExprKind::Velocity(i), span, dim, deps))
            }
            Some(Symbol::Let(i)) => {
                let info = self.lets.get(i)?;
                if info.deps.is_constant() {
                    self.error(
                        Diagnostic::error(
                            format!("'{name}' is a constant; it has no rate {name}'"),
                            span,
                        )
                        .with_hint("only coordinates and lets that depend on them have a rate"),
                    );
                    return None;
                }
                if !info.deps.velocities.is_empty() {
                    self.error(
                        Diagnostic::error(
                            format!("'{name}' depends on a velocity, so {name}' would need an acceleration"),
                            span,
                        )
                        .with_hint("write the rate only of lets of coordinates and t"),
                    );
                    return None;
                }
                let mut deps = info.deps.clone();
                let dim = info.dim.map(|d| d / Dimension::TIME);
                // The chain rule brings in the velocity of every coordinate the let uses.
                deps.velocities.union_with(&deps.coords);
                if !deps.velocities.is_empty() {
                    deps.velocity_span = Some(span);
                }
                Some(self.leaf(ExprKind::LetRate(i), span, dim, deps))
            }
            Some(Symbol::Param(_)) => {
                self.error(
                    Diagnostic::error(
                        format!("'{name}' is a parameter; it has no rate {name}'"),
                        span,
                    )
                    .with_hint("only coordinates and lets that depend on them have a rate"),
                );
                None
            }
            None => {
                if name == "t" || name == "pi" {
                    self.error(Diagnostic::error(
                        format!("'{name}' has no rate {name}'"),
                        span,
                    ));
                    return None;
                }
                let diagnostic = self.unknown_name(name, span, defining);
                self.error(diagnostic);
                None
            }
        }
    }

    fn power(&mut self, base: Lowered, exponent: Lowered, span: Span) -> Option<Lowered> {
        if !exponent.deps.is_constant() {
            self.error(
                Diagnostic::error("an exponent must be a constant", exponent.expr.span)
                    .with_hint("it may not depend on a coordinate, a velocity or t"),
            );
            return None;
        }
        if let Some(dim) = exponent.dim
            && !dim.is_dimensionless()
        {
            self.error(Diagnostic::error(
                format!(
                    "an exponent must be dimensionless but this is {}",
                    describe(dim)
                ),
                exponent.expr.span,
            ));
            return None;
        }
        let dim = match base.dim {
            Some(d) if d.is_dimensionless() => Some(d),
            Some(d) => match exponent.exact {
                None => {
                    self.error(
                        Diagnostic::error(
                            format!(
                                "the exponent of a dimensioned base ({}) must be a number",
                                describe(d)
                            ),
                            exponent.expr.span,
                        )
                        .with_hint("write a number or a fraction such as 2 or 1/2"),
                    );
                    return None;
                }
                Some((num, den)) => {
                    let result = d.checked_pow_ratio(num, den);
                    if result.is_none() {
                        self.error(
                            Diagnostic::error(
                                format!(
                                    "{} to the power {} has a fractional dimension",
                                    describe(d),
                                    ratio_text(num, den)
                                ),
                                span,
                            )
                            .with_hint(format!("the base is {}", describe_long(d))),
                        );
                        return None;
                    }
                    result
                }
            },
            None => None,
        };
        let exact = match (base.exact, exponent.exact) {
            (Some(a), Some(b)) => exact_binary(BinOp::Pow, a, b),
            _ => None,
        };
        let mut deps = base.deps;
        deps.merge(&exponent.deps);
        Some(Lowered {
            depth: base.depth.max(exponent.depth) + 1,
            expr: Expr {
                kind: ExprKind::Binary(BinOp::Pow, Box::new(base.expr), Box::new(exponent.expr)),
                span,
            },
            dim,
            deps,
            exact,
        })
    }

    fn call(&mut self, func: Func, arg: Lowered, span: Span) -> Option<Lowered> {
        let name = FUNCTIONS
            .iter()
            .find(|(_, f)| *f == func)
            .map_or("?", |(n, _)| *n);
        let dim = match (func, arg.dim) {
            (_, None) => None,
            (Func::Abs, Some(d)) => Some(d),
            (Func::Sign, Some(_)) => Some(Dimension::NONE),
            (Func::Sqrt, Some(d)) => match d.sqrt() {
                Some(half) => Some(half),
                None => {
                    self.error(
                        Diagnostic::error(
                            format!(
                                "the square root of {} has a fractional dimension",
                                describe(d)
                            ),
                            arg.expr.span,
                        )
                        .with_hint(format!("the argument is {}", describe_long(d))),
                    );
                    return None;
                }
            },
            (_, Some(d)) if d.is_dimensionless() => Some(d),
            (_, Some(d)) => {
                self.error(
                    Diagnostic::error(
                        format!(
                            "the argument of {name} must be dimensionless but this is {}",
                            describe(d)
                        ),
                        arg.expr.span,
                    )
                    .with_hint(format!("the argument is {}", describe_long(d))),
                );
                return None;
            }
        };
        Some(Lowered {
            depth: arg.depth + 1,
            expr: Expr {
                kind: ExprKind::Call(func, Box::new(arg.expr)),
                span,
            },
            dim,
            deps: arg.deps,
            exact: None,
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EnergyKind {
    Kinetic,
    Potential,
    Dissipation,
}

fn energy_hint(kind: EnergyKind, dim: Dimension) -> Option<String> {
    let expected = match kind {
        EnergyKind::Dissipation => Dimension::POWER,
        _ => Dimension::ENERGY,
    };
    let missing = expected / dim;
    if missing.is_dimensionless() {
        return None;
    }
    Some(format!(
        "it is missing a factor of {} (check the units of the parameters)",
        describe(missing)
    ))
}

fn not_finite(span: Span) -> Diagnostic {
    Diagnostic::error("this number does not fit a finite 64-bit float", span)
        .with_hint("the largest is about 1.8e308")
}

fn placeholder(span: Span) -> Expr {
    Expr {
        kind: ExprKind::Number(Number {
            value: 0.0,
            exact: Some((0, 1)),
        }),
        span,
    }
}

/// One operand of a chain: the operator before it (ignored for the first),
/// the expression, its exact value, its depth.
type ChainItem = Option<(BinOp, Expr, Option<Ratio>, usize)>;

/// The operands of a sum or product as they are lowered, with what they
/// depend on merged on the way (no second pass over the operands).
struct Chain {
    items: Vec<ChainItem>,
    deps: Deps,
}

impl Chain {
    fn with_capacity(capacity: usize) -> Chain {
        Chain {
            items: Vec::with_capacity(capacity),
            deps: Deps::default(),
        }
    }

    /// Appends an operand; `op` is ignored for the first.
    fn push(&mut self, op: BinOp, operand: Lowered) {
        self.deps.merge(&operand.deps);
        self.items
            .push(Some((op, operand.expr, operand.exact, operand.depth)));
    }

    /// Joins the operands into a binary tree: left-associative when short,
    /// balanced (same value) when long, so the tree stays shallow.
    fn finish(mut self, span: Span, dim: Option<Dimension>) -> Lowered {
        let (mut expr, exact, depth) = build_chain(&mut self.items, false);
        expr.span = span;
        Lowered {
            expr,
            dim,
            deps: self.deps,
            exact,
            depth,
        }
    }
}

/// Left-associative when short, balanced when long:
/// `a ∘ b ∘ c ∘ d = (a ∘ b) ∘c (c ∘' d)`, where inside the right half the
/// operators flip when the joining one is `-` or `/` (`flipped` carries that
/// down). Recursion depth is the log of the chain's length.
fn build_chain(items: &mut [ChainItem], flipped: bool) -> (Expr, Option<Ratio>, usize) {
    let effective = |op: BinOp| if flipped { flip(op) } else { op };
    if items.len() <= BALANCE_ABOVE {
        let mut iter = items.iter_mut().filter_map(Option::take);
        let Some((_, mut expr, mut exact, mut depth)) = iter.next() else {
            return (placeholder(Span::default()), None, 1);
        };
        for (op, item, item_exact, item_depth) in iter {
            let op = effective(op);
            exact = match (exact, item_exact) {
                (Some(a), Some(b)) => exact_binary(op, a, b),
                _ => None,
            };
            depth = depth.max(item_depth) + 1;
            let span = join(expr.span, item.span);
            expr = Expr {
                kind: ExprKind::Binary(op, Box::new(expr), Box::new(item)),
                span,
            };
        }
        return (expr, exact, depth);
    }
    let middle = items.len() / 2;
    let join_op = match items.get(middle) {
        Some(Some((op, ..))) => effective(*op),
        _ => BinOp::Add,
    };
    let inverse = matches!(join_op, BinOp::Sub | BinOp::Div);
    let (left_items, right_items) = items.split_at_mut(middle);
    let (left_expr, left_exact, left_depth) = build_chain(left_items, flipped);
    let (right_expr, right_exact, right_depth) = build_chain(right_items, flipped != inverse);
    let exact = match (left_exact, right_exact) {
        (Some(a), Some(b)) => exact_binary(join_op, a, b),
        _ => None,
    };
    let span = join(left_expr.span, right_expr.span);
    (
        Expr {
            kind: ExprKind::Binary(join_op, Box::new(left_expr), Box::new(right_expr)),
            span,
        },
        exact,
        left_depth.max(right_depth) + 1,
    )
}

fn flip(op: BinOp) -> BinOp {
    match op {
        BinOp::Add => BinOp::Sub,
        BinOp::Sub => BinOp::Add,
        BinOp::Mul => BinOp::Div,
        BinOp::Div => BinOp::Mul,
        BinOp::Pow => BinOp::Pow,
    }
}

/// Computes the deferred values (constant lets, ranges, initial state) from
/// the final parameters.
pub(crate) fn finalize(model: &mut Model, deferred: &Deferred) -> Result<(), Vec<Diagnostic>> {
    let mut errors = Vec::new();
    for i in 0..model.lets.len() {
        let Some(item) = model.lets.get(i) else {
            continue;
        };
        if !item.constant {
            continue;
        }
        let value = eval_constant(model, &item.expr);
        if value.is_none() {
            errors.push(
                Diagnostic::error(
                    format!("'{}' does not evaluate to a finite number", item.name),
                    item.span,
                )
                .with_hint("check for a division by zero or a root of a negative number"),
            );
        }
        if let Some(slot) = model.lets.get_mut(i) {
            slot.value = value;
        }
    }
    let evaluate = |model: &Model, value: &DeferredValue, errors: &mut Vec<Diagnostic>| {
        let result = eval_constant(model, &value.expr).map(|v| v * value.scale);
        match result.filter(|v| v.is_finite()) {
            Some(v) => Some(v),
            None => {
                errors.push(Diagnostic::error(
                    "this value does not evaluate to a finite number",
                    value.span,
                ));
                None
            }
        }
    };
    for (coord, lo, hi) in &deferred.ranges {
        let lo_value = evaluate(model, lo, &mut errors);
        let hi_value = evaluate(model, hi, &mut errors);
        if let (Some(l), Some(h)) = (lo_value, hi_value) {
            if l < h {
                if let Some(c) = model.coords.get_mut(*coord) {
                    c.range = (l, h);
                }
            } else {
                errors.push(
                    Diagnostic::error(
                        "the range's lower bound must be below its upper bound",
                        join(lo.span, hi.span),
                    )
                    .with_hint(format!("the range is [{l}, {h}] in SI")),
                );
            }
        }
    }
    if model.init.is_some() {
        let mut init = vec![Initial::default(); model.coords.len()];
        for (coord, velocity, value) in &deferred.init {
            if let Some(v) = evaluate(model, value, &mut errors)
                && let Some(slot) = init.get_mut(*coord)
            {
                if *velocity {
                    slot.velocity = v;
                } else {
                    slot.position = v;
                }
            }
        }
        for (coord, span) in &deferred.unitless_angles {
            let (Some(c), Some(start)) = (model.coords.get(*coord), init.get(*coord)) else {
                continue;
            };
            if start.position.abs() > std::f64::consts::TAU {
                model.warnings.push(
                    Diagnostic::warning(
                        format!(
                            "the initial angle of '{}' has no unit, so it is {} rad: more than a full turn",
                            c.name, start.position
                        ),
                        *span,
                    )
                    .with_hint(format!(
                        "if you meant degrees, write `{} deg`",
                        start.position
                    )),
                );
            }
        }
        model.init = Some(init);
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}
