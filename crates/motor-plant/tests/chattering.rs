//! Chattering metrics against signals of known values: sines of known
//! amplitude and frequency on a constant, sampled so that the closed forms
//! are exact; their typed errors; `ChatteringMetrics` equal to the single
//! functions on the steady window, bit for bit.

use motor_plant::metrics::{
    ChatteringMetrics, DEFAULT_CUTOFF_HZ, DEFAULT_WINDOW_FRACTION, Detrend, MetricError, Series,
    Signal, UNIFORM_RTOL, steady_window,
};
use std::f64::consts::{PI, SQRT_2};

type R = Result<f64, MetricError>;

// Each metric on its own inputs, checked for it alone.
fn chattering_index(t: &[f64], u: &[f64]) -> R {
    Ok(Series::new(t, "u", u)?.chattering_index())
}
fn rms_above_cutoff(t: &[f64], u: &[f64], cutoff_hz: f64) -> R {
    Series::new(t, "u", u)?
        .uniform()?
        .rms_above_cutoff(cutoff_hz)
}
fn chattering_frequency(t: &[f64], u: &[f64]) -> R {
    Series::new(t, "u", u)?.uniform()?.chattering_frequency()
}
fn total_variation(u: &[f64]) -> R {
    Ok(Signal::new("u", u)?.total_variation())
}
fn std_dev(u: &[f64]) -> R {
    Ok(Signal::new("u", u)?.std_dev())
}
fn rms(x: &[f64]) -> R {
    Ok(Signal::new("x", x)?.rms())
}

/// `t[k] = k h`, `k = 0 .. n - 1`.
fn grid(h: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 * h).collect()
}

/// `c + a sin(2 pi f t + phase)` on `t`.
fn sine(t: &[f64], c: f64, a: f64, f: f64, phase: f64) -> Vec<f64> {
    t.iter()
        .map(|&t| c + a * (2.0 * PI * f * t + phase).sin())
        .collect()
}

fn close(got: f64, want: f64, rtol: f64) {
    assert!(
        (got - want).abs() <= rtol * want.abs(),
        "{got} vs {want} (rtol {rtol})"
    );
}

#[test]
fn chattering_index_of_a_sine_is_4_a_f() {
    let (c, a, f) = (6.0, 2.5, 50.0);
    // Peaks on samples: N = 200 samples a period, 7 whole periods, both ends.
    let n_per = 200;
    let t = grid(1.0 / (n_per as f64 * f), 7 * n_per + 1);
    let u = sine(&t, c, a, f, 0.0);
    close(chattering_index(&t, &u).expect("ok"), 4.0 * a * f, 1e-12);
    // Coarse sampling, peaks midway between samples: 4 A f cos(pi / N).
    for n_per in [6usize, 8, 10, 50] {
        let t = grid(1.0 / (n_per as f64 * f), 5 * n_per + 1);
        let u = sine(&t, c, a, f, PI / 2.0 + PI / n_per as f64);
        let want = 4.0 * a * f * (PI / n_per as f64).cos();
        close(chattering_index(&t, &u).expect("ok"), want, 1e-12);
    }
    // Coarse, peaks on samples (N a multiple of 4): exactly 4 A f still.
    let t = grid(1.0 / (8.0 * f), 8 * 3 + 1);
    close(
        chattering_index(&t, &sine(&t, c, a, f, 0.0)).expect("ok"),
        4.0 * a * f,
        1e-12,
    );
}

#[test]
fn chattering_index_is_the_total_variation_per_second() {
    // Any t, uniform or not: TV / (t_end - t_0), bit for bit.
    let t: Vec<f64> = (0..500).map(|k| (k as f64).powf(1.3) * 1e-3).collect();
    let u: Vec<f64> = t.iter().map(|&t| (300.0 * t).sin() + 0.1 * t).collect();
    let tv = total_variation(&u).expect("ok");
    let want = tv / (t[t.len() - 1] - t[0]);
    assert_eq!(
        chattering_index(&t, &u).expect("ok").to_bits(),
        want.to_bits()
    );
    // +-4e307 alternating, 1 s apart: 8e307 V/s, though the total variation
    // itself overflows f64.
    let t = grid(1.0, 101);
    let u: Vec<f64> = (0..101)
        .map(|k| if k % 2 == 0 { 4e307 } else { -4e307 })
        .collect();
    close(chattering_index(&t, &u).expect("ok"), 8e307, 1e-12);
}

