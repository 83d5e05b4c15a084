//! Tests of the encoder observers against closed forms: the error decay
//! rate of the placed poles, the quantisation noise predicted by the
//! observer's covariance, wrap-around, glitches and the wrapper.

use super::count_observer::CountObserver;
use super::*;
use crate::controller::pid::{Pid, PidConfig};
use crate::design::Design;
use crate::model::NominalModel;

/// The paper's model driven by a constant `u` from rest, in closed form:
/// speed (krpm) and shaft position (revolutions) at time `t`, with a
/// constant lumped disturbance `d` (krpm/s^2) acting as well.
fn closed_form(m: &NominalModel<f64>, u: f64, d: f64, t: f64) -> (f64, f64) {
    let (p1, p2, im) = m.poles();
    assert_eq!(im, 0.0);
    let gain = (m.cn * u + d) / m.bn; // krpm
    let y = gain * (1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2));
    let integral = gain
        * (t + (p2 / p1 * ((p1 * t).exp() - 1.0) - p1 / p2 * ((p2 * t).exp() - 1.0)) / (p1 - p2));
    // krpm * s -> revolutions: 1 krpm = 1000/60 rev/s
    (y, integral * crate::RPM_PER_UNIT / 60.0)
}

fn count_of(rev: f64, cpr: u32) -> u32 {
    (rev * f64::from(cpr)).floor() as i64 as u32
}

/// The error of a linear observer on an exact model obeys the linear
/// recurrence of its characteristic polynomial, `(z - p)^N` as designed,
/// and so does the error taken every `m` samples, with `p^m`. Fit
/// `e[k+N m] = sum_j a_j e[k+j m]` by least squares over the recorded
/// errors and return the mean of the fitted poles, `(a_(N-1) / N)^(1/m)`
/// (the sum of the roots is the next-to-leading coefficient). A stride of
/// about one time constant keeps the fit well conditioned.
#[allow(clippy::needless_range_loop)] // normal equations, indexed as written
fn fitted_pole<const N: usize>(errors: &[f64], m: usize) -> f64 {
    let mut ata = [[0.0; N]; N];
    let mut atb = [0.0; N];
    for k in 0..errors.len() - N * m {
        let w = |j: usize| errors[k + j * m];
        for i in 0..N {
            for j in 0..N {
                ata[i][j] += w(i) * w(j);
            }
            atb[i] += w(i) * w(N);
        }
    }
    let a = linalg::solve(&ata, &atb).expect("well-posed fit");
    (a[N - 1] / N as f64).powf(1.0 / m as f64)
}

/// The set-up of the decay tests: the two observers on an encoder so
/// finely resolved that the quantisation is negligible, at the sample
/// period `dt` and the bandwidth `bw`, and the one under test
/// (`model_based`). The model-based observer watches the paper's model
/// driven by a constant command `u` from rest (closed form) and is told
/// `u` after each count; the tracking observer, whose model is a constant
/// acceleration, watches a shaft accelerating at `RAMP_ACC` from
/// `RAMP_V0`.
struct Either {
    model_based: bool,
    m: NominalModel<f64>,
    enc: Encoder,
    dt: f64,
    u: f64,
    model_obs: ModelObserver<f64>,
    track: TrackingObserver<f64>,
}

/// Initial speed (krpm) and acceleration (krpm/s) of the tracking
/// observer's motion in `Either`.
const RAMP_V0: f64 = 0.2;
const RAMP_ACC: f64 = 3.0;

impl Either {
    fn new(bw: f64, model_based: bool) -> Self {
        let m = NominalModel::<f64>::paper();
        let dt = 1e-4;
        let enc = Encoder::new(1 << 24, 32).unwrap();
        Either {
            model_based,
            m,
            enc,
            dt,
            u: 2.0,
            model_obs: ModelObserver::new(&m, enc, dt, bw).unwrap(),
            track: TrackingObserver::new(enc, dt, bw)
                .unwrap()
                .without_dead_band(),
        }
    }

