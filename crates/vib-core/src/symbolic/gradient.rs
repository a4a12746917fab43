//! The one-pass gradient: ∂e/∂s for every symbol s of a list in one walk
//! over e, instead of one walk per symbol. Each partial is built by the
//! same constructors, in the same way, as [`Store::diff`] builds it, so it
//! is the same node (the property tests check it); the walk visits each
//! node once and carries only the symbols the node depends on.

use super::store::{Fun, FxMap, Id, Shape, Store, SymId};

/// The nonzero partials of one node: (slot in the symbol list, ∂node/∂symbol),
/// by slot; a range of [`Walk::entries`].
#[derive(Clone, Copy)]
struct Partials {
    start: u32,
    len: u32,
}

/// The state of one gradient walk.
struct Walk {
    /// The slot of each symbol of the store in the list (`u32::MAX`: not in it).
    slots: Vec<u32>,
    /// Bits of every symbol in the list (a node without them has no partials).
    mask: u128,
    memo: FxMap<Id, Partials>,
    entries: Vec<(u32, Id)>,
}

const NONE: Partials = Partials { start: 0, len: 0 };

impl Store {
    /// ∂e/∂s for each s of `wrt` (0 where e does not depend on s): the
    /// nodes [`Store::diff`] gives, in one walk.
    pub fn gradient(&mut self, e: Id, wrt: &[SymId]) -> Vec<Id> {
        let mut slots = vec![u32::MAX; self.symbols().len()];
        let mut mask = 0;
        for (k, &s) in wrt.iter().enumerate() {
            if let Some(slot) = slots.get_mut(s.index()) {
                *slot = k as u32;
                mask |= self.symbol_bit(s);
            }
        }
        let mut walk = Walk {
            slots,
            mask,
            memo: FxMap::default(),
            entries: Vec::new(),
        };
        let top = self.partials(e, &mut walk);
        let mut out = vec![self.zero(); wrt.len()];
        let entries = &walk.entries[top.start as usize..(top.start + top.len) as usize];
        for &(slot, d) in entries {
            out[slot as usize] = d;
        }
        // A symbol listed twice gets the partial of its last slot only: copy it.
        for (k, &s) in wrt.iter().enumerate() {
            if let Some(&slot) = walk.slots.get(s.index())
                && slot as usize != k
                && slot != u32::MAX
            {
                out[k] = out[slot as usize];
            }
        }
        out
    }

    fn partials(&mut self, e: Id, walk: &mut Walk) -> Partials {
        if self.mask(e) & walk.mask == 0 {
            return NONE;
        }
        if let Some(&p) = walk.memo.get(&e) {
            return p;
        }
        // (slot, term): the terms of each partial, in the order `diff` makes them.
        let mut terms: Vec<(u32, Id)> = Vec::new();
        match self.shape(e) {
            Shape::Num(_) => {}
            Shape::Sym(x) => {
                if let Some(&slot) = walk.slots.get(x.index())
                    && slot != u32::MAX
                {
                    terms.push((slot, self.one()));
                }
            }
            Shape::Add(xs) => {
                for k in 0..xs.len() {
                    let p = self.partials(self.child(xs, k), walk);
                    terms.extend_from_slice(walk.slice(p));
                }
            }
            Shape::Mul(xs) => {
                let mut factors: Vec<Id> = Vec::with_capacity(xs.len());
                for i in 0..xs.len() {
                    let p = self.partials(self.child(xs, i), walk);
                    for k in 0..p.len as usize {
                        let (slot, di) = walk.entries[p.start as usize + k];
                        if di == self.one() {
                            // The product with the factor replaced by 1: the others.
                            terms.push((slot, self.product_without(e, i)));
                            continue;
                        }
                        factors.clear();
                        factors.extend_from_slice(self.list(xs));
                        factors[i] = di;
                        terms.push((slot, self.mul(&factors)));
                    }
                }
            }
            Shape::Pow(b, x) => {
                let pb = self.partials(b, walk);
                let px = self.partials(x, walk);
                if pb.len > 0 {
                    // x * b^(x-1) * b'
                    let m1 = self.minus_one();
                    let x1 = self.add2(x, m1);
                    let power = self.pow(b, x1);
                    for k in 0..pb.len as usize {
                        let (slot, db) = walk.entries[pb.start as usize + k];
                        terms.push((slot, self.mul(&[x, power, db])));
                    }
                }
                if px.len > 0 {
                    // b^x * ln(b) * x'
                    let lnb = self.call(Fun::Ln, b);
                    for k in 0..px.len as usize {
                        let (slot, dx) = walk.entries[px.start as usize + k];
                        terms.push((slot, self.mul(&[e, lnb, dx])));
                    }
                }
            }
            Shape::Call(f, a) => {
                let pa = self.partials(a, walk);
                if pa.len > 0 {
                    let outer = self.function_derivative(f, a);
                    for k in 0..pa.len as usize {
                        let (slot, da) = walk.entries[pa.start as usize + k];
                        terms.push((slot, self.mul2(outer, da)));
                    }
                }
            }
        }
        // Stable: within a slot the terms stay in the order `diff` adds them.
        terms.sort_by_key(|t| t.0);
        let start = walk.entries.len() as u32;
        let mut i = 0;
        let mut group: Vec<Id> = Vec::new();
        while i < terms.len() {
            let slot = terms[i].0;
            let mut j = i;
            group.clear();
            while j < terms.len() && terms[j].0 == slot {
                group.push(terms[j].1);
                j += 1;
            }
            // The sum of one canonical term is that term.
            let d = if group.len() == 1 {
                group[0]
            } else {
                self.add(&group)
            };
            if d != self.zero() {
                walk.entries.push((slot, d));
            }
            i = j;
        }
        let p = Partials {
            start,
            len: walk.entries.len() as u32 - start,
        };
        walk.memo.insert(e, p);
        p
    }
}

impl Walk {
    fn slice(&self, p: Partials) -> &[(u32, Id)] {
        &self.entries[p.start as usize..(p.start + p.len) as usize]
    }
}
