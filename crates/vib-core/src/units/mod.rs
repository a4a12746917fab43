//! Physical dimensions and the unit table of spec §1: SI exponent vectors,
//! unit names with SI prefixes and their factors to SI ([`lookup`]), hints
//! for unknown names, and readable SI names (`N/m`, `J`) for diagnostics.
//! Written unit syntax (`N*s/m`) is resolved by the checker
//! (`model::check::unit`), which calls [`lookup`] per name.

use std::fmt;
use std::ops::{Div, Mul};

use crate::diagnostics::suggest;

/// A dimension as exponents of the SI base units metre, kilogram, second.
/// Radians are dimensionless.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dimension {
    /// Exponent of the metre.
    pub length: i32,
    /// Exponent of the kilogram.
    pub mass: i32,
    /// Exponent of the second.
    pub time: i32,
}

impl Dimension {
    /// A pure number.
    pub const NONE: Dimension = Dimension::new(0, 0, 0);
    /// Metre.
    pub const LENGTH: Dimension = Dimension::new(1, 0, 0);
    /// Kilogram.
    pub const MASS: Dimension = Dimension::new(0, 1, 0);
    /// Second.
    pub const TIME: Dimension = Dimension::new(0, 0, 1);
    /// Joule, kg*m^2*s^-2.
    pub const ENERGY: Dimension = Dimension::new(2, 1, -2);
    /// Watt, kg*m^2*s^-3.
    pub const POWER: Dimension = Dimension::new(2, 1, -3);
    /// Newton, kg*m*s^-2.
    pub const FORCE: Dimension = Dimension::new(1, 1, -2);

    /// The dimension m^length * kg^mass * s^time.
    pub const fn new(length: i32, mass: i32, time: i32) -> Dimension {
        Dimension { length, mass, time }
    }

    /// True for a pure number.
    pub fn is_dimensionless(self) -> bool {
        self == Dimension::NONE
    }

    fn exponents(self) -> [i32; 3] {
        [self.length, self.mass, self.time]
    }

    fn from_exponents(e: [i32; 3]) -> Dimension {
        Dimension::new(e[0], e[1], e[2])
    }

    /// Product, `None` when an exponent overflows.
    pub fn checked_mul(self, other: Dimension) -> Option<Dimension> {
        Some(Dimension::new(
            self.length.checked_add(other.length)?,
            self.mass.checked_add(other.mass)?,
            self.time.checked_add(other.time)?,
        ))
    }

    /// Quotient, `None` when an exponent overflows.
    pub fn checked_div(self, other: Dimension) -> Option<Dimension> {
        Some(Dimension::new(
            self.length.checked_sub(other.length)?,
            self.mass.checked_sub(other.mass)?,
            self.time.checked_sub(other.time)?,
        ))
    }

    /// Integer power (saturating exponents).
    pub fn powi(self, power: i32) -> Dimension {
        Dimension::new(
            self.length.saturating_mul(power),
            self.mass.saturating_mul(power),
            self.time.saturating_mul(power),
        )
    }

    /// Rational power `num/den`: `None` unless every exponent times `num/den`
    /// is a whole number that fits.
    pub fn checked_pow_ratio(self, num: i64, den: i64) -> Option<Dimension> {
        if den == 0 {
            return None;
        }
        let mut out = [0i32; 3];
        for (slot, e) in out.iter_mut().zip(self.exponents()) {
            let scaled = i64::from(e).checked_mul(num)?;
            if scaled % den != 0 {
                return None;
            }
            *slot = i32::try_from(scaled / den).ok()?;
        }
        Some(Dimension::from_exponents(out))
    }

    /// Square root, `None` when an exponent is odd.
    pub fn sqrt(self) -> Option<Dimension> {
        self.checked_pow_ratio(1, 2)
    }
}

impl Mul for Dimension {
    type Output = Dimension;
    /// Product (saturating exponents).
    fn mul(self, other: Dimension) -> Dimension {
        Dimension::new(
            self.length.saturating_add(other.length),
            self.mass.saturating_add(other.mass),
            self.time.saturating_add(other.time),
        )
    }
}

impl Div for Dimension {
    type Output = Dimension;
    /// Quotient (saturating exponents).
    fn div(self, other: Dimension) -> Dimension {
        Dimension::new(
            self.length.saturating_sub(other.length),
            self.mass.saturating_sub(other.mass),
            self.time.saturating_sub(other.time),
        )
    }
}

