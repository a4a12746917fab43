//! The canonical constructors of the store: numbers, sums, products,
//! powers and function calls, each built in canonical form (sums and
//! products flattened, exact rational coefficients, like terms collected,
//! powers of one base merged, constants folded). A child of `store`, so it
//! reaches the arena and the interning directly.

use super::*;

impl Store {
    /// A number.
    pub fn num(&mut self, n: Num) -> Id {
        let n = match n {
            Num::Float(x) if x.fract() == 0.0 && x.abs() < 1e15 => Num::Rat(x as i64, 1),
            other => other,
        };
        self.intern_num(n)
    }

    /// An integer.
    pub fn int(&mut self, n: i64) -> Id {
        self.num(Num::int(n))
    }

    /// `num/den` exactly (a zero denominator gives a float infinity).
    pub fn rational(&mut self, num: i64, den: i64) -> Id {
        let n = Num::ratio(num, den).unwrap_or(Num::Float(f64::INFINITY));
        self.num(n)
    }

    /// Splits a term into its numeric coefficient and the rest: `3*x*y` → (3, x*y).
    pub fn split_coefficient(&mut self, id: Id) -> (Num, Id) {
        match self.packed(id) {
            Packed::Num(i) => (self.nums[i as usize], ONE),
            Packed::Mul(start, len) => {
                let first = self.children[start as usize];
                let Packed::Num(i) = self.packed(first) else {
                    return (Num::ONE, id);
                };
                let n = self.nums[i as usize];
                if len == 2 {
                    return (n, self.children[start as usize + 1]);
                }
                let known = self.rests[id.0 as usize];
                if known != UNKNOWN {
                    return (n, known);
                }
                let key = Node::Mul(self.span(start + 1, len - 1));
                let hash = self.structural_hash(key);
                let rest = match self.lookup(key, hash) {
                    Some(found) => found,
                    // The arena only grows: the rest's list is the tail of the product's.
                    None => self.push(Packed::Mul(start + 1, len - 1), hash),
                };
                self.rests[id.0 as usize] = rest;
                (n, rest)
            }
            _ => (Num::ONE, id),
        }
    }

    /// `coefficient * rest` where `rest` came from [`Store::split_coefficient`].
    pub fn scale(&mut self, coefficient: Num, rest: Id) -> Id {
        if coefficient.is_zero() {
            return ZERO;
        }
        if coefficient.is_one() {
            return rest;
        }
        match self.packed(rest) {
            Packed::Num(i) => {
                let n = self.nums[i as usize];
                self.num(n.mul(coefficient))
            }
            Packed::Mul(start, len) => {
                let first = self.children[start as usize];
                if matches!(self.packed(first), Packed::Num(_)) {
                    let n = self.split_coefficient(rest);
                    let c = n.0.mul(coefficient);
                    self.scale(c, n.1)
                } else {
                    let c = self.num(coefficient);
                    let mut children = std::mem::take(&mut self.list_scratch);
                    children.clear();
                    children.push(c);
                    children.extend_from_slice(self.span(start, len));
                    let product = self.intern_list(false, &children);
                    self.list_scratch = children;
                    product
                }
            }
            Packed::Add(start, len) => {
                let terms: Vec<Id> = (start..start + len)
                    .map(|k| {
                        let x = self.children[k as usize];
                        self.scale_term(coefficient, x)
                    })
                    .collect();
                self.add(&terms)
            }
            _ => {
                let c = self.num(coefficient);
                self.intern_list(false, &[c, rest])
            }
        }
    }

    fn scale_term(&mut self, coefficient: Num, term: Id) -> Id {
        let (c, rest) = self.split_coefficient(term);
        self.scale(c.mul(coefficient), rest)
    }

    /// The canonical sum of the terms.
    pub fn add(&mut self, terms: &[Id]) -> Id {
        let mut scratch = std::mem::take(&mut self.add_scratch);
        let sum = self.add_with(terms, &mut scratch);
        self.add_scratch = scratch;
        sum
    }

