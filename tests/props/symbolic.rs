//! Property tests of the symbolic core: derivatives agree with central
//! finite differences, the one-pass gradient gives the nodes `diff` gives,
//! simplification never changes a value, and printing then parsing gives
//! back the same expression.

use proptest::prelude::*;
use vib::symbolic::{Fun, FxMap, Id, Node, Store, SymId};

#[derive(Debug, Clone)]
pub(crate) enum Ast {
    Int(i64),
    Half,
    A,
    B,
    X,
    V,
    Add(Box<Ast>, Box<Ast>),
    Sub(Box<Ast>, Box<Ast>),
    Mul(Box<Ast>, Box<Ast>),
    Div(Box<Ast>, Box<Ast>),
    Pow(Box<Ast>, i64),
    Call(u8, Box<Ast>),
}

pub(crate) fn ast() -> impl Strategy<Value = Ast> {
    let leaf = prop_oneof![
        (-3i64..4).prop_map(Ast::Int),
        Just(Ast::Half),
        Just(Ast::A),
        Just(Ast::B),
        Just(Ast::X),
        Just(Ast::V),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Ast::Add(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Ast::Sub(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Ast::Mul(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Ast::Div(Box::new(a), Box::new(b))),
            (inner.clone(), -2i64..4).prop_map(|(a, n)| Ast::Pow(Box::new(a), n)),
            (0u8..6, inner).prop_map(|(f, a)| Ast::Call(f, Box::new(a))),
        ]
    })
}

pub(crate) struct Fixture {
    pub(crate) store: Store,
    pub(crate) a: SymId,
    pub(crate) b: SymId,
    pub(crate) x: SymId,
    pub(crate) v: SymId,
}

pub(crate) fn fixture() -> Fixture {
    let mut store = Store::new();
    let a = store.constant("a", 1.3);
    let b = store.constant("b_2", -0.7);
    let [x, v, _] = store.coordinate("θ");
    Fixture { store, a, b, x, v }
}

pub(crate) fn build(f: &mut Fixture, e: &Ast) -> Id {
    let s = &mut f.store;
    match e {
        Ast::Int(n) => s.int(*n),
        Ast::Half => s.rational(1, 2),
        Ast::A => s.sym(f.a),
        Ast::B => s.sym(f.b),
        Ast::X => s.sym(f.x),
        Ast::V => s.sym(f.v),
        Ast::Add(p, q) => {
            let (p, q) = (build(f, p), build(f, q));
            f.store.add2(p, q)
        }
        Ast::Sub(p, q) => {
            let (p, q) = (build(f, p), build(f, q));
            f.store.sub(p, q)
        }
        Ast::Mul(p, q) => {
            let (p, q) = (build(f, p), build(f, q));
            f.store.mul2(p, q)
        }
        Ast::Div(p, q) => {
            let (p, q) = (build(f, p), build(f, q));
            f.store.div(p, q)
        }
        Ast::Pow(p, n) => {
            let p = build(f, p);
            f.store.powi(p, *n)
        }
        Ast::Call(k, p) => {
            let p = build(f, p);
            let s = &mut f.store;
            match k {
                0 => s.call(Fun::Sin, p),
                1 => s.call(Fun::Cos, p),
                2 => {
                    // exp of a bounded argument
                    let sn = s.call(Fun::Sin, p);
                    s.call(Fun::Exp, sn)
                }
                3 => {
                    // sqrt(1 + p^2) is defined everywhere
                    let one = s.one();
                    let sq = s.powi(p, 2);
                    let r = s.add2(one, sq);
                    s.sqrt(r)
                }
                4 => s.call(Fun::Atan, p),
                _ => s.call(Fun::Tanh, p),
            }
        }
    }
}

fn at(f: &Fixture, e: Id, x: f64, v: f64, a: f64, b: f64) -> f64 {
    let mut values = FxMap::default();
    values.insert(f.x, x);
    values.insert(f.v, v);
    values.insert(f.a, a);
    values.insert(f.b, b);
    f.store.eval(e, &values)
}

fn close(p: f64, q: f64, tol: f64) -> bool {
    (p - q).abs() <= tol * (1.0 + p.abs().max(q.abs()))
}