impl fmt::Display for Dimension {
    /// `kg*m*s^-2`; `1` for a pure number.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        for (name, e) in [("kg", self.mass), ("m", self.length), ("s", self.time)] {
            match e {
                0 => {}
                1 => parts.push(name.to_string()),
                _ => parts.push(format!("{name}^{e}")),
            }
        }
        if parts.is_empty() {
            f.write_str("1")
        } else {
            f.write_str(&parts.join("*"))
        }
    }
}

/// Readable SI names, most specific first.
const SI_NAMES: [(&str, Dimension); 17] = [
    ("J", Dimension::ENERGY),
    ("W", Dimension::POWER),
    ("N", Dimension::FORCE),
    ("Pa", Dimension::new(-1, 1, -2)),
    ("m", Dimension::LENGTH),
    ("kg", Dimension::MASS),
    ("s", Dimension::TIME),
    ("N/m", Dimension::new(0, 1, -2)),
    ("N*s/m", Dimension::new(0, 1, -1)),
    ("N*m*s", Dimension::new(2, 1, -1)),
    ("kg*m^2", Dimension::new(2, 1, 0)),
    ("m/s", Dimension::new(1, 0, -1)),
    ("m/s^2", Dimension::new(1, 0, -2)),
    ("1/s", Dimension::new(0, 0, -1)),
    ("1/s^2", Dimension::new(0, 0, -2)),
    ("m^2", Dimension::new(2, 0, 0)),
    ("m^4", Dimension::new(4, 0, 0)),
];

/// The usual SI name of a dimension (`N/m`, `J`), if it has one.
pub fn si_name(dimension: Dimension) -> Option<&'static str> {
    SI_NAMES
        .iter()
        .find(|(_, d)| *d == dimension)
        .map(|(name, _)| *name)
}

/// A dimension for messages: `N` or, when it has no name, `kg*m^3*s^-2`;
/// `dimensionless` for a pure number.
pub fn describe(dimension: Dimension) -> String {
    if dimension.is_dimensionless() {
        return "dimensionless".to_string();
    }
    match si_name(dimension) {
        Some(name) => name.to_string(),
        None => dimension.to_string(),
    }
}

/// Like [`describe`], with the base-unit form added when a name was used
/// (`N: kg*m*s^-2`).
pub fn describe_long(dimension: Dimension) -> String {
    match si_name(dimension) {
        Some(name) if name != dimension.to_string() => format!("{name}: {dimension}"),
        _ => describe(dimension),
    }
}

/// A unit in SI terms: one name of the table (`mm`, `deg`) or a written
/// product of them resolved by the checker (`N*s/m`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Dimension (angles are dimensionless).
    pub dimension: Dimension,
    /// Factor to SI (`mm` → 1e-3, `deg` → π/180).
    pub scale: f64,
    /// True for one angle unit (`rad`, `deg` and their prefixed forms), not
    /// a product or a power of one.
    pub angle: bool,
}

impl Unit {
    /// The unit of a pure number (`1`, or no unit written).
    pub const NONE: Unit = Unit {
        dimension: Dimension::NONE,
        scale: 1.0,
        angle: false,
    };

    /// `self^power` (saturating exponents); a power keeps no angle.
    pub fn powi(self, power: i32) -> Unit {
        Unit {
            dimension: self.dimension.powi(power),
            scale: self.scale.powi(power),
            angle: false,
        }
    }

    /// The product of two units (no angle).
    pub fn times(self, other: Unit) -> Unit {
        Unit {
            dimension: self.dimension * other.dimension,
            scale: self.scale * other.scale,
            angle: false,
        }
    }
}

/// The base names of spec §1 with the prefixes that make sense for each.
const BASE_UNITS: [(&str, Dimension, f64, bool, &str); 10] = [
    ("m", Dimension::LENGTH, 1.0, false, "nuµmck"),
    ("g", Dimension::MASS, 1e-3, false, "nuµmk"),
    ("s", Dimension::TIME, 1.0, false, "nuµm"),
    ("N", Dimension::FORCE, 1.0, false, "uµmkMG"),
    ("J", Dimension::ENERGY, 1.0, false, "uµmkMG"),
    ("W", Dimension::POWER, 1.0, false, "uµmkMG"),
    ("Pa", Dimension::new(-1, 1, -2), 1.0, false, "kMG"),
    ("Hz", Dimension::new(0, 0, -1), 1.0, false, "mkMG"),
    ("rad", Dimension::NONE, 1.0, true, "uµm"),
    (
        "deg",
        Dimension::NONE,
        std::f64::consts::PI / 180.0,
        true,
        "",
    ),
];

