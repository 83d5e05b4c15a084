//! Chattering: the command's variation, spectrum and spread over the
//! steady window of a run; [`ChatteringMetrics`] gives them at once.

use core::cell::OnceCell;

use super::{MetricError, Result, Series, Signal, finite, increasing};

/// Default fraction of a run taken as its steady window by
/// [`ChatteringMetrics::compute`]: the last 40 % (see [`steady_window`]).
pub const DEFAULT_WINDOW_FRACTION: f64 = 0.4;

/// Default cutoff (Hz) of [`UniformSeries::rms_above_cutoff`] in
/// [`ChatteringMetrics::compute`]: 50 Hz, twice the closed-loop bandwidth
/// of the designed loop (`omega_s = 160 rad/s`, about 25 Hz), so that the
/// command's content above it is chattering, not tracking.
pub const DEFAULT_CUTOFF_HZ: f64 = 50.0;

/// Relative tolerance of the uniform-sampling check of the spectral metrics
/// ([`Series::uniform`]): every step `t[k+1] - t[k]` must lie within
/// `UNIFORM_RTOL` times the mean step `(t_end - t_0) / (n - 1)` of it, else
/// [`MetricError::NotUniform`]. A grid `t[k] = k dt`, or one summed step by
/// step, passes by many orders of magnitude; a missing sample fails.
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

/// What the spectral metrics remove from the signal before its DFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detrend {
    /// The mean: a slow drift of the signal over the window counts, as the
    /// sawtooth its periodic extension is, at every harmonic of the window.
    #[default]
    Mean,
    /// The least-squares line `a + b t`: a drift that is linear over the
    /// window counts nowhere, so what is left is oscillation (a slow
    /// convergence is not chattering). It also removes the part of a tone
    /// that correlates with `t`: a sine of `m` whole periods loses a
    /// relative `3 / (pi^2 m^2)` of its RMS, and up to twice that above a
    /// cutoff below its frequency (3.7e-4 at 40 periods).
    Linear,
}

impl Detrend {
    /// `"mean"` or `"linear"`.
    pub fn name(self) -> &'static str {
        match self {
            Detrend::Mean => "mean",
            Detrend::Linear => "linear",
        }
    }
    /// The detrending named `name` (as [`Detrend::name`] gives).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "mean" => Some(Detrend::Mean),
            "linear" => Some(Detrend::Linear),
            _ => None,
        }
    }
}

/// The DFT of `u` with its mean (or line, [`Detrend`]) removed, scaled by
/// [`pow2_scale`].
#[derive(Debug)]
struct Spectrum {
    bins: Vec<rustfft::num_complex::Complex<f64>>,
    inv_scale: f64,
}

fn spectrum(u: &[f64], detrend: Detrend) -> Spectrum {
    use rustfft::num_complex::Complex;
    let (s, inv_scale) = pow2_scale(u);
    let n = u.len();
    let mean = u.iter().map(|v| v * s).sum::<f64>() / n as f64;
    // the slope per sample of the least-squares line through the samples
    // (uniform time: the index is the abscissa), about the centre
    let centre = (n as f64 - 1.0) / 2.0;
    let slope = match detrend {
        Detrend::Mean => 0.0,
        Detrend::Linear => {
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (k, v) in u.iter().enumerate() {
                let x = k as f64 - centre;
                sxy += x * (v * s - mean);
                sxx += x * x;
            }
            sxy / sxx
        }
    };
    let mut bins: Vec<Complex<f64>> = u
        .iter()
        .enumerate()
        .map(|(k, v)| Complex::new(v * s - mean - slope * (k as f64 - centre), 0.0))
        .collect();
    rustfft::FftPlanner::new()
        .plan_fft_forward(n)
        .process(&mut bins);
    Spectrum { bins, inv_scale }
}

impl<'a> Series<'a> {
    /// Chattering index (V/s for a command in V): the total variation of
    /// the command `u` (this signal) per second, `sum |u[k+1] - u[k]| /
    /// (t_end - t_0)` (the "chattering index" of the OpenSMC benchmark);
    /// `t` need not be uniform. For `c + A sin(2 pi f t)` over whole
    /// periods, sampled `N` times a period, it is exactly `4 A f` when the
    /// peaks fall on samples (`N` a multiple of 4, phase 0) and
    /// `4 A f cos(pi / N)` when they fall midway between samples (`N`
    /// even): `4 A f` in the limit of fine sampling.
    pub fn chattering_index(&self) -> f64 {
        let (t, u) = (self.t, self.x.x);
        let (s, inv) = pow2_scale(u);
        let tv: f64 = u.windows(2).map(|w| (w[1] * s - w[0] * s).abs()).sum();
        tv / (t[t.len() - 1] - t[0]) * inv
    }

