//! The exact path of [`format_number`](super::format_number): a finite
//! double is m·2^e exactly, so its five significant digits are m·2^e·10^k
//! rounded to an integer in [10⁴, 10⁵), computed exactly in 128-bit
//! integers, without allocating and without Rust's exact-precision
//! formatter (the frf table prints 7·10⁴ numbers). Exact ties, subnormals
//! and magnitudes outside 10^±18 are left to
//! [`format_significant`](super::format_significant), the general method
//! the property tests compare this one with.

/// 10^k for k in 0..=22 (the largest k that keeps m·10^k below 2^128).
const POWERS_OF_TEN: [u128; 23] = {
    let mut powers = [1u128; 23];
    let mut k = 1;
    while k < 23 {
        powers[k] = powers[k - 1] * 10;
        k += 1;
    }
    powers
};

/// [`format_number`](super::format_number) of `x` in `text`, or `false`
/// (and `text` untouched) where the general method must answer.
pub(super) fn write_five_digits(text: &mut NumberText, x: f64) -> bool {
    if x == 0.0 {
        text.push(b"0");
        return true;
    }
    match five_digits(x) {
        Some((digits, exponent)) => {
            layout(text, x < 0.0, digits, exponent);
            true
        }
        None => false,
    }
}

/// The five significant digits of |x| rounded to nearest, as an integer in
/// [10⁴, 10⁵), and the power of ten of the first; `None` for zero,
/// subnormal and non-finite values, magnitudes outside 10^±18, and exact
/// ties.
fn five_digits(x: f64) -> Option<(u32, i32)> {
    let bits = x.abs().to_bits();
    let biased = i32::try_from(bits >> 52).ok()?;
    if biased == 0 || biased == 0x7ff {
        return None;
    }
    let mantissa = u128::from((bits & ((1u64 << 52) - 1)) | (1u64 << 52));
    let e = biased - 1075;
    // |x| lies in [2^(e+52), 2^(e+53)): the power of ten of its first digit
    // is this estimate or the next one.
    let mut power = (f64::from(e + 52) * std::f64::consts::LOG10_2).floor() as i32;
    for _ in 0..3 {
        let k = 4 - power;
        // q = ⌊|x|·10^k⌋ and how the remainder compares with one half.
        let (q, half) = if k >= 0 {
            let scaled = mantissa * POWERS_OF_TEN.get(usize::try_from(k).ok()?)?;
            // k ≥ 0 means |x| < 10⁵ < 2^52, so e < 0.
            let shift = u32::try_from(-e).ok().filter(|s| (1..128).contains(s))?;
            let remainder = scaled & ((1u128 << shift) - 1);
            (scaled >> shift, remainder.cmp(&(1u128 << (shift - 1))))
        } else {
            let divisor = *POWERS_OF_TEN.get(usize::try_from(-k).ok()?)?;
            let (numerator, divisor) = if e >= 0 {
                (
                    mantissa << u32::try_from(e).ok().filter(|&e| e < 64)?,
                    divisor,
                )
            } else {
                let shift = u32::try_from(-e).ok().filter(|&s| s < 64)?;
                (mantissa, divisor << shift)
            };
            let remainder = numerator % divisor;
            (numerator / divisor, (2 * remainder).cmp(&divisor))
        };
        if q >= 100_000 {
            power += 1;
            continue;
        }
        if q < 10_000 {
            power -= 1;
            continue;
        }
        let q = u32::try_from(q).ok()?;
        return match half {
            std::cmp::Ordering::Less => Some((q, power)),
            std::cmp::Ordering::Greater if q == 99_999 => Some((10_000, power + 1)),
            std::cmp::Ordering::Greater => Some((q + 1, power)),
            std::cmp::Ordering::Equal => None,
        };
    }
    None
}

/// Lays out the five digits (an integer in [10⁴, 10⁵)) times
/// 10^(exponent − 4) as [`format_number`] does: trailing zeros dropped,
/// plain for exponents −4 to 5, else `d.dddde±x`.
fn layout(text: &mut NumberText, negative: bool, digits: u32, exponent: i32) {
    let mut buffer = [b'0'; 5];
    let mut rest = digits;
    for slot in buffer.iter_mut().rev() {
        *slot = b'0' + (rest % 10) as u8;
        rest /= 10;
    }
    let mut count = 5;
    while count > 1 && buffer[count - 1] == b'0' {
        count -= 1;
    }
    let digits = &buffer[..count];
    if negative {
        text.push(b"-");
    }
    if (-4..=5).contains(&exponent) {
        match usize::try_from(exponent + 1) {
            Ok(point) if point >= count => {
                text.push(digits);
                text.zeros(point - count);
            }
            Ok(point) if point > 0 => {
                let (whole, fraction) = digits.split_at(point);
                text.push(whole);
                text.push(b".");
                text.push(fraction);
            }
            _ => {
                text.push(b"0.");
                text.zeros(usize::try_from(-exponent - 1).unwrap_or(0));
                text.push(digits);
            }
        }
    } else {
        let (first, rest) = digits.split_at(1);
        text.push(first);
        if !rest.is_empty() {
            text.push(b".");
            text.push(rest);
        }
        text.push(b"e");
        text.integer(exponent);
    }
}