#[test]
fn rms_above_cutoff_of_sines_on_a_constant() {
    // 10 kHz, 4 s: bins of 0.25 Hz; every tone an integer number of periods.
    let h = 1e-4;
    let t = grid(h, 40_000);
    let c = 6.0;
    let hi = sine(&t, c, 1.5, 250.0, 0.3);
    close(
        rms_above_cutoff(&t, &hi, 50.0).expect("ok"),
        1.5 / SQRT_2,
        1e-12,
    );
    let lo = sine(&t, c, 1.5, 20.0, 0.3);
    assert!(
        rms_above_cutoff(&t, &lo, 50.0).expect("ok") < 1e-12,
        "below the cutoff"
    );
    // Both: only the upper tone; with cutoff 0, all of the AC power, which
    // is the standard deviation (Parseval).
    let both: Vec<f64> = lo.iter().zip(&hi).map(|(l, h)| l + h - c).collect();
    close(
        rms_above_cutoff(&t, &both, 50.0).expect("ok"),
        1.5 / SQRT_2,
        1e-12,
    );
    let ac = (2.0f64 * 1.5 * 1.5).sqrt() / SQRT_2;
    close(rms_above_cutoff(&t, &both, 0.0).expect("ok"), ac, 1e-12);
    close(std_dev(&both).expect("ok"), ac, 1e-12);
    // The cutoff is strict: a tone on a bin just above the cutoff counts.
    let at = sine(&t, c, 1.5, 50.25, 0.0);
    close(
        rms_above_cutoff(&t, &at, 50.0).expect("ok"),
        1.5 / SQRT_2,
        1e-12,
    );
    assert!(rms_above_cutoff(&t, &at, 50.25).expect("ok") < 1e-12);
    // A tone at Nyquist (+-A alternating): its single bin, RMS A.
    let nyq: Vec<f64> = (0..t.len())
        .map(|k| c + if k % 2 == 0 { 0.7 } else { -0.7 })
        .collect();
    close(rms_above_cutoff(&t, &nyq, 4999.0).expect("ok"), 0.7, 1e-12);
    // 10^5 samples of odd length (a prime factor), 1e300 V: no overflow.
    let t = grid(1e-5, 100_003);
    let big = sine(&t, 0.0, 1e300, 1000.0, 0.0);
    let whole = 100_000; // 1 s: 1000 whole periods
    close(
        rms_above_cutoff(&t[..whole], &big[..whole], 50.0).expect("ok"),
        1e300 / SQRT_2,
        1e-12,
    );
    // Not whole periods: leakage, small for a tone far above the cutoff.
    close(
        rms_above_cutoff(&t, &big, 50.0).expect("ok"),
        1e300 / SQRT_2,
        1e-4,
    );
}

#[test]
fn chattering_frequency_of_a_sine() {
    let h = 1e-4;
    let n = 40_000;
    let t = grid(h, n);
    let bin = 1.0 / (n as f64 * h);
    // On a bin (whole periods): f to rounding.
    let u = sine(&t, 6.0, 0.8, 310.0, 0.4);
    close(chattering_frequency(&t, &u).expect("ok"), 310.0, 1e-12);
    // Between bins, any phase: within 0.01 bin.
    for (k, frac) in [(40.0, 0.37), (1240.0, 0.5), (1241.0, 0.13), (3999.0, 0.81)] {
        for phase in [0.0, 1.1, 2.9] {
            let f = (k + frac) * bin;
            let u = sine(&t, -3.0, 2.0, f, phase);
            let err = (chattering_frequency(&t, &u).expect("ok") - f).abs() / bin;
            assert!(err < 0.01, "f = {f}: {err} bin");
        }
    }
    // A couple of periods only: within half a bin.
    for periods in [1.25, 1.5, 2.5, 3.5] {
        let f = periods * bin;
        let err = (chattering_frequency(&t, &sine(&t, 1.0, 1.0, f, 0.2)).expect("ok") - f).abs();
        assert!(err < 0.5 * bin, "{periods} periods: {} bin", err / bin);
    }
    // Two tones: the larger; 1e-300 V: no underflow.
    let two: Vec<f64> = sine(&t, 0.0, 0.3, 55.5, 0.0)
        .iter()
        .zip(sine(&t, 0.0, 1.0, 733.3, 0.0))
        .map(|(a, b)| 1e-300 * (a + b))
        .collect();
    let f = chattering_frequency(&t, &two).expect("ok");
    assert!((f - 733.3).abs() < 0.01 * bin, "{f}");
    assert_eq!(
        chattering_frequency(&t, &vec![4.2; n]),
        Err(MetricError::NotReached("a spectral peak: it is constant"))
    );
}

