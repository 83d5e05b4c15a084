//! The lane types: [`Lane`] is what the routines of the engine compute
//! with, implemented by `f64` (one lane, for the error-bound tests and
//! reference) and by [`V`], eight lanes whose every operation is a loop of
//! eight independent scalar operations, which the compiler emits as one
//! SIMD instruction (one 512-bit one with AVX-512, two 256-bit ones with
//! AVX2). Masks are `bool` for `f64` and [`Mk`] (all-ones or zero words)
//! for [`V`]; a selection `select(m, a, b)` replaces every branch.

use core::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Lanes of a [`V`].
pub const W: usize = 8;

/// Eight `f64` lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V(pub [f64; W]);

/// Eight lane masks: all ones (true) or zero (false) words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mk(pub [u64; W]);

/// Scalar or vector lanes of `f64`, with the operations the engine uses,
/// each exactly the `f64` operation of the same name lane by lane.
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The mask type.
    type M: Copy + BitAnd<Output = Self::M> + BitOr<Output = Self::M> + Not<Output = Self::M>;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// `|x|`.
    fn abs(self) -> Self;
    /// The square root (correctly rounded).
    fn sqrt(self) -> Self;
    /// `f64::max`.
    fn max(self, o: Self) -> Self;
    /// `f64::min`.
    fn min(self, o: Self) -> Self;
    /// `self < o`.
    fn lt(self, o: Self) -> Self::M;
    /// `self > o`.
    fn gt(self, o: Self) -> Self::M;
    /// `self <= o`.
    fn le(self, o: Self) -> Self::M;
    /// `self >= o`.
    fn ge(self, o: Self) -> Self::M;
    /// `self != o`.
    fn ne(self, o: Self) -> Self::M;
    /// `self == o`.
    fn eq(self, o: Self) -> Self::M;
    /// NaN lanes.
    fn is_nan(self) -> Self::M;
    /// Finite lanes.
    fn is_finite(self) -> Self::M;
    /// `a` where `m`, else `b`.
    fn select(m: Self::M, a: Self, b: Self) -> Self;
    /// `f64::round_ties_even`.
    fn round_ties_even(self) -> Self;
    /// `f64::copysign`.
    fn copysign(self, sign: Self) -> Self;
    /// `f64::signum`.
    fn signum(self) -> Self;
    /// `f64::mul_add`: `self * a + b` with one rounding (an FMA
    /// instruction where the instruction set has one, else the library's
    /// exact software routine).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `f64::from_bits(self.to_bits() << 52)`.
    fn shl52(self) -> Self;
    /// The biased exponent field of `self` as the integer part of
    /// `2^52 + field` (an `f64`).
    fn exponent_field(self) -> Self;
    /// `self` with its exponent set to that of 1 (the significand in
    /// `[1, 2)`).
    fn significand(self) -> Self;
    /// True when every lane of `m` is set (a branch on the whole vector,
    /// for a cheaper path that every lane may take).
    fn all(m: Self::M) -> bool;
}

/// A method of `Lane for f64` that is the `f64` method of its name.
macro_rules! f64_method {
    ($name:ident($($arg:ident),*) -> $ret:ty) => {
        #[inline(always)]
        fn $name(self, $($arg: Self),*) -> $ret {
            f64::$name(self, $($arg),*)
        }
    };
}

/// The comparisons of [`Lane`], each `$cmp!(name, operator)` with the
/// macro `$cmp` of the implementation.
macro_rules! comparisons {
    ($cmp:ident) => {
        $cmp!(lt, <);
        $cmp!(gt, >);
        $cmp!(le, <=);
        $cmp!(ge, >=);
        $cmp!(ne, !=);
        $cmp!(eq, ==);
    };
}

/// A comparison of `Lane for f64`: the operator.
macro_rules! f64_cmp {
    ($name:ident, $op:tt) => {
        #[inline(always)]
        fn $name(self, o: Self) -> bool {
            self $op o
        }
    };
}

