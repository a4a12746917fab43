//! Exact rationals: the one implementation in the crate. A [`Ratio`] is a
//! reduced `num/den` over `i64` (den > 0); arithmetic runs in `i128` and is
//! checked (`None` when the result does not fit). The checker uses it for
//! exact values (exponents of dimensioned bases, literals), the symbolic
//! store's `Num::Rat` is built with [`reduce`]. Depends on nothing.

use std::fmt;

/// An exact rational `num/den`, reduced, `den > 0`, both fitting `i64`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Ratio {
    num: i64,
    den: i64,
}

/// Greatest common divisor of `|a|` and `|b|` (`gcd(0, 0) = 0`).
pub fn gcd(a: i128, b: i128) -> i128 {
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

/// `num/den` reduced with a positive denominator, still in `i128`; `None`
/// for a zero denominator.
pub fn reduce(num: i128, den: i128) -> Option<(i128, i128)> {
    if den == 0 {
        return None;
    }
    if den == 1 {
        return Some((num, 1));
    }
    let g = gcd(num, den).max(1);
    let (num, den) = (num / g, den / g);
    Some(if den < 0 { (-num, -den) } else { (num, den) })
}

impl Ratio {
    /// Zero.
    pub const ZERO: Ratio = Ratio { num: 0, den: 1 };

    /// `num/den` reduced; `None` for a zero denominator or when the reduced
    /// form does not fit `i64`.
    pub fn new(num: i128, den: i128) -> Option<Ratio> {
        let (num, den) = reduce(num, den)?;
        Some(Ratio {
            num: i64::try_from(num).ok()?,
            den: i64::try_from(den).ok()?,
        })
    }

    /// The integer `n`.
    pub const fn integer(n: i64) -> Ratio {
        Ratio { num: n, den: 1 }
    }

    /// The numerator (carries the sign).
    pub const fn num(self) -> i64 {
        self.num
    }

    /// The denominator, positive.
    pub const fn den(self) -> i64 {
        self.den
    }

    /// The exact value of the decimal literal `digits × 10^exponent`, when
    /// it fits (`digits` is a string of ASCII digits).
    pub fn from_decimal(digits: &str, exponent: i64) -> Option<Ratio> {
        if digits.len() > 30 || exponent.unsigned_abs() > 30 {
            return None;
        }
        let digits: i128 = digits.parse().ok()?;
        let power = 10i128.checked_pow(u32::try_from(exponent.unsigned_abs()).ok()?)?;
        if exponent >= 0 {
            Ratio::new(digits.checked_mul(power)?, 1)
        } else {
            Ratio::new(digits, power)
        }
    }

    fn parts(self) -> (i128, i128) {
        (i128::from(self.num), i128::from(self.den))
    }

    /// `-self`.
    pub fn checked_neg(self) -> Option<Ratio> {
        let (n, d) = self.parts();
        Ratio::new(-n, d)
    }

    /// `self + other`.
    pub fn checked_add(self, other: Ratio) -> Option<Ratio> {
        let ((an, ad), (bn, bd)) = (self.parts(), other.parts());
        Ratio::new(
            an.checked_mul(bd)?.checked_add(bn.checked_mul(ad)?)?,
            ad.checked_mul(bd)?,
        )
    }

    /// `self - other`.
    pub fn checked_sub(self, other: Ratio) -> Option<Ratio> {
        let ((an, ad), (bn, bd)) = (self.parts(), other.parts());
        Ratio::new(
            an.checked_mul(bd)?.checked_sub(bn.checked_mul(ad)?)?,
            ad.checked_mul(bd)?,
        )
    }

    /// `self × other`.
    pub fn checked_mul(self, other: Ratio) -> Option<Ratio> {
        let ((an, ad), (bn, bd)) = (self.parts(), other.parts());
        Ratio::new(an.checked_mul(bn)?, ad.checked_mul(bd)?)
    }

    /// `self / other` (`None` for a zero divisor).
    pub fn checked_div(self, other: Ratio) -> Option<Ratio> {
        let ((an, ad), (bn, bd)) = (self.parts(), other.parts());
        Ratio::new(an.checked_mul(bd)?, ad.checked_mul(bn)?)
    }

    /// `self^exponent` for an integer exponent of at most 64 in size
    /// (`None` otherwise, for 0 to a negative power, or on overflow).
    pub fn checked_pow(self, exponent: Ratio) -> Option<Ratio> {
        let (en, ed) = exponent.parts();
        if ed != 1 || en.abs() > 64 {
            return None;
        }
        let e = u32::try_from(en.abs()).ok()?;
        let (an, ad) = self.parts();
        let (n, d) = (an.checked_pow(e)?, ad.checked_pow(e)?);
        if en >= 0 {
            Ratio::new(n, d)
        } else {
            Ratio::new(d, n)
        }
    }
}

impl fmt::Display for Ratio {
    /// `3` or `1/2`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rationals_reduce_and_refuse_what_does_not_fit() {
        assert_eq!(Ratio::new(2, -4), Ratio::new(-1, 2));
        assert_eq!(Ratio::new(1, 0), None);
        assert_eq!(Ratio::new(i128::from(i64::MAX) + 1, 1), None);
        let third = Ratio::new(1, 3);
        let sixth = Ratio::new(1, 6);
        assert_eq!(
            third.zip(sixth).and_then(|(a, b)| a.checked_add(b)),
            Ratio::new(1, 2)
        );
        assert_eq!(Ratio::from_decimal("25", -2), Ratio::new(1, 4));
        assert_eq!(
            Ratio::integer(2).checked_pow(Ratio::integer(-3)),
            Ratio::new(1, 8)
        );
        assert_eq!(Ratio::ZERO.checked_pow(Ratio::integer(-1)), None);
        assert_eq!(
            Ratio::new(3, 4).map(|r| r.to_string()).as_deref(),
            Some("3/4")
        );
    }
}
