//! Parameter overrides `NAME=VALUE[UNIT]` (the CLI's `--set`, `--at`,
//! `--param`): parsing and applying them. Errors are an [`OverrideError`]
//! whose messages name no command-line flag: the caller prefixes its own.

use super::types::Model;
use crate::diagnostics::suggest;
use crate::syntax::parse_unit;
use crate::units::{Unit, describe};

/// Why an override cannot be parsed or applied. The messages name no flag;
/// [`OverrideError::value_text`] is the override as written when the error
/// is about its value, for a caller's `--set d=5 mm: …` prefix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OverrideError {
    /// The text is not `NAME=VALUE[UNIT]`.
    #[error("'{0}' is not NAME=VALUE[UNIT]")]
    NotAssignment(String),
    /// The name is not a name.
    #[error("'{name}' is not a name in '{text}'")]
    BadName {
        /// The name as written.
        name: String,
        /// The whole override.
        text: String,
    },
    /// The value is not a number with an optional unit.
    #[error("'{value}' is not a number with an optional unit in '{text}'")]
    BadNumber {
        /// The value as written.
        value: String,
        /// The whole override.
        text: String,
    },
    /// The unit is not known (the messages of its problems, with hints).
    #[error("{0}")]
    BadUnit(String),
    /// No parameter has the name; `detail` says what it is instead and
    /// gives a did-you-mean or the list of parameters.
    #[error("'{name}' is not a parameter of this model{detail}")]
    UnknownParameter {
        /// The name.
        name: String,
        /// ` (it is a coordinate); did you mean 'k'?` and the like.
        detail: String,
    },
    /// The unit's dimension is not the parameter's.
    #[error("'{param}' is {declared} but '{unit}' is {found}")]
    WrongDimension {
        /// The override as written.
        text: String,
        /// The parameter.
        param: String,
        /// The parameter's dimension and declared unit (`kg (g)`).
        declared: String,
        /// The unit written in the override.
        unit: String,
        /// The dimension of that unit.
        found: String,
    },
    /// The value is not finite once converted to SI.
    #[error("the value is not finite in SI")]
    NotFinite {
        /// The override as written.
        text: String,
    },
}

impl OverrideError {
    /// The override as written when the error is about its value.
    pub fn value_text(&self) -> Option<&str> {
        match self {
            OverrideError::WrongDimension { text, .. } | OverrideError::NotFinite { text } => {
                Some(text)
            }
            _ => None,
        }
    }
}

/// One override `NAME=VALUE[UNIT]` (`--set`, also used for `--at` points).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The parameter's name.
    pub name: String,
    /// The number as written (not converted to SI).
    pub value: f64,
    /// The unit as written, if any (`"mm"`).
    pub unit: Option<String>,
    /// The whole text as given (`"d=5 mm"`), for messages.
    pub text: String,
}

/// Splits `5e-3 mm` into the number and the rest.
pub fn split_number(text: &str) -> Option<(f64, &str)> {
    let bytes = text.as_bytes();
    let mut end = 0;
    if matches!(bytes.first(), Some(b'+' | b'-')) {
        end = 1;
    }
    let digits_start = end;
    while bytes.get(end).is_some_and(u8::is_ascii_digit) {
        end += 1;
    }
    if bytes.get(end) == Some(&b'.') {
        end += 1;
        while bytes.get(end).is_some_and(u8::is_ascii_digit) {
            end += 1;
        }
    }
    if end == digits_start || text.get(digits_start..end) == Some(".") {
        return None;
    }
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let mut exp_end = end + 1;
        if matches!(bytes.get(exp_end), Some(b'+' | b'-')) {
            exp_end += 1;
        }
        if bytes.get(exp_end).is_some_and(u8::is_ascii_digit) {
            while bytes.get(exp_end).is_some_and(u8::is_ascii_digit) {
                exp_end += 1;
            }
            end = exp_end;
        }
    }
    let value: f64 = text.get(..end)?.parse().ok()?;
    value.is_finite().then_some((value, text.get(end..)?))
}

/// Parses and resolves a unit written on the command line (`mm`, `N*s/m`);
/// the error joins the messages of the unit's problems.
pub fn resolve_unit_text(unit: &str) -> Result<Unit, String> {
    let parsed = parse_unit(unit).map_err(|e| e.to_string())?;
    super::check::unit::resolve(&parsed).map_err(|errors| {
        errors
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("; ")
    })
}

