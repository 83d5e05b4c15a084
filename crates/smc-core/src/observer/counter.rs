//! The arithmetic of a hardware counter's value: the signed difference of
//! two counts, and a count moved by a signed number of counts, modulo the
//! counter's modulus `N`.
//!
//! A counter of `2^bits` counts (a free-running timer) is computed with a
//! mask and a sign-extending shift, as cheap as integer arithmetic gets;
//! a counter of any other modulus (an auto-reload register at `N - 1`)
//! with compares and adds, and a remainder only where a count moves by an
//! arbitrary amount. Both read a difference as signed in `[-N/2, N/2)`.
//! No function here panics or overflows.

use super::Encoder;

/// How a counter's values are computed with. `reduce` turns a raw value
/// into a count (`None`: not a value the counter can hold); every other
/// method takes counts (values `reduce` returned).
pub(crate) trait Counter: Copy {
    /// The count of the raw value `raw`.
    fn reduce(self, raw: u32) -> Option<u32>;
    /// The signed difference `a - b`, in `[-N/2, N/2)`.
    fn diff(self, a: u32, b: u32) -> i32;
    /// `a - b` modulo the counter.
    fn sub(self, a: u32, b: u32) -> u32;
    /// `a` moved by `by` counts, modulo the counter.
    fn advance(self, a: u32, by: i32) -> u32;
    /// `offset` moved by `d - last`, two differences (what the supervisor
    /// subtracts from a raw count after a glitch).
    fn shift_offset(self, offset: u32, d: i32, last: i32) -> u32;
}

/// A counter of `2^bits` counts: `mask = 2^bits - 1` and `shift = 32 -
/// bits`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PowerOfTwo {
    pub(crate) mask: u32,
    pub(crate) shift: u32,
}

impl PowerOfTwo {
    /// The counter of `2^bits` counts, `bits` in `1..=32` (clamped).
    pub(crate) const fn of_bits(bits: u32) -> Self {
        let bits = if bits == 0 {
            1
        } else if bits > 32 {
            32
        } else {
            bits
        };
        Self {
            mask: if bits == 32 {
                u32::MAX
            } else {
                (1u32 << bits) - 1
            },
            shift: 32 - bits,
        }
    }
}

impl Counter for PowerOfTwo {
    #[inline(always)]
    fn reduce(self, raw: u32) -> Option<u32> {
        Some(raw & self.mask)
    }
    #[inline(always)]
    fn diff(self, a: u32, b: u32) -> i32 {
        (a.wrapping_sub(b) << self.shift) as i32 >> self.shift
    }
    #[inline(always)]
    fn sub(self, a: u32, b: u32) -> u32 {
        a.wrapping_sub(b) & self.mask
    }
    #[inline(always)]
    fn advance(self, a: u32, by: i32) -> u32 {
        a.wrapping_add(by as u32) & self.mask
    }
    #[inline(always)]
    fn shift_offset(self, offset: u32, d: i32, last: i32) -> u32 {
        offset.wrapping_add(d.wrapping_sub(last) as u32)
    }
}

/// A counter of `N >= 2` counts, any `N` (built only for one that is not
/// a power of two, but correct for every `N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Modulus(pub(crate) u32);

impl Modulus {
    /// `a + k` modulo `N`, for `a, k < N`.
    #[inline(always)]
    fn add(self, a: u32, k: u32) -> u32 {
        // a + k - N without leaving u32: a >= N - k exactly when the sum
        // reaches N
        let room = self.0.wrapping_sub(k);
        if a >= room {
            a.wrapping_sub(room)
        } else {
            a.wrapping_add(k)
        }
    }

    /// `d` modulo `N`, for `|d| < N`.
    #[inline(always)]
    fn of_signed(self, d: i32) -> u32 {
        if d < 0 {
            self.0.wrapping_sub(d.unsigned_abs())
        } else {
            d as u32
        }
    }
}

impl Counter for Modulus {
    #[inline(always)]
    fn reduce(self, raw: u32) -> Option<u32> {
        if raw < self.0 { Some(raw) } else { None }
    }
    // out of line, as `advance`: the other-modulus paths of the supervisor
    // and the observers call them several times each, and one copy of
    // each is smaller than the inlined ones
    #[inline(never)]
    fn diff(self, a: u32, b: u32) -> i32 {
        let r = self.sub(a, b);
        // r in [0, N): below ceil(N/2) it is the difference, else r - N
        // (in [-floor(N/2), 0), within i32 for N <= u32::MAX)
        if r < self.0 - self.0 / 2 {
            r as i32
        } else {
            r.wrapping_sub(self.0) as i32
        }
    }
    #[inline]
    fn sub(self, a: u32, b: u32) -> u32 {
        if a >= b {
            a.wrapping_sub(b)
        } else {
            // a + N - b < N
            a.wrapping_add(self.0.wrapping_sub(b))
        }
    }
    #[inline(never)]
    fn advance(self, a: u32, by: i32) -> u32 {
        let k = by.unsigned_abs().checked_rem(self.0).unwrap_or(0);
        if by < 0 {
            self.sub(a, k)
        } else {
            self.add(a, k)
        }
    }
    #[inline]
    fn shift_offset(self, offset: u32, d: i32, last: i32) -> u32 {
        // d and last are differences, |d|, |last| <= N/2 < N
        self.sub(self.add(offset, self.of_signed(d)), self.of_signed(last))
    }
}

