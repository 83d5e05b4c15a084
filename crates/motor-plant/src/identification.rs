//! Process reaction curve identification of an FOPDT model from a sampled
//! open-loop step response.
//!
//! # Method: Smith's two-point method
//!
//! With the step of size `du` (V) applied at `t[0]` to a plant at rest at
//! `y[0]`, and `y_inf` the final value:
//!
//! ```text
//! k   = (y_inf - y[0]) / du
//! t28 = first time y reaches y[0] + 0.2835 (y_inf - y[0])
//! t63 = first time y reaches y[0] + 0.6321 (y_inf - y[0])
//! T   = 1.5 (t63 - t28)
//! Td  = t63 - T - t[0]
//! ```
//!
//! For an exact FOPDT the response reaches `1 - e^(-1/3)` (28.35 %) at
//! `Td + T/3` and `1 - e^(-1)` (63.21 %) at `Td + T`; the printed levels
//! 28.3 % and 63.2 % are these values rounded, and the code uses the exact
//! ones ([`LEVEL_28`], [`LEVEL_63`]) so that exact FOPDT data are
//! recovered without bias (with the rounded levels `Td` is biased by
//! `-0.0008 T`, over 1 % of the paper's `Td`). Crossing times
//! are found by linear interpolation between the two samples that bracket
//! the level. The final value is the mean of the samples in the last
//! [`TAIL_FRACTION`] of the record, so the record must be long enough for
//! the response to settle (about five time constants or more). Speeds are
//! in rpm; the returned [`Fopdt`] is in model units (krpm/V, s), and the
//! nominal model follows from [`NominalModel::from_fopdt`] (Eq. 42).
//!
//! [`identify`] and [`identify_with`] also say what biases their result
//! ([`IdentNotes`]): a quantised log ([`quantum`]), an input stepping from
//! an offset at which the plant's gain is not the step's (friction); and
//! [`identify_with`] takes the lag of a speed measured by edge counting
//! off the dead time ([`edge_count_lag`]).

use core::fmt;

use smc_core::{Fopdt, NominalModel, RPM_PER_UNIT};

/// The lower level, `1 - e^(-1/3)`, reached at `Td + T/3`.
pub const LEVEL_28: f64 = 0.283_468_689_426_210_73;
/// The upper level, `1 - e^(-1)`, reached at `Td + T`.
pub const LEVEL_63: f64 = 0.632_120_558_828_557_7;

/// Fraction of the record (at its end) averaged for the final value.
pub const TAIL_FRACTION: f64 = 0.05;

/// Why an identification failed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum IdentError {
    /// Fewer than 8 samples.
    TooShort {
        /// Number of samples given.
        len: usize,
    },
    /// `t` and `y` differ in length.
    LengthMismatch {
        /// Length of `t`.
        t: usize,
        /// Length of `y`.
        y: usize,
    },
    /// The input signal `u` and `t` differ in length.
    InputLength {
        /// Length of `t`.
        t: usize,
        /// Length of `u`.
        u: usize,
    },
    /// A value of the named input is NaN or infinite.
    NonFinite(&'static str),
    /// `t` is not strictly increasing.
    NotMonotonic(&'static str),
    /// The step size `step` is zero.
    ZeroStep(&'static str),
    /// The response does not change (its final value equals `y[0]`).
    NoResponse,
    /// The response never reaches the named level (`"t28"` or `"t63"`).
    LevelNotReached(&'static str),
    /// The named input must be positive.
    NotPositive(&'static str),
    /// The step time `at` (s) leaves fewer than 8 samples of the log
    /// after it (`left` of them): the fit has no response to read.
    StepTooLate {
        /// The step time, s.
        at: f64,
        /// Samples of the log at or after it.
        left: usize,
    },
    /// The fitted parameters are not a valid FOPDT or nominal model (for
    /// example a negative dead time, or a negative gain).
    Model(smc_core::Error),
}

impl fmt::Display for IdentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IdentError::TooShort { len } => {
                write!(f, "`t`, `y`: need at least 8 samples, got {len}")
            }
            IdentError::LengthMismatch { t, y } => {
                write!(f, "`t` has {t} samples but `y` has {y}")
            }
            IdentError::InputLength { t, u } => {
                write!(f, "`t` has {t} samples but `u` has {u}")
            }
            IdentError::NonFinite(p) => write!(f, "`{p}` contains a non-finite value"),
            IdentError::NotMonotonic(p) => write!(f, "`{p}` must be strictly increasing"),
            IdentError::ZeroStep(p) => write!(f, "`{p}` must be non-zero"),
            IdentError::NoResponse => write!(f, "`y`: the response does not change"),
            IdentError::LevelNotReached(l) => write!(f, "`y` never reaches the {l} level"),
            IdentError::NotPositive(p) => write!(f, "`{p}` must be positive"),
            IdentError::StepTooLate { at, left } => write!(
                f,
                "`t_step` ({at} s) leaves {left} samples of the log after it; the fit needs at \
                 least 8"
            ),
            IdentError::Model(e) => write!(f, "identified model rejected: {e}"),
        }
    }
}

impl std::error::Error for IdentError {}

impl From<smc_core::Error> for IdentError {
    fn from(e: smc_core::Error) -> Self {
        IdentError::Model(e)
    }
}

/// Result of an identification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Identified {
    /// The FOPDT fit `(k krpm/V, Td s, T s)`.
    pub fopdt: Fopdt<f64>,
    /// Its nominal second-order model (Eq. 42).
    pub model: NominalModel<f64>,
    /// Time of the 28.3 % crossing, s (absolute, on the time axis of `t`).
    pub t28: f64,
    /// Time of the 63.2 % crossing, s.
    pub t63: f64,
    /// Final value used, rpm.
    pub y_final: f64,
}

