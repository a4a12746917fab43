//! Expressions of the symbolic store as straight-line code: a walk over the
//! store's shared graph that computes every subterm used more than once
//! into a local (once), gives sin and cos of one argument one local each,
//! writes small integer powers as products (`x*x`, not `pow(x, 2)`),
//! collects negative exponents into one denominator, and prints with as
//! few parentheses as the precedence of `+ - * /` needs. The spelling of
//! numbers, functions and powers is the target language's ([`Syntax`]).

use std::collections::BTreeSet;

use super::names::Names;
use crate::symbolic::{Fun, FxMap, Id, Node, Num, Store, SymId};

/// How tightly a piece of code binds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Prec {
    /// `a + b`, `a - b`
    Sum,
    /// `a*b`, `a/b`
    Product,
    /// `-a`
    Unary,
    /// a name, a call, a non-negative literal, a parenthesised expression
    Atom,
}

/// A piece of code and how tightly it binds.
#[derive(Debug, Clone, PartialEq)]
pub struct Code {
    /// The text.
    pub text: String,
    /// Its precedence.
    pub prec: Prec,
}

impl Code {
    fn new(text: impl Into<String>, prec: Prec) -> Code {
        Code {
            text: text.into(),
            prec,
        }
    }

    /// The text, parenthesised unless it binds at least as tightly as `prec`.
    pub fn at(&self, prec: Prec) -> String {
        if self.prec >= prec {
            self.text.clone()
        } else {
            format!("({})", self.text)
        }
    }

    /// True when the text is a plain identifier.
    pub fn is_name(&self) -> bool {
        self.prec == Prec::Atom
            && self
                .text
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && self
                .text
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
    }
}

/// The spelling of a target language.
pub trait Syntax {
    /// A finite non-negative number literal (`2.0`, `0.5`, `1e-5`).
    fn number(&self, x: f64) -> String {
        let text = format!("{x:?}");
        if text.contains(['.', 'e', 'E']) {
            text
        } else {
            format!("{text}.0")
        }
    }
    /// Not a number.
    fn nan(&self) -> String;
    /// Positive infinity.
    fn infinity(&self) -> String;
    /// π.
    fn pi(&self) -> String;
    /// f(argument); `Fun::Sign` is the exported helper.
    fn call(&self, f: Fun, argument: &Code) -> String;
    /// √argument.
    fn sqrt(&self, argument: &Code) -> String;
    /// base^k for an integer k beyond the small powers written as products.
    fn powi(&self, base: &Code, k: i64) -> String;
    /// base^exponent.
    fn pow(&self, base: &Code, exponent: &Code) -> String;
}

/// Powers up to this are written as products.
const SMALL_POWER: i64 = 4;

/// Straight-line code for a set of expressions.
#[derive(Debug, Clone, Default)]
pub struct Block {
    /// `(name, value)` in order: each value uses only names defined earlier.
    pub locals: Vec<(String, String)>,
    /// The code of each root expression (often a local's name).
    pub roots: Vec<String>,
    /// The symbols the code reads.
    pub symbols: BTreeSet<SymId>,
    /// True when the code calls the sign helper.
    pub uses_sign: bool,
}

/// Why an expression cannot be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unexportable {
    /// A symbol that is neither state, parameter nor derived constant.
    #[error("'{symbol}' cannot be computed from the state and the parameters")]
    Uncomputable {
        /// The symbol as printed.
        symbol: String,
    },
    /// The writer lost a subterm it had planned: a bug in vib.
    #[error("internal error: a {what} was not written")]
    NotWritten {
        /// `root` or `subterm`.
        what: &'static str,
    },
}

fn children(store: &Store, id: Id) -> Vec<Id> {
    match store.node(id) {
        Node::Num(_) | Node::Sym(_) => Vec::new(),
        Node::Add(xs) | Node::Mul(xs) => xs.to_vec(),
        Node::Pow(b, e) => vec![*b, *e],
        Node::Call(_, a) => vec![*a],
    }
}

fn is_leaf(store: &Store, id: Id) -> bool {
    matches!(store.node(id), Node::Num(_) | Node::Sym(_))
}

