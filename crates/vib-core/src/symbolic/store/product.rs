//! Products that need no sorting: a canonical product times one more
//! factor whose base is new to it, a canonical product without one of its
//! factors, and a term divided by factors it holds. Both are the node [`Store::mul`] makes of the same factors
//! (its sorts put the factors where these put them), found without
//! flattening, grouping by base and sorting again; the expansion of
//! products of sums and the partials of products make most products so.

use super::*;

impl Store {
    /// `a · b` when one is a product with an exact coefficient and the
    /// other a single factor (no number, product or 0^(negative)) whose base
    /// is in no factor of the product, or both are single factors of
    /// different bases: the product with the factor put in its place.
    /// None otherwise ([`Store::mul`] then sorts).
    pub(crate) fn mul_in_place(&mut self, a: Id, b: Id) -> Option<Id> {
        let (product, factor) = match (self.packed(a), self.packed(b)) {
            (Packed::Mul(..), Packed::Mul(..)) => return None,
            (Packed::Mul(..), _) => (a, b),
            (_, Packed::Mul(..)) => (b, a),
            _ => {
                if !self.single_factor(a) || !self.single_factor(b) {
                    return None;
                }
                let (x, y) = (self.base_and_exponent(a).0, self.base_and_exponent(b).0);
                if x == y {
                    return None;
                }
                let pair = if self.cmp_structure(a, b).is_lt() {
                    [a, b]
                } else {
                    [b, a]
                };
                return Some(self.intern_list(false, &pair));
            }
        };
        if !self.single_factor(factor) {
            return None;
        }
        let Packed::Mul(start, len) = self.packed(product) else {
            return None;
        };
        let base = self.base_and_exponent(factor).0;
        let mut children = std::mem::take(&mut self.list_scratch);
        children.clear();
        let mut placed = false;
        let mut fits = true;
        for k in start..start + len {
            let x = self.children[k as usize];
            match self.packed(x) {
                // A float coefficient is multiplied in value order by `mul`: leave it to it.
                Packed::Num(i) if !self.nums[i as usize].is_exact() => fits = false,
                Packed::Num(_) => {}
                _ => {
                    // A shared base combines; a 0^(negative) absorbs the
                    // product (`scale` can leave one in a product).
                    let x_base = self.base_and_exponent(x).0;
                    if x_base == base || x_base == ZERO {
                        fits = false;
                    }
                    if !placed && self.cmp_structure(factor, x).is_lt() {
                        children.push(factor);
                        placed = true;
                    }
                }
            }
            if !fits {
                break;
            }
            children.push(x);
        }
        let result = fits.then(|| {
            if !placed {
                children.push(factor);
            }
            self.intern_list(false, &children)
        });
        self.list_scratch = children;
        result
    }

    /// The product of the factors of a product but its `k`-th: when its
    /// coefficient is exact, at least two other factors stay and none is a
    /// 0^(negative), the list without it (it was sorted); [`Store::mul`]
    /// of the rest otherwise.
    pub fn product_without(&mut self, product: Id, k: usize) -> Id {
        let Packed::Mul(start, len) = self.packed(product) else {
            return ONE;
        };
        let mut children = std::mem::take(&mut self.list_scratch);
        children.clear();
        let xs = self.span(start, len);
        let coefficient = match self.node(xs[0]) {
            Node::Num(n) => Some(*n),
            _ => None,
        };
        let others = len as usize - 1 - usize::from(coefficient.is_some());
        children.extend(
            xs.iter()
                .enumerate()
                .filter(|&(i, _)| i != k)
                .map(|(_, &x)| x),
        );
        let absorbing = children
            .iter()
            .any(|&x| self.base_and_exponent(x).0 == ZERO);
        let result = if others >= 2 && coefficient.is_none_or(Num::is_exact) && !absorbing {
            self.intern_list(false, &children)
        } else {
            let rest = children.clone();
            self.mul(&rest)
        };
        self.list_scratch = children;
        result
    }

    /// A term divided by factors it holds exactly, as (coefficient, rest):
    /// when each base of `bases` (a symbol, a sum or a call other than exp)
    /// is a factor of `t` to exactly that integer power, the bases distinct
    /// and the coefficient exact, the rest is the
    /// list of the other factors (what [`Store::split_coefficient`] of
    /// `mul(t, b^-n, …)` gives, without making that product). None
    /// otherwise, and when the one factor left is a sum (which `mul` would
    /// scale term by term).
    pub fn divide_exactly(&mut self, t: Id, bases: &[(Id, i64)]) -> Option<(Num, Id)> {
        let mut children = std::mem::take(&mut self.list_scratch);
        children.clear();
        let found = self.divide_into(t, bases, &mut children);
        let result = found.and_then(|coefficient| match children.len() {
            0 => Some((coefficient, ONE)),
            1 if matches!(self.packed(children[0]), Packed::Add(..)) => None,
            1 => Some((coefficient, children[0])),
            _ => Some((coefficient, self.intern_list(false, &children))),
        });
        self.list_scratch = children;
        result
    }

    /// The coefficient of `t` and, into `children`, its factors but the
    /// divided ones, if [`Store::divide_exactly`] applies.
    fn divide_into(&self, t: Id, bases: &[(Id, i64)], children: &mut Vec<Id>) -> Option<Num> {
        let factors = match self.node(t) {
            Node::Mul(xs) => xs,
            Node::Num(_) => return None,
            _ => std::slice::from_ref(&t),
        };
        let mut coefficient = Num::ONE;
        let mut divided = 0;
        for &x in factors {
            if let Node::Num(n) = self.node(x) {
                if !n.is_exact() {
                    return None;
                }
                coefficient = *n;
                continue;
            }
            let (base, exponent) = self.base_and_exponent(x);
            if base == ZERO {
                return None;
            }
            match bases.iter().filter(|&&(b, _)| b == base).count() {
                0 => children.push(x),
                // b^-n is a power of b only for these bases (`pow` folds
                // numbers, distributes over products, multiplies the
                // exponent of a power and moves it into exp's argument).
                1 if !matches!(
                    self.packed(base),
                    Packed::Sym(_) | Packed::Add(..) | Packed::Call(..)
                ) || matches!(self.packed(base), Packed::Call(Fun::Exp, _)) =>
                {
                    return None;
                }
                1 => {
                    let n = bases.iter().find(|&&(b, _)| b == base).map(|p| p.1);
                    let power = self.as_num(exponent).and_then(Num::as_integer);
                    if power.is_none() || power != n {
                        return None;
                    }
                    divided += 1;
                }
                _ => return None,
            }
        }
        (divided == bases.len()).then_some(coefficient)
    }

    /// Not a number or a product, nor 0^(negative) (which absorbs a product).
    fn single_factor(&self, x: Id) -> bool {
        !matches!(self.packed(x), Packed::Num(_) | Packed::Mul(..))
            && self.base_and_exponent(x).0 != ZERO
    }
}
