//! Simplification: expansion followed by the trigonometric identities
//! sin² + cos² = 1, cos a cos b ± sin a sin b = cos(a ∓ b) and
//! sin a cos b ∓ cos a sin b = sin(a ∓ b); and the collected, factored form
//! in which equations are printed (`(m + m_s/3)*x''`). Every rewrite here is
//! an identity: it never changes a value.

use super::number::Num;
use super::store::{Fun, FxMap, Id, Node, Shape, Store};

/// Which identities may apply to the terms of a sum ([`Store::trig_patterns`]).
#[derive(Clone, Copy, Default)]
struct TrigPatterns {
    /// Some term has a cos(a)^n, n ≥ 2.
    cos_square: bool,
    /// Some term has two sin or cos factors to the power one.
    two_angles: bool,
}

impl TrigPatterns {
    const ALL: TrigPatterns = TrigPatterns {
        cos_square: true,
        two_angles: true,
    };

    fn or(self, other: TrigPatterns) -> TrigPatterns {
        TrigPatterns {
            cos_square: self.cos_square || other.cos_square,
            two_angles: self.two_angles || other.two_angles,
        }
    }
}

/// A term of an expanded sum: coefficient and (base, exponent) factors.
struct Term {
    coefficient: Num,
    factors: Vec<(Id, Id)>,
}

impl Store {
    /// Expands and applies the trigonometric identities until nothing changes.
    pub fn simplify(&mut self, e: Id) -> Id {
        if let Some(&done) = self.simplify_cache.get(&e) {
            return done;
        }
        let r = self.simplify_uncached(e);
        self.simplify_cache.insert(e, r);
        self.simplify_cache.insert(r, r);
        r
    }

    fn simplify_uncached(&mut self, e: Id) -> Id {
        self.simplify_passes(e, true)
    }

    /// [`Store::simplify`] without its memo and shortcuts: the whole
    /// expansion walk ([`Store::expand_by_walk`]) and every pass of the
    /// identities over every term. The slower reference of the property tests.
    #[doc(hidden)]
    pub fn simplify_by_walk(&mut self, e: Id) -> Id {
        self.simplify_passes(e, false)
    }

    /// Expansion, then passes of the identities and expansion until nothing
    /// changes; with `shortcut`, expand's and the passes' shortcuts.
    fn simplify_passes(&mut self, e: Id, shortcut: bool) -> Id {
        let expand = |store: &mut Store, x: Id| {
            if shortcut {
                store.expand(x)
            } else {
                store.expand_by_walk(x)
            }
        };
        let mut current = expand(self, e);
        for _ in 0..8 {
            let next = self.trig_pass(current, shortcut);
            let next = expand(self, next);
            if next == current {
                break;
            }
            current = next;
        }
        current
    }

    fn split_term(&mut self, t: Id) -> Term {
        let (coefficient, rest) = self.split_coefficient(t);
        let factors = match self.node(rest) {
            Node::Mul(xs) => xs.iter().map(|&x| self.base_exponent(x)).collect(),
            Node::Num(_) => Vec::new(),
            _ => vec![self.base_exponent(rest)],
        };
        Term {
            coefficient,
            factors,
        }
    }

    fn base_exponent(&self, x: Id) -> (Id, Id) {
        match self.node(x) {
            Node::Pow(b, e) => (*b, *e),
            _ => (x, self.one()),
        }
    }

    fn integer_exponent(&self, e: Id) -> Option<i64> {
        self.as_num(e).and_then(Num::as_integer)
    }

    /// The function and argument of a factor base `f(a)`.
    fn trig_base(&self, base: Id) -> Option<(Fun, Id)> {
        match self.node(base) {
            Node::Call(f @ (Fun::Sin | Fun::Cos), a) => Some((*f, *a)),
            _ => None,
        }
    }

    /// term / (the given bases to the given integer powers), as (coefficient, rest).
    fn divide_out(&mut self, t: Id, bases: &[(Id, i64)]) -> (Num, Id) {
        if let Some(split) = self.divide_exactly(t, bases) {
            return split;
        }
        let mut factors = vec![t];
        for &(b, n) in bases {
            factors.push(self.powi(b, -n));
        }
        let q = self.mul(&factors);
        self.split_coefficient(q)
    }

