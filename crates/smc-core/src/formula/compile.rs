//! Text to [`Program`]: `nanoexpr` parses and evaluates the text once over
//! [`Node`], a number that records each operation on the [`Tape`] instead
//! of computing it.

use super::exec::Exec;
use super::{Fault, MAX_TEXT};
use super::{FormulaError, Instr, MAX_CODE, MAX_PARAMS, Op, Params, Program, SLOTS};
use core::cell::RefCell;
use nanoexpr::{Context, ErrorKind, Evaluator, Number};

/// The program being recorded.
struct Builder {
    init: [f64; SLOTS],
    code: [Instr; MAX_CODE],
    len: usize,
    /// The next free register.
    next: usize,
    /// Registers holding constants (bit `i` for register `i`).
    consts: u64,
    /// Parameters that occur (bit `i` for parameter `i`).
    used: u32,
    /// Whether the variable occurs.
    var_used: bool,
    /// Registers of the parameters (register `1 + i` for parameter `i`).
    params: usize,
}

/// The shared, growing program.
struct Tape(RefCell<Builder>);

/// A value of the formula while it is recorded: a constant, or the
/// register that will hold it.
#[derive(Clone, Copy)]
enum Node<'t> {
    Const(f64),
    Reg(&'t Tape, u8),
}

impl Default for Node<'_> {
    fn default() -> Self {
        Node::Const(0.0)
    }
}

impl Tape {
    /// The register of the constant `c` (shared between equal constants).
    fn constant(&self, c: f64) -> Result<u8, ErrorKind> {
        let mut b = self.0.borrow_mut();
        for r in 0..b.next {
            if b.consts & (1 << r) != 0 && b.init[r].to_bits() == c.to_bits() {
                return Ok(r as u8);
            }
        }
        let r = b.next;
        if r >= SLOTS {
            return Err(ErrorKind::TooLong);
        }
        b.init[r] = c;
        b.consts |= 1 << r;
        b.next += 1;
        Ok(r as u8)
    }

    /// The register of `op(a, b)` (shared with an earlier identical
    /// operation).
    fn emit(&self, op: Op, a: u8, b: u8) -> Result<u8, ErrorKind> {
        let mut t = self.0.borrow_mut();
        let ins = Instr { op, a, b, dst: 0 };
        if let Some(done) = t.code[..t.len]
            .iter()
            .find(|i| i.op == ins.op && i.a == ins.a && i.b == ins.b)
        {
            return Ok(done.dst);
        }
        let r = t.next;
        if r >= SLOTS || t.len >= MAX_CODE {
            return Err(ErrorKind::TooLong);
        }
        let len = t.len;
        t.code[len] = Instr {
            dst: r as u8,
            ..ins
        };
        t.len += 1;
        t.next += 1;
        Ok(r as u8)
    }
}

impl<'t> Node<'t> {
    /// `self` and `other` as registers of one tape, or `None` if both are
    /// constants.
    fn regs(self, other: Node<'t>) -> Result<Option<(&'t Tape, u8, u8)>, ErrorKind> {
        let tape = match (self, other) {
            (Node::Reg(t, _), _) | (_, Node::Reg(t, _)) => t,
            _ => return Ok(None),
        };
        let reg = |n: Node<'t>| match n {
            Node::Reg(_, r) => Ok(r),
            Node::Const(c) => tape.constant(c),
        };
        Ok(Some((tape, reg(self)?, reg(other)?)))
    }

    /// `op(self, other)`: computed now when both are constants (and refused
    /// when not finite), recorded otherwise.
    fn op(self, op: Op, other: Node<'t>) -> Result<Self, ErrorKind> {
        match self.regs(other)? {
            Some((tape, a, b)) => Ok(Node::Reg(tape, tape.emit(op, a, b)?)),
            None => {
                let (Node::Const(a), Node::Const(b)) = (self, other) else {
                    return Err(ErrorKind::Unsupported);
                };
                let v = op.apply(a, b);
                if v.is_finite() {
                    Ok(Node::Const(v))
                } else {
                    Err(ErrorKind::Domain)
                }
            }
        }
    }
}

impl Number for Node<'_> {
    fn parse(literal: &str) -> Option<Self> {
        literal
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(Node::Const)
    }
    fn add(self, rhs: Self) -> Result<Self, ErrorKind> {
        self.op(Op::Add, rhs)
    }
    fn subtract(self, rhs: Self) -> Result<Self, ErrorKind> {
        self.op(Op::Sub, rhs)
    }
    fn multiply(self, rhs: Self) -> Result<Self, ErrorKind> {
        self.op(Op::Mul, rhs)
    }
    fn divide(self, rhs: Self) -> Result<Self, ErrorKind> {
        self.op(Op::Div, rhs)
    }
    fn remainder(self, _rhs: Self) -> Result<Self, ErrorKind> {
        Err(ErrorKind::Unsupported)
    }
    fn power(self, rhs: Self) -> Result<Self, ErrorKind> {
        self.op(Op::Pow, rhs)
    }
    fn negate(self) -> Result<Self, ErrorKind> {
        self.op(Op::Neg, self)
    }
    fn factorial(self) -> Result<Self, ErrorKind> {
        Err(ErrorKind::Unsupported)
    }
}

/// The names a formula may use: its variable (register 0) and parameters
/// (registers `1..=P`), and the functions of the language.
struct Names<'t, 'p> {
    tape: &'t Tape,
    var: &'p str,
    params: &'p Params,
}

