//! Speed references: the set point `r(t)` with its first two derivatives,
//! in rpm, rpm/s and rpm/s^2 (the public units of this crate; the
//! simulator converts to the controller's krpm).
//!
//! Discontinuous references (step, square wave, the corner of a ramp) have
//! zero derivatives except on the jump itself, where they are not supplied
//! (the jump is seen by the controller through `e`). The smooth step
//! supplies exact `r'` and `r''`.

use core::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::ParamError;

/// Shape of a [`ReferenceSpec::SmoothStep`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SmoothShape {
    /// Quintic `10 x^3 - 15 x^4 + 6 x^5` of normalised time `x`: `r'` and
    /// `r''` start and end at zero.
    #[default]
    Quintic,
    /// Raised cosine `(1 - cos(pi x))/2`: `r'` starts and ends at zero,
    /// `r''` jumps at both ends.
    Cosine,
}

/// One reference sample, public units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RefSample {
    /// Set point `r`, rpm.
    pub r: f64,
    /// `r'`, rpm/s.
    pub r_dot: f64,
    /// `r''`, rpm/s^2.
    pub r_ddot: f64,
}

/// A speed reference, plain data. Times in s, speeds in rpm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// Constant `value` rpm.
    Constant {
        /// Set point, rpm.
        value: f64,
    },
    /// `initial` before `at`, `final_value` from `at` on.
    Step {
        /// Value before the step, rpm.
        initial: f64,
        /// Value after the step, rpm.
        final_value: f64,
        /// Step instant, s.
        at: f64,
    },
    /// Square wave `offset + amplitude` for the first half of each
    /// `period` and `offset - amplitude` for the second, starting at
    /// `start` (before `start`: `offset`). The paper's test is offset
    /// 1500 rpm, amplitude 100 rpm.
    Square {
        /// Mean value, rpm.
        offset: f64,
        /// Half the peak-to-peak swing, rpm.
        amplitude: f64,
        /// Period, s.
        period: f64,
        /// Start of the first high half-period, s.
        start: f64,
    },
    /// `initial` until `at`, then rising with `slope` until it reaches
    /// `final_value` (held from then on).
    Ramp {
        /// Value before the ramp, rpm.
        initial: f64,
        /// Slope, rpm/s (its sign must lead from `initial` to `final_value`).
        slope: f64,
        /// Start of the ramp, s.
        at: f64,
        /// Value at which the ramp stops, rpm.
        final_value: f64,
    },
    /// Smooth transition from `initial` to `final_value` over
    /// `[at, at + duration]` with exact derivatives.
    SmoothStep {
        /// Value before, rpm.
        initial: f64,
        /// Value after, rpm.
        final_value: f64,
        /// Start, s.
        at: f64,
        /// Duration of the transition, s.
        duration: f64,
        /// Shape of the transition.
        #[serde(default)]
        shape: SmoothShape,
    },
}

impl Default for ReferenceSpec {
    /// The paper's speed step 0 -> 1000 rpm at `t = 0`.
    fn default() -> Self {
        ReferenceSpec::Step {
            initial: 0.0,
            final_value: 1000.0,
            at: 0.0,
        }
    }
}