fn prefix_scale(prefix: char) -> Option<f64> {
    Some(match prefix {
        'n' => 1e-9,
        'u' | 'µ' | 'μ' => 1e-6,
        'm' => 1e-3,
        'c' => 1e-2,
        'k' => 1e3,
        'M' => 1e6,
        'G' => 1e9,
        _ => return None,
    })
}

/// Looks up one unit name (`mm`, `kN`, `GPa`, `deg`, `1`).
pub fn lookup(name: &str) -> Option<Unit> {
    if name == "1" {
        return Some(Unit::NONE);
    }
    for (base, dimension, scale, angle, prefixes) in BASE_UNITS {
        if name == base {
            return Some(Unit {
                dimension,
                scale,
                angle,
            });
        }
        if let Some(prefix) = name.strip_suffix(base) {
            let mut chars = prefix.chars();
            if let (Some(p), None) = (chars.next(), chars.next()) {
                let allowed = prefixes.contains(p) || (p == 'μ' && prefixes.contains('µ'));
                if allowed && let Some(factor) = prefix_scale(p) {
                    return Some(Unit {
                        dimension,
                        scale: scale * factor,
                        angle,
                    });
                }
            }
        }
    }
    None
}

/// Every unit name the table knows, for did-you-mean.
pub fn all_names() -> Vec<String> {
    let mut names = Vec::new();
    for (base, _, _, _, prefixes) in BASE_UNITS {
        names.push(base.to_string());
        for p in prefixes.chars() {
            names.push(format!("{p}{base}"));
        }
    }
    names
}

/// Names people write that are no units of vib, with the fix.
const NOT_UNITS: [(&str, &str); 27] = [
    ("gm", "a gram is 'g'"),
    ("gms", "a gram is 'g'"),
    ("gr", "a gram is 'g'"),
    ("gram", "a gram is 'g'"),
    ("grams", "a gram is 'g'"),
    ("Kg", "a kilogram is 'kg' (unit names are case-sensitive)"),
    ("KG", "a kilogram is 'kg' (unit names are case-sensitive)"),
    ("kgs", "a kilogram is 'kg'"),
    ("sec", "a second is 's'"),
    ("secs", "a second is 's'"),
    ("S", "a second is 's' (unit names are case-sensitive)"),
    ("t", "vib has no tonne ('t' is time): write 1000 kg"),
    ("ton", "vib has no tonne: write 1000 kg"),
    ("tonne", "vib has no tonne: write 1000 kg"),
    (
        "rpm",
        "vib has no rpm: write rad/s (1 rpm = 2*pi/60 rad/s, about 0.10472 rad/s)",
    ),
    ("min", "vib has no minutes: write s (1 min = 60 s)"),
    ("h", "vib has no hours: write s (1 h = 3600 s)"),
    ("lb", "vib uses SI units: 1 lb = 0.45359 kg"),
    ("lbs", "vib uses SI units: 1 lb = 0.45359 kg"),
    ("ft", "vib uses SI units: 1 ft = 0.3048 m"),
    ("inch", "vib uses SI units: 1 inch = 25.4 mm"),
    ("hz", "a hertz is 'Hz' (unit names are case-sensitive)"),
    ("degrees", "a degree is 'deg': `10 deg`"),
    ("degree", "a degree is 'deg': `10 deg`"),
    ("degs", "a degree is 'deg': `10 deg`"),
    ("radians", "a radian is 'rad'"),
    ("radian", "a radian is 'rad'"),
];

/// The SI prefixes by their symbol, with their names.
const PREFIX_NAMES: [(char, &str, &str); 9] = [
    ('n', "nano", "1e-9"),
    ('u', "micro", "1e-6"),
    ('µ', "micro", "1e-6"),
    ('μ', "micro", "1e-6"),
    ('m', "milli", "1e-3"),
    ('c', "centi", "1e-2"),
    ('k', "kilo", "1e3"),
    ('M', "mega", "1e6"),
    ('G', "giga", "1e9"),
];

