//! Calculus on the store: partial derivatives, the total time derivative by
//! the chain rule over coordinates and velocities, substitution and
//! expansion of products and integer powers of sums.

use super::number::Num;
use super::store::{Fun, FxMap, Id, Mask, Node, Shape, Store, SymId, SymKind};

/// Products of sums larger than this many terms are left unexpanded, so a
/// pathological input cannot exhaust memory.
pub const EXPANSION_LIMIT: usize = 200_000;

impl Store {
    /// ∂e/∂s.
    pub fn diff(&mut self, e: Id, s: SymId) -> Id {
        // The cache lives in the store: with shared subterms a derivative
        // once taken never needs taking again.
        let mut memo = std::mem::take(&mut self.diff_cache);
        let d = self.diff_memo(e, s, &mut memo);
        self.diff_cache = memo;
        d
    }

    fn diff_memo(&mut self, e: Id, s: SymId, memo: &mut FxMap<(Id, SymId), Id>) -> Id {
        if !self.may_depend(e, s) {
            return self.zero();
        }
        if let Some(&d) = memo.get(&(e, s)) {
            return d;
        }
        let d = match self.shape(e) {
            Shape::Num(_) => self.zero(),
            Shape::Sym(x) => {
                if x == s {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Shape::Add(xs) => {
                let ds: Vec<Id> = self.map_children(xs, |store, x| store.diff_memo(x, s, memo));
                self.add(&ds)
            }
            Shape::Mul(xs) => {
                let mut terms = Vec::new();
                for i in 0..xs.len() {
                    let di = self.diff_memo(self.child(xs, i), s, memo);
                    if di == self.zero() {
                        continue;
                    }
                    let mut factors: Vec<Id> = self.list(xs).to_vec();
                    factors[i] = di;
                    terms.push(self.mul(&factors));
                }
                self.add(&terms)
            }
            Shape::Pow(b, x) => {
                let db = self.diff_memo(b, s, memo);
                let dx = self.diff_memo(x, s, memo);
                let mut terms = Vec::new();
                if db != self.zero() {
                    // x * b^(x-1) * b'
                    let m1 = self.minus_one();
                    let x1 = self.add2(x, m1);
                    let p = self.pow(b, x1);
                    terms.push(self.mul(&[x, p, db]));
                }
                if dx != self.zero() {
                    // b^x * ln(b) * x'
                    let lnb = self.call(Fun::Ln, b);
                    terms.push(self.mul(&[e, lnb, dx]));
                }
                self.add(&terms)
            }
            Shape::Call(f, a) => {
                let da = self.diff_memo(a, s, memo);
                let outer = self.function_derivative(f, a);
                self.mul2(outer, da)
            }
        };
        memo.insert((e, s), d);
        d
    }

    /// f'(a) for an elementary function.
    pub(crate) fn function_derivative(&mut self, f: Fun, a: Id) -> Id {
        let one = self.one();
        match f {
            Fun::Sin => self.call(Fun::Cos, a),
            Fun::Cos => {
                let s = self.call(Fun::Sin, a);
                self.neg(s)
            }
            Fun::Tan => {
                let c = self.call(Fun::Cos, a);
                self.powi(c, -2)
            }
            Fun::Asin | Fun::Acos => {
                let a2 = self.powi(a, 2);
                let r = self.sub(one, a2);
                let half = self.rational(-1, 2);
                let d = self.pow(r, half);
                if f == Fun::Acos { self.neg(d) } else { d }
            }
            Fun::Atan => {
                let a2 = self.powi(a, 2);
                let r = self.add2(one, a2);
                self.powi(r, -1)
            }
            Fun::Sinh => self.call(Fun::Cosh, a),
            Fun::Cosh => self.call(Fun::Sinh, a),
            Fun::Tanh => {
                let c = self.call(Fun::Cosh, a);
                self.powi(c, -2)
            }
            Fun::Exp => self.call(Fun::Exp, a),
            Fun::Ln => self.powi(a, -1),
            Fun::Abs => self.call(Fun::Sign, a),
            // sign is piecewise constant: its derivative is 0 where it exists.
            Fun::Sign => self.zero(),
        }
    }

    /// d/dt by the chain rule: Σ ∂e/∂q·q' + ∂e/∂q'·q'' + ∂e/∂t.
    /// The partials come from one [`Store::gradient`] walk.
    pub fn time_derivative(&mut self, e: Id) -> Id {
        let coordinates = self.coordinates().to_vec();
        let mut wrt: Vec<SymId> = coordinates.iter().flat_map(|c| [c[0], c[1]]).collect();
        let time = self.time_if_used();
        wrt.extend(time);
        let partials = self.gradient(e, &wrt);
        let mut terms = Vec::new();
        for (k, [_, v, a]) in coordinates.into_iter().enumerate() {
            let dq = partials[2 * k];
            if dq != self.zero() {
                let vn = self.sym(v);
                terms.push(self.mul2(dq, vn));
            }
            let dv = partials[2 * k + 1];
            if dv != self.zero() {
                let an = self.sym(a);
                terms.push(self.mul2(dv, an));
            }
        }
        if time.is_some()
            && let Some(&dt) = partials.last()
        {
            terms.push(dt);
        }
        self.add(&terms)
    }

    /// Replaces symbols by expressions everywhere in `e`.
    pub fn substitute(&mut self, e: Id, map: &FxMap<SymId, Id>) -> Id {
        let mask = map.keys().fold(0, |m, &s| m | self.symbol_bit(s));
        let mut memo = FxMap::default();
        self.substitute_memo(e, map, mask, &mut memo)
    }

    fn substitute_memo(
        &mut self,
        e: Id,
        map: &FxMap<SymId, Id>,
        mask: Mask,
        memo: &mut FxMap<Id, Id>,
    ) -> Id {
        if self.mask(e) & mask == 0 {
            return e;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.shape(e) {
            Shape::Num(_) => e,
            Shape::Sym(s) => map.get(&s).copied().unwrap_or(e),
            Shape::Add(xs) => {
                let ys: Vec<Id> =
                    self.map_children(xs, |store, x| store.substitute_memo(x, map, mask, memo));
                self.add(&ys)
            }
            Shape::Mul(xs) => {
                let ys: Vec<Id> =
                    self.map_children(xs, |store, x| store.substitute_memo(x, map, mask, memo));
                self.mul(&ys)
            }
            Shape::Pow(b, x) => {
                let b2 = self.substitute_memo(b, map, mask, memo);
                let x2 = self.substitute_memo(x, map, mask, memo);
                self.pow(b2, x2)
            }
            Shape::Call(f, a) => {
                let a2 = self.substitute_memo(a, map, mask, memo);
                self.call(f, a2)
            }
        };
        memo.insert(e, r);
        r
    }

    /// Replaces every occurrence of the subexpression `from` by `to`.
    pub fn replace(&mut self, e: Id, from: Id, to: Id) -> Id {
        let mut memo = FxMap::default();
        let mask = self.mask(from);
        self.replace_memo(e, from, to, mask, &mut memo)
    }

    fn replace_memo(
        &mut self,
        e: Id,
        from: Id,
        to: Id,
        mask: Mask,
        memo: &mut FxMap<Id, Id>,
    ) -> Id {
        if e == from {
            return to;
        }
        if self.mask(e) & mask != mask {
            return e;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.shape(e) {
            Shape::Num(_) | Shape::Sym(_) => e,
            Shape::Add(xs) => {
                let ys: Vec<Id> =
                    self.map_children(xs, |store, x| store.replace_memo(x, from, to, mask, memo));
                self.add(&ys)
            }
            Shape::Mul(xs) => {
                let ys: Vec<Id> =
                    self.map_children(xs, |store, x| store.replace_memo(x, from, to, mask, memo));
                self.mul(&ys)
            }
            Shape::Pow(b, x) => {
                let b2 = self.replace_memo(b, from, to, mask, memo);
                let x2 = self.replace_memo(x, from, to, mask, memo);
                self.pow(b2, x2)
            }
            Shape::Call(f, a) => {
                let a2 = self.replace_memo(a, from, to, mask, memo);
                self.call(f, a2)
            }
        };
        memo.insert(e, r);
        r
    }

    /// Sets every velocity and acceleration to zero (the state at rest).
    pub fn at_rest(&mut self, e: Id) -> Id {
        let zero = self.zero();
        let mut map = FxMap::default();
        for &[_, v, a] in self.coordinates() {
            map.insert(v, zero);
            map.insert(a, zero);
        }
        self.substitute(e, &map)
    }

    /// Multiplies out products of sums and positive integer powers of sums.
    pub fn expand(&mut self, e: Id) -> Id {
        let mut memo = std::mem::take(&mut self.expand_cache);
        let r = self.expand_memo(e, &mut memo);
        self.expand_cache = memo;
        r
    }

    /// The terms of a sum (a single term otherwise).
    pub fn terms(&self, e: Id) -> Vec<Id> {
        match self.node(e) {
            Node::Add(xs) => xs.to_vec(),
            _ => vec![e],
        }
    }

    /// [`Store::expand`] by the whole walk, without the [`Store::is_expanded`]
    /// shortcut and with a memo of its own: the slower reference the
    /// property tests hold the shortcut to.
    #[doc(hidden)]
    pub fn expand_by_walk(&mut self, e: Id) -> Id {
        self.expand_walk(e, &mut FxMap::default(), false)
    }

    fn expand_memo(&mut self, e: Id, memo: &mut FxMap<Id, Id>) -> Id {
        self.expand_walk(e, memo, true)
    }

    fn expand_walk(&mut self, e: Id, memo: &mut FxMap<Id, Id>, shortcut: bool) -> Id {
        if shortcut && self.is_expanded(e) {
            // What the walk below would give back unchanged, without the walk.
            return e;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.shape(e) {
            Shape::Num(_) | Shape::Sym(_) => e,
            Shape::Add(xs) => {
                let ys: Vec<Id> =
                    self.map_children(xs, |store, x| store.expand_walk(x, memo, shortcut));
                if ys == self.list(xs) && self.is_plain_sum(e) {
                    // Summing a plain sum's own terms again gives it back.
                    e
                } else {
                    self.add(&ys)
                }
            }
            Shape::Mul(xs) => {
                let ys: Vec<Id> =
                    self.map_children(xs, |store, x| store.expand_walk(x, memo, shortcut));
                if ys == self.list(xs) && !ys.iter().any(|&y| self.term_count(y) > 1) {
                    // A product without sums is expanded already.
                    e
                } else {
                    self.distribute(&ys)
                }
            }
            Shape::Pow(b, x) => {
                let b2 = self.expand_walk(b, memo, shortcut);
                let x2 = self.expand_walk(x, memo, shortcut);
                match (self.node(b2), self.as_num(x2).and_then(Num::as_integer)) {
                    (Node::Add(_), Some(n)) if (2..=32).contains(&n) => {
                        let factors = vec![b2; n as usize];
                        self.distribute(&factors)
                    }
                    _ => self.pow(b2, x2),
                }
            }
            Shape::Call(f, a) => {
                let a2 = self.expand_walk(a, memo, shortcut);
                self.call(f, a2)
            }
        };
        memo.insert(e, r);
        r
    }

    /// The number of terms of a sum (1 for anything else).
    fn term_count(&self, e: Id) -> usize {
        match self.node(e) {
            Node::Add(xs) => xs.len(),
            _ => 1,
        }
    }

    /// The product of already expanded factors, multiplied out, factor by
    /// factor with like terms collected after each sum (so powers of sums
    /// stay small).
    fn distribute(&mut self, factors: &[Id]) -> Id {
        let total: usize = factors
            .iter()
            .map(|&f| self.term_count(f))
            .try_fold(1usize, |acc, n| acc.checked_mul(n))
            .unwrap_or(usize::MAX);
        if total > EXPANSION_LIMIT {
            return self.mul(factors);
        }
        let mut acc: Vec<Id> = vec![self.one()];
        // The sum that `acc` holds the terms of, while nothing multiplied it since.
        let mut summed = None;
        for &f in factors {
            let Shape::Add(fterms) = self.shape(f) else {
                for a in acc.iter_mut() {
                    *a = self.mul2(*a, f);
                }
                summed = None;
                continue;
            };
            if acc == [self.one()] {
                // 1 times a canonical sum is that sum.
                acc = self.list(fterms).to_vec();
                summed = Some(f);
                continue;
            }
            let mut next = Vec::with_capacity(acc.len() * fterms.len());
            for &a in &acc {
                for k in 0..fterms.len() {
                    let t = self.child(fterms, k);
                    next.push(self.mul2(a, t));
                }
            }
            let sum = self.add(&next);
            acc = self.terms(sum);
            summed = Some(sum);
        }
        match summed {
            Some(sum) => sum,
            None => self.add(&acc),
        }
    }

    /// True when the expression holds a velocity or acceleration.
    pub fn has_motion(&self, e: Id) -> bool {
        self.free_symbols(e).iter().any(|&s| {
            matches!(
                self.symbol(s).kind,
                SymKind::Velocity(_) | SymKind::Acceleration(_)
            )
        })
    }

    /// Exact test: does `e` contain the symbol `s`?
    pub fn depends_on(&self, e: Id, s: SymId) -> bool {
        self.may_depend(e, s) && self.free_symbols(e).contains(&s)
    }

    /// Every symbol in `e`, sorted by id (one walk over the shared graph).
    pub fn free_symbols(&self, e: Id) -> Vec<SymId> {
        let mut seen = FxMap::default();
        let mut stack = vec![e];
        let mut found = Vec::new();
        while let Some(x) = stack.pop() {
            if self.mask(x) == 0 || seen.insert(x, ()).is_some() {
                continue;
            }
            match self.node(x) {
                Node::Num(_) => {}
                Node::Sym(s) => found.push(*s),
                Node::Add(xs) | Node::Mul(xs) => stack.extend(xs.iter().copied()),
                Node::Pow(b, y) => {
                    stack.push(*b);
                    stack.push(*y);
                }
                Node::Call(_, a) => stack.push(*a),
            }
        }
        found.sort_unstable();
        found.dedup();
        found
    }
}