    /// One pass of the identities over a sum (and inside function arguments).
    /// With `shortcut`, an identity none of whose patterns occurs in a term
    /// ([`Store::trig_patterns`]) is not tried: its pass would give the
    /// terms back as they are.
    fn trig_pass(&mut self, e: Id, shortcut: bool) -> Id {
        let before = self.terms(e);
        let terms: Vec<Id> = before
            .iter()
            .map(|&t| self.simplify_arguments(t, shortcut))
            .collect();
        let patterns = if shortcut {
            terms
                .iter()
                .fold(TrigPatterns::default(), |p, &t| p.or(self.trig_patterns(t)))
        } else {
            TrigPatterns::ALL
        };
        let terms = if patterns.cos_square {
            self.pythagoras(&terms)
        } else {
            terms
        };
        let terms = if patterns.two_angles || patterns.cos_square {
            // Pythagoras may have made new products of two angles.
            self.angle_sums(&terms)
        } else {
            terms
        };
        if terms == before && self.is_plain_sum(e) {
            // No identity applied: the sum is unchanged.
            return e;
        }
        self.add(&terms)
    }

    /// What in a term the identities look for, without splitting it: a
    /// cos(a)^n with an integer n ≥ 2 (Pythagoras starts from those), and
    /// how many sin(a) and cos(a) factors to the power one (the angle sums
    /// need two).
    fn trig_patterns(&self, t: Id) -> TrigPatterns {
        let mut patterns = TrigPatterns::default();
        let mut ones = 0;
        let mut look = |x: Id| {
            let (base, exponent) = self.base_exponent(x);
            match self.node(base) {
                Node::Call(Fun::Sin | Fun::Cos, _) if exponent == self.one() => ones += 1,
                Node::Call(Fun::Cos, _)
                    if self.integer_exponent(exponent).is_some_and(|n| n >= 2) =>
                {
                    patterns.cos_square = true;
                }
                _ => {}
            }
        };
        self.factor_list(&t).iter().for_each(|&x| look(x));
        patterns.two_angles = ones >= 2;
        patterns
    }

    /// Simplifies the arguments of the functions in a term. With `shortcut`,
    /// an argument flagged expanded ([`Store::is_expanded`]) is known to stay.
    fn simplify_arguments(&mut self, t: Id, shortcut: bool) -> Id {
        let changes = |store: &Store, x: Id| {
            store.is_call_on_sum(x) && !(shortcut && store.call_on_expanded(x))
        };
        let has_call_on_sum = match self.node(t) {
            Node::Mul(xs) => xs.iter().any(|&x| changes(self, x)),
            _ => changes(self, t),
        };
        if !has_call_on_sum {
            // Nothing to expand: the term as it is (no split, no allocation).
            return t;
        }
        let term = self.split_term(t);
        let bases: Vec<Id> = term
            .factors
            .iter()
            .map(|&(b, _)| match self.shape(b) {
                Shape::Call(f, a) if matches!(self.node(a), Node::Add(_)) => {
                    let a2 = self.expand(a);
                    // Every call node is what `call` made of its argument,
                    // so an unchanged argument gives the same node.
                    if a2 == a { b } else { self.call(f, a2) }
                }
                _ => b,
            })
            .collect();
        if bases
            .iter()
            .zip(&term.factors)
            .all(|(&b2, &(b, _))| b2 == b)
        {
            return t;
        }
        let mut factors = Vec::with_capacity(term.factors.len() + 1);
        for (&b2, &(_, x)) in bases.iter().zip(&term.factors) {
            factors.push(self.pow(b2, x));
        }
        let c = self.num(term.coefficient);
        factors.push(c);
        self.mul(&factors)
    }

    /// A factor that is a function of an argument flagged expanded, or a power of one.
    fn call_on_expanded(&self, x: Id) -> bool {
        let (base, _) = self.base_exponent(x);
        matches!(self.node(base), Node::Call(_, a) if self.is_expanded(*a))
    }

    /// A factor that is a function of a sum, or a power of one.
    fn is_call_on_sum(&self, x: Id) -> bool {
        let (base, _) = self.base_exponent(x);
        matches!(self.node(base), Node::Call(_, a) if matches!(self.node(*a), Node::Add(_)))
    }

