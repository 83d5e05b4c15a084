//! Disturbance signals `d(t)`, summed from components.
//!
//! The value goes to the plant's disturbance input, whose meaning depends
//! on the plant (see [`crate::plant`]): the additive `D(t)` of the nominal
//! model in krpm/s^2 (model units), an additive `y'` term of the FOPDT in
//! krpm/s, or the load torque `Td_load` of the drive in N m. Amplitudes are
//! in that unit.
//!
//! Every component is a deterministic function of time; the noise is a
//! deterministic function of time and its seed (independent of the step
//! size at which it is sampled), so runs are bit-reproducible.

use core::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::ParamError;
use crate::rng::Rng;

/// One disturbance component, plain data. Times in s, frequencies in Hz,
/// amplitudes in the plant's disturbance unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// `amplitude` from `at` on (0 before).
    Step {
        /// Start, s.
        at: f64,
        /// Value after the step.
        amplitude: f64,
    },
    /// Rectangular pulses of `amplitude` and length `width`, one per
    /// `period`, the first starting at `start`.
    Pulse {
        /// Start of the first pulse, s.
        start: f64,
        /// Pulse period, s.
        period: f64,
        /// Pulse length, s, `0 < width <= period`.
        width: f64,
        /// Pulse height.
        amplitude: f64,
    },
    /// `amplitude sin(2 pi frequency t + phase)` from `t = 0`.
    Sine {
        /// Peak value.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: f64,
        /// Phase, rad.
        phase: f64,
    },
    /// Seeded band-limited Gaussian noise of RMS value `rms`: independent
    /// normal values at knots spaced `1 / (2 bandwidth)` s apart, joined by
    /// straight lines (so its power lies below about `bandwidth` Hz; the
    /// spectrum falls as `sinc^4`). Knot values are scaled by `sqrt(3/2)`
    /// so that the time-averaged RMS of the interpolated signal is `rms`.
    Noise {
        /// Time-averaged RMS value.
        rms: f64,
        /// Bandwidth, Hz.
        bandwidth: f64,
        /// Seed of the generator.
        seed: u64,
    },
}

impl DisturbanceSpec {
    /// Checks the parameters of the component (all finite; periods,
    /// frequencies and bandwidths positive; pulse width within the period;
    /// RMS non-negative).
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            DisturbanceSpec::Step { at, amplitude } => {
                check_fields!("disturbance"; finite at, finite amplitude);
            }
            DisturbanceSpec::Pulse {
                start,
                period,
                width,
                amplitude,
            } => {
                check_fields!("disturbance"; finite start, positive period, positive width, finite amplitude);
                if width > period {
                    return Err(ParamError::Inconsistent {
                        name: "disturbance.width",
                        why: "longer than the period",
                    });
                }
            }
            DisturbanceSpec::Sine {
                amplitude,
                frequency,
                phase,
            } => {
                check_fields!("disturbance"; finite amplitude, positive frequency, finite phase);
            }
            DisturbanceSpec::Noise { rms, bandwidth, .. } => {
                check_fields!("disturbance"; non_negative rms, positive bandwidth);
            }
        }
        Ok(())
    }
}

/// Runtime state of the noise component.
#[derive(Debug, Clone, PartialEq)]
struct NoiseState {
    seed: u64,
    sigma: f64,
    spacing: f64,
    rng: Rng,
    /// Index of the knot at the left of the current interval.
    left: u64,
    v_left: f64,
    v_right: f64,
}

impl NoiseState {
    fn new(rms: f64, bandwidth: f64, seed: u64) -> Self {
        let mut s = Self {
            seed,
            sigma: rms * 1.5f64.sqrt(),
            spacing: 0.5 / bandwidth,
            rng: Rng::new(seed),
            left: 0,
            v_left: 0.0,
            v_right: 0.0,
        };
        s.restart();
        s
    }

    fn restart(&mut self) {
        self.rng = Rng::new(self.seed);
        self.left = 0;
        self.v_left = self.sigma * self.rng.gaussian();
        self.v_right = self.sigma * self.rng.gaussian();
    }

    #[inline]
    fn eval(&mut self, t: f64) -> f64 {
        if t <= 0.0 {
            return self.v_left_at_zero();
        }
        let pos = t / self.spacing;
        let k = pos.floor() as u64;
        if k < self.left {
            self.restart();
        }
        while self.left < k {
            self.left += 1;
            self.v_left = self.v_right;
            self.v_right = self.sigma * self.rng.gaussian();
        }
        let a = pos - k as f64;
        self.v_left + a * (self.v_right - self.v_left)
    }

