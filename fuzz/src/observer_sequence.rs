//! Arbitrary encoder count sequences (ramps at any speed and
//! acceleration, jumps, stuck counts, raw values, wrap-around of 16- and
//! 32-bit counters and others, and of counters of any modulus: the counts
//! per revolution or an arbitrary one, raw values at or beyond it
//! included), commands, set points, re-tunes, fault
//! clears, resets, enables and bus voltages fed, in f32 and f64, to
//!
//! - an encoder observer alone (`ModelObserver`, `TrackingObserver` with
//!   or without its dead band: the count observer of both);
//! - a supervised loop: `Supervised` around an `Observed` controller
//!   (PRRL, PID or super-twisting) and either observer;
//! - a `SpeedLoop` around the same.
//!
//! Contract (checked at every sample):
//!
//! - nothing panics; every estimate (`y`, `y'`, `D`) is finite (`init`
//!   at any speed included: one whose count rate is not finite starts at
//!   rest);
//! - an observer's first update after construction or `reset` gives the
//!   zero estimate (a raw value beyond a counter modulus starts nothing);
//!   `update` returns what `estimate` then reports;
//! - every command `u` is finite and within `+-u_max`, with no NaN in its
//!   breakdown; a `SpeedLoop` duty is finite and within `[-1, 1]`, the
//!   applied voltage within `+-vbus` (and `+-u_max`); a tick disabled or
//!   on a bad bus gives duty 0 (FAULT for a bad bus);
//! - a faulted step follows the default fault policy: the last good
//!   command for at most `DEFAULT_FAULT_HOLD_STEPS` consecutive faulted
//!   steps, then 0 with COASTING (counted as in [`crate::run_ops`]);
//! - a latched sensor fault stays latched, the same fault, until
//!   `clear_fault()` (or `reset()`); a step raises SENSOR_FAULT (with
//!   FAULT) exactly when a fault is latched after it;
//! - without a latched fault, a step (or enabled tick on a good bus) whose
//!   set point is finite and moderate (`|r| <= 100`, `|r'| <= 1e4`,
//!   `|r''| <= 1e6`) raises no FAULT: in particular the loop steps
//!   normally after `clear_fault()`.

use arbitrary::{self, Arbitrary, Unstructured};
use core::fmt::Debug;
use smc_core::controller::pid::PidConfig;
use smc_core::controller::super_twisting::SuperTwistingConfig;
use smc_core::{
    Controller, DEFAULT_FAULT_HOLD_STEPS, Design, Encoder, EncoderObserver, Estimate, Measurement,
    ModelObserver, NominalModel, Observed, Pid, Prrl2Smc, Real, Reference, SpeedLoop, Status,
    SuperTwisting, Supervised, Supervisor, TrackingObserver,
};

use crate::{Num, check_output};

/// Samples (counts fed) per input at most: a slow input would slow the
/// whole run.
const MAX_SAMPLES: usize = 20_000;

/// A mild scale factor `10^(b / 64)`, from `0.01` to `~98`: parameters
/// stay where the design is meaningful (the `step_sequence` target covers
/// extreme gains).
fn mild(b: i8) -> f64 {
    10f64.powf(f64::from(b) / 64.0)
}

/// How the next counts are made from the shaft's count `p` (a `u32`
/// that wraps; the counter keeps its low bits, or its value modulo a
/// counter modulus).
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Counts {
    /// `1 + n` samples at `speed` counts per sample, the speed changing
    /// by `accel` counts per sample each sample.
    Ramp { speed: i16, accel: i8, n: u8 },
    /// One sample, `p` advanced by an arbitrary amount (a counter upset).
    Jump(u32),
    /// `1 + n` samples of the same count (cable off).
    Stuck(u8),
    /// One sample of an arbitrary raw value (the shaft's count set to it;
    /// read as it is, beyond a counter modulus too).
    Raw(u32),
    /// The count set to `b` counts below the counter's wrap.
    NearWrap(u8),
    /// `1 + n` samples alternating by `d` counts (a noisy edge).
    Dither { d: i8, n: u8 },
}

