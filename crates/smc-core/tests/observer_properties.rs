//! Properties of the encoder observers over arbitrary count sequences:
//! wrap-around, glitches of up to +-2^31 counts, standstill and reversal
//! give finite estimates and never panic, and a glitch's effect decays.

mod strategies;

use proptest::prelude::*;
use smc_core::observer::{Encoder, EncoderObserver, Estimate, ModelObserver, TrackingObserver};
use smc_core::{Design, NominalModel};

/// A count sequence: a motion (speed in counts per sample, possibly
/// reversing) plus glitches at random samples, read through a counter of
/// `bits` bits.
#[derive(Debug, Clone)]
struct Counts {
    bits: u8,
    start: u32,
    speed: f64,
    reverse_at: usize,
    glitches: Vec<(usize, i64)>,
    len: usize,
}

fn counts() -> impl Strategy<Value = Counts> {
    (
        prop_oneof![Just(16u8), Just(32u8), 2u8..=32],
        any::<u32>(),
        prop_oneof![Just(0.0), -3000.0..3000.0f64, -0.5..0.5f64],
        0usize..3000,
        prop::collection::vec(
            (
                0usize..3000,
                prop_oneof![Just(1i64 << 31), Just(-(1i64 << 31)), -1000i64..1000],
            ),
            0..4,
        ),
        500usize..3000,
    )
        .prop_map(|(bits, start, speed, reverse_at, glitches, len)| Counts {
            bits,
            start,
            speed,
            reverse_at,
            glitches,
            len,
        })
}

impl Counts {
    fn sequence(&self, with_glitches: bool) -> Vec<u32> {
        let mask = if self.bits == 32 {
            u32::MAX as i64
        } else {
            (1i64 << self.bits) - 1
        };
        let mut pos = f64::from(self.start);
        (0..self.len)
            .map(|k| {
                pos += if k < self.reverse_at {
                    self.speed
                } else {
                    -self.speed
                };
                let mut n = pos.floor() as i64;
                if with_glitches {
                    for &(at, g) in &self.glitches {
                        if at == k {
                            n = n.wrapping_add(g);
                        }
                    }
                }
                (n & mask) as u32
            })
            .collect()
    }
}

fn finite(e: &Estimate<f64>) -> bool {
    e.y.is_finite() && e.y_dot.is_finite() && e.d.is_finite()
}

fn observers(
    bits: u8,
) -> (
    TrackingObserver<f64>,
    ModelObserver<f64>,
    ModelObserver<f32>,
) {
    let enc = Encoder::new(65_536, bits).unwrap();
    let d = Design::<f64>::paper();
    (
        TrackingObserver::new(enc, 1e-4, 1000.0).unwrap(),
        ModelObserver::designed(&d, enc).unwrap(),
        ModelObserver::new(&NominalModel::<f32>::paper(), enc, 1e-4, 320.0).unwrap(),
    )
}

fn config() -> ProptestConfig {
    strategies::config("tests/proptest-regressions/observer_properties.txt", 256)
}

proptest! {
    #![proptest_config(config())]

    /// Finite estimates whatever the counts, the commands included.
    #[test]
    fn estimates_are_always_finite(c in counts(), u in -1e6..1e6f64) {
        let (mut t, mut m, mut m32) = observers(c.bits);
        for (k, n) in c.sequence(true).into_iter().enumerate() {
            let a = t.update(n);
            let b = m.update(n);
            let e = m32.update(n);
            prop_assert!(finite(&a), "tracking at {}: {:?}", k, a);
            prop_assert!(finite(&b), "model at {}: {:?}", k, b);
            prop_assert!(e.y.is_finite() && e.y_dot.is_finite() && e.d.is_finite(), "f32 at {}: {:?}", k, e);
            let u_k = if k % 7 == 0 { f64::NAN } else { u * ((k % 5) as f64 - 2.0) };
            m.apply(u_k);
            m32.apply(u_k as f32);
        }
    }

    /// A glitch's effect decays: 2500 samples after the last glitch the
    /// estimates of the glitched and the clean sequence agree, for any
    /// motion the encoder resolves, on a counter of 8 bits or more.
    ///
    /// Below 8 bits it need not: a glitch is seen modulo the counter's
    /// range, up to half of it, and the estimated speed's transient after
    /// a jump that large can pass the alias limit of a tiny counter, after
    /// which the observer follows another alias of the motion (a random
    /// run found it: a 4-bit counter at 2 counts per sample, a glitch of 6
    /// counts, kept in tests/proptest-regressions). The estimates stay
    /// finite (the property above); real encoder counters have 16 or 32.
    /// A "glitch" of the very first sample is not one: that count anchors
    /// the observer, and the clean sequence then differs from it by a
    /// position offset (up to 2^31 counts), not by a decaying disturbance
    /// (also found by a random run).
    #[test]
    fn glitches_decay(c in counts()) {
        prop_assume!(c.bits >= 8);
        prop_assume!(c.glitches.iter().all(|g| g.0 > 0));
        let last = c.glitches.iter().map(|g| g.0).max().unwrap_or(0);
        let len = last + 2500;
        // A motion the encoder can resolve: well under half the counter's
        // range and half a revolution per sample (beyond that the count
        // aliases, and a glitch may leave the observer locked to another
        // alias; the estimates stay finite, the other property checks).
        let limit = ((1u64 << (c.bits - 1)) as f64).min(32_768.0) / 4.0;
        let speed = c.speed.clamp(-limit, limit);
        let c = Counts { len, speed, reverse_at: c.reverse_at.min(last), ..c };
        let (clean, hit) = (c.sequence(false), c.sequence(true));
        let (mut t1, mut m1, _) = observers(c.bits);
        let (mut t2, mut m2, _) = observers(c.bits);
        let mut end = (Estimate::default(), Estimate::default(), Estimate::default(), Estimate::default());
        for (a, b) in clean.iter().zip(&hit) {
            end = (t1.update(*a), t2.update(*b), m1.update(*a), m2.update(*b));
        }
        let (a, b, x, y) = end;
        // 2000 samples at 1000 rad/s and 320 rad/s: e^-200 and e^-64 of
        // a glitch of at most half a revolution
        prop_assert!((a.y - b.y).abs() < 1e-9, "tracking {:?} vs {:?}", a, b);
        prop_assert!((x.y - y.y).abs() < 1e-9, "model {:?} vs {:?}", x, y);
    }
}

