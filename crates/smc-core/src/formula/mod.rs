//! Laws written as data: a formula in one variable and named parameters,
//! compiled once into a [`Program`] that evaluates it without allocating,
//! in `f32` or `f64`.
//!
//! A [`FormulaRate`](crate::reaching::FormulaRate) is a reaching law
//! `rate(s)` and a [`FormulaSwitching`](crate::switching::FormulaSwitching)
//! a switching function `w(x)`, each from such a formula; with the `serde`
//! feature they are members of their families ([`crate::spec`]) and run
//! wherever a shipped law runs.
//!
//! # The language
//!
//! - numbers (`2`, `0.5`, `1e-3`), the variable (`s` for a reaching law,
//!   `x` for a switching function) and the parameters by name;
//! - `+ - * /`, `^` or `**` (power, right-associative: `2^3^2 = 2^9`), unary
//!   minus binding looser than the power (`-s^2 = -(s^2)`), parentheses;
//! - the functions `abs`, `sign` (0 at 0), `sat` (clamp to `[-1, 1]`),
//!   `sqrt`, `cbrt`, `exp`, `ln`, `tanh`, `atan`, `min(a, b)`, `max(a, b)`
//!   and `pow(a, b)`.
//!
//! There are no comparisons, conditionals or remainders: a law is arithmetic
//! on its variable, and a case split is written with `sign`, `abs`, `sat`,
//! `min` or `max`. Every operation is the one the crate's own laws use
//! (`powf` for a power, [`crate::math::tanh`], [`crate::real::sign`]), so
//! a formula of a shipped law gives its numbers, in the same order of
//! operations.
//!
//! # Parsing
//!
//! The text is parsed by the `nanoexpr` crate (feature `formula`, which
//! `serde` turns on): a `no_std`, allocation-free, `forbid(unsafe_code)`
//! parser with bounded nesting and errors that carry the byte span of the
//! fault. It evaluates as it parses, over any number type; this module
//! evaluates the text once over a tracing number that records each
//! operation instead of computing it, which gives the [`Program`]: a
//! straight line of at most [`MAX_CODE`] operations on registers, with
//! operations on constants folded (in `f64`) and repeated ones shared. No
//! name is looked up when the program runs. Evaluation is this module's,
//! not the parser's: the parser's compiled form resolves names by string at
//! each evaluation and is not `Copy`, which the specs must be.
//!
//! # Capacity
//!
//! A formula holds at most [`MAX_TEXT`] bytes of text, [`MAX_PARAMS`]
//! parameters with names of at most [`MAX_NAME`] bytes, [`MAX_CODE`]
//! operations and [`SLOTS`] registers (the variable, the parameters, the
//! constants and the results). Beyond any of them it is refused, naming
//! `formula`.

/// Calls `$m!` with the names of the operations, in order: the one list
/// that [`Op`] and the evaluation form's kinds of step are made from.
macro_rules! with_ops {
    ($m:ident) => {
        $m!(
            Add, Sub, Mul, Div, Pow, Neg, Abs, Sign, Sat, Sqrt, Cbrt, Exp, Ln, Tanh, Atan, Min, Max
        );
    };
}

