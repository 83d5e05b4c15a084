//! The square root in `f32`, correctly rounded, in `f32` and integer
//! arithmetic alone: the square root a control step takes on a
//! microcontroller (see [`sqrt_f32`] for where and why).

/// `sqrt(x)` in `f32`, correctly rounded: the same bits as the IEEE 754
/// square root (a hardware `sqrtss` or `vsqrt.f32`) for every `f32` but
/// NaNs (any NaN gives a NaN), checked exhaustively on the host (the
/// ignored test below, every one of the 2^32 bit patterns).
///
/// A step built for a target without an operating system takes it
/// ([`crate::real::sqrt`]): the `libm` crate's `sqrtf`, which a Cortex-M4F
/// step otherwise calls, finds the root with integer operations (51
/// instructions per call there); this takes 36 with the call, three of
/// them divisions in the FPU, in 108 bytes for a positive normal number
/// and 80 more for the rest. Elsewhere the platform's square root is one
/// instruction and four times faster than this routine, so the step keeps
/// it; both give the same bits.
///
/// For a positive normal `x = m 2^(e - 150)` (`m` the 24-bit significand,
/// `e` the biased exponent):
///
/// - a first guess from the bits: half the exponent and a linear fit of
///   the significand, `(bits >> 1) + (127 << 22)`, exact at the powers of
///   4 and within 6.1 % of the root; then three steps of Heron's
///   `y' = (y + x / y) / 2` in `f32` (relative error
///   `6.1e-2 -> 1.8e-3 -> 1.6e-6`, then rounding only). The last sum
///   `y + x / y` (twice the root: the halving is left to the integer
///   part) is the correctly rounded root or a neighbour of it, one bit
///   pattern away (the exhaustive test; for a quarter of the normal
///   numbers it is a neighbour);
/// - the correction, exact in integers: with `k` in `{23, 24}` making
///   `e - k` even, `N = m 2^k` lies in `[2^46, 2^48)` and the root's
///   significand `R` is the integer nearest `sqrt(N)` (never a tie: `N`
///   is an integer and `(R + 1/2)^2` is not). `R` is correct exactly when
///   `R^2 - R < N <= R^2 + R`, that is when `T = R^2 + R - N` is in
///   `[0, 2R)`; `T < 0` takes the next `f32` up, `T >= 2R` the next
///   down, by the signs of `T` and `T - 2R` (no branch). The candidate's
///   `R` is its bits less those of twice the binade's base (the guess's
///   exponent field), and `T` is small (`|T| < 4R` within one of the
///   answer), so it is computed modulo 2^32, where `N` is `x`'s bits
///   shifted by `k`. The bits are linear in `R` across the binade's top
///   (`R = 2^24`) and a neighbour below its bottom counts as
///   `R = 2^23 - 1`, so candidates there are corrected alike.
///
/// A subnormal `x` takes the root of `2^24 x` (normal) times `2^-12`, both
/// exact; `+-0`, `+inf` and NaN are returned as they are, negative
/// numbers (`-inf` included) give NaN. The test for a positive normal
/// number is inlined into the caller, the rest are two calls out of
/// line (one for the normal numbers, a cold one for the others).
#[inline(always)]
pub(crate) fn sqrt_f32(x: f32) -> f32 {
    let b = x.to_bits();
    // positive, normal and finite: bits in [0x0080_0000, 0x7f80_0000)
    if b.wrapping_sub(0x0080_0000) < 0x7f00_0000 {
        normal(x, b)
    } else {
        special(x)
    }
}

/// [`sqrt_f32`] of a positive normal `x` whose bits are `b`.
#[inline(never)]
fn normal(x: f32, b: u32) -> f32 {
    let guess = (b >> 1) + (127 << 22);
    let y = f32::from_bits(guess);
    let y = 0.5 * (y + x / y);
    let y = 0.5 * (y + x / y);
    let twice = (y + x / y).to_bits();
    let r = twice.wrapping_sub(guess & 0x7f80_0000);
    let n = b << (24 - ((b >> 23) & 1));
    // T = R^2 + R - N and T - 2R, modulo 2^32 (both within +-2^27)
    let t = r.wrapping_sub(n.wrapping_sub(r.wrapping_mul(r))) as i32;
    let u = t.wrapping_sub((r << 1) as i32);
    // 1 where negative, else 0: the root is twice's bits less 2^23 (the
    // halving), plus 1 for T < 0, less 1 for T - 2R >= 0
    let (up, stays) = ((t as u32) >> 31, (u as u32) >> 31);
    f32::from_bits(twice.wrapping_sub((1 << 23) + 1) + up + stays)
}

