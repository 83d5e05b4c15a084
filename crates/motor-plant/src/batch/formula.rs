//! A law written as a formula on the lanes: the operations of
//! `smc_core::formula` on a [`V`], so that the formula's program runs once
//! for eight lanes ([`smc_core::formula::Program::eval_lanes`]), each
//! operation a vector operation.
//!
//! The IEEE operations (`+ - * /`, `sqrt`, `abs`, `sign`, `sat`, `min`,
//! `max`, negation) give each lane the bits of the scalar operation;
//! `tanh`, `exp`, `ln` and the power are [`math`]'s lane-wise routines
//! (within 2 ulp of the platform's, which the scalar law calls; the power
//! where [`math::pow_unit`] holds, `x` zero or in `[2^-1000, 2^1000]` and
//! `p` in `(0, 1)`, else where [`math::pow_pos`] holds, `x >= +0` and `p`
//! in `(0, 1)` or `(1, 99]`), each taken when every lane of the vector is
//! in its domain, the scalar operation lane by lane otherwise; `cbrt` and
//! `atan` are the scalar operations lane by lane. So a lane agrees with
//! the scalar law to rounding, not bit for bit, as the shipped laws' lanes
//! do (see the module docs of [`super`]).

use super::kernel::sign;
#[cfg(test)]
use super::lane::W;
use super::lane::{Lane, V};
use super::math;
use smc_core::formula::{Arith, Op};

#[inline(always)]
fn c(x: f64) -> V {
    V::splat(x)
}

/// `op` of the scalar law, lane by lane.
#[inline(always)]
fn lanes(op: Op, a: V, b: V) -> V {
    V(core::array::from_fn(|i| op.apply(a.0[i], b.0[i])))
}

/// `x^p`: [`math::pow_unit`] where every lane has `x` zero or in
/// `[2^-1000, 2^1000]` and `p` in `(0, 1)` (a power rate law's exponent),
/// its domain (where `(-0)^p` is `+0`, `p` being no odd integer);
/// [`math::pow_pos`] where every lane has `x >= +0` (not -0, whose odd
/// integral powers are -0) and `p` in `(0, 1)` or `(1, 99]`, its domain;
/// `powf` lane by lane otherwise.
#[inline(always)]
fn pow(x: V, p: V) -> V {
    let unit = (x.ge(c(math::POW_UNIT_LOW)) & x.le(c(math::POW_UNIT_HIGH)) | x.eq(c(0.0)))
        & p.gt(c(0.0))
        & p.lt(c(1.0));
    if unit.all() {
        return math::pow_unit(x, p);
    }
    let base = x.ge(c(0.0)) & c(1.0).copysign(x).gt(c(0.0));
    let exponent = p.gt(c(0.0)) & p.le(c(99.0)) & p.ne(c(1.0));
    if (base & exponent).all() {
        math::pow_pos(x, p)
    } else {
        lanes(Op::Pow, x, p)
    }
}

impl Arith for V {
    #[inline(always)]
    fn apply(op: Op, a: V, b: V) -> V {
        match op {
            Op::Add => a + b,
            Op::Sub => a - b,
            Op::Mul => a * b,
            Op::Div => a / b,
            Op::Pow => pow(a, b),
            Op::Neg => -a,
            Op::Abs => a.abs(),
            Op::Sign => sign(a),
            // clamp_sym(a, 1): NaN passes
            Op::Sat => V::select(a.gt(c(1.0)), c(1.0), V::select(a.lt(c(-1.0)), c(-1.0), a)),
            Op::Sqrt => a.sqrt(),
            Op::Exp => {
                if (a.ge(c(-708.0)) & a.le(c(709.7))).all() {
                    math::exp(a)
                } else {
                    lanes(op, a, b)
                }
            }
            Op::Ln => {
                if (a.ge(c(f64::MIN_POSITIVE)) & a.lt(c(f64::INFINITY))).all() {
                    math::ln_normal(a)
                } else {
                    lanes(op, a, b)
                }
            }
            Op::Tanh => math::tanh(a),
            // NaN in either operand gives NaN, as Op::apply
            Op::Min => V::select(b.lt(a) | b.is_nan(), b, a),
            Op::Max => V::select(b.gt(a) | b.is_nan(), b, a),
            _ => lanes(op, a, b),
        }
    }
}

