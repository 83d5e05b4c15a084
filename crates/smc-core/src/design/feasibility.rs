//! Whether a design can be driven: the named conditions of its report.
//!
//! The gain conditions of [`crate::gains`] say that the switching gains
//! dominate the disturbance bound. They say nothing about the actuator,
//! the sample period or the dead time, and a design can meet them with a
//! command no motor driver delivers. [`Feasibility`] adds those
//! conditions, each a value against a bound ([`Check`]), so that a
//! design says which one fails and by how much:
//!
//! - **`uncertainty`**: the relative uncertainty of the input gain `Cn` is
//!   below 1, so the plant's gain keeps its sign over the uncertainty box
//!   (at 1 or more no controller of this crate can know which way to
//!   push).
//! - **`speed`**: the operating speed `w` is below `u_max Cn / Bn`, the
//!   speed the nominal model reaches at the input limit.
//! - **`command`**: the worst-case command of the designed step, below
//!   `u_max / margin` ([`step_command`]): the step from rest to `w` that
//!   the design's 2-SMC controllers make on the surface,
//!   `y = w (1 - (1 + x) e^(-x))` with `x = lambda t`, held at `w`, over
//!   the uncertainty box and the load; the rest of the input range, the
//!   `1 - 1/margin` the margin leaves, is the reserve of the switching
//!   term.
//! - **`sampling`**: `max(lambda, omega_s) dt` below [`SAMPLING_LIMIT`]
//!   (0.125): the model-based encoder observer, whose poles the rule of
//!   [`crate::observer::model`] puts at `2 omega_s`, then stays below its
//!   cap of `0.25 / dt`, and each loop has more than 50 samples in the
//!   period `2 pi / omega` of its bandwidth.
//! - **`delay`**: the reaching loop stays stable with what the design
//!   model leaves out, by the small-gain theorem ([`delay_index`] below
//!   1).
//!
//! The delay rule, derived: the design makes Eker's linearised reaching
//! loop `s'' = -kd Cn (lambda1 s + ks s'/Omega)` critically damped at
//! `omega_s`, an open loop `L(p) = (omega_s^2 + 2 omega_s p) / p^2` from
//! the plant's input, whose complementary sensitivity is
//! `T(p) = (omega_s^2 + 2 omega_s p) / (p + omega_s)^2`. The design model
//! leaves out the loop's sampling delay (the zero-order hold and the speed
//! measured over the last period with its derivative: about
//! [`LOOP_DELAY_SAMPLES`] = 1.5 samples) and, for a plant with a true dead
//! time `Td` (an FOPDT, whose model stands for `e^(-Td p)` by the lag
//! `1/(Td p + 1)`), what that lag misses: the true plant is the model
//! times `Delta(p) = (Td p + 1) e^(-(Td + 1.5 dt) p)`. A loop that is
//! stable on the model stays stable with that multiplicative error when
//! `|T(j w)| |Delta(j w) - 1| < 1` at every frequency (the small-gain
//! theorem): the delay index is the largest value of the left-hand side.
//! Its high-frequency limit is `2 omega_s Td`, so a dead time bounds the
//! reaching bandwidth below `1 / (2 Td)` whatever the sample rate.

use crate::design::RelativeUncertainty;
use crate::gains::GainReport;
use crate::model::NominalModel;
use crate::real::Real;

/// `max(lambda, omega_s) dt` below which a design's loops are sampled
/// finely enough: the model observer at `2 omega_s` stays below its cap
/// `0.25 / dt`.
pub const SAMPLING_LIMIT: f64 = 0.125;

/// The bound of [`delay_index`]: the small-gain theorem's 1.
pub const DELAY_INDEX_LIMIT: f64 = 1.0;

/// The loop's delay that no design model contains, in samples: the
/// zero-order hold of the command (half a sample) and the speed measured
/// over the last period with its derivative (one sample).
pub const LOOP_DELAY_SAMPLES: f64 = 1.5;