impl ReferenceSpec {
    /// Checks the parameters (finite; periods and durations positive; a
    /// ramp's slope pointing at its final value).
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            ReferenceSpec::Constant { value } => {
                check_fields!("reference"; finite value);
            }
            ReferenceSpec::Step {
                initial,
                final_value,
                at,
            } => {
                check_fields!("reference"; finite initial, finite final_value, finite at);
            }
            ReferenceSpec::Square {
                offset,
                amplitude,
                period,
                start,
            } => {
                check_fields!("reference"; finite offset, finite amplitude, positive period, finite start);
            }
            ReferenceSpec::Ramp {
                initial,
                slope,
                at,
                final_value,
            } => {
                check_fields!("reference"; finite initial, finite slope, finite at, finite final_value);
                if (final_value - initial) * slope < 0.0 || (slope == 0.0 && final_value != initial)
                {
                    return Err(ParamError::Inconsistent {
                        name: "reference.slope",
                        why: "does not lead from initial to final_value",
                    });
                }
            }
            ReferenceSpec::SmoothStep {
                initial,
                final_value,
                at,
                duration,
                ..
            } => {
                check_fields!("reference"; finite initial, finite final_value, finite at, positive duration);
            }
        }
        Ok(())
    }

    /// The largest `|r|` (rpm) the reference takes at any time: every
    /// shape moves monotonically between its values (the smooth steps
    /// included), so it is the largest of their magnitudes.
    pub fn peak(&self) -> f64 {
        match *self {
            ReferenceSpec::Constant { value } => value.abs(),
            ReferenceSpec::Square {
                offset, amplitude, ..
            } => (offset + amplitude).abs().max((offset - amplitude).abs()),
            ReferenceSpec::Step {
                initial,
                final_value,
                ..
            }
            | ReferenceSpec::Ramp {
                initial,
                final_value,
                ..
            }
            | ReferenceSpec::SmoothStep {
                initial,
                final_value,
                ..
            } => initial.abs().max(final_value.abs()),
        }
    }

    /// The time (s) up to which, exclusive, the reference keeps its value
    /// at `t` bit for bit: [`eval`](Self::eval) at every `t'` in
    /// `[t, held_until(t))` returns `eval(t)`. `f64::INFINITY` once it is
    /// constant for good; `t` itself (nothing held) where it varies, and
    /// for a square wave after its start, whose switching instants come
    /// from a rounded `fract` and are not worth predicting. The
    /// simulation calls `eval` only when a sample reaches this time, so a
    /// step costs one comparison per sample instead of an evaluation.
    /// `t` must not be NaN.
    pub fn held_until(&self, t: f64) -> f64 {
        // `eval` tests `t <= at` at these corners: held while below the
        // next double above `at`
        let held_through = |at: f64| if t <= at { at.next_up() } else { t };
        match *self {
            ReferenceSpec::Constant { .. } => f64::INFINITY,
            ReferenceSpec::Step { at, .. } => {
                if t >= at {
                    f64::INFINITY
                } else {
                    at
                }
            }
            ReferenceSpec::Square { start, .. } => {
                if t < start {
                    start
                } else {
                    t
                }
            }
            ReferenceSpec::Ramp {
                initial,
                slope,
                at,
                final_value,
            } => {
                if slope == 0.0 {
                    f64::INFINITY
                } else if t <= at {
                    held_through(at)
                } else if t >= ramp_end(initial, slope, at, final_value) {
                    f64::INFINITY
                } else {
                    t
                }
            }
            ReferenceSpec::SmoothStep { at, duration, .. } => {
                if t <= at {
                    held_through(at)
                } else if t >= at + duration {
                    f64::INFINITY
                } else {
                    t
                }
            }
        }
    }

    /// The reference at time `t` (s).
    #[inline]
    pub fn eval(&self, t: f64) -> RefSample {
        match *self {
            ReferenceSpec::Constant { value } => RefSample {
                r: value,
                ..RefSample::default()
            },
            ReferenceSpec::Step {
                initial,
                final_value,
                at,
            } => RefSample {
                r: if t >= at { final_value } else { initial },
                ..RefSample::default()
            },
            ReferenceSpec::Square {
                offset,
                amplitude,
                period,
                start,
            } => {
                let r = if t < start {
                    offset
                } else {
                    let phase = ((t - start) / period).fract();
                    if phase < 0.5 {
                        offset + amplitude
                    } else {
                        offset - amplitude
                    }
                };
                RefSample {
                    r,
                    ..RefSample::default()
                }
            }
            ReferenceSpec::Ramp {
                initial,
                slope,
                at,
                final_value,
            } => {
                if t <= at || slope == 0.0 {
                    return RefSample {
                        r: initial,
                        ..RefSample::default()
                    };
                }
                let t_end = ramp_end(initial, slope, at, final_value);
                if t >= t_end {
                    RefSample {
                        r: final_value,
                        ..RefSample::default()
                    }
                } else {
                    RefSample {
                        r: initial + slope * (t - at),
                        r_dot: slope,
                        r_ddot: 0.0,
                    }
                }
            }
            ReferenceSpec::SmoothStep {
                initial,
                final_value,
                at,
                duration,
                shape,
            } => {
                let delta = final_value - initial;
                if t <= at {
                    return RefSample {
                        r: initial,
                        ..RefSample::default()
                    };
                }
                if t >= at + duration {
                    return RefSample {
                        r: final_value,
                        ..RefSample::default()
                    };
                }
                let x = (t - at) / duration;
                let (p, dp, ddp) = match shape {
                    SmoothShape::Quintic => (
                        x * x * x * (10.0 - 15.0 * x + 6.0 * x * x),
                        30.0 * x * x * (1.0 - x) * (1.0 - x),
                        60.0 * x * (1.0 - x) * (1.0 - 2.0 * x),
                    ),
                    SmoothShape::Cosine => (
                        0.5 * (1.0 - (PI * x).cos()),
                        0.5 * PI * (PI * x).sin(),
                        0.5 * PI * PI * (PI * x).cos(),
                    ),
                };
                RefSample {
                    r: initial + delta * p,
                    r_dot: delta * dp / duration,
                    r_ddot: delta * ddp / (duration * duration),
                }
            }
        }
    }
}