    /// [`Store::add`] with its work vectors (reused across calls).
    fn add_with(&mut self, terms: &[Id], scratch: &mut AddScratch) -> Id {
        let mut constant = Num::ZERO;
        let parts = &mut scratch.parts;
        parts.clear();
        let stack = &mut scratch.stack;
        stack.clear();
        stack.extend(terms.iter().rev().copied());
        let numbers = &mut scratch.numbers;
        numbers.clear();
        while let Some(t) = stack.pop() {
            match self.node(t) {
                Node::Num(n) => numbers.push(*n),
                Node::Add(xs) => stack.extend(xs.iter().rev().copied()),
                _ => {
                    let (c, rest) = self.split_coefficient(t);
                    parts.push((rest, c, t));
                }
            }
        }
        for n in in_fixed_order(numbers) {
            constant = constant.add(*n);
        }
        // Grouped by rest; like terms' coefficients in value order, so a
        // float sum does not depend on the order the terms came in.
        parts.sort_unstable_by(|x, y| x.0.cmp(&y.0).then_with(|| x.1.total_cmp(y.1)));
        let out = &mut scratch.out;
        out.clear();
        let mut i = 0;
        while i < parts.len() {
            let rest = parts[i].0;
            let mut c = parts[i].1;
            let mut j = i + 1;
            while j < parts.len() && parts[j].0 == rest {
                c = c.add(parts[j].1);
                j += 1;
            }
            if j == i + 1 {
                // A term alone with its rest is already canonical.
                out.push(parts[i].2);
            } else if !c.is_zero() {
                let term = self.scale(c, rest);
                out.push(term);
            }
            i = j;
        }
        if !constant.is_zero() {
            let c = self.num(constant);
            out.push(c);
        }
        match out.len() {
            0 => ZERO,
            1 => out[0],
            _ => {
                out.sort_unstable_by(|&a, &b| self.cmp_structure(a, b));
                self.intern_list(true, out)
            }
        }
    }

    /// True when `e` is a sum none of whose terms is a number or a sum:
    /// then [`Store::add`] of its terms gives `e` itself (its terms are
    /// sorted and their rests distinct, as `add` left them), so a pass that
    /// changed no term can keep `e` instead of sorting and interning it again.
    pub(crate) fn is_plain_sum(&self, e: Id) -> bool {
        match self.node(e) {
            Node::Add(xs) => xs
                .iter()
                .all(|&x| !matches!(self.node(x), Node::Add(_) | Node::Num(_))),
            _ => false,
        }
    }

    /// a + b
    pub fn add2(&mut self, a: Id, b: Id) -> Id {
        self.add(&[a, b])
    }

