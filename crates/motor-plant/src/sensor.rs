//! Speed sensor: encoder quantisation, additive noise and a delay of whole
//! controller samples. Speeds in rpm.
//!
//! Processing order at each controller sample `k` (period `dt`):
//!
//! 1. Speed. Without an encoder, the true speed. With an encoder of `cpr`
//!    counts per revolution (a quadrature encoder of `n` lines decoded x4
//!    has `4 n`) the timer's position counter reads
//!    `N_k = floor(angle_k * cpr)` at sample `k`, kept modulo
//!    `2^counter_bits` as a hardware counter wraps (modulo
//!    `counter_modulus` when given: a timer whose auto-reload register is
//!    at `counter_modulus - 1`); that raw value is the
//!    `count` of the [`Reading`], what an encoder observer is fed. The
//!    speed is what simple firmware computes by counting edges over the
//!    last controller period: `y = (N_k - N_{k-1}) / cpr / dt * 60` rpm. It
//!    is the mean speed over the period (lagging by `dt/2`), quantised to
//!    `60 / (cpr dt)` rpm: the baseline the observers are compared with.
//!    The counter follows speeds below
//!    [`SensorSpec::max_speed_rpm`] (the count changing by less than half
//!    its range per sample); a scenario whose speeds exceed it is refused.
//! 2. Noise. Independent Gaussian noise of RMS `noise_rms` (rpm) on `y`
//!    and `y_dot_noise_rms` (rpm/s) on `y'` (the true `y'`, as an
//!    accelerometer or observer would give), from one generator seeded
//!    with `seed`.
//! 3. Delay. The controller receives the values of sample
//!    `k - delay_samples` (the plant's initial output before the start),
//!    the count included.

use serde::{Deserialize, Serialize};

use crate::ParamError;
use crate::rng::Rng;
use smc_core::error::check;

/// Sensor configuration, plain data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSpec {
    /// RMS of the Gaussian noise on the speed, rpm (0: none).
    pub noise_rms: f64,
    /// RMS of the Gaussian noise on `y'`, rpm/s (0: none).
    pub y_dot_noise_rms: f64,
    /// Seed of the noise generator.
    pub seed: u64,
    /// Encoder counts per revolution of the output shaft; `None`: the
    /// speed is measured directly.
    pub encoder_cpr: Option<u32>,
    /// Measurement delay, whole controller samples.
    pub delay_samples: u32,
    /// Width of the encoder's hardware counter, bits (`2..=32`; the count
    /// wraps modulo `2^counter_bits`), default 32.
    pub counter_bits: u8,
    /// The counter's modulus when it is not `2^counter_bits`, in
    /// `[2, 2^counter_bits]` (an auto-reload register at
    /// `counter_modulus - 1`, often `encoder_cpr - 1`); `None`:
    /// `2^counter_bits`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub counter_modulus: Option<u32>,
    /// A fault of the encoder's count from a time on (needs an encoder);
    /// `None`: a healthy encoder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault: Option<EncoderFault>,
}

/// A fault of an encoder's count, from the time `at` (s) on: what the
/// counter reads instead of the shaft's count. The measured speed (the
/// count difference per period) and the raw count an encoder observer is
/// fed both follow the faulty count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum EncoderFault {
    /// The count freezes (cable off, encoder supply lost).
    Stuck {
        /// Start, s.
        at: f64,
    },
    /// A and B swapped (or the motor leads): the count runs backwards
    /// from its value at the fault.
    Swapped {
        /// Start, s.
        at: f64,
    },
    /// The count jumps by `counts` and keeps the offset (a counter upset).
    Jump {
        /// Start, s.
        at: f64,
        /// The jump, counts.
        counts: i64,
    },
    /// `n` single-sample glitches of `counts`, one every `every` samples.
    GlitchBurst {
        /// Start, s.
        at: f64,
        /// Each glitch, counts.
        counts: i64,
        /// Samples between glitches (>= 1).
        every: u32,
        /// Number of glitches.
        n: u32,
    },
    /// The count freezes for `duration` s, then reads the shaft again.
    Dropout {
        /// Start, s.
        at: f64,
        /// Length, s.
        duration: f64,
    },
}