#[test]
fn std_dev_and_rms_of_a_sine_on_a_constant() {
    let (c, a) = (6.0, 2.5);
    let t = grid(1e-4, 40_000); // 50 Hz: 200 whole periods
    let u = sine(&t, c, a, 50.0, 0.7);
    close(std_dev(&u).expect("ok"), a / SQRT_2, 1e-12);
    close(rms(&u).expect("ok"), (c * c + a * a / 2.0).sqrt(), 1e-12);
    // 3 samples a period is enough for the closed forms.
    let u3: Vec<f64> = (0..300)
        .map(|k| c + a * (2.0 * PI * k as f64 / 3.0 + 0.2).sin())
        .collect();
    close(std_dev(&u3).expect("ok"), a / SQRT_2, 1e-12);
    close(rms(&u3).expect("ok"), (c * c + a * a / 2.0).sqrt(), 1e-12);
    // Squares that overflow or underflow f64 do not matter.
    let big: Vec<f64> = u.iter().map(|v| v * 1e300).collect();
    close(std_dev(&big).expect("ok"), 1e300 * a / SQRT_2, 1e-12);
    let tiny = sine(&t, 0.0, 1e-300, 50.0, 0.7);
    close(rms(&tiny).expect("ok"), 1e-300 / SQRT_2, 1e-12);
    assert_eq!(std_dev(&[3.0, 3.0]), Ok(0.0));
    assert_eq!(rms(&[0.0, 0.0, 0.0]), Ok(0.0));
}

#[test]
fn steady_window_is_the_last_fraction() {
    let t: Vec<f64> = (0..=10).map(f64::from).collect();
    assert_eq!(steady_window(&t, DEFAULT_WINDOW_FRACTION), Ok(6..11));
    assert_eq!(steady_window(&t, 1.0), Ok(0..11));
    assert_eq!(steady_window(&t, 0.25), Ok(8..11));
    let bad = Err(MetricError::BadParameter("fraction"));
    assert_eq!(steady_window(&t, 0.05), bad, "one sample");
    assert_eq!(steady_window(&t, 0.0), bad);
    assert_eq!(steady_window(&t, -0.4), bad);
    assert_eq!(steady_window(&t, 1.01), bad);
    assert_eq!(
        steady_window(&t, f64::NAN),
        Err(MetricError::NonFinite("fraction"))
    );
    assert_eq!(steady_window(&[], 0.4), Err(MetricError::Empty("t")));
    assert_eq!(steady_window(&[1.0], 0.4), Err(MetricError::Empty("t")));
    assert_eq!(
        steady_window(&[0.0, f64::INFINITY], 0.4),
        Err(MetricError::NonFinite("t"))
    );
    assert_eq!(
        steady_window(&[0.0, 2.0, 1.0], 0.4),
        Err(MetricError::NotMonotonic("t"))
    );
}

#[test]
fn defaults() {
    assert_eq!(DEFAULT_WINDOW_FRACTION, 0.4);
    assert_eq!(DEFAULT_CUTOFF_HZ, 50.0);
    // Above the designed loop's bandwidth, omega_s = 160 rad/s.
    const { assert!(DEFAULT_CUTOFF_HZ > 160.0 / (2.0 * PI)) };
}

