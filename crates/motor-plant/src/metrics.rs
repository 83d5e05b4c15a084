//! Performance metrics of a recorded response, on plain slices.
//!
//! Time `t` in s (strictly increasing), signals in any consistent unit
//! (rpm for speeds, V for the command). Integrals use the trapezoidal rule
//! on the samples, except [`control_energy`], which integrates the
//! zero-order-held command exactly. Every function checks its input and
//! returns a [`MetricError`] rather than NaN.

use core::fmt;

/// Why a metric could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum MetricError {
    /// The named input is empty (or too short: at least 2 samples).
    Empty(&'static str),
    /// Two inputs differ in length.
    LengthMismatch {
        /// First input.
        a: &'static str,
        /// Second input.
        b: &'static str,
    },
    /// The named input or parameter is NaN or infinite.
    NonFinite(&'static str),
    /// `t` is not strictly increasing.
    NotMonotonic(&'static str),
    /// The named parameter is out of its range (for example a zero step
    /// size or a non-positive band).
    BadParameter(&'static str),
    /// The signal never reaches the level the metric needs (for example
    /// the 90 % level of a rise time, or a band it ends outside of).
    NotReached(&'static str),
    /// `t` is not uniformly sampled (to [`UNIFORM_RTOL`]), as a DFT needs.
    NotUniform(&'static str),
}

impl fmt::Display for MetricError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MetricError::Empty(p) => write!(f, "`{p}` needs at least 2 samples"),
            MetricError::LengthMismatch { a, b } => write!(f, "`{a}` and `{b}` differ in length"),
            MetricError::NonFinite(p) => write!(f, "`{p}` must be finite"),
            MetricError::NotMonotonic(p) => write!(f, "`{p}` must be strictly increasing"),
            MetricError::BadParameter(p) => write!(f, "parameter `{p}` is out of range"),
            MetricError::NotReached(what) => write!(f, "the signal never reaches {what}"),
            MetricError::NotUniform(p) => write!(f, "`{p}` must be uniformly sampled"),
        }
    }
}

impl std::error::Error for MetricError {}

type Result<T> = core::result::Result<T, MetricError>;

fn check_signal(name: &'static str, x: &[f64]) -> Result<()> {
    if x.len() < 2 {
        return Err(MetricError::Empty(name));
    }
    // A full pass without an early exit: the compiler vectorises it, where
    // a short-circuiting `any` runs element by element (a run's metrics
    // check every signal once per metric).
    if !x.iter().fold(true, |ok, v| ok & v.is_finite()) {
        return Err(MetricError::NonFinite(name));
    }
    Ok(())
}

fn check_pair(t: &[f64], name: &'static str, y: &[f64]) -> Result<()> {
    check_signal("t", t)?;
    check_signal(name, y)?;
    if t.len() != y.len() {
        return Err(MetricError::LengthMismatch { a: "t", b: name });
    }
    // `!(b > a)`, so that a NaN counts as out of order (the finiteness
    // check above already excludes it); folded like `check_signal`.
    if !t.windows(2).fold(true, |ok, w| ok & (w[1] > w[0])) {
        return Err(MetricError::NotMonotonic("t"));
    }
    Ok(())
}

fn finite(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(MetricError::NonFinite(name))
    }
}

/// First time (interpolated) at which `y` reaches `level` going in the
/// direction `up`, from index `from`.
fn first_crossing(t: &[f64], y: &[f64], level: f64, up: bool, from: usize) -> Option<f64> {
    let reached = |v: f64| if up { v >= level } else { v <= level };
    if from < y.len() && reached(y[from]) {
        return Some(t[from]);
    }
    for i in from + 1..y.len() {
        if reached(y[i]) {
            let (y0, y1) = (y[i - 1], y[i]);
            let a = if y1 != y0 {
                (level - y0) / (y1 - y0)
            } else {
                1.0
            };
            return Some(t[i - 1] + a * (t[i] - t[i - 1]));
        }
    }
    None
}

/// Rise time (s) from 10 % to 90 % of the step from `initial` to `final_value`:
/// `t90 - t10`, first crossings interpolated linearly. For a first-order
/// step response `1 - e^(-t/T)` it is `T ln 9`.
pub fn rise_time(t: &[f64], y: &[f64], initial: f64, final_value: f64) -> Result<f64> {
    check_pair(t, "y", y)?;
    rise_time_checked(t, y, initial, final_value)
}

fn rise_time_checked(t: &[f64], y: &[f64], initial: f64, final_value: f64) -> Result<f64> {
    let y0 = finite("initial", initial)?;
    let y1 = finite("final_value", final_value)?;
    let dy = y1 - y0;
    if dy == 0.0 {
        return Err(MetricError::BadParameter("final_value"));
    }
    let up = dy > 0.0;
    let t10 = first_crossing(t, y, y0 + 0.1 * dy, up, 0).ok_or(MetricError::NotReached("10 %"))?;
    let t90 = first_crossing(t, y, y0 + 0.9 * dy, up, 0).ok_or(MetricError::NotReached("90 %"))?;
    Ok(t90 - t10)
}

/// Settling time (s, measured from `t[0]`): the time after which `y` stays
/// within `band * |final_value - initial|` of `final_value` (e.g. `band =
/// 0.02` for the 2 % band), the exit from the band interpolated linearly.
/// For `1 - e^(-t/T)` and the 2 % band it is `T ln 50`. Error
/// [`MetricError::NotReached`] if the last sample lies outside the band.
pub fn settling_time(
    t: &[f64],
    y: &[f64],
    initial: f64,
    final_value: f64,
    band: f64,
) -> Result<f64> {
    check_pair(t, "y", y)?;
    settling_time_checked(t, y, initial, final_value, band)
}

fn settling_time_checked(
    t: &[f64],
    y: &[f64],
    initial: f64,
    final_value: f64,
    band: f64,
) -> Result<f64> {
    let y0 = finite("initial", initial)?;
    let y1 = finite("final_value", final_value)?;
    let band = finite("band", band)?;
    if band <= 0.0 {
        return Err(MetricError::BadParameter("band"));
    }
    let dy = (y1 - y0).abs();
    if dy == 0.0 {
        return Err(MetricError::BadParameter("final_value"));
    }
    let tol = band * dy;
    let dev = |i: usize| (y[i] - y1).abs();
    let n = y.len();
    if dev(n - 1) > tol {
        return Err(MetricError::NotReached("the settling band"));
    }
    match (0..n).rev().find(|&i| dev(i) > tol) {
        None => Ok(0.0),
        Some(i) => {
            // Interpolate the instant the deviation falls to tol between i, i+1.
            let (d0, d1) = (dev(i), dev(i + 1));
            let a = if d0 != d1 {
                (d0 - tol) / (d0 - d1)
            } else {
                1.0
            };
            Ok(t[i] + a * (t[i + 1] - t[i]) - t[0])
        }
    }
}

/// Overshoot, %: `100 (peak - final_value) / (final_value - initial)`, with
/// the peak taken in the direction of the step; 0 when `y` never passes
/// `final_value`. For a second-order system of damping ratio `z < 1` it is
/// `100 exp(-z pi / sqrt(1 - z^2))`.
pub fn overshoot_percent(y: &[f64], initial: f64, final_value: f64) -> Result<f64> {
    check_signal("y", y)?;
    overshoot_checked(y, initial, final_value)
}

fn overshoot_checked(y: &[f64], initial: f64, final_value: f64) -> Result<f64> {
    let y0 = finite("initial", initial)?;
    let y1 = finite("final_value", final_value)?;
    let dy = y1 - y0;
    if dy == 0.0 {
        return Err(MetricError::BadParameter("final_value"));
    }
    let peak = if dy > 0.0 {
        y.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
    } else {
        y.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    Ok((100.0 * (peak - y1) / dy).max(0.0))
}

/// Steady-state error: the mean of `r - y` over the samples with
/// `t >= t.last() - window` (window in s, positive), in the unit of `y`.
pub fn steady_state_error(t: &[f64], r: &[f64], y: &[f64], window: f64) -> Result<f64> {
    check_pair(t, "y", y)?;
    check_pair(t, "r", r)?;
    steady_state_error_checked(t, r, y, window)
}

fn steady_state_error_checked(t: &[f64], r: &[f64], y: &[f64], window: f64) -> Result<f64> {
    let window = finite("window", window)?;
    if window <= 0.0 {
        return Err(MetricError::BadParameter("window"));
    }
    let t_from = t[t.len() - 1] - window;
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..t.len() {
        if t[i] >= t_from {
            sum += r[i] - y[i];
            n += 1;
        }
    }
    Ok(sum / n as f64)
}

/// Response to a disturbance applied at `t_dist` (s) while `y` should stay
/// at `reference`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recovery {
    /// Largest `|y - reference|` at or after `t_dist`, unit of `y`.
    pub peak_deviation: f64,
    /// Time (s) of that peak.
    pub t_peak: f64,
    /// Time (s) from `t_dist` after which `|y - reference| <= band` for
    /// good (0 if it never leaves the band).
    pub recovery_time: f64,
}

/// Peak deviation and recovery time after a disturbance at `t_dist`;
/// `band` is absolute, in the unit of `y`. For `y = A e^(-(t - t_d)/T)`
/// the peak is `A` and the recovery time `T ln(A / band)`.
pub fn disturbance_recovery(
    t: &[f64],
    y: &[f64],
    reference: f64,
    t_dist: f64,
    band: f64,
) -> Result<Recovery> {
    check_pair(t, "y", y)?;
    let reference = finite("reference", reference)?;
    let t_dist = finite("t_dist", t_dist)?;
    let band = finite("band", band)?;
    if band <= 0.0 {
        return Err(MetricError::BadParameter("band"));
    }
    let start = t
        .iter()
        .position(|&x| x >= t_dist)
        .ok_or(MetricError::BadParameter("t_dist"))?;
    let dev = |i: usize| (y[i] - reference).abs();
    let (mut peak, mut i_peak) = (0.0, start);
    for i in start..y.len() {
        if dev(i) > peak {
            peak = dev(i);
            i_peak = i;
        }
    }
    let n = y.len();
    if dev(n - 1) > band {
        return Err(MetricError::NotReached("the recovery band"));
    }
    let recovery_time = match (start..n).rev().find(|&i| dev(i) > band) {
        None => 0.0,
        Some(i) => {
            let (d0, d1) = (dev(i), dev(i + 1));
            let a = if d0 != d1 {
                (d0 - band) / (d0 - d1)
            } else {
                1.0
            };
            t[i] + a * (t[i + 1] - t[i]) - t_dist
        }
    };
    Ok(Recovery {
        peak_deviation: peak,
        t_peak: t[i_peak],
        recovery_time,
    })
}

fn trapezoid(t: &[f64], f: impl Fn(usize) -> f64) -> f64 {
    (1..t.len())
        .map(|i| 0.5 * (f(i - 1) + f(i)) * (t[i] - t[i - 1]))
        .sum()
}

/// Integral of the absolute error, `IAE = int |e| dt` (unit of `e` times s).
/// For `e = e^(-t/T)` on `[0, inf)` it is `T`.
pub fn iae(t: &[f64], e: &[f64]) -> Result<f64> {
    check_pair(t, "e", e)?;
    iae_checked(t, e)
}

fn iae_checked(t: &[f64], e: &[f64]) -> Result<f64> {
    Ok(trapezoid(t, |i| e[i].abs()))
}

/// Integral of the squared error, `ISE = int e^2 dt`. For `e^(-t/T)` it is
/// `T/2`.
pub fn ise(t: &[f64], e: &[f64]) -> Result<f64> {
    check_pair(t, "e", e)?;
    ise_checked(t, e)
}

fn ise_checked(t: &[f64], e: &[f64]) -> Result<f64> {
    Ok(trapezoid(t, |i| e[i] * e[i]))
}

/// Integral of time-weighted absolute error, `ITAE = int (t - t0) |e| dt`
/// with `t0 = t[0]`. For `e^(-t/T)` it is `T^2`.
pub fn itae(t: &[f64], e: &[f64]) -> Result<f64> {
    check_pair(t, "e", e)?;
    itae_checked(t, e)
}

fn itae_checked(t: &[f64], e: &[f64]) -> Result<f64> {
    Ok(trapezoid(t, |i| (t[i] - t[0]) * e[i].abs()))
}

/// Total variation of the command, `TV = sum |u[k+1] - u[k]|` (V): a
/// measure of chattering. For `u` alternating between `+a` and `-a` over
/// `n` samples it is `2 a (n - 1)`.
pub fn total_variation(u: &[f64]) -> Result<f64> {
    check_signal("u", u)?;
    total_variation_checked(u)
}

fn total_variation_checked(u: &[f64]) -> Result<f64> {
    Ok(u.windows(2).map(|w| (w[1] - w[0]).abs()).sum())
}

/// Control energy `int u^2 dt` (V^2 s) of the zero-order-held command:
/// `sum u[k]^2 (t[k+1] - t[k])` (the last sample holds for no time). For a
/// constant `c` over `[t0, t1]` it is `c^2 (t1 - t0)`.
pub fn control_energy(t: &[f64], u: &[f64]) -> Result<f64> {
    check_pair(t, "u", u)?;
    control_energy_checked(t, u)
}

fn control_energy_checked(t: &[f64], u: &[f64]) -> Result<f64> {
    Ok((1..t.len())
        .map(|i| u[i - 1] * u[i - 1] * (t[i] - t[i - 1]))
        .sum())
}

/// Reaching time (s, from `t[0]`): the first sample time from which
/// `|s| <= eps` holds until the end. [`MetricError::NotReached`] if the last
/// sample has `|s| > eps`.
pub fn reaching_time(t: &[f64], s: &[f64], eps: f64) -> Result<f64> {
    check_pair(t, "s", s)?;
    reaching_time_checked(t, s, eps)
}

fn reaching_time_checked(t: &[f64], s: &[f64], eps: f64) -> Result<f64> {
    let eps = finite("eps", eps)?;
    if eps < 0.0 {
        return Err(MetricError::BadParameter("eps"));
    }
    let n = s.len();
    if s[n - 1].abs() > eps {
        return Err(MetricError::NotReached("|s| <= eps"));
    }
    let first = match (0..n).rev().find(|&i| s[i].abs() > eps) {
        None => 0,
        Some(i) => i + 1,
    };
    Ok(t[first] - t[0])
}

/// The signals of one recorded step response, for [`StepMetrics::compute`].
#[derive(Debug, Clone, Copy)]
pub struct StepResponse<'a> {
    /// Time, s (strictly increasing).
    pub t: &'a [f64],
    /// Reference.
    pub r: &'a [f64],
    /// Output (the true speed of a run), in the unit of `r`.
    pub y: &'a [f64],
    /// Command, V.
    pub u: &'a [f64],
    /// Command after the actuator limit, V.
    pub u_applied: &'a [f64],
    /// Sliding variable.
    pub s: &'a [f64],
}