/// First time `y` crosses `level` (interpolated); `rising` gives the
/// direction. `None` if it never does.
fn crossing(t: &[f64], y: &[f64], level: f64, rising: bool) -> Option<f64> {
    crate::metrics::step::first_crossing(t, y, level, rising, 0)
}

/// A log's arrays: as long as each other, at least 8 samples.
fn check_log_lengths(t: &[f64], y: &[f64]) -> Result<(), IdentError> {
    if t.len() != y.len() {
        return Err(IdentError::LengthMismatch {
            t: t.len(),
            y: y.len(),
        });
    }
    if t.len() < 8 {
        return Err(IdentError::TooShort { len: t.len() });
    }
    Ok(())
}

/// A log's values: finite, the times strictly increasing.
fn check_log_values(t: &[f64], y: &[f64]) -> Result<(), IdentError> {
    if t.iter().any(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite("t"));
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite("y"));
    }
    if t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(IdentError::NotMonotonic("t"));
    }
    Ok(())
}

/// Identifies an FOPDT model from the step response `y` (rpm) sampled at
/// times `t` (s) after a step of `step` V applied at `t[0]`.
pub fn identify_step(t: &[f64], y: &[f64], step: f64) -> Result<Identified, IdentError> {
    check_log_lengths(t, y)?;
    if !step.is_finite() {
        return Err(IdentError::NonFinite("step"));
    }
    if step == 0.0 {
        return Err(IdentError::ZeroStep("step"));
    }
    check_log_values(t, y)?;
    let n = y.len();
    let tail = ((n as f64 * TAIL_FRACTION).ceil() as usize).clamp(1, n);
    let y_final = y[n - tail..].iter().sum::<f64>() / tail as f64;
    let y0 = y[0];
    let dy = y_final - y0;
    if dy == 0.0 || !dy.is_finite() {
        return Err(IdentError::NoResponse);
    }
    let rising = dy > 0.0;
    let t28 =
        crossing(t, y, y0 + LEVEL_28 * dy, rising).ok_or(IdentError::LevelNotReached("t28"))?;
    let t63 =
        crossing(t, y, y0 + LEVEL_63 * dy, rising).ok_or(IdentError::LevelNotReached("t63"))?;
    let tau = 1.5 * (t63 - t28);
    let td = t63 - tau - t[0];
    let k = dy / step / RPM_PER_UNIT;
    let fopdt = Fopdt::new(k, td, tau)?;
    let model = NominalModel::from_fopdt(&fopdt)?;
    Ok(Identified {
        fopdt,
        model,
        t28,
        t63,
        y_final,
    })
}

/// What excited the plant: the logged input signal, or the step's size
/// and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Excitation<'a> {
    /// The input voltage (V) at every sample of `t`: the step's time is
    /// the first sample where the input has moved half of the way from
    /// its first value to its final one (the mean of the last
    /// [`TAIL_FRACTION`]), its size the final minus the first value. A
    /// staircase ([`staircase`]: two to [`MAX_STAIRS`] steps, each level
    /// held for at least 8 samples) is fitted on its last step, from the
    /// level before it, whose speed is the mean of that level's last
    /// fifth (so the level must be held until the speed settles); with
    /// friction, the gain at that level then differs from the step's
    /// ([`IdentNotes::offset_gain`]).
    Input(&'a [f64]),
    /// A step of `size` V applied at time `at` (s, on the axis of `t`).
    Step {
        /// Step size, V.
        size: f64,
        /// Time of the step, s.
        at: f64,
    },
}

/// How well the fitted FOPDT reproduces the log (over the samples from
/// the step on).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitQuality {
    /// Root-mean-square error of the fit, rpm.
    pub rms: f64,
    /// Coefficient of determination `1 - SS_res / SS_tot` (1 is perfect).
    pub r2: f64,
    /// Samples fitted.
    pub samples: usize,
}

impl FitQuality {
    /// True when R^2 is below [`POOR_FIT_R2`] (or undefined).
    pub fn is_poor(&self) -> bool {
        self.r2.is_nan() || self.r2 < POOR_FIT_R2
    }
}

/// What [`identify_with`] knows of the log beyond its samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct IdentOptions {
    /// The speed was measured by counting encoder edges over periods of
    /// this length (s), as [`crate::sensor`] and simple firmware do: each
    /// sample is the mean speed over the period before it, which lags the
    /// speed by about half a period. `None`: a speed without that lag.
    pub edge_count_dt: Option<f64>,
}

impl IdentOptions {
    /// Options for a log measured by counting edges over periods of
    /// `dt` (s).
    pub fn edge_count(dt: f64) -> Self {
        Self {
            edge_count_dt: Some(dt),
        }
    }
}