proptest! {
    #![proptest_config(crate::config(400))]

    #[test]
    fn derivative_agrees_with_central_difference(e in ast(), x in -2.0f64..2.0, v in -2.0f64..2.0) {
        let mut f = fixture();
        let id = build(&mut f, &e);
        let d = f.store.diff(id, f.x);
        let h = 1e-5;
        let (a, b) = (1.3, -0.7);
        let exact = at(&f, d, x, v, a, b);
        let plus = at(&f, id, x + h, v, a, b);
        let minus = at(&f, id, x - h, v, a, b);
        let mid = at(&f, id, x, v, a, b);
        prop_assume!(exact.is_finite() && plus.is_finite() && minus.is_finite() && mid.is_finite());
        prop_assume!(exact.abs() < 1e4 && mid.abs() < 1e4);
        // Skip points near a singularity, where the difference quotient is meaningless.
        let h2 = at(&f, id, x + 2.0 * h, v, a, b);
        let m2 = at(&f, id, x - 2.0 * h, v, a, b);
        prop_assume!(h2.is_finite() && m2.is_finite());
        let fd = (plus - minus) / (2.0 * h);
        let fd4 = (m2 - 8.0 * minus + 8.0 * plus - h2) / (12.0 * h);
        prop_assume!(close(fd, fd4, 1e-4));
        prop_assert!(close(exact, fd4, 1e-5), "{} : d = {} fd = {}", f.store.text(id), exact, fd4);
    }

    #[test]
    fn simplification_never_changes_a_value(e in ast(), x in -2.0f64..2.0, v in -2.0f64..2.0, a in -2.0f64..2.0) {
        let mut f = fixture();
        let id = build(&mut f, &e);
        let simple = f.store.simplify(id);
        let collected = f.store.collect_motion(simple);
        let before = at(&f, id, x, v, a, 0.4);
        prop_assume!(before.is_finite() && before.abs() < 1e8);
        let after = at(&f, simple, x, v, a, 0.4);
        let grouped = at(&f, collected, x, v, a, 0.4);
        prop_assert!(close(before, after, 1e-8), "{} -> {}: {} vs {}", f.store.text(id), f.store.text(simple), before, after);
        prop_assert!(close(before, grouped, 1e-8), "{} -> {}: {} vs {}", f.store.text(id), f.store.text(collected), before, grouped);
    }

    #[test]
    fn print_then_parse_gives_the_same_expression(e in ast()) {
        let mut f = fixture();
        let id = build(&mut f, &e);
        // Only expressions that are defined (no division by an exact zero).
        prop_assume!(at(&f, id, 0.3, -0.2, 1.3, -0.7).is_finite());
        let text = f.store.text(id);
        let back = f.store.parse(&text);
        prop_assert!(back.is_ok(), "{text}: {back:?}");
        let back = back.unwrap_or(id);
        prop_assert_eq!(f.store.text(back), text.clone());
        prop_assert_eq!(back, id, "{}", text);
    }

    #[test]
    fn time_derivative_is_the_chain_rule(e in ast(), x in -2.0f64..2.0, v in -2.0f64..2.0) {
        // Along the path θ(t) = x + v t (zero acceleration), d/dt e = de/dθ · v + de/dθ' · 0.
        let mut f = fixture();
        let id = build(&mut f, &e);
        let vel = f.store.sym(f.v);
        let dt = f.store.time_derivative(id);
        let dx = f.store.diff(id, f.x);
        let chain = f.store.mul2(dx, vel);
        let (p, q) = (at(&f, dt, x, v, 1.3, -0.7), at(&f, chain, x, v, 1.3, -0.7));
        prop_assume!(p.is_finite() && q.is_finite());
        prop_assert!(close(p, q, 1e-9));
    }

    #[test]
    fn one_pass_gradient_is_diff_by_each_symbol(e in ast(), e2 in ast()) {
        // The same nodes as `diff` symbol by symbol, for any order of the
        // symbols (a repeated one too), and of a sum of two expressions
        // whose subterms the walk shares.
        let mut f = fixture();
        let one = build(&mut f, &e);
        let other = build(&mut f, &e2);
        let both = f.store.add2(one, other);
        let wrt = [f.x, f.v, f.a, f.b, f.x];
        for id in [one, both] {
            let gradient = f.store.gradient(id, &wrt);
            prop_assert_eq!(gradient.len(), wrt.len());
            for (k, &s) in wrt.iter().enumerate() {
                let d = f.store.diff(id, s);
                prop_assert_eq!(gradient[k], d, "∂/∂{}", f.store.symbol(s).name);
            }
        }
    }
}