    /// The watched motion at `t`: speed (krpm), position (rev).
    fn motion(&self, t: f64) -> (f64, f64) {
        let (v0, acc) = (RAMP_V0, RAMP_ACC);
        if self.model_based {
            closed_form(&self.m, self.u, 0.0, t)
        } else {
            (v0 + acc * t, (v0 * t + 0.5 * acc * t * t) * 1000.0 / 60.0)
        }
    }

    /// Starts the observer under test at the count of `t = 0` with a
    /// speed error of 0.5 krpm.
    fn start(&mut self) {
        let (y0, th0) = self.motion(0.0);
        let count = count_of(th0, self.enc.cpr);
        if self.model_based {
            self.model_obs.init(count, y0 + 0.5);
            self.model_obs.apply(self.u);
        } else {
            self.track.init(count, y0 + 0.5);
        }
    }

    /// Updates the observer under test with the count of sample `k`:
    /// its estimate and the true speed.
    fn update(&mut self, k: i32) -> (Estimate<f64>, f64) {
        let (y, th) = self.motion(f64::from(k) * self.dt);
        let count = count_of(th, self.enc.cpr);
        let est = if self.model_based {
            let e = self.model_obs.update(count);
            self.model_obs.apply(self.u);
            e
        } else {
            self.track.update(count)
        };
        (est, y)
    }
}

/// Asserts that the recorded `errors` decay at the designed rate
/// `-bw dt` per sample (fitted within 1 %, over a stride of one time
/// constant); the model-based observer's error obeys a fourth-order
/// recurrence, the tracking observer's a third-order one.
fn assert_designed_rate(errors: &[f64], bw: f64, dt: f64, model_based: bool, what: &str) {
    let stride = (1.0 / (bw * dt)).round() as usize;
    let pole = if model_based {
        fitted_pole::<4>(errors, stride)
    } else {
        fitted_pole::<3>(errors, stride)
    };
    let (rate, want) = (pole.ln(), -bw * dt);
    assert!(
        (rate / want - 1.0).abs() < 0.01,
        "{what} model {model_based}: fitted {rate} per sample, designed {want}"
    );
}

/// On the exact model, with a position so finely resolved that the
/// quantisation is negligible, a wrong initial speed decays at the
/// designed rate `-bandwidth dt` per sample (fitted within 1 %), and the
/// estimates converge to the true motion. The model-based observer
/// watches the paper's model driven by a constant command (closed form);
/// the tracking observer, whose model is a constant acceleration, watches
/// a shaft under constant acceleration.
#[test]
fn error_decays_at_the_designed_rate() {
    for (bw, model_based) in [
        (300.0, true),
        (1000.0, true),
        (300.0, false),
        (1000.0, false),
    ] {
        let mut obs = Either::new(bw, model_based);
        let dt = obs.dt;
        obs.start();
        let mut errors = Vec::new();
        let mut last = (Estimate::default(), 0.0);
        for k in 1..4000 {
            let (est, y) = obs.update(k);
            // From 1 to 12 time constants: the error stands far above the
            // quantisation of the count throughout.
            let kk = k as f64 * bw * dt;
            if (1.0..12.0).contains(&kk) {
                errors.push(est.y - y);
            }
            last = (est, y);
        }
        assert_designed_rate(&errors, bw, dt, model_based, &format!("bw {bw}"));
        let (est, y) = last;
        assert!((est.y - y).abs() < 1e-6, "{est:?} vs {y}");
        if model_based {
            // D is 0; its estimate carries the count quantisation / dt^3
            assert!(est.d.abs() < 0.5, "{est:?}");
        } else {
            assert!((est.y_dot - RAMP_ACC).abs() < 1e-3, "{est:?}");
        }
    }
}