/// The counter of `encoder`: `2^counter_bits` (also a counter modulus
/// equal to it), or another modulus. A power-of-two modulus below the
/// register's width takes the modular path, which refuses a raw value at
/// or beyond the modulus; a mask would take it for a count.
pub(crate) const fn of(encoder: &Encoder) -> Result<PowerOfTwo, Modulus> {
    let bits = encoder.counter_bits as u32;
    match encoder.counter_modulus {
        Some(n) if bits < 32 && n == 1 << bits => Ok(PowerOfTwo::of_bits(bits)),
        Some(n) => Err(Modulus(n)),
        None => Ok(PowerOfTwo::of_bits(bits)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference: `(a - b) mod n` in `[-n/2, n/2)`, in i64.
    fn reference(a: u32, b: u32, n: u64) -> i64 {
        let r = (i64::from(a) - i64::from(b)).rem_euclid(n as i64);
        if 2 * r >= n as i64 { r - n as i64 } else { r }
    }

    /// A small generator (SplitMix64), no dependency.
    fn rng(seed: u64) -> impl FnMut() -> u64 {
        let mut s = seed;
        move || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
    }

    fn moduli() -> [u32; 12] {
        [
            2,
            3,
            5,
            1000,
            4000,
            4096,
            4097,
            65_535,
            65_536,
            1 << 31,
            (1 << 31) + 1,
            u32::MAX,
        ]
    }

    fn check_modulus(n: u32, next: &mut impl FnMut() -> u64) {
        let m = Modulus(n);
        let mut pairs = std::vec::Vec::new();
        // every pair of a small counter, the edges and random ones of a
        // large one
        if n <= 64 {
            for a in 0..n {
                for b in 0..n {
                    pairs.push((a, b));
                }
            }
        }
        let edges = [0, 1, n / 2 - 1, n / 2, n / 2 + 1, n - 2, n - 1];
        for &a in &edges {
            for &b in &edges {
                pairs.push((a.min(n - 1), b.min(n - 1)));
            }
        }
        for _ in 0..20_000 {
            pairs.push((
                (next() % u64::from(n)) as u32,
                (next() % u64::from(n)) as u32,
            ));
        }
        for (a, b) in pairs {
            let want = reference(a, b, u64::from(n));
            let d = m.diff(a, b);
            assert_eq!(i64::from(d), want, "diff({a}, {b}) mod {n}");
            assert_eq!(
                i64::from(m.sub(a, b)),
                (i64::from(a) - i64::from(b)).rem_euclid(i64::from(n)),
                "sub({a}, {b}) mod {n}"
            );
            // moving b by the difference gives a back
            assert_eq!(m.advance(b, d), a, "advance({b}, {d}) mod {n}");
            let by = next() as i32;
            let moved = (i64::from(a) + i64::from(by)).rem_euclid(i64::from(n));
            assert_eq!(
                i64::from(m.advance(a, by)),
                moved,
                "advance({a}, {by}) mod {n}"
            );
            let last = m.diff(b, a);
            let off = (next() % u64::from(n)) as u32;
            let want = (i64::from(off) + i64::from(d) - i64::from(last)).rem_euclid(i64::from(n));
            assert_eq!(i64::from(m.shift_offset(off, d, last)), want);
        }
        assert_eq!(m.reduce(n - 1), Some(n - 1));
        assert_eq!(m.reduce(n), None);
        assert_eq!(m.reduce(u32::MAX), None);
        assert_eq!(
            m.advance(0, i32::MIN),
            ((-(1i64 << 31)).rem_euclid(i64::from(n))) as u32
        );
    }

    #[test]
    fn the_modular_difference_is_the_reference() {
        let mut next = rng(7);
        for n in moduli() {
            check_modulus(n, &mut next);
        }
        for _ in 0..200 {
            let n = (next() as u32).max(2);
            check_modulus(n, &mut next);
        }
    }

    /// A 2^bits counter: the mask and shift against the reference, and
    /// against the general modulus `2^bits`, bit for bit.
    #[test]
    fn the_power_of_two_difference_is_the_modular_one() {
        let mut next = rng(11);
        for bits in [2u32, 3, 12, 16, 24, 31] {
            let p = PowerOfTwo::of_bits(bits);
            let m = Modulus(1 << bits);
            for _ in 0..20_000 {
                let (ra, rb) = (next() as u32, next() as u32);
                let (a, b) = (p.reduce(ra).unwrap(), p.reduce(rb).unwrap());
                assert_eq!(a, ra % (1 << bits));
                let d = p.diff(a, b);
                assert_eq!(i64::from(d), reference(a, b, 1 << bits));
                assert_eq!(d, m.diff(a, b), "{a} {b} {bits}");
                assert_eq!(p.sub(a, b), m.sub(a, b));
                let by = next() as i32;
                assert_eq!(p.advance(a, by), m.advance(a, by));
            }
        }
        let p = PowerOfTwo::of_bits(32);
        for _ in 0..20_000 {
            let (a, b) = (next() as u32, next() as u32);
            assert_eq!(i64::from(p.diff(a, b)), reference(a, b, 1 << 32));
        }
    }

    #[test]
    fn the_encoders_counter() {
        let e = Encoder::new(4000, 16).unwrap();
        assert_eq!(of(&e), Ok(PowerOfTwo::of_bits(16)));
        assert_eq!(of(&e.modulo(4000).unwrap()), Err(Modulus(4000)));
        assert_eq!(of(&e.modulo(65_536).unwrap()), Ok(PowerOfTwo::of_bits(16)));
        // a power of two below the width refuses the raw values beyond it
        assert_eq!(of(&e.modulo(1024).unwrap()), Err(Modulus(1024)));
        let e32 = Encoder::with_modulus(4000, 3).unwrap();
        assert_eq!(of(&e32), Err(Modulus(3)));
    }
}