impl EncoderFault {
    /// The name of its kind: `"stuck"`, `"swapped"`, `"jump"`,
    /// `"glitch_burst"` or `"dropout"`.
    pub fn name(&self) -> &'static str {
        match self {
            EncoderFault::Stuck { .. } => "stuck",
            EncoderFault::Swapped { .. } => "swapped",
            EncoderFault::Jump { .. } => "jump",
            EncoderFault::GlitchBurst { .. } => "glitch_burst",
            EncoderFault::Dropout { .. } => "dropout",
        }
    }
    /// When it starts, s.
    pub fn at(&self) -> f64 {
        match *self {
            EncoderFault::Stuck { at }
            | EncoderFault::Swapped { at }
            | EncoderFault::Jump { at, .. }
            | EncoderFault::GlitchBurst { at, .. }
            | EncoderFault::Dropout { at, .. } => at,
        }
    }
    fn validate(&self) -> Result<(), ParamError> {
        check::non_negative("sensor.fault.at", self.at())?;
        match *self {
            EncoderFault::GlitchBurst { every: 0, .. } => {
                Err(ParamError::NotPositive("sensor.fault.every"))
            }
            EncoderFault::Dropout { duration, .. } => {
                check::non_negative("sensor.fault.duration", duration).map(|_| ())
            }
            _ => Ok(()),
        }
    }
    /// The count read at sample `k` of a fault that starts at sample `k0`
    /// with the shaft's count `c0` there, for the shaft's count `c`;
    /// `samples` converts a duration (s) to whole samples.
    fn count(&self, k: u64, k0: u64, c0: i64, c: i64, samples: impl Fn(f64) -> u64) -> i64 {
        let since = k - k0;
        match *self {
            EncoderFault::Stuck { .. } => c0,
            EncoderFault::Swapped { .. } => c0.wrapping_mul(2).wrapping_sub(c),
            EncoderFault::Jump { counts, .. } => c.wrapping_add(counts),
            EncoderFault::GlitchBurst {
                counts, every, n, ..
            } => {
                let every = u64::from(every);
                if since.is_multiple_of(every) && since / every < u64::from(n) {
                    c.wrapping_add(counts)
                } else {
                    c
                }
            }
            EncoderFault::Dropout { duration, .. } => {
                if since < samples(duration) {
                    c0
                } else {
                    c
                }
            }
        }
    }
}

impl smc_core::spec::EncoderSensor for SensorSpec {
    fn encoder_cpr(&self) -> Option<u32> {
        self.encoder_cpr
    }
    fn counter_bits(&self) -> u8 {
        self.counter_bits
    }
    fn counter_modulus(&self) -> Option<u32> {
        self.counter_modulus
    }
}

/// What the sensor gives at one controller sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reading {
    /// Measured speed, rpm (with an encoder: the count difference per
    /// period).
    pub y: f64,
    /// Measured `y'`, rpm/s.
    pub y_dot: f64,
    /// The encoder's raw counter value (wrapping), where there is an
    /// encoder.
    pub count: Option<u32>,
}

impl Default for SensorSpec {
    /// An ideal sensor: no noise, no encoder, no delay.
    fn default() -> Self {
        Self {
            noise_rms: 0.0,
            y_dot_noise_rms: 0.0,
            seed: 0,
            encoder_cpr: None,
            delay_samples: 0,
            counter_bits: 32,
            counter_modulus: None,
            fault: None,
        }
    }
}

