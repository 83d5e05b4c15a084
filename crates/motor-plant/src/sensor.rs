//! Speed sensor: encoder quantisation, additive noise and a delay of whole
//! controller samples. Speeds in rpm.
//!
//! Processing order at each controller sample `k` (period `dt`):
//!
//! 1. Speed. Without an encoder, the true speed. With an encoder of `cpr`
//!    counts per revolution (a quadrature encoder of `n` lines decoded x4
//!    has `4 n`) the timer's position counter reads
//!    `N_k = floor(angle_k * cpr)` at sample `k`, kept modulo
//!    `2^counter_bits` as a hardware counter wraps; that raw value is the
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
#[serde(default)]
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
}

impl smc_core::spec::EncoderSensor for SensorSpec {
    fn encoder_cpr(&self) -> Option<u32> {
        self.encoder_cpr
    }
    fn counter_bits(&self) -> u8 {
        self.counter_bits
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
        }
    }
}

impl SensorSpec {
    /// Checks the configuration (noise RMS non-negative and finite, a
    /// given `encoder_cpr` non-zero, delay at most 1e6 samples).
    pub fn validate(&self) -> Result<(), ParamError> {
        check::non_negative("sensor.noise_rms", self.noise_rms)?;
        check::non_negative("sensor.y_dot_noise_rms", self.y_dot_noise_rms)?;
        if self.encoder_cpr == Some(0) {
            return Err(ParamError::NotPositive("sensor.encoder_cpr"));
        }
        if !(2..=32).contains(&self.counter_bits) {
            return Err(ParamError::OutOfRange {
                name: "sensor.counter_bits",
                range: "[2, 32]",
            });
        }
        if self.delay_samples > 1_000_000 {
            return Err(ParamError::OutOfRange {
                name: "sensor.delay_samples",
                range: "[0, 1e6]",
            });
        }
        Ok(())
    }

    /// The largest speed (rpm) whose count this sensor's counter follows
    /// when read every `dt` (s): the count may change by less than half
    /// the counter's range, `2^(counter_bits - 1)` counts, per sample, so
    /// `60 2^(counter_bits - 1) / (encoder_cpr dt)` rpm (strictly below
    /// it). A faster shaft moves the count by half the range or more
    /// between two reads, and the wrapped count is then the same as that
    /// of a slower shaft, or of one turning the other way (an alias): an
    /// encoder observer of the count, like firmware counting edges on the
    /// wrapping counter, locks to that alias. `None` without an encoder.
    pub fn max_speed_rpm(&self, dt: f64) -> Option<f64> {
        let cpr = self.encoder_cpr?;
        let half_range = (1u64 << self.counter_bits.clamp(2, 32).saturating_sub(1)) as f64;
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
            encoder_cpr: cpr,
            dt,
            max_speed_rpm: max,
            speed_rpm: speed,
            counter_bits_needed: needed,
        })
    }

    /// Checks that the counter follows `speed_rpm` (rpm) read every `dt`
    /// (s) ([`max_speed_rpm`](Self::max_speed_rpm)). Error:
    /// [`ParamError::Inconsistent`] naming `sensor.counter_bits`, whose
    /// message is [`ALIASING`] (the numbers: [`aliasing`](Self::aliasing)).
    pub fn check_speed(&self, dt: f64, speed_rpm: f64) -> Result<(), ParamError> {
        match self.aliasing(dt, speed_rpm) {
            None => Ok(()),
            Some(_) => Err(ParamError::Inconsistent {
                name: "sensor.counter_bits",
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
    }
}

/// Why [`SensorSpec::check_speed`] refuses a sensor.
pub const ALIASING: &str = "the counter cannot follow the speed: the count changes by half the \
     counter's range or more per sample, so an encoder observer (or edge counting on the \
     wrapping counter) locks to an alias; the largest speed followed is \
     60 2^(counter_bits - 1) / (encoder_cpr dt) rpm (a wider counter, fewer counts per \
     revolution or a shorter dt follow faster)";

/// A sensor whose counter cannot follow a speed, with the numbers
/// ([`SensorSpec::aliasing`]); its `Display` is the whole explanation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aliasing {
    /// Width of the counter, bits.
    pub counter_bits: u8,
    /// Counts per revolution of the encoder.
    pub encoder_cpr: u32,
    /// Sample period, s.
    pub dt: f64,
    /// The largest speed the counter follows, rpm.
    pub max_speed_rpm: f64,
    /// The speed it was asked to follow, rpm.
    pub speed_rpm: f64,
    /// The narrowest counter that follows `speed_rpm`, bits (beyond 32:
    /// none does at this `encoder_cpr` and `dt`).
    pub counter_bits_needed: u32,
}

impl core::fmt::Display for Aliasing {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "a {}-bit counter (`counter_bits`) on an encoder of {} counts per revolution \
             (`encoder_cpr`) read every dt = {} s follows at most {:.1} rpm (the count must \
             change by less than half the counter's range, {} counts, per sample), but the \
             speeds to follow reach {} rpm: an encoder observer of this count locks to an \
             alias",
            self.counter_bits,
            self.encoder_cpr,
            self.dt,
            self.max_speed_rpm,
            1u64 << (self.counter_bits.clamp(2, 32) - 1),
            self.speed_rpm,
        )?;
        if self.counter_bits_needed <= 32 {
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
    /// `2^counter_bits - 1`.
    mask: u64,
    /// Delay line of readings, length `delay_samples + 1`.
    line: Vec<Reading>,
    head: usize,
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
        let mask = (1u64 << spec.counter_bits) - 1;
        let first = Reading {
            y: y0,
            y_dot: y_dot0,
            count: spec.encoder_cpr.map(|_| (last_count as u64 & mask) as u32),
        };
        Ok(Self {
            spec: *spec,
            dt,
            rng: Rng::new(spec.seed),
            last_count,
            mask,
            line: vec![first; len],
            head: 0,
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
                let count = (angle * cpr).floor() as i64;
                let edges = count - self.last_count;
                self.last_count = count;
                (
                    edges as f64 / cpr / self.dt * 60.0,
                    Some((count as u64 & self.mask) as u32),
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
