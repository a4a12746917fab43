//! The expression store: every expression is a node in one arena, and
//! identical subterms are shared (hash-consing), so equality is an id
//! comparison. Children live in one arena and a lookup hashes a slice, so
//! interning allocates nothing. The constructors, in `canonical`, keep every
//! node in canonical form.

use super::number::Num;
use rustc_hash::FxHasher;
use std::cmp::Ordering;
use std::hash::{Hash, Hasher};

pub use rustc_hash::FxHashMap as FxMap;

mod canonical;
mod product;

/// A set of symbol bits ([`Store::mask`]).
pub type Mask = u128;

/// The mask bits given to time and motion symbols; constants share the rest.
const MOTION_BITS: u32 = 112;

/// An expression: an index into the store.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub(crate) u32);

/// A symbol: an index into the store's symbol table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymId(pub(crate) u32);

impl SymId {
    /// The index in the symbol table (and in value vectors for evaluation).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

pub use crate::function::Fun;

/// A node of the store, borrowed from it. Children of `Add` and `Mul` are
/// sorted by [`Store::cmp_structure`] (never by id, so printed and exported
/// term order does not depend on the order nodes were made); a `Mul` holds at most one numeric coefficient, first. The
/// fields are references into the store (so matching reads like matching a
/// `&Node` did), and the same type is the interning table's key: a lookup
/// hashes and compares a slice of the child arena and allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node<'a> {
    /// A number.
    Num(&'a Num),
    /// A symbol.
    Sym(&'a SymId),
    /// A sum of at least two terms.
    Add(&'a [Id]),
    /// A product of at least two factors.
    Mul(&'a [Id]),
    /// base ^ exponent
    Pow(&'a Id, &'a Id),
    /// f(argument)
    Call(&'a Fun, &'a Id),
}

/// The tag of each node kind in [`Store::structural_hash`] and [`Store::cmp_structure`].
fn kind_tag(node: &Node<'_>) -> u8 {
    match node {
        Node::Num(_) => 0,
        Node::Sym(_) => 1,
        Node::Add(_) => 2,
        Node::Mul(_) => 3,
        Node::Pow(..) => 4,
        Node::Call(..) => 5,
    }
}

/// The final mix of a structural hash (MurmurHash3's fmix64), so that the
/// interning table's probe bits are spread whatever the structure.
fn avalanche(mut h: u64) -> u64 {
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    h ^ (h >> 33)
}

/// A node as stored: numbers are indices into the number table, child lists
/// ranges (start, length) of the one child arena.
#[derive(Debug, Clone, Copy)]
enum Packed {
    Num(u32),
    Sym(SymId),
    Add(u32, u32),
    Mul(u32, u32),
    Pow(Id, Id),
    Call(Fun, Id),
}

/// A node by value, borrowing nothing from the store (so the store can be
/// changed while it is matched): child lists are [`Span`]s of the arena.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Shape {
    Num(Num),
    Sym(SymId),
    Add(Span),
    Mul(Span),
    Pow(Id, Id),
    Call(Fun, Id),
}

/// A child list of the arena: read it with [`Store::child`] or [`Store::list`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Span {
    start: u32,
    len: u32,
}

impl Span {
    /// The number of children.
    pub(crate) fn len(self) -> usize {
        self.len as usize
    }
}

/// "Not known yet" in [`Store`]'s cache of coefficient splits.
const UNKNOWN: Id = Id(u32::MAX);

/// What a symbol stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SymKind {
    /// A parameter or derived constant, with a numeric value.
    Constant,
    /// π.
    Pi,
    /// Time `t`.
    Time,
    /// Generalized coordinate `q_i`.
    Coord(usize),
    /// Its velocity `q_i'`.
    Velocity(usize),
    /// Its acceleration `q_i''`.
    Acceleration(usize),
}

/// An entry of the symbol table.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbol {
    /// The base name (`θ1`; velocities print with primes added).
    pub name: String,
    /// What it is.
    pub kind: SymKind,
    /// Numeric value for constants and π (0 otherwise).
    pub value: f64,
    /// Display order: lower prints first in a product.
    pub rank: u32,
}