    /// a − b
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }

    /// −a
    pub fn neg(&mut self, a: Id) -> Id {
        self.scale_term(Num::MINUS_ONE, a)
    }

    /// a * b
    pub fn mul2(&mut self, a: Id, b: Id) -> Id {
        self.mul(&[a, b])
    }

    /// a / b
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        let r = self.pow(b, MINUS_ONE);
        self.mul(&[a, r])
    }

    pub(super) fn base_and_exponent(&self, id: Id) -> (Id, Id) {
        match self.node(id) {
            Node::Pow(b, e) => (*b, *e),
            _ => (id, ONE),
        }
    }

    /// The canonical product of the factors.
    pub fn mul(&mut self, factors: &[Id]) -> Id {
        if let &[a, b] = factors
            && let Some(product) = self.mul_in_place(a, b)
        {
            return product;
        }
        self.mul_by_sorting(factors)
    }

    /// [`Store::mul`] by flattening, grouping by base and sorting, without
    /// the in-place shortcut for two factors: the slower reference the
    /// property tests hold the shortcut to.
    #[doc(hidden)]
    pub fn mul_by_sorting(&mut self, factors: &[Id]) -> Id {
        let mut scratch = std::mem::take(&mut self.mul_scratch);
        let product = self.mul_with(factors, &mut scratch);
        self.mul_scratch = scratch;
        product
    }

    /// [`Store::mul`] with its work vectors (reused across calls).
    fn mul_with(&mut self, factors: &[Id], scratch: &mut MulScratch) -> Id {
        let mut coefficient = Num::ONE;
        let parts = &mut scratch.parts;
        parts.clear();
        let stack = &mut scratch.stack;
        stack.clear();
        stack.extend_from_slice(factors);
        let numbers = &mut scratch.numbers;
        numbers.clear();
        while let Some(f) = stack.pop() {
            match self.node(f) {
                Node::Num(n) => numbers.push(*n),
                Node::Mul(xs) => stack.extend(xs.iter().copied()),
                _ => {
                    let (base, exponent) = self.base_and_exponent(f);
                    parts.push((base, exponent, f));
                }
            }
        }
        for n in in_fixed_order(numbers) {
            coefficient = coefficient.mul(*n);
        }
        if coefficient.is_zero() {
            return ZERO;
        }
        parts.sort_unstable_by_key(|p| p.0);
        let out = &mut scratch.out;
        out.clear();
        let mut split_power = false;
        let mut i = 0;
        while i < parts.len() {
            let base = parts[i].0;
            let mut j = i + 1;
            while j < parts.len() && parts[j].0 == base {
                j += 1;
            }
            let factor = if j == i + 1 {
                // A factor alone with its base is already canonical.
                parts[i].2
            } else {
                let exps: Vec<Id> = parts[i..j].iter().map(|p| p.1).collect();
                let exponent = self.add(&exps);
                self.pow(base, exponent)
            };
            if base == ZERO && factor != ZERO {
                // A division by zero absorbs the whole product.
                return factor;
            }
            match self.node(factor) {
                Node::Num(n) => coefficient = coefficient.mul(*n),
                Node::Mul(xs) => {
                    // A power whose exponents summed to an integer over a product base.
                    split_power = true;
                    out.extend(xs.iter().copied());
                }
                _ => out.push(factor),
            }
            i = j;
        }
        if coefficient.is_zero() {
            return ZERO;
        }
        if split_power {
            // The split factors may share bases with others: combine again.
            let c = self.num(coefficient);
            out.push(c);
            let again = std::mem::take(out);
            let product = self.mul(&again);
            *out = again;
            return product;
        }
        out.sort_unstable_by(|&a, &b| self.cmp_structure(a, b));
        match out.len() {
            0 => self.num(coefficient),
            1 => {
                let only = out[0];
                self.scale(coefficient, only)
            }
            _ => {
                if !coefficient.is_one() {
                    let c = self.num(coefficient);
                    out.insert(0, c);
                }
                self.intern_list(false, out)
            }
        }
    }

    /// base ^ exponent, canonical.
    pub fn pow(&mut self, base: Id, exponent: Id) -> Id {
        if exponent == ZERO || base == ONE {
            return ONE;
        }
        if exponent == ONE {
            return base;
        }
        let e_num = self.as_num(exponent);
        if let (Some(b), Some(e)) = (self.as_num(base), e_num)
            && let Some(folded) = fold_number_power(b, e)
        {
            return self.num(folded);
        }
        if base == ZERO
            && let Some(e) = e_num
        {
            // 0^(negative) is undefined; one node stands for all of them.
            return if e.is_negative() {
                self.intern_leaf(Packed::Pow(ZERO, MINUS_ONE))
            } else {
                ZERO
            };
        }
        let e_int = e_num.and_then(Num::as_integer);
        match self.shape(base) {
            Shape::Pow(b2, e2) if e_int.is_some() => {
                let e = self.mul2(e2, exponent);
                return self.pow(b2, e);
            }
            Shape::Mul(xs) if e_int.is_some() => {
                let factors: Vec<Id> = self.map_children(xs, |store, x| store.pow(x, exponent));
                return self.mul(&factors);
            }
            Shape::Call(Fun::Exp, a) => {
                // exp(a)^e = exp(a*e)
                let arg = self.mul2(a, exponent);
                return self.call(Fun::Exp, arg);
            }
            _ => {}
        }
        self.intern_leaf(Packed::Pow(base, exponent))
    }

    /// base ^ n
    pub fn powi(&mut self, base: Id, n: i64) -> Id {
        let e = self.int(n);
        self.pow(base, e)
    }

    /// sqrt(x) = x^(1/2)
    pub fn sqrt(&mut self, x: Id) -> Id {
        let half = self.rational(1, 2);
        self.pow(x, half)
    }

    /// True when the expression is written as a negation: a negative number,
    /// a product with a negative coefficient, or a sum whose leading term
    /// (the one with the first symbol in display order) is negative.
    pub fn looks_negative(&self, id: Id) -> bool {
        match self.node(id) {
            Node::Num(n) => n.is_negative(),
            Node::Mul(xs) => matches!(self.node(xs[0]), Node::Num(n) if n.is_negative()),
            Node::Add(xs) => {
                // The tie-break ignores the coefficient so that a sum and its
                // negation pick the same leading term.
                let lead = xs
                    .iter()
                    .filter(|&&x| !matches!(self.node(x), Node::Num(_)))
                    .min_by(|&&x, &&y| {
                        self.min_rank(x).cmp(&self.min_rank(y)).then_with(|| {
                            self.cmp_lists(
                                &self.without_coefficient(x),
                                &self.without_coefficient(y),
                            )
                        })
                    });
                match lead {
                    Some(&x) => self.looks_negative(x),
                    None => false,
                }
            }
            _ => false,
        }
    }

    fn without_coefficient(&self, x: Id) -> Vec<Id> {
        match self.node(x) {
            Node::Mul(xs) if matches!(self.node(xs[0]), Node::Num(_)) => xs[1..].to_vec(),
            _ => vec![x],
        }
    }

    /// The rational multiple k of π, if the expression is k*pi.
    fn pi_multiple(&self, id: Id) -> Option<Num> {
        let pi = self.pi?;
        let pi_node = self.symbol_nodes[pi.0 as usize];
        if id == pi_node {
            return Some(Num::ONE);
        }
        if let Node::Mul(xs) = self.node(id)
            && xs.len() == 2
            && xs[1] == pi_node
            && let Node::Num(k) = self.node(xs[0])
            && k.is_exact()
        {
            return Some(*k);
        }
        None
    }

    /// f(argument), canonical.
    pub fn call(&mut self, f: Fun, argument: Id) -> Id {
        if let Some(n) = self.as_num(argument)
            && let Some(v) = fold_function(f, n)
        {
            return self.num(v);
        }
        if let Some(k) = self.pi_multiple(argument)
            && let Some(v) = trig_of_pi_multiple(f, k)
        {
            return self.int(v);
        }
        if (f.is_odd() || f.is_even()) && self.looks_negative(argument) {
            let positive = self.neg(argument);
            if self.looks_negative(positive) {
                // Neither sign reads as the positive one: leave the argument as it is.
            } else {
                let inner = self.call(f, positive);
                return if f.is_odd() { self.neg(inner) } else { inner };
            }
        }
        match (f, self.shape(argument)) {
            (Fun::Sign | Fun::Abs, Shape::Mul(xs)) => {
                // sign(c*x) = sign(x) and abs(c*x) = c*abs(x) for a number c > 0.
                if let Shape::Num(c) = self.shape(self.child(xs, 0))
                    && !c.is_negative()
                    && !c.is_zero()
                {
                    let (_, rest) = self.split_coefficient(argument);
                    let inner = self.call(f, rest);
                    return if f == Fun::Abs {
                        self.scale(c, inner)
                    } else {
                        inner
                    };
                }
            }
            (Fun::Ln, Shape::Call(Fun::Exp, a)) => return a,
            (Fun::Abs, Shape::Call(Fun::Abs, _)) => return argument,
            (Fun::Sign, Shape::Call(Fun::Sign, _)) => return argument,
            _ => {}
        }
        self.intern_leaf(Packed::Call(f, argument))
    }
}