/// What an identification found about the log that biases its result,
/// and the correction it applied ([`StepFit::notes`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct IdentNotes {
    /// The log is quantised ([`quantum`]): the spacing of its levels, rpm,
    /// and the number of distinct levels from the step on.
    pub quantised: Option<(f64, usize)>,
    /// The input steps from a non-zero offset and the plant's gain there,
    /// `y0 / u0` (krpm/V), differs from the step's gain `k` by more than
    /// [`GAIN_SPREAD`] (friction, an offset: the gain depends on the step
    /// size); the value is `y0 / u0`.
    pub offset_gain: Option<f64>,
    /// The lag (s) taken off the dead time for a log measured by edge
    /// counting ([`IdentOptions::edge_count_dt`], [`edge_count_lag`]); 0
    /// otherwise.
    pub edge_lag: f64,
    /// The number of steps of a staircase input ([`staircase`]), of which
    /// the last was fitted; 1 otherwise.
    pub steps: usize,
}

/// The most steps an input may take to be read as a staircase.
pub const MAX_STAIRS: usize = 8;

/// The samples at which a piecewise-constant input `u` steps, when it is
/// a staircase: between 1 and [`MAX_STAIRS`] changes (a change is a move
/// of more than `1e-9 max |u|` from the previous sample; changes on
/// consecutive samples are one step, at the last of them) with every
/// level, the first and the last included, held for at least 8 samples.
/// `None` otherwise (a noisy logged input, a ramp).
pub fn staircase(u: &[f64]) -> Option<Vec<usize>> {
    let scale = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let tol = 1e-9 * scale;
    let mut steps: Vec<usize> = Vec::new();
    for i in 1..u.len() {
        if (u[i] - u[i - 1]).abs() > tol {
            match steps.last_mut() {
                Some(last) if *last + 1 == i => *last = i,
                _ => steps.push(i),
            }
            if steps.len() > MAX_STAIRS {
                return None;
            }
        }
    }
    let mut edges = vec![0];
    edges.extend(&steps);
    edges.push(u.len());
    let held = edges.windows(2).all(|w| w[1] - w[0] >= 8);
    (!steps.is_empty() && held).then_some(steps)
}

/// The relative difference between the plant's gain at the input's
/// offset and the step's gain beyond which [`IdentNotes::offset_gain`] is
/// set: 2 %, the accuracy the identification reaches on a noisy log.
pub const GAIN_SPREAD: f64 = 0.02;

/// The level spacing of a quantised log, as a fraction of the step's
/// response, from which a log is quantised (with most samples repeating a
/// level, see [`quantum`]): 0.1 %, where a level crossed at the 28.3 %
/// point's slope `0.72 dy / T` moves the crossing by 0.14 % of `T`.
pub const QUANTUM_FRACTION: f64 = 1e-3;

/// Whether the speeds `ys` (rpm, from the step on) of a response of size
/// `dy` (rpm) are quantised, and how: `Some((spacing rpm, levels))` when
/// they take at most half as many distinct values as there are samples
/// (a measured speed without quantisation repeats a value only at rest)
/// and the smallest spacing of two distinct values, the level, is at
/// least [`QUANTUM_FRACTION`] of `|dy|` (fewer than about a thousand
/// levels across the step: the crossing times then move by a level over
/// the slope). The smallest spacing, not a typical one: where the speed
/// moves by several levels per sample the levels it skips widen the
/// others, and near the final value it crosses the levels one by one.
/// `None` otherwise.
pub fn quantum(ys: &[f64], dy: f64) -> Option<(f64, usize)> {
    let mut v: Vec<f64> = ys.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    let levels = v.len();
    if levels < 2 || 2 * levels > ys.len() {
        return None;
    }
    let q = v
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    (q >= QUANTUM_FRACTION * dy.abs()).then_some((q, levels))
}

/// The lag (s) of a speed measured by counting edges over periods of
/// `dt` (s) on an FOPDT response of time constant `tau` (s): the mean of
/// `1 - e^(-(s - Td)/T)` over the period `[t - dt, t]` is
/// `1 - c e^(-(t - Td)/T)` with `c = T (e^(dt/T) - 1) / dt`, the response
/// delayed by exactly `T ln c` (`dt/2 + dt^2 / (24 T)` to second order):
/// the dead time identified on such a log is longer by this much.
pub fn edge_count_lag(dt: f64, tau: f64) -> f64 {
    let x = dt / tau;
    // exp_m1 keeps the digits of a period short against T
    tau * (x.exp_m1() / x).ln()
}

/// Result of [`identify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepFit {
    /// The least-squares FOPDT `(k krpm/V, Td s, T s)`; `Td` is measured
    /// from the step, not from the start of the log.
    pub fopdt: Fopdt<f64>,
    /// Its nominal model (Eq. 42).
    pub model: NominalModel<f64>,
    /// Smith's two-point estimate on the same data (the starting point).
    pub two_point: Fopdt<f64>,
    /// Time of the step, s.
    pub t_step: f64,
    /// Step size, V.
    pub step: f64,
    /// Initial (pre-step) speed, rpm, fitted.
    pub y0: f64,
    /// Time of the 28.3 % crossing of the two-point start, s (absolute).
    pub t28: f64,
    /// Time of the 63.2 % crossing, s (absolute).
    pub t63: f64,
    /// Final value (mean of the tail), rpm.
    pub y_final: f64,
    /// Fit quality.
    pub quality: FitQuality,
    /// What biases the result (a quantised log, a gain that depends on
    /// the step size) and the edge-counting lag taken off the dead time.
    pub notes: IdentNotes,
}

/// Below this R^2 a fit is poor (an FOPDT does not describe the log).
pub const POOR_FIT_R2: f64 = 0.99;