/// The arena of expressions.
#[derive(Debug, Clone)]
pub struct Store {
    nodes: Vec<Packed>,
    /// The child lists of every sum and product, one after another.
    children: Vec<Id>,
    /// The number table.
    nums: Vec<Num>,
    /// Per node: the product without its numeric coefficient once
    /// [`Store::split_coefficient`] has looked it up ([`UNKNOWN`] before).
    rests: Vec<Id>,
    /// Per node: the bits ([`Store::symbol_bit`]) of the symbols in it.
    masks: Vec<Mask>,
    min_ranks: Vec<u32>,
    max_ranks: Vec<u32>,
    /// One bit per node: set when [`Store::expand`] gives the node itself
    /// (see [`Store::is_expanded`]).
    expanded: Vec<u64>,
    /// The structural hash of each node (so growing the table rehashes
    /// nothing): computed from its children's hashes, never their ids, it is
    /// also the key of the canonical order of children ([`Store::cmp_structure`]).
    hashes: Vec<u64>,
    /// Ids by the hash of their node: the interning table.
    table: hashbrown::HashTable<Id>,
    symbols: Vec<Symbol>,
    symbol_nodes: Vec<Id>,
    /// Per symbol: its bit in the masks.
    symbol_bits: Vec<u8>,
    /// The symbols of time and motion, and the constants, made so far.
    motion_symbols: u32,
    constant_symbols: u32,
    coordinates: Vec<[SymId; 3]>,
    time: Option<SymId>,
    pi: Option<SymId>,
    pub(crate) diff_cache: FxMap<(Id, SymId), Id>,
    add_scratch: AddScratch,
    mul_scratch: MulScratch,
    /// A work vector for building one child list.
    list_scratch: Vec<Id>,
    pub(crate) expand_cache: FxMap<Id, Id>,
    pub(crate) simplify_cache: FxMap<Id, Id>,
}

/// The work vectors of [`Store::add`]: terms to flatten, (rest, coefficient)
/// pairs, the collected terms.
#[derive(Debug, Clone, Default)]
struct AddScratch {
    stack: Vec<Id>,
    /// (rest, coefficient, the term itself)
    parts: Vec<(Id, Num, Id)>,
    /// The numeric terms.
    numbers: Vec<Num>,
    out: Vec<Id>,
}

/// The work vectors of [`Store::mul`]: factors to flatten, (base, exponent)
/// pairs, the combined factors.
#[derive(Debug, Clone, Default)]
struct MulScratch {
    stack: Vec<Id>,
    /// (base, exponent, the factor itself)
    parts: Vec<(Id, Id, Id)>,
    /// The numeric factors.
    numbers: Vec<Num>,
    out: Vec<Id>,
}

const ZERO: Id = Id(0);
const ONE: Id = Id(1);
const MINUS_ONE: Id = Id(2);

/// Display ranks at or above this belong to time, coordinates, velocities, accelerations.
pub const RANK_TIME: u32 = 2_000_000;
/// Display ranks at or above this are velocities (and accelerations).
pub const RANK_VELOCITY: u32 = 4_000_000;
/// Display ranks at or above this are accelerations.
pub const RANK_ACCELERATION: u32 = 5_000_000;

/// The rank classes: constants first, then time, coordinates, velocities, accelerations.
fn rank_class(kind: SymKind) -> u32 {
    match kind {
        SymKind::Pi => 0,
        SymKind::Constant => 1,
        SymKind::Time => 2,
        SymKind::Coord(_) => 3,
        SymKind::Velocity(_) => 4,
        SymKind::Acceleration(_) => 5,
    }
}

impl Default for Store {
    fn default() -> Self {
        Self::new()
    }
}

impl Store {
    /// An empty store holding only 0, 1 and −1.
    pub fn new() -> Store {
        let mut store = Store {
            nodes: Vec::new(),
            children: Vec::new(),
            nums: Vec::new(),
            rests: Vec::new(),
            masks: Vec::new(),
            min_ranks: Vec::new(),
            max_ranks: Vec::new(),
            expanded: Vec::new(),
            hashes: Vec::new(),
            table: hashbrown::HashTable::new(),
            symbols: Vec::new(),
            symbol_nodes: Vec::new(),
            symbol_bits: Vec::new(),
            motion_symbols: 0,
            constant_symbols: 0,
            coordinates: Vec::new(),
            time: None,
            pi: None,
            diff_cache: FxMap::default(),
            add_scratch: AddScratch::default(),
            mul_scratch: MulScratch::default(),
            list_scratch: Vec::new(),
            expand_cache: FxMap::default(),
            simplify_cache: FxMap::default(),
        };
        store.intern_num(Num::ZERO);
        store.intern_num(Num::ONE);
        store.intern_num(Num::MINUS_ONE);
        store
    }

