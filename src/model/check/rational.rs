//! Exact rationals of the checker: the exact value of an expression made of
//! numbers only (exponents of dimensioned bases).

use crate::model::types::BinOp;

/// An exact rational `(num, den)`, reduced, `den > 0`.
pub(super) type Ratio = (i64, i64);

pub(super) fn gcd(a: i128, b: i128) -> i128 {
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

pub(super) fn gcd_u64(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        let r = a % b;
        a = b;
        b = r;
    }
    a
}

pub(super) fn reduce(num: i128, den: i128) -> Option<Ratio> {
    if den == 0 {
        return None;
    }
    let g = gcd(num, den).max(1);
    let (num, den) = (num / g, den / g);
    let bound = i128::from(i64::MAX);
    if num.abs() > bound || den.abs() > bound {
        return None;
    }
    let (num, den) = if den < 0 { (-num, -den) } else { (num, den) };
    Some((i64::try_from(num).ok()?, i64::try_from(den).ok()?))
}

pub(super) fn exact_binary(op: BinOp, a: Ratio, b: Ratio) -> Option<Ratio> {
    let (an, ad) = (i128::from(a.0), i128::from(a.1));
    let (bn, bd) = (i128::from(b.0), i128::from(b.1));
    match op {
        BinOp::Add => reduce(
            an.checked_mul(bd)?.checked_add(bn.checked_mul(ad)?)?,
            ad.checked_mul(bd)?,
        ),
        BinOp::Sub => reduce(
            an.checked_mul(bd)?.checked_sub(bn.checked_mul(ad)?)?,
            ad.checked_mul(bd)?,
        ),
        BinOp::Mul => reduce(an.checked_mul(bn)?, ad.checked_mul(bd)?),
        BinOp::Div => reduce(an.checked_mul(bd)?, ad.checked_mul(bn)?),
        BinOp::Pow => {
            if bd != 1 || bn.abs() > 64 {
                return None;
            }
            let e = u32::try_from(bn.abs()).ok()?;
            let (n, d) = (an.checked_pow(e)?, ad.checked_pow(e)?);
            if bn >= 0 { reduce(n, d) } else { reduce(d, n) }
        }
    }
}

pub(super) fn ratio_text(num: i64, den: i64) -> String {
    if den == 1 {
        num.to_string()
    } else {
        format!("{num}/{den}")
    }
}