impl StepResponse<'_> {
    /// The samples `range` of every signal (panics, as slicing does, if
    /// the range exceeds a signal).
    pub fn samples(&self, range: core::ops::Range<usize>) -> Self {
        Self {
            t: &self.t[range.clone()],
            r: &self.r[range.clone()],
            y: &self.y[range.clone()],
            u: &self.u[range.clone()],
            u_applied: &self.u_applied[range.clone()],
            s: &self.s[range],
        }
    }
}

/// The metrics of a step response, all at once. Each field is exactly what
/// the function of the same name returns on these inputs, errors included
/// (with `e = r - y` for the integrals), bit for bit (tested): the
/// difference is that every input is checked once, not once per metric,
/// which halves the cost of a Monte Carlo run's metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    /// [`rise_time`]`(t, y, initial, final_value)`.
    pub rise_time: Result<f64>,
    /// [`settling_time`]`(t, y, initial, final_value, band)`.
    pub settling_time: Result<f64>,
    /// [`overshoot_percent`]`(y, initial, final_value)`.
    pub overshoot_percent: Result<f64>,
    /// [`steady_state_error`]`(t, r, y, window)`.
    pub steady_state_error: Result<f64>,
    /// [`iae`]`(t, r - y)`.
    pub iae: Result<f64>,
    /// [`ise`]`(t, r - y)`.
    pub ise: Result<f64>,
    /// [`itae`]`(t, r - y)`.
    pub itae: Result<f64>,
    /// [`total_variation`]`(u)`.
    pub total_variation: Result<f64>,
    /// [`control_energy`]`(t, u_applied)`.
    pub control_energy: Result<f64>,
    /// [`reaching_time`]`(t, s, reaching_eps)`.
    pub reaching_time: Result<f64>,
}