/// [`sqrt_f32`] of everything but a positive normal number.
#[cold]
#[inline(never)]
fn special(x: f32) -> f32 {
    if x > 0.0 && x < f32::MIN_POSITIVE {
        // 2^24 x is normal, its root 2^12 times the answer
        let t = x * 16_777_216.0;
        normal(t, t.to_bits()) * (1.0 / 4096.0)
    } else if x < 0.0 {
        f32::NAN
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether [`sqrt_f32`] of the `f32` with bits `b` is the platform's
    /// (correctly rounded) square root, any NaN for a NaN.
    fn exact(b: u32) -> bool {
        let x = f32::from_bits(b);
        let (got, want) = (sqrt_f32(x), num_traits::Float::sqrt(x));
        if want.is_nan() {
            got.is_nan()
        } else {
            got.to_bits() == want.to_bits()
        }
    }

    /// The specials, every subnormal, both neighbours of every power of
    /// two and of the root's binade edges, and every 97th bit pattern (in
    /// a debug build every 4099th): the same bits as the platform's.
    #[test]
    fn the_platforms_bits_on_a_dense_sample() {
        for x in [0.0_f32, -0.0, f32::INFINITY, 1.0, 4.0, 2.0, f32::MAX] {
            assert!(exact(x.to_bits()), "{x:e}");
        }
        for x in [f32::NAN, -f32::NAN, -1.0, -1e-45, -f32::INFINITY, -f32::MAX] {
            assert!(sqrt_f32(x).is_nan(), "{x:e}");
        }
        assert_eq!(sqrt_f32(-0.0).to_bits(), (-0.0_f32).to_bits());
        for b in 1..0x0080_0000 {
            assert!(exact(b), "{:e}", f32::from_bits(b));
        }
        for e in 1..255_u32 {
            let p = e << 23;
            for b in [p - 2, p - 1, p, p + 1, p + 2] {
                assert!(exact(b), "{:e}", f32::from_bits(b));
            }
        }
        // squares of the f32 around each binade's ends: roots near R = 2^23
        // and R = 2^24
        for e in -60..60 {
            let r = 2f32.powi(e);
            let mut lo = f32::from_bits(r.to_bits() - 3);
            for _ in 0..6 {
                let sq = lo * lo;
                for b in [sq.to_bits() - 1, sq.to_bits(), sq.to_bits() + 1] {
                    assert!(exact(b), "{:e}", f32::from_bits(b));
                }
                lo = f32::from_bits(lo.to_bits() + 1);
            }
        }
        let step: u32 = if cfg!(debug_assertions) { 4099 } else { 97 };
        let mut b = 0_u32;
        while let Some(next) = b.checked_add(step) {
            assert!(exact(b), "{:e}", f32::from_bits(b));
            b = next;
        }
    }

    /// Every `f32`, all 2^32 bit patterns, split over the machine's
    /// threads, in release: `make test-properties` runs it (alone:
    /// `cargo test -p smc-core --release --lib -- --ignored sqrt_every_f32`;
    /// about 26 s of processor time).
    #[test]
    #[ignore = "every f32: about 26 s of processor time in release; make test-properties runs it"]
    fn sqrt_every_f32() {
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
        let total = 1_u64 << 32;
        let bad: Vec<(u64, Option<u32>)> = std::thread::scope(|scope| {
            let chunks: Vec<_> = (0..threads)
                .map(|i| {
                    let (lo, hi) = (total * i / threads, total * (i + 1) / threads);
                    scope.spawn(move || {
                        let mut bad = (0_u64, None);
                        for b in lo..hi {
                            let b = b as u32;
                            if !exact(b) {
                                bad.0 += 1;
                                bad.1.get_or_insert(b);
                            }
                        }
                        bad
                    })
                })
                .collect();
            chunks.into_iter().map(|c| c.join().unwrap()).collect()
        });
        let count: u64 = bad.iter().map(|b| b.0).sum();
        let first = bad.iter().find_map(|b| b.1).map(f32::from_bits);
        assert_eq!(count, 0, "first at {first:?}");
    }
}