/// A constant disturbance the model does not know (a load, friction):
/// the disturbance state takes it up, the speed estimate is unbiased and
/// `Estimate::d` converges to it.
#[test]
fn disturbance_state_removes_the_bias() {
    let m = NominalModel::<f64>::paper();
    let dt = 1e-4;
    let enc = Encoder::new(1 << 20, 32).unwrap();
    let mut obs = ModelObserver::new(&m, enc, dt, 320.0).unwrap();
    let (u, d) = (3.0, -400.0);
    obs.init(0, 0.0);
    obs.apply(u);
    let mut last = Estimate::default();
    for k in 1..6000 {
        let (_, th) = closed_form(&m, u, d, k as f64 * dt);
        last = obs.update(count_of(th, enc.cpr));
        obs.apply(u);
    }
    let (y, _) = closed_form(&m, u, d, 5999.0 * dt);
    assert!((last.y - y).abs() < 1e-4, "{last:?} vs {y}");
    assert!((last.d - d).abs() < 1.0, "{last:?}");
}

/// The steady-state covariance of the error `e[k] = A e[k-1] - L n[k]`,
/// `A = (I - L H) F`, for white measurement noise of variance `var`:
/// `P = sum_j A^j L L^T (A^j)^T var`.
fn predicted_speed_std(f: &[[f64; 3]; 3], l: &[f64; 3], var: f64) -> f64 {
    let mut a = *f;
    for j in 0..3 {
        for i in 0..3 {
            a[i][j] = f[i][j] - l[i] * f[0][j];
        }
    }
    let mut v = *l;
    let mut p11 = 0.0;
    for _ in 0..200_000 {
        p11 += v[1] * v[1] * var;
        v = linalg::mul_vec(&a, &v);
    }
    p11.sqrt()
}

/// Quantised counts at a constant speed whose fractional count per sample
/// is irrational: the speed estimate's noise agrees with the prediction
/// of uniform quantisation noise (variance 1/12 count^2) through the
/// observer within a factor of 2.
#[test]
fn quantisation_noise_as_predicted() {
    let dt = 1e-4;
    let enc = Encoder::new(65_536, 16).unwrap();
    let speed = 109.0 + core::f64::consts::SQRT_2 * 0.37; // counts per sample
    for bw in [300.0, 1000.0, 3000.0] {
        let mut obs = TrackingObserver::<f64>::new(enc, dt, bw).unwrap();
        let chain = [[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]];
        let l = obs.gains();
        let want = predicted_speed_std(&chain, &l, 1.0 / 12.0) * enc.speed_resolution(dt);
        obs.init(0, speed * enc.speed_resolution(dt));
        let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
        for k in 1..200_000u32 {
            let est = obs.update((f64::from(k) * speed).floor() as u64 as u32);
            if k > 20_000 {
                let e = est.y - speed * enc.speed_resolution(dt);
                sum += e;
                sum2 += e * e;
                n += 1.0;
            }
        }
        let mean = sum / n;
        let got = (sum2 / n - mean * mean).sqrt();
        assert!(
            got < 2.0 * want && got > 0.5 * want,
            "bw {bw}: std {got} krpm, predicted {want}"
        );
        // unbiased: the mean error is a small fraction of one count per sample
        assert!(mean.abs() < 0.05 * enc.speed_resolution(dt), "{mean}");
    }
}

/// A 16-bit counter that wraps many times gives exactly the estimates of
/// a 32-bit one, forwards and in reverse.
#[test]
fn counter_wraps() {
    let dt = 2e-4;
    for speed in [1234.567, -987.25] {
        let e16 = Encoder::new(8192, 16).unwrap();
        let e32 = Encoder::new(8192, 32).unwrap();
        let d = Design::<f64>::paper();
        let mut a = ModelObserver::new(&d.spec.model, e16, dt, 300.0).unwrap();
        let mut b = ModelObserver::new(&d.spec.model, e32, dt, 300.0).unwrap();
        let mut c = TrackingObserver::new(e16, dt, 1000.0).unwrap();
        let mut e = TrackingObserver::new(e32, dt, 1000.0).unwrap();
        for k in 0..20_000u32 {
            let n = (f64::from(k) * speed).floor() as i64 as u32;
            let (x, y) = (a.update(n & 0xFFFF), b.update(n));
            assert_eq!(x, y, "sample {k}");
            a.apply(1.0);
            b.apply(1.0);
            assert_eq!(c.update(n & 0xFFFF), e.update(n));
        }
        assert!(a.estimate().y * speed > 0.0);
    }
}

