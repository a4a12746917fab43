//! Property tests of the expression store's kernels: interning through the
//! child arena agrees with the obvious `HashMap<Vec<Id>, Id>` (one id per
//! node, rebuilding creates nothing), and the cached coefficient split and
//! the fast paths of `add` and `mul` give back canonical terms unchanged,
//! a sum without a number or sum among its terms is the sum of its terms
//! (expand's and the trigonometric pass's shortcut), the display lead is the
//! first displayed term, and the order of children does not depend on ids.

use crate::symbolic::{ast, build, fixture};
use proptest::prelude::*;
use std::collections::{HashMap, HashSet};
use vib::symbolic::{Id, Node, Store};

/// A node as an owned key, the way an obvious interning table would hold it.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Owned {
    Num(String),
    Sym(u32),
    Add(Vec<Id>),
    Mul(Vec<Id>),
    Pow(Id, Id),
    Call(String, Id),
}

fn owned(store: &Store, id: Id) -> Owned {
    match store.node(id) {
        Node::Num(n) => Owned::Num(format!("{n:?}")),
        Node::Sym(s) => Owned::Sym(s.index() as u32),
        Node::Add(xs) => Owned::Add(xs.to_vec()),
        Node::Mul(xs) => Owned::Mul(xs.to_vec()),
        Node::Pow(b, e) => Owned::Pow(*b, *e),
        Node::Call(f, a) => Owned::Call(format!("{f:?}"), *a),
    }
}

/// Every node reachable from `roots`.
fn reachable(store: &Store, roots: &[Id]) -> Vec<Id> {
    let mut seen = HashSet::new();
    let mut stack = roots.to_vec();
    let mut out = Vec::new();
    while let Some(x) = stack.pop() {
        if !seen.insert(x) {
            continue;
        }
        out.push(x);
        match store.node(x) {
            Node::Num(_) | Node::Sym(_) => {}
            Node::Add(xs) | Node::Mul(xs) => stack.extend(xs.iter().copied()),
            Node::Pow(b, e) => stack.extend([*b, *e]),
            Node::Call(_, a) => stack.push(*a),
        }
    }
    out
}