/// Every node of an expression (with repeats).
fn subterms(store: &Store, e: Id) -> Vec<Id> {
    let mut out = vec![e];
    let mut k = 0;
    while k < out.len() {
        match store.node(out[k]) {
            Node::Add(xs) | Node::Mul(xs) => out.extend_from_slice(xs),
            Node::Pow(b, x) => out.extend([*b, *x]),
            Node::Call(_, a) => out.push(*a),
            Node::Num(_) | Node::Sym(_) => {}
        }
        k += 1;
    }
    out
}

proptest! {
    #![proptest_config(crate::config(400))]

    #[test]
    fn expand_shortcut_is_the_whole_walk(e in ast(), e2 in ast()) {
        // `expand` gives a node flagged expanded back without walking it:
        // the whole walk (no shortcut, a memo of its own) must agree, on the
        // expression, its product with another, and every subterm.
        let mut f = fixture();
        let one = build(&mut f, &e);
        let other = build(&mut f, &e2);
        let product = f.store.mul2(one, other);
        let fast = f.store.expand(product);
        let walked = f.store.expand_by_walk(product);
        prop_assert_eq!(fast, walked, "{}", f.store.text(product));
        for top in [one, other, product, fast] {
            for x in subterms(&f.store, top) {
                let walked = f.store.expand_by_walk(x);
                prop_assert_eq!(f.store.expand(x), walked);
                if f.store.is_expanded(x) {
                    prop_assert_eq!(walked, x, "{}", f.store.text(x));
                }
            }
        }
    }

    #[test]
    fn products_in_place_are_the_sorted_products(e in ast(), e2 in ast(), k in 0usize..6) {
        // `mul` of two factors puts a new factor into a product in place,
        // and `product_without` drops one: the nodes `mul` gives by
        // flattening and sorting (`mul_by_sorting`), for every pair of
        // subterms of two random expressions and their product.
        let mut f = fixture();
        let one = build(&mut f, &e);
        let other = build(&mut f, &e2);
        let product = f.store.mul2(one, other);
        let mut nodes = subterms(&f.store, product);
        nodes.extend(subterms(&f.store, one));
        nodes.sort();
        nodes.dedup();
        nodes.truncate(24);
        for &a in &nodes {
            for &b in &nodes {
                let fast = f.store.mul(&[a, b]);
                let sorted = f.store.mul_by_sorting(&[a, b]);
                prop_assert_eq!(fast, sorted, "{} · {}", f.store.text(a), f.store.text(b));
            }
            if let Node::Mul(xs) = f.store.node(a) {
                let mut factors = xs.to_vec();
                let k = k % factors.len();
                factors[k] = f.store.one();
                let sorted = f.store.mul_by_sorting(&factors);
                prop_assert_eq!(f.store.product_without(a, k), sorted, "{} without {}", f.store.text(a), k);
            }
        }
    }

    #[test]
    fn exact_division_is_the_product_with_inverse_powers(e in ast(), e2 in ast(), k in 0usize..6, two in any::<bool>(), off in 0i64..2) {
        // A term divided by one or two factors it holds (their integer
        // powers, or one more) is split_coefficient of the product with
        // their inverses.
        let mut f = fixture();
        let one = build(&mut f, &e);
        let other = build(&mut f, &e2);
        let s = &mut f.store;
        let (so, co) = (s.call(Fun::Sin, one), s.call(Fun::Cos, other));
        let square = s.powi(co, 2);
        let term = s.mul(&[one, other, so, square]);
        let mut nodes = subterms(s, term);
        nodes.dedup();
        for t in nodes {
            let factors: Vec<Id> = match s.node(t) {
                Node::Mul(xs) => xs.iter().copied().filter(|&x| s.as_num(x).is_none()).collect(),
                _ => vec![t],
            };
            if factors.is_empty() {
                continue;
            }
            let pick = |i: usize| {
                let x = factors[i % factors.len()];
                match s.node(x) {
                    Node::Pow(b, n) => (*b, s.as_num(*n).and_then(|n| n.as_integer()).unwrap_or(1)),
                    _ => (x, 1),
                }
            };
            let (b, n) = pick(k);
            let mut bases = vec![(b, n + off)];
            if two && factors.len() > 1 {
                bases.push(pick(k + 1));
            }
            if let Some(fast) = s.divide_exactly(t, &bases) {
                let mut product = vec![t];
                for &(b, n) in &bases {
                    product.push(s.powi(b, -n));
                }
                let q = s.mul_by_sorting(&product);
                prop_assert_eq!(fast, s.split_coefficient(q), "{} / {:?}", s.text(t), bases);
            }
        }
    }

    #[test]
    fn simplify_shortcuts_are_the_whole_passes(e in ast(), e2 in ast(), e3 in ast()) {
        // `simplify` skips an identity none of whose patterns occurs and an
        // argument flagged expanded: the same nodes as every pass over every
        // term (`simplify_by_walk`), here on products of sin and cos of the
        // random expressions too (where the identities apply).
        let mut f = fixture();
        let (p, q, r) = (build(&mut f, &e), build(&mut f, &e2), build(&mut f, &e3));
        let s = &mut f.store;
        let (sp, cp, sq, cq) = (s.call(Fun::Sin, p), s.call(Fun::Cos, p), s.call(Fun::Sin, q), s.call(Fun::Cos, q));
        let cos_cos = s.mul(&[r, cp, cq]);
        let sin_sin = s.mul(&[r, sp, sq]);
        let sin_square = s.powi(sp, 2);
        let cos_square = s.powi(cp, 2);
        let squares = s.add(&[sin_square, cos_square, q]);
        let squares = s.mul2(r, squares);
        let angles = s.add(&[cos_cos, sin_sin, p]);
        let sin_cos = s.mul(&[q, sp, cq]);
        let cos_sin = s.mul(&[q, cp, sq]);
        let mixed = s.sub(sin_cos, cos_sin);
        for id in [p, q, r, squares, angles, mixed, s.add(&[squares, angles, mixed])] {
            let fast = f.store.simplify(id);
            let walked = f.store.simplify_by_walk(id);
            prop_assert_eq!(fast, walked, "{}", f.store.text(id));
        }
    }
}