    fn v_left_at_zero(&mut self) -> f64 {
        if self.left != 0 {
            self.restart();
        }
        self.v_left
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Component {
    Fixed(DisturbanceSpec),
    Noise(NoiseState),
}

/// A sum of disturbance components, ready to be evaluated. Built once per
/// run (one allocation); [`Disturbance::eval`] allocates nothing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Disturbance {
    parts: Vec<Component>,
}

impl Disturbance {
    /// The sum of `specs` (an empty slice gives `d = 0`).
    pub fn new(specs: &[DisturbanceSpec]) -> Result<Self, ParamError> {
        let mut parts = Vec::with_capacity(specs.len());
        for s in specs {
            s.validate()?;
            parts.push(match *s {
                DisturbanceSpec::Noise {
                    rms,
                    bandwidth,
                    seed,
                } => Component::Noise(NoiseState::new(rms, bandwidth, seed)),
                other => Component::Fixed(other),
            });
        }
        Ok(Self { parts })
    }

    /// True when there is no component.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// The disturbance at time `t` (s). Cheapest when called with
    /// non-decreasing `t`, as a simulation does; an earlier `t` restarts
    /// the noise generators and gives the same values as the first time.
    #[inline]
    pub fn eval(&mut self, t: f64) -> f64 {
        let mut d = 0.0;
        for p in &mut self.parts {
            d += match p {
                Component::Noise(n) => n.eval(t),
                Component::Fixed(spec) => fixed_value(spec, t),
            };
        }
        d
    }
}

#[inline]
fn fixed_value(spec: &DisturbanceSpec, t: f64) -> f64 {
    match *spec {
        DisturbanceSpec::Step { at, amplitude } => {
            if t >= at {
                amplitude
            } else {
                0.0
            }
        }
        DisturbanceSpec::Pulse {
            start,
            period,
            width,
            amplitude,
        } => {
            if t < start {
                0.0
            } else {
                let phase = (t - start) % period;
                if phase < width { amplitude } else { 0.0 }
            }
        }
        DisturbanceSpec::Sine {
            amplitude,
            frequency,
            phase,
        } => amplitude * (TAU * frequency * t + phase).sin(),
        // Noise is never stored as a fixed component.
        DisturbanceSpec::Noise { .. } => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(specs: &[DisturbanceSpec], dt: f64, n: usize) -> Vec<f64> {
        let mut d = Disturbance::new(specs).expect("valid");
        (0..n).map(|k| d.eval(k as f64 * dt)).collect()
    }

    #[test]
    fn deterministic_shapes() {
        let v = sample(
            &[DisturbanceSpec::Step {
                at: 0.5,
                amplitude: 2.0,
            }],
            0.1,
            10,
        );
        assert_eq!(v[4], 0.0);
        assert_eq!(v[5], 2.0);
        let p = DisturbanceSpec::Pulse {
            start: 0.1,
            period: 1.0,
            width: 0.25,
            amplitude: 1.0,
        };
        let mut d = Disturbance::new(&[p]).expect("valid");
        assert_eq!(d.eval(0.05), 0.0);
        assert_eq!(d.eval(0.2), 1.0);
        assert_eq!(d.eval(0.5), 0.0);
        assert_eq!(d.eval(1.2), 1.0);
        let s = DisturbanceSpec::Sine {
            amplitude: 3.0,
            frequency: 2.0,
            phase: 0.0,
        };
        let mut d = Disturbance::new(&[s]).expect("valid");
        assert!((d.eval(0.125) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn noise_reproducible_and_seed_dependent() {
        let n = |seed| {
            [DisturbanceSpec::Noise {
                rms: 1.0,
                bandwidth: 50.0,
                seed,
            }]
        };
        let a = sample(&n(42), 1e-4, 20_000);
        let b = sample(&n(42), 1e-4, 20_000);
        let c = sample(&n(43), 1e-4, 20_000);
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert!(a.iter().zip(&c).filter(|(x, y)| x != y).count() > 19_000);
        // Independent of the sampling step: every 10th sample at 1e-4 s
        // equals the sample at 1e-3 s.
        let coarse = sample(&n(42), 1e-3, 2000);
        for (k, v) in coarse.iter().enumerate() {
            let fine = a[10 * k];
            assert!((v - fine).abs() < 1e-12, "k {k}");
        }
        // Restarting (an earlier t) reproduces the same values.
        let mut d = Disturbance::new(&n(42)).expect("valid");
        let x1 = d.eval(0.7);
        let _ = d.eval(0.9);
        assert_eq!(d.eval(0.7).to_bits(), x1.to_bits());
    }

    #[test]
    fn noise_rms_as_specified() {
        let v = sample(
            &[DisturbanceSpec::Noise {
                rms: 2.0,
                bandwidth: 100.0,
                seed: 1,
            }],
            1e-4,
            400_000,
        );
        let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        assert!((rms / 2.0 - 1.0).abs() < 0.03, "rms {rms}");
    }

    #[test]
    fn validation() {
        let e = Disturbance::new(&[DisturbanceSpec::Pulse {
            start: 0.0,
            period: 1.0,
            width: 2.0,
            amplitude: 1.0,
        }])
        .expect_err("width");
        assert_eq!(e.name(), "disturbance.width");
        let e = Disturbance::new(&[DisturbanceSpec::Noise {
            rms: -1.0,
            bandwidth: 1.0,
            seed: 0,
        }])
        .expect_err("rms");
        assert_eq!(e, ParamError::Negative("disturbance.rms"));
    }
}