/// A counter of any modulus (an auto-reload register) that wraps many
/// times gives exactly the estimates of a 32-bit one, forwards and in
/// reverse, through `init` too; a modulus that is a power of two is the
/// counter of that width, bit for bit.
#[test]
fn counter_of_any_modulus_wraps() {
    let dt = 2e-4;
    let d = Design::<f64>::paper();
    let e32 = Encoder::new(4000, 32).unwrap();
    for modulus in [4000u32, 4001, 8191, 12_000, 65_536] {
        let en = Encoder::new(4000, 16).unwrap().modulo(modulus).unwrap();
        // counts per sample, the shaft accelerating from rest would lag
        // by more than half the counter at ten times these
        for speed in [123.4567, -98.725, 0.3] {
            let krpm = speed * en.speed_resolution(dt);
            let mut a = ModelObserver::new(&d.spec.model, en, dt, 300.0).unwrap();
            let mut b = ModelObserver::new(&d.spec.model, e32, dt, 300.0).unwrap();
            let mut c = TrackingObserver::new(en, dt, 1000.0).unwrap();
            let mut e = TrackingObserver::new(e32, dt, 1000.0).unwrap();
            for k in 0..20_000u32 {
                let n = (f64::from(k) * speed).floor() as i64;
                let wrapped = n.rem_euclid(i64::from(modulus)) as u32;
                if k == 5000 {
                    a.init(wrapped, krpm);
                    b.init(n as u32, krpm);
                }
                let (x, y) = (a.update(wrapped), b.update(n as u32));
                assert_eq!(x, y, "modulus {modulus}, speed {speed}, sample {k}");
                a.apply(1.0);
                b.apply(1.0);
                assert_eq!(c.update(wrapped), e.update(n as u32), "{modulus} {k}");
            }
        }
    }
    let e16 = Encoder::new(4000, 16).unwrap();
    let en = e16.modulo(65_536).unwrap();
    let a = ModelObserver::new(&d.spec.model, en, dt, 300.0).unwrap();
    let b = ModelObserver::new(&d.spec.model, e16, dt, 300.0).unwrap();
    assert_eq!(a.core, b.core);
}

/// A raw value at or beyond the counter's modulus is no count: before the
/// first valid count it starts nothing, later the observer takes the
/// count its prediction expects (the estimates stay finite and follow
/// the shaft).
#[test]
fn a_value_beyond_the_modulus_is_no_count() {
    let dt = 1e-4;
    let d = Design::<f64>::paper();
    let en = Encoder::with_modulus(4000, 4000).unwrap();
    let mut a = ModelObserver::new(&d.spec.model, en, dt, 300.0).unwrap();
    let mut t = TrackingObserver::new(en, dt, 1000.0).unwrap();
    a.init(4000, 1.0);
    assert!(!a.is_started());
    for bad in [4000, u32::MAX] {
        assert_eq!(a.update(bad), Estimate::default());
        assert_eq!(t.update(bad), Estimate::default());
        assert!(!a.is_started() && !t.is_started());
    }
    // 1 krpm at 10 kHz: 6.667 counts per sample
    let speed = 4000.0 * 1000.0 / 60.0 * dt;
    let mut k_bad = 0;
    for k in 0..30_000u32 {
        let n = (f64::from(k) * speed).floor() as i64;
        let raw = if k % 97 == 50 {
            k_bad += 1;
            4000 + k
        } else {
            n.rem_euclid(4000) as u32
        };
        let x = a.update(raw);
        let y = t.update(raw);
        assert!(x.y.is_finite() && x.y_dot.is_finite() && x.d.is_finite());
        assert!(y.y.is_finite());
        a.apply(0.0);
    }
    assert!(k_bad > 300);
    assert!((t.estimate().y - 1.0).abs() < 0.02, "{:?}", t.estimate());
    assert!(a.estimate().y > 0.5, "{:?}", a.estimate());
    let (anchor, _) = a.core.position_counts();
    assert!(anchor < 4000);
}