impl StepMetrics {
    /// Computes every field; `initial` and `final_value` as for
    /// [`rise_time`], `band` as for [`settling_time`], `window` (s) as for
    /// [`steady_state_error`], `reaching_eps` as for [`reaching_time`].
    pub fn compute(
        x: &StepResponse<'_>,
        initial: f64,
        final_value: f64,
        band: f64,
        window: f64,
        reaching_eps: f64,
    ) -> Self {
        let t = x.t;
        // The checks of `check_pair`, each done once and combined in its
        // order: `t`, the signal, the lengths, `t` increasing.
        let t_ok = check_signal("t", t);
        let t_mono = if t.windows(2).fold(true, |ok, w| ok & (w[1] > w[0])) {
            Ok(())
        } else {
            Err(MetricError::NotMonotonic("t"))
        };
        let pair = |name: &'static str, sig: Result<()>, v: &[f64]| -> Result<()> {
            t_ok?;
            sig?;
            if t.len() != v.len() {
                return Err(MetricError::LengthMismatch { a: "t", b: name });
            }
            t_mono
        };
        let e: Vec<f64> = x.r.iter().zip(x.y).map(|(r, y)| r - y).collect();
        let y_sig = check_signal("y", x.y);
        let y_pair = pair("y", y_sig, x.y);
        let r_pair = pair("r", check_signal("r", x.r), x.r);
        let e_pair = pair("e", check_signal("e", &e), &e);
        let u_sig = check_signal("u", x.u);
        let ua_pair = pair("u", check_signal("u", x.u_applied), x.u_applied);
        let s_pair = pair("s", check_signal("s", x.s), x.s);
        StepMetrics {
            rise_time: y_pair.and_then(|()| rise_time_checked(t, x.y, initial, final_value)),
            settling_time: y_pair
                .and_then(|()| settling_time_checked(t, x.y, initial, final_value, band)),
            overshoot_percent: y_sig.and_then(|()| overshoot_checked(x.y, initial, final_value)),
            steady_state_error: y_pair
                .and(r_pair)
                .and_then(|()| steady_state_error_checked(t, x.r, x.y, window)),
            iae: e_pair.and_then(|()| iae_checked(t, &e)),
            ise: e_pair.and_then(|()| ise_checked(t, &e)),
            itae: e_pair.and_then(|()| itae_checked(t, &e)),
            total_variation: u_sig.and_then(|()| total_variation_checked(x.u)),
            control_energy: ua_pair.and_then(|()| control_energy_checked(t, x.u_applied)),
            reaching_time: s_pair.and_then(|()| reaching_time_checked(t, x.s, reaching_eps)),
        }
    }
}