/// What a design from requirements is asked to hold beyond its
/// disturbance bound: the operating point and what is known of the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope<T> {
    /// The operating (rated) speed, krpm: the step from rest the design
    /// makes without saturating, and the speed it holds.
    pub speed: T,
    /// The relative uncertainty of the model, when the disturbance bound
    /// came from one ([`crate::design::dmax_from_uncertainty`]); `None`:
    /// the disturbance bound `Dmax` stands for everything.
    pub uncertainty: Option<RelativeUncertainty<T>>,
    /// With `uncertainty`: the load on top of it, krpm/s^2.
    pub load: T,
    /// The plant's true dead time, s, when known (an FOPDT's `Td`, which
    /// the model replaces by a lag); `None`: the model is the plant.
    pub dead_time: Option<T>,
    /// The counts per revolution of the encoder whose count difference is
    /// the measured speed, when the design is for that sensing
    /// ([`estimator_tau`]); `None`: the speed's resolution is not a
    /// concern of the design (a fine encoder, or an observer).
    pub encoder_cpr: Option<u32>,
}

/// One named condition of a design: `value < bound` (`at_most`) or
/// `value > bound`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Check<T> {
    /// Its name (`"command"`, `"delay"`, ...).
    pub name: &'static str,
    /// The inequality in words, e.g. `"worst-case command < u_max/margin"`.
    pub rule: &'static str,
    /// The design's value.
    pub value: T,
    /// The strict bound it must stay on the right side of.
    pub bound: T,
    /// `true`: `value < bound`; `false`: `value > bound`.
    pub at_most: bool,
}

impl<T: Real> Check<T> {
    /// True when the inequality holds (false for a NaN value).
    pub fn holds(&self) -> bool {
        if self.at_most {
            self.value < self.bound
        } else {
            self.value > self.bound
        }
    }
    /// How far inside the bound the value is: positive when it holds.
    pub fn margin(&self) -> T {
        if self.at_most {
            self.bound - self.value
        } else {
            self.value - self.bound
        }
    }
    /// `"<"` or `">"`.
    pub fn operator(&self) -> &'static str {
        if self.at_most { "<" } else { ">" }
    }
}

/// Every condition of a design, evaluated. The gain conditions, the
/// sampling and the delay apply to every design; the others need an
/// [`Envelope`] (a design from requirements) and are `None` without one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feasibility<T> {
    /// `lambda1 > 1/(Cn kd)`.
    pub lambda1: Check<T>,
    /// `ks > Dmax/Cn`.
    pub ks: Check<T>,
    /// `cn < 1`: the input gain keeps its sign over the uncertainty box.
    pub uncertainty: Option<Check<T>>,
    /// `speed < u_max Cn / Bn`.
    pub speed: Option<Check<T>>,
    /// The worst-case command of the designed step `< u_max / margin`.
    pub command: Option<Check<T>>,
    /// `max(lambda, omega_s) dt < 0.125`.
    pub sampling: Check<T>,
    /// The delay index `sup |T| |Delta - 1| < 1`.
    pub delay: Check<T>,
    /// `tau omega_s < 0.6`: the lag of the `y'` estimator the design
    /// chose for a count-difference speed ([`estimator_tau`]) at the
    /// reaching bandwidth.
    pub estimator: Option<Check<T>>,
    /// `An tau < 4`: the same lag against the model's damping term, which
    /// the equivalent control computes from the estimated `y'`.
    pub estimator_damping: Option<Check<T>>,
}

impl<T: Real> Feasibility<T> {
    /// The evaluated conditions, in the order of the report.
    pub fn checks(&self) -> impl Iterator<Item = Check<T>> {
        [
            Some(self.lambda1),
            Some(self.ks),
            self.uncertainty,
            self.speed,
            self.command,
            Some(self.sampling),
            Some(self.delay),
            self.estimator,
            self.estimator_damping,
        ]
        .into_iter()
        .flatten()
    }
    /// True when every evaluated condition holds.
    pub fn holds(&self) -> bool {
        self.checks().all(|c| c.holds())
    }
    /// The first condition that fails, if any.
    pub fn first_failure(&self) -> Option<Check<T>> {
        self.checks().find(|c| !c.holds())
    }
    /// The condition named `name`, if evaluated.
    pub fn get(&self, name: &str) -> Option<Check<T>> {
        self.checks().find(|c| c.name == name)
    }
}