/// A power-of-two modulus below the register's width refuses the values
/// at or beyond it too (a mask would read 65536 as the count 0); at the
/// register's width it is the mask, whose register holds no such value.
#[test]
fn a_power_of_two_modulus_below_the_width_is_a_modulus() {
    let d = Design::<f64>::paper();
    let en = Encoder::with_modulus(65_536, 65_536).unwrap();
    let mut m = ModelObserver::designed(&d, en).unwrap();
    let mut t = TrackingObserver::new(en, 1e-4, 1000.0).unwrap();
    for bad in [65_536, 65_537, u32::MAX] {
        assert_eq!(m.update(bad), Estimate::default());
        assert_eq!(t.update(bad), Estimate::default());
        assert!(!m.is_started() && !t.is_started());
    }
    assert_eq!(en.difference(65_536, 0), None);
    assert_eq!(en.difference(1, 65_535), Some(2));
    m.update(0);
    assert!(m.is_started());
    let limits = crate::observer::Limits::designed(&d, en).unwrap();
    let mut s = crate::observer::Supervisor::new(limits, en).unwrap();
    assert_eq!(s.count(65_536, 0.0), 65_536);
}

/// A glitch of any size gives finite estimates, and its effect decays:
/// 2000 samples later the estimate is back within 1e-9 krpm of the
/// glitch-free run.
#[test]
fn glitches_decay() {
    let dt = 1e-4;
    let enc = Encoder::new(65_536, 32).unwrap();
    for glitch in [1u32 << 31, u32::MAX, 12_345, 3] {
        let mut clean = TrackingObserver::<f64>::new(enc, dt, 1000.0).unwrap();
        let mut hit = clean;
        let mut mclean = ModelObserver::<f32>::designed(&Design::paper(), enc).unwrap();
        let mut mhit = mclean;
        for k in 0..5000u32 {
            let n = k.wrapping_mul(37);
            let bad = if k == 1000 { n.wrapping_add(glitch) } else { n };
            let (a, b) = (clean.update(n), hit.update(bad));
            let (c, d) = (mclean.update(n), mhit.update(bad));
            for v in [a.y, a.y_dot, b.y, b.y_dot] {
                assert!(v.is_finite());
            }
            for v in [c.y, c.y_dot, c.d, d.y, d.y_dot, d.d] {
                assert!(v.is_finite());
            }
            if k == 4999 {
                assert!((a.y - b.y).abs() < 1e-9, "{glitch}: {a:?} {b:?}");
                assert!((c.y - d.y).abs() < 1e-3, "{glitch}: {c:?} {d:?}");
            }
        }
    }
}

/// A finite command no drive can apply (beyond the one that alone would
/// change the speed by the innovation limit within one sample) is a fault
/// like a non-finite one: taken as 0 V, so the estimates stay finite and
/// equal those of a run given 0 V there; a command within the limit is
/// integrated.
#[test]
fn absurd_commands_are_taken_as_zero() {
    let d = Design::<f64>::paper();
    let enc = Encoder::new(65_536, 16).unwrap();
    let base = ModelObserver::<f64>::designed(&d, enc).unwrap();
    let limit = base.core.u_limit();
    // the paper's model at 10 kHz through 65,536 counts per revolution:
    // 1 V changes the speed by 3.5e-4 counts per sample within a sample,
    // the limit is 32,768 counts per sample
    assert!((limit / 9.352e7 - 1.0).abs() < 1e-3, "{limit}");
    for absurd in [1e308, -1e308, f64::MAX, 1.01 * limit] {
        let (mut hit, mut zero) = (base, base);
        for k in 0..3000u32 {
            let n = k / 10;
            let (a, b) = (hit.update(n), zero.update(n));
            for v in [a.y, a.y_dot, a.d] {
                assert!(v.is_finite(), "{absurd}: {a:?}");
            }
            assert_eq!(a, b, "{absurd} at {k}");
            hit.apply(if k == 1000 { absurd } else { 1.0 });
            zero.apply(if k == 1000 { 0.0 } else { 1.0 });
        }
    }
    // within the limit the command counts, in proportion
    let (mut one, mut near) = (base, base);
    one.update(0);
    near.update(0);
    one.apply(1.0);
    near.apply(0.99 * limit);
    let (a, b) = (one.update(0), near.update(0));
    assert!(
        (b.y_dot / a.y_dot / (0.99 * limit) - 1.0).abs() < 1e-9,
        "{a:?} {b:?}"
    );
    // f32: the largest finite command as well
    let mut f = ModelObserver::<f32>::designed(&Design::paper(), enc).unwrap();
    let mut g = f;
    f.update(0);
    g.update(0);
    f.apply(f32::MAX);
    g.apply(0.0);
    assert_eq!(f.update(1), g.update(1));
    // the tracking observer ignores the command, absurd or not
    let mut t = TrackingObserver::<f64>::new(enc, 1e-4, 1000.0).unwrap();
    let mut u = t;
    t.update(0);
    u.update(0);
    t.apply(1e308);
    u.apply(-3.0);
    assert_eq!(t.update(1), u.update(1));
}