/// One number as [`format_number`](super::format_number) prints it, in a
/// fixed buffer (no allocation; the longest text, `-2.2251e-308`, is 12
/// bytes).
#[derive(Clone, Copy)]
pub struct NumberText {
    bytes: [u8; 48],
    len: usize,
}

impl NumberText {
    pub(super) fn new() -> NumberText {
        NumberText {
            bytes: [0; 48],
            len: 0,
        }
    }

    pub(super) fn push(&mut self, bytes: &[u8]) {
        let end = self.len + bytes.len();
        if let Some(slot) = self.bytes.get_mut(self.len..end) {
            slot.copy_from_slice(bytes);
            self.len = end;
        }
    }

    fn zeros(&mut self, count: usize) {
        for _ in 0..count {
            self.push(b"0");
        }
    }

    /// A decimal exponent (`-7`, `21`).
    fn integer(&mut self, value: i32) {
        if value < 0 {
            self.push(b"-");
        }
        let mut magnitude = value.unsigned_abs();
        let mut reversed = [0u8; 10];
        let mut k = 0;
        loop {
            reversed[k] = b'0' + (magnitude % 10) as u8;
            k += 1;
            magnitude /= 10;
            if magnitude == 0 || k == reversed.len() {
                break;
            }
        }
        for &d in reversed[..k].iter().rev() {
            self.push(&[d]);
        }
    }

    /// The text's bytes (ASCII).
    pub fn as_bytes(&self) -> &[u8] {
        self.bytes.get(..self.len).unwrap_or_default()
    }

    /// The text.
    pub fn as_str(&self) -> &str {
        std::str::from_utf8(self.as_bytes()).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::super::format_significant;
    use super::*;
    use proptest::prelude::*;

    /// The exact path's text, or the general method's where it declines.
    fn exact(x: f64) -> String {
        let mut text = NumberText::new();
        if write_five_digits(&mut text, x) {
            text.as_str().to_string()
        } else {
            format_significant(x, 5)
        }
    }

    /// The general method alone (the obvious, slower one).
    fn general(x: f64) -> String {
        format_significant(x, 5)
    }

    #[test]
    fn exact_path_is_the_general_method() {
        let cases = [
            0.0,
            -0.0,
            1.0,
            -3.0,
            132.0415,
            999999.7,
            99999.95,
            99999.5,
            1e-4,
            9.99995e-5,
            1.5e-7,
            -2.5e21,
            1e6,
            123456.0,
            123455.0,
            1.03125,
            0.1,
            0.68774,
            0.00012345,
            0.30000000000000004,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            f64::MIN_POSITIVE,
            f64::MAX,
            -f64::MAX,
            5e-324,
            1e300,
            1e-300,
        ];
        for x in cases {
            assert_eq!(exact(x), general(x), "{x}");
            assert_eq!(super::super::format_number(x), general(x), "{x}");
        }
    }

    #[test]
    fn ties_and_their_neighbours_match() {
        // Six digits ending in 5 (exact ties where representable, as
        // 1.03125), and the doubles beside them.
        for digits in [100005u64, 123455, 999995, 500005, 314165, 103125] {
            for exponent in -12i32..12 {
                let x = digits as f64 * 10f64.powi(exponent - 5);
                for y in [
                    x,
                    f64::from_bits(x.to_bits() - 1),
                    f64::from_bits(x.to_bits() + 1),
                ] {
                    assert_eq!(exact(y), general(y), "{y:e}");
                    assert_eq!(exact(-y), general(-y), "{y:e}");
                }
            }
        }
    }

    proptest! {
        #[test]
        fn exact_path_matches_the_general_method(bits in any::<u64>(), scale in -12i32..12, m in -1e6f64..1e6) {
            let x = f64::from_bits(bits);
            prop_assert_eq!(exact(x), general(x));
            let y = m * 10f64.powi(scale);
            prop_assert_eq!(exact(y), general(y));
        }

        #[test]
        fn short_decimals_match_the_general_method(digits in 1u64..10_000_000, exponent in -20i32..20) {
            let x = digits as f64 * 10f64.powi(exponent);
            prop_assert_eq!(exact(x), general(x));
        }
    }
}
