//! Compilation of expressions into a flat instruction tape evaluated over
//! f64: every shared subterm is computed once, constant subterms are folded
//! at compile time, and evaluation allocates nothing.

use super::number::Num;
use super::store::{Fun, FxMap, Id, Node, Store, SymId, SymKind};

#[derive(Debug, Clone, Copy)]
enum Op {
    Const(f64),
    Input(u32),
    Add(u32, u32),
    Mul(u32, u32),
    Recip(u32),
    Square(u32),
    PowI(u32, i32),
    Sqrt(u32),
    PowF(u32, f64),
    Pow(u32, u32),
    Call(Fun, u32),
}

/// A compiled set of expressions.
#[derive(Debug, Clone)]
pub struct Tape {
    ops: Vec<Op>,
    operands: Vec<u32>,
    outputs: Vec<u32>,
    inputs: usize,
}

/// Why an expression could not be compiled.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnboundSymbol(pub String);

impl Tape {
    /// Compiles `outputs`. The symbols in `inputs` are read, by position,
    /// from the input slice at evaluation; every other symbol must be a
    /// constant (its value from the symbol table is folded in).
    pub fn compile(store: &Store, outputs: &[Id], inputs: &[SymId]) -> Result<Tape, UnboundSymbol> {
        let input_slot: FxMap<SymId, u32> = inputs
            .iter()
            .enumerate()
            .map(|(i, &s)| (s, i as u32))
            .collect();
        let mut tape = Tape {
            ops: Vec::new(),
            operands: Vec::new(),
            outputs: Vec::with_capacity(outputs.len()),
            inputs: inputs.len(),
        };
        let mut register: FxMap<Id, u32> = FxMap::default();
        let mut constant_value: Vec<Option<f64>> = Vec::new();
        let mut folded_values: Vec<f64> = Vec::new();
        for &root in outputs {
            // Iterative post-order so deep expressions cannot overflow the stack.
            let mut stack: Vec<(Id, bool)> = vec![(root, false)];
            while let Some((e, expanded)) = stack.pop() {
                if register.contains_key(&e) {
                    continue;
                }
                let children = children(store, e);
                if !expanded {
                    stack.push((e, true));
                    for c in children.iter().rev() {
                        if !register.contains_key(c) {
                            stack.push((*c, false));
                        }
                    }
                    continue;
                }
                let regs: Vec<u32> = children.iter().map(|c| register[c]).collect();
                let all_constant = regs.iter().all(|&r| constant_value[r as usize].is_some());
                let op = match store.node(e) {
                    Node::Num(n) => Op::Const(n.to_f64()),
                    Node::Sym(s) => match input_slot.get(s) {
                        Some(&slot) => Op::Input(slot),
                        None => {
                            let sym = store.symbol(*s);
                            match sym.kind {
                                SymKind::Constant | SymKind::Pi => Op::Const(sym.value),
                                _ => return Err(UnboundSymbol(store.symbol_display_name(*s))),
                            }
                        }
                    },
                    Node::Add(_) => {
                        let start = tape.operands.len() as u32;
                        tape.operands.extend_from_slice(&regs);
                        Op::Add(start, regs.len() as u32)
                    }
                    Node::Mul(_) => {
                        let start = tape.operands.len() as u32;
                        tape.operands.extend_from_slice(&regs);
                        Op::Mul(start, regs.len() as u32)
                    }
                    Node::Pow(_, x) => {
                        let b = regs[0];
                        match store.as_num(*x) {
                            Some(Num::Rat(-1, 1)) => Op::Recip(b),
                            Some(Num::Rat(2, 1)) => Op::Square(b),
                            Some(Num::Rat(1, 2)) => Op::Sqrt(b),
                            Some(n) => match n.as_integer().and_then(|k| i32::try_from(k).ok()) {
                                Some(k) => Op::PowI(b, k),
                                None => Op::PowF(b, n.to_f64()),
                            },
                            None => Op::Pow(b, regs[1]),
                        }
                    }
                    Node::Call(f, _) => Op::Call(*f, regs[0]),
                };
                let folded = if all_constant && !matches!(op, Op::Input(_)) {
                    Some(tape.apply(op, &[], &folded_values))
                } else {
                    None
                };
                let op = match folded {
                    Some(v) => Op::Const(v),
                    None => op,
                };
                let r = tape.ops.len() as u32;
                tape.ops.push(op);
                let value = match op {
                    Op::Const(v) => Some(v),
                    _ => None,
                };
                constant_value.push(value);
                folded_values.push(value.unwrap_or(0.0));
                register.insert(e, r);
            }
            tape.outputs.push(register[&root]);
        }
        tape.prune();
        Ok(tape)
    }