    /// The series for the spectral metrics: `t` uniform to
    /// [`UNIFORM_RTOL`], else [`MetricError::NotUniform`].
    pub fn uniform(self) -> Result<UniformSeries<'a>> {
        let t = self.t;
        let n = t.len();
        let h = (t[n - 1] - t[0]) / (n - 1) as f64;
        let tol = UNIFORM_RTOL * h;
        // Folded like `Signal::new`; a NaN step counts as non-uniform.
        if !t
            .windows(2)
            .fold(true, |ok, w| ok & ((w[1] - w[0] - h).abs() <= tol))
        {
            return Err(MetricError::NotUniform("t"));
        }
        Ok(UniformSeries {
            series: self,
            h,
            detrend: Detrend::Mean,
            spectrum: OnceCell::new(),
        })
    }
}

/// A checked series on a uniform time ([`Series::uniform`]), of step `dt`:
/// the spectral metrics. Its DFT (mean removed, or the least-squares line
/// with [`UniformSeries::detrended`]; no window function, FFT by `rustfft`)
/// is computed once, by the first metric that needs it.
#[derive(Debug)]
pub struct UniformSeries<'a> {
    series: Series<'a>,
    h: f64,
    detrend: Detrend,
    spectrum: OnceCell<Spectrum>,
}

impl<'a> UniformSeries<'a> {
    /// The series with `detrend` removed before the DFT of its spectral
    /// metrics (default [`Detrend::Mean`]).
    pub fn detrended(self, detrend: Detrend) -> Self {
        Self {
            detrend,
            spectrum: OnceCell::new(),
            ..self
        }
    }

    /// The series.
    pub fn series(&self) -> Series<'a> {
        self.series
    }

    /// The time step, s: the mean step `(t_end - t_0) / (n - 1)`.
    pub fn dt(&self) -> f64 {
        self.h
    }

    fn spectrum(&self) -> &Spectrum {
        self.spectrum
            .get_or_init(|| spectrum(self.series.x.x, self.detrend))
    }

    /// RMS (V for a command in V) of the content of the signal `u` strictly
    /// above `cutoff_hz` (Hz, in `[0, Nyquist)`, Nyquist `= 1 / (2 dt)`;
    /// else [`MetricError::BadParameter`]): the mean (or the line,
    /// [`Detrend`]) is removed, the DFT
    /// taken of the whole window and the power of the bins above the
    /// cutoff summed, positive and negative frequencies, by Parseval:
    /// `sqrt(sum |X_k|^2) / n`. No window function is applied: for
    /// `c + A sin(2 pi f t)` over whole periods it is `A / sqrt(2)` with
    /// `f` above the cutoff and 0 (to rounding) below it; over a
    /// non-integer number of periods, leakage spreads the sine's power over
    /// all bins, so part of a tone below the cutoff is counted above it
    /// (and the reverse). With `cutoff_hz = 0` it is [`Signal::std_dev`]
    /// (Parseval, to rounding).
    pub fn rms_above_cutoff(&self, cutoff_hz: f64) -> Result<f64> {
        let h = self.h;
        let cutoff = finite("cutoff_hz", cutoff_hz)?;
        if !(cutoff >= 0.0 && cutoff < 0.5 / h) {
            return Err(MetricError::BadParameter("cutoff_hz"));
        }
        let sp = self.spectrum();
        let n = sp.bins.len();
        // Bin k is the frequency min(k, n - k) / (n h), Hz.
        let df = 1.0 / (n as f64 * h);
        let power = match (1..=n / 2).find(|&k| k as f64 * df > cutoff) {
            None => 0.0,
            Some(k) => sp.bins[k..=n - k].iter().map(|c| c.norm_sqr()).sum(),
        };
        // Parseval: mean of x^2 = sum |X_k|^2 / n^2.
        Ok(power.sqrt() / n as f64 * sp.inv_scale)
    }

    /// Chattering frequency (Hz): the dominant frequency of the signal `u`,
    /// the largest peak of its periodogram `|X_k|^2` over the bins
    /// `1 ..= n / 2` (mean removed, no window function; bin width
    /// `1 / (n dt)`), refined between bins by interpolating the complex
    /// DFT of the peak bin and its two neighbours: Jacobsen's estimator,
    /// the offset (bins) `Re((X[k-1] - X[k+1]) / (2 X[k] - X[k-1] -
    /// X[k+1]))`, times Candan's correction factor `tan(pi/n) / (pi/n)` and
    /// clamped to half a bin. It is the complex counterpart of parabolic
    /// interpolation, which on magnitudes errs by up to a quarter of a bin
    /// without a window function; this errs by under 0.001 bin for a sine
    /// of at least 10 periods (tested under 0.01), by under 0.5 bin for 1
    /// to 3 periods (the DC neighbour is removed). For a sine of frequency
    /// `f` over whole periods it is `f` to rounding. Error
    /// [`MetricError::NotReached`] when `u` is constant (no peak).
    pub fn chattering_frequency(&self) -> Result<f64> {
        let constant = MetricError::NotReached("a spectral peak: it is constant");
        let u = self.series.x.x;
        if u.iter().fold(true, |same, &v| same & (v == u[0])) {
            return Err(constant);
        }
        let sp = self.spectrum();
        let n = sp.bins.len();
        let (mut k, mut peak) = (0, 0.0);
        for j in 1..=n / 2 {
            let p = sp.bins[j].norm_sqr();
            if p > peak {
                (k, peak) = (j, p);
            }
        }
        if k == 0 {
            return Err(constant);
        }
        // Jacobsen's three-bin interpolation on the complex bins k - 1, k,
        // k + 1 with Candan's bias correction tan(pi/n)/(pi/n) (k + 1 taken
        // modulo n: past n / 2 it mirrors a lower bin, as the spectrum of a
        // real signal is symmetric), clamped to half a bin.
        let bin = |j: usize| sp.bins[j % n];
        let (a, b, c) = (bin(k - 1), bin(k), bin(k + 1));
        let den = b * 2.0 - a - c;
        let p = if den.norm_sqr() > 0.0 {
            let x = std::f64::consts::PI / n as f64;
            ((a - c) / den).re * (x.tan() / x)
        } else {
            0.0
        };
        // (`den` tiny but not zero could make `p` infinite, never NaN;
        // guarded all the same, as `clamp` keeps a NaN.)
        let p = if p.is_nan() { 0.0 } else { p.clamp(-0.5, 0.5) };
        Ok((k as f64 + p) / (n as f64 * self.h))
    }
}