// Chattering: the command's variation, spectrum and spread over the
// steady window of a run.

/// Default fraction of a run taken as its steady window by
/// [`ChatteringMetrics::compute`]: the last 40 % (see [`steady_window`]).
pub const DEFAULT_WINDOW_FRACTION: f64 = 0.4;

/// Default cutoff (Hz) of [`rms_above`] in [`ChatteringMetrics::compute`]:
/// 50 Hz, twice the closed-loop bandwidth of the designed loop
/// (`omega_s = 160 rad/s`, about 25 Hz), so that the command's content above
/// it is chattering, not tracking.
pub const DEFAULT_CUTOFF_HZ: f64 = 50.0;

/// Relative tolerance of the uniform-sampling check of the spectral metrics
/// ([`rms_above`], [`dominant_frequency`]): every step `t[k+1] - t[k]` must
/// lie within `UNIFORM_RTOL` times the mean step `(t_end - t_0) / (n - 1)` of
/// it, else [`MetricError::NotUniform`]. A grid `t[k] = k dt`, or one summed
/// step by step, passes by many orders of magnitude; a missing sample fails.
pub const UNIFORM_RTOL: f64 = 1e-6;

/// A power of two `s` with `max |x| * s` in `[1, 2)` (clamped at the ends of
/// the `f64` range), and `1 / s`. Scaling by it is exact and commutes with the
/// rounding of `+ - * / sqrt`, so a metric computed on `s x` and multiplied by
/// `1 / s` is the unscaled one bit for bit, without overflowing its sums of
/// squares or its DFT for `|x|` up to `f64::MAX`.
fn pow2_scale(x: &[f64]) -> (f64, f64) {
    let m = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let e = (((m.to_bits() >> 52) & 0x7ff) as i32 - 1023).clamp(-1022, 1022);
    let s = f64::from_bits(((1023 - e) as u64) << 52);
    let inv = f64::from_bits(((1023 + e) as u64) << 52);
    (s, inv)
}

/// The uniform step of `t` (already checked by `check_pair`).
fn uniform_step(t: &[f64]) -> Result<f64> {
    let n = t.len();
    let h = (t[n - 1] - t[0]) / (n - 1) as f64;
    let tol = UNIFORM_RTOL * h;
    // Folded like `check_signal`; a NaN step counts as non-uniform.
    if !t
        .windows(2)
        .fold(true, |ok, w| ok & ((w[1] - w[0] - h).abs() <= tol))
    {
        return Err(MetricError::NotUniform("t"));
    }
    Ok(h)
}

/// Chattering index (V/s for a command in V): the total variation of `u`
/// per second, `sum |u[k+1] - u[k]| / (t_end - t_0)` (the "chattering index"
/// of the OpenSMC benchmark); `t` need not be uniform. For
/// `c + A sin(2 pi f t)` over whole periods, sampled `N` times a period, it
/// is exactly `4 A f` when the peaks fall on samples (`N` a multiple of 4,
/// phase 0) and `4 A f cos(pi / N)` when they fall midway between samples
/// (`N` even): `4 A f` in the limit of fine sampling.
pub fn chattering_index(t: &[f64], u: &[f64]) -> Result<f64> {
    check_pair(t, "u", u)?;
    Ok(chattering_index_checked(t, u))
}