#[test]
fn known_forms() {
    let mut f = fixture();
    let s = &mut f.store;
    let e = s.parse("sin(θ)^2 + cos(θ)^2").unwrap();
    let e = s.simplify(e);
    assert_eq!(s.text(e), "1");
    let e = s.parse("a*(θ + 1)^2 - a*θ^2").unwrap();
    let e = s.simplify(e);
    assert_eq!(s.text(e), "a + 2*a*θ");
    let e = s.parse("2*a/4 + b_2*θ'/3").unwrap();
    assert_eq!(s.text(e), "b_2*θ'/3 + a/2");
    assert_eq!(s.latex(e), "\\frac{b_{2} \\dot{\\theta}}{3} + \\frac{a}{2}");
    let e = s.parse("sqrt(a)*sqrt(a) - a").unwrap();
    assert_eq!(s.text(e), "0");
    let e = s.parse("cos(-θ) + sin(-θ)").unwrap();
    assert_eq!(s.text(e), "-sin(θ) + cos(θ)");
    let e = s.parse("sin(pi) + cos(pi)").unwrap();
    assert_eq!(s.text(e), "-1");
    let d = s.parse("a*θ^3").unwrap();
    let d = s.diff(d, f.x);
    assert_eq!(f.store.text(d), "3*a*θ^2");
}

/// A product that `scale` left holding a 0^(negative) (`-(1/0)`) is still
/// absorbed by it when multiplied or when a factor is dropped: the in-place
/// products give what sorting gives.
#[test]
fn in_place_products_keep_the_absorbing_zero_power() {
    let mut f = fixture();
    let s = &mut f.store;
    let undefined = s.parse("1/0").unwrap();
    let negated = s.neg(undefined);
    let a = s.sym(f.a);
    assert_eq!(s.mul(&[a, negated]), s.mul_by_sorting(&[a, negated]));
    let product = s.mul_by_sorting(&[negated, a]);
    let x = s.sym(f.x);
    let with_x = s.mul_by_sorting(&[product, x]);
    if let vib::symbolic::Node::Mul(xs) = s.node(with_x) {
        let mut factors = xs.to_vec();
        let last = factors.len() - 1;
        factors[last] = s.one();
        assert_eq!(s.product_without(with_x, last), s.mul_by_sorting(&factors));
    }
}

/// 0^(negative) is one unsigned node that absorbs the products it is in, so
/// `-1/0` and `1/0` are the same node; its value is NaN, never a signed
/// infinity a bounded function would turn into a plausible number.
#[test]
fn division_by_an_exact_zero_is_undefined_not_infinite() {
    let mut f = fixture();
    let minus = f.store.parse("atan(-1/0 + θ)").unwrap();
    let plus = f.store.parse("atan(1/0 + θ)").unwrap();
    assert_eq!(minus, plus);
    assert!(at(&f, minus, 0.0, 0.0, 0.0, 0.0).is_nan());
}
