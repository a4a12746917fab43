//! Exact rational numbers with a float fallback: the numeric leaves of the
//! expression store. Arithmetic stays exact while it fits 64-bit integers and
//! degrades to f64 (never panics) when it would overflow.

use std::cmp::Ordering;
use std::hash::{Hash, Hasher};

/// A number: an exact reduced rational `num/den` (den > 0), or a finite float.
#[derive(Debug, Clone, Copy)]
pub enum Num {
    /// Exact rational, reduced, positive denominator.
    Rat(i64, i64),
    /// A float (only finite values are stored).
    Float(f64),
}

// Named like the operator traits on purpose; they return plain `Num`
// (exact or float), never fail, and read as arithmetic at the call sites.
#[allow(clippy::should_implement_trait)]
impl Num {
    /// Zero.
    pub const ZERO: Num = Num::Rat(0, 1);
    /// One.
    pub const ONE: Num = Num::Rat(1, 1);
    /// Minus one.
    pub const MINUS_ONE: Num = Num::Rat(-1, 1);

    /// An integer.
    pub fn int(n: i64) -> Num {
        Num::Rat(n, 1)
    }

    /// `num/den`, reduced; a zero denominator gives NaN-free float infinity guard (returns None).
    pub fn ratio(num: i64, den: i64) -> Option<Num> {
        Self::from_i128(num as i128, den as i128)
    }

    /// Reduced by [`crate::rational::reduce`] (the crate's one exact-rational
    /// implementation); a float when the reduced form does not fit `i64`.
    fn from_i128(num: i128, den: i128) -> Option<Num> {
        let (n, d) = crate::rational::reduce(num, den)?;
        Some(match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Num::Rat(n, d),
            _ => Num::Float(n as f64 / d as f64),
        })
    }

    /// A float, turned exact when it is an integer of moderate size.
    pub fn float(x: f64) -> Num {
        if x.fract() == 0.0 && x.abs() < 1e15 {
            Num::Rat(x as i64, 1)
        } else {
            Num::Float(x)
        }
    }

    /// The nearest f64.
    pub fn to_f64(self) -> f64 {
        match self {
            Num::Rat(n, d) => n as f64 / d as f64,
            Num::Float(x) => x,
        }
    }

    /// True for exact zero (or float 0.0).
    pub fn is_zero(self) -> bool {
        match self {
            Num::Rat(n, _) => n == 0,
            Num::Float(x) => x == 0.0,
        }
    }

    /// True for exactly one.
    pub fn is_one(self) -> bool {
        matches!(self, Num::Rat(1, 1))
    }

    /// True when negative.
    pub fn is_negative(self) -> bool {
        match self {
            Num::Rat(n, _) => n < 0,
            Num::Float(x) => x < 0.0,
        }
    }

    /// The integer value, if exact and whole.
    pub fn as_integer(self) -> Option<i64> {
        match self {
            Num::Rat(n, 1) => Some(n),
            _ => None,
        }
    }

    /// True when exact.
    pub fn is_exact(self) -> bool {
        matches!(self, Num::Rat(..))
    }

    fn exact_or_float(num: i128, den: i128) -> Num {
        Self::from_i128(num, den).unwrap_or(Num::Float(f64::NAN))
    }

    /// Sum (exact while it fits, else a float).
    pub fn add(self, other: Num) -> Num {
        match (self, other) {
            (Num::Rat(a, b), Num::Rat(c, d)) => Self::exact_or_float(
                a as i128 * d as i128 + c as i128 * b as i128,
                b as i128 * d as i128,
            ),
            _ => Num::Float(self.to_f64() + other.to_f64()),
        }
    }

    /// Product.
    pub fn mul(self, other: Num) -> Num {
        match (self, other) {
            (Num::Rat(a, b), Num::Rat(c, d)) => {
                Self::exact_or_float(a as i128 * c as i128, b as i128 * d as i128)
            }
            _ => Num::Float(self.to_f64() * other.to_f64()),
        }
    }

    /// Negation.
    pub fn neg(self) -> Num {
        match self {
            Num::Rat(n, d) => match n.checked_neg() {
                Some(m) => Num::Rat(m, d),
                None => Num::Float(-(n as f64) / d as f64),
            },
            Num::Float(x) => Num::Float(-x),
        }
    }

    /// Reciprocal (None for zero).
    pub fn recip(self) -> Option<Num> {
        match self {
            Num::Rat(n, d) => Self::from_i128(d as i128, n as i128),
            Num::Float(x) => (x != 0.0).then(|| Num::Float(1.0 / x)),
        }
    }

    /// Integer power (None for 0 to a negative power).
    pub fn powi(self, e: i64) -> Option<Num> {
        if e == 0 {
            return Some(Num::ONE);
        }
        let base = if e < 0 { self.recip()? } else { self };
        let mut k = e.unsigned_abs();
        if k > 4096 {
            return Some(Num::Float(base.to_f64().powf(k as f64)));
        }
        let mut acc = Num::ONE;
        let mut b = base;
        while k > 0 {
            if k & 1 == 1 {
                acc = acc.mul(b);
            }
            k >>= 1;
            if k > 0 {
                b = b.mul(b);
            }
        }
        Some(acc)
    }

    /// Exact rational root `self^(1/q)` when it exists (e.g. (4/9)^(1/2) = 2/3).
    pub fn exact_root(self, q: i64) -> Option<Num> {
        let Num::Rat(n, d) = self else { return None };
        if n < 0 || q <= 0 || q > 64 {
            return None;
        }
        let rn = int_root(n, q)?;
        let rd = int_root(d, q)?;
        Num::ratio(rn, rd)
    }

    /// Total order used for canonical sorting (by value, exact before float on ties).
    pub fn total_cmp(self, other: Num) -> Ordering {
        self.to_f64()
            .total_cmp(&other.to_f64())
            .then_with(|| self.is_exact().cmp(&other.is_exact()).reverse())
    }
}

