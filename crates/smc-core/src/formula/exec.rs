//! The form in which a [`Program`](super::Program) runs: its operations,
//! with the groups that occur together in laws fused into one step, on
//! registers allocated by liveness, so that a short register file holds
//! it.
//!
//! A fused step computes the operations it stands for in their order and
//! with their roundings (a multiply then an add, never a fused
//! multiply-add), so it gives their bits; it saves the dispatch of the
//! operations it absorbs and the trip of their values through the register
//! file. The evaluation is generic over [`Arith`], the arithmetic of a
//! number or of a vector of lanes.

use super::{Instr, MAX_CODE, Op, SLOTS};
use crate::real::Real;

/// The arithmetic a [`Program`](super::Program) is evaluated in: each
/// operation of [`Op`] on a number (`f32`, `f64`: [`Op::apply`]), or on a
/// vector of numbers (lane by lane, for a batched evaluation).
pub trait Arith: Copy {
    /// `op(a, b)` (`b` unused by a unary operation).
    fn apply(op: Op, a: Self, b: Self) -> Self;
}

impl<T: Real> Arith for T {
    #[inline(always)]
    fn apply(op: Op, a: T, b: T) -> T {
        op.apply(a, b)
    }
}

macro_rules! kinds {
    ($($op:ident),*) => {
        kinds!(@ [$($op),*] [
            /// `a*b + c`.
            MulAdd,
            /// `c + a*b`.
            AddMul,
            /// `a*b - c`.
            MulSub,
            /// `c - a*b`.
            SubMul,
            /// `a * sign(b)`.
            MulSign,
            /// `sign(a) * b`.
            SignMul,
            /// `abs(a)^b`.
            AbsPow,
            /// `a * abs(b)^c`.
            MulAbsPow,
            /// `(a * abs(b)^c) * sign(b)`.
            MulAbsPowSign,
            /// `abs(a)^b * sign(a)`.
            AbsPowSign,
            /// `sign(a) * abs(a)^b`.
            SignAbsPow,
            /// `c * (sign(a) * abs(a)^b)`.
            MulSignAbsPow,
            /// `abs(a) / b`.
            AbsDiv,
            /// `tanh(a / b)`.
            DivTanh,
            /// `tanh(a * b)`.
            MulTanh,
            /// `tanh(abs(a) / b)`.
            AbsDivTanh,
        ]);
    };
    (@ [$($op:ident),*] [$($(#[$doc:meta])* $fused:ident,)*]) => {
        /// What a step computes, of its operands `a`, `b`, `c`: one
        /// operation (`op(a, b)`), or the group of operations of its name.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub(crate) enum Kind {
            $($op,)*
            $($(#[$doc])* $fused,)*
        }

        impl Kind {
            const fn of(op: Op) -> Kind {
                match op {
                    $(Op::$op => Kind::$op),*
                }
            }

            /// Step `st` (of this kind) on every column of the block
            /// register file `r`: the kind chosen once, then a loop over
            /// the columns (see [`Exec::run_block`]).
            #[inline(always)]
            fn block<L: Arith, const N: usize, const B: usize>(
                self,
                st: &Step,
                r: &mut [[L; B]; N],
            ) {
                match self {
                    $(Kind::$op => columns(Kind::$op, st, r),)*
                    $(Kind::$fused => columns(Kind::$fused, st, r),)*
                }
            }
        }
    };
}
with_ops!(kinds);

impl Kind {
    /// How many of the operands `a`, `b`, `c` it reads.
    const fn arity(self) -> usize {
        match self {
            Kind::Neg
            | Kind::Abs
            | Kind::Sign
            | Kind::Sat
            | Kind::Sqrt
            | Kind::Cbrt
            | Kind::Exp
            | Kind::Ln
            | Kind::Tanh
            | Kind::Atan => 1,
            Kind::MulAdd
            | Kind::AddMul
            | Kind::MulSub
            | Kind::SubMul
            | Kind::MulAbsPow
            | Kind::MulAbsPowSign
            | Kind::MulSignAbsPow => 3,
            _ => 2,
        }
    }

    /// The value of step `st` (of this kind) on the registers `r`.
    #[inline(always)]
    fn eval<L: Arith, const N: usize>(self, st: &Step, r: &[L; N]) -> L {
        self.eval_with(
            || r[usize::from(st.a) % N],
            || r[usize::from(st.b) % N],
            || r[usize::from(st.c) % N],
        )
    }

    /// The value of a step of this kind whose operands are `a()`, `b()`,
    /// `c()` (each read only where the kind uses it).
    #[inline(always)]
    fn eval_with<L: Arith>(self, a: impl Fn() -> L, b: impl Fn() -> L, c: impl Fn() -> L) -> L {
        let f = L::apply;
        let un = |op: Op, x: L| f(op, x, x);
        match self {
            Kind::Add => f(Op::Add, a(), b()),
            Kind::Sub => f(Op::Sub, a(), b()),
            Kind::Mul => f(Op::Mul, a(), b()),
            Kind::Div => f(Op::Div, a(), b()),
            Kind::Pow => f(Op::Pow, a(), b()),
            Kind::Neg => un(Op::Neg, a()),
            Kind::Abs => un(Op::Abs, a()),
            Kind::Sign => un(Op::Sign, a()),
            Kind::Sat => un(Op::Sat, a()),
            Kind::Sqrt => un(Op::Sqrt, a()),
            Kind::Cbrt => un(Op::Cbrt, a()),
            Kind::Exp => un(Op::Exp, a()),
            Kind::Ln => un(Op::Ln, a()),
            Kind::Tanh => un(Op::Tanh, a()),
            Kind::Atan => un(Op::Atan, a()),
            Kind::Min => f(Op::Min, a(), b()),
            Kind::Max => f(Op::Max, a(), b()),
            Kind::MulAdd => f(Op::Add, f(Op::Mul, a(), b()), c()),
            Kind::AddMul => f(Op::Add, c(), f(Op::Mul, a(), b())),
            Kind::MulSub => f(Op::Sub, f(Op::Mul, a(), b()), c()),
            Kind::SubMul => f(Op::Sub, c(), f(Op::Mul, a(), b())),
            Kind::MulSign => f(Op::Mul, a(), un(Op::Sign, b())),
            Kind::SignMul => f(Op::Mul, un(Op::Sign, a()), b()),
            Kind::AbsPow => f(Op::Pow, un(Op::Abs, a()), b()),
            Kind::MulAbsPow => f(Op::Mul, a(), f(Op::Pow, un(Op::Abs, b()), c())),
            Kind::MulAbsPowSign => {
                let x = b();
                let p = f(Op::Mul, a(), f(Op::Pow, un(Op::Abs, x), c()));
                f(Op::Mul, p, un(Op::Sign, x))
            }
            Kind::AbsPowSign => {
                let x = a();
                f(Op::Mul, f(Op::Pow, un(Op::Abs, x), b()), un(Op::Sign, x))
            }
            Kind::SignAbsPow => {
                let x = a();
                f(Op::Mul, un(Op::Sign, x), f(Op::Pow, un(Op::Abs, x), b()))
            }
            Kind::MulSignAbsPow => {
                let x = a();
                let sp = f(Op::Mul, un(Op::Sign, x), f(Op::Pow, un(Op::Abs, x), b()));
                f(Op::Mul, c(), sp)
            }
            Kind::AbsDiv => f(Op::Div, un(Op::Abs, a()), b()),
            Kind::DivTanh => un(Op::Tanh, f(Op::Div, a(), b())),
            Kind::MulTanh => un(Op::Tanh, f(Op::Mul, a(), b())),
            Kind::AbsDivTanh => un(Op::Tanh, f(Op::Div, un(Op::Abs, a()), b())),
        }
    }
}

/// Step `st` of kind `kind` on every column of the block register file
/// `r`. The column's index goes through [`core::hint::black_box`], so that
/// the compiler keeps one copy of the kind's code in a loop rather than
/// writing out `B` copies (an elementary function is a few hundred
/// instructions of vector code).
#[inline(always)]
fn columns<L: Arith, const N: usize, const B: usize>(kind: Kind, st: &Step, r: &mut [[L; B]; N]) {
    let at = |x: u8| usize::from(x) % N;
    let (a, b, c, d) = (at(st.a), at(st.b), at(st.c), at(st.dst));
    for i in 0..B {
        let i = core::hint::black_box(i) % B;
        let v = kind.eval_with(|| r[a][i], || r[b][i], || r[c][i]);
        r[d][i] = v;
    }
}

/// One step: register `dst` gets `kind(r[a], r[b], r[c])`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Step {
    kind: Kind,
    a: u8,
    b: u8,
    c: u8,
    dst: u8,
}

const NOP: Step = Step {
    kind: Kind::Add,
    a: 0,
    b: 0,
    c: 0,
    dst: 0,
};

/// A program's evaluation form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Exec {
    steps: [Step; MAX_CODE],
    len: u8,
    /// Registers it uses: the fixed ones (variable, parameters, constants)
    /// and the allocated ones.
    regs: u8,
    /// The register of the result.
    out: u8,
}

/// A step while the form is built: operands and result as the program's
/// registers (one per operation, written once).
#[derive(Clone, Copy)]
struct Draft {
    kind: Kind,
    ops: [u8; 3],
    dst: u8,
    live: bool,
}

/// The operation `fixed + j` of a program is step `j` (registers below
/// `fixed` are the variable, the parameters and the constants).
fn producer(r: u8, fixed: usize) -> Option<usize> {
    usize::from(r).checked_sub(fixed)
}

/// The fusion of step `i` with the step of one of its operands, if a rule
/// takes them: the absorbed step and the new kind and operands. A step is
/// absorbed only where its value has no other use (`single`), except abs
/// and sign, one instruction each to compute again.
fn fusion(
    d: &[Draft; MAX_CODE],
    i: usize,
    fixed: usize,
    single: impl Fn(u8) -> bool,
) -> Option<(usize, Kind, [u8; 3])> {
    let [x, y, z] = d[i].ops;
    let of = |r: u8| {
        producer(r, fixed)
            .filter(|&j| j < i && d[j].live)
            .map(|j| (j, d[j].kind, d[j].ops))
    };
    use Kind as K;
    match (d[i].kind, of(x), of(y)) {
        (K::Add, _, Some((j, K::Mul, [a, b, _]))) if single(y) => Some((j, K::AddMul, [a, b, x])),
        (K::Add, Some((j, K::Mul, [a, b, _])), _) if single(x) => Some((j, K::MulAdd, [a, b, y])),
        (K::Sub, _, Some((j, K::Mul, [a, b, _]))) if single(y) => Some((j, K::SubMul, [a, b, x])),
        (K::Sub, Some((j, K::Mul, [a, b, _])), _) if single(x) => Some((j, K::MulSub, [a, b, y])),
        (K::Mul, _, Some((j, K::Sign, [s, _, _]))) => Some((j, K::MulSign, [x, s, x])),
        (K::Mul, Some((j, K::Sign, [s, _, _])), _) => Some((j, K::SignMul, [s, y, s])),
        (K::Mul, _, Some((j, K::AbsPow, [a, p, _]))) if single(y) => {
            Some((j, K::MulAbsPow, [x, a, p]))
        }
        (K::Mul, _, Some((j, K::SignAbsPow, [a, p, _]))) if single(y) => {
            Some((j, K::MulSignAbsPow, [a, p, x]))
        }
        (K::MulSign, Some((j, K::MulAbsPow, [k, a, p])), _) if single(x) && a == y => {
            Some((j, K::MulAbsPowSign, [k, a, p]))
        }
        (K::MulSign, Some((j, K::AbsPow, [a, p, _])), _) if single(x) && a == y => {
            Some((j, K::AbsPowSign, [a, p, a]))
        }
        (K::SignMul, _, Some((j, K::AbsPow, [a, p, _]))) if single(y) && a == x => {
            Some((j, K::SignAbsPow, [a, p, a]))
        }
        (K::Pow, Some((j, K::Abs, [a, _, _])), _) => Some((j, K::AbsPow, [a, y, z])),
        (K::Div, Some((j, K::Abs, [a, _, _])), _) => Some((j, K::AbsDiv, [a, y, z])),
        (K::Tanh, Some((j, K::Div, [a, b, _])), _) if single(x) => Some((j, K::DivTanh, [a, b, a])),
        (K::Tanh, Some((j, K::Mul, [a, b, _])), _) if single(x) => Some((j, K::MulTanh, [a, b, a])),
        (K::Tanh, Some((j, K::AbsDiv, [a, b, _])), _) if single(x) => {
            Some((j, K::AbsDivTanh, [a, b, a]))
        }
        _ => None,
    }
}

impl Exec {
    /// The form of `code`, operations whose results are registers `fixed +
    /// i` (`i` the operation's index) on the `fixed` registers of the
    /// variable, parameters and constants, with the result in `out`.
    pub(crate) fn new(code: &[Instr], fixed: usize, out: u8) -> Exec {
        let n = code.len().min(MAX_CODE);
        let mut d = [Draft {
            kind: Kind::Add,
            ops: [0; 3],
            dst: 0,
            live: false,
        }; MAX_CODE];
        // the reads of each register (a unary operation reads `a` only)
        let mut uses = [0u8; SLOTS];
        let at = |r: u8| usize::from(r) % SLOTS;
        for (i, ins) in code[..n].iter().enumerate() {
            let kind = Kind::of(ins.op);
            let ops = [ins.a, ins.b, ins.a];
            d[i] = Draft {
                kind,
                ops,
                dst: ins.dst,
                live: true,
            };
            for &r in &ops[..kind.arity()] {
                uses[at(r)] += 1;
            }
        }
        uses[at(out)] += 1;
        // an operation whose value nothing reads is not run
        for i in (0..n).rev() {
            if uses[at(d[i].dst)] == 0 {
                d[i].live = false;
                for &r in &d[i].ops[..d[i].kind.arity()] {
                    uses[at(r)] -= 1;
                }
            }
        }
        // fusion, each step absorbing what the rules let it, in turn
        for i in 0..n {
            while d[i].live {
                let Some((j, kind, ops)) = fusion(&d, i, fixed, |r| uses[at(r)] == 1) else {
                    break;
                };
                // step i reads the absorbed step's operands instead of its
                // value, and the absorbed step is gone if nothing else
                // reads it (its reads become step i's)
                for &r in &d[i].ops[..d[i].kind.arity()] {
                    uses[at(r)] -= 1;
                }
                for &r in &ops[..kind.arity()] {
                    uses[at(r)] += 1;
                }
                if uses[at(d[j].dst)] == 0 {
                    d[j].live = false;
                    for &r in &d[j].ops[..d[j].kind.arity()] {
                        uses[at(r)] -= 1;
                    }
                }
                d[i].kind = kind;
                d[i].ops = ops;
            }
        }
        // the live steps in order, and the last step that reads each
        // register
        let mut s = [d[0]; MAX_CODE];
        let mut len = 0;
        for step in d[..n].iter().filter(|x| x.live) {
            s[len] = *step;
            len += 1;
        }
        let mut last = [0usize; SLOTS];
        for (i, st) in s[..len].iter().enumerate() {
            for &r in &st.ops[..st.kind.arity()] {
                last[at(r)] = i;
            }
        }
        // registers: the fixed ones keep theirs; a value gets one free from
        // its step to its last read (the result to the end)
        let mut map = [0u8; SLOTS];
        for (r, m) in map.iter_mut().enumerate().take(fixed) {
            *m = r as u8;
        }
        let mut free = [true; SLOTS];
        let mut top = fixed;
        for (i, st) in s[..len].iter().enumerate() {
            // a register whose last read is this step is free for its
            // result (the operands are read before it is written)
            for &r in &st.ops[..st.kind.arity()] {
                if at(r) >= fixed && r != out && last[at(r)] == i {
                    free[at(map[at(r)])] = true;
                }
            }
            let reg = (fixed..SLOTS).find(|&r| free[r]).unwrap_or(SLOTS - 1);
            free[reg] = false;
            top = top.max(reg + 1);
            map[at(st.dst)] = reg as u8;
        }
        let mut steps = [NOP; MAX_CODE];
        for (step, st) in steps.iter_mut().zip(&s[..len]) {
            let arity = st.kind.arity();
            // an operand that is not read: register 0
            let operand = |k: usize| if k < arity { map[at(st.ops[k])] } else { 0 };
            *step = Step {
                kind: st.kind,
                a: operand(0),
                b: operand(1),
                c: operand(2),
                dst: map[at(st.dst)],
            };
        }
        Exec {
            steps,
            len: len as u8,
            regs: top.min(SLOTS) as u8,
            out: map[at(out)],
        }
    }

    /// How many steps run.
    pub(crate) fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// How many registers it needs.
    pub(crate) fn registers(&self) -> usize {
        usize::from(self.regs)
    }

    /// The value, on the register file `r` (the variable in register 0,
    /// the parameters and constants in theirs), of at least
    /// [`registers`](Self::registers) registers. One dispatch per step, at
    /// one site (eight sites written out, one per step of a short program,
    /// were no faster and eight times the code).
    #[inline(always)]
    pub(crate) fn run<L: Arith, const N: usize>(&self, r: &mut [L; N]) -> L {
        let len = usize::from(self.len).min(MAX_CODE);
        for st in &self.steps[..len] {
            let v = st.kind.eval(st, r);
            r[usize::from(st.dst) % N] = v;
        }
        r[usize::from(self.out) % N]
    }

    /// The value in each of the `B` columns of the block register file
    /// `r` (a register is `B` numbers or vectors, column `i` of every
    /// register an evaluation of its own), as [`run`](Self::run) on each
    /// column: the same operations on the same values, so the same bits.
    /// One dispatch per step for all the columns, and a loop of
    /// independent evaluations of the step's operation, whose chains of
    /// dependent operations the processor overlaps.
    #[inline(always)]
    pub(crate) fn run_block<L: Arith, const N: usize, const B: usize>(
        &self,
        r: &mut [[L; B]; N],
    ) -> [L; B] {
        let len = usize::from(self.len).min(MAX_CODE);
        for st in &self.steps[..len] {
            st.kind.block(st, r);
        }
        r[usize::from(self.out) % N]
    }
}