/// `W` lanes of `xs` from `i` (zero-padded).
#[cfg(test)]
fn load(xs: &[f64], i: usize) -> V {
    V(core::array::from_fn(|k| {
        xs.get(i + k).copied().unwrap_or(0.0)
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use smc_core::FormulaRate;
    use smc_core::formula::{Params, compile};

    /// Relative difference of `g` from `w` (0 for equal bits or two NaN).
    fn rel(g: f64, w: f64) -> f64 {
        if g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan()) || g == w {
            0.0
        } else {
            (g - w).abs() / w.abs().max(f64::MIN_POSITIVE)
        }
    }

    /// Every function of the language on the lanes against the scalar
    /// program: the IEEE ones bit for bit, the others within 1e-14
    /// relative (a few ulp), over many decades of `s`, both signs, mixed in
    /// a vector and alone.
    #[test]
    fn formulas_on_lanes_are_the_scalar_formulas() {
        let mut xs = vec![0.0, -0.0];
        for i in -120..=120 {
            let m = [1.0, 1.37, 2.9, 7.77][i32::unsigned_abs(i) as usize % 4];
            let x = m * 10f64.powf(f64::from(i) / 20.0);
            xs.push(x);
            xs.push(-x);
        }
        // the formula, its parameters, and whether every operation is IEEE
        type Case = (&'static str, &'static [(&'static str, f64)], bool);
        let cases: &[Case] = &[
            (
                "k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s",
                &[("k", 20.0), ("phi", 0.5), ("q", 1.0)],
                false,
            ),
            (
                "k*(sign(s)*abs(s)^alpha)",
                &[("k", 20.0), ("alpha", 0.3)],
                false,
            ),
            ("k*(sign(s)*sqrt(abs(s)))", &[("k", 20.0)], true),
            (
                "s/(abs(s) + d) + sat(s/0.1) + min(s, 2) + max(s, -2)",
                &[("d", 0.1)],
                true,
            ),
            ("s*s*s - 2*s + s/3", &[], true),
            (
                "s*exp(-abs(s)) + s*ln(1 + abs(s)) + atan(s) + cbrt(s)",
                &[],
                false,
            ),
            ("s^3 + abs(s)^1.5*sign(s) + pow(abs(s), 0.25)*s", &[], false),
            (
                "tanh(s) + tanh(2*s) + tanh(s/3)*s + s*exp(abs(s)/1e3)",
                &[],
                false,
            ),
        ];
        for (expr, params, exact) in cases {
            let params = Params::new(params).unwrap();
            let p = &compile(expr, "s", &params).unwrap();
            let mut worst: f64 = 0.0;
            for i in (0..xs.len()).step_by(W) {
                let v = load(&xs, i);
                let got = p.eval_lanes(v, V::splat).expect("16 registers");
                // each lane alone: the same value whatever its neighbours
                for k in 0..W {
                    let want = p.eval(v.0[k]);
                    let alone = p.eval_lanes(V::splat(v.0[k]), V::splat).unwrap().0[0];
                    let r = rel(got.0[k], want);
                    worst = worst.max(r);
                    if *exact {
                        assert_eq!(got.0[k].to_bits(), want.to_bits(), "{expr} at {}", v.0[k]);
                    }
                    assert!(r <= 1e-14, "{expr} at {}: {} vs {want}", v.0[k], got.0[k]);
                    assert!(rel(alone, want) <= 1e-14, "{expr} at {}", v.0[k]);
                }
            }
            println!("{expr}: worst relative difference {worst:e}");
        }
        // NaN and the infinities take the scalar operations
        let law = FormulaRate::<f64>::new("s*exp(-abs(s)) + abs(s)^0.5*sign(s)", &[]).unwrap();
        let v = V([
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1.0,
            -1.0,
            0.0,
            1e300,
            -1e-300,
        ]);
        let got = law.program().eval_lanes(v, V::splat).unwrap();
        for k in 0..W {
            assert!(
                rel(got.0[k], law.program().eval(v.0[k])) <= 1e-14,
                "{}",
                v.0[k]
            );
        }
    }
}