fn int_root(n: i64, q: i64) -> Option<i64> {
    if n < 2 {
        return Some(n);
    }
    let guess = (n as f64).powf(1.0 / q as f64).round() as i64;
    for r in [guess - 1, guess, guess + 1] {
        if r >= 0 {
            let mut p: i128 = 1;
            for _ in 0..q {
                p = p.saturating_mul(r as i128);
            }
            if p == n as i128 {
                return Some(r);
            }
        }
    }
    None
}

impl PartialEq for Num {
    fn eq(&self, other: &Num) -> bool {
        match (self, other) {
            (Num::Rat(a, b), Num::Rat(c, d)) => a == c && b == d,
            (Num::Float(x), Num::Float(y)) => x.to_bits() == y.to_bits(),
            _ => false,
        }
    }
}
impl Eq for Num {}

impl Hash for Num {
    fn hash<H: Hasher>(&self, state: &mut H) {
        match self {
            Num::Rat(a, b) => {
                0u8.hash(state);
                a.hash(state);
                b.hash(state);
            }
            Num::Float(x) => {
                1u8.hash(state);
                x.to_bits().hash(state);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rationals_reduce_and_overflow_to_float() {
        assert_eq!(Num::ratio(2, -4), Some(Num::Rat(-1, 2)));
        let big = Num::int(i64::MAX).mul(Num::int(4));
        assert!(matches!(big, Num::Float(_)));
        assert_eq!(
            Num::ratio(1, 3).unwrap().add(Num::ratio(1, 6).unwrap()),
            Num::Rat(1, 2)
        );
        assert_eq!(
            Num::ratio(4, 9).unwrap().exact_root(2),
            Some(Num::Rat(2, 3))
        );
        assert_eq!(Num::int(2).exact_root(2), None);
        assert_eq!(Num::int(2).powi(-3), Some(Num::Rat(1, 8)));
        assert_eq!(Num::ZERO.powi(-1), None);
        assert_eq!(Num::int(i64::MIN).neg().to_f64(), 9.223372036854776e18);
    }
}