impl Signal<'_> {
    /// Population standard deviation (unit of the signal, V for a
    /// command): `sqrt(sum (u - mean)^2 / n)`, in two passes. For
    /// `c + A sin(2 pi f t)` over whole periods of at least 3 samples each
    /// it is `A / sqrt(2)`.
    pub fn std_dev(&self) -> f64 {
        let u = self.x;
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

    /// Root mean square (unit of the signal `x`): `sqrt(sum x^2 / n)`, e.g.
    /// of the sliding variable `s` over the steady window. For
    /// `c + A sin(2 pi f t)` over whole periods of at least 3 samples each
    /// it is `sqrt(c^2 + A^2 / 2)`.
    pub fn rms(&self) -> f64 {
        let x = self.x;
        let (s, inv) = pow2_scale(x);
        let ms = x.iter().map(|v| (v * s) * (v * s)).sum::<f64>() / x.len() as f64;
        ms.sqrt() * inv
    }
}

/// The steady window of a run: the index range of the samples with
/// `t >= t_0 + (1 - fraction) (t_end - t_0)`, the last `fraction` of its
/// duration ([`DEFAULT_WINDOW_FRACTION`] = 0.4: the last 40 %, after the
/// transient of a step). For `t = 0, 1, ..., 10` and `fraction = 0.4` it is
/// `6..11`. `t` is checked as by [`Series::new`]; error
/// [`MetricError::BadParameter`] if `fraction` is not in `(0, 1]` or the
/// window holds fewer than 2 samples.
pub fn steady_window(t: &[f64], fraction: f64) -> Result<core::ops::Range<usize>> {
    Signal::new("t", t)?;
    if !increasing(t) {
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
/// exactly what the metric it names returns on the window, errors
/// included, bit for bit (tested); where the window itself is an error
/// (from `t` or `window_fraction`), every field is that error, and where `u`
/// or `s` differs from `t` in length, the fields of that signal are
/// [`MetricError::LengthMismatch`]. The spectrum is computed once for
/// [`UniformSeries::rms_above_cutoff`] and
/// [`UniformSeries::chattering_frequency`], each input checked once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChatteringMetrics {
    /// [`Series::chattering_index`] of `(t[w], "u", u[w])`, V/s.
    pub chattering_index: Result<f64>,
    /// [`UniformSeries::rms_above_cutoff`]`(cutoff_hz)` of
    /// `(t[w], "u", u[w])` detrended as asked, V.
    pub rms_above_cutoff: Result<f64>,
    /// [`UniformSeries::chattering_frequency`] of `(t[w], "u", u[w])`
    /// detrended as asked, Hz.
    pub chattering_frequency: Result<f64>,
    /// [`Signal::std_dev`] of `("u", u[w])`, V.
    pub std_u: Result<f64>,
    /// [`Signal::rms`] of `("x", s[w])`, unit of `s`.
    pub rms_s: Result<f64>,
}

impl ChatteringMetrics {
    /// Computes every field from the time `t` (s), the command `u` (V) and
    /// the sliding variable `s`; `window_fraction` as for [`steady_window`]
    /// (default [`DEFAULT_WINDOW_FRACTION`]), `cutoff_hz` as for
    /// [`UniformSeries::rms_above_cutoff`] (default [`DEFAULT_CUTOFF_HZ`]),
    /// `detrend` what the spectral metrics remove ([`Detrend`]).
    pub fn compute(
        t: &[f64],
        u: &[f64],
        s: &[f64],
        window_fraction: f64,
        cutoff_hz: f64,
        detrend: Detrend,
    ) -> Self {
        let w = steady_window(t, window_fraction);
        // `t[w]` is checked by `steady_window`: what is left of
        // `Series::new` is each signal's length, then its window.
        let window_of = |name: &'static str, v: &[f64]| {
            let w = w.clone()?;
            if v.len() != t.len() {
                return Err(MetricError::LengthMismatch { a: "t", b: name });
            }
            Ok(w)
        };
        let u = window_of("u", u).and_then(|w| {
            let u = Signal::new("u", &u[w.clone()])?;
            Ok(Series::on_checked_time(&t[w], u))
        });
        let uniform = u.and_then(|u| Ok(u.uniform()?.detrended(detrend)));
        let uniform = uniform.as_ref().map_err(|e| *e);
        ChatteringMetrics {
            chattering_index: u.map(|u| u.chattering_index()),
            rms_above_cutoff: uniform.and_then(|u| u.rms_above_cutoff(cutoff_hz)),
            chattering_frequency: uniform.and_then(|u| u.chattering_frequency()),
            std_u: u.map(|u| u.signal().std_dev()),
            rms_s: window_of("s", s).and_then(|w| Ok(Signal::new("x", &s[w])?.rms())),
        }
    }
}