#[test]
fn standstill_dead_band() {
    let enc = Encoder::new(4096, 16).unwrap();
    let mut obs = TrackingObserver::<f32>::new(enc, 1e-4, 1000.0).unwrap();
    assert!(obs.dead_band() > 0.0);
    // a shaft at rest on an edge: the count flickers between 100 and 101
    let mut max = 0.0_f32;
    for k in 0..10_000u32 {
        let e = obs.update(100 + (k % 3 == 0) as u32);
        if k > 2000 {
            max = max.max(e.y.abs());
        }
    }
    assert_eq!(max, 0.0);
    let mut raw = obs.without_dead_band();
    raw.reset();
    let mut max = 0.0_f32;
    for k in 0..10_000u32 {
        let e = raw.update(100 + (k % 3 == 0) as u32);
        if k > 2000 {
            max = max.max(e.y.abs());
        }
    }
    assert!(max > 0.0);
}

#[test]
fn f32_agrees_with_f64() {
    let d32 = Design::<f32>::paper();
    let d64 = Design::<f64>::paper();
    let enc = Encoder::new(65_536, 16).unwrap();
    let mut a = ModelObserver::designed(&d32, enc).unwrap();
    let mut b = ModelObserver::designed(&d64, enc).unwrap();
    for k in 0..10_000u32 {
        let n = (k as f64 * (k as f64 * 0.003).min(50.0)) as u32;
        let (x, y) = (a.update(n), b.update(n));
        let u = 3.0 * (k as f64 * 1e-3).sin();
        a.apply(u as f32);
        b.apply(u);
        assert!(
            (f64::from(x.y) - y.y).abs() < 1e-4 * (1.0 + y.y.abs()),
            "{k}"
        );
    }
}

#[test]
fn invalid_parameters() {
    assert_eq!(Encoder::new(0, 16), Err(Error::NotPositive("cpr")));
    assert!(matches!(
        Encoder::new(100, 1),
        Err(Error::OutOfRange {
            name: "counter_bits",
            ..
        })
    ));
    assert!(matches!(
        Encoder::new(100, 33),
        Err(Error::OutOfRange {
            name: "counter_bits",
            ..
        })
    ));
    assert_eq!(Encoder::quadrature(2048, 16).unwrap().cpr, 8192);
    assert_eq!(Encoder::quadrature(0, 16), Err(Error::NotPositive("lines")));
    let enc = Encoder::new(1000, 32).unwrap();
    let m = NominalModel::<f64>::paper();
    assert_eq!(
        TrackingObserver::new(enc, 0.0, 100.0).unwrap_err(),
        Error::NotPositive("dt")
    );
    assert_eq!(
        TrackingObserver::new(enc, f64::NAN, 100.0).unwrap_err(),
        Error::NonFinite("dt")
    );
    assert_eq!(
        ModelObserver::new(&m, enc, 1e-4, -1.0).unwrap_err(),
        Error::NotPositive("bandwidth")
    );
    assert!(matches!(
        ModelObserver::new(&m, enc, 1e-4, 3e4),
        Err(Error::OutOfRange {
            name: "bandwidth",
            ..
        })
    ));
    assert!(matches!(
        TrackingObserver::new(enc, 1e-300_f64, 1.0),
        Err(Error::OutOfRange { name: "dt", .. })
    ));
    let bad = NominalModel {
        an: 1.0,
        bn: 1.0,
        cn: -1.0,
    };
    assert_eq!(
        ModelObserver::new(&bad, enc, 1e-4, 100.0).unwrap_err(),
        Error::NotPositive("cn")
    );
    assert!(matches!(
        ModelObserver::new(&m, enc, 100.0, 0.01),
        Err(Error::OutOfRange { name: "dt", .. })
    ));
}