/// Points per decade of the frequency grid of [`delay_index`], and its
/// span in decades around `omega_s`.
const INDEX_PER_DECADE: usize = 200;
const INDEX_DECADES: (i32, i32) = (-2, 4);

/// The delay index of a design (module docs): the largest
/// `|T(j w)| |Delta(j w) - 1|` over `w` from `omega_s / 100` to
/// `10^4 omega_s` (200 points per decade, and the high-frequency limit
/// `2 omega_s Td`), with `T = (omega_s^2 + 2 omega_s p) / (p + omega_s)^2`
/// the reaching loop's complementary sensitivity and
/// `Delta = (Td p + 1) e^(-(Td + 1.5 dt) p)` what the design model leaves
/// out (`Td = 0` without a dead time of the plant's own). Below 1 the
/// loop is stable with it.
pub fn delay_index<T: Real>(omega_s: T, dt: T, dead_time: Option<T>) -> T {
    let td = dead_time.unwrap_or_else(T::zero);
    let tau = td + T::c(LOOP_DELAY_SAMPLES) * dt;
    let ws2 = omega_s * omega_s;
    let two = T::c(2.0);
    let mut peak = two * omega_s * td;
    let (lo, hi) = INDEX_DECADES;
    let n = INDEX_PER_DECADE * (hi - lo) as usize;
    let step = T::c(1.0 / INDEX_PER_DECADE as f64);
    for i in 0..=n {
        let w = omega_s * T::c(10.0).powf(T::c(f64::from(lo)) + T::c(i as f64) * step);
        let w2 = w * w;
        let t = (ws2 * ws2 + T::c(4.0) * ws2 * w2).sqrt() / (ws2 + w2);
        let (sin, cos) = (w * tau).sin_cos();
        let wt = w * td;
        let re = cos + wt * sin - T::one();
        let im = wt * cos - sin;
        peak = peak.max(t * (re * re + im * im).sqrt());
    }
    peak
}

/// Points of the designed step's time axis `x = lambda t` at which
/// [`step_command`] evaluates the command: `x = 0, 0.05, ..., 20`, then
/// the steady state.
const STEP_GRID: usize = 400;
const STEP_SPAN: f64 = 20.0;

/// The worst-case command (V) of the designed step from rest to `speed`
/// (krpm) at the error bandwidth `lambda` (rad/s): along
/// `y = w (1 - (1 + x) e^(-x))`, `x = lambda t` (the error
/// `w (1 + x) e^(-x)` of a design's surface), the plant
/// `y'' = -A y' - B y + C u + D` needs `u = (y'' + A y' + B y - D) / C`;
/// its largest `|u|` over the true `A`, `B`, `C` within `uncertainty` of
/// the model's and `|D| <= extra` (krpm/s^2), on a grid of 401 points of
/// `x` in `[0, 20]` and the steady state (`x -> inf`). Without
/// `uncertainty` the model is the plant and `extra` is the whole
/// disturbance bound. `+inf` when `C` may vanish (`uncertainty.cn >= 1`).
pub fn step_command<T: Real>(
    model: &NominalModel<T>,
    lambda: T,
    speed: T,
    uncertainty: Option<RelativeUncertainty<T>>,
    extra: T,
) -> T {
    let rel = uncertainty.unwrap_or_default();
    let one = T::one();
    let c_min = model.cn * (one - rel.cn);
    if c_min.is_nan() || c_min <= T::zero() {
        return T::infinity();
    }
    let (a_hi, a_lo) = (model.an * (one + rel.an), model.an * (one - rel.an));
    let (b_hi, b_lo) = (model.bn * (one + rel.bn), model.bn * (one - rel.bn));
    let w = speed.abs();
    let extra = extra.abs();
    // the numerator's range over the box: y, y' >= 0 along the step
    let worst = |y: T, yd: T, ydd: T| -> T {
        let hi = ydd + a_hi * yd + b_hi * y + extra;
        let lo = ydd + a_lo * yd + b_lo * y - extra;
        hi.abs().max(lo.abs())
    };
    let mut peak = worst(w, T::zero(), T::zero());
    let dx = T::c(STEP_SPAN / STEP_GRID as f64);
    for j in 0..=STEP_GRID {
        let x = T::c(j as f64) * dx;
        let ex = (-x).exp();
        let y = w * (one - (one + x) * ex);
        let yd = w * lambda * x * ex;
        let ydd = w * lambda * lambda * (one - x) * ex;
        peak = peak.max(worst(y, yd, ydd));
    }
    peak / c_min
}

