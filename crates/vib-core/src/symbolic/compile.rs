//! Compilation of expressions into a flat instruction tape evaluated over
//! f64: every shared subterm is computed once, constant subterms (and the
//! constant operands of sums and products) are folded at compile time,
//! sin and cos of one angle are computed together, and evaluation
//! allocates nothing. [`Tape::compile_for_speed`] also computes sin and
//! cos of sums and differences of two angles by the addition formulas when
//! that needs fewer sin/cos calls (the rhs of a chain of links).

use super::number::Num;
use super::store::{Fun, FxMap, Id, Node, Store, SymId, SymKind};

/// One instruction of a [`Tape`]; register `r` holds the value of
/// instruction `r`. Public for code generators (see [`super::codegen`]),
/// which must give each instruction the interpreter's rounding.
#[derive(Debug, Clone, Copy)]
#[allow(missing_docs)]
pub enum Op {
    Const(f64),
    Input(u32),
    Add2(u32, u32),
    Sub2(u32, u32),
    AddConst(u32, f64),
    /// Sum of `operands[start..start + len]` plus a constant.
    AddN(u32, u32, f64),
    Mul2(u32, u32),
    MulConst(u32, f64),
    /// Product of `operands[start..start + len]` times a constant.
    MulN(u32, u32, f64),
    Recip(u32),
    Square(u32),
    PowI(u32, i32),
    Sqrt(u32),
    PowF(u32, f64),
    Pow(u32, u32),
    Sin(u32),
    Cos(u32),
    /// sin and cos of one argument: this register gets sin (or cos when
    /// `.2` is false), register `.1` gets the other.
    SinCos(u32, u32, bool),
    /// Written by an earlier `SinCos`.
    Written,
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

/// A compiled node: a known constant or a register.
#[derive(Debug, Clone, Copy)]
enum Value {
    Known(f64),
    Reg(u32),
}

/// A register holding ±b1 ± b2 (the bases and whether each is negated).
#[derive(Debug, Clone, Copy)]
struct AngleSum {
    first: (u32, bool),
    second: (u32, bool),
}

struct Compiler<'s> {
    store: &'s Store,
    input_slot: FxMap<SymId, u32>,
    tape: Tape,
    values: FxMap<Id, Value>,
    constants: FxMap<u64, u32>,
    input_regs: FxMap<u32, u32>,
    /// Registers of −x (x's register → that register) and the reverse.
    negated: FxMap<u32, u32>,
    /// Registers that are ±b1 ± b2.
    sums: FxMap<u32, AngleSum>,
    /// sin (`true`) and cos (`false`) of a register, computed once.
    trig: FxMap<(u32, bool), u32>,
    /// Sin and cos of the registers in `sums` by the addition formulas.
    addition_formulas: bool,
}