    /// Drops constants that were folded into others and are no longer read.
    fn prune(&mut self) {
        let n = self.ops.len();
        let mut live = vec![false; n];
        for &o in &self.outputs {
            live[o as usize] = true;
        }
        for i in (0..n).rev() {
            if !live[i] {
                continue;
            }
            for r in self.reads(self.ops[i]) {
                live[r as usize] = true;
            }
        }
        let mut new_index = vec![0u32; n];
        let mut ops = Vec::new();
        let mut operands = Vec::new();
        for i in 0..n {
            if !live[i] {
                continue;
            }
            new_index[i] = ops.len() as u32;
            let m = |r: u32| new_index[r as usize];
            let op = match self.ops[i] {
                Op::Add(s, l) | Op::Mul(s, l) => {
                    let start = operands.len() as u32;
                    for k in s..s + l {
                        operands.push(m(self.operands[k as usize]));
                    }
                    if matches!(self.ops[i], Op::Add(..)) {
                        Op::Add(start, l)
                    } else {
                        Op::Mul(start, l)
                    }
                }
                Op::Recip(a) => Op::Recip(m(a)),
                Op::Square(a) => Op::Square(m(a)),
                Op::PowI(a, k) => Op::PowI(m(a), k),
                Op::Sqrt(a) => Op::Sqrt(m(a)),
                Op::PowF(a, x) => Op::PowF(m(a), x),
                Op::Pow(a, b) => Op::Pow(m(a), m(b)),
                Op::Call(f, a) => Op::Call(f, m(a)),
                other => other,
            };
            ops.push(op);
        }
        self.outputs = self
            .outputs
            .iter()
            .map(|&o| new_index[o as usize])
            .collect();
        self.ops = ops;
        self.operands = operands;
    }

    fn reads(&self, op: Op) -> Vec<u32> {
        match op {
            Op::Const(_) | Op::Input(_) => Vec::new(),
            Op::Add(s, l) | Op::Mul(s, l) => self.operands[s as usize..(s + l) as usize].to_vec(),
            Op::Recip(a)
            | Op::Square(a)
            | Op::PowI(a, _)
            | Op::Sqrt(a)
            | Op::PowF(a, _)
            | Op::Call(_, a) => {
                vec![a]
            }
            Op::Pow(a, b) => vec![a, b],
        }
    }

    #[inline(always)]
    fn apply(&self, op: Op, inputs: &[f64], regs: &[f64]) -> f64 {
        let r = |i: u32| regs[i as usize];
        match op {
            Op::Const(v) => v,
            Op::Input(i) => inputs[i as usize],
            Op::Add(s, l) => self.operands[s as usize..(s + l) as usize]
                .iter()
                .map(|&i| r(i))
                .sum(),
            Op::Mul(s, l) => self.operands[s as usize..(s + l) as usize]
                .iter()
                .map(|&i| r(i))
                .product(),
            Op::Recip(a) => 1.0 / r(a),
            Op::Square(a) => r(a) * r(a),
            Op::PowI(a, k) => r(a).powi(k),
            Op::Sqrt(a) => r(a).sqrt(),
            Op::PowF(a, x) => r(a).powf(x),
            Op::Pow(a, b) => r(a).powf(r(b)),
            Op::Call(f, a) => f.apply(r(a)),
        }
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// True when there is nothing to compute.
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// A scratch buffer of the right size for [`Tape::eval`].
    pub fn scratch(&self) -> Vec<f64> {
        vec![0.0; self.ops.len()]
    }

    /// Evaluates every output. `inputs` has one value per input symbol,
    /// `scratch` comes from [`Tape::scratch`], `out` has one slot per output.
    pub fn eval(&self, inputs: &[f64], scratch: &mut [f64], out: &mut [f64]) {
        debug_assert_eq!(scratch.len(), self.ops.len());
        for i in 0..self.ops.len() {
            let v = self.apply(self.ops[i], inputs, scratch);
            scratch[i] = v;
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[r as usize];
        }
    }
}

fn children(store: &Store, e: Id) -> Vec<Id> {
    match store.node(e) {
        Node::Num(_) | Node::Sym(_) => Vec::new(),
        Node::Add(xs) | Node::Mul(xs) => xs.to_vec(),
        Node::Pow(b, x) => {
            if store.as_num(*x).is_some() {
                vec![*b]
            } else {
                vec![*b, *x]
            }
        }
        Node::Call(_, a) => vec![*a],
    }
}

impl Store {
    /// Evaluates with the given symbol values (indexed by symbol; constants
    /// and π use their own values when `values` has no entry).
    pub fn eval(&self, e: Id, values: &FxMap<SymId, f64>) -> f64 {
        let inputs: Vec<SymId> = values.keys().copied().collect();
        let input_values: Vec<f64> = inputs.iter().map(|s| values[s]).collect();
        match Tape::compile(self, &[e], &inputs) {
            Ok(tape) => {
                let mut scratch = tape.scratch();
                let mut out = [0.0];
                tape.eval(&input_values, &mut scratch, &mut out);
                out[0]
            }
            Err(_) => f64::NAN,
        }
    }
}