/// One operation.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Op {
    /// Counts, one sample (update, step or tick) each.
    Counts(Counts),
    /// The command applied (`apply` of a bare observer, `applied` of a
    /// loop): any value, NaN and infinities included.
    Command(Num),
    /// The set point `(r, r', r'')` of the following samples.
    SetPoint(Num, Num, Num),
    /// Live re-tuning (bumpless `set_config`; a rejected tuning keeps the
    /// old one); a bare observer is rebuilt with its bandwidth scaled.
    Retune([i8; 4]),
    /// `clear_fault` of the supervision.
    ClearFault,
    /// `reset`.
    Reset,
    /// `SpeedLoop::enable` (for a bare observer: `init` at the current
    /// count and the speed of the last set point's `r`).
    Enable,
    /// `SpeedLoop::disable`.
    Disable,
    /// The bus voltage of the following ticks.
    Vbus(Num),
}

#[derive(Debug, Clone, Copy, Arbitrary)]
enum Harness {
    Observer,
    Supervised,
    SpeedLoop,
}

#[derive(Debug, Clone, Copy, Arbitrary)]
enum ObsKind {
    Model,
    Tracking,
    TrackingNoDeadBand,
}

#[derive(Debug, Clone, Copy, Arbitrary)]
enum CtlKind {
    Prrl,
    Pid,
    SuperTwisting,
}

/// The counts per revolution.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Cpr {
    /// 500 lines x4.
    Small,
    /// 2048 lines x4.
    Quadrature,
    /// 65,536 (the paper's).
    Paper,
    /// Any value.
    Any(u32),
}

/// The counter width.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Bits {
    B16,
    B32,
    Any(u8),
}

/// The counter's modulus.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Modulus {
    /// `2^bits`.
    None,
    /// The counts per revolution (an auto-reload register at `cpr - 1`).
    Cpr,
    /// Any value.
    Any(u32),
}

#[derive(Debug, Clone, Copy, Arbitrary)]
struct Header {
    harness: Harness,
    single: bool,
    observer: ObsKind,
    controller: CtlKind,
    cpr: Cpr,
    bits: Bits,
    /// Scales (`mild`) of `dt`, the observer bandwidth, `An`, `Bn`, `Cn`,
    /// `u_max`, `Dmax`.
    dt: i8,
    bandwidth: i8,
    model: [i8; 3],
    u_max: i8,
    dmax: i8,
    feed_forward: bool,
    modulus: Modulus,
}

/// A decoded input: the header, then operations until the bytes run out.
#[derive(Debug)]
struct Input {
    header: Header,
    ops: Vec<Op>,
}

impl<'a> Arbitrary<'a> for Input {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        let header = Header::arbitrary(u)?;
        let mut ops = Vec::new();
        // every remaining byte goes into operations (not `Vec`'s
        // continuation flags), so that any byte string is a long sequence
        while !u.is_empty() && ops.len() < MAX_SAMPLES {
            ops.push(Op::arbitrary(u)?);
        }
        Ok(Input { header, ops })
    }
}

/// The parameters every part is built from.
#[derive(Debug, Clone, Copy)]
struct Plant<T> {
    model: NominalModel<T>,
    dt: T,
    u_max: T,
    dmax: T,
    encoder: Encoder,
    bandwidth_scale: f64,
}

/// A controller the loops are built around.
trait Tunable<T: Real>: Controller<T> + Clone + Debug + Sized {
    fn build(p: &Plant<T>) -> Option<Self>;
    /// Re-tunes with gains scaled by `mild(b[i])`; a rejected tuning
    /// keeps the old one.
    fn retune(&mut self, p: &Plant<T>, b: [i8; 4]);
}

fn so_config<T: Real>(
    p: &Plant<T>,
    b: [i8; 4],
) -> smc_core::controller::second_order::SecondOrderConfig<T> {
    let d = Design::<T>::paper();
    let c = d.second_order();
    smc_core::controller::second_order::SecondOrderConfig {
        model: p.model,
        kp: c.kp * T::c(mild(b[0])),
        ki: c.ki * T::c(mild(b[1])),
        kd: c.kd * T::c(mild(b[2])),
        beta: c.beta * T::c(mild(b[3])),
        dt: p.dt,
        u_max: p.u_max,
        ..c
    }
}

impl<T: Real> Tunable<T> for Prrl2Smc<T> {
    fn build(p: &Plant<T>) -> Option<Self> {
        let d = Design::<T>::paper();
        Prrl2Smc::prrl(so_config(p, [0; 4]), d.k, d.alpha, d.omega).ok()
    }
    fn retune(&mut self, p: &Plant<T>, b: [i8; 4]) {
        let _ = self.set_config(so_config(p, b));
    }
}

