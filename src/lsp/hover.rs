//! Hover: what the name under the cursor is (spec §4.2). A parameter: its
//! unit, dimension and value in the declared unit and in SI; a derived
//! constant: its expression and value; a coordinate: its unit and range;
//! a velocity; a function; `t` and `pi`; a unit: its SI factor and
//! dimension.

use lsp_types::{Hover, HoverContents, MarkupContent, MarkupKind};

use super::Analysis;
use super::index::{Declares, Occurrence, Role};
use crate::format::format_number;
use crate::function::Func;
use crate::syntax::ast::StatementKind;
use crate::units::{self, Dimension, describe};

/// The hover at a byte offset.
pub(super) fn hover(analysis: &Analysis, offset: usize) -> Option<Hover> {
    let occurrence = analysis.index.at(offset)?;
    let mut text = match occurrence.role {
        Role::Unit => unit_text(analysis, occurrence),
        Role::Function => function_text(occurrence.text),
        Role::Builtin => builtin_text(occurrence.text),
        Role::Declaration(_) | Role::Use | Role::Velocity => {
            match analysis.index.declaration_of(occurrence) {
                Some(declaration) => {
                    let mut text = declared_text(analysis, occurrence, declaration);
                    if analysis.statement_has_errors(declaration.statement) {
                        text.push_str(
                            "\n\n*Its statement has errors: what is shown may be incomplete.*",
                        );
                    }
                    text
                }
                None => format!("`{}` is not declared", occurrence.text),
            }
        }
    };
    if text.is_empty() {
        text = format!("`{}`", occurrence.text);
    }
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value: text,
        }),
        range: Some(analysis.lines.range(occurrence.span)),
    })
}

/// A value with its unit, as code (`` `0.0492 kg` ``, `` `2` ``): units
/// hold `*`, which Markdown would read as emphasis.
fn with_unit(value: f64, unit: &str) -> String {
    if unit.is_empty() {
        format!("`{}`", format_number(value))
    } else {
        format!("`{} {unit}`", format_number(value))
    }
}

/// A dimension as code: its SI name and, where that is a name, its base
/// units (`` `N/m` = `kg*s^-2` ``).
fn dimension_text(dimension: Dimension) -> String {
    let name = describe(dimension);
    let base = dimension.to_string();
    if dimension.is_dimensionless() || name == base {
        format!("`{name}`")
    } else {
        format!("`{name}` = `{base}`")
    }
}

/// The SI unit of a dimension, empty for a pure number.
fn si_unit(dimension: Dimension) -> String {
    if dimension.is_dimensionless() {
        String::new()
    } else {
        describe(dimension)
    }
}

