//! The number formats of printed text, in one place (depends on nothing,
//! so the symbolic printer, analysis notes and every report share it):
//! [`format_number`] (five significant digits: reports, notes, messages),
//! [`format_significant`] (any count: six in free-response expressions) and
//! [`format_round_trip`] (exact floats in printed equations). Trailing zeros
//! trimmed, plain decimals for magnitudes in [1e-4, 1e6) and scientific
//! notation (`1.2346e-7`) outside. [`number_text`] is [`format_number`]
//! without allocating (`five.rs`: exact integer arithmetic, falling back to
//! [`format_significant`] for exact ties and extreme magnitudes).

mod five;

pub use five::NumberText;

/// Significant digits kept by [`format_number`].
const SIGNIFICANT_DIGITS: usize = 5;

/// Formats `x` with 5 significant digits ([`format_significant`]).
pub fn format_number(x: f64) -> String {
    number_text(x).as_str().to_string()
}

/// [`format_number`] of `x` in a fixed buffer.
pub fn number_text(x: f64) -> NumberText {
    let mut text = NumberText::new();
    if !five::write_five_digits(&mut text, x) {
        text.push(format_significant(x, SIGNIFICANT_DIGITS).as_bytes());
    }
    text
}

/// Formats `x` with `digits` significant digits (at least 1), trailing zeros
/// (and a trailing point) trimmed, `-0` printed as `0`; scientific notation
/// such as `1.2346e-7` or `1e6` when the rounded magnitude is outside
/// [1e-4, 1e6). Non-finite values print as `NaN`, `inf`, `-inf`.
pub fn format_significant(x: f64, digits: usize) -> String {
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    // Round once in scientific form so that the exponent seen is that of the
    // rounded value (999999.7 rounds to 1e6 and so leaves the plain range).
    let scientific = format!("{:.*e}", digits.max(1) - 1, x);
    let (mantissa, exponent) = match scientific.split_once('e') {
        Some((mantissa, exponent)) => (mantissa, exponent.parse::<i32>().unwrap_or(0)),
        None => (scientific.as_str(), 0),
    };
    if (-4..=5).contains(&exponent) {
        trim_fraction(&plain_decimal(mantissa, exponent))
    } else {
        format!("{}e{exponent}", trim_fraction(mantissa))
    }
}

/// Formats a float so that it reads back to the same value: plain for
/// magnitudes in [1e-4, 1e15), scientific (`1e-7`, `1.5e20`) outside.
pub fn format_round_trip(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    let a = x.abs();
    if (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Writes the rounded mantissa (`-1.2346`) times 10^exponent as a plain
/// decimal, using its digits so that no second rounding happens.
fn plain_decimal(mantissa: &str, exponent: i32) -> String {
    let negative = mantissa.starts_with('-');
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let sign = if negative { "-" } else { "" };
    let length = digits.len();
    let body = match usize::try_from(exponent) {
        Ok(shift) if shift + 1 >= length => format!("{digits}{}", "0".repeat(shift + 1 - length)),
        Ok(shift) => format!("{}.{}", &digits[..shift + 1], &digits[shift + 1..]),
        Err(_) => {
            let zeros = usize::try_from(-exponent - 1).unwrap_or(0);
            format!("0.{}{digits}", "0".repeat(zeros))
        }
    };
    format!("{sign}{body}")
}

/// Removes trailing zeros of a fractional part, then a trailing point.
fn trim_fraction(text: &str) -> String {
    let trimmed = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    };
    if trimmed == "-0" {
        "0".to_string()
    } else {
        trimmed.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn formats_the_documented_examples() {
        let cases: [(f64, &str); 17] = [
            (0.0, "0"),
            (-0.0, "0"),
            (1.0, "1"),
            (-3.0, "-3"),
            (132.0415, "132.04"),
            (1.117886, "1.1179"),
            (0.01, "0.01"),
            (0.0004, "0.0004"),
            (1.2345678e-7, "1.2346e-7"),
            (1e-4, "0.0001"),
            (9.99996e-5, "0.0001"),
            (9.9999e-5, "9.9999e-5"),
            (999_999.7, "1e6"),
            (123_456.7, "123460"),
            (1e6, "1e6"),
            (-2.5e12, "-2.5e12"),
            (17434.96, "17435"),
        ];
        for (value, expected) in cases {
            assert_eq!(format_number(value), expected, "formatting {value:e}");
        }
        assert_eq!(format_number(f64::NAN), "NaN");
        assert_eq!(format_number(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn six_digits_and_round_trip_forms() {
        let cases: [(f64, &str); 6] = [
            (123.456789, "123.457"),
            (1.5e-4, "0.00015"),
            (-0.000123456789, "-0.000123457"),
            (1234567.0, "1.23457e6"),
            (2.0, "2"),
            (9.999996e5, "1e6"),
        ];
        for (value, expected) in cases {
            assert_eq!(format_significant(value, 6), expected, "{value:e}");
        }
        assert_eq!(format_round_trip(0.1), "0.1");
        assert_eq!(format_round_trip(1.5e20), "1.5e20");
        assert_eq!(format_round_trip(-0.0), "0");
    }

    proptest! {
        /// The text parses back to the value within 5-significant-digit rounding.
        #[test]
        fn round_trips_to_five_significant_digits(mantissa in -1.0e6f64..1.0e6, exponent in -30i32..30) {
            let x = mantissa * 10f64.powi(exponent);
            let text = format_number(x);
            let back: f64 = text.parse().unwrap();
            prop_assert!((back - x).abs() <= 5.000001e-5 * x.abs(), "{} -> {}", x, text);
            prop_assert!(!text.contains('e') || !(1e-4..1e6).contains(&back.abs()));
            prop_assert!(!text.ends_with('.'));
            let digits: String = text.split('e').next().unwrap().chars().filter(char::is_ascii_digit).collect();
            prop_assert!(digits.trim_start_matches('0').len() <= 6, "{}", text);
        }
    }
}