fn pid_config<T: Real>(p: &Plant<T>, b: [i8; 4]) -> PidConfig<T> {
    PidConfig::new(
        T::c(2.0 * mild(b[0])),
        T::c(10.0 * mild(b[1])),
        T::c(0.02 * mild(b[2])),
        p.dt,
        p.u_max,
    )
    .with_filter(T::c(10.0 * mild(b[3])))
}

impl<T: Real> Tunable<T> for Pid<T> {
    fn build(p: &Plant<T>) -> Option<Self> {
        Pid::new(pid_config(p, [0; 4])).ok()
    }
    fn retune(&mut self, p: &Plant<T>, b: [i8; 4]) {
        let _ = self.set_config(pid_config(p, b));
    }
}

fn st_config<T: Real>(p: &Plant<T>, b: [i8; 4]) -> SuperTwistingConfig<T> {
    let d = Design::<f64>::paper();
    SuperTwistingConfig {
        model: p.model,
        lc: T::c(d.lambda * mild(b[0])),
        k1: T::c(d.k1 * mild(b[1])),
        k2: T::c(d.k2 * mild(b[2])),
        dt: p.dt,
        u_max: p.u_max,
    }
}

impl<T: Real> Tunable<T> for SuperTwisting<T> {
    fn build(p: &Plant<T>) -> Option<Self> {
        SuperTwisting::new(st_config(p, [0; 4])).ok()
    }
    fn retune(&mut self, p: &Plant<T>, b: [i8; 4]) {
        let _ = self.set_config(st_config(p, b));
    }
}

/// An observer of either kind.
trait Obs<T: Real>: EncoderObserver<T> + Clone + Debug + Sized {
    fn build(p: &Plant<T>, kind: ObsKind) -> Option<Self>;
}

impl<T: Real> Obs<T> for ModelObserver<T> {
    fn build(p: &Plant<T>, _kind: ObsKind) -> Option<Self> {
        let bw = smc_core::observer::model::default_bandwidth(
            Design::<f64>::paper().omega_s,
            p.dt.to_f64_lossless(),
        ) * p.bandwidth_scale;
        ModelObserver::new(&p.model, p.encoder, p.dt, T::c(bw)).ok()
    }
}

impl<T: Real> Obs<T> for TrackingObserver<T> {
    fn build(p: &Plant<T>, kind: ObsKind) -> Option<Self> {
        let bw = smc_core::observer::tracking::default_bandwidth(p.dt.to_f64_lossless())
            * p.bandwidth_scale;
        let o = TrackingObserver::new(p.encoder, p.dt, T::c(bw)).ok()?;
        Some(match kind {
            ObsKind::TrackingNoDeadBand => o.without_dead_band(),
            _ => o,
        })
    }
}

/// The shaft's count and the counts an operation makes of it.
struct Shaft {
    p: u32,
    mask: u32,
    /// The counter modulus, if any: every count but a raw value is the
    /// shaft's count modulo it.
    modulus: Option<u32>,
    samples: usize,
}

impl Shaft {
    fn new<T>(p: &Plant<T>) -> Self {
        Self {
            p: 0,
            mask: p.encoder_mask(),
            modulus: p.encoder.counter_modulus,
            samples: 0,
        }
    }

    /// The counter's value at the shaft's count `x`.
    fn read(&self, x: u32) -> u32 {
        match self.modulus {
            Some(n) => x.checked_rem(n).unwrap_or(x),
            None => x,
        }
    }