fn chattering_index_checked(t: &[f64], u: &[f64]) -> f64 {
    let (s, inv) = pow2_scale(u);
    let tv: f64 = u.windows(2).map(|w| (w[1] * s - w[0] * s).abs()).sum();
    tv / (t[t.len() - 1] - t[0]) * inv
}

/// The DFT of `u` with its mean removed, scaled by [`pow2_scale`].
struct Spectrum {
    bins: Vec<rustfft::num_complex::Complex<f64>>,
    inv_scale: f64,
}

fn spectrum(u: &[f64]) -> Spectrum {
    use rustfft::num_complex::Complex;
    let (s, inv_scale) = pow2_scale(u);
    let n = u.len();
    let mean = u.iter().map(|v| v * s).sum::<f64>() / n as f64;
    let mut bins: Vec<Complex<f64>> = u.iter().map(|v| Complex::new(v * s - mean, 0.0)).collect();
    rustfft::FftPlanner::new()
        .plan_fft_forward(n)
        .process(&mut bins);
    Spectrum { bins, inv_scale }
}

/// `cutoff_hz`, checked against the Nyquist frequency `1 / (2 h)`.
fn cutoff_checked(h: f64, cutoff_hz: f64) -> Result<f64> {
    let c = finite("cutoff_hz", cutoff_hz)?;
    if !(c >= 0.0 && c < 0.5 / h) {
        return Err(MetricError::BadParameter("cutoff_hz"));
    }
    Ok(c)
}

fn rms_above_spectrum(sp: &Spectrum, h: f64, cutoff: f64) -> f64 {
    let n = sp.bins.len();
    // Bin k is the frequency min(k, n - k) / (n h), Hz.
    let df = 1.0 / (n as f64 * h);
    let power = match (1..=n / 2).find(|&k| k as f64 * df > cutoff) {
        None => 0.0,
        Some(k) => sp.bins[k..=n - k].iter().map(|c| c.norm_sqr()).sum(),
    };
    // Parseval: mean of x^2 = sum |X_k|^2 / n^2.
    power.sqrt() / n as f64 * sp.inv_scale
}

/// RMS (V for a command in V) of the content of `u` strictly above
/// `cutoff_hz` (Hz, in `[0, Nyquist)`, Nyquist `= 1 / (2 dt)`; else
/// [`MetricError::BadParameter`]): the mean is removed, the DFT taken of the
/// whole window (`t` uniform, [`UNIFORM_RTOL`], else
/// [`MetricError::NotUniform`]; FFT by `rustfft`) and the power of the bins
/// above the cutoff summed, positive and negative frequencies, by Parseval:
/// `sqrt(sum |X_k|^2) / n`. No window function is applied: for
/// `c + A sin(2 pi f t)` over whole periods it is `A / sqrt(2)` with `f`
/// above the cutoff and 0 (to rounding) below it; over a non-integer number
/// of periods, leakage spreads the sine's power over all bins, so part of a
/// tone below the cutoff is counted above it (and the reverse). With
/// `cutoff_hz = 0` it is [`std_dev`] (Parseval, to rounding).
pub fn rms_above(t: &[f64], u: &[f64], cutoff_hz: f64) -> Result<f64> {
    check_pair(t, "u", u)?;
    let h = uniform_step(t)?;
    let cutoff = cutoff_checked(h, cutoff_hz)?;
    Ok(rms_above_spectrum(&spectrum(u), h, cutoff))
}

fn not_constant(u: &[f64]) -> Result<()> {
    if u.iter().fold(true, |same, &v| same & (v == u[0])) {
        return Err(MetricError::NotReached("a spectral peak: it is constant"));
    }
    Ok(())
}

fn dominant_frequency_spectrum(sp: &Spectrum, h: f64) -> Result<f64> {
    let n = sp.bins.len();
    let (mut k, mut peak) = (0, 0.0);
    for j in 1..=n / 2 {
        let p = sp.bins[j].norm_sqr();
        if p > peak {
            (k, peak) = (j, p);
        }
    }
    if k == 0 {
        return Err(MetricError::NotReached("a spectral peak: it is constant"));
    }
    // Jacobsen's three-bin interpolation on the complex bins k - 1, k, k + 1
    // with Candan's bias correction tan(pi/n)/(pi/n) (k + 1 taken modulo n:
    // past n / 2 it mirrors a lower bin, as the spectrum of a real signal is
    // symmetric), clamped to half a bin.
    let bin = |j: usize| sp.bins[j % n];
    let (a, b, c) = (bin(k - 1), bin(k), bin(k + 1));
    let den = b * 2.0 - a - c;
    let p = if den.norm_sqr() > 0.0 {
        let x = std::f64::consts::PI / n as f64;
        ((a - c) / den).re * (x.tan() / x)
    } else {
        0.0
    };
    // (`den` tiny but not zero could make `p` infinite, never NaN; guarded
    // all the same, as `clamp` keeps a NaN.)
    let p = if p.is_nan() { 0.0 } else { p.clamp(-0.5, 0.5) };
    Ok((k as f64 + p) / (n as f64 * h))
}