proptest! {
    #![proptest_config(crate::config(300))]

    /// One id per node: the arena's table and a HashMap keyed by owned child
    /// lists agree, and building the same expressions again adds no node.
    #[test]
    fn interning_agrees_with_a_map_of_owned_child_lists(es in prop::collection::vec(ast(), 1..6)) {
        let mut f = fixture();
        let first: Vec<Id> = es.iter().map(|e| build(&mut f, e)).collect();
        let simplified: Vec<Id> = first.iter().map(|&e| f.store.simplify(e)).collect();
        let len = f.store.len();
        let again: Vec<Id> = es.iter().map(|e| build(&mut f, e)).collect();
        prop_assert_eq!(&first, &again);
        prop_assert_eq!(f.store.len(), len);
        let mut roots = first.clone();
        roots.extend(simplified);
        let mut map: HashMap<Owned, Id> = HashMap::new();
        for id in reachable(&f.store, &roots) {
            let key = owned(&f.store, id);
            if let Some(&other) = map.get(&key) {
                prop_assert_eq!(other, id, "two ids for {:?}", key);
            }
            map.insert(key, id);
        }
    }

    /// A term of a sum is its coefficient times its rest, a product is the
    /// product of its factors and a sum the sum of its terms, and rebuilding
    /// them creates no node (what the fast paths of add, mul and expand rely
    /// on to keep the nodes' creation order).
    #[test]
    fn terms_and_factors_rebuild_themselves(e in ast()) {
        let mut f = fixture();
        let e = build(&mut f, &e);
        let e = f.store.expand(e);
        let ids = reachable(&f.store, &[e]);
        let splits: Vec<_> = ids.iter().map(|&id| f.store.split_coefficient(id)).collect();
        // Rebuilding from the parts finds every node: it creates none.
        let len = f.store.len();
        for (&id, &(c, rest)) in ids.iter().zip(&splits) {
            prop_assert_eq!(f.store.split_coefficient(id), (c, rest));
            if f.store.as_num(id).is_none() {
                prop_assert_eq!(f.store.scale(c, rest), id);
            }
            match f.store.node(id) {
                Node::Mul(xs) => {
                    let xs = xs.to_vec();
                    // A product with the undefined 0^(-1) (from a negation,
                    // which scales without multiplying) multiplies to 0^(-1).
                    let zero = f.store.zero();
                    let undefined = xs
                        .iter()
                        .any(|&x| matches!(f.store.node(x), Node::Pow(&b, _) if b == zero));
                    if !undefined {
                        prop_assert_eq!(f.store.mul(&xs), id);
                    }
                }
                Node::Add(xs) => {
                    let xs = xs.to_vec();
                    prop_assert_eq!(f.store.add(&xs), id);
                }
                _ => {}
            }
        }
        prop_assert_eq!(f.store.len(), len);
    }

    /// A sum none of whose terms is a number or a sum, anywhere in a built,
    /// expanded or simplified expression, is the sum of its own terms: what
    /// expand's and the trigonometric pass's shortcut (keep the sum when no
    /// term changed) rely on to give the nodes the full path gives.
    #[test]
    fn a_plain_sum_is_the_sum_of_its_terms(e in ast(), e2 in ast()) {
        let mut f = fixture();
        let built = build(&mut f, &e);
        let other = build(&mut f, &e2);
        let expanded = f.store.expand(built);
        let simplified = f.store.simplify(built);
        let both = f.store.mul2(built, other);
        let both = f.store.simplify(both);
        for id in reachable(&f.store, &[built, other, expanded, simplified, both]) {
            let Node::Add(xs) = f.store.node(id) else { continue };
            let xs = xs.to_vec();
            let plain = xs
                .iter()
                .all(|&x| !matches!(f.store.node(x), Node::Add(_) | Node::Num(_)));
            if plain {
                prop_assert_eq!(f.store.add(&xs), id);
            }
        }
    }

    /// The lead term factor_common takes its numeric factor from, found
    /// without printing every term, is the first of the full display order.
    #[test]
    fn display_lead_is_the_first_displayed_term(e in ast()) {
        let mut f = fixture();
        let e = build(&mut f, &e);
        let e = f.store.simplify(e);
        for id in reachable(&f.store, &[e]) {
            let terms = f.store.terms(id);
            prop_assert_eq!(f.store.display_lead(&terms), f.store.display_terms(&terms).first().copied());
        }
    }

    /// The stored order of children is structural: the same expression built
    /// after other nodes (so with other ids) has its children in the same
    /// order, read in store-independent form, and cmp_structure is a total
    /// order that agrees with it.
    #[test]
    fn child_order_does_not_depend_on_ids(e in ast(), junk in ast()) {
        let mut plain = fixture();
        let id = build(&mut plain, &e);
        let mut later = fixture();
        build(&mut later, &junk);
        let id2 = build(&mut later, &e);
        prop_assert_eq!(shape(&plain.store, id), shape(&later.store, id2));
        let nodes = reachable(&later.store, &[id2]);
        for &a in &nodes {
            for &b in &nodes {
                let (x, y) = (later.store.cmp_structure(a, b), later.store.cmp_structure(b, a));
                prop_assert_eq!(x, y.reverse());
                prop_assert_eq!(x.is_eq(), a == b);
            }
        }
    }
}

/// A node written out with its children in stored order, without ids.
fn shape(store: &Store, id: Id) -> String {
    let list = |xs: &[Id]| {
        xs.iter()
            .map(|&x| shape(store, x))
            .collect::<Vec<_>>()
            .join(",")
    };
    match store.node(id) {
        Node::Num(n) => format!("{n:?}"),
        Node::Sym(s) => format!("s{}", s.index()),
        Node::Add(xs) => format!("+({})", list(xs)),
        Node::Mul(xs) => format!("*({})", list(xs)),
        Node::Pow(b, e) => format!("^({},{})", shape(store, *b), shape(store, *e)),
        Node::Call(f, a) => format!("{f:?}({})", shape(store, *a)),
    }
}