#[test]
fn typed_errors() {
    use MetricError::*;
    let t = grid(1e-3, 100);
    let u = sine(&t, 1.0, 1.0, 50.0, 0.0);
    type Two = fn(&[f64], &[f64]) -> R;
    let two: [(&str, Two); 3] = [
        ("chattering_index", chattering_index),
        ("rms_above_cutoff", |t, u| rms_above_cutoff(t, u, 50.0)),
        ("chattering_frequency", chattering_frequency),
    ];
    let mut u_nan = u.clone();
    u_nan[40] = f64::NAN;
    let mut t_inf = t.clone();
    t_inf[99] = f64::INFINITY;
    let mut t_back = t.clone();
    t_back[50] = t_back[49];
    for (name, f) in two {
        assert_eq!(f(&[], &[]), Err(Empty("t")), "{name}");
        assert_eq!(f(&t[..1], &u[..1]), Err(Empty("t")), "{name}");
        assert_eq!(f(&t, &u[..1]), Err(Empty("u")), "{name}");
        assert_eq!(
            f(&t, &u[..99]),
            Err(LengthMismatch { a: "t", b: "u" }),
            "{name}"
        );
        assert_eq!(f(&t, &u_nan), Err(NonFinite("u")), "{name}");
        assert_eq!(f(&t_inf, &u), Err(NonFinite("t")), "{name}");
        assert_eq!(f(&t_back, &u), Err(NotMonotonic("t")), "{name}");
    }
    // Non-uniform t: the spectral metrics only.
    let mut t_gap = t.clone();
    t_gap.remove(30); // a missing sample
    let u_gap = &u[..99];
    assert_eq!(rms_above_cutoff(&t_gap, u_gap, 50.0), Err(NotUniform("t")));
    assert_eq!(chattering_frequency(&t_gap, u_gap), Err(NotUniform("t")));
    assert!(chattering_index(&t_gap, u_gap).is_ok());
    let jitter: Vec<f64> = t
        .iter()
        .enumerate()
        .map(|(k, &t)| t + if k == 7 { 1e-3 * 1e-5 } else { 0.0 })
        .collect();
    assert_eq!(chattering_frequency(&jitter, &u), Err(NotUniform("t")));
    // A time summed step by step is uniform to far better than UNIFORM_RTOL.
    let mut acc = vec![0.0f64; 100_000];
    for k in 1..acc.len() {
        acc[k] = acc[k - 1] + 1e-4;
    }
    let u_acc = sine(&acc, 0.0, 1.0, 100.0, 0.0);
    close(chattering_frequency(&acc, &u_acc).expect("ok"), 100.0, 1e-6);
    const { assert!(UNIFORM_RTOL > 0.0 && UNIFORM_RTOL < 1e-3) };
    // The cutoff: finite, >= 0, below Nyquist (500 Hz here).
    assert_eq!(
        rms_above_cutoff(&t, &u, f64::NAN),
        Err(NonFinite("cutoff_hz"))
    );
    assert_eq!(
        rms_above_cutoff(&t, &u, -1.0),
        Err(BadParameter("cutoff_hz"))
    );
    assert_eq!(
        rms_above_cutoff(&t, &u, 500.0),
        Err(BadParameter("cutoff_hz"))
    );
    assert!(rms_above_cutoff(&t, &u, 499.0).is_ok());
    assert!(matches!(
        chattering_frequency(&t, &[2.0; 100]),
        Err(NotReached(_))
    ));
    assert_eq!(std_dev(&[]), Err(Empty("u")));
    assert_eq!(std_dev(&[1.0]), Err(Empty("u")));
    assert_eq!(std_dev(&[1.0, f64::NAN]), Err(NonFinite("u")));
    assert_eq!(rms(&[2.0]), Err(Empty("x")));
    assert_eq!(rms(&[f64::NEG_INFINITY, 1.0]), Err(NonFinite("x")));
    assert!(NotUniform("t").to_string().contains("`t`"));
}

fn bits(r: R) -> Result<u64, MetricError> {
    r.map(f64::to_bits)
}