/// The exponent as a number, if it is one.
fn exponent(store: &Store, e: Id) -> Option<Num> {
    store.as_num(e)
}

fn small_integer(n: Num) -> Option<i64> {
    n.as_integer()
        .filter(|k| (2..=SMALL_POWER).contains(&k.abs()))
}

/// Writes `roots` as straight-line code. `symbol(s)` is the code of a
/// symbol (a local, a parameter); locals are named by `names`.
pub fn block(
    store: &Store,
    roots: &[Id],
    syntax: &dyn Syntax,
    names: &mut Names,
    symbol: &dyn Fn(SymId) -> Option<String>,
) -> Result<Block, Unexportable> {
    // Uses of each node by distinct parents (and by the roots).
    let mut uses: FxMap<Id, u32> = FxMap::default();
    let mut needs_local: BTreeSet<Id> = BTreeSet::new();
    let mut seen: BTreeSet<Id> = BTreeSet::new();
    let mut stack: Vec<Id> = Vec::new();
    for &root in roots {
        *uses.entry(root).or_insert(0) += 1;
        stack.push(root);
    }
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        if let Node::Pow(b, e) = store.node(id)
            && exponent(store, *e).and_then(small_integer).is_some()
            && !is_leaf(store, *b)
        {
            // b*b*b needs b computed once.
            needs_local.insert(*b);
        }
        if let Node::Call(Fun::Sin | Fun::Cos, _) = store.node(id) {
            needs_local.insert(id);
        }
        for child in children(store, id) {
            *uses.entry(child).or_insert(0) += 1;
            stack.push(child);
        }
    }
    let local = |id: Id| -> bool {
        !is_leaf(store, id) && (needs_local.contains(&id) || uses.get(&id).is_some_and(|&u| u > 1))
    };
    let mut out = Block::default();
    let mut code: FxMap<Id, Code> = FxMap::default();
    let mut counter = 0usize;
    let mut locals: BTreeSet<Id> = BTreeSet::new();
    for &root in roots {
        // Iterative post-order: deep expressions cannot overflow the stack.
        let mut stack: Vec<(Id, bool)> = vec![(root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if code.contains_key(&id) {
                continue;
            }
            if !expanded {
                stack.push((id, true));
                for child in children(store, id).into_iter().rev() {
                    if !code.contains_key(&child) {
                        stack.push((child, false));
                    }
                }
                continue;
            }
            let written = write_node(store, id, &code, syntax, symbol, &locals, &mut out)?;
            let written = if local(id) {
                locals.insert(id);
                let name = local_name(store, id, names, &code, &mut counter);
                out.locals.push((name.clone(), written.text));
                Code::new(name, Prec::Atom)
            } else {
                written
            };
            code.insert(id, written);
        }
        let root_code = code
            .get(&root)
            .map(|c| c.text.clone())
            .ok_or(Unexportable::NotWritten { what: "root" })?;
        out.roots.push(root_code);
    }
    Ok(out)
}

/// `sin_theta` for sin of a name, else `w1`, `w2`, ….
fn local_name(
    store: &Store,
    id: Id,
    names: &mut Names,
    code: &FxMap<Id, Code>,
    counter: &mut usize,
) -> String {
    if let Node::Call(f @ (Fun::Sin | Fun::Cos), a) = store.node(id)
        && let Some(argument) = code.get(a)
        && argument.is_name()
    {
        return names.fresh(&format!("{}_{}", f.name(), argument.text));
    }
    *counter += 1;
    names.fresh(&format!("w{counter}"))
}

fn child(code: &FxMap<Id, Code>, id: Id) -> Result<&Code, Unexportable> {
    code.get(&id)
        .ok_or(Unexportable::NotWritten { what: "subterm" })
}

