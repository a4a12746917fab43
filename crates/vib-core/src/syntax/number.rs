//! Number literals as written → [`NumberLit`]: exact decimal digits and a
//! power of ten, the digits borrowed from the source where they can be.

use std::borrow::Cow;

use super::ast::NumberLit;

/// Exact decimal literal from its text (`49.2e-3` → digits 492, exponent
/// -4). The digits are a slice of `text` unless both sides of the point
/// have digits that count (`49.2`); `1`, `0.5` and `2e3` allocate nothing.
pub(super) fn build_number(text: &str) -> NumberLit<'_> {
    let (mantissa, exponent_text) = match text.find(['e', 'E']) {
        Some(i) => (&text[..i], &text[i + 1..]),
        None => (text, ""),
    };
    let (int_part, frac_part) = match mantissa.find('.') {
        Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
        None => (mantissa, ""),
    };
    // The digits without leading zeros ("0" when all are zero).
    let int_digits = int_part.trim_start_matches('0');
    let digits: Cow<'_, str> = if int_digits.is_empty() {
        match frac_part.trim_start_matches('0') {
            "" => Cow::Borrowed("0"),
            frac => Cow::Borrowed(frac),
        }
    } else if frac_part.is_empty() {
        Cow::Borrowed(int_digits)
    } else {
        let mut joined = String::with_capacity(int_digits.len() + frac_part.len());
        joined.push_str(int_digits);
        joined.push_str(frac_part);
        Cow::Owned(joined)
    };
    let written_exponent = parse_saturating(exponent_text);
    let frac_len = i64::try_from(frac_part.len()).unwrap_or(i64::MAX);
    let exponent = if digits == "0" {
        0
    } else {
        written_exponent.saturating_sub(frac_len)
    };
    NumberLit { digits, exponent }
}

/// A signed decimal integer, saturated at the i64 range.
fn parse_saturating(text: &str) -> i64 {
    let (negative, digits) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text.strip_prefix('+').unwrap_or(text)),
    };
    let mut value: i64 = 0;
    for c in digits.chars() {
        let Some(d) = c.to_digit(10) else { break };
        value = value.saturating_mul(10).saturating_add(i64::from(d));
    }
    if negative { -value } else { value }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(text: &str) -> (String, i64, bool) {
        let literal = build_number(text);
        let borrowed = matches!(literal.digits, Cow::Borrowed(_));
        (literal.digits.into_owned(), literal.exponent, borrowed)
    }

    #[test]
    fn literals_give_exact_digits_borrowed_where_they_can() {
        assert_eq!(parts("49.2e-3"), ("492".into(), -4, false));
        assert_eq!(parts("2"), ("2".into(), 0, true));
        assert_eq!(parts("007"), ("7".into(), 0, true));
        assert_eq!(parts("0.50"), ("50".into(), -2, true));
        assert_eq!(parts(".5"), ("5".into(), -1, true));
        assert_eq!(parts("0.0"), ("0".into(), 0, true));
        assert_eq!(parts("0"), ("0".into(), 0, true));
        assert_eq!(parts("1200.00"), ("120000".into(), -2, false));
        assert_eq!(parts("3."), ("3".into(), 0, true));
        assert_eq!(parts("1E+3"), ("1".into(), 3, true));
        assert_eq!(parts("10.05"), ("1005".into(), -2, false));
        assert_eq!(
            parts("5e99999999999999999999"),
            ("5".into(), i64::MAX, true)
        );
    }
}