/// `ChatteringMetrics::compute` equals the single functions on the steady
/// window, field by field, bit for bit.
fn same_as_separate(
    t: &[f64],
    u: &[f64],
    s: &[f64],
    fraction: f64,
    cutoff: f64,
) -> ChatteringMetrics {
    let m = ChatteringMetrics::compute(t, u, s, fraction, cutoff, Default::default());
    let want: [R; 5] = match steady_window(t, fraction) {
        Err(e) => [Err(e); 5],
        Ok(w) => {
            let mismatch = |b| Err(MetricError::LengthMismatch { a: "t", b });
            let (tw, uw) = (&t[w.clone()], u.get(w.clone()));
            let u_fields = match uw {
                Some(uw) if u.len() == t.len() => [
                    chattering_index(tw, uw),
                    rms_above_cutoff(tw, uw, cutoff),
                    chattering_frequency(tw, uw),
                    std_dev(uw),
                ],
                _ => [mismatch("u"); 4],
            };
            let rms_s = match s.get(w) {
                Some(sw) if s.len() == t.len() => rms(sw),
                _ => mismatch("s"),
            };
            [u_fields[0], u_fields[1], u_fields[2], u_fields[3], rms_s]
        }
    };
    let got = [
        m.chattering_index,
        m.rms_above_cutoff,
        m.chattering_frequency,
        m.std_u,
        m.rms_s,
    ];
    for (k, (g, w)) in got.into_iter().zip(want).enumerate() {
        assert_eq!(bits(g), bits(w), "field {k}");
    }
    m
}

#[test]
fn chattering_metrics_equal_the_single_functions() {
    // A step-like run at 10 kHz for 2 s: a transient, a 12 Hz tracking
    // ripple and a 310 Hz chattering of 0.8 V; the window's last 0.8 s
    // holds whole periods of both (8000 samples).
    let n = 20_000;
    let t = grid(1e-4, n);
    let u: Vec<f64> = t
        .iter()
        .map(|&t| {
            6.0 + 6.0 * (-t / 0.02).exp()
                + 0.3 * (2.0 * PI * 12.5 * t).sin()
                + 0.8 * (2.0 * PI * 310.0 * t).sin()
        })
        .collect();
    let s: Vec<f64> = t
        .iter()
        .map(|&t| 5.0 * (-t / 0.03).exp() + 0.01 * (2.0 * PI * 310.0 * t).cos())
        .collect();
    let (fr, cut) = (DEFAULT_WINDOW_FRACTION, DEFAULT_CUTOFF_HZ);
    let w = steady_window(&t, fr).expect("ok");
    assert_eq!(w, 12_000..n);
    let m = same_as_separate(&t, &u, &s, fr, cut);
    close(m.rms_above_cutoff.expect("ok"), 0.8 / SQRT_2, 1e-6);
    close(m.chattering_frequency.expect("ok"), 310.0, 1e-6);
    close(
        m.std_u.expect("ok"),
        (0.3f64.powi(2) + 0.8f64.powi(2)).sqrt() / SQRT_2,
        1e-3,
    );
    close(m.rms_s.expect("ok"), 0.01 / SQRT_2, 1e-3);
    // The chattering's 4 A f (sampled 32.3 times a period: cos(pi/32) at
    // worst); the ripple's slope is 66 times smaller and averages out.
    close(m.chattering_index.expect("ok"), 4.0 * 0.8 * 310.0, 6e-3);
    // Other windows and cutoffs.
    same_as_separate(&t, &u, &s, 1.0, cut);
    same_as_separate(&t, &u, &s, 0.123, 400.0);
    same_as_separate(&t, &u, &s, fr, 0.0);
    // Bad parameters: the window's error everywhere, or the cutoff's.
    same_as_separate(&t, &u, &s, 0.0, cut);
    same_as_separate(&t, &u, &s, f64::NAN, cut);
    same_as_separate(&t, &u, &s, 1e-9, cut);
    let m = same_as_separate(&t, &u, &s, fr, -5.0);
    assert!(m.chattering_index.is_ok() && m.rms_above_cutoff.is_err());
    same_as_separate(&t, &u, &s, fr, 5000.0);
    // Bad t: NaN, not increasing, short, non-uniform inside the window only
    // or outside it only.
    let mut tb = t.clone();
    tb[5] = f64::NAN;
    same_as_separate(&tb, &u, &s, fr, cut);
    tb[5] = tb[4];
    same_as_separate(&tb, &u, &s, fr, cut);
    same_as_separate(&t[..1], &u[..1], &s[..1], fr, cut);
    let mut tj = t.clone();
    tj[15_000] += 1e-6;
    let m = same_as_separate(&tj, &u, &s, fr, cut);
    assert_eq!(m.chattering_frequency, Err(MetricError::NotUniform("t")));
    assert!(m.chattering_index.is_ok());
    tj[15_000] = t[15_000];
    tj[100] += 1e-6;
    let m = same_as_separate(&tj, &u, &s, fr, cut);
    assert!(m.chattering_frequency.is_ok(), "outside the window");
    // Bad u or s: NaN in the window or before it, lengths, constant.
    let mut ub = u.clone();
    ub[19_000] = f64::INFINITY;
    same_as_separate(&t, &ub, &s, fr, cut);
    ub[19_000] = u[19_000];
    ub[10] = f64::NAN;
    let m = same_as_separate(&t, &ub, &s, fr, cut);
    assert!(m.chattering_index.is_ok(), "before the window");
    let mut sb = s.clone();
    sb[n - 1] = f64::NAN;
    let m = same_as_separate(&t, &u, &sb, fr, cut);
    assert_eq!(m.rms_s, Err(MetricError::NonFinite("x")));
    same_as_separate(&t, &u[..n - 1], &s, fr, cut);
    same_as_separate(&t, &u, &s[..100], fr, cut);
    let m = same_as_separate(&t, &vec![3.0; n], &s, fr, cut);
    assert!(matches!(
        m.chattering_frequency,
        Err(MetricError::NotReached(_))
    ));
    assert_eq!(m.rms_above_cutoff, Ok(0.0));
}