/// A member of a family given by a formula in `$var`: the struct (one
/// compiled program checked against `$contract`), its constructors, and
/// the family's trait, whose method evaluates the program. The docs of the
/// struct, of `new` and of `from_formula` are given in that order.
macro_rules! formula_member {
    (
        $(#[$doc:meta])*
        $name:ident: $family:ident::$method:ident($var:ident), $contract:expr;
        $(#[$new_doc:meta])*
        new;
        $(#[$from_doc:meta])*
        from_formula;
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name<T> {
            program: Program<T>,
        }

        impl<T: Real> $name<T> {
            $(#[$new_doc])*
            pub fn new(expr: &str, params: &[(&str, T)]) -> Result<Self> {
                let f = Formula::from_pairs(expr, params).map_err(Error::Formula)?;
                Self::from_formula(&f)
            }

            $(#[$from_doc])*
            pub fn from_formula(f: &Formula) -> Result<Self> {
                let program = f.program_in(stringify!($var), $contract)?;
                Ok(Self { program })
            }

            /// The compiled formula.
            pub fn program(&self) -> &Program<T> {
                &self.program
            }
        }

        impl<T: Real> $family<T> for $name<T> {
            #[inline]
            fn $method(&self, $var: T) -> T {
                self.program.eval($var)
            }
        }
    };
}
pub(crate) use formula_member;

mod compile;
mod error;
mod exec;
#[cfg(feature = "serde")]
mod serde_impls;
mod text;

pub use compile::compile;
pub use error::{Fault, FormulaError};
pub use exec::Arith;
pub use text::{Name, Params, Text};

use crate::real::{Real, clamp_sym, sign};
use core::fmt;

/// The functions of the language, by name.
pub const FUNCTIONS: [&str; 12] = [
    "abs", "sign", "sat", "sqrt", "cbrt", "exp", "ln", "tanh", "atan", "min", "max", "pow",
];

/// Most bytes of a formula's text.
pub const MAX_TEXT: usize = 240;
/// Most parameters of a formula.
pub const MAX_PARAMS: usize = 12;
/// Most bytes of a parameter's name.
pub const MAX_NAME: usize = 16;
/// Most operations of a compiled formula.
pub const MAX_CODE: usize = 40;
/// Registers of a compiled formula: the variable, the parameters, the
/// constants and one per operation.
pub const SLOTS: usize = 64;
/// Registers of the file [`Program::eval_lanes`] evaluates on.
pub const LANE_REGISTERS: usize = 16;

/// The values of the variable at which a formula is checked when it is
/// built, besides 0: each of them and its negative.
pub const CHECK_GRID: [f64; 14] = [
    1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0, 1e3, 1e4, 1e6,
];

macro_rules! op_enum {
    ($($op:ident),*) => {
        /// One operation of a [`Program`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(missing_docs)] // each is the function or operator of its name
        pub enum Op {
            $($op),*
        }
    };
}
with_ops!(op_enum);

impl Op {
    /// The operation applied to `a` (and `b` for the binary ones).
    #[inline(always)]
    pub fn apply<T: Real>(self, a: T, b: T) -> T {
        match self {
            Op::Add => a + b,
            Op::Sub => a - b,
            Op::Mul => a * b,
            Op::Div => a / b,
            Op::Pow => a.powf(b),
            Op::Neg => -a,
            Op::Abs => a.abs(),
            Op::Sign => sign(a),
            Op::Sat => clamp_sym(a, T::one()),
            Op::Sqrt => a.sqrt(),
            Op::Cbrt => a.cbrt(),
            Op::Exp => a.exp(),
            Op::Ln => a.ln(),
            Op::Tanh => crate::math::tanh(a),
            Op::Atan => a.atan(),
            // NaN in either operand gives NaN (the controller then refuses
            // the command), rather than the other operand.
            Op::Min => {
                if b < a || b.is_nan() {
                    b
                } else {
                    a
                }
            }
            Op::Max => {
                if b > a || b.is_nan() {
                    b
                } else {
                    a
                }
            }
        }
    }
}

/// One step of a [`Program`]: register `dst` gets `op(r[a], r[b])` (`b`
/// unused by a unary operation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Instr {
    /// The operation.
    pub op: Op,
    /// First operand's register.
    pub a: u8,
    /// Second operand's register.
    pub b: u8,
    /// The register written.
    pub dst: u8,
}

/// A compiled formula: registers `0` (the variable), `1..=P` (the
/// parameters), then the constants, then one per operation, which run in
/// order; the result is register `out`. `Copy`, allocation-free, in `f32`
/// or `f64`.
///
/// It runs in an evaluation form of its own, derived when it is compiled:
/// groups of operations fused into one step (a multiply and an add, a
/// product with a sign, the signed power `k |s|^p sign(s)`, `tanh` of a
/// quotient...), each computed as the operations it stands for, so with
/// their bits; and the registers of the values allocated by liveness, so
/// that a file of 8 or 16 of them holds most laws. [`eval`](Self::eval)
/// runs it on the smallest such file, [`eval_lanes`](Self::eval_lanes) on
/// vectors of lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Program<T> {
    init: [T; SLOTS],
    code: [Instr; MAX_CODE],
    len: u8,
    out: u8,
    params: u8,
    exec: exec::Exec,
}

impl<T: Real> Program<T> {
    /// `f(v)`.
    #[inline]
    pub fn eval(&self, v: T) -> T {
        // the smallest register file that holds the program
        let regs = self.exec.registers();
        if regs <= 8 {
            self.run::<8>(v)
        } else if regs <= 16 {
            self.run::<16>(v)
        } else if regs <= 32 {
            self.run::<32>(v)
        } else {
            self.run::<SLOTS>(v)
        }
    }

    /// `f(v)` in the arithmetic `L`, a number (as [`eval`](Self::eval))
    /// or a vector of lanes, each lane evaluated as `eval` would given
    /// `L`'s operations, with `splat(x)` the `L` of each parameter and
    /// constant `x`; `None` for a program of more than
    /// [`LANE_REGISTERS`] registers (see [`registers`](Self::registers)).
    /// On a file of [`LANE_REGISTERS`] registers.
    #[inline(always)]
    pub fn eval_lanes<L: Arith>(&self, v: L, splat: impl Fn(T) -> L) -> Option<L> {
        let mut file = self.lane_file(splat)?;
        Some(self.eval_lanes_on(&mut file, v))
    }

    /// The register file of [`eval_lanes`](Self::eval_lanes) in the
    /// arithmetic `L`: the parameters and constants, `splat(x)` each, in
    /// theirs; `None` for a program of more than [`LANE_REGISTERS`]
    /// registers.
    pub fn lane_file<L: Arith>(&self, splat: impl Fn(T) -> L) -> Option<[L; LANE_REGISTERS]> {
        if self.exec.registers() > LANE_REGISTERS {
            return None;
        }
        Some(core::array::from_fn(|i| splat(self.init[i % SLOTS])))
    }

    /// `f(v)` as [`eval_lanes`](Self::eval_lanes), on a `file` of this
    /// program's [`lane_file`](Self::lane_file). An evaluation writes the
    /// variable's register and those of its intermediate values, each
    /// before it reads it, and never those of the parameters and
    /// constants, so one file serves every evaluation: a caller that
    /// evaluates many times (the batched engine, every sample of a run)
    /// builds it once instead of splatting every register each time.
    #[inline(always)]
    pub fn eval_lanes_on<L: Arith>(&self, file: &mut [L; LANE_REGISTERS], v: L) -> L {
        file[0] = v;
        self.exec.run(file)
    }

    /// The register file of [`eval_block_on`](Self::eval_block_on): as
    /// [`lane_file`](Self::lane_file), each register `B` copies (its
    /// columns).
    pub fn block_file<L: Arith, const B: usize>(
        &self,
        splat: impl Fn(T) -> L,
    ) -> Option<[[L; B]; LANE_REGISTERS]> {
        let file = self.lane_file(splat)?;
        Some(file.map(|x| [x; B]))
    }

    /// `f(v[i])` for each of the `B` values (or vectors of lanes) of `v`,
    /// as [`eval_lanes_on`](Self::eval_lanes_on) on each (the same bits),
    /// on a `file` of this program's [`block_file`](Self::block_file): the
    /// program runs once, each of its steps on the `B` columns in turn, so
    /// its dispatch is paid once for them all and the `B` evaluations of a
    /// step, independent, overlap in the processor.
    #[inline(always)]
    pub fn eval_block_on<L: Arith, const B: usize>(
        &self,
        file: &mut [[L; B]; LANE_REGISTERS],
        v: &[L; B],
    ) -> [L; B] {
        file[0] = *v;
        self.exec.run_block(file)
    }

    /// `f(v)` on a file of `N` registers, at least the evaluation form's.
    #[inline(always)]
    fn run<const N: usize>(&self, v: T) -> T {
        // the first N registers of the program, copied as one block
        let mut r: [T; N] = [T::zero(); N];
        r.copy_from_slice(&self.init[..N.min(SLOTS)]);
        r[0] = v;
        self.exec.run(&mut r)
    }

    /// `f(v)` by the operations of [`code`](Self::code), one at a time on
    /// the whole register file (the reference the evaluation form is
    /// tested against).
    #[cfg(test)]
    pub(crate) fn eval_reference(&self, v: T) -> T {
        let mut r = self.init;
        r[0] = v;
        for ins in self.code() {
            let a = r[usize::from(ins.a) % SLOTS];
            let b = r[usize::from(ins.b) % SLOTS];
            r[usize::from(ins.dst) % SLOTS] = ins.op.apply(a, b);
        }
        r[usize::from(self.out) % SLOTS]
    }

    /// The same program in another precision (constants and parameters
    /// rounded to it).
    pub fn cast<U: Real>(&self) -> Program<U> {
        Program {
            init: self.init.map(|x| U::c(x.to_f64_lossless())),
            code: self.code,
            len: self.len,
            out: self.out,
            params: self.params,
            exec: self.exec,
        }
    }

    /// How many operations run per evaluation.
    pub fn ops(&self) -> usize {
        usize::from(self.len)
    }

    /// How many steps of the evaluation form run per evaluation (at most
    /// [`ops`](Self::ops): fused operations are one step).
    pub fn steps(&self) -> usize {
        self.exec.len()
    }

    /// How many registers the evaluation form uses.
    pub fn registers(&self) -> usize {
        self.exec.registers()
    }

    /// The operations, in the order they run.
    pub fn code(&self) -> &[Instr] {
        &self.code[..usize::from(self.len) % (MAX_CODE + 1)]
    }

    /// The same program with parameter `i` (in the order given) set to
    /// `value`.
    pub fn with_param(mut self, i: usize, value: T) -> Self {
        if i < usize::from(self.params) {
            self.init[1 + i] = value;
        }
        self
    }
}

/// The checks of a built law on [`CHECK_GRID`], both signs, and at 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Contract {
    /// A reaching law: finite, 0 at 0, `s rate(s) > 0`.
    Rate,
    /// A switching function: finite, 0 at 0, in `[-1, 1]`, `x w(x) >= 0`.
    Switching,
}

impl Contract {
    /// The first violation of the contract by `p`, if any.
    pub(crate) fn check(self, p: &Program<f64>) -> Result<(), FormulaError> {
        let err = |f| Err(FormulaError::whole(f));
        let z = p.eval(0.0);
        if !z.is_finite() {
            return err(Fault::NotFiniteAtZero);
        }
        if z != 0.0 {
            return err(Fault::NonZeroAtZero);
        }
        for (i, &g) in CHECK_GRID.iter().enumerate() {
            let i = i as u8;
            for v in [g, -g] {
                let w = p.eval(v);
                if !w.is_finite() {
                    return err(Fault::NotFiniteAt(i));
                }
                let ok = match self {
                    Contract::Rate => v * w > 0.0,
                    Contract::Switching => v * w >= 0.0,
                };
                if !ok {
                    return err(Fault::WrongSignAt(i));
                }
                if self == Contract::Switching && w.abs() > 1.0 {
                    return err(Fault::UnboundedAt(i));
                }
            }
        }
        Ok(())
    }
}

/// A law's formula as data: the text and its parameters, from which the
/// law is compiled when it is built.
#[derive(Clone, Copy, PartialEq)]
pub struct Formula {
    /// The text.
    pub expr: Text,
    /// The parameters.
    pub params: Params,
}

impl fmt::Debug for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Formula")
            .field("expr", &self.expr)
            .field("params", &self.params)
            .finish()
    }
}