/// The instant (s) a ramp reaches its final value, one expression for
/// [`ReferenceSpec::eval`] and [`ReferenceSpec::held_until`] so that both
/// round it alike. `slope` must not be 0.
fn ramp_end(initial: f64, slope: f64, at: f64, final_value: f64) -> f64 {
    at + (final_value - initial) / slope
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_step_derivatives_are_consistent() {
        for shape in [SmoothShape::Quintic, SmoothShape::Cosine] {
            let s = ReferenceSpec::SmoothStep {
                initial: 100.0,
                final_value: 1100.0,
                at: 0.1,
                duration: 0.2,
                shape,
            };
            s.validate().expect("valid");
            let h = 1e-6;
            for &t in &[0.12, 0.15, 0.2, 0.27] {
                let a = s.eval(t);
                let (m, p) = (s.eval(t - h), s.eval(t + h));
                assert!(((p.r - m.r) / (2.0 * h) - a.r_dot).abs() < 1e-3 * 5000.0 * 1e-3);
                assert!(
                    ((p.r_dot - m.r_dot) / (2.0 * h) - a.r_ddot).abs()
                        < 1e-2 * a.r_ddot.abs().max(1.0)
                );
            }
            assert_eq!(s.eval(0.0).r, 100.0);
            assert_eq!(s.eval(1.0).r, 1100.0);
            assert!((s.eval(0.2).r - 600.0).abs() < 1e-9);
        }
    }

    #[test]
    fn square_ramp_step() {
        let sq = ReferenceSpec::Square {
            offset: 1500.0,
            amplitude: 100.0,
            period: 1.0,
            start: 0.5,
        };
        assert_eq!(sq.eval(0.2).r, 1500.0);
        assert_eq!(sq.eval(0.6).r, 1600.0);
        assert_eq!(sq.eval(1.2).r, 1400.0);
        assert_eq!(sq.eval(1.6).r, 1600.0);
        let ramp = ReferenceSpec::Ramp {
            initial: 0.0,
            slope: 1000.0,
            at: 0.1,
            final_value: 500.0,
        };
        ramp.validate().expect("valid");
        assert_eq!(ramp.eval(0.05).r, 0.0);
        let m = ramp.eval(0.3);
        assert!((m.r - 200.0).abs() < 1e-9 && m.r_dot == 1000.0);
        assert_eq!(ramp.eval(0.7).r, 500.0);
        let step = ReferenceSpec::default();
        assert_eq!(step.eval(0.0).r, 1000.0);
    }

    #[test]
    fn validation_names_the_parameter() {
        let bad = ReferenceSpec::Square {
            offset: 0.0,
            amplitude: 1.0,
            period: 0.0,
            start: 0.0,
        };
        assert_eq!(
            bad.validate(),
            Err(ParamError::NotPositive("reference.period"))
        );
        let bad = ReferenceSpec::Ramp {
            initial: 0.0,
            slope: -1.0,
            at: 0.0,
            final_value: 10.0,
        };
        assert_eq!(bad.validate().map_err(|e| e.name()), Err("reference.slope"));
        let bad = ReferenceSpec::Step {
            initial: f64::NAN,
            final_value: 0.0,
            at: 0.0,
        };
        assert_eq!(
            bad.validate(),
            Err(ParamError::NonFinite("reference.initial"))
        );
    }

    /// `held_until` keeps its promise: on a grid of instants (the samples
    /// of 1 kHz and 10 kHz runs, and every corner with the doubles next to
    /// it) `eval` is the same, bit for bit, at every instant from `t` up
    /// to (excluding) `held_until(t)`; and it holds something where the
    /// reference is flat, so the simulation gains.
    #[test]
    fn held_until_is_exact_and_useful() {
        let refs = [
            ReferenceSpec::Constant { value: 3.0 },
            ReferenceSpec::default(),
            ReferenceSpec::Step {
                initial: 100.0,
                final_value: -200.0,
                at: 0.0123,
            },
            ReferenceSpec::Square {
                offset: 1500.0,
                amplitude: 100.0,
                period: 0.02,
                start: 0.011,
            },
            ReferenceSpec::Ramp {
                initial: 0.0,
                slope: 1e4,
                at: 0.01,
                final_value: 100.0,
            },
            ReferenceSpec::Ramp {
                initial: 5.0,
                slope: 0.0,
                at: 0.01,
                final_value: 5.0,
            },
            ReferenceSpec::SmoothStep {
                initial: 0.0,
                final_value: 1000.0,
                at: 0.005,
                duration: 0.0101,
                shape: SmoothShape::Cosine,
            },
        ];
        let corners: [f64; 8] = [0.0, 0.005, 0.01, 0.011, 0.0123, 0.0151, 0.02, 0.031];
        let mut ts: Vec<f64> = (0..400).map(|k| k as f64 * 1e-4).collect();
        ts.extend((0..40).map(|k| k as f64 * 1e-3));
        for c in corners {
            ts.extend([c.next_down(), c, c.next_up()]);
        }
        ts.sort_by(f64::total_cmp);
        ts.dedup();
        let bits = |r: RefSample| [r.r.to_bits(), r.r_dot.to_bits(), r.r_ddot.to_bits()];
        for spec in refs {
            spec.validate().expect("valid");
            let mut held = 0;
            for (i, &t) in ts.iter().enumerate() {
                let until = spec.held_until(t);
                assert!(until >= t, "{spec:?} at {t}: {until}");
                let at_t = bits(spec.eval(t));
                for &later in ts[i..].iter().take_while(|&&x| x < until) {
                    assert_eq!(bits(spec.eval(later)), at_t, "{spec:?}: {t} -> {later}");
                }
                held += usize::from(until > t);
            }
            // flat somewhere in every one of these references
            assert!(held > ts.len() / 4, "{spec:?}: held at {held} instants");
        }
    }
}
