//! Step-response metrics: rise and settling time, overshoot, steady-state
//! error, the error integrals, the command's total variation and energy,
//! the reaching time of the sliding variable and the recovery from a
//! disturbance; [`StepMetrics`] gives the ten of a step response at once.
//!
//! Integrals use the trapezoidal rule on the samples, except
//! [`Series::control_energy`], which integrates the zero-order-held command
//! exactly.

use super::{MetricError, Result, Series, Signal, finite, increasing, positive};

/// First time (interpolated) at which `y` reaches `level` going in the
/// direction `up`, from index `from`.
pub(crate) fn first_crossing(
    t: &[f64],
    y: &[f64],
    level: f64,
    up: bool,
    from: usize,
) -> Option<f64> {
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

/// The instant (interpolated linearly) from which `dev(i) <= tol` holds to
/// the end, searching from `start`, given that it holds at the last sample:
/// `None` if it holds from `start` on.
fn last_exit(t: &[f64], start: usize, tol: f64, dev: impl Fn(usize) -> f64) -> Option<f64> {
    let i = (start..t.len()).rev().find(|&i| dev(i) > tol)?;
    // The deviation falls to tol between i and i + 1.
    let (d0, d1) = (dev(i), dev(i + 1));
    let a = if d0 != d1 {
        (d0 - tol) / (d0 - d1)
    } else {
        1.0
    };
    Some(t[i] + a * (t[i + 1] - t[i]))
}

fn trapezoid(t: &[f64], f: impl Fn(usize) -> f64) -> f64 {
    (1..t.len())
        .map(|i| 0.5 * (f(i - 1) + f(i)) * (t[i] - t[i - 1]))
        .sum()
}

impl Series<'_> {
    /// Rise time (s) from 10 % to 90 % of the step from `initial` to
    /// `final_value`: `t90 - t10`, first crossings interpolated linearly.
    /// For a first-order step response `1 - e^(-t/T)` it is `T ln 9`.
    pub fn rise_time(&self, initial: f64, final_value: f64) -> Result<f64> {
        let (t, y) = (self.t, self.x.x);
        let y0 = finite("initial", initial)?;
        let y1 = finite("final_value", final_value)?;
        let dy = y1 - y0;
        if dy == 0.0 {
            return Err(MetricError::BadParameter("final_value"));
        }
        let up = dy > 0.0;
        let t10 =
            first_crossing(t, y, y0 + 0.1 * dy, up, 0).ok_or(MetricError::NotReached("10 %"))?;
        let t90 =
            first_crossing(t, y, y0 + 0.9 * dy, up, 0).ok_or(MetricError::NotReached("90 %"))?;
        Ok(t90 - t10)
    }

    /// Settling time (s, measured from `t[0]`): the time after which the
    /// signal stays within `band * |final_value - initial|` of
    /// `final_value` (e.g. `band = 0.02` for the 2 % band), the exit from
    /// the band interpolated linearly. For `1 - e^(-t/T)` and the 2 % band
    /// it is `T ln 50`. Error [`MetricError::NotReached`] if the last
    /// sample lies outside the band.
    pub fn settling_time(&self, initial: f64, final_value: f64, band: f64) -> Result<f64> {
        let (t, y) = (self.t, self.x.x);
        let y0 = finite("initial", initial)?;
        let y1 = finite("final_value", final_value)?;
        let band = positive("band", band)?;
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
        Ok(last_exit(t, 0, tol, dev).map_or(0.0, |te| te - t[0]))
    }

    /// Steady-state error of this output `y` against the reference `r`
    /// (on the same time): the mean of `r - y` over the samples with
    /// `t >= t.last() - window` (window in s, positive), in the unit of
    /// `y`. Error [`MetricError::LengthMismatch`] of `"t"` and `r`'s name
    /// if `r` differs from `t` in length.
    pub fn steady_state_error(&self, r: Signal<'_>, window: f64) -> Result<f64> {
        let (t, y) = (self.t, self.x.x);
        if r.x.len() != t.len() {
            return Err(MetricError::LengthMismatch { a: "t", b: r.name });
        }
        let r = r.x;
        let window = positive("window", window)?;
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

    /// Peak deviation and recovery time after a disturbance at `t_dist`
    /// (s) while the signal should stay at `reference`; `band` is absolute,
    /// in the unit of the signal. For `y = A e^(-(t - t_d)/T)` the peak is
    /// `A` and the recovery time `T ln(A / band)`.
    pub fn disturbance_recovery(&self, reference: f64, t_dist: f64, band: f64) -> Result<Recovery> {
        let (t, y) = (self.t, self.x.x);
        let reference = finite("reference", reference)?;
        let t_dist = finite("t_dist", t_dist)?;
        let band = positive("band", band)?;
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
        let recovery_time = last_exit(t, start, band, dev).map_or(0.0, |te| te - t_dist);
        Ok(Recovery {
            peak_deviation: peak,
            t_peak: t[i_peak],
            recovery_time,
        })
    }

    /// Integral of the absolute error `e` (this signal), `IAE = int |e| dt`
    /// (unit of `e` times s). For `e = e^(-t/T)` on `[0, inf)` it is `T`.
    pub fn iae(&self) -> f64 {
        let e = self.x.x;
        trapezoid(self.t, |i| e[i].abs())
    }

    /// Integral of the squared error, `ISE = int e^2 dt`. For `e^(-t/T)` it
    /// is `T/2`.
    pub fn ise(&self) -> f64 {
        let e = self.x.x;
        trapezoid(self.t, |i| e[i] * e[i])
    }

    /// Integral of time-weighted absolute error, `ITAE = int (t - t0) |e|
    /// dt` with `t0 = t[0]`. For `e^(-t/T)` it is `T^2`.
    pub fn itae(&self) -> f64 {
        let (t, e) = (self.t, self.x.x);
        trapezoid(t, |i| (t[i] - t[0]) * e[i].abs())
    }

    /// Control energy `int u^2 dt` (V^2 s) of the zero-order-held command
    /// `u` (this signal): `sum u[k]^2 (t[k+1] - t[k])` (the last sample
    /// holds for no time). For a constant `c` over `[t0, t1]` it is
    /// `c^2 (t1 - t0)`.
    pub fn control_energy(&self) -> f64 {
        let (t, u) = (self.t, self.x.x);
        (1..t.len())
            .map(|i| u[i - 1] * u[i - 1] * (t[i] - t[i - 1]))
            .sum()
    }

    /// Reaching time (s, from `t[0]`) of the sliding variable `s` (this
    /// signal): the first sample time from which `|s| <= eps` holds until
    /// the end. [`MetricError::NotReached`] if the last sample has
    /// `|s| > eps`.
    pub fn reaching_time(&self, eps: f64) -> Result<f64> {
        let (t, s) = (self.t, self.x.x);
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
}

impl Signal<'_> {
    /// Overshoot, %: `100 (peak - final_value) / (final_value - initial)`,
    /// with the peak taken in the direction of the step; 0 when the signal
    /// never passes `final_value`. For a second-order system of damping
    /// ratio `z < 1` it is `100 exp(-z pi / sqrt(1 - z^2))`.
    pub fn overshoot(&self, initial: f64, final_value: f64) -> Result<f64> {
        let y = self.x;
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

    /// Total variation of the command `u` (this signal), `TV = sum
    /// |u[k+1] - u[k]|` (V): a measure of chattering. For `u` alternating
    /// between `+a` and `-a` over `n` samples it is `2 a (n - 1)`.
    pub fn total_variation(&self) -> f64 {
        self.x.windows(2).map(|w| (w[1] - w[0]).abs()).sum()
    }
}

/// Response to a disturbance applied at `t_dist` (s) while `y` should stay
/// at `reference`: [`Series::disturbance_recovery`].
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
/// the metric of the same name returns on its checked input, errors
/// included (with `e = r - y` for the integrals), bit for bit (tested):
/// every input is checked once, by the checks [`Series::new`] and
/// [`Signal::new`] make, not once per metric, which halves the cost of a
/// Monte Carlo run's metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    /// [`Series::rise_time`] of `(t, "y", y)`.
    pub rise_time: Result<f64>,
    /// [`Series::settling_time`] of `(t, "y", y)`.
    pub settling_time: Result<f64>,
    /// [`Signal::overshoot`] of `("y", y)`.
    pub overshoot: Result<f64>,
    /// [`Series::steady_state_error`] of `(t, "y", y)` against `("r", r)`.
    pub steady_state_error: Result<f64>,
    /// [`Series::iae`] of `(t, "e", r - y)`.
    pub iae: Result<f64>,
    /// [`Series::ise`] of `(t, "e", r - y)`.
    pub ise: Result<f64>,
    /// [`Series::itae`] of `(t, "e", r - y)`.
    pub itae: Result<f64>,
    /// [`Signal::total_variation`] of `("u", u)`.
    pub total_variation: Result<f64>,
    /// [`Series::control_energy`] of `(t, "u", u_applied)`.
    pub control_energy: Result<f64>,
    /// [`Series::reaching_time`] of `(t, "s", s)`.
    pub reaching_time: Result<f64>,
}

impl StepMetrics {
    /// Computes every field; `initial` and `final_value` as for
    /// [`Series::rise_time`], `band` as for [`Series::settling_time`],
    /// `window` (s) as for [`Series::steady_state_error`], `reaching_eps`
    /// as for [`Series::reaching_time`].
    pub fn compute(
        x: &StepResponse<'_>,
        initial: f64,
        final_value: f64,
        band: f64,
        window: f64,
        reaching_eps: f64,
    ) -> Self {
        let e: Vec<f64> = x.r.iter().zip(x.y).map(|(r, y)| r - y).collect();
        // `t` checked once, as a signal and for its order, for every series.
        let (t, t_increasing) = (Signal::new("t", x.t), increasing(x.t));
        let series = |sig| Series::join(t, sig, t_increasing);
        let y_sig = Signal::new("y", x.y);
        let y = series(y_sig);
        let e = Series::join(t, Signal::new("e", &e), t_increasing);
        let u_applied = series(Signal::new("u", x.u_applied));
        let s = series(Signal::new("s", x.s));
        StepMetrics {
            rise_time: y.and_then(|y| y.rise_time(initial, final_value)),
            settling_time: y.and_then(|y| y.settling_time(initial, final_value, band)),
            overshoot: y_sig.and_then(|y| y.overshoot(initial, final_value)),
            steady_state_error: y
                .and_then(|y| y.steady_state_error(Signal::new("r", x.r)?, window)),
            iae: e.map(|e| e.iae()),
            ise: e.map(|e| e.ise()),
            itae: e.map(|e| e.itae()),
            total_variation: Signal::new("u", x.u).map(|u| u.total_variation()),
            control_energy: u_applied.map(|u| u.control_energy()),
            reaching_time: s.and_then(|s| s.reaching_time(reaching_eps)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Each metric on its own inputs, checked for it alone.
    fn rise_time(t: &[f64], y: &[f64], initial: f64, final_value: f64) -> Result<f64> {
        Series::new(t, "y", y)?.rise_time(initial, final_value)
    }
    fn settling_time(
        t: &[f64],
        y: &[f64],
        initial: f64,
        final_value: f64,
        band: f64,
    ) -> Result<f64> {
        Series::new(t, "y", y)?.settling_time(initial, final_value, band)
    }
    fn overshoot(y: &[f64], initial: f64, final_value: f64) -> Result<f64> {
        Signal::new("y", y)?.overshoot(initial, final_value)
    }
    fn steady_state_error(t: &[f64], r: &[f64], y: &[f64], window: f64) -> Result<f64> {
        Series::new(t, "y", y)?.steady_state_error(Signal::new("r", r)?, window)
    }
    fn iae(t: &[f64], e: &[f64]) -> Result<f64> {
        Ok(Series::new(t, "e", e)?.iae())
    }
    fn ise(t: &[f64], e: &[f64]) -> Result<f64> {
        Ok(Series::new(t, "e", e)?.ise())
    }
    fn itae(t: &[f64], e: &[f64]) -> Result<f64> {
        Ok(Series::new(t, "e", e)?.itae())
    }
    fn total_variation(u: &[f64]) -> Result<f64> {
        Ok(Signal::new("u", u)?.total_variation())
    }
    fn control_energy(t: &[f64], u: &[f64]) -> Result<f64> {
        Ok(Series::new(t, "u", u)?.control_energy())
    }
    fn reaching_time(t: &[f64], s: &[f64], eps: f64) -> Result<f64> {
        Series::new(t, "s", s)?.reaching_time(eps)
    }
    fn disturbance_recovery(
        t: &[f64],
        y: &[f64],
        reference: f64,
        t_dist: f64,
        band: f64,
    ) -> Result<Recovery> {
        Series::new(t, "y", y)?.disturbance_recovery(reference, t_dist, band)
    }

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
        assert_eq!(overshoot(&y, 0.0, 1000.0).expect("ok"), 0.0);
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
        let os = overshoot(&y, 0.0, 1.0).expect("ok");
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
            overshoot(x.y, initial, final_value),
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
            m.overshoot,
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