impl SensorSpec {
    /// Checks the configuration (noise RMS non-negative and finite, a
    /// given `encoder_cpr` non-zero, delay at most 1e6 samples).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_fields!("sensor", self; non_negative noise_rms, non_negative y_dot_noise_rms);
        if self.encoder_cpr == Some(0) {
            return Err(ParamError::NotPositive("sensor.encoder_cpr"));
        }
        if !(2..=32).contains(&self.counter_bits) {
            return Err(ParamError::OutOfRange {
                name: "sensor.counter_bits",
                range: "[2, 32]",
            });
        }
        if let Some(n) = self.counter_modulus
            && (n < 2 || u64::from(n) > 1u64 << self.counter_bits)
        {
            return Err(ParamError::OutOfRange {
                name: "sensor.counter_modulus",
                range: "[2, 2^counter_bits]",
            });
        }
        if self.delay_samples > 1_000_000 {
            return Err(ParamError::OutOfRange {
                name: "sensor.delay_samples",
                range: "[0, 1e6]",
            });
        }
        if let Some(f) = &self.fault {
            if self.encoder_cpr.is_none() {
                return Err(ParamError::Inconsistent {
                    name: "sensor.fault",
                    why: "is a fault of the encoder's count: the sensor has no encoder",
                });
            }
            f.validate()?;
        }
        Ok(())
    }

    /// The number of values of the encoder's counter, `N`:
    /// `counter_modulus`, or `2^counter_bits` (`counter_bits` clamped to
    /// `[2, 32]`).
    pub fn counter_range(&self) -> u64 {
        match self.counter_modulus {
            Some(n) => u64::from(n),
            None => 1u64 << self.counter_bits.clamp(2, 32),
        }
    }

    /// The parameter that sets the counter's range: `sensor.counter_modulus`
    /// when given, else `sensor.counter_bits`.
    pub fn counter_parameter(&self) -> &'static str {
        if self.counter_modulus.is_some() {
            "sensor.counter_modulus"
        } else {
            "sensor.counter_bits"
        }
    }

    /// The largest speed (rpm) whose count this sensor's counter follows
    /// when read every `dt` (s): the count may change by less than half
    /// the counter's range, `N / 2` counts ([`counter_range`](Self::counter_range)
    /// `N`: `2^(counter_bits - 1)`, or half the `counter_modulus`), per
    /// sample, so `60 (N / 2) / (encoder_cpr dt)` rpm (strictly below
    /// it). A faster shaft moves the count by half the range or more
    /// between two reads, and the wrapped count is then the same as that
    /// of a slower shaft, or of one turning the other way (an alias): an
    /// encoder observer of the count, like firmware counting edges on the
    /// wrapping counter, locks to that alias. `None` without an encoder.
    pub fn max_speed_rpm(&self, dt: f64) -> Option<f64> {
        let cpr = self.encoder_cpr?;
        let half_range = self.counter_range() as f64 / 2.0;
        Some(60.0 * half_range / (f64::from(cpr) * dt))
    }

    /// What aliases when this sensor is read every `dt` (s) on a shaft
    /// turning at up to `speed_rpm` (rpm): `None` when the counter follows
    /// that speed (or there is no encoder).
    pub fn aliasing(&self, dt: f64, speed_rpm: f64) -> Option<Aliasing> {
        let cpr = self.encoder_cpr?;
        let max = self.max_speed_rpm(dt)?;
        let speed = speed_rpm.abs();
        if speed < max {
            return None;
        }
        // the narrowest counter whose half range exceeds the counts per
        // sample at `speed`
        let counts = speed * f64::from(cpr) * dt / 60.0;
        let needed = (2..=64u32)
            .find(|b| 2f64.powi(*b as i32 - 1) > counts)
            .unwrap_or(64);
        Some(Aliasing {
            counter_bits: self.counter_bits,
            counter_modulus: self.counter_modulus,
            encoder_cpr: cpr,
            dt,
            max_speed_rpm: max,
            speed_rpm: speed,
            counter_bits_needed: needed,
        })
    }

    /// Checks that the counter follows `speed_rpm` (rpm) read every `dt`
    /// (s) ([`max_speed_rpm`](Self::max_speed_rpm)). Error:
    /// [`ParamError::Inconsistent`] naming `sensor.counter_bits`
    /// (`sensor.counter_modulus` when given: [`counter_parameter`](Self::counter_parameter)),
    /// whose message is [`ALIASING`] (the numbers: [`aliasing`](Self::aliasing)).
    pub fn check_speed(&self, dt: f64, speed_rpm: f64) -> Result<(), ParamError> {
        match self.aliasing(dt, speed_rpm) {
            None => Ok(()),
            Some(_) => Err(ParamError::Inconsistent {
                name: self.counter_parameter(),
                why: ALIASING,
            }),
        }
    }

    /// True when the sensor is ideal.
    pub fn is_ideal(&self) -> bool {
        self.noise_rms == 0.0
            && self.y_dot_noise_rms == 0.0
            && self.encoder_cpr.is_none()
            && self.delay_samples == 0
            && self.fault.is_none()
    }
}

/// Why [`SensorSpec::check_speed`] refuses a sensor.
pub const ALIASING: &str = "the counter cannot follow the speed: the count changes by half the \
     counter's range or more per sample, so an encoder observer (or edge counting on the \
     wrapping counter) locks to an alias; the largest speed followed is \
     60 2^(counter_bits - 1) / (encoder_cpr dt) rpm, 60 (counter_modulus / 2) / \
     (encoder_cpr dt) with a counter modulus (a wider counter, fewer counts per \
     revolution or a shorter dt follow faster)";

