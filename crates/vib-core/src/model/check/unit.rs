//! Written units (`N*s/m`, `kg*m^2`) resolved to SI: each name is looked up
//! in the unit table ([`crate::units::lookup`]); errors are located at the
//! offending name, with the table's hint for an unknown one.

use crate::model::problem::CheckProblem;
use crate::syntax::ast;
use crate::units::{self, Unit};

/// Resolves a parsed unit; errors are located at the offending name.
pub fn resolve(unit: &ast::Unit) -> Result<Unit, Vec<CheckProblem>> {
    let mut resolved = Unit::NONE;
    let mut errors = Vec::new();
    let single_angle = unit.factors.len() == 1;
    let mut angle = false;
    for factor in &unit.factors {
        let Some(info) = units::lookup(factor.name) else {
            errors.push(CheckProblem::UnknownUnit {
                name: factor.name.to_string(),
                span: factor.span,
            });
            continue;
        };
        let Some(power) = i32::try_from(factor.power).ok().filter(|p| p.abs() <= 12) else {
            errors.push(CheckProblem::UnitPowerTooLarge { span: factor.span });
            continue;
        };
        let power = if factor.divide { -power } else { power };
        angle = single_angle && info.angle && power == 1;
        resolved = resolved.times(info.powi(power));
    }
    if errors.is_empty() {
        Ok(Unit { angle, ..resolved })
    } else {
        Err(errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::parse_unit;
    use crate::units::Dimension;

    fn si(text: &str) -> (f64, Dimension) {
        let unit = parse_unit(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        let resolved = resolve(&unit).unwrap_or_else(|e| panic!("{text}: {e:?}"));
        (resolved.scale, resolved.dimension)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
    }

    #[test]
    fn grams_and_lengths_convert_to_si() {
        let (scale, dim) = si("g");
        assert!(close(49.2 * scale, 0.0492));
        assert_eq!(dim, Dimension::MASS);
        let (scale, dim) = si("cm");
        assert!(close(0.5 * scale, 0.005));
        assert_eq!(dim, Dimension::LENGTH);
        assert!(close(si("mm").0 * 10.0, 0.01));
        assert!(close(si("km").0, 1000.0));
        assert!(close(si("µm").0, 1e-6));
        assert!(close(si("mg").0, 1e-6));
    }

    #[test]
    fn derived_units_have_their_dimensions() {
        assert_eq!(si("N/m").1, Dimension::new(0, 1, -2));
        assert_eq!(si("N*s/m").1, Dimension::new(0, 1, -1));
        assert_eq!(si("kg*m^2").1, Dimension::new(2, 1, 0));
        assert_eq!(si("m/s^2").1, Dimension::new(1, 0, -2));
        assert_eq!(si("1/s").1, Dimension::new(0, 0, -1));
        assert_eq!(si("m^4").1, Dimension::new(4, 0, 0));
        let (scale, dim) = si("GPa");
        assert!(close(80.0 * scale, 80e9));
        assert_eq!(dim, Dimension::new(-1, 1, -2));
        let (scale, dim) = si("Hz");
        assert!(close(20.0 * scale, 20.0));
        assert_eq!(dim, Dimension::new(0, 0, -1));
        assert!(close(si("kN").0, 1e3));
        assert!(close(si("MPa").0, 1e6));
        assert!(close(si("kHz").0, 1e3));
        assert!(close(si("ms").0, 1e-3));
    }

    #[test]
    fn degrees_are_dimensionless_radians() {
        let (scale, dim) = si("deg");
        assert!(close(30.0 * scale, std::f64::consts::PI / 6.0));
        assert!(dim.is_dimensionless());
        assert!(si("rad").1.is_dimensionless());
    }
}