/// The steady window of the step metrics: the index range of the samples
/// with `t >= t.last() - window` (`window` in s), where
/// [`crate::metrics::Series::steady_state_error`] takes its mean. Empty for
/// an empty `t`.
pub fn step_window(t: &[f64], window: f64) -> core::ops::Range<usize> {
    let Some(&last) = t.last() else {
        return 0..0;
    };
    let from = last - window;
    t.partition_point(|&x| x < from)..t.len()
}

/// The chattering of the command `u` (V) over the steady window of the
/// step metrics ([`step_window`]`(t, window)`, the last `window` seconds,
/// where the steady-state error is taken), as a Monte Carlo row holds
/// it: `[total variation (V), chattering index (V/s), standard deviation
/// (V)]`, each exactly [`Signal::total_variation`],
/// [`Series::chattering_index`] and [`Signal::std_dev`] of the window's
/// samples. All NaN where the window holds fewer than 2 samples, a sample
/// of `u` there is not finite, `t` and `u` differ in length or `t` does
/// not increase strictly over the window.
pub fn steady_chattering(t: &[f64], u: &[f64], window: f64) -> [f64; 3] {
    let nan = [f64::NAN; 3];
    if t.len() != u.len() {
        return nan;
    }
    let w = step_window(t, window);
    match Series::new(&t[w.clone()], "u", &u[w]) {
        Ok(s) => [
            s.signal().total_variation(),
            s.chattering_index(),
            s.signal().std_dev(),
        ],
        Err(_) => nan,
    }
}

/// [`UniformSeries::rms_above_cutoff`]`(cutoff_hz)` (mean removed) of the
/// command `u` over the steady window of the step metrics
/// ([`step_window`]), V; NaN where the window is not a uniform series of
/// at least 2 finite samples or `cutoff_hz` is out of its range.
pub fn steady_rms_above_cutoff(t: &[f64], u: &[f64], window: f64, cutoff_hz: f64) -> f64 {
    if t.len() != u.len() {
        return f64::NAN;
    }
    let w = step_window(t, window);
    Series::new(&t[w.clone()], "u", &u[w])
        .and_then(Series::uniform)
        .and_then(|s| s.rms_above_cutoff(cutoff_hz))
        .unwrap_or(f64::NAN)
}