    /// Calls `f` with each count of `c`, within the sample budget.
    fn counts(&mut self, c: Counts, mut f: impl FnMut(u32)) {
        // `raw`: the value as it is, not the counter's reading of it
        let mut emit_as = |s: &mut Self, x: u32, raw: bool| {
            if s.samples < MAX_SAMPLES {
                s.samples += 1;
                f(if raw { x } else { s.read(x) });
            }
        };
        match c {
            Counts::Ramp { speed, accel, n } => {
                let mut v = i32::from(speed);
                for _ in 0..=n {
                    self.p = self.p.wrapping_add(v as u32);
                    v = v.saturating_add(i32::from(accel));
                    emit_as(self, self.p, false);
                }
            }
            Counts::Jump(j) => {
                self.p = self.p.wrapping_add(j);
                emit_as(self, self.p, false);
            }
            Counts::Stuck(n) => {
                for _ in 0..=n {
                    emit_as(self, self.p, false);
                }
            }
            Counts::Raw(x) => {
                self.p = x;
                emit_as(self, self.p, true);
            }
            Counts::NearWrap(b) => {
                let top = match self.modulus {
                    Some(n) => n.wrapping_sub(1),
                    None => self.mask,
                };
                self.p = top.wrapping_sub(u32::from(b));
                emit_as(self, self.p, false);
            }
            Counts::Dither { d, n } => {
                for k in 0..=n {
                    let x = if k % 2 == 0 {
                        self.p
                    } else {
                        self.p.wrapping_add(i32::from(d) as u32)
                    };
                    emit_as(self, x, false);
                }
            }
        }
    }
}

fn finite<T: Real>(e: &Estimate<T>, what: &dyn Debug) {
    assert!(
        e.y.is_finite() && e.y_dot.is_finite() && e.d.is_finite(),
        "non-finite estimate {e:?} after {what:?}"
    );
}

/// A finite set point of the size a drive sees (see the module docs).
fn moderate<T: Real>(r: &Reference<T>) -> bool {
    let ok = |x: T, lim: f64| x.is_finite() && x.abs() <= T::c(lim);
    ok(r.r, 100.0) && ok(r.r_dot, 1e4) && ok(r.r_ddot, 1e6)
}

/// The default fault policy over a sequence of controller steps (see
/// [`crate::run_ops`] for the two counts).
struct Policy<T> {
    last_u: T,
    since_good: u32,
    since_fresh: u32,
}

impl<T: Real> Policy<T> {
    fn new() -> Self {
        Self {
            last_u: T::zero(),
            since_good: 0,
            since_fresh: 0,
        }
    }
    /// The controller was reset: its last command is 0, its count 0.
    fn fresh(&mut self) {
        self.last_u = T::zero();
        self.since_fresh = 0;
    }
    /// Checks the command and status of one controller step.
    fn check(&mut self, u: T, status: Status, what: &dyn Debug) {
        let hold = u32::from(DEFAULT_FAULT_HOLD_STEPS);
        if !status.contains(Status::FAULT) {
            self.last_u = u;
            (self.since_good, self.since_fresh) = (0, 0);
            return;
        }
        self.since_good = self.since_good.saturating_add(1);
        self.since_fresh = self.since_fresh.saturating_add(1);
        if status.contains(Status::COASTING) {
            assert_eq!(u, T::zero(), "a coasting step must output 0: {what:?}");
            assert!(
                self.since_good > hold,
                "coasting after {} faulted steps: {what:?}",
                self.since_good
            );
        } else {
            assert_eq!(
                u, self.last_u,
                "a fault must hold the last command: {what:?}"
            );
            assert!(
                self.since_fresh <= hold,
                "no COASTING after {} faulted steps: {what:?}",
                self.since_fresh
            );
        }
    }
}

fn observer_alone<T: Real, O: Obs<T>>(p: &Plant<T>, kind: ObsKind, ops: &[Op]) {
    let Some(mut o) = O::build(p, kind) else {
        return;
    };
    let mut shaft = Shaft::new(p);
    let mut y = T::zero();
    for op in ops {
        match *op {
            Op::Counts(c) => shaft.counts(c, |n| {
                let first = !o.is_started();
                let e = o.update(n);
                finite(&e, &(n, &o));
                // a raw value beyond a counter modulus is no count
                let count = p.encoder.difference(n, 0).is_some();
                assert_eq!(o.is_started(), count || !first, "{n} {:?}", p.encoder);
                assert_eq!(e, o.estimate(), "update and estimate differ");
                if first {
                    assert_eq!(e, Estimate::default(), "the first count only initialises");
                }
            }),
            Op::Command(u) => o.apply(T::c(u.0)),
            Op::SetPoint(r, ..) => y = T::c(r.0),
            Op::Retune(b) => {
                let q = Plant {
                    bandwidth_scale: p.bandwidth_scale * mild(b[0]),
                    ..*p
                };
                if let Some(fresh) = O::build(&q, kind) {
                    o = fresh;
                }
            }
            Op::Reset | Op::ClearFault => {
                o.reset();
                assert!(!o.is_started());
            }
            Op::Enable => {
                o.init(shaft.read(shaft.p), y);
                assert!(o.is_started());
                finite(&o.estimate(), &("init", y));
            }
            Op::Disable | Op::Vbus(_) => {}
        }
    }
}