/// Dominant frequency (Hz) of `u`: the largest peak of its periodogram
/// `|X_k|^2` over the bins `1 ..= n / 2` (mean removed, no window function,
/// `t` uniform as for [`rms_above`]; bin width `1 / (n dt)`), refined
/// between bins by interpolating the complex DFT of the peak bin and its two
/// neighbours: Jacobsen's estimator, the offset (bins)
/// `Re((X[k-1] - X[k+1]) / (2 X[k] - X[k-1] - X[k+1]))`, times Candan's
/// correction factor `tan(pi/n) / (pi/n)` and clamped to half a bin. It is
/// the complex counterpart of parabolic interpolation, which on magnitudes
/// errs by up to a quarter of a bin without a window function; this errs by
/// under 0.001 bin for a sine of at least 10 periods (tested under 0.01), by
/// under 0.5 bin for 1 to 3 periods (the DC neighbour is removed). For a sine
/// of frequency `f` over whole periods it is `f` to rounding. Error
/// [`MetricError::NotReached`] when `u` is constant (no peak).
pub fn dominant_frequency(t: &[f64], u: &[f64]) -> Result<f64> {
    check_pair(t, "u", u)?;
    let h = uniform_step(t)?;
    not_constant(u)?;
    dominant_frequency_spectrum(&spectrum(u), h)
}

/// Population standard deviation (unit of `u`, V for a command):
/// `sqrt(sum (u - mean)^2 / n)`, in two passes. For `c + A sin(2 pi f t)`
/// over whole periods of at least 3 samples each it is `A / sqrt(2)`.
pub fn std_dev(u: &[f64]) -> Result<f64> {
    check_signal("u", u)?;
    Ok(std_dev_checked(u))
}

fn std_dev_checked(u: &[f64]) -> f64 {
    let (s, inv) = pow2_scale(u);
    let n = u.len() as f64;
    let mean = u.iter().map(|v| v * s).sum::<f64>() / n;
    let var = u
        .iter()
        .map(|v| {
            let d = v * s - mean;
            d * d
        })
        .sum::<f64>()
        / n;
    var.sqrt() * inv
}

/// Root mean square (unit of `x`): `sqrt(sum x^2 / n)`, e.g. of the sliding
/// variable `s` over the steady window. For `c + A sin(2 pi f t)` over whole
/// periods of at least 3 samples each it is `sqrt(c^2 + A^2 / 2)`.
pub fn rms(x: &[f64]) -> Result<f64> {
    check_signal("x", x)?;
    Ok(rms_checked(x))
}

fn rms_checked(x: &[f64]) -> f64 {
    let (s, inv) = pow2_scale(x);
    let ms = x.iter().map(|v| (v * s) * (v * s)).sum::<f64>() / x.len() as f64;
    ms.sqrt() * inv
}

/// The steady window of a run: the index range of the samples with
/// `t >= t_0 + (1 - fraction) (t_end - t_0)`, the last `fraction` of its
/// duration ([`DEFAULT_WINDOW_FRACTION`] = 0.4: the last 40 %, after the
/// transient of a step). For `t = 0, 1, ..., 10` and `fraction = 0.4` it is
/// `6..11`. `t` is checked as everywhere here; error
/// [`MetricError::BadParameter`] if `fraction` is not in `(0, 1]` or the
/// window holds fewer than 2 samples.
pub fn steady_window(t: &[f64], fraction: f64) -> Result<core::ops::Range<usize>> {
    check_signal("t", t)?;
    if !t.windows(2).fold(true, |ok, w| ok & (w[1] > w[0])) {
        return Err(MetricError::NotMonotonic("t"));
    }
    let fraction = finite("fraction", fraction)?;
    if !(fraction > 0.0 && fraction <= 1.0) {
        return Err(MetricError::BadParameter("fraction"));
    }
    let n = t.len();
    let t_from = t[0] + (1.0 - fraction) * (t[n - 1] - t[0]);
    let start = t.partition_point(|&x| x < t_from);
    if n - start < 2 {
        return Err(MetricError::BadParameter("fraction"));
    }
    Ok(start..n)
}

/// The chattering metrics of a run over its steady window `w =`
/// [`steady_window`]`(t, window_fraction)`, all at once. Each field is
/// exactly what the function it names returns on the window, errors
/// included, bit for bit (tested); where the window itself is an error
/// (from `t` or `window_fraction`), every field is that error, and where `u`
/// or `s` differs from `t` in length, the fields of that signal are
/// [`MetricError::LengthMismatch`]. The spectrum is computed once for
/// [`rms_above`] and [`dominant_frequency`], each input checked once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChatteringMetrics {
    /// [`chattering_index`]`(t[w], u[w])`, V/s.
    pub index: Result<f64>,
    /// [`rms_above`]`(t[w], u[w], cutoff_hz)`, V.
    pub rms_above: Result<f64>,
    /// [`dominant_frequency`]`(t[w], u[w])`, Hz.
    pub dominant_frequency: Result<f64>,
    /// [`std_dev`]`(u[w])`, V.
    pub std_u: Result<f64>,
    /// [`rms`]`(s[w])`, unit of `s`.
    pub rms_s: Result<f64>,
}