fn declared_text(analysis: &Analysis, occurrence: &Occurrence, declaration: &Occurrence) -> String {
    let model = &analysis.partial.model;
    let statement = analysis.partial.file.statements.get(declaration.statement);
    let name = declaration.text;
    let Role::Declaration(declares) = declaration.role else {
        return String::new();
    };
    let velocity = occurrence.role == Role::Velocity;
    match declares {
        Declares::Param => {
            let Some(param) = model.params.iter().find(|p| p.span == declaration.span) else {
                return format!("**{name}** — parameter");
            };
            let literal = match statement.map(|s| &s.kind) {
                Some(StatementKind::Param { number_span, .. }) => analysis.text(*number_span),
                _ => "",
            };
            let declared = if param.unit.is_empty() {
                format!("`{literal}`")
            } else {
                format!("`{literal} {}`", param.unit)
            };
            let si = with_unit(param.value, &si_unit(param.dimension));
            let unit = if param.unit.is_empty() {
                "none".to_string()
            } else {
                format!("`{}`", param.unit)
            };
            format!(
                "**{name}** — parameter\n\n- value: {declared} = {si} in SI\n- unit: {unit}\n- dimension: {}",
                dimension_text(param.dimension)
            )
        }
        Declares::Let => {
            let Some(item) = model.lets.iter().find(|l| l.span == declaration.span) else {
                return format!("**{name}** — let");
            };
            let expression = match statement.map(|s| &s.kind) {
                Some(StatementKind::Let { expr, .. }) => analysis.text(expr.span),
                _ => "",
            };
            let dimension = if velocity {
                item.dimension / Dimension::TIME
            } else {
                item.dimension
            };
            if velocity {
                return format!(
                    "**{name}'** — rate of `{name}` (its time derivative by the chain rule)\n\n- {name} = `{expression}`\n- dimension: {}",
                    dimension_text(dimension)
                );
            }
            if item.constant {
                let value = item
                    .value
                    .map_or_else(|| "not computed".to_string(), |v| with_unit(v, &item.unit));
                format!(
                    "**{name}** — derived constant\n\n- = `{expression}`\n- value: {value} in SI\n- dimension: {}",
                    dimension_text(dimension)
                )
            } else {
                format!(
                    "**{name}** — let, substituted where it is used (it depends on the coordinates, velocities or t)\n\n- = `{expression}`\n- dimension: {}",
                    dimension_text(dimension)
                )
            }
        }
        Declares::Constraint => {
            let Some(c) = model
                .constraints
                .iter()
                .find(|c| c.span == declaration.span)
            else {
                return format!("**{name}** — constraint");
            };
            let multiplier = crate::units::Dimension::ENERGY / c.dimension;
            format!(
                "**{name}** — constraint, held by the multiplier `λ_{name}`\n\n- Φ dimension: {}\n- λ dimension: {}",
                dimension_text(c.dimension),
                dimension_text(multiplier)
            )
        }
        Declares::Coord => {
            let Some(coord) = model.coords.iter().find(|c| c.span == declaration.span) else {
                return format!("**{name}** — coordinate");
            };
            let unit = if coord.unit.is_empty() {
                "none".to_string()
            } else {
                format!("`{}`", coord.unit)
            };
            if velocity {
                let rate = match coord.unit.as_str() {
                    "" => "1/s".to_string(),
                    u if u.contains(['*', '/']) => format!("({u})/s"),
                    u => format!("{u}/s"),
                };
                return format!(
                    "**{name}'** — velocity of coordinate `{name}`\n\n- unit: `{rate}`\n- dimension: {}",
                    dimension_text(coord.dimension / Dimension::TIME)
                );
            }
            let written = matches!(
                statement.map(|s| &s.kind),
                Some(StatementKind::Coord { range: Some(_), .. })
            );
            let scale = if coord.unit_scale != 0.0 {
                coord.unit_scale
            } else {
                1.0
            };
            let (lo, hi) = coord.range;
            let declared_unit = if coord.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", coord.unit)
            };
            let mut range = format!(
                "`[{}, {}]{declared_unit}`",
                format_number(lo / scale),
                format_number(hi / scale)
            );
            if (scale - 1.0).abs() > 0.0 || coord.unit != coord.si_unit {
                let si = if coord.si_unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", coord.si_unit)
                };
                range.push_str(&format!(
                    " = `[{}, {}]{si}` in SI",
                    format_number(lo),
                    format_number(hi)
                ));
            }
            if !written {
                range.push_str(" (the default)");
            }
            format!(
                "**{name}** — coordinate\n\n- unit: {unit}\n- range of the equilibrium search: {range}\n- dimension: {}",
                dimension_text(coord.dimension)
            )
        }
    }
}

fn unit_text(analysis: &Analysis, occurrence: &Occurrence) -> String {
    let name = occurrence.text;
    let mut text = match units::lookup(name) {
        Some(unit) => {
            let si = si_unit(unit.dimension);
            let si = if unit.angle { "rad".to_string() } else { si };
            format!(
                "**{name}** — unit\n\n- `1 {name}` = {}\n- dimension: {}",
                with_unit(unit.scale, &si),
                dimension_text(unit.dimension)
            )
        }
        None => format!("`{name}` is not a unit of vib"),
    };
    if let Some(span) = analysis.index.unit_at(occurrence.span.start) {
        let whole = analysis.text(span);
        if whole != name
            && let Ok(unit) = crate::model::resolve_unit_text(whole)
        {
            text.push_str(&format!(
                "\n- `1 {whole}` = {}",
                with_unit(unit.scale, &si_unit(unit.dimension))
            ));
        }
    }
    text
}

fn function_text(name: &str) -> String {
    let argument = match Func::from_name(name) {
        None => return format!("`{name}` is not a function of vib"),
        Some(Func::Sqrt) => "any argument; halves each exponent of its dimension",
        Some(func) if func.name() == "abs" => "any argument; keeps its dimension",
        Some(func) if func.name() == "sign" => {
            "any argument; dimensionless. `sign` of a velocity in a force is Coulomb friction"
        }
        Some(_) => "a dimensionless argument; dimensionless",
    };
    format!("**{name}** — function\n\n- {argument}")
}

fn builtin_text(name: &str) -> String {
    match name {
        "t" => "**t** — time, in s".to_string(),
        _ => format!("**pi** — π = {}", std::f64::consts::PI),
    }
}