/// The wrapper: sample periods checked, flags raised, a step without a
/// count passes through, `applied` reaches the observer.
#[test]
fn observed_wrapper() {
    let enc = Encoder::new(1000, 32).unwrap();
    let pid = Pid::new(PidConfig::new(2.0_f64, 0.0, 0.0, 1e-3, 12.0)).unwrap();
    let wrong = TrackingObserver::new(enc, 2e-3, 100.0).unwrap();
    assert!(matches!(
        Observed::new(pid, wrong),
        Err(Error::Inconsistent { name: "dt", .. })
    ));
    let d = Design::<f64>::paper();
    let obs = ModelObserver::new(&d.spec.model, enc, 1e-3, 100.0).unwrap();
    let mut c = Observed::new(pid, obs).unwrap();
    let r = Reference::constant(1.0);
    let out = c.step(&r, &Measurement::count(5));
    assert!(out.status.contains(Status::ESTIMATED_SPEED));
    assert!(out.status.contains(Status::ESTIMATED_DERIVATIVE));
    assert_eq!(out.e, 1.0); // the observer starts at rest
    assert_eq!(out.u, 2.0);
    // without a count: the measurement goes to the PID unchanged
    let before = c.observer;
    let out = c.step(&r, &Measurement::speed(0.25));
    assert!(!out.status.contains(Status::ESTIMATED_SPEED));
    assert_eq!(out.e, 0.75);
    assert_eq!(c.observer, before);
    // applied: the prediction uses the applied command
    let mut a = c;
    let mut b = c;
    a.applied(0.0);
    b.applied(12.0);
    let (ea, eb) = (a.observer.update(5), b.observer.update(5));
    assert!(eb.y > ea.y, "{ea:?} {eb:?}");
    // a non-finite applied command counts as 0
    let mut z = c;
    z.applied(f64::NAN);
    assert_eq!(z.observer.update(5), ea);
    c.reset();
    assert!(!c.observer.is_started());
}

/// The internal position stays in [0, 1) counts from the anchor, so its
/// precision does not erode as the shaft turns.
#[test]
fn position_stays_anchored() {
    let enc = Encoder::new(65_536, 32).unwrap();
    let f = [[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]];
    let l = linalg::current_observer_gain(&f, 0.9).unwrap();
    let mut o = CountObserver::<f32, 3>::from_f64(&enc, 1e-4, &f, &[0.0; 3], &l);
    for k in 0..100_000u32 {
        o.update(k.wrapping_mul(1_000_003));
        let (_, x) = o.position_counts();
        assert!((0.0..1.0).contains(&x), "{k}: {x}");
    }
}

/// A controller that records the reference it was given.
#[derive(Debug, Clone, Copy, Default)]
struct RefProbe {
    seen: Reference<f64>,
}

impl Controller<f64> for RefProbe {
    fn step(&mut self, r: &Reference<f64>, _m: &Measurement<f64>) -> Output<f64> {
        self.seen = *r;
        Output::default()
    }
    fn reset(&mut self) {}
    fn dt(&self) -> f64 {
        1e-4
    }
    fn u_max(&self) -> f64 {
        12.0
    }
}