    /// c·R·sin²a + c'·R·cos²a → (c' − c)·R·cos²a + c·R (and R when c = c').
    fn pythagoras(&mut self, terms: &[Id]) -> Vec<Id> {
        let mut cos_squares: FxMap<(Id, Id), usize> = FxMap::default();
        for (i, &t) in terms.iter().enumerate() {
            for (b, a) in self.squared_factors(t, Fun::Cos) {
                let (_, rest) = self.divide_out(t, &[(b, 2)]);
                cos_squares.entry((rest, a)).or_insert(i);
            }
        }
        if cos_squares.is_empty() {
            return terms.to_vec();
        }
        let mut used = vec![false; terms.len()];
        let mut replacements = Vec::new();
        for (i, &t) in terms.iter().enumerate() {
            if used[i] {
                continue;
            }
            for (b, a) in self.squared_factors(t, Fun::Sin) {
                let (c_sin, rest) = self.divide_out(t, &[(b, 2)]);
                let Some(&j) = cos_squares.get(&(rest, a)) else {
                    continue;
                };
                if j == i || used[j] {
                    continue;
                }
                let cos_b = self.call(Fun::Cos, a);
                let (c_cos, _) = self.divide_out(terms[j], &[(cos_b, 2)]);
                used[i] = true;
                used[j] = true;
                // c_sin·R·sin² + c_cos·R·cos² = c_sin·R + (c_cos − c_sin)·R·cos²
                replacements.push(self.scale(c_sin, rest));
                let diff = c_cos.add(c_sin.neg());
                if !diff.is_zero() {
                    let cos2 = self.powi(cos_b, 2);
                    let r = self.mul2(rest, cos2);
                    replacements.push(self.scale(diff, r));
                }
                break;
            }
        }
        let mut out: Vec<Id> = terms
            .iter()
            .zip(&used)
            .filter(|(_, u)| !**u)
            .map(|(t, _)| *t)
            .collect();
        out.extend(replacements);
        out
    }

    /// The factors of a term as they are stored: a product's children (its
    /// coefficient first), or the term itself.
    fn factor_list<'a>(&'a self, t: &'a Id) -> &'a [Id] {
        match self.node(*t) {
            Node::Mul(xs) => xs,
            _ => std::slice::from_ref(t),
        }
    }

    /// The factors f(a)^n of a term with an integer n ≥ 2, as (f(a), a), in
    /// the order of the term's factors (what the split term lists; read
    /// from the node, so a term without one allocates nothing).
    fn squared_factors(&self, t: Id, f: Fun) -> Vec<(Id, Id)> {
        self.factor_list(&t)
            .iter()
            .filter_map(|&x| {
                let (b, n) = self.base_exponent(x);
                match self.node(b) {
                    Node::Call(g, a)
                        if *g == f && self.integer_exponent(n).is_some_and(|n| n >= 2) =>
                    {
                        Some((b, *a))
                    }
                    _ => None,
                }
            })
            .collect()
    }

    /// The sin(a) and cos(a) factors of a term to the power one, as (f, a,
    /// f(a)), in the order of its factors (what the split term lists).
    fn angle_factors(&self, t: Id) -> Vec<(Fun, Id, Id)> {
        self.factor_list(&t)
            .iter()
            .filter_map(|&x| {
                let (b, n) = self.base_exponent(x);
                if n != self.one() {
                    return None;
                }
                self.trig_base(b).map(|(f, a)| (f, a, b))
            })
            .collect()
    }