impl Lane for f64 {
    type M = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    f64_method!(abs() -> Self);
    f64_method!(sqrt() -> Self);
    f64_method!(max(o) -> Self);
    f64_method!(min(o) -> Self);
    comparisons!(f64_cmp);
    f64_method!(is_nan() -> bool);
    f64_method!(is_finite() -> bool);
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    f64_method!(round_ties_even() -> Self);
    f64_method!(copysign(sign) -> Self);
    f64_method!(signum() -> Self);
    f64_method!(mul_add(a, b) -> Self);
    #[inline(always)]
    fn shl52(self) -> Self {
        f64::from_bits(self.to_bits() << 52)
    }
    #[inline(always)]
    fn exponent_field(self) -> Self {
        f64::from_bits(super::math::TWO52.to_bits() | ((self.to_bits() >> 52) & 0x7ff))
    }
    #[inline(always)]
    fn significand(self) -> Self {
        f64::from_bits((self.to_bits() & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000)
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
}

macro_rules! v_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for V {
            type Output = V;
            #[inline(always)]
            fn $f(self, o: V) -> V {
                V(core::array::from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
v_binop!(Add, add, +);
v_binop!(Sub, sub, -);
v_binop!(Mul, mul, *);
v_binop!(Div, div, /);

impl Neg for V {
    type Output = V;
    #[inline(always)]
    fn neg(self) -> V {
        V(self.0.map(|x| -x))
    }
}

impl BitAnd for Mk {
    type Output = Mk;
    #[inline(always)]
    fn bitand(self, o: Mk) -> Mk {
        Mk(core::array::from_fn(|i| self.0[i] & o.0[i]))
    }
}

impl BitOr for Mk {
    type Output = Mk;
    #[inline(always)]
    fn bitor(self, o: Mk) -> Mk {
        Mk(core::array::from_fn(|i| self.0[i] | o.0[i]))
    }
}

impl Not for Mk {
    type Output = Mk;
    #[inline(always)]
    fn not(self) -> Mk {
        Mk(self.0.map(|x| !x))
    }
}

impl Mk {
    /// Every lane `b`.
    #[inline(always)]
    pub fn splat(b: bool) -> Mk {
        Mk([if b { u64::MAX } else { 0 }; W])
    }
    /// Lane `i` as a `bool`.
    #[inline(always)]
    pub fn get(self, i: usize) -> bool {
        self.0[i] != 0
    }
    /// True when some lane is set.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.iter().fold(0, |a, &b| a | b) != 0
    }
    /// True when every lane is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0.iter().fold(u64::MAX, |a, &b| a & b) != 0
    }
}

#[inline(always)]
fn mask(b: bool) -> u64 {
    if b { u64::MAX } else { 0 }
}

macro_rules! v_map {
    ($self:ident, $f:expr) => {
        V($self.0.map($f))
    };
}

/// A method of `Lane for V`: the `f64` method of its name, lane by lane.
macro_rules! v_method {
    ($name:ident()) => {
        #[inline(always)]
        fn $name(self) -> Self {
            v_map!(self, f64::$name)
        }
    };
    ($name:ident($($arg:ident),+)) => {
        #[inline(always)]
        fn $name(self, $($arg: Self),+) -> Self {
            V(core::array::from_fn(|i| self.0[i].$name($($arg.0[i]),+)))
        }
    };
}

macro_rules! v_cmp {
    ($name:ident, $op:tt) => {
        #[inline(always)]
        fn $name(self, o: Self) -> Mk {
            Mk(core::array::from_fn(|i| mask(self.0[i] $op o.0[i])))
        }
    };
}

impl Lane for V {
    type M = Mk;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        V([x; W])
    }
    v_method!(abs());
    v_method!(sqrt());
    v_method!(max(o));
    v_method!(min(o));
    comparisons!(v_cmp);
    #[inline(always)]
    fn is_nan(self) -> Mk {
        Mk(self.0.map(|x| mask(x.is_nan())))
    }
    #[inline(always)]
    fn is_finite(self) -> Mk {
        // |x| < inf on the bits: one integer compare per lane
        Mk(self
            .0
            .map(|x| mask((x.to_bits() & 0x7fff_ffff_ffff_ffff) < 0x7ff0_0000_0000_0000)))
    }
    #[inline(always)]
    fn select(m: Mk, a: Self, b: Self) -> Self {
        V(core::array::from_fn(|i| {
            if m.0[i] != 0 { a.0[i] } else { b.0[i] }
        }))
    }
    v_method!(round_ties_even());
    v_method!(copysign(sign));
    v_method!(signum());
    v_method!(mul_add(a, b));
    #[inline(always)]
    fn shl52(self) -> Self {
        v_map!(self, |x| f64::from_bits(x.to_bits() << 52))
    }
    #[inline(always)]
    fn exponent_field(self) -> Self {
        v_map!(self, <f64 as Lane>::exponent_field)
    }
    #[inline(always)]
    fn significand(self) -> Self {
        v_map!(self, <f64 as Lane>::significand)
    }
    #[inline(always)]
    fn all(m: Mk) -> bool {
        m.all()
    }
}