/// The controller `C` fed by the observer `O` of kind `kind` on `p`, its
/// disturbance estimate fed forward or not, or `None` where `p` builds
/// neither or the two do not fit together.
fn observed<T: Real, C: Tunable<T>, O: Obs<T>>(
    p: &Plant<T>,
    kind: ObsKind,
    feed_forward: bool,
) -> Option<Observed<C, O>> {
    let (Some(c), Some(o)) = (C::build(p), O::build(p, kind)) else {
        return None;
    };
    Some(Observed::new(c, o).ok()?.with_feed_forward(feed_forward))
}

fn supervised<T: Real, C: Tunable<T>, O: Obs<T>>(p: &Plant<T>, obs: Observed<C, O>, ops: &[Op]) {
    let Ok(sup) = Supervisor::from_numbers(&p.model, p.dmax, p.u_max, p.encoder, p.dt) else {
        return;
    };
    let mut s = Supervised::new(obs, sup);
    let u_max = s.u_max();
    let mut shaft = Shaft::new(p);
    let mut r = Reference::constant(T::one());
    let mut policy = Policy::new();
    for op in ops {
        match *op {
            Op::Counts(cs) => shaft.counts(cs, |n| {
                let latched = s.fault();
                let out = s.step(&r, &Measurement::count(n));
                let what = (n, &r, &out);
                check_output(&out, u_max, &what);
                finite(&s.observed.observer.estimate(), &what);
                if let Some(f) = latched {
                    assert_eq!(s.fault(), Some(f), "a latched fault changed: {what:?}");
                }
                let sensor = out.status.contains(Status::SENSOR_FAULT);
                assert_eq!(
                    sensor,
                    s.fault().is_some(),
                    "SENSOR_FAULT and the latch disagree: {what:?} {:?}",
                    s.fault()
                );
                if sensor {
                    assert!(out.status.contains(Status::FAULT), "no FAULT: {what:?}");
                } else if moderate(&r) {
                    assert!(
                        !out.status.contains(Status::FAULT),
                        "a fault without a latched sensor fault: {what:?}"
                    );
                }
                policy.check(out.u, out.status, &what);
            }),
            Op::Command(u) => s.applied(T::c(u.0)),
            Op::SetPoint(a, b, c) => r = Reference::new(T::c(a.0), T::c(b.0), T::c(c.0)),
            Op::Retune(b) => s.observed.inner.retune(p, b),
            Op::ClearFault => {
                s.clear_fault();
                assert_eq!(s.fault(), None);
                policy.fresh();
            }
            Op::Reset => {
                s.reset();
                assert_eq!(s.fault(), None);
                policy.fresh();
            }
            Op::Enable | Op::Disable | Op::Vbus(_) => {}
        }
    }
}

fn speed_loop<T: Real, C: Tunable<T>, O: Obs<T>>(p: &Plant<T>, obs: Observed<C, O>, ops: &[Op]) {
    let mut sl = SpeedLoop::new(obs);
    let u_max = sl.controller().u_max();
    let mut shaft = Shaft::new(p);
    let mut r = Reference::constant(T::one());
    let mut vbus = T::c(24.0);
    let mut policy = Policy::new();
    for op in ops {
        match *op {
            Op::Counts(cs) => shaft.counts(cs, |n| {
                let enabled = sl.is_enabled();
                let t = sl.tick(&r, n, vbus);
                let what = (n, &r, vbus, enabled, &t);
                assert!(
                    t.duty.is_finite() && t.duty.abs() <= T::one(),
                    "duty: {what:?}"
                );
                assert!(
                    t.u.is_finite() && t.u.abs() <= u_max,
                    "u outside +-u_max: {what:?}"
                );
                assert!(t.y.is_finite(), "y: {what:?}");
                finite(&sl.controller().observer.estimate(), &what);
                let bus_ok = vbus.is_finite() && vbus > T::zero();
                if !enabled || !bus_ok {
                    assert!(t.duty == T::zero() && t.u_applied == T::zero(), "{what:?}");
                    assert_eq!(t.status.contains(Status::FAULT), !bus_ok, "{what:?}");
                    return;
                }
                assert!(
                    t.u_applied.is_finite()
                        && t.u_applied.abs() <= vbus
                        && t.u_applied.abs() <= u_max,
                    "applied: {what:?}"
                );
                if moderate(&r) {
                    assert!(!t.status.contains(Status::FAULT), "a fault: {what:?}");
                }
                policy.check(t.u, t.status, &what);
            }),
            Op::Command(u) => sl.controller_mut().applied(T::c(u.0)),
            Op::SetPoint(a, b, c) => r = Reference::new(T::c(a.0), T::c(b.0), T::c(c.0)),
            Op::Retune(b) => sl.controller_mut().inner.retune(p, b),
            Op::ClearFault => {}
            Op::Reset => {
                sl.controller_mut().reset();
                policy.fresh();
            }
            Op::Enable => {
                if !sl.is_enabled() {
                    policy.fresh();
                }
                sl.enable();
                assert!(sl.is_enabled());
            }
            Op::Disable => {
                sl.disable();
                assert!(!sl.is_enabled());
            }
            Op::Vbus(v) => vbus = T::c(v.0),
        }
    }
}