/// With the feed-forward, the disturbance estimate reaches the controller
/// as the known part of `D`: `r''` lowered by `D^`; without it, `r''` as
/// given.
#[test]
fn feed_forward_passes_the_disturbance_estimate() {
    let d = Design::<f64>::paper();
    let enc = Encoder::new(1 << 20, 32).unwrap();
    let obs = ModelObserver::new(&d.spec.model, enc, 1e-4, 320.0).unwrap();
    let mut plain = Observed::new(RefProbe::default(), obs).unwrap();
    let mut ff = Observed::new(RefProbe::default(), obs)
        .unwrap()
        .with_feed_forward(true);
    assert!(!plain.feed_forward && ff.feed_forward);
    let r = Reference::new(1.0, 0.5, 7.0);
    // a shaft that does not move while 3 V are applied: the model expects
    // it to accelerate, so the observer attributes a braking D
    for k in 0..3000 {
        plain.step(&r, &Measurement::count(1000));
        ff.step(&r, &Measurement::count(1000));
        plain.applied(3.0);
        ff.applied(3.0);
        if k == 2999 {
            let est = ff.observer.estimate();
            assert!(est.d < -100.0, "{est:?}");
            assert_eq!(plain.inner.seen, r);
            assert_eq!(ff.inner.seen.r, 1.0);
            assert_eq!(ff.inner.seen.r_dot, 0.5);
            assert_eq!(ff.inner.seen.r_ddot, 7.0 - est.d);
        }
    }
}

/// A live re-tuning of the bandwidth: the observer gets the gains of one
/// built at the new bandwidth, bit for bit, keeps its estimate (no
/// restart: the next update corrects the estimate it had), and the remaining
/// error then decays at the new rate (fitted within 1 %); a bad bandwidth
/// is refused naming it, with nothing changed.
#[test]
fn bandwidth_retunes_live() {
    let (bw1, bw2, at) = (100.0, 1000.0, 100);
    for model_based in [true, false] {
        let mut obs = Either::new(bw1, model_based);
        let (m, enc, dt) = (obs.m, obs.enc, obs.dt);
        obs.start();
        let mut errors = Vec::new();
        let mut before = Estimate::<f64>::default();
        for k in 1..3000 {
            if k == at {
                if model_based {
                    let keep = obs.model_obs;
                    assert_eq!(
                        obs.model_obs.set_bandwidth(-1.0).unwrap_err().name(),
                        "bandwidth"
                    );
                    assert_eq!(obs.model_obs, keep);
                    obs.model_obs.set_bandwidth(bw2).unwrap();
                    let fresh = ModelObserver::new(&m, enc, dt, bw2).unwrap();
                    assert_eq!(obs.model_obs.gains(), fresh.gains());
                    assert_eq!(obs.model_obs.bandwidth(), bw2);
                    assert_eq!(obs.model_obs.estimate(), keep.estimate());
                } else {
                    let keep = obs.track;
                    assert_eq!(
                        obs.track.set_bandwidth(f64::NAN).unwrap_err().name(),
                        "bandwidth"
                    );
                    assert_eq!(obs.track, keep);
                    obs.track.set_bandwidth(bw2).unwrap();
                    let fresh = TrackingObserver::new(enc, dt, bw2).unwrap();
                    assert_eq!(obs.track.gains(), fresh.gains());
                    assert_eq!(obs.track.dead_band(), 0.0, "the dead-band choice is kept");
                    assert_eq!(obs.track.estimate(), keep.estimate());
                }
            }
            let (est, y) = obs.update(k);
            if k == at {
                // the error is still there to decay at the new rate
                assert!((before.y - y).abs() > 1e-3, "{before:?} at {y}");
            }
            let kk = (k - at) as f64 * bw2 * dt;
            if k >= at && (1.0..8.0).contains(&kk) {
                errors.push(est.y - y);
            }
            before = est;
        }
        assert_designed_rate(&errors, bw2, dt, model_based, "after the re-tuning:");
    }
}