    /// Products of sin and cos of two different angles with matching partners
    /// combine into sin or cos of the sum or difference.
    fn angle_sums(&mut self, terms: &[Id]) -> Vec<Id> {
        #[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
        enum Pair {
            CosCos,
            SinSin,
            SinCos,
        }
        /// (kind, the rest of the term, first angle, second angle)
        type Key = (Pair, Id, Id, Id);
        // Every term's candidates, one list (term i's from starts[i]), and
        // the same as (key, term index, coefficient) sorted by key, in term
        // order within a key: flat, as T's 44 000 terms make one each.
        let mut candidates: Vec<(Key, Num)> = Vec::with_capacity(terms.len());
        let mut starts: Vec<usize> = Vec::with_capacity(terms.len() + 1);
        let mut by_key: Vec<(Key, usize, Num)> = Vec::with_capacity(terms.len());
        for (i, &t) in terms.iter().enumerate() {
            starts.push(candidates.len());
            let trig = self.angle_factors(t);
            for p in 0..trig.len() {
                for q in (p + 1)..trig.len() {
                    let (f1, a1, b1) = trig[p];
                    let (f2, a2, b2) = trig[q];
                    if a1 == a2 {
                        continue;
                    }
                    let (c, rest) = self.divide_out(t, &[(b1, 1), (b2, 1)]);
                    let (lo, hi) = if self.cmp_structure(a1, a2).is_lt() {
                        (a1, a2)
                    } else {
                        (a2, a1)
                    };
                    let key = match (f1, f2) {
                        (Fun::Cos, Fun::Cos) => (Pair::CosCos, rest, lo, hi),
                        (Fun::Sin, Fun::Sin) => (Pair::SinSin, rest, lo, hi),
                        // (sin argument, cos argument)
                        (Fun::Sin, Fun::Cos) => (Pair::SinCos, rest, a1, a2),
                        _ => (Pair::SinCos, rest, a2, a1),
                    };
                    candidates.push((key, c));
                    by_key.push((key, i, c));
                }
            }
        }
        starts.push(candidates.len());
        // Stable: a key's entries stay in the order the terms came.
        by_key.sort_by_key(|e| e.0);
        let mut used = vec![false; terms.len()];
        let mut out = Vec::new();
        for i in 0..terms.len() {
            if used[i] {
                continue;
            }
            let mut done = false;
            for &((pair, rest, a, b), c) in &candidates[starts[i]..starts[i + 1]] {
                let partner_key = match pair {
                    Pair::CosCos => (Pair::SinSin, rest, a, b),
                    Pair::SinSin => (Pair::CosCos, rest, a, b),
                    Pair::SinCos => (Pair::SinCos, rest, b, a),
                };
                let first = by_key.partition_point(|e| e.0 < partner_key);
                let found = by_key[first..]
                    .iter()
                    .take_while(|e| e.0 == partner_key)
                    .map(|&(_, j, c2)| (j, c2))
                    .find(|&(j, c2)| j != i && !used[j] && (c2 == c || c2 == c.neg()));
                let Some((j, c2)) = found else { continue };
                let same = c2 == c;
                // The combined form's coefficient belongs to the cos·cos or the
                // sin(a)·cos(b) term with a before b, so the result reads sin(a − b).
                let a_first = self.cmp_structure(a, b).is_lt();
                let (lead_c, fun, plus) = match pair {
                    Pair::CosCos => (c, Fun::Cos, !same),
                    Pair::SinSin => (c2, Fun::Cos, !same),
                    Pair::SinCos => {
                        if a_first {
                            (c, Fun::Sin, same)
                        } else {
                            (c2, Fun::Sin, same)
                        }
                    }
                };
                let (lo, hi) = if a_first { (a, b) } else { (b, a) };
                let angle = if plus {
                    self.add2(lo, hi)
                } else {
                    self.sub(lo, hi)
                };
                let f = self.call(fun, angle);
                let r = self.mul2(rest, f);
                out.push(self.scale(lead_c, r));
                used[i] = true;
                used[j] = true;
                done = true;
                break;
            }
            if !done {
                out.push(terms[i]);
                used[i] = true;
            }
        }
        out
    }

    /// Groups the terms of an expanded sum by their motion part (the factors
    /// holding coordinates, velocities, accelerations or time) and factors
    /// each group's constant coefficient: `m*x'' + m_s*x''/3` → `(m + m_s/3)*x''`.
    pub fn collect_motion(&mut self, e: Id) -> Id {
        let mut groups: Vec<(Id, Vec<Id>)> = Vec::new();
        let mut where_: FxMap<Id, usize> = FxMap::default();
        for t in self.terms(e) {
            let (c, rest) = self.split_coefficient(t);
            let factors = match self.node(rest) {
                Node::Mul(xs) => xs.to_vec(),
                Node::Num(_) => Vec::new(),
                _ => vec![rest],
            };
            let (constant, motion): (Vec<Id>, Vec<Id>) =
                factors.into_iter().partition(|&f| self.is_constant(f));
            let motion = self.mul(&motion);
            let mut coefficient = constant;
            coefficient.push(self.num(c));
            let coefficient = self.mul(&coefficient);
            match where_.get(&motion) {
                Some(&g) => groups[g].1.push(coefficient),
                None => {
                    where_.insert(motion, groups.len());
                    groups.push((motion, vec![coefficient]));
                }
            }
        }
        let mut out = Vec::with_capacity(groups.len());
        for (motion, coefficients) in groups {
            let sum = self.add(&coefficients);
            let mut factors = self.factor_common(sum);
            factors.push(motion);
            out.push(self.mul(&factors));
        }
        self.add(&out)
    }