/// The conditions of a design with error bandwidth `lambda`, reaching
/// bandwidth `omega_s` and switching gains `lambda1`, `ks` (V) for the
/// disturbance bound `dmax` (krpm/s^2), on `model` at sample period `dt`
/// (s) with input limit `u_max` (V) and margin `margin`; the envelope's
/// conditions when given.
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate<T: Real>(
    gains: &GainReport<T>,
    model: &NominalModel<T>,
    lambda: T,
    omega_s: T,
    dt: T,
    u_max: T,
    dmax: T,
    margin: T,
    envelope: Option<&Envelope<T>>,
) -> Feasibility<T> {
    let sampling = Check {
        name: "sampling",
        rule: "max(lambda, omega_s) dt < 0.125",
        value: lambda.max(omega_s) * dt,
        bound: T::c(SAMPLING_LIMIT),
        at_most: true,
    };
    let delay = Check {
        name: "delay",
        rule: "delay index sup |T| |Delta - 1| < 1 (small gain)",
        value: delay_index(omega_s, dt, envelope.and_then(|e| e.dead_time)),
        bound: T::c(DELAY_INDEX_LIMIT),
        at_most: true,
    };
    let uncertainty = envelope.and_then(|e| e.uncertainty).map(|u| Check {
        name: "uncertainty",
        rule: "relative uncertainty of Cn < 1 (the gain keeps its sign)",
        value: u.cn,
        bound: T::one(),
        at_most: true,
    });
    let speed = envelope.map(|e| Check {
        name: "speed",
        rule: "operating speed < u_max Cn / Bn (krpm)",
        value: e.speed.abs(),
        bound: if model.bn > T::zero() {
            u_max * model.cn / model.bn
        } else {
            T::infinity()
        },
        at_most: true,
    });
    let command = envelope.map(|e| {
        let extra = if e.uncertainty.is_some() {
            e.load
        } else {
            dmax
        };
        Check {
            name: "command",
            rule: "worst-case command of the designed step < u_max / margin (V)",
            value: step_command(model, lambda, e.speed, e.uncertainty, extra),
            bound: u_max / margin,
            at_most: true,
        }
    });
    let tau = envelope
        .and_then(|e| e.encoder_cpr)
        .map(|cpr| estimator_tau(model, lambda, gains.ks.value, dt, Some(cpr)));
    Feasibility {
        lambda1: Check {
            name: "lambda1",
            rule: "lambda1 > 1/(Cn kd)",
            value: gains.lambda1.value,
            bound: gains.lambda1.bound,
            at_most: false,
        },
        ks: Check {
            name: "ks",
            rule: "ks > Dmax/Cn",
            value: gains.ks.value,
            bound: gains.ks.bound,
            at_most: false,
        },
        uncertainty,
        speed,
        command,
        sampling,
        delay,
        estimator: tau.map(|tau| Check {
            name: "estimator",
            rule: "tau omega_s < 0.6 (the y' estimator's lag at the reaching bandwidth)",
            value: tau * omega_s,
            bound: T::c(ESTIMATOR_LAG_LIMIT),
            at_most: true,
        }),
        estimator_damping: tau.map(|tau| Check {
            name: "estimator_damping",
            rule: "An tau < 4 (the y' estimator's lag against the model's damping term)",
            value: model.an * tau,
            bound: T::c(ESTIMATOR_DAMPING_LIMIT),
            at_most: true,
        }),
    }
}

