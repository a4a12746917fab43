//! The text of a constrained model's analysis (spec §3.8): its constraints
//! and degrees of freedom under the equations, and at each equilibrium the
//! multipliers (with their units) and the constraint force on each
//! coordinate (in its force unit).

use std::fmt::Write as _;

use crate::analysis::Equilibrium;
use crate::analysis::constrained::ConstraintSummary;
use crate::format::format_number;
use crate::model::Model;

/// ` unit`, or nothing for a dimensionless value.
fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// The constraints and the degrees of freedom, under the equations.
pub fn constraints_text(out: &mut String, summary: &ConstraintSummary, model: &Model) {
    let _ = writeln!(out, "  constraints:");
    for (c, text) in model.constraints.iter().zip(&summary.equations) {
        let _ = writeln!(
            out,
            "    {}: {text}   (multiplier {})",
            c.name,
            c.multiplier()
        );
    }
    let n = model.coords.len();
    let _ = writeln!(
        out,
        "  {n} coordinates, {} constraint{}: {} degree{} of freedom",
        summary.constraints.len(),
        if summary.constraints.len() == 1 {
            ""
        } else {
            "s"
        },
        summary.degrees_of_freedom,
        if summary.degrees_of_freedom == 1 {
            ""
        } else {
            "s"
        }
    );
}

/// The force unit of a coordinate: energy over its dimension.
fn force_unit(model: &Model, index: usize) -> String {
    let Some(c) = model.coords.get(index) else {
        return String::new();
    };
    if c.angle || c.dimension.is_dimensionless() {
        if c.angle {
            "N*m".to_string()
        } else {
            String::new()
        }
    } else {
        crate::units::describe(crate::units::Dimension::ENERGY / c.dimension)
    }
}

/// The multipliers and constraint forces at an equilibrium.
pub fn equilibrium_text(
    out: &mut String,
    summary: &ConstraintSummary,
    model: &Model,
    e: &Equilibrium,
) {
    let Some(data) = &e.constraint_data else {
        return;
    };
    let _ = writeln!(
        out,
        "  (K includes Σ λ ∇²Φ; modes of the {} degree{} of freedom on the constraints)",
        summary.degrees_of_freedom,
        if summary.degrees_of_freedom == 1 {
            ""
        } else {
            "s"
        }
    );
    for (k, (name, lambda)) in data.multipliers.iter().enumerate() {
        let unit = summary.multiplier_units.get(k).map_or("", String::as_str);
        let forces = data
            .constraint_forces
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, per)| {
                per.iter()
                    .enumerate()
                    .map(|(i, (coord, f))| {
                        format!(
                            "{coord}: {}{}",
                            format_number(*f),
                            unit_suffix(&force_unit(model, i))
                        )
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "  λ_{name} = {}{}; constraint force on {forces}",
            format_number(*lambda),
            unit_suffix(unit)
        );
    }
}