impl Compiler<'_> {
    /// sin (`sine`) or cos of register `a`, one instruction per register.
    fn trig(&mut self, a: u32, sine: bool) -> u32 {
        if let Some(&r) = self.trig.get(&(a, sine)) {
            return r;
        }
        let r = match (self.addition_formulas, self.sums.get(&a).copied()) {
            (true, Some(sum)) => self.addition_formula(sum, sine),
            _ => self.push(if sine { Op::Sin(a) } else { Op::Cos(a) }),
        };
        self.trig.insert((a, sine), r);
        r
    }

    /// sin(±b1 ± b2) = ±sin b1 cos b2 ± cos b1 sin b2 and
    /// cos(±b1 ± b2) = cos b1 cos b2 ∓ (±1)(±1) sin b1 sin b2.
    fn addition_formula(&mut self, sum: AngleSum, sine: bool) -> u32 {
        let ((b1, minus1), (b2, minus2)) = (sum.first, sum.second);
        let (s1, c1) = (self.trig(b1, true), self.trig(b1, false));
        let (s2, c2) = (self.trig(b2, true), self.trig(b2, false));
        if sine {
            let p = self.push(Op::Mul2(s1, c2));
            let q = self.push(Op::Mul2(c1, s2));
            let op = match (minus1, minus2) {
                (false, false) => Op::Add2(p, q),
                (false, true) => Op::Sub2(p, q),
                (true, false) => Op::Sub2(q, p),
                (true, true) => {
                    let both = self.push(Op::Add2(p, q));
                    Op::MulConst(both, -1.0)
                }
            };
            self.push(op)
        } else {
            let p = self.push(Op::Mul2(c1, c2));
            let q = self.push(Op::Mul2(s1, s2));
            self.push(if minus1 == minus2 {
                Op::Sub2(p, q)
            } else {
                Op::Add2(p, q)
            })
        }
    }

    /// The base and sign of a term of an angle sum.
    fn signed(&self, r: u32) -> (u32, bool) {
        match self.negated.get(&r) {
            Some(&x) => (x, true),
            None => (r, false),
        }
    }

    fn push(&mut self, op: Op) -> u32 {
        let r = self.tape.ops.len() as u32;
        self.tape.ops.push(op);
        r
    }

    fn register(&mut self, v: Value) -> u32 {
        match v {
            Value::Reg(r) => r,
            Value::Known(x) => match self.constants.get(&x.to_bits()) {
                Some(&r) => r,
                None => {
                    let r = self.push(Op::Const(x));
                    self.constants.insert(x.to_bits(), r);
                    r
                }
            },
        }
    }

    fn node(&mut self, e: Id, children: &[Value]) -> Result<Value, UnboundSymbol> {
        let store = self.store;
        Ok(match store.node(e) {
            Node::Num(n) => Value::Known(n.to_f64()),
            Node::Sym(s) => match self.input_slot.get(s) {
                Some(&slot) => match self.input_regs.get(&slot) {
                    Some(&r) => Value::Reg(r),
                    None => {
                        let r = self.push(Op::Input(slot));
                        self.input_regs.insert(slot, r);
                        Value::Reg(r)
                    }
                },
                None => {
                    let sym = store.symbol(*s);
                    match sym.kind {
                        SymKind::Constant | SymKind::Pi => Value::Known(sym.value),
                        _ => return Err(UnboundSymbol(store.symbol_display_name(*s))),
                    }
                }
            },
            Node::Add(_) => {
                let mut c = 0.0;
                let mut regs = Vec::new();
                for v in children {
                    match *v {
                        Value::Known(x) => c += x,
                        Value::Reg(r) => regs.push(r),
                    }
                }
                match (regs.len(), c == 0.0) {
                    (0, _) => Value::Known(c),
                    (1, true) => Value::Reg(regs[0]),
                    (1, false) => Value::Reg(self.push(Op::AddConst(regs[0], c))),
                    (2, true) => {
                        let r = self.push(Op::Add2(regs[0], regs[1]));
                        let (first, second) = (self.signed(regs[0]), self.signed(regs[1]));
                        self.sums.insert(r, AngleSum { first, second });
                        Value::Reg(r)
                    }
                    (n, _) => {
                        let start = self.tape.operands.len() as u32;
                        self.tape.operands.extend_from_slice(&regs);
                        Value::Reg(self.push(Op::AddN(start, n as u32, c)))
                    }
                }
            }
            Node::Mul(_) => {
                let mut c = 1.0;
                let mut regs = Vec::new();
                for v in children {
                    match *v {
                        Value::Known(x) => c *= x,
                        Value::Reg(r) => regs.push(r),
                    }
                }
                match (regs.len(), c == 1.0) {
                    (0, _) => Value::Known(c),
                    (1, true) => Value::Reg(regs[0]),
                    (1, false) => {
                        let r = self.push(Op::MulConst(regs[0], c));
                        if c == -1.0 {
                            self.negated.insert(r, regs[0]);
                        }
                        Value::Reg(r)
                    }
                    (2, true) => Value::Reg(self.push(Op::Mul2(regs[0], regs[1]))),
                    (n, _) => {
                        let start = self.tape.operands.len() as u32;
                        self.tape.operands.extend_from_slice(&regs);
                        Value::Reg(self.push(Op::MulN(start, n as u32, c)))
                    }
                }
            }
            Node::Pow(b, x) => {
                let base = children[0];
                match (base, store.as_num(*x)) {
                    // 0^(negative) is the store's one undefined node: it absorbs
                    // the products it is in, signs included, so no signed
                    // infinity is its value.
                    (_, Some(n)) if *b == store.zero() && n.is_negative() => Value::Known(f64::NAN),
                    (Value::Known(b), Some(n)) => Value::Known(power(b, n)),
                    (Value::Reg(b), Some(n)) => Value::Reg(self.push(match n {
                        Num::Rat(-1, 1) => Op::Recip(b),
                        Num::Rat(2, 1) => Op::Square(b),
                        Num::Rat(1, 2) => Op::Sqrt(b),
                        n => match n.as_integer().and_then(|k| i32::try_from(k).ok()) {
                            Some(k) => Op::PowI(b, k),
                            None => Op::PowF(b, n.to_f64()),
                        },
                    })),
                    (_, None) => match (base, children[1]) {
                        (Value::Known(b), Value::Known(y)) => Value::Known(b.powf(y)),
                        (b, y) => {
                            let (b, y) = (self.register(b), self.register(y));
                            Value::Reg(self.push(Op::Pow(b, y)))
                        }
                    },
                }
            }
            Node::Call(f, _) => match children[0] {
                Value::Known(a) => Value::Known(f.apply(a)),
                Value::Reg(a) => Value::Reg(match f {
                    Fun::Sin => self.trig(a, true),
                    Fun::Cos => self.trig(a, false),
                    f => self.push(Op::Call(*f, a)),
                }),
            },
        })
    }
}