    /// The common factors of a sum's terms and the remaining sum, as factors
    /// to multiply: `2*a*l^2 + 4*b*l` → `[2, l, a*l + 2*b]`.
    pub fn factor_common(&mut self, sum: Id) -> Vec<Id> {
        let terms = self.terms(sum);
        if terms.len() < 2 {
            return vec![sum];
        }
        let split: Vec<Term> = terms.iter().map(|&t| self.split_term(t)).collect();
        // Numeric gcd over exact coefficients.
        let mut numeric = None;
        if split.iter().all(|t| t.coefficient.is_exact()) {
            // The leading term's coefficient (negated when every term is
            // negative), taken out only when no remaining coefficient gets a
            // new denominator: `J/2 + m*r^2/2` → `(J + m*r^2)/2`,
            // `m/2 + m_s/6` → `(m + m_s/3)/2`, but `m + m_s/3` stays.
            let lead = self.display_lead(&terms).unwrap_or(terms[0]);
            let lead_c = split[terms.iter().position(|&t| t == lead).unwrap_or(0)].coefficient;
            let all_negative = split.iter().all(|t| t.coefficient.is_negative());
            let magnitude = if lead_c.is_negative() {
                lead_c.neg()
            } else {
                lead_c
            };
            let g = if all_negative {
                magnitude.neg()
            } else {
                magnitude
            };
            let keeps_denominators = g.recip().is_some_and(|r| {
                split
                    .iter()
                    .all(|t| match (t.coefficient, t.coefficient.mul(r)) {
                        (Num::Rat(_, q), Num::Rat(_, q2)) => q % q2 == 0,
                        _ => false,
                    })
            });
            if keeps_denominators && !g.is_one() && !g.is_zero() {
                numeric = Some(g);
            }
        }
        let mut common: Vec<(Id, Num)> = Vec::new();
        for &(b, x) in &split[0].factors {
            let Some(mut least) = self.as_num(x).filter(|n| !n.is_negative()) else {
                continue;
            };
            let mut everywhere = true;
            for t in &split[1..] {
                match t
                    .factors
                    .iter()
                    .find(|f| f.0 == b)
                    .and_then(|f| self.as_num(f.1))
                {
                    Some(n) if !n.is_negative() => {
                        if n.total_cmp(least).is_lt() {
                            least = n;
                        }
                    }
                    _ => {
                        everywhere = false;
                        break;
                    }
                }
            }
            if everywhere {
                common.push((b, least));
            }
        }
        if numeric.is_none() && common.is_empty() {
            return vec![sum];
        }
        let mut divisor = Vec::new();
        let mut result = Vec::new();
        if let Some(g) = numeric {
            result.push(self.num(g));
            if let Some(r) = g.recip() {
                divisor.push(self.num(r));
            }
        }
        for &(b, n) in &common {
            let e = self.num(n);
            result.push(self.pow(b, e));
            let ne = self.num(n.neg());
            divisor.push(self.pow(b, ne));
        }
        let inner: Vec<Id> = terms
            .iter()
            .map(|&t| {
                let mut fs = divisor.clone();
                fs.push(t);
                self.mul(&fs)
            })
            .collect();
        result.push(self.add(&inner));
        result
    }
}

#[cfg(test)]
mod tests {
    use crate::symbolic::{Fun, Store};

    /// `squared_factors` and `angle_factors` read from the node what
    /// filtering the split term gives (the way Pythagoras and the angle
    /// sums found their factors before).
    #[test]
    fn squared_factors_are_the_split_terms_squares() {
        let mut store = Store::new();
        store.constant("a", 1.3);
        store.coordinate("x");
        store.coordinate("y");
        for text in [
            "3*a*sin(x)^2*cos(y)^3*x'",
            "sin(x)^2",
            "-cos(x - y)^2/2",
            "cos(x)*sin(y)^(1/2)*sin(x)^4",
            "a*cos(x)^2*cos(y)^2*sin(x)^2*sin(y)^3",
            "x'^2",
            "7",
            "sin(x)",
            "2*a*cos(x)*cos(y)*sin(x - y)*x'*y'",
        ] {
            let t = store.parse(text).expect("parses");
            for f in [Fun::Sin, Fun::Cos] {
                let split = store.split_term(t);
                let expected: Vec<_> = split
                    .factors
                    .iter()
                    .filter_map(
                        |&(b, x)| match (store.trig_base(b), store.integer_exponent(x)) {
                            (Some((g, a)), Some(n)) if g == f && n >= 2 => Some((b, a)),
                            _ => None,
                        },
                    )
                    .collect();
                assert_eq!(store.squared_factors(t, f), expected, "{text}");
            }
            // And angle_factors what the angle sums filtered the split term for.
            let split = store.split_term(t);
            let one = store.one();
            let expected: Vec<_> = split
                .factors
                .iter()
                .filter(|(_, x)| *x == one)
                .filter_map(|&(b, _)| store.trig_base(b).map(|(f, a)| (f, a, b)))
                .collect();
            assert_eq!(store.angle_factors(t), expected, "{text}");
        }
    }
}