impl ChatteringMetrics {
    /// Computes every field from the time `t` (s), the command `u` (V) and
    /// the sliding variable `s`; `window_fraction` as for [`steady_window`]
    /// (default [`DEFAULT_WINDOW_FRACTION`]), `cutoff_hz` as for
    /// [`rms_above`] (default [`DEFAULT_CUTOFF_HZ`]).
    pub fn compute(t: &[f64], u: &[f64], s: &[f64], window_fraction: f64, cutoff_hz: f64) -> Self {
        let w = steady_window(t, window_fraction);
        let of = |name: &'static str, v: &[f64]| -> Result<core::ops::Range<usize>> {
            let w = w.clone()?;
            if v.len() != t.len() {
                return Err(MetricError::LengthMismatch { a: "t", b: name });
            }
            Ok(w)
        };
        let (wu, ws) = (of("u", u), of("s", s));
        // `t[w]` is checked by `steady_window`: as in `check_pair`, what is
        // left is the signal, then (spectral metrics) the uniform step.
        let tu = wu.map(|w| (&t[w.clone()], &u[w]));
        let u_ok = tu.and_then(|(tw, uw)| check_signal("u", uw).map(|()| (tw, uw)));
        let uniform = u_ok.and_then(|(tw, uw)| uniform_step(tw).map(|h| (h, uw)));
        let sp = core::cell::OnceCell::new();
        let spec = |uw: &[f64]| sp.get_or_init(|| spectrum(uw));
        ChatteringMetrics {
            index: u_ok.map(|(tw, uw)| chattering_index_checked(tw, uw)),
            rms_above: uniform.and_then(|(h, uw)| {
                let c = cutoff_checked(h, cutoff_hz)?;
                Ok(rms_above_spectrum(spec(uw), h, c))
            }),
            dominant_frequency: uniform.and_then(|(h, uw)| {
                not_constant(uw)?;
                dominant_frequency_spectrum(spec(uw), h)
            }),
            std_u: u_ok.map(|(_, uw)| std_dev_checked(uw)),
            rms_s: ws.and_then(|w| {
                let sw = &s[w];
                check_signal("x", sw)?;
                Ok(rms_checked(sw))
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.1418;

    fn grid(h: f64, t_end: f64) -> Vec<f64> {
        (0..=(t_end / h).round() as usize)
            .map(|i| i as f64 * h)
            .collect()
    }

    fn first_order() -> (Vec<f64>, Vec<f64>) {
        let t = grid(1e-5, 12.0 * T);
        let y = t.iter().map(|&t| 1000.0 * (1.0 - (-t / T).exp())).collect();
        (t, y)
    }

    #[test]
    fn first_order_rise_and_settling() {
        let (t, y) = first_order();
        let tr = rise_time(&t, &y, 0.0, 1000.0).expect("ok");
        assert!((tr - T * 9f64.ln()).abs() < 1e-6, "{tr}");
        let ts = settling_time(&t, &y, 0.0, 1000.0, 0.02).expect("ok");
        assert!((ts - T * 50f64.ln()).abs() < 1e-6, "{ts}");
        let ts5 = settling_time(&t, &y, 0.0, 1000.0, 0.05).expect("ok");
        assert!((ts5 - T * 20f64.ln()).abs() < 1e-6, "{ts5}");
        assert_eq!(overshoot_percent(&y, 0.0, 1000.0).expect("ok"), 0.0);
        // Falling step: the same numbers.
        let yd: Vec<f64> = y.iter().map(|v| 1000.0 - v).collect();
        let tr = rise_time(&t, &yd, 1000.0, 0.0).expect("ok");
        assert!((tr - T * 9f64.ln()).abs() < 1e-6);
    }

    #[test]
    fn second_order_overshoot() {
        let (z, wn) = (0.3f64, 50.0f64);
        let wd = wn * (1.0 - z * z).sqrt();
        let phi = (z / (1.0 - z * z).sqrt()).atan();
        let t = grid(1e-5, 1.0);
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 - (-z * wn * t).exp() * ((wd * t).cos() + phi.tan() * (wd * t).sin()))
            .collect();
        let os = overshoot_percent(&y, 0.0, 1.0).expect("ok");
        let expect = 100.0 * (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
        assert!((os - expect).abs() < 1e-4, "{os} vs {expect}");
    }

    #[test]
    fn error_integrals_of_an_exponential() {
        let t = grid(1e-5, 40.0 * T);
        let e: Vec<f64> = t.iter().map(|&t| (-t / T).exp()).collect();
        assert!((iae(&t, &e).expect("ok") - T).abs() < 1e-8);
        assert!((ise(&t, &e).expect("ok") - T / 2.0).abs() < 1e-8);
        assert!((itae(&t, &e).expect("ok") - T * T).abs() < 1e-8);
        let neg: Vec<f64> = e.iter().map(|v| -v).collect();
        assert!((iae(&t, &neg).expect("ok") - T).abs() < 1e-8);
    }

    #[test]
    fn steady_state_error_of_an_offset() {
        let t = grid(1e-3, 1.0);
        let r = vec![1000.0; t.len()];
        let y: Vec<f64> = t
            .iter()
            .map(|&t| if t < 0.5 { 0.0 } else { 990.0 })
            .collect();
        assert!((steady_state_error(&t, &r, &y, 0.2).expect("ok") - 10.0).abs() < 1e-9);
    }

    #[test]
    fn recovery_from_an_exponential_dip() {
        let (a, td, band) = (50.0, 0.3, 1.0);
        let t = grid(1e-5, 2.0);
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < td {
                    1500.0
                } else {
                    1500.0 - a * (-(t - td) / T).exp()
                }
            })
            .collect();
        let rec = disturbance_recovery(&t, &y, 1500.0, td, band).expect("ok");
        assert!((rec.peak_deviation - a).abs() < 1e-9);
        assert!((rec.t_peak - td).abs() < 1e-9);
        assert!(
            (rec.recovery_time - T * (a / band).ln()).abs() < 1e-6,
            "{rec:?}"
        );
    }

    #[test]
    fn chattering_energy_reaching() {
        let n = 101;
        let u: Vec<f64> = (0..n)
            .map(|i| if i % 2 == 0 { 2.0 } else { -2.0 })
            .collect();
        assert!((total_variation(&u).expect("ok") - 4.0 * (n - 1) as f64).abs() < 1e-12);
        let t = grid(1e-3, 0.1);
        let c = vec![3.0; t.len()];
        assert!((control_energy(&t, &c).expect("ok") - 9.0 * 0.1).abs() < 1e-12);
        // s = e^(-t/T): |s| <= eps from t = T ln(1/eps) on.
        let t = grid(1e-5, 1.0);
        let s: Vec<f64> = t.iter().map(|&t| (-t / T).exp()).collect();
        let tr = reaching_time(&t, &s, 0.01).expect("ok");
        assert!((tr - T * 100f64.ln()).abs() < 2e-5, "{tr}");
        assert!(matches!(
            reaching_time(&t, &s, 1e-9),
            Err(MetricError::NotReached(_))
        ));
    }

    #[test]
    fn typed_errors() {
        assert_eq!(iae(&[], &[]), Err(MetricError::Empty("t")));
        assert_eq!(
            iae(&[0.0, 1.0, 2.0], &[0.0, 1.0]),
            Err(MetricError::LengthMismatch { a: "t", b: "e" })
        );
        assert_eq!(
            ise(&[0.0, 0.0], &[1.0, 1.0]),
            Err(MetricError::NotMonotonic("t"))
        );
        assert_eq!(
            itae(&[0.0, 1.0], &[1.0, f64::NAN]),
            Err(MetricError::NonFinite("e"))
        );
        assert_eq!(
            rise_time(&[0.0, 1.0], &[0.0, 1.0], 1.0, 1.0),
            Err(MetricError::BadParameter("final_value"))
        );
        assert_eq!(
            settling_time(&[0.0, 1.0], &[0.0, 1.0], 0.0, 1.0, 0.0),
            Err(MetricError::BadParameter("band"))
        );
        assert!(matches!(
            rise_time(&[0.0, 1.0], &[0.0, 0.5], 0.0, 1.0),
            Err(MetricError::NotReached(_))
        ));
        assert_eq!(total_variation(&[1.0]), Err(MetricError::Empty("u")));
        assert!(MetricError::Empty("t").to_string().contains("`t`"));
    }

    /// `Ok` values compared by their bits, errors as they are.
    fn bits(r: Result<f64>) -> core::result::Result<u64, MetricError> {
        r.map(f64::to_bits)
    }

    /// StepMetrics equals the separate functions on `x`, field by field.
    fn same_as_separate(x: &StepResponse<'_>, initial: f64, final_value: f64) {
        let (band, window, eps) = (0.02, 0.05, 0.01);
        let m = StepMetrics::compute(x, initial, final_value, band, window, eps);
        let e: Vec<f64> = x.r.iter().zip(x.y).map(|(r, y)| r - y).collect();
        let t = x.t;
        let want = [
            rise_time(t, x.y, initial, final_value),
            settling_time(t, x.y, initial, final_value, band),
            overshoot_percent(x.y, initial, final_value),
            steady_state_error(t, x.r, x.y, window),
            iae(t, &e),
            ise(t, &e),
            itae(t, &e),
            total_variation(x.u),
            control_energy(t, x.u_applied),
            reaching_time(t, x.s, eps),
        ];
        let got = [
            m.rise_time,
            m.settling_time,
            m.overshoot_percent,
            m.steady_state_error,
            m.iae,
            m.ise,
            m.itae,
            m.total_variation,
            m.control_energy,
            m.reaching_time,
        ];
        for (k, (g, w)) in got.into_iter().zip(want).enumerate() {
            assert_eq!(bits(g), bits(w), "field {k}");
        }
    }

    #[test]
    fn step_metrics_equal_the_separate_functions() {
        let n = 2000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1000.0 * (1.0 - (-t / 0.02).exp() * (1.0 + 0.3 * (300.0 * t).sin())))
            .collect();
        let r = vec![1000.0; n];
        let u: Vec<f64> = t
            .iter()
            .map(|&t| 12.0 * (-t / 0.01).exp() - 0.5 * (900.0 * t).cos())
            .collect();
        let ua: Vec<f64> = u.iter().map(|u| u.clamp(-10.0, 10.0)).collect();
        let s: Vec<f64> = t.iter().map(|&t| 5.0 * (-t / 0.03).exp()).collect();
        let ok = StepResponse {
            t: &t,
            r: &r,
            y: &y,
            u: &u,
            u_applied: &ua,
            s: &s,
        };
        same_as_separate(&ok, y[0], r[n - 1]);
        let m = StepMetrics::compute(&ok, y[0], r[n - 1], 0.02, 0.05, 0.01);
        assert!(
            m.rise_time.is_ok() && m.iae.is_ok() && m.reaching_time.is_ok(),
            "{m:?}"
        );
        // zero step: the step metrics are errors, the integrals are not
        same_as_separate(&ok, 1000.0, 1000.0);
        // an input with a NaN, a non-increasing t, a short signal
        let mut y_nan = y.clone();
        y_nan[7] = f64::NAN;
        same_as_separate(&StepResponse { y: &y_nan, ..ok }, 0.0, 1000.0);
        let mut t_back = t.clone();
        t_back[100] = t_back[99];
        same_as_separate(&StepResponse { t: &t_back, ..ok }, 0.0, 1000.0);
        same_as_separate(&StepResponse { s: &s[..10], ..ok }, 0.0, 1000.0);
        same_as_separate(
            &StepResponse {
                u: &u[..1],
                r: &r[..5],
                ..ok
            },
            0.0,
            1000.0,
        );
        let mut ua_inf = ua.clone();
        ua_inf[3] = f64::INFINITY;
        same_as_separate(
            &StepResponse {
                u_applied: &ua_inf,
                ..ok
            },
            0.0,
            1000.0,
        );
        // never settles or reaches
        same_as_separate(&StepResponse { y: &u, s: &u, ..ok }, 0.0, 1000.0);
    }
}