/// A sensor whose counter cannot follow a speed, with the numbers
/// ([`SensorSpec::aliasing`]); its `Display` is the whole explanation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aliasing {
    /// Width of the counter, bits.
    pub counter_bits: u8,
    /// The counter's modulus when it is not `2^counter_bits`.
    pub counter_modulus: Option<u32>,
    /// Counts per revolution of the encoder.
    pub encoder_cpr: u32,
    /// Sample period, s.
    pub dt: f64,
    /// The largest speed the counter follows, rpm.
    pub max_speed_rpm: f64,
    /// The speed it was asked to follow, rpm.
    pub speed_rpm: f64,
    /// The narrowest counter that follows `speed_rpm`, bits (beyond 32:
    /// none does at this `encoder_cpr` and `dt`); a counter modulus must
    /// exceed twice the counts per sample at `speed_rpm`.
    pub counter_bits_needed: u32,
}

impl Aliasing {
    /// The counts per sample at `speed_rpm`.
    pub fn counts_per_sample(&self) -> f64 {
        self.speed_rpm * f64::from(self.encoder_cpr) * self.dt / 60.0
    }
}

impl core::fmt::Display for Aliasing {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let (range, half) = match self.counter_modulus {
            Some(n) => (
                format!("counter of modulus {n} (`counter_modulus`)"),
                f64::from(n) / 2.0,
            ),
            None => (
                format!("{}-bit counter (`counter_bits`)", self.counter_bits),
                (1u64 << (self.counter_bits.clamp(2, 32) - 1)) as f64,
            ),
        };
        write!(
            f,
            "a {range} on an encoder of {} counts per revolution \
             (`encoder_cpr`) read every dt = {} s follows at most {:.1} rpm (the count must \
             change by less than half the counter's range, {half} counts, per sample), but the \
             speeds to follow reach {} rpm: an encoder observer of this count locks to an \
             alias",
            self.encoder_cpr, self.dt, self.max_speed_rpm, self.speed_rpm,
        )?;
        if self.counter_modulus.is_some() {
            // the smallest modulus N with N / 2 > counts per sample
            let n = (2.0 * self.counts_per_sample()).floor() + 1.0;
            write!(
                f,
                "; a counter modulus of {n} or more follows it (or fewer counts per revolution, \
                 or a shorter dt)"
            )
        } else if self.counter_bits_needed <= 32 {
            write!(
                f,
                "; a counter of {} bits or more follows it (or fewer counts per revolution, \
                 or a shorter dt)",
                self.counter_bits_needed
            )
        } else {
            write!(f, "; fewer counts per revolution or a shorter dt follow it")
        }
    }
}

/// Runtime sensor. Built once per run (one allocation for the delay line);
/// [`Sensor::measure`] allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    spec: SensorSpec,
    dt: f64,
    rng: Rng,
    last_count: i64,
    /// The counter's range `N` ([`SensorSpec::counter_range`]).
    range: i64,
    /// Delay line of readings, length `delay_samples + 1`.
    line: Vec<Reading>,
    head: usize,
    /// Samples read so far.
    k: u64,
    /// The sample the fault starts at, and the shaft's count there once
    /// reached.
    fault_at: u64,
    fault_count: Option<i64>,
}

impl Sensor {
    /// A sensor sampled every `dt` (s), for a plant whose output starts at
    /// speed `y0` (rpm), derivative `y_dot0` (rpm/s) and angle `angle0`
    /// (revolutions).
    pub fn new(
        spec: &SensorSpec,
        dt: f64,
        y0: f64,
        y_dot0: f64,
        angle0: f64,
    ) -> Result<Self, ParamError> {
        spec.validate()?;
        let dt = check::positive("dt", dt)?;
        let len = spec.delay_samples as usize + 1;
        let last_count = match spec.encoder_cpr {
            Some(cpr) => (angle0 * f64::from(cpr)).floor() as i64,
            None => 0,
        };
        let range = spec.counter_range() as i64;
        let first = Reading {
            y: y0,
            y_dot: y_dot0,
            count: spec
                .encoder_cpr
                .map(|_| last_count.rem_euclid(range) as u32),
        };
        Ok(Self {
            spec: *spec,
            dt,
            rng: Rng::new(spec.seed),
            last_count,
            range,
            line: vec![first; len],
            head: 0,
            k: 0,
            fault_at: spec
                .fault
                .map_or(u64::MAX, |f| (f.at() / dt).round() as u64),
            fault_count: None,
        })
    }