fn power(b: f64, n: Num) -> f64 {
    match n.as_integer().and_then(|k| i32::try_from(k).ok()) {
        Some(k) => b.powi(k),
        None => b.powf(n.to_f64()),
    }
}

impl Tape {
    /// Compiles `outputs`. The symbols in `inputs` are read, by position,
    /// from the input slice at evaluation; every other symbol must be a
    /// constant (its value from the symbol table is folded in).
    pub fn compile(store: &Store, outputs: &[Id], inputs: &[SymId]) -> Result<Tape, UnboundSymbol> {
        Tape::compile_with(store, outputs, inputs, false).map(|(tape, _)| tape)
    }

    /// As [`Tape::compile`], but when the outputs take sin or cos of more
    /// sums and differences of two angles (q_i − q_j) than there are
    /// angles, those come from sin and cos of each angle by the addition
    /// formulas: fewer calls, at the price of an absolute rather than a
    /// relative rounding error in sin of a small difference (about 1e-16).
    pub fn compile_for_speed(
        store: &Store,
        outputs: &[Id],
        inputs: &[SymId],
    ) -> Result<Tape, UnboundSymbol> {
        let (tape, faster) = Tape::compile_both(store, outputs, inputs)?;
        Ok(faster.unwrap_or(tape))
    }

    /// [`Tape::compile`]'s tape, and [`Tape::compile_for_speed`]'s when it
    /// differs (None when the addition formulas save nothing): one pass
    /// gives both, for a caller that needs the first anyway.
    pub fn compile_both(
        store: &Store,
        outputs: &[Id],
        inputs: &[SymId],
    ) -> Result<(Tape, Option<Tape>), UnboundSymbol> {
        let (tape, worth) = Tape::compile_with(store, outputs, inputs, false)?;
        if !worth {
            return Ok((tape, None));
        }
        let faster = Tape::compile_with(store, outputs, inputs, true)?.0;
        Ok((tape, Some(faster)))
    }

