//! One method per statement kind: declarations, energies, forces, initial
//! values, and the checks on the model's structure once all are read.

use super::deps::Deps;
use super::finalize::DeferredValue;
use super::literal::{not_finite, to_number};
use super::{Checker, LetInfo, Symbol, placeholder};
use crate::model::problem::{CheckProblem, Energy, QuantityRole};
use crate::model::types::*;
use crate::rational::Ratio;
use crate::syntax::ast;
use crate::units::{Dimension, Unit, describe};

impl<'a> Checker<'a> {
    pub(super) fn statement(&mut self, statement: &ast::Statement<'a>) {
        match &statement.kind {
            ast::StatementKind::Model { title } => {
                if let Some(first) = self.title_span {
                    self.error(CheckProblem::SecondTitle {
                        span: statement.span,
                        first,
                    });
                } else {
                    self.title_span = Some(statement.span);
                    self.model.title = Some(title.to_string());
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
            ast::StatementKind::Kinetic(expr) => self.energy_term(expr, Energy::Kinetic),
            ast::StatementKind::Potential(expr) => self.energy_term(expr, Energy::Potential),
            ast::StatementKind::Dissipation(expr) => self.energy_term(expr, Energy::Dissipation),
            ast::StatementKind::Force { coord, expr } => self.force(coord, expr),
            ast::StatementKind::Init(items) => self.init(items),
            ast::StatementKind::Constraint { name, lhs, rhs } => self.constraint(name, lhs, rhs),
        }
    }

    pub(super) fn resolve_unit(&mut self, unit: &ast::Unit) -> Option<Unit> {
        match super::unit::resolve(unit) {
            Ok(resolved) => Some(resolved),
            Err(errors) => {
                self.errors.extend(errors);
                None
            }
        }
    }

    pub(super) fn param(
        &mut self,
        name: &ast::Name<'a>,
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
            None => Some(Unit::NONE),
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
            name: name.text.to_string(),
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
        self.scope.insert(name.text, Symbol::Param(index));
    }

    pub(super) fn let_statement(&mut self, name: &ast::Name<'a>, expr: &ast::Expr) {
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
            name: name.text.to_string(),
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
        self.scope.insert(name.text, Symbol::Let(index));
    }

    pub(super) fn coord(
        &mut self,
        name: &ast::Name<'a>,
        unit: Option<&ast::Unit>,
        range: Option<&(ast::Quantity, ast::Quantity)>,
    ) {
        self.coord_declared = true;
        let usable = self.declare(name);
        let resolved = match unit {
            Some(unit) => self.resolve_unit(unit),
            None => Some(Unit::NONE),
        };
        let dim_known = resolved.is_some();
        let resolved = resolved.unwrap_or(Unit::NONE);
        let index = self.model.coords.len();
        let default_range = if resolved.angle {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else {
            (-10.0, 10.0)
        };
        if let Some((lo, hi)) = range {
            let role = QuantityRole::RangeBound;
            let lo = self.quantity(lo, resolved.dimension, resolved.scale, role);
            let hi = self.quantity(hi, resolved.dimension, resolved.scale, role);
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
            name: name.text.to_string(),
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
        self.scope.insert(name.text, Symbol::Coord(index));
    }

    /// A constant quantity meant to have dimension `target`. Without a unit,
    /// a dimensionless expression is in the default unit (`default_scale`).
    pub(super) fn quantity(
        &mut self,
        quantity: &ast::Quantity,
        target: Dimension,
        default_scale: f64,
        role: QuantityRole,
    ) -> Option<DeferredValue> {
        let lowered = self.lower_top(&quantity.expr, None)?;
        if !lowered.deps.is_constant() {
            self.error(CheckProblem::NotConstant {
                role,
                span: quantity.expr.span,
            });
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
            self.error(CheckProblem::QuantityDimension {
                role,
                expected: target,
                found: dimension,
                span: quantity.span,
            });
            return None;
        }
        Some(DeferredValue {
            expr: lowered.expr,
            scale,
            span: quantity.span,
        })
    }

    pub(super) fn energy_term(&mut self, expr: &ast::Expr, kind: Energy) {
        let first_error = self.errors.len();
        let Some(lowered) = self.lower_top(expr, None) else {
            if kind == Energy::Kinetic {
                self.kinetic_failed = true;
            }
            return;
        };
        if kind == Energy::Potential
            && let Some(span) = lowered.deps.velocity_span
        {
            // The root mistake: said first, and the unit complaint that
            // follows from it (a power, not an energy) is left out.
            self.errors.insert(
                first_error,
                CheckProblem::PotentialVelocity {
                    span,
                    power: lowered.dim == Some(Dimension::POWER),
                },
            );
            self.model.potential.push(Term { expr: lowered.expr });
            return;
        }
        if let Some(dim) = lowered.dim
            && dim != kind.dimension()
            && self.dimensional
        {
            self.error(CheckProblem::EnergyDimension {
                energy: kind,
                found: dim,
                span: expr.span,
            });
        }
        let term = Term { expr: lowered.expr };
        match kind {
            Energy::Kinetic => {
                self.kinetic_velocities
                    .extend(lowered.deps.velocities.iter());
                self.model.kinetic.push(term);
            }
            Energy::Potential => self.model.potential.push(term),
            Energy::Dissipation => self.model.dissipation.push(term),
        }
    }

    pub(super) fn force(&mut self, coord: &ast::Name, expr: &ast::Expr) {
        let target = match self.scope.get(coord.text) {
            Some(Symbol::Coord(i)) => Some(*i),
            Some(_) => {
                self.error(CheckProblem::ForceOnNonCoordinate {
                    name: coord.text.to_string(),
                    span: coord.span,
                });
                None
            }
            None => {
                let problem = self.unknown_coordinate(coord);
                self.error(problem);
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
            self.error(CheckProblem::ForceDimension {
                coord: coord.text.to_string(),
                coord_dimension: coord_dim,
                found: dim,
                span: expr.span,
            });
        }
        self.model.forces.push(Force {
            coord: index,
            expr: lowered.expr,
        });
    }

    pub(super) fn init(&mut self, items: &[ast::InitItem]) {
        if self.model.init.is_none() {
            self.model.init = Some(Vec::new());
        }
        for item in items {
            let index = match self.scope.get(item.name.text) {
                Some(Symbol::Coord(i)) => Some(*i),
                Some(_) => {
                    self.error(CheckProblem::InitOfNonCoordinate {
                        name: item.name.text.to_string(),
                        span: item.name.span,
                    });
                    None
                }
                None => {
                    let problem = self.unknown_coordinate(&item.name);
                    self.error(problem);
                    None
                }
            };
            let Some(index) = index else {
                // Still check the value for errors of its own.
                let _ = self.lower_top(&item.value.expr, None);
                continue;
            };
            if let Some(first) = self.init_seen.get(&(index, item.velocity)).copied() {
                self.error(CheckProblem::InitialGivenTwice {
                    name: item.name.text.to_string(),
                    velocity: item.velocity,
                    span: item.name.span,
                    first,
                });
                continue;
            }
            self.init_seen
                .insert((index, item.velocity), item.name.span);
            let (dim, scale) = match (self.model.coords.get(index), self.coord_scales.get(index)) {
                (Some(c), Some(s)) => (c.dimension, *s),
                _ => (Dimension::NONE, 1.0),
            };
            let (target, what) = if item.velocity {
                (dim / Dimension::TIME, QuantityRole::InitialVelocity)
            } else {
                (dim, QuantityRole::InitialPosition)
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

    /// `constraint NAME: LHS = RHS` (spec §1, §3.8): positions, parameters
    /// and `t` only, both sides of one dimension; Φ = LHS − RHS.
    pub(super) fn constraint(&mut self, name: &ast::Name<'a>, lhs: &ast::Expr, rhs: &ast::Expr) {
        let usable = self.declare(name);
        let left = self.lower_top(lhs, None);
        let right = self.lower_top(rhs, None);
        let (Some(left), Some(right)) = (left, right) else {
            return;
        };
        let mut failed = false;
        for side in [&left, &right] {
            if let Some(span) = side.deps.velocity_span {
                self.error(CheckProblem::ConstraintVelocity {
                    name: name.text.to_string(),
                    span,
                });
                failed = true;
            }
        }
        // `LHS = 0` is the usual way to write a constraint: an exact zero
        // takes the other side's dimension.
        let zero = |side: &super::Lowered| side.exact.is_some_and(|v| v == Ratio::ZERO);
        if let (Some(l), Some(r)) = (left.dim, right.dim)
            && l != r
            && !zero(&left)
            && !zero(&right)
            && self.dimensional
        {
            self.error(CheckProblem::ConstraintDimension {
                name: name.text.to_string(),
                left: l,
                right: r,
                span: rhs.span,
            });
            failed = true;
        }
        if left.deps.coords.is_empty() && right.deps.coords.is_empty() && !failed {
            self.error(CheckProblem::ConstraintWithoutCoordinate {
                name: name.text.to_string(),
                span: name.span,
            });
            failed = true;
        }
        if failed || !usable {
            return;
        }
        let span = Span {
            start: lhs.span.start,
            end: rhs.span.end,
        };
        let dimension = if zero(&left) { right.dim } else { left.dim }
            .or(left.dim)
            .or(right.dim)
            .unwrap_or(Dimension::NONE);
        self.model.constraints.push(Constraint {
            name: name.text.to_string(),
            expr: Expr {
                kind: ExprKind::Binary(BinOp::Sub, Box::new(left.expr), Box::new(right.expr)),
                span,
            },
            dimension,
            span: name.span,
        });
        self.scope.insert(name.text, Symbol::Constraint);
    }

    pub(super) fn finish_structure(&mut self) {
        let (n, m) = (self.model.coords.len(), self.model.constraints.len());
        if m > 0 && m >= n {
            self.error(CheckProblem::NoDegreeOfFreedom {
                constraints: m,
                coordinates: n,
                span: self
                    .model
                    .constraints
                    .last()
                    .map_or(Span::default(), |c| c.span),
            });
        }
        if self.model.coords.is_empty() && !self.coord_declared {
            self.error(CheckProblem::NoCoordinate);
        }
        if self.model.kinetic.is_empty() && !self.kinetic_failed {
            self.error(CheckProblem::NoKinetic);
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
                self.error(CheckProblem::NoInertia { name, span });
            }
        }
    }
}