/// The time constant (s) of a `y'` estimator without a rule of the
/// design's: the filtered difference's default.
pub const DEFAULT_ESTIMATOR_TAU: f64 = 1e-3;

/// The bound of `tau omega_s`, the phase lag `atan(tau omega_s)` (31 deg)
/// the `y'` estimator adds at the reaching bandwidth. With
/// [`ESTIMATOR_DAMPING_LIMIT`], the bound the closed loop of
/// docs/DESIGN.md shows on two motors; neither is derived.
pub const ESTIMATOR_LAG_LIMIT: f64 = 0.6;

/// The bound of `An tau`: the equivalent control takes `An y'` from the
/// estimate, which lags the true `y'` by about `tau`, an error of about
/// `An tau y''` against the `y''` the control feeds forward.
pub const ESTIMATOR_DAMPING_LIMIT: f64 = 4.0;

/// The `y'` estimator's time constant (s) for a speed measured as the
/// count difference of an encoder of `cpr` counts per revolution, sampled
/// every `dt`: one count per sample is a speed step of `q = 60 / (cpr
/// dt)` rpm, which the filtered difference turns into a `y'` pulse of
/// about `q / tau`. The command takes `y'` with the gain `(An + 6
/// lambda) / Cn` at most (through the equivalent control, `(An - 2
/// lambda) / Cn`, and the switching term at the centre of its boundary
/// layer, `-4 lambda / Cn`, bounded without counting on their partial
/// cancellation), so `tau = 2 q (An + 6 lambda) / (Cn ks)` keeps the
/// command's answer to one count below `ks / 2`, half the switching
/// gain. Never below [`DEFAULT_ESTIMATOR_TAU`]; that for `cpr = None`.
pub fn estimator_tau<T: Real>(
    model: &NominalModel<T>,
    lambda: T,
    ks: T,
    dt: T,
    cpr: Option<u32>,
) -> T {
    let floor = T::c(DEFAULT_ESTIMATOR_TAU);
    let Some(cpr) = cpr else {
        return floor;
    };
    // krpm per count per sample
    let q = T::c(0.06) / (T::c(f64::from(cpr)) * dt);
    let tau = T::c(2.0) * q * (model.an + T::c(6.0) * lambda) / (model.cn * ks);
    if tau.is_nan() { floor } else { tau.max(floor) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The index by complex arithmetic written out, on a fine grid.
    fn index_by_complex(ws: f64, dt: f64, td: f64) -> f64 {
        let mut peak: f64 = 0.0;
        for i in 0..600_000 {
            let w = ws * 10f64.powf(-2.0 + 6.0 * f64::from(i) / 600_000.0);
            // T = (ws^2 + 2 ws jw) / (ws + jw)^2
            let (nr, ni) = (ws * ws, 2.0 * ws * w);
            let (dr, di) = (ws * ws - w * w, 2.0 * ws * w);
            let t = (nr * nr + ni * ni).sqrt() / (dr * dr + di * di).sqrt();
            // Delta - 1 = (1 + j w td) e^(-j w tau) - 1
            let tau = td + 1.5 * dt;
            let (c, s) = ((w * tau).cos(), -(w * tau).sin());
            let (er, ei) = (c - w * td * s, s + w * td * c);
            peak = peak.max(t * ((er - 1.0).powi(2) + ei * ei).sqrt());
        }
        peak
    }

    #[test]
    fn delay_index_is_the_small_gain_peak() {
        for (ws, dt, td) in [
            (160.0, 1e-4, 0.0),
            (80.0, 1e-4, 0.004),
            (177.0, 5e-4, 0.002),
            (376.0, 1e-4, 0.002),
        ] {
            let got = delay_index(ws, dt, Some(td));
            let want = index_by_complex(ws, dt, td).max(2.0 * ws * td);
            assert!(
                (got - want).abs() <= 2e-3 * want,
                "{ws} {dt} {td}: {got} vs {want}"
            );
        }
        // without a dead time: small at the paper's 10 kHz, and it grows
        // with the bandwidth
        assert!(delay_index(160.0_f64, 1e-4, None) < 0.06);
        let mut last = 0.0;
        for ws in [10.0, 100.0, 300.0, 1000.0] {
            let x = delay_index(ws, 5e-4, Some(0.002));
            assert!(x > last);
            last = x;
        }
        // the dead time's limit: 2 omega_s Td
        assert!(delay_index(260.0_f64, 1e-6, Some(0.002)) >= 1.04);
    }

    #[test]
    fn step_command_closed_forms() {
        let m = NominalModel::<f64>::new(100.0, 1000.0, 500.0).unwrap();
        // the largest |u| of the nominal step: at x = 0 it is lambda^2 w / Cn
        // (the acceleration of the designed start); at the steady state
        // Bn w / Cn; here lambda^2 = 10^4 dominates
        let u = step_command(&m, 100.0, 1.0, None, 0.0);
        let x0 = 100.0 * 100.0 / 500.0;
        assert!(u >= x0 && u < x0 * 1.05, "{u} vs {x0}");
        // a slow design is held by the steady state: Bn w / Cn = 2 V
        let u = step_command(&m, 1.0, 1.0, None, 0.0);
        assert!((u - 2.0).abs() < 1e-3, "{u}");
        // the lumped disturbance adds Dmax / Cn
        let u2 = step_command(&m, 1.0, 1.0, None, 250.0);
        assert!((u2 - u - 0.5).abs() < 1e-3, "{u2}");
        // the box: 20 % of Cn divides by 0.8, 20 % of Bn at steady state
        let rel = RelativeUncertainty {
            an: 0.0,
            bn: 0.2,
            cn: 0.2,
        };
        let u3 = step_command(&m, 1.0, 1.0, Some(rel), 0.0);
        assert!((u3 - 1.2 * 1000.0 / (0.8 * 500.0)).abs() < 1e-3, "{u3}");
        // a gain that may vanish
        let rel = RelativeUncertainty {
            an: 0.0,
            bn: 0.0,
            cn: 1.0,
        };
        assert_eq!(step_command(&m, 1.0, 1.0, Some(rel), 0.0), f64::INFINITY);
        // linear in the speed, even in its sign
        let a = step_command(&m, 50.0, 0.5, None, 0.0);
        let b = step_command(&m, 50.0, -1.0, None, 0.0);
        assert!((b - 2.0 * a).abs() < 1e-12);
    }

    #[test]
    fn step_command_is_the_peak_of_the_trajectory() {
        // a fine independent sampling of the nominal command never exceeds
        // the grid's peak by more than the grid's resolution
        let m = NominalModel::<f64>::new(60.0, 900.0, 400.0).unwrap();
        let (lambda, w) = (70.0, 1.3);
        let grid = step_command(&m, lambda, w, None, 0.0);
        let mut fine: f64 = 0.0;
        for i in 0..200_000 {
            let t = f64::from(i) * 1e-6;
            let x = lambda * t;
            let ex = (-x).exp();
            let y = w * (1.0 - (1.0 + x) * ex);
            let yd = w * lambda * x * ex;
            let ydd = w * lambda * lambda * (1.0 - x) * ex;
            fine = fine.max(((ydd + m.an * yd + m.bn * y) / m.cn).abs());
        }
        assert!(grid <= fine * (1.0 + 1e-12), "{grid} vs {fine}");
        assert!(grid >= fine * (1.0 - 1e-3), "{grid} vs {fine}");
    }
}