    /// The tape, and (without `addition_formulas`) whether the addition
    /// formulas would save sin/cos calls.
    fn compile_with(
        store: &Store,
        outputs: &[Id],
        inputs: &[SymId],
        addition_formulas: bool,
    ) -> Result<(Tape, bool), UnboundSymbol> {
        let mut c = Compiler {
            store,
            input_slot: inputs
                .iter()
                .enumerate()
                .map(|(i, &s)| (s, i as u32))
                .collect(),
            tape: Tape {
                ops: Vec::new(),
                operands: Vec::new(),
                outputs: Vec::new(),
                inputs: inputs.len(),
            },
            values: FxMap::default(),
            constants: FxMap::default(),
            input_regs: FxMap::default(),
            negated: FxMap::default(),
            sums: FxMap::default(),
            trig: FxMap::default(),
            addition_formulas,
        };
        let mut results = Vec::with_capacity(outputs.len());
        for &root in outputs {
            // Iterative post-order so deep expressions cannot overflow the stack.
            let mut stack: Vec<(Id, bool)> = vec![(root, false)];
            while let Some((e, expanded)) = stack.pop() {
                if c.values.contains_key(&e) {
                    continue;
                }
                let kids = children(store, e);
                if !expanded {
                    stack.push((e, true));
                    for k in kids.iter().rev() {
                        if !c.values.contains_key(k) {
                            stack.push((*k, false));
                        }
                    }
                    continue;
                }
                let child_values: Vec<Value> = kids.iter().map(|k| c.values[k]).collect();
                let v = c.node(e, &child_values)?;
                c.values.insert(e, v);
            }
            results.push(c.values[&root]);
        }
        for v in results {
            let r = c.register(v);
            c.tape.outputs.push(r);
        }
        let worth = !addition_formulas && {
            let mut angles: Vec<u32> = Vec::new();
            let mut bases: Vec<u32> = Vec::new();
            for &(a, _) in c.trig.keys() {
                if let Some(sum) = c.sums.get(&a) {
                    angles.push(a);
                    bases.extend([sum.first.0, sum.second.0]);
                }
            }
            for v in [&mut angles, &mut bases] {
                v.sort_unstable();
                v.dedup();
            }
            bases.len() < angles.len()
        };
        let mut tape = c.tape;
        tape.fuse_sin_cos();
        Ok((tape, worth))
    }

    /// Computes sin and cos of one register with a single `sin_cos`.
    fn fuse_sin_cos(&mut self) {
        let mut sines: FxMap<u32, usize> = FxMap::default();
        let mut cosines: FxMap<u32, usize> = FxMap::default();
        for (i, op) in self.ops.iter().enumerate() {
            match *op {
                Op::Sin(a) => {
                    sines.insert(a, i);
                }
                Op::Cos(a) => {
                    cosines.insert(a, i);
                }
                _ => {}
            }
        }
        for (a, &s) in &sines {
            if let Some(&k) = cosines.get(a) {
                let (first, second, first_is_sin) =
                    if s < k { (s, k, true) } else { (k, s, false) };
                self.ops[first] = Op::SinCos(*a, second as u32, first_is_sin);
                self.ops[second] = Op::Written;
            }
        }
    }

    /// The instructions, for code generators.
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// The registers summed or multiplied by an `AddN`/`MulN`; empty when out of range.
    pub fn operand_slice(&self, start: u32, len: u32) -> &[u32] {
        self.operands
            .get(start as usize..(start as usize).saturating_add(len as usize))
            .unwrap_or(&[])
    }

    /// The register of each output.
    pub fn output_registers(&self) -> &[u32] {
        &self.outputs
    }