/// A counter of `modulus` values read by the observers and the
/// supervisor: the motion modulo it, raw values anywhere (beyond it too)
/// at random samples.
#[derive(Debug, Clone)]
struct ModularCounts {
    modulus: u32,
    start: u32,
    speed: f64,
    raw: Vec<(usize, u32)>,
    len: usize,
}

fn modular_counts() -> impl Strategy<Value = ModularCounts> {
    (
        prop_oneof![Just(65_536u32), Just(4000u32), Just(3u32), 2u32..=u32::MAX],
        any::<u32>(),
        prop_oneof![Just(0.0), -3000.0..3000.0f64, -0.5..0.5f64],
        prop::collection::vec((0usize..2000, any::<u32>()), 0..6),
        200usize..2000,
    )
        .prop_map(|(modulus, start, speed, raw, len)| ModularCounts {
            modulus,
            start,
            speed,
            raw,
            len,
        })
}

impl ModularCounts {
    fn sequence(&self) -> Vec<u32> {
        let n = i64::from(self.modulus);
        let mut pos = f64::from(self.start);
        (0..self.len)
            .map(|k| {
                pos += self.speed;
                match self.raw.iter().find(|r| r.0 == k) {
                    Some(&(_, x)) => x,
                    None => (pos.floor() as i64).rem_euclid(n) as u32,
                }
            })
            .collect()
    }
}

proptest! {
    #![proptest_config(config())]

    /// Counters of any modulus: the estimates finite whatever the counts
    /// (values beyond the modulus included), and the supervisor hands on
    /// a count of the counter once it has one (a value beyond it, before
    /// the first count, unchanged).
    #[test]
    fn any_modulus_gives_finite_estimates_and_counts_of_the_counter(c in modular_counts(), u in -1e6..1e6f64) {
        let enc = Encoder::with_modulus(65_536, c.modulus).unwrap();
        let d = Design::<f64>::paper();
        let mut t = TrackingObserver::new(enc, 1e-4, 1000.0).unwrap();
        let mut m = ModelObserver::designed(&d, enc).unwrap();
        // the limits of the paper's design need 2380 counts of range or
        // more; a narrower counter is supervised with a wider one's
        let wide = Encoder::with_modulus(65_536, c.modulus.max(1 << 16)).unwrap();
        let limits = smc_core::observer::Limits::designed(&d, wide).unwrap();
        let mut s = smc_core::observer::Supervisor::new(limits, enc).unwrap();
        let mut started = false;
        for (k, n) in c.sequence().into_iter().enumerate() {
            let a = t.update(n);
            let b = m.update(n);
            prop_assert!(finite(&a), "tracking at {}: {:?}", k, a);
            prop_assert!(finite(&b), "model at {}: {:?}", k, b);
            prop_assert_eq!(m.is_started(), started || n < c.modulus);
            let h = s.count(n, u * ((k % 5) as f64 - 2.0));
            started |= n < c.modulus;
            if started {
                prop_assert!(h < c.modulus, "handed on {} at {}", h, k);
            } else {
                prop_assert_eq!(h, n);
            }
            m.apply(u * ((k % 3) as f64 - 1.0));
        }
    }
}