/// The numbers of a sum or product in an order fixed by their values when a
/// float is among them (float arithmetic is not associative); as they came
/// otherwise (exact arithmetic is).
fn in_fixed_order(numbers: &mut [Num]) -> &[Num] {
    if numbers.len() > 1 && numbers.iter().any(|n| !n.is_exact()) {
        numbers.sort_unstable_by(|a, b| a.total_cmp(*b));
    }
    numbers
}

/// b^e for numbers when the result is a number: exact rational powers where
/// an exact root exists, float when either side is a float.
fn fold_number_power(b: Num, e: Num) -> Option<Num> {
    if let Some(n) = e.as_integer() {
        return b.powi(n);
    }
    match (b, e) {
        (Num::Rat(..), Num::Rat(p, q)) => {
            if b.is_negative() {
                return None;
            }
            let root = b.exact_root(q)?;
            root.powi(p)
        }
        _ => {
            let v = b.to_f64().powf(e.to_f64());
            v.is_finite().then_some(Num::Float(v))
        }
    }
}

/// f(n) where the result is exact (or n is a float).
fn fold_function(f: Fun, n: Num) -> Option<Num> {
    if let Num::Float(x) = n {
        let v = f.apply(x);
        return v.is_finite().then_some(Num::Float(v));
    }
    match f {
        Fun::Abs => Some(if n.is_negative() { n.neg() } else { n }),
        Fun::Sign => Some(Num::int(if n.is_zero() {
            0
        } else if n.is_negative() {
            -1
        } else {
            1
        })),
        _ if n.is_zero() => match f {
            Fun::Cos | Fun::Cosh | Fun::Exp => Some(Num::ONE),
            Fun::Sin | Fun::Tan | Fun::Asin | Fun::Atan | Fun::Sinh | Fun::Tanh => Some(Num::ZERO),
            _ => None,
        },
        Fun::Ln if n.is_one() => Some(Num::ZERO),
        _ => None,
    }
}

/// sin and cos of k·π for k a multiple of 1/2.
fn trig_of_pi_multiple(f: Fun, k: Num) -> Option<i64> {
    let twice = k.mul(Num::int(2)).as_integer()?;
    let quarter_turns = twice.rem_euclid(4);
    match f {
        Fun::Sin => Some([0, 1, 0, -1][quarter_turns as usize]),
        Fun::Cos => Some([1, 0, -1, 0][quarter_turns as usize]),
        _ => None,
    }
}