    /// The reading at one controller sample, from the true speed `y`
    /// (rpm), its derivative `y_dot` (rpm/s) and the output shaft angle
    /// `angle` (revolutions, used by the encoder).
    #[inline]
    pub fn measure(&mut self, y: f64, y_dot: f64, angle: f64) -> Reading {
        let (mut ym, count) = match self.spec.encoder_cpr {
            Some(cpr) => {
                let cpr = f64::from(cpr);
                let mut count = (angle * cpr).floor() as i64;
                if let Some(fault) = self.spec.fault.filter(|_| self.k >= self.fault_at) {
                    let c0 = *self.fault_count.get_or_insert(count);
                    let dt = self.dt;
                    count = fault.count(self.k, self.fault_at, c0, count, |d| {
                        (d / dt).round() as u64
                    });
                }
                self.k += 1;
                let edges = count - self.last_count;
                self.last_count = count;
                (
                    edges as f64 / cpr / self.dt * 60.0,
                    Some(count.rem_euclid(self.range) as u32),
                )
            }
            None => (y, None),
        };
        let mut ydm = y_dot;
        if self.spec.noise_rms > 0.0 {
            ym += self.spec.noise_rms * self.rng.gaussian();
        }
        if self.spec.y_dot_noise_rms > 0.0 {
            ydm += self.spec.y_dot_noise_rms * self.rng.gaussian();
        }
        let now = Reading {
            y: ym,
            y_dot: ydm,
            count,
        };
        let len = self.line.len();
        if len == 1 {
            return now;
        }
        // Write the newest value, advance, and read the oldest one: with
        // `len = delay + 1` slots it was written `delay` samples ago.
        self.line[self.head] = now;
        self.head = (self.head + 1) % len;
        self.line[self.head]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each fault rewrites the count from its start on as documented; the
    /// count difference (the measured speed) follows it.
    #[test]
    fn encoder_faults_rewrite_the_count() {
        let dt = 1e-3;
        let counts = |fault: EncoderFault| -> Vec<i64> {
            let spec = SensorSpec {
                encoder_cpr: Some(1000),
                fault: Some(fault),
                ..SensorSpec::default()
            };
            let mut s = Sensor::new(&spec, dt, 0.0, 0.0, 0.0).expect("valid");
            // 10 counts a sample: 600 rpm of a 1000-count encoder
            (0..10)
                .map(|k| {
                    i64::from(
                        s.measure(600.0, 0.0, (k as f64 + 0.5) * 0.01)
                            .count
                            .unwrap(),
                    )
                })
                .collect()
        };
        let healthy: Vec<i64> = (0..10).map(|k| 10 * k + 5).collect();
        assert_eq!(
            counts(EncoderFault::Stuck { at: 0.004 })[3..],
            [35, 45, 45, 45, 45, 45, 45]
        );
        assert_eq!(
            counts(EncoderFault::Swapped { at: 0.004 })[4..],
            [45, 35, 25, 15, 5, -5 & 0xFFFF_FFFF]
        );
        let jump = counts(EncoderFault::Jump {
            at: 0.004,
            counts: 300,
        });
        assert_eq!(jump[..4], healthy[..4]);
        assert!(
            jump[4..]
                .iter()
                .zip(&healthy[4..])
                .all(|(j, h)| j - h == 300)
        );
        let burst = counts(EncoderFault::GlitchBurst {
            at: 0.002,
            counts: 7,
            every: 3,
            n: 2,
        });
        let d: Vec<i64> = burst.iter().zip(&healthy).map(|(b, h)| b - h).collect();
        assert_eq!(d, [0, 0, 7, 0, 0, 7, 0, 0, 0, 0]);
        let drop = counts(EncoderFault::Dropout {
            at: 0.003,
            duration: 0.002,
        });
        assert_eq!(drop[2..7], [25, 35, 35, 55, 65]);
        // the measured speed is the faulty count's difference
        let spec = SensorSpec {
            encoder_cpr: Some(1000),
            fault: Some(EncoderFault::Stuck { at: 0.0 }),
            ..SensorSpec::default()
        };
        let mut s = Sensor::new(&spec, dt, 0.0, 0.0, 0.0).expect("valid");
        // frozen at the first sample's count: no motion from there on
        let _ = s.measure(600.0, 0.0, 0.01);
        assert_eq!(s.measure(600.0, 0.0, 0.02).y, 0.0);
        // a fault needs an encoder; a burst needs a spacing
        let bad = SensorSpec {
            fault: Some(EncoderFault::Stuck { at: 0.0 }),
            ..SensorSpec::default()
        };
        assert_eq!(bad.validate().unwrap_err().name(), "sensor.fault");
        let bad = SensorSpec {
            encoder_cpr: Some(1000),
            fault: Some(EncoderFault::GlitchBurst {
                at: 0.0,
                counts: 1,
                every: 0,
                n: 1,
            }),
            ..SensorSpec::default()
        };
        assert_eq!(bad.validate().unwrap_err().name(), "sensor.fault.every");
    }

    #[test]
    fn delay_by_whole_samples() {
        let spec = SensorSpec {
            delay_samples: 3,
            ..SensorSpec::default()
        };
        let mut s = Sensor::new(&spec, 1e-3, -1.0, 0.0, 0.0).expect("valid");
        let got: Vec<f64> = (0..8).map(|k| s.measure(k as f64, 0.0, 0.0).y).collect();
        assert_eq!(got, vec![-1.0, -1.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn encoder_counts_edges_per_period() {
        // 1000 rpm = 16.667 rev/s; 1024 cpr; dt = 1 ms: 17.07 counts per
        // period, so the measured speed alternates between 17 and 18
        // counts (996.1 and 1054.7 rpm) and averages 1000 rpm.
        let spec = SensorSpec {
            encoder_cpr: Some(1024),
            ..SensorSpec::default()
        };
        let dt = 1e-3;
        let mut s = Sensor::new(&spec, dt, 0.0, 0.0, 0.0).expect("valid");
        let rev_s = 1000.0 / 60.0;
        let n = 3000;
        let mut sum = 0.0;
        for k in 1..=n {
            let y = s.measure(1000.0, 0.0, rev_s * k as f64 * dt).y;
            let counts = y * 1024.0 * dt / 60.0;
            assert!(
                (counts - counts.round()).abs() < 1e-9 && (17.0..=18.0).contains(&counts.round())
            );
            sum += y;
        }
        assert!((sum / n as f64 - 1000.0).abs() < 0.1);
    }

    /// The raw count wraps modulo 2^counter_bits, backwards too, and is
    /// delayed with the speed.
    #[test]
    fn count_wraps_and_is_delayed() {
        let spec = SensorSpec {
            encoder_cpr: Some(1000),
            counter_bits: 8,
            delay_samples: 1,
            ..SensorSpec::default()
        };
        let mut s = Sensor::new(&spec, 1e-3, 0.0, 0.0, 0.25).expect("valid");
        // angle 0.25 rev = 250 counts; 8 bits: 250
        assert_eq!(s.measure(0.0, 0.0, 0.3).count, Some(250));
        // 0.3 rev = 300 counts = 44 mod 256, seen one sample late
        assert_eq!(s.measure(0.0, 0.0, -0.001).count, Some(44));
        // -1 count = 255 mod 256
        assert_eq!(s.measure(0.0, 0.0, 0.0).count, Some(255));
        let ideal = SensorSpec::default();
        let mut s = Sensor::new(&ideal, 1e-3, 0.0, 0.0, 0.0).expect("valid");
        assert_eq!(s.measure(1.0, 0.0, 0.0).count, None);
        let bad = SensorSpec {
            counter_bits: 33,
            ..SensorSpec::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(ParamError::OutOfRange {
                name: "sensor.counter_bits",
                ..
            })
        ));
    }

    #[test]
    fn noise_reproducible() {
        let spec = SensorSpec {
            noise_rms: 2.0,
            seed: 9,
            ..SensorSpec::default()
        };
        let run = |spec: &SensorSpec| {
            let mut s = Sensor::new(spec, 1e-3, 0.0, 0.0, 0.0).expect("valid");
            (0..100)
                .map(|_| s.measure(5.0, 0.0, 0.0).y.to_bits())
                .collect::<Vec<u64>>()
        };
        assert_eq!(run(&spec), run(&spec));
        assert_ne!(run(&spec), run(&SensorSpec { seed: 10, ..spec }));
    }

    #[test]
    fn validation() {
        let bad = SensorSpec {
            encoder_cpr: Some(0),
            ..SensorSpec::default()
        };
        assert_eq!(
            bad.validate(),
            Err(ParamError::NotPositive("sensor.encoder_cpr"))
        );
        let bad = SensorSpec {
            noise_rms: f64::NAN,
            ..SensorSpec::default()
        };
        assert_eq!(
            bad.validate(),
            Err(ParamError::NonFinite("sensor.noise_rms"))
        );
    }
}