    /// Number of nodes (a measure of memory use).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Drops the memo of [`Store::expand`] (every expansion is a pure
    /// function of its input's structure, so later calls give the same
    /// nodes, only recomputed): for a phase that expands little of what came
    /// before, so the store's growth can reuse the memory.
    pub fn forget_expansions(&mut self) {
        self.expand_cache = FxMap::default();
    }

    /// Never empty: 0, 1 and −1 are always there.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The node behind an id.
    #[inline]
    pub fn node(&self, id: Id) -> Node<'_> {
        self.unpack(&self.nodes[id.0 as usize])
    }

    #[inline]
    fn unpack<'a>(&'a self, packed: &'a Packed) -> Node<'a> {
        match packed {
            Packed::Num(i) => Node::Num(&self.nums[*i as usize]),
            Packed::Sym(s) => Node::Sym(s),
            Packed::Add(start, len) => Node::Add(self.span(*start, *len)),
            Packed::Mul(start, len) => Node::Mul(self.span(*start, *len)),
            Packed::Pow(b, e) => Node::Pow(b, e),
            Packed::Call(f, a) => Node::Call(f, a),
        }
    }

    #[inline]
    fn span(&self, start: u32, len: u32) -> &[Id] {
        &self.children[start as usize..(start + len) as usize]
    }

    /// A node by value (see [`Shape`]).
    #[inline]
    pub(crate) fn shape(&self, id: Id) -> Shape {
        match self.nodes[id.0 as usize] {
            Packed::Num(i) => Shape::Num(self.nums[i as usize]),
            Packed::Sym(s) => Shape::Sym(s),
            Packed::Add(start, len) => Shape::Add(Span { start, len }),
            Packed::Mul(start, len) => Shape::Mul(Span { start, len }),
            Packed::Pow(b, e) => Shape::Pow(b, e),
            Packed::Call(f, a) => Shape::Call(f, a),
        }
    }

    /// Child `k` of a child list.
    pub(crate) fn child(&self, span: Span, k: usize) -> Id {
        self.children[span.start as usize + k]
    }

    /// `f` of each child of a list, in order (the store may grow meanwhile:
    /// children are read by index).
    pub(crate) fn map_children(
        &mut self,
        span: Span,
        mut f: impl FnMut(&mut Store, Id) -> Id,
    ) -> Vec<Id> {
        (0..span.len())
            .map(|k| {
                let x = self.child(span, k);
                f(self, x)
            })
            .collect()
    }

    /// A child list as a slice.
    pub(crate) fn list(&self, span: Span) -> &[Id] {
        self.span(span.start, span.len)
    }

    /// The stored form of a node (a copy: it borrows nothing).
    fn packed(&self, id: Id) -> Packed {
        self.nodes[id.0 as usize]
    }

    /// 0
    pub fn zero(&self) -> Id {
        ZERO
    }
    /// 1
    pub fn one(&self) -> Id {
        ONE
    }
    /// −1
    pub fn minus_one(&self) -> Id {
        MINUS_ONE
    }

    /// The symbol table.
    pub fn symbols(&self) -> &[Symbol] {
        &self.symbols
    }

    /// One symbol.
    pub fn symbol(&self, s: SymId) -> &Symbol {
        &self.symbols[s.0 as usize]
    }

    /// Looks a symbol up by its printed name (`x`, `x'`, `x''`, `t`, `pi`).
    pub fn find_symbol(&self, printed: &str) -> Option<SymId> {
        (0..self.symbols.len() as u32)
            .map(SymId)
            .find(|&s| self.symbol_display_name(s) == printed)
    }

    /// The printed name of a symbol: primes for velocities and accelerations.
    pub fn symbol_display_name(&self, s: SymId) -> String {
        let sym = self.symbol(s);
        match sym.kind {
            SymKind::Velocity(_) => format!("{}'", sym.name),
            SymKind::Acceleration(_) => format!("{}''", sym.name),
            _ => sym.name.clone(),
        }
    }

    fn add_symbol(&mut self, name: &str, kind: SymKind, value: f64) -> SymId {
        let id = SymId(self.symbols.len() as u32);
        let rank = rank_class(kind) * 1_000_000 + self.symbols.len() as u32;
        // Time and motion symbols, the ones derivatives are taken by, get a
        // bit each while there are bits; constants share the last few.
        let bit = if matches!(kind, SymKind::Constant | SymKind::Pi) {
            self.constant_symbols += 1;
            MOTION_BITS + (self.constant_symbols - 1) % (Mask::BITS - MOTION_BITS)
        } else {
            self.motion_symbols += 1;
            (self.motion_symbols - 1) % MOTION_BITS
        };
        self.symbol_bits.push(bit as u8);
        self.symbols.push(Symbol {
            name: name.to_string(),
            kind,
            value,
            rank,
        });
        let node = self.intern_leaf(Packed::Sym(id));
        self.symbol_nodes.push(node);
        id
    }

    /// A new constant symbol (a parameter or derived constant) with its value.
    pub fn constant(&mut self, name: &str, value: f64) -> SymId {
        self.add_symbol(name, SymKind::Constant, value)
    }

    /// A new coordinate with its velocity and acceleration symbols: `[q, q', q'']`.
    pub fn coordinate(&mut self, name: &str) -> [SymId; 3] {
        let i = self.coordinates.len();
        let q = self.add_symbol(name, SymKind::Coord(i), 0.0);
        let v = self.add_symbol(name, SymKind::Velocity(i), 0.0);
        let a = self.add_symbol(name, SymKind::Acceleration(i), 0.0);
        self.coordinates.push([q, v, a]);
        [q, v, a]
    }

    /// The coordinates, each as `[q, q', q'']`.
    pub fn coordinates(&self) -> &[[SymId; 3]] {
        &self.coordinates
    }

    /// The time symbol `t` (created on first use).
    pub fn time(&mut self) -> SymId {
        match self.time {
            Some(t) => t,
            None => {
                let t = self.add_symbol("t", SymKind::Time, 0.0);
                self.time = Some(t);
                t
            }
        }
    }

    /// The time symbol if it was ever created.
    pub fn time_if_used(&self) -> Option<SymId> {
        self.time
    }

    /// The symbol π (created on first use).
    pub fn pi(&mut self) -> Id {
        let s = match self.pi {
            Some(p) => p,
            None => {
                let p = self.add_symbol("pi", SymKind::Pi, std::f64::consts::PI);
                self.pi = Some(p);
                p
            }
        };
        self.sym(s)
    }

    /// The expression of a symbol.
    pub fn sym(&self, s: SymId) -> Id {
        self.symbol_nodes[s.0 as usize]
    }

    /// The symbol, if the expression is one.
    pub fn as_symbol(&self, id: Id) -> Option<SymId> {
        match self.node(id) {
            Node::Sym(s) => Some(*s),
            _ => None,
        }
    }

    /// The number, if the expression is one.
    pub fn as_num(&self, id: Id) -> Option<Num> {
        match self.node(id) {
            Node::Num(n) => Some(*n),
            _ => None,
        }
    }

    /// A bitmask of the symbols an expression may depend on: every symbol
    /// in it has its bit set ([`Store::symbol_bit`]; a bit shared by two
    /// symbols can only say "maybe").
    pub fn mask(&self, id: Id) -> Mask {
        self.masks[id.0 as usize]
    }

    /// The bit of a symbol in [`Store::mask`]: the first 112 symbols of
    /// time and motion (37 coordinates with t) have one each, the others
    /// share them in turn; constants share the last 16.
    pub fn symbol_bit(&self, s: SymId) -> Mask {
        let bit = self.symbol_bits.get(s.index()).copied().unwrap_or(0);
        1 << bit
    }

    /// True when the expression may depend on the symbol (false is certain).
    pub fn may_depend(&self, id: Id, s: SymId) -> bool {
        self.mask(id) & self.symbol_bit(s) != 0
    }

    /// The smallest display rank of any symbol in the expression.
    pub fn min_rank(&self, id: Id) -> u32 {
        self.min_ranks[id.0 as usize]
    }

    /// The largest display rank of any symbol in the expression (0 for numbers).
    pub fn max_rank(&self, id: Id) -> u32 {
        self.max_ranks[id.0 as usize]
    }

    /// True when [`Store::expand`] is known to give the node itself: a
    /// number, a symbol, or a node of expanded children that expand would
    /// rebuild unchanged (a sum without a number term, a product without a
    /// sum factor, a power other than a sum to an integer 2…32, a call).
    #[inline]
    pub fn is_expanded(&self, id: Id) -> bool {
        let i = id.0 as usize;
        self.expanded[i / 64] >> (i % 64) & 1 == 1
    }

    /// [`Store::is_expanded`] of a node about to be pushed, from its children's.
    fn expanded_when_pushed(&self, packed: Packed) -> bool {
        let done = |x: &Id| self.is_expanded(*x);
        let is_sum = |x: &Id| matches!(self.nodes[x.0 as usize], Packed::Add(..));
        match packed {
            Packed::Num(_) | Packed::Sym(_) => true,
            Packed::Add(start, len) => self.span(start, len).iter().all(|x| {
                done(x) && !matches!(self.nodes[x.0 as usize], Packed::Add(..) | Packed::Num(_))
            }),
            Packed::Mul(start, len) => self.span(start, len).iter().all(|x| done(x) && !is_sum(x)),
            Packed::Pow(b, e) => {
                let power_of_sum = is_sum(&b)
                    && matches!(self.as_num(e).and_then(Num::as_integer), Some(n) if (2..=32).contains(&n));
                done(&b) && done(&e) && !power_of_sum
            }
            Packed::Call(_, a) => done(&a),
        }
    }

    /// True when the expression holds no time, coordinate, velocity or acceleration.
    pub fn is_constant(&self, id: Id) -> bool {
        self.max_rank(id) < RANK_TIME
    }

    /// The hash of a node from its own data and its children's structural
    /// hashes: equal structures hash alike whatever their ids.
    pub(crate) fn structural_hash(&self, node: Node<'_>) -> u64 {
        let mut hasher = FxHasher::default();
        kind_tag(&node).hash(&mut hasher);
        match node {
            Node::Num(n) => n.hash(&mut hasher),
            Node::Sym(s) => s.0.hash(&mut hasher),
            Node::Add(xs) | Node::Mul(xs) => {
                xs.len().hash(&mut hasher);
                for x in xs {
                    self.hashes[x.0 as usize].hash(&mut hasher);
                }
            }
            Node::Pow(b, e) => {
                self.hashes[b.0 as usize].hash(&mut hasher);
                self.hashes[e.0 as usize].hash(&mut hasher);
            }
            Node::Call(f, a) => {
                f.hash(&mut hasher);
                self.hashes[a.0 as usize].hash(&mut hasher);
            }
        }
        avalanche(hasher.finish())
    }

    /// The canonical order of the children of sums and products: by the
    /// largest display rank of a symbol in them (numbers, then constants in
    /// declaration order, then time, coordinates, velocities,
    /// accelerations), then by structural hash, then (on the rare equal
    /// hash) by structure. A total order that never looks at ids.
    pub fn cmp_structure(&self, a: Id, b: Id) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (i, j) = (a.0 as usize, b.0 as usize);
        (self.max_ranks[i], self.hashes[i])
            .cmp(&(self.max_ranks[j], self.hashes[j]))
            .then_with(|| self.cmp_shapes(a, b))
    }

    /// [`Store::cmp_structure`] of two different nodes with equal keys: kind,
    /// then data, then children in order.
    fn cmp_shapes(&self, a: Id, b: Id) -> Ordering {
        let (x, y) = (self.node(a), self.node(b));
        kind_tag(&x).cmp(&kind_tag(&y)).then_with(|| match (x, y) {
            (Node::Num(m), Node::Num(n)) => m.total_cmp(*n).then_with(|| match (m, n) {
                (Num::Rat(p, q), Num::Rat(r, s)) => (p, q).cmp(&(r, s)),
                _ => Ordering::Equal,
            }),
            (Node::Sym(s), Node::Sym(t)) => s.cmp(t),
            (Node::Add(xs), Node::Add(ys)) | (Node::Mul(xs), Node::Mul(ys)) => {
                self.cmp_lists(xs, ys)
            }
            (Node::Pow(b, e), Node::Pow(c, f)) => self
                .cmp_structure(*b, *c)
                .then_with(|| self.cmp_structure(*e, *f)),
            (Node::Call(f, u), Node::Call(g, v)) => {
                f.cmp(g).then_with(|| self.cmp_structure(*u, *v))
            }
            _ => Ordering::Equal,
        })
    }

    /// Lists compared by [`Store::cmp_structure`]: length, then child by child.
    pub(crate) fn cmp_lists(&self, xs: &[Id], ys: &[Id]) -> Ordering {
        xs.len().cmp(&ys.len()).then_with(|| {
            xs.iter()
                .zip(ys)
                .map(|(&x, &y)| self.cmp_structure(x, y))
                .find(|o| o.is_ne())
                .unwrap_or(Ordering::Equal)
        })
    }

    /// The id of a node without a child list or number (a symbol, power or call).
    fn intern_leaf(&mut self, packed: Packed) -> Id {
        let key = self.unpack(&packed);
        let hash = self.structural_hash(key);
        if let Some(id) = self.lookup(key, hash) {
            return id;
        }
        self.push(packed, hash)
    }

    fn intern_num(&mut self, n: Num) -> Id {
        let key = Node::Num(&n);
        let hash = self.structural_hash(key);
        if let Some(id) = self.lookup(key, hash) {
            return id;
        }
        let i = self.nums.len() as u32;
        self.nums.push(n);
        self.push(Packed::Num(i), hash)
    }

    #[inline]
    fn lookup(&self, key: Node<'_>, hash: u64) -> Option<Id> {
        self.table.find(hash, |&id| self.node(id) == key).copied()
    }

    /// The id of a sum (`add`) or product of children already canonical.
    fn intern_list(&mut self, add: bool, children: &[Id]) -> Id {
        let key = if add {
            Node::Add(children)
        } else {
            Node::Mul(children)
        };
        let hash = self.structural_hash(key);
        if let Some(id) = self.lookup(key, hash) {
            return id;
        }
        let start = self.children.len() as u32;
        self.children.extend_from_slice(children);
        let len = children.len() as u32;
        self.push(
            if add {
                Packed::Add(start, len)
            } else {
                Packed::Mul(start, len)
            },
            hash,
        )
    }

    /// Appends a node that the table does not hold, with its dependency
    /// mask and rank range.
    fn push(&mut self, packed: Packed, hash: u64) -> Id {
        let (mask, min_rank, max_rank) = match packed {
            Packed::Num(_) => (0, u32::MAX, 0),
            Packed::Sym(s) => {
                let rank = self.symbols[s.0 as usize].rank;
                (self.symbol_bit(s), rank, rank)
            }
            Packed::Add(start, len) | Packed::Mul(start, len) => {
                let mut mask = 0;
                let mut min_rank = u32::MAX;
                let mut max_rank = 0;
                for x in &self.children[start as usize..(start + len) as usize] {
                    let i = x.0 as usize;
                    mask |= self.masks[i];
                    min_rank = min_rank.min(self.min_ranks[i]);
                    max_rank = max_rank.max(self.max_ranks[i]);
                }
                (mask, min_rank, max_rank)
            }
            Packed::Pow(b, e) => {
                let (b, e) = (b.0 as usize, e.0 as usize);
                (
                    self.masks[b] | self.masks[e],
                    self.min_ranks[b].min(self.min_ranks[e]),
                    self.max_ranks[b].max(self.max_ranks[e]),
                )
            }
            Packed::Call(_, a) => {
                let a = a.0 as usize;
                (self.masks[a], self.min_ranks[a], self.max_ranks[a])
            }
        };
        let expanded = self.expanded_when_pushed(packed);
        let id = Id(self.nodes.len() as u32);
        let i = id.0 as usize;
        if i.is_multiple_of(64) {
            self.expanded.push(0);
        }
        if let Some(word) = self.expanded.last_mut() {
            *word |= u64::from(expanded) << (i % 64);
        }
        self.nodes.push(packed);
        self.rests.push(UNKNOWN);
        self.masks.push(mask);
        self.min_ranks.push(min_rank);
        self.max_ranks.push(max_rank);
        self.hashes.push(hash);
        let hashes = &self.hashes;
        self.table
            .insert_unique(hash, id, |&id| hashes[id.0 as usize]);
        id
    }
}