/// Identifies an FOPDT from a step log that may start with an idle part:
/// `t` (s, increasing), `y` (rpm) and the excitation (the logged input or
/// the step's size and time).
///
/// 1. The step time and size come from the excitation; the samples
///    before the step are the idle part: their mean is the initial speed
///    (or `y` at the step when there are none).
/// 2. Smith's two-point method ([`identify_step`]'s) on the samples from
///    the step on, times measured from the step, gives the start.
/// 3. Levenberg-Marquardt least squares of
///    `y = y0 + g (1 - e^(-(t - t_step - Td)/T))` (for `t > t_step + Td`,
///    `y0` before) over every sample from the step on refines
///    `(y0, g, Td, T)`, so noise on the few samples near the two levels
///    does not bias the result; `k = g / step`.
/// 4. The fit's RMS error and R^2 are returned; R^2 below
///    [`POOR_FIT_R2`] means the log is not an FOPDT step response.
///
/// Errors as [`identify_step`], `InputLength` for an input
/// of the wrong length, `ZeroStep("u")` for an input that does not step,
/// and `NonFinite("at")` / `ZeroStep("step")` for a bad step.
pub fn identify(t: &[f64], y: &[f64], excitation: Excitation<'_>) -> Result<StepFit, IdentError> {
    identify_with(t, y, excitation, &IdentOptions::default())
}

/// [`identify`] with what is known of the log ([`IdentOptions`]). With
/// [`IdentOptions::edge_count_dt`], the dead time of the least-squares and
/// the two-point fits is shortened by the lag of edge counting
/// ([`edge_count_lag`] at the fitted `T`; the crossing times stay those
/// of the log) and the nominal model follows from the corrected FOPDT.
/// Without options the result is [`identify`]'s. In both, the
/// [`IdentNotes`] say whether the log is quantised ([`quantum`]) and,
/// for an input that steps from a non-zero offset, whether the gain
/// depends on the step size ([`GAIN_SPREAD`]). Errors as [`identify`],
/// and `NonFinite("edge_count_dt")` / `NotPositive("edge_count_dt")` for a
/// period that is not finite and positive.
pub fn identify_with(
    t: &[f64],
    y: &[f64],
    excitation: Excitation<'_>,
    options: &IdentOptions,
) -> Result<StepFit, IdentError> {
    if let Some(p) = options.edge_count_dt {
        if !p.is_finite() {
            return Err(IdentError::NonFinite("edge_count_dt"));
        }
        if p <= 0.0 {
            return Err(IdentError::NotPositive("edge_count_dt"));
        }
    }
    check_log_lengths(t, y)?;
    check_log_values(t, y)?;
    let n = t.len();
    // the first sample of the idle part before the fitted step
    let mut idle_from = 0;
    let mut steps = 1;
    let (size, at, u0) = match excitation {
        Excitation::Step { size, at } => {
            if !size.is_finite() {
                return Err(IdentError::NonFinite("step"));
            }
            if size == 0.0 {
                return Err(IdentError::ZeroStep("step"));
            }
            if !at.is_finite() {
                return Err(IdentError::NonFinite("t_step"));
            }
            (size, at, None)
        }
        Excitation::Input(u) => {
            if u.len() != n {
                return Err(IdentError::InputLength { t: n, u: u.len() });
            }
            if u.iter().any(|v| !v.is_finite()) {
                return Err(IdentError::NonFinite("u"));
            }
            let tail = ((n as f64 * TAIL_FRACTION).ceil() as usize).clamp(1, n);
            let u_end = u[n - tail..].iter().sum::<f64>() / tail as f64;
            match staircase(u) {
                Some(stairs) if stairs.len() >= 2 => {
                    // the last step, from the settled end of the level before
                    let (prev, last) = (stairs[stairs.len() - 2], stairs[stairs.len() - 1]);
                    idle_from = prev + (last - prev) * 4 / 5;
                    steps = stairs.len();
                    let du = u_end - u[last - 1];
                    if du == 0.0 {
                        return Err(IdentError::ZeroStep("u"));
                    }
                    (du, t[last], Some(u[last - 1]))
                }
                _ => {
                    let du = u_end - u[0];
                    if du == 0.0 {
                        return Err(IdentError::ZeroStep("u"));
                    }
                    let i = u
                        .iter()
                        .position(|&v| (v - u[0]).abs() >= 0.5 * du.abs())
                        .ok_or(IdentError::ZeroStep("u"))?;
                    (du, t[i], Some(u[0]))
                }
            }
        }
    };
    // from the step on
    let i0 = t.partition_point(|&x| x < at);
    if n - i0 < 8 {
        return Err(IdentError::StepTooLate { at, left: n - i0 });
    }
    let y0_idle = if i0 > idle_from {
        y[idle_from..i0].iter().sum::<f64>() / (i0 - idle_from) as f64
    } else {
        y[0]
    };
    let (ts, ys) = (&t[i0..], &y[i0..]);
    let m = ts.len();
    let tail = ((m as f64 * TAIL_FRACTION).ceil() as usize).clamp(1, m);
    let y_final = ys[m - tail..].iter().sum::<f64>() / tail as f64;
    let dy = y_final - y0_idle;
    if dy == 0.0 || !dy.is_finite() {
        return Err(IdentError::NoResponse);
    }
    let rising = dy > 0.0;
    let t28 = crossing(ts, ys, y0_idle + LEVEL_28 * dy, rising)
        .ok_or(IdentError::LevelNotReached("t28"))?;
    let t63 = crossing(ts, ys, y0_idle + LEVEL_63 * dy, rising)
        .ok_or(IdentError::LevelNotReached("t63"))?;
    let tau0 = 1.5 * (t63 - t28);
    // a noisy log can put the crossings close: keep the start usable
    let span = ts[m - 1] - at;
    let tau0 = if tau0 > 0.0 { tau0 } else { 0.1 * span };
    let td0 = (t63 - tau0 - at).max(0.0);
    let two_point = Fopdt::new(dy / size / RPM_PER_UNIT, td0.max(f64::MIN_POSITIVE), tau0)?;
    let mut p = [y0_idle, dy, td0, tau0];
    let rel: Vec<f64> = ts.iter().map(|&x| x - at).collect();
    let (p, sse) = levenberg_marquardt(&rel, ys, &mut p, span);
    let [y0, g, td, tau] = p;
    let mean = ys.iter().sum::<f64>() / m as f64;
    let sst: f64 = ys.iter().map(|v| (v - mean) * (v - mean)).sum();
    let quality = FitQuality {
        rms: (sse / m as f64).sqrt(),
        r2: if sst > 0.0 { 1.0 - sse / sst } else { f64::NAN },
        samples: m,
    };
    let k = g / size / RPM_PER_UNIT;
    let edge_lag = options
        .edge_count_dt
        .map_or(0.0, |p| edge_count_lag(p, tau));
    let fopdt = Fopdt::new(k, td - edge_lag, tau)?;
    let two_point = if edge_lag > 0.0 {
        Fopdt::new(
            two_point.k,
            (two_point.td - edge_lag).max(f64::MIN_POSITIVE),
            two_point.t,
        )?
    } else {
        two_point
    };
    let model = NominalModel::from_fopdt(&fopdt)?;
    // the plant's gain at the input's offset against the step's
    let offset_gain = u0.filter(|&u| u != 0.0).and_then(|u| {
        let k0 = y0 / u / RPM_PER_UNIT;
        ((k0 - k).abs() > GAIN_SPREAD * k.abs()).then_some(k0)
    });
    let notes = IdentNotes {
        quantised: quantum(ys, dy),
        offset_gain,
        edge_lag,
        steps,
    };
    Ok(StepFit {
        fopdt,
        model,
        two_point,
        t_step: at,
        step: size,
        y0,
        t28,
        t63,
        y_final,
        quality,
        notes,
    })
}