impl Formula {
    /// The text and parameters, checked for their capacity and names (the
    /// formula itself is checked when it is compiled).
    pub fn new(expr: &str, params: &[(&str, f64)]) -> Result<Self, FormulaError> {
        Ok(Self {
            expr: Text::new(expr)?,
            params: Params::new(params)?,
        })
    }

    /// The text and parameters given in any precision (the values are
    /// kept in `f64`, which holds an `f32` exactly).
    pub fn from_pairs<T: Real>(expr: &str, params: &[(&str, T)]) -> Result<Self, FormulaError> {
        let mut p = Params::EMPTY;
        for &(n, v) in params {
            p.push(n, v.to_f64_lossless())?;
        }
        Ok(Self {
            expr: Text::new(expr)?,
            params: p,
        })
    }

    /// The compiled formula in the variable `var`, checked against
    /// `contract`.
    pub(crate) fn program(
        &self,
        var: &str,
        contract: Contract,
    ) -> Result<Program<f64>, FormulaError> {
        let p = compile(self.expr.as_str(), var, &self.params)?;
        contract.check(&p)?;
        Ok(p)
    }

    /// [`program`](Self::program) in the precision `T`, refused as
    /// [`Error::Formula`](crate::Error::Formula).
    pub(crate) fn program_in<T: Real>(
        &self,
        var: &str,
        contract: Contract,
    ) -> crate::Result<Program<T>> {
        let p = self.program(var, contract).map_err(crate::Error::Formula)?;
        Ok(p.cast())
    }
}

#[cfg(test)]
mod tests;