impl<'t> Context<Node<'t>> for Names<'t, '_> {
    fn variable(&self, name: &str) -> Option<Node<'t>> {
        if name == self.var {
            self.tape.0.borrow_mut().var_used = true;
            return Some(Node::Reg(self.tape, 0));
        }
        let i = self.params.iter().position(|(n, _)| n == name)?;
        self.tape.0.borrow_mut().used |= 1 << i;
        Some(Node::Reg(self.tape, 1 + i as u8))
    }

    fn call(&self, name: &str, args: &[Node<'t>]) -> Option<Result<Node<'t>, ErrorKind>> {
        let unary = match name {
            "abs" => Some(Op::Abs),
            "sign" => Some(Op::Sign),
            "sat" => Some(Op::Sat),
            "sqrt" => Some(Op::Sqrt),
            "cbrt" => Some(Op::Cbrt),
            "exp" => Some(Op::Exp),
            "ln" => Some(Op::Ln),
            "tanh" => Some(Op::Tanh),
            "atan" => Some(Op::Atan),
            _ => None,
        };
        if let Some(op) = unary {
            return Some(match *args {
                [a] => a.op(op, a),
                _ => Err(ErrorKind::ArgumentCount),
            });
        }
        let binary = match name {
            "min" => Op::Min,
            "max" => Op::Max,
            "pow" => Op::Pow,
            _ => return None,
        };
        Some(match *args {
            [a, b] => a.op(binary, b),
            _ => Err(ErrorKind::ArgumentCount),
        })
    }
}

/// Compiles `text`, a formula in the variable `var` and `params` (see the
/// [module docs](super) for the language), into a [`Program`]. Every
/// parameter must occur, and the variable too.
pub fn compile(text: &str, var: &str, params: &Params) -> Result<Program<f64>, FormulaError> {
    if text.len() > MAX_TEXT {
        return Err(FormulaError::at(Fault::TooLong, MAX_TEXT, text.len()));
    }
    if let Some(i) = params.iter().position(|(n, _)| n == var) {
        return Err(FormulaError::whole(Fault::BadParameterName(i as u8)));
    }
    let mut init = [0.0; SLOTS];
    for (i, (_, v)) in params.iter().enumerate() {
        init[1 + i] = v;
    }
    let tape = Tape(RefCell::new(Builder {
        init,
        code: [Instr {
            op: Op::Add,
            a: 0,
            b: 0,
            dst: 0,
        }; MAX_CODE],
        len: 0,
        next: 1 + params.len(),
        consts: 0,
        used: 0,
        var_used: false,
        params: params.len(),
    }));
    let names = Names {
        tape: &tape,
        var,
        params,
    };
    let result = Evaluator::<_, 2>::new(&names).evaluate::<Node<'_>>(text);
    let node = result.map(|n| match n {
        Node::Reg(_, r) => Some(r),
        Node::Const(_) => None,
    });
    let node = node.map_err(|e| {
        let fault = match e.kind {
            ErrorKind::UnknownVariable => Fault::UnknownName,
            ErrorKind::UnknownFunction => Fault::UnknownFunction,
            ErrorKind::ArgumentCount | ErrorKind::TooManyArguments => Fault::ArgumentCount,
            ErrorKind::Unsupported => Fault::Unsupported,
            ErrorKind::DivisionByZero | ErrorKind::Domain | ErrorKind::Overflow => {
                Fault::NonFiniteConstant
            }
            ErrorKind::TooDeep | ErrorKind::TooLong => Fault::TooLong,
            _ => Fault::Syntax,
        };
        FormulaError::at(fault, e.span.start, e.span.end)
    })?;
    let b = tape.0.into_inner();
    if let Some(i) = (0..b.params).find(|i| b.used & (1 << i) == 0) {
        return Err(FormulaError::whole(Fault::UnusedParameter(i as u8)));
    }
    let out = match node {
        Some(r) if b.var_used => r,
        _ => return Err(FormulaError::whole(Fault::Constant)),
    };
    debug_assert!(b.params <= MAX_PARAMS);
    // registers renumbered: the variable and the parameters, then the
    // constants in the order they were met, then one per operation
    let fixed = 1 + b.params + b.consts.count_ones() as usize;
    let mut map = [0u8; SLOTS];
    let mut init = [0.0; SLOTS];
    let mut next_const = 1 + b.params;
    let mut op_index = 0;
    for (r, m) in map.iter_mut().enumerate().take(b.next) {
        if r <= b.params {
            *m = r as u8;
            init[r] = b.init[r];
        } else if b.consts & (1 << r) != 0 {
            *m = next_const as u8;
            init[next_const] = b.init[r];
            next_const += 1;
        } else {
            *m = (fixed + op_index) as u8;
            op_index += 1;
        }
    }
    let at = |r: u8| map[usize::from(r) % SLOTS];
    let mut code = b.code;
    for ins in &mut code[..b.len] {
        *ins = Instr {
            op: ins.op,
            a: at(ins.a),
            b: at(ins.b),
            dst: at(ins.dst),
        };
    }
    let out = at(out);
    Ok(Program {
        init,
        code,
        len: b.len as u8,
        out,
        params: b.params as u8,
        exec: Exec::new(&code[..b.len], fixed, out),
    })
}