/// Checks that a unit text is a known unit; the error has a did-you-mean.
fn check_unit(unit: &str) -> Result<(), OverrideError> {
    let parsed = parse_unit(unit).map_err(|e| OverrideError::BadUnit(e.to_string()))?;
    super::check::unit::resolve(&parsed)
        .map(|_| ())
        .map_err(|errors| {
            errors
                .iter()
                .map(|problem| match problem.hint() {
                    Some(hint) => format!("{problem} ({hint})"),
                    None => problem.to_string(),
                })
                .collect::<Vec<_>>()
                .join("; ")
        })
        .map_err(OverrideError::BadUnit)
}

/// Parses `NAME=VALUE[UNIT]` (`k=5`, `d=5 mm`, `m=10kg`). The unit must be
/// a known unit; whether it suits the parameter is checked when applied.
pub fn parse_override(text: &str) -> Result<Override, OverrideError> {
    let Some((name, value_text)) = text.split_once('=') else {
        return Err(OverrideError::NotAssignment(text.to_string()));
    };
    let name = name.trim();
    if name.is_empty() || !name.chars().all(crate::syntax::is_ident_continue) {
        return Err(OverrideError::BadName {
            name: name.to_string(),
            text: text.to_string(),
        });
    }
    let value_text = value_text.trim();
    let Some((value, rest)) = split_number(value_text) else {
        return Err(OverrideError::BadNumber {
            value: value_text.to_string(),
            text: text.to_string(),
        });
    };
    let rest = rest.trim();
    let unit = if rest.is_empty() {
        None
    } else {
        check_unit(rest)?;
        Some(rest.to_string())
    };
    Ok(Override {
        name: name.to_string(),
        value,
        unit,
        text: text.to_string(),
    })
}

/// The SI value an override gives parameter `index`, or why it cannot.
pub fn override_value(model: &Model, over: &Override) -> Result<(usize, f64), OverrideError> {
    let unknown = |detail: String| OverrideError::UnknownParameter {
        name: over.name.clone(),
        detail,
    };
    let Some(index) = model.params.iter().position(|p| p.name == over.name) else {
        let mut detail = String::new();
        if model.lets.iter().any(|l| l.name == over.name) {
            detail.push_str(" (it is a let: set the parameters it is made of)");
        } else if model.coords.iter().any(|c| c.name == over.name) {
            detail.push_str(" (it is a coordinate)");
        }
        let names = model.params.iter().map(|p| p.name.as_str());
        if let Some(better) = suggest(&over.name, names) {
            detail.push_str(&format!("; did you mean '{better}'?"));
        } else if !model.params.is_empty() {
            let all: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
            detail.push_str(&format!("; the parameters are {}", all.join(", ")));
        }
        return Err(unknown(detail));
    };
    let Some(param) = model.params.get(index) else {
        return Err(unknown(String::new()));
    };
    let si = match &over.unit {
        None => over.value * param.unit_scale,
        Some(unit) => {
            let resolved = resolve_unit_text(unit).map_err(OverrideError::BadUnit)?;
            if resolved.dimension != param.dimension {
                let declared = if param.unit.is_empty() {
                    "dimensionless".to_string()
                } else {
                    format!("{} ({})", describe(param.dimension), param.unit)
                };
                return Err(OverrideError::WrongDimension {
                    text: over.text.clone(),
                    param: param.name.clone(),
                    declared,
                    unit: unit.clone(),
                    found: describe(resolved.dimension),
                });
            }
            over.value * resolved.scale
        }
    };
    if !si.is_finite() {
        return Err(OverrideError::NotFinite {
            text: over.text.clone(),
        });
    }
    Ok((index, si))
}

/// Applies overrides in order (a later one for the same name wins).
pub fn apply_overrides(model: &mut Model, overrides: &[Override]) -> Result<(), OverrideError> {
    for over in overrides {
        let (index, value) = override_value(model, over)?;
        if let Some(param) = model.params.get_mut(index) {
            param.value = value;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_parse_with_and_without_units() {
        let plain = parse_override("k=5").ok();
        assert_eq!(
            plain.as_ref().map(|o| (o.name.as_str(), o.value)),
            Some(("k", 5.0))
        );
        assert_eq!(plain.and_then(|o| o.unit), None);
        let spaced = parse_override("d=5 mm").ok();
        assert_eq!(spaced.and_then(|o| o.unit).as_deref(), Some("mm"));
        let glued = parse_override("m=10kg").ok();
        assert_eq!(glued.as_ref().map(|o| o.value), Some(10.0));
        assert_eq!(glued.and_then(|o| o.unit).as_deref(), Some("kg"));
        let exp = parse_override("E=6.9e9 N/m^2").ok();
        assert_eq!(exp.map(|o| o.value), Some(6.9e9));
        assert!(parse_override("k").is_err());
        assert!(parse_override("k=abc").is_err());
        assert!(parse_override("k=5 Nm").is_err_and(|e| e.to_string().contains("N*m")));
    }
}
