//! Stability conditions simplified with the signs of the parameters'
//! declared values (spec §4, "Numbers that cancel"): a parameter declared
//! positive is positive, so `m*g*l > 0` is `true`, `-m*L*g/2 > 0` is
//! `false` and `sqrt(a^2)` is `a`. The report says so once.

use crate::symbolic::{Fun, Id, Node, Num, Store, SymKind};

/// How deep the sign search goes (simplified conditions are shallow).
const MAX_DEPTH: usize = 64;

/// The sign of an expression, where the declared values decide it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// Greater than 0.
    Positive,
    /// Less than 0.
    Negative,
}

impl Sign {
    fn times(self, other: Sign) -> Sign {
        if self == other {
            Sign::Positive
        } else {
            Sign::Negative
        }
    }
}

/// The sign of `e` from its positive constants (declared positive), where every
/// part of it decides (products of signed factors, sums of terms of one
/// sign, positive powers and `exp`), else `None`.
pub fn sign_of(store: &Store, e: Id) -> Option<Sign> {
    sign_at(store, e, 0)
}

fn sign_at(store: &Store, e: Id, depth: usize) -> Option<Sign> {
    if depth > MAX_DEPTH {
        return None;
    }
    let d = depth + 1;
    match store.node(e) {
        Node::Num(n) => {
            let value = n.to_f64();
            if value > 0.0 {
                Some(Sign::Positive)
            } else if value < 0.0 {
                Some(Sign::Negative)
            } else {
                None
            }
        }
        Node::Sym(s) => {
            let symbol = store.symbol(*s);
            match symbol.kind {
                SymKind::Pi => Some(Sign::Positive),
                // A parameter declared positive is positive; one declared
                // negative is left free (`k > 0` still tells a divergent
                // model's k what it needs).
                SymKind::Constant if symbol.value > 0.0 => Some(Sign::Positive),
                _ => None,
            }
        }
        Node::Mul(factors) => factors.iter().try_fold(Sign::Positive, |acc, &f| {
            Some(acc.times(sign_at(store, f, d)?))
        }),
        Node::Add(terms) => {
            let first = sign_at(store, *terms.first()?, d)?;
            terms
                .iter()
                .all(|&t| sign_at(store, t, d) == Some(first))
                .then_some(first)
        }
        Node::Pow(base, exponent) => {
            let base_sign = sign_at(store, *base, d)?;
            match (base_sign, store.as_num(*exponent)) {
                (Sign::Positive, _) => Some(Sign::Positive),
                (Sign::Negative, Some(Num::Rat(k, 1))) => Some(if k % 2 == 0 {
                    Sign::Positive
                } else {
                    Sign::Negative
                }),
                _ => None,
            }
        }
        Node::Call(Fun::Exp, _) => Some(Sign::Positive),
        Node::Call(..) => None,
    }
}

/// `e` with `(a^p)^q` written `a^(p*q)` where `a` is positive by its
/// declared value (`sqrt(a^2)` → `a`), and whether anything changed.
pub fn with_declared_signs(store: &mut Store, e: Id) -> (Id, bool) {
    let mut changed = false;
    let rewritten = rewrite(store, e, 0, &mut changed);
    if changed {
        (store.simplify(rewritten), true)
    } else {
        (e, false)
    }
}

fn rewrite(store: &mut Store, e: Id, depth: usize, changed: &mut bool) -> Id {
    if depth > MAX_DEPTH {
        return e;
    }
    let d = depth + 1;
    match store.node(e) {
        Node::Num(_) | Node::Sym(_) => e,
        Node::Add(terms) => {
            let terms = terms.to_vec();
            let new: Vec<Id> = terms
                .iter()
                .map(|&t| rewrite(store, t, d, changed))
                .collect();
            if new == terms { e } else { store.add(&new) }
        }
        Node::Mul(factors) => {
            let factors = factors.to_vec();
            let new: Vec<Id> = factors
                .iter()
                .map(|&f| rewrite(store, f, d, changed))
                .collect();
            if new == factors { e } else { store.mul(&new) }
        }
        Node::Call(fun, arg) => {
            let (fun, arg) = (*fun, *arg);
            let new = rewrite(store, arg, d, changed);
            if new == arg { e } else { store.call(fun, new) }
        }
        Node::Pow(base, exponent) => {
            let (base, exponent) = (*base, *exponent);
            let base = rewrite(store, base, d, changed);
            if let Node::Pow(inner, p) = store.node(base) {
                let (inner, p) = (*inner, *p);
                if sign_of(store, inner) == Some(Sign::Positive) {
                    *changed = true;
                    let power = store.mul(&[p, exponent]);
                    return store.pow(inner, power);
                }
            }
            store.pow(base, exponent)
        }
    }
}