/// Linear detrending: a ramp leaves nothing above the cutoff (where the
/// mean-removed spectrum counts its sawtooth at every harmonic), a sine on
/// a ramp leaves the sine's RMS (less at most a relative `6 / (pi^2 m^2)`
/// above the cutoff, the part that correlates with `t`, `m` periods) and
/// its frequency; without a ramp both detrendings agree on the sine to
/// that fraction.
#[test]
fn linear_detrend_removes_a_drift_not_a_tone() {
    let (h, n) = (1e-4, 2000);
    let t = grid(h, n);
    let spectral = |u: &[f64], d: Detrend| {
        let s = Series::new(&t, "u", u)
            .unwrap()
            .uniform()
            .unwrap()
            .detrended(d);
        (s.rms_above_cutoff(50.0).unwrap(), s.chattering_frequency())
    };
    let ramp: Vec<f64> = t.iter().map(|&t| 1.5 + 3e-3 * t).collect();
    let (mean, _) = spectral(&ramp, Detrend::Mean);
    let (linear, _) = spectral(&ramp, Detrend::Linear);
    assert!(mean > 1e-6, "the sawtooth of a ramp: {mean:e}");
    assert!(linear <= 1e-15, "a ramp, linear trend removed: {linear:e}");
    // 40 periods of 200 Hz over the 0.2 s window
    let (a, f, m) = (0.01, 200.0, 40.0);
    let removed = 6.0 / (PI * PI * m * m);
    let tone: Vec<f64> = t
        .iter()
        .map(|&t| 1.5 + 3e-3 * t + a * (2.0 * PI * f * t).sin())
        .collect();
    let (rms, freq) = spectral(&tone, Detrend::Linear);
    let want = a / SQRT_2;
    assert!((rms / want - 1.0).abs() <= removed, "{rms} against {want}");
    assert!(
        (freq.unwrap() - f).abs() <= 0.01 / (n as f64 * h),
        "{freq:?}"
    );
    let pure: Vec<f64> = t.iter().map(|&t| a * (2.0 * PI * f * t).sin()).collect();
    let (m_rms, _) = spectral(&pure, Detrend::Mean);
    let (l_rms, _) = spectral(&pure, Detrend::Linear);
    assert!((m_rms / want - 1.0).abs() <= 1e-12);
    assert!((l_rms / m_rms - 1.0).abs() <= removed);
    assert_eq!(Detrend::from_name("linear"), Some(Detrend::Linear));
    assert_eq!(
        Detrend::from_name(Detrend::Mean.name()),
        Some(Detrend::Mean)
    );
    assert_eq!(Detrend::from_name("quadratic"), None);
}