fn number(syntax: &dyn Syntax, n: Num) -> Code {
    let x = n.to_f64();
    if x.is_nan() {
        return Code::new(syntax.nan(), Prec::Atom);
    }
    let magnitude = if x.is_infinite() {
        Code::new(syntax.infinity(), Prec::Atom)
    } else if let Num::Rat(p, q) = n
        && q != 1
    {
        Code::new(
            format!(
                "{}/{}",
                syntax.number(p.unsigned_abs() as f64),
                syntax.number(q as f64)
            ),
            Prec::Product,
        )
    } else {
        Code::new(syntax.number(x.abs()), Prec::Atom)
    };
    if x < 0.0 {
        Code::new(format!("-{}", magnitude.at(Prec::Unary)), Prec::Unary)
    } else {
        magnitude
    }
}

/// base^k for an integer k ≥ 1 (base already a name or a leaf).
fn positive_power(syntax: &dyn Syntax, base: &Code, k: i64) -> Code {
    if k == 1 {
        return base.clone();
    }
    if k <= SMALL_POWER {
        let factor = base.at(Prec::Atom);
        let text = vec![factor; k as usize].join("*");
        return Code::new(text, Prec::Product);
    }
    Code::new(syntax.powi(base, k), Prec::Atom)
}

/// base^e for a number e > 0.
fn power_of_number(syntax: &dyn Syntax, base: &Code, e: Num) -> Code {
    if let Some(k) = e.as_integer() {
        return positive_power(syntax, base, k);
    }
    if e == Num::Rat(1, 2) {
        return Code::new(syntax.sqrt(base), Prec::Atom);
    }
    Code::new(syntax.pow(base, &number(syntax, e)), Prec::Atom)
}

/// A product: the coefficient and the factors over the denominator's factors.
fn product(
    syntax: &dyn Syntax,
    coefficient: Num,
    numerator: &[Code],
    denominator: &[Code],
) -> Code {
    let mut top: Vec<Code> = Vec::new();
    let mut bottom: Vec<Code> = Vec::new();
    match coefficient {
        Num::Rat(p, q) => {
            if p.unsigned_abs() != 1 {
                top.push(Code::new(
                    syntax.number(p.unsigned_abs() as f64),
                    Prec::Atom,
                ));
            }
            if q != 1 {
                bottom.push(Code::new(syntax.number(q as f64), Prec::Atom));
            }
        }
        Num::Float(x) => {
            if x.abs() != 1.0 {
                top.push(number(syntax, Num::Float(x.abs())));
            }
        }
    }
    top.extend(numerator.iter().cloned());
    bottom.extend(denominator.iter().cloned());
    let (top_text, top_prec) = match top.as_slice() {
        [] => (syntax.number(1.0), Prec::Atom),
        [only] if only.prec >= Prec::Product => (only.text.clone(), only.prec),
        [only] => (only.at(Prec::Atom), Prec::Atom),
        many => (
            many.iter()
                .map(|c| c.at(Prec::Product))
                .collect::<Vec<_>>()
                .join("*"),
            Prec::Product,
        ),
    };
    let (text, prec) = match bottom.as_slice() {
        [] => (top_text, top_prec),
        [only] if only.prec == Prec::Atom => (
            format!("{}/{}", wrap_unary(&top_text, top_prec), only.text),
            Prec::Product,
        ),
        many => (
            format!(
                "{}/({})",
                wrap_unary(&top_text, top_prec),
                many.iter()
                    .map(|c| c.at(Prec::Product))
                    .collect::<Vec<_>>()
                    .join("*")
            ),
            Prec::Product,
        ),
    };
    if coefficient.is_negative() {
        Code::new(format!("-{}", wrap_unary(&text, prec)), Prec::Unary)
    } else {
        Code::new(text, prec)
    }
}

/// A leading unary minus stays readable: `(-a)` where another operator follows or precedes.
fn wrap_unary(text: &str, prec: Prec) -> String {
    if prec == Prec::Unary {
        format!("({text})")
    } else {
        text.to_string()
    }
}