    /// How many instructions of each kind, for profiling the generated code.
    pub fn op_counts(&self) -> Vec<(&'static str, usize)> {
        let mut counts: Vec<(&'static str, usize)> = Vec::new();
        for op in &self.ops {
            let name = match op {
                Op::Const(_) => "const",
                Op::Input(_) => "input",
                Op::Add2(..) => "add2",
                Op::Sub2(..) => "sub2",
                Op::AddConst(..) => "add_const",
                Op::AddN(..) => "add_n",
                Op::Mul2(..) => "mul2",
                Op::MulConst(..) => "mul_const",
                Op::MulN(..) => "mul_n",
                Op::Recip(_) => "recip",
                Op::Square(_) => "square",
                Op::PowI(..) => "powi",
                Op::Sqrt(_) => "sqrt",
                Op::PowF(..) => "powf",
                Op::Pow(..) => "pow",
                Op::Sin(_) => "sin",
                Op::Cos(_) => "cos",
                Op::SinCos(..) => "sin_cos",
                Op::Written => "written",
                Op::Call(f, _) => f.name(),
            };
            match counts.iter_mut().find(|(n, _)| *n == name) {
                Some((_, c)) => *c += 1,
                None => counts.push((name, 1)),
            }
        }
        counts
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
        self.run::<false>(inputs, scratch, out);
    }

    /// [`Tape::eval`] with the cancellations made exact: a sum whose
    /// magnitude is below [`CANCELLATION`] times the largest magnitude of
    /// its terms is 0 (spec §4, "Numbers that cancel": a stiffness that
    /// cancels is 0, not 3e-14). For the linearised matrices only; the
    /// integrators use [`Tape::eval`].
    pub fn eval_cancelling(&self, inputs: &[f64], scratch: &mut [f64], out: &mut [f64]) {
        self.run::<true>(inputs, scratch, out);
    }

    fn run<const CANCEL: bool>(&self, inputs: &[f64], scratch: &mut [f64], out: &mut [f64]) {
        if scratch.len() < self.ops.len() {
            return;
        }
        let operands = &self.operands;
        for i in 0..self.ops.len() {
            let v = match self.ops[i] {
                Op::Const(v) => v,
                Op::Input(k) => inputs.get(k as usize).copied().unwrap_or(f64::NAN),
                Op::Add2(a, b) => {
                    let (x, y) = (scratch[a as usize], scratch[b as usize]);
                    cancelled::<CANCEL>(x + y, x.abs().max(y.abs()))
                }
                Op::Sub2(a, b) => {
                    let (x, y) = (scratch[a as usize], scratch[b as usize]);
                    cancelled::<CANCEL>(x - y, x.abs().max(y.abs()))
                }
                Op::AddConst(a, c) => {
                    let x = scratch[a as usize];
                    cancelled::<CANCEL>(x + c, x.abs().max(c.abs()))
                }
                Op::AddN(s, l, c) => {
                    let terms = &operands[s as usize..(s + l) as usize];
                    let sum = terms.iter().fold(c, |acc, &k| acc + scratch[k as usize]);
                    if CANCEL {
                        let largest = terms
                            .iter()
                            .fold(c.abs(), |acc, &k| acc.max(scratch[k as usize].abs()));
                        cancelled::<true>(sum, largest)
                    } else {
                        sum
                    }
                }
                Op::Mul2(a, b) => scratch[a as usize] * scratch[b as usize],
                Op::MulConst(a, c) => scratch[a as usize] * c,
                Op::MulN(s, l, c) => operands[s as usize..(s + l) as usize]
                    .iter()
                    .fold(c, |acc, &k| acc * scratch[k as usize]),
                Op::Recip(a) => 1.0 / scratch[a as usize],
                Op::Square(a) => {
                    let x = scratch[a as usize];
                    x * x
                }
                Op::PowI(a, k) => scratch[a as usize].powi(k),
                Op::Sqrt(a) => scratch[a as usize].sqrt(),
                Op::PowF(a, x) => scratch[a as usize].powf(x),
                Op::Pow(a, b) => scratch[a as usize].powf(scratch[b as usize]),
                Op::Sin(a) => scratch[a as usize].sin(),
                Op::Cos(a) => scratch[a as usize].cos(),
                Op::SinCos(a, other, first_is_sin) => {
                    let (s, c) = scratch[a as usize].sin_cos();
                    let (mine, theirs) = if first_is_sin { (s, c) } else { (c, s) };
                    scratch[other as usize] = theirs;
                    mine
                }
                Op::Written => scratch[i],
                Op::Call(f, a) => f.apply(scratch[a as usize]),
            };
            scratch[i] = v;
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[r as usize];
        }
    }
}

/// A sum below this fraction of its largest term is a cancellation (§4).
pub const CANCELLATION: f64 = 1e-9;

/// `sum`, or 0 when `CANCEL` and it is below [`CANCELLATION`] of `largest`.
#[inline(always)]
fn cancelled<const CANCEL: bool>(sum: f64, largest: f64) -> f64 {
    if CANCEL && sum.abs() < CANCELLATION * largest {
        0.0
    } else {
        sum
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
    /// Evaluates with the given symbol values (constants and π use their
    /// own values when `values` has no entry).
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