/// For a name that reads as an SI prefix on a base unit that vib does not
/// accept with that prefix (`Mg`, `Ms`, `cs`, `kdeg`): what it would be, and
/// that vib does not have it. Never a unit of another size instead.
fn unaccepted_prefix_hint(name: &str) -> Option<String> {
    let mut chars = name.chars();
    let prefix = chars.next()?;
    let base = chars.as_str();
    let (_, prefix_name, factor) = PREFIX_NAMES.iter().find(|(p, _, _)| *p == prefix)?;
    let (base_name, ..) = BASE_UNITS.iter().find(|(b, ..)| *b == base)?;
    if name == "Mg" {
        return Some(
            "'Mg' would be a megagram (1 Mg = 1000 kg, a tonne), which vib does not have: \
             write the mass in kg ('mg' is a milligram, 10^-9 of a megagram)"
                .to_string(),
        );
    }
    let accepted: Vec<String> = all_names()
        .into_iter()
        .filter(|n| n.ends_with(base_name) && n != base_name)
        .collect();
    Some(format!(
        "'{name}' would be {prefix_name}-{base_name} ({factor} {base_name}), which vib does not accept; \
         the prefixed forms of '{base_name}' are {}",
        if accepted.is_empty() {
            "none".to_string()
        } else {
            accepted.join(", ")
        }
    ))
}

/// The hint for an unknown unit name: the fix for a common non-unit
/// (`gm`, `t`, `rpm`), what a prefix vib does not accept would mean (`Mg`),
/// a product of known names (`Nm` → `N*m`), else the nearest known name of
/// the same size (a case slip to another prefix is never suggested).
pub fn unknown_unit_hint(name: &str) -> Option<String> {
    if let Some((_, fix)) = NOT_UNITS.iter().find(|(n, _)| *n == name) {
        return Some((*fix).to_string());
    }
    if let Some(hint) = unaccepted_prefix_hint(name) {
        return Some(hint);
    }
    suggest_unit(name).map(|better| format!("did you mean '{better}'?"))
}

/// A suggestion for an unknown unit name: a product of known names
/// (`Nm` → `N*m`), else the nearest known name.
pub fn suggest_unit(name: &str) -> Option<String> {
    let indices: Vec<usize> = name.char_indices().map(|(i, _)| i).skip(1).collect();
    for i in indices {
        let (left, right) = name.split_at(i);
        if lookup(left).is_some() && lookup(right).is_some() {
            return Some(format!("{left}*{right}"));
        }
    }
    let names = all_names();
    suggest(name, names.iter().map(String::as_str))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonsense_units_are_rejected_with_a_product_suggestion() {
        assert_eq!(lookup("Nm"), None);
        assert_eq!(suggest_unit("Nm").as_deref(), Some("N*m"));
        assert_eq!(lookup("kdeg"), None);
        assert_eq!(lookup("Ms"), None);
        assert_eq!(suggest_unit("Kg").as_deref(), Some("kg"));
    }

    #[test]
    fn a_case_slip_never_gets_a_unit_of_another_size() {
        let mega = unknown_unit_hint("Mg").unwrap_or_default();
        assert!(
            mega.contains("megagram") && mega.contains("1 Mg = 1000 kg"),
            "{mega}"
        );
        assert!(!mega.contains("did you mean"), "{mega}");
        let mega_second = unknown_unit_hint("Ms").unwrap_or_default();
        assert!(mega_second.contains("mega-s"), "{mega_second}");
        assert!(!mega_second.contains("did you mean"), "{mega_second}");
        assert_eq!(unknown_unit_hint("gm").as_deref(), Some("a gram is 'g'"));
        assert!(unknown_unit_hint("t").unwrap_or_default().contains("tonne"));
        assert_eq!(
            unknown_unit_hint("Nm").as_deref(),
            Some("did you mean 'N*m'?")
        );
    }

    #[test]
    fn display_and_names() {
        assert_eq!(Dimension::FORCE.to_string(), "kg*m*s^-2");
        assert_eq!(Dimension::NONE.to_string(), "1");
        assert_eq!(describe(Dimension::new(0, 1, -2)), "N/m");
        assert_eq!(describe_long(Dimension::FORCE), "N: kg*m*s^-2");
        assert_eq!(Dimension::ENERGY / Dimension::LENGTH, Dimension::FORCE);
        assert_eq!(
            Dimension::new(2, 0, -4).sqrt(),
            Some(Dimension::new(1, 0, -2))
        );
        assert_eq!(Dimension::LENGTH.sqrt(), None);
        assert_eq!(
            Dimension::new(3, 0, 0).checked_pow_ratio(2, 3),
            Some(Dimension::new(2, 0, 0))
        );
    }
}