/// The factors of a product node: (coefficient, numerator, denominator);
/// a factor with a negative numeric exponent goes to the denominator
/// unless it is a local of its own.
fn factors(
    store: &Store,
    xs: &[Id],
    code: &FxMap<Id, Code>,
    locals: &BTreeSet<Id>,
    syntax: &dyn Syntax,
) -> Result<(Num, Vec<Code>, Vec<Code>), Unexportable> {
    let mut coefficient = Num::ONE;
    let mut numerator = Vec::new();
    let mut denominator = Vec::new();
    for &x in xs {
        if let Some(n) = store.as_num(x) {
            coefficient = coefficient.mul(n);
            continue;
        }
        if !locals.contains(&x)
            && let Node::Pow(b, e) = store.node(x)
            && let Some(n) = exponent(store, *e)
            && n.is_negative()
            && *b != store.zero()
        {
            denominator.push(power_of_number(syntax, child(code, *b)?, n.neg()));
        } else {
            numerator.push(child(code, x)?.clone());
        }
    }
    Ok((coefficient, numerator, denominator))
}

fn write_node(
    store: &Store,
    id: Id,
    code: &FxMap<Id, Code>,
    syntax: &dyn Syntax,
    symbol: &dyn Fn(SymId) -> Option<String>,
    locals: &BTreeSet<Id>,
    out: &mut Block,
) -> Result<Code, Unexportable> {
    Ok(match store.node(id) {
        Node::Num(n) => number(syntax, *n),
        Node::Sym(s) => {
            out.symbols.insert(*s);
            let name = symbol(*s).ok_or_else(|| Unexportable::Uncomputable {
                symbol: store.symbol_display_name(*s).to_string(),
            })?;
            Code::new(name, Prec::Atom)
        }
        Node::Add(xs) => {
            // Each term as (negative?, magnitude); a positive term goes first.
            let mut terms: Vec<(bool, Code)> = Vec::with_capacity(xs.len());
            for &x in xs.iter() {
                let written = child(code, x)?;
                let term = match store.node(x) {
                    Node::Num(n) if n.is_negative() => (true, number(syntax, n.neg())),
                    Node::Mul(ys) if !locals.contains(&x) => {
                        let (c, top, bottom) = factors(store, ys, code, locals, syntax)?;
                        if c.is_negative() {
                            (true, product(syntax, c.neg(), &top, &bottom))
                        } else {
                            (false, written.clone())
                        }
                    }
                    _ => (false, written.clone()),
                };
                terms.push(term);
            }
            if let Some(first) = terms.iter().position(|t| !t.0) {
                let positive = terms.remove(first);
                terms.insert(0, positive);
            }
            let mut text = String::new();
            for (i, (negative, term)) in terms.iter().enumerate() {
                match (i, negative) {
                    (0, false) => text.push_str(&term.at(Prec::Sum)),
                    (0, true) => {
                        text.push('-');
                        text.push_str(&term.at(Prec::Product));
                    }
                    (_, false) => {
                        text.push_str(" + ");
                        text.push_str(&term.at(Prec::Sum));
                    }
                    (_, true) => {
                        text.push_str(" - ");
                        text.push_str(&term.at(Prec::Product));
                    }
                }
            }
            Code::new(text, Prec::Sum)
        }
        Node::Mul(xs) => {
            let (c, top, bottom) = factors(store, xs, code, locals, syntax)?;
            product(syntax, c, &top, &bottom)
        }
        Node::Pow(b, e) => {
            let base = child(code, *b)?;
            match exponent(store, *e) {
                Some(n) if *b == store.zero() && n.is_negative() => {
                    // The store's one undefined node, 0^(negative).
                    Code::new(syntax.nan(), Prec::Atom)
                }
                Some(n) if n.is_negative() => {
                    let bottom = power_of_number(syntax, base, n.neg());
                    product(syntax, Num::ONE, &[], &[bottom])
                }
                Some(n) => power_of_number(syntax, base, n),
                None => {
                    let exponent = child(code, *e)?;
                    Code::new(syntax.pow(base, exponent), Prec::Atom)
                }
            }
        }
        Node::Call(f, a) => {
            if *f == Fun::Sign {
                out.uses_sign = true;
            }
            let argument = child(code, *a)?;
            Code::new(syntax.call(*f, argument), Prec::Atom)
        }
    })
}