impl<T> Plant<T> {
    fn encoder_mask(&self) -> u32 {
        match self.encoder.counter_bits {
            32.. => u32::MAX,
            b => (1u32 << b) - 1,
        }
    }
}

fn with_controller<T: Real, O: Obs<T>>(h: &Header, p: &Plant<T>, ops: &[Op]) {
    macro_rules! go {
        ($c:ty) => {{
            let obs = || observed::<T, $c, O>(p, h.observer, h.feed_forward);
            match h.harness {
                Harness::Observer => observer_alone::<T, O>(p, h.observer, ops),
                Harness::Supervised => obs().map_or((), |obs| supervised(p, obs, ops)),
                Harness::SpeedLoop => obs().map_or((), |obs| speed_loop(p, obs, ops)),
            }
        }};
    }
    match h.controller {
        CtlKind::Prrl => go!(Prrl2Smc<T>),
        CtlKind::Pid => go!(Pid<T>),
        CtlKind::SuperTwisting => go!(SuperTwisting<T>),
    }
}

fn run<T: Real>(h: &Header, ops: &[Op]) {
    let cpr = match h.cpr {
        Cpr::Small => 2000,
        Cpr::Quadrature => 8192,
        Cpr::Paper => 65_536,
        Cpr::Any(c) => c,
    };
    let bits = match h.bits {
        Bits::B16 => 16,
        Bits::B32 => 32,
        Bits::Any(b) => b,
    };
    let encoder = Encoder::new(cpr, bits).and_then(|e| match h.modulus {
        Modulus::None => Ok(e),
        Modulus::Cpr => e.modulo(cpr),
        Modulus::Any(n) => e.modulo(n),
    });
    let Ok(encoder) = encoder else {
        return;
    };
    let d = Design::<f64>::paper();
    let m = d.spec.model;
    let p = Plant {
        model: NominalModel {
            an: T::c(m.an * mild(h.model[0])),
            bn: T::c(m.bn * mild(h.model[1])),
            cn: T::c(m.cn * mild(h.model[2])),
        },
        dt: T::c(d.spec.dt * mild(h.dt)),
        u_max: T::c(d.spec.u_max * mild(h.u_max)),
        dmax: T::c(d.spec.dmax * mild(h.dmax)),
        encoder,
        bandwidth_scale: mild(h.bandwidth),
    };
    match h.observer {
        ObsKind::Model => with_controller::<T, ModelObserver<T>>(h, &p, ops),
        ObsKind::Tracking | ObsKind::TrackingNoDeadBand => {
            with_controller::<T, TrackingObserver<T>>(h, &p, ops)
        }
    }
}

/// The `observer_sequence` target: decodes `data` (a header, then
/// operations until the bytes run out) and runs it; panics on a broken
/// contract (see the module docs).
pub fn observer_sequence(data: &[u8]) {
    let Some(input) = crate::decode::<Input>(data) else {
        return;
    };
    crate::begin_case();
    if input.header.single {
        run::<f32>(&input.header, &input.ops);
    } else {
        run::<f64>(&input.header, &input.ops);
    }
}