/// The FOPDT step response and its partial derivatives at `x` (time from
/// the step) for `p = [y0, g, td, tau]`.
fn fopdt_eval(x: f64, p: &[f64; 4]) -> (f64, [f64; 4]) {
    let [y0, g, td, tau] = *p;
    let a = x - td;
    if a <= 0.0 {
        return (y0, [1.0, 0.0, 0.0, 0.0]);
    }
    let e = (-a / tau).exp();
    (
        y0 + g * (1.0 - e),
        [1.0, 1.0 - e, -g * e / tau, -g * e * a / (tau * tau)],
    )
}

fn sse_of(x: &[f64], y: &[f64], p: &[f64; 4]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(&xi, &yi)| {
            let r = yi - fopdt_eval(xi, p).0;
            r * r
        })
        .sum()
}

/// Levenberg-Marquardt on `p = [y0, g, td, tau]` with `td` kept in
/// `[0, span)` and `tau` positive. Returns the parameters and the sum of
/// squared residuals. Never worse than the start.
fn levenberg_marquardt(x: &[f64], y: &[f64], p: &mut [f64; 4], span: f64) -> ([f64; 4], f64) {
    use nalgebra::{Matrix4, Vector4};
    let mut sse = sse_of(x, y, p);
    let mut mu = 1e-3;
    for _ in 0..200 {
        let mut jtj = Matrix4::<f64>::zeros();
        let mut jtr = Vector4::<f64>::zeros();
        for (&xi, &yi) in x.iter().zip(y) {
            let (f, j) = fopdt_eval(xi, p);
            let j = Vector4::from(j);
            jtj += j * j.transpose();
            jtr += j * (yi - f);
        }
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj;
            for k in 0..4 {
                a[(k, k)] += mu * jtj[(k, k)].max(1e-12);
            }
            let Some(step) = a.lu().solve(&jtr) else {
                mu *= 10.0;
                continue;
            };
            let mut q = *p;
            for k in 0..4 {
                q[k] += step[k];
            }
            q[2] = q[2].clamp(0.0, 0.5 * span);
            q[3] = q[3].max(1e-9 * span.max(1e-12));
            if !q.iter().all(|v| v.is_finite()) {
                mu *= 10.0;
                continue;
            }
            let s = sse_of(x, y, &q);
            if s < sse {
                let done = (sse - s) <= 1e-12 * sse;
                *p = q;
                sse = s;
                mu = (mu * 0.3).max(1e-12);
                improved = !done;
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (*p, sse)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fopdt_data(f: &Fopdt<f64>, du: f64, h: f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
        let n = (t_end / h) as usize + 1;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * h).collect();
        let y = t
            .iter()
            .map(|&t| {
                if t <= f.td {
                    0.0
                } else {
                    f.k * RPM_PER_UNIT * du * (1.0 - (-(t - f.td) / f.t).exp())
                }
            })
            .collect();
        (t, y)
    }

    #[test]
    fn exact_fopdt_within_one_percent() {
        for f in [
            Fopdt::paper(),
            Fopdt {
                k: 2.0,
                td: 0.05,
                t: 0.3,
            },
            Fopdt {
                k: 0.1,
                td: 0.2,
                t: 1.0,
            },
        ] {
            let (t, y) = fopdt_data(&f, 2.0, 1e-4, f.td + 12.0 * f.t);
            let id = identify_step(&t, &y, 2.0).expect("identifies");
            assert!((id.fopdt.k / f.k - 1.0).abs() < 0.01, "{id:?}");
            assert!((id.fopdt.td / f.td - 1.0).abs() < 0.01, "{id:?}");
            assert!((id.fopdt.t / f.t - 1.0).abs() < 0.01, "{id:?}");
        }
    }

    #[test]
    fn levels_are_exact() {
        assert!((LEVEL_28 - (1.0 - (-1.0f64 / 3.0).exp())).abs() < 1e-15);
        assert!((LEVEL_63 - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn negative_step_and_decreasing_response() {
        let f = Fopdt::paper();
        let (t, y) = fopdt_data(&f, 1.0, 1e-4, 2.0);
        let yneg: Vec<f64> = y.iter().map(|v| -v).collect();
        let id = identify_step(&t, &yneg, -1.0).expect("identifies");
        assert!((id.fopdt.k / f.k - 1.0).abs() < 0.01);
        assert!((id.fopdt.t / f.t - 1.0).abs() < 0.01);
    }

    #[test]
    fn typed_errors_name_the_input() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let y = vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 5.0, 5.0, 5.0, 5.0];
        assert_eq!(
            identify_step(&t[..9], &y, 1.0),
            Err(IdentError::LengthMismatch { t: 9, y: 10 })
        );
        assert_eq!(
            identify_step(&t[..4], &y[..4], 1.0),
            Err(IdentError::TooShort { len: 4 })
        );
        assert_eq!(
            identify_step(&t, &y, 0.0),
            Err(IdentError::ZeroStep("step"))
        );
        assert_eq!(
            identify_step(&t, &y, f64::NAN),
            Err(IdentError::NonFinite("step"))
        );
        let mut tb = t.clone();
        tb[3] = tb[2];
        assert_eq!(
            identify_step(&tb, &y, 1.0),
            Err(IdentError::NotMonotonic("t"))
        );
        let mut yb = y.clone();
        yb[2] = f64::INFINITY;
        assert_eq!(identify_step(&t, &yb, 1.0), Err(IdentError::NonFinite("y")));
        assert_eq!(
            identify_step(&t, &[1.0; 10], 1.0),
            Err(IdentError::NoResponse)
        );
        let e = identify_step(&t, &y, 1.0);
        assert!(e.is_ok(), "{e:?}");
    }

    /// An FOPDT step log with an idle part, noise from a fixed seed.
    fn raw_log(
        f: &Fopdt<f64>,
        du: f64,
        h: f64,
        idle: f64,
        t_end: f64,
        noise: f64,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut rng = crate::rng::Rng::new(7);
        let n = (t_end / h) as usize + 1;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * h).collect();
        let u: Vec<f64> = t
            .iter()
            .map(|&x| if x >= idle { du } else { 0.0 })
            .collect();
        let y = t
            .iter()
            .map(|&x| {
                let a = x - idle - f.td;
                let clean = if a <= 0.0 {
                    0.0
                } else {
                    f.k * RPM_PER_UNIT * du * (1.0 - (-a / f.t).exp())
                };
                clean + noise * rng.gaussian()
            })
            .collect();
        (t, y, u)
    }

    #[test]
    fn raw_log_with_idle_part_and_noise_within_two_percent() {
        let f = Fopdt {
            k: 0.125,
            td: 0.004,
            t: 0.06,
        };
        let (t, y, u) = raw_log(&f, 24.0, 1e-3, 0.020, 0.6, 5.0);
        // the old method takes the idle part for dead time
        let old = identify_step(&t, &y, 24.0).expect("identifies");
        assert!(old.fopdt.td > 0.015, "{old:?}");
        for exc in [
            Excitation::Input(&u),
            Excitation::Step {
                size: 24.0,
                at: 0.020,
            },
        ] {
            let id = identify(&t, &y, exc).expect("identifies");
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            assert!((id.t_step - 0.020).abs() < 1e-12, "{id:?}");
            assert!(rel(id.fopdt.k, f.k) < 0.02, "{id:?}");
            assert!(rel(id.fopdt.td, f.td) < 0.05, "{id:?}");
            assert!(rel(id.fopdt.t, f.t) < 0.02, "{id:?}");
            assert!((id.quality.rms - 5.0).abs() < 1.0, "{id:?}");
            assert!(id.quality.r2 > 0.999, "{id:?}");
        }
    }

    #[test]
    fn exact_log_is_recovered_to_high_precision() {
        let f = Fopdt::paper();
        let (t, y, u) = raw_log(&f, 6.0, 1e-4, 0.05, 1.5, 0.0);
        let id = identify(&t, &y, Excitation::Input(&u)).expect("identifies");
        assert!((id.fopdt.k / f.k - 1.0).abs() < 1e-6, "{id:?}");
        assert!((id.fopdt.td / f.td - 1.0).abs() < 1e-4, "{id:?}");
        assert!((id.fopdt.t / f.t - 1.0).abs() < 1e-6, "{id:?}");
        assert!(
            id.quality.rms < 1e-3 && id.quality.r2 > 1.0 - 1e-9,
            "{id:?}"
        );
    }

    #[test]
    fn a_second_order_underdamped_log_is_a_poor_fit() {
        // y = 1 - e^(-zw t)(cos + ...) with zeta = 0.2: not an FOPDT
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * 1e-3).collect();
        let (z, w) = (0.2f64, 30.0f64);
        let wd = w * (1.0 - z * z).sqrt();
        let y: Vec<f64> = t
            .iter()
            .map(|&x| {
                1000.0 * (1.0 - (-z * w * x).exp() * ((wd * x).cos() + z * w / wd * (wd * x).sin()))
            })
            .collect();
        let id = identify(&t, &y, Excitation::Step { size: 1.0, at: 0.0 }).expect("fits");
        assert!(id.quality.r2 < POOR_FIT_R2, "{id:?}");
    }

    #[test]
    fn identify_errors_name_the_input() {
        let t: Vec<f64> = (0..20).map(f64::from).collect();
        let y: Vec<f64> = t.iter().map(|x| 1.0 - (-x / 3.0).exp()).collect();
        let step = |size, at| Excitation::Step { size, at };
        for (excitation, err) in [
            (
                Excitation::Input(&[0.0; 3]),
                IdentError::InputLength { t: 20, u: 3 },
            ),
            (Excitation::Input(&[1.0; 20]), IdentError::ZeroStep("u")),
            (step(1.0, f64::NAN), IdentError::NonFinite("t_step")),
            (step(0.0, 0.0), IdentError::ZeroStep("step")),
            (
                step(1.0, 15.0),
                IdentError::StepTooLate { at: 15.0, left: 5 },
            ),
        ] {
            assert_eq!(identify(&t, &y, excitation), Err(err));
        }
    }

    /// The FOPDT response of `f` to `du` V at `idle` s, as edge counting
    /// over periods of `dt` measures it: at `t_k` the mean speed over
    /// `[t_k - dt, t_k]`, in closed form.
    fn edge_counted_log(f: &Fopdt<f64>, du: f64, dt: f64, idle: f64, t_end: f64) -> Vec<f64> {
        let g = f.k * RPM_PER_UNIT * du;
        // integral of the response from the step's effect on, up to time x
        let int = |x: f64| {
            let a = x - idle - f.td;
            if a <= 0.0 {
                0.0
            } else {
                g * (a - f.t * (1.0 - (-a / f.t).exp()))
            }
        };
        let n = (t_end / dt) as usize + 1;
        (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                (int(t) - int(t - dt)) / dt
            })
            .collect()
    }

    #[test]
    fn edge_count_lag_is_half_a_period_to_first_order() {
        let (dt, tau) = (1e-3, 0.1418);
        let lag = edge_count_lag(dt, tau);
        assert!(
            (lag - (dt / 2.0 + dt * dt / (24.0 * tau))).abs() < 1e-10,
            "{lag}"
        );
        // exact: the mean of e^(-s/T) over [t - dt, t] is c e^(-t/T)
        let c = tau * ((dt / tau).exp() - 1.0) / dt;
        assert!((lag - tau * c.ln()).abs() < 1e-13);
    }

    /// An exact FOPDT log measured by edge counting (no quantisation): the
    /// dead time comes out longer by the lag, and the correction recovers
    /// it; `k` and `T` do not move.
    #[test]
    fn the_lag_of_edge_counting_is_taken_off_the_dead_time() {
        let f = Fopdt::paper();
        let (dt, idle) = (1e-3, 0.05);
        let t: Vec<f64> = (0..=1550).map(|i| i as f64 * dt).collect();
        let y = edge_counted_log(&f, 6.0, dt, idle, 1.55);
        let u: Vec<f64> = t
            .iter()
            .map(|&x| if x >= idle { 6.0 } else { 0.0 })
            .collect();
        let plain = identify(&t, &y, Excitation::Input(&u)).expect("identifies");
        let lag = edge_count_lag(dt, f.t);
        assert!(
            (plain.fopdt.td - f.td - lag).abs() < 0.02 * f.td,
            "{plain:?}"
        );
        assert_eq!(plain.notes.edge_lag, 0.0);
        let id = identify_with(&t, &y, Excitation::Input(&u), &IdentOptions::edge_count(dt))
            .expect("identifies");
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(rel(id.fopdt.td, f.td) < 0.01, "{id:?}");
        assert!(
            rel(id.fopdt.k, f.k) < 1e-4 && rel(id.fopdt.t, f.t) < 1e-3,
            "{id:?}"
        );
        assert!((id.notes.edge_lag - edge_count_lag(dt, id.fopdt.t)).abs() < 1e-15);
        assert!(
            rel(plain.fopdt.td - id.fopdt.td, lag) < 1e-3,
            "{plain:?} {id:?}"
        );
        assert_eq!(id.notes.quantised, None);
        assert_eq!(
            identify_with(
                &t,
                &y,
                Excitation::Input(&u),
                &IdentOptions::edge_count(0.0)
            ),
            Err(IdentError::NotPositive("edge_count_dt"))
        );
    }

    /// The same log quantised to 29.3 rpm (2048 counts per revolution
    /// counted over 1 ms) is flagged with its spacing; the clean and the
    /// noisy logs are not.
    #[test]
    fn a_quantised_log_is_flagged() {
        let f = Fopdt::paper();
        let dt = 1e-3;
        let q = 60.0 / (2048.0 * dt);
        let clean = edge_counted_log(&f, 6.0, dt, 0.0, 1.5);
        let quantised: Vec<f64> = clean.iter().map(|v| (v / q).round() * q).collect();
        let t: Vec<f64> = (0..clean.len()).map(|i| i as f64 * dt).collect();
        let exc = Excitation::Step { size: 6.0, at: 0.0 };
        let id = identify(&t, &quantised, exc).expect("identifies");
        let (spacing, levels) = id.notes.quantised.expect("quantised");
        assert!((spacing - q).abs() < 1e-9, "{spacing}");
        // 4932 rpm in steps of 29.3 rpm
        assert!((150..=170).contains(&levels), "{levels}");
        assert_eq!(identify(&t, &clean, exc).unwrap().notes.quantised, None);
        let f2 = Fopdt {
            k: 0.125,
            td: 0.004,
            t: 0.06,
        };
        let (t, y, u) = raw_log(&f2, 24.0, 1e-3, 0.020, 0.6, 5.0);
        let id = identify(&t, &y, Excitation::Input(&u)).unwrap();
        assert_eq!(id.notes.quantised, None, "{id:?}");
        // a fine quantum (0.05 % of the step) is not flagged
        let fine: Vec<f64> = clean.iter().map(|v| (v / 2.5).round() * 2.5).collect();
        let t: Vec<f64> = (0..clean.len()).map(|i| i as f64 * dt).collect();
        assert_eq!(identify(&t, &fine, exc).unwrap().notes.quantised, None);
    }

    /// A staircase 0 -> 3 V -> 6 V (each level held until the speed
    /// settles) on a plant with a dead zone of 0.5 V: the last step is
    /// fitted, `k` exactly, and the gain at 3 V, `k (3 - 0.5) / 3`, is
    /// flagged; without the dead zone nothing is. The staircase reader
    /// refuses ramps, noise and too many steps.
    #[test]
    fn a_staircase_fits_its_last_step_and_flags_friction() {
        let f = Fopdt::<f64>::paper();
        let h = 1e-4;
        let t: Vec<f64> = (0..30_000).map(|i| i as f64 * h).collect();
        let gain = f.k * RPM_PER_UNIT;
        // each level held ten time constants (the first one's transient
        // then leaves 5e-5 of the step in the second's fit)
        let (a1, a2) = (0.05, 1.5);
        let u: Vec<f64> = t
            .iter()
            .map(|&x| {
                if x >= a2 {
                    6.0
                } else if x >= a1 {
                    3.0
                } else {
                    0.0
                }
            })
            .collect();
        assert_eq!(staircase(&u), Some(vec![500, 15_000]));
        for (dead_zone, flagged) in [(0.5, true), (0.0, false)] {
            let response = |x: f64, at: f64| {
                let a = x - at - f.td;
                if a <= 0.0 {
                    0.0
                } else {
                    1.0 - (-a / f.t).exp()
                }
            };
            let y: Vec<f64> = t
                .iter()
                .map(|&x| gain * ((3.0 - dead_zone) * response(x, a1) + 3.0 * response(x, a2)))
                .collect();
            let id = identify(&t, &y, Excitation::Input(&u)).expect("identifies");
            assert_eq!(id.notes.steps, 2);
            assert_eq!(id.t_step, a2);
            assert_eq!(id.step, 3.0);
            assert!((id.fopdt.k / f.k - 1.0).abs() < 1e-4, "{id:?}");
            assert!((id.fopdt.td / f.td - 1.0).abs() < 1e-3, "{id:?}");
            match id.notes.offset_gain {
                Some(k0) => {
                    assert!(flagged);
                    assert!((k0 / f.k - 2.5 / 3.0).abs() < 1e-4, "{k0}");
                }
                None => assert!(!flagged, "{id:?}"),
            }
        }
        // not staircases
        let ramp: Vec<f64> = (0..100).map(|i| i as f64).collect();
        assert_eq!(staircase(&ramp), None);
        let many: Vec<f64> = (0..200).map(|i| (i / 10) as f64).collect();
        assert_eq!(staircase(&many), None);
        let short = [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        assert_eq!(staircase(&short), None);
        assert_eq!(staircase(&[2.0; 20]), None);
    }

    /// A plant with a dead zone (friction: `y = k (u - 0.5 V)` at steady
    /// state) stepped from 2 V to 6 V: its gain at the offset, `y0 / u0 =
    /// 0.75 k`, is not the step's; without the dead zone they agree.
    #[test]
    fn a_gain_that_depends_on_the_step_size_is_flagged() {
        let f = Fopdt::<f64>::paper();
        let h = 1e-4;
        let t: Vec<f64> = (0..15_000).map(|i| i as f64 * h).collect();
        for (dead_zone, flagged) in [(0.5, true), (0.0, false)] {
            let gain = f.k * RPM_PER_UNIT;
            let (u0, u1, at) = (2.0, 6.0, 0.05);
            let u: Vec<f64> = t.iter().map(|&x| if x >= at { u1 } else { u0 }).collect();
            let y: Vec<f64> = t
                .iter()
                .map(|&x| {
                    let a = x - at - f.td;
                    let base = gain * (u0 - dead_zone);
                    if a <= 0.0 {
                        base
                    } else {
                        base + gain * (u1 - u0) * (1.0 - (-a / f.t).exp())
                    }
                })
                .collect();
            let id = identify(&t, &y, Excitation::Input(&u)).expect("identifies");
            assert!((id.fopdt.k / f.k - 1.0).abs() < 1e-6, "{id:?}");
            match id.notes.offset_gain {
                Some(k0) => {
                    assert!(flagged);
                    assert!((k0 / f.k - 0.75).abs() < 1e-6, "{k0}");
                }
                None => assert!(!flagged, "{id:?}"),
            }
        }
    }
}
