//! Encoder supervision in closed loop: the paper's two-inertia drive
//! through its 16-bit encoder at 10 kHz, the designed PRRL 2-SMC fed by
//! the model observer behind the supervisor, set point 1000 rpm. From
//! t = 0.2 s a test wrapper rewrites the raw count as a faulty sensor
//! would: frozen (cable off), mirrored (A/B swapped: the count runs
//! backwards from the fault point) or shifted by +30000 counts (a
//! counter upset). Targets: stuck and swapped are detected within 20 ms,
//! the true speed never exceeds 1.1 times the set point and the command
//! is 0 after the fault policy's hold; the jump is absorbed (the true
//! speed stays within 2 % of the set point, no reversal). The paper's
//! scenarios on the `drive_observer` plant raise no fault.

mod common;

use motor_plant::paper::{self, PaperPlant};
use motor_plant::{Run, Scenario, simulate};
use smc_core::observer::{
    Encoder, EncoderObserver, ModelObserver, Observed, SensorFault, Supervised, Supervisor,
};
use smc_core::{
    Controller, DEFAULT_FAULT_HOLD_STEPS, Design, Measurement, Output, Prrl2Smc, Reference, Status,
};

type Stack = Supervised<Prrl2Smc<f64>, ModelObserver<f64>, f64>;

const FAULT_AT: f64 = 0.2;
const SET_POINT: f64 = 1000.0;
const MASK: u32 = (1 << paper::COUNTER_BITS) - 1;

/// The designed PRRL 2-SMC with the designed model observer, behind the
/// designed supervisor.
fn stack() -> Stack {
    let d = Design::<f64>::paper();
    let ctl = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
    let enc = Encoder::new(paper::ENCODER_CPR, paper::COUNTER_BITS).unwrap();
    let obs = ModelObserver::designed(&d, enc).unwrap();
    let sup = Supervisor::designed(&d, enc).unwrap();
    Supervised::new(Observed::new(ctl, obs).unwrap(), sup)
}

/// `applied`, `dt` and `u_max` of a wrapping controller: those of its
/// `inner` one.
macro_rules! forward_to_inner {
    () => {
        fn applied(&mut self, u: f64) {
            self.inner.applied(u);
        }
        fn dt(&self) -> f64 {
            self.inner.dt()
        }
        fn u_max(&self) -> f64 {
            self.inner.u_max()
        }
    };
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Injected {
    Stuck,
    Swapped,
    Jump(u32),
}

/// Rewrites `measurement.count` from step `from` on.
struct Inject<C> {
    inner: C,
    kind: Injected,
    from: u64,
    k: u64,
    at_fault: u32,
}

impl<C: Controller<f64>> Controller<f64> for Inject<C> {
    fn step(&mut self, r: &Reference<f64>, m: &Measurement<f64>) -> Output<f64> {
        let mut m = *m;
        if let Some(c) = m.count {
            if self.k == self.from {
                self.at_fault = c;
            }
            if self.k >= self.from {
                let c0 = self.at_fault;
                m.count = Some(match self.kind {
                    Injected::Stuck => c0,
                    Injected::Swapped => c0.wrapping_sub(c.wrapping_sub(c0)) & MASK,
                    Injected::Jump(n) => c.wrapping_add(n) & MASK,
                });
            }
        }
        self.k += 1;
        self.inner.step(r, &m)
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.k = 0;
    }
    forward_to_inner!();
}

/// The stack, recording the largest disturbance estimate.
struct Watch {
    inner: Stack,
    d_peak: f64,
}

impl Controller<f64> for Watch {
    fn step(&mut self, r: &Reference<f64>, m: &Measurement<f64>) -> Output<f64> {
        let o = self.inner.step(r, m);
        let d = self.inner.observed.observer.estimate().d.abs();
        self.d_peak = self.d_peak.max(d);
        o
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.d_peak = 0.0;
    }
    forward_to_inner!();
}

fn case(id: &str, horizon: f64) -> Scenario {
    common::paper_scenario(id, PaperPlant::DriveObserver, horizon)
}

struct Outcome {
    run: Run,
    fault: Option<SensorFault>,
    glitches: u32,
    /// First faulted sample, s after the fault.
    detected: Option<f64>,
    /// Its index.
    k_fault: Option<usize>,
    /// Largest and smallest true speed after the fault, rpm.
    peak: f64,
    low: f64,
}

fn inject(kind: Injected) -> Outcome {
    let sc = case("step", 1.0);
    let from = (FAULT_AT / sc.dt).round() as u64;
    let mut c = Inject {
        inner: stack(),
        kind,
        from,
        k: 0,
        at_fault: 0,
    };
    let run = simulate(&sc, &mut c).expect("runs");
    let after = (from as usize)..run.t.len();
    let k_fault = run
        .status
        .iter()
        .position(|&s| Status(s).is_fault())
        .filter(|&k| k >= from as usize);
    let peak = run.y_true[after.clone()]
        .iter()
        .copied()
        .fold(f64::MIN, f64::max);
    let low = run.y_true[after].iter().copied().fold(f64::MAX, f64::min);
    Outcome {
        detected: k_fault.map(|k| run.t[k] - FAULT_AT),
        k_fault,
        fault: c.inner.fault(),
        glitches: c.inner.supervisor.glitches(),
        peak,
        low,
        run,
    }
}

fn report(name: &str, o: &Outcome) {
    eprintln!(
        "{name}: fault {:?} detected {:?} ms, glitches {}, true speed after the fault {:.1}..{:.1} rpm",
        o.fault,
        o.detected.map(|t| t * 1e3),
        o.glitches,
        o.low,
        o.peak
    );
}

/// Detected within 20 ms, the true speed below 1.1 times the set point,
/// the command 0 with COASTING after the policy's hold.
fn stops_the_drive(o: &Outcome, want: SensorFault) {
    assert_eq!(o.fault, Some(want));
    let t = o.detected.expect("detected");
    assert!(t <= 0.020, "detected after {} ms", t * 1e3);
    assert!(o.peak <= 1.1 * SET_POINT, "peak {} rpm", o.peak);
    let k = o.k_fault.unwrap();
    let hold = usize::from(DEFAULT_FAULT_HOLD_STEPS);
    for j in k..o.run.t.len() {
        let s = Status(o.run.status[j]);
        assert!(s.is_fault(), "fault not latched at {} s", o.run.t[j]);
        if j >= k + hold {
            assert!(
                s.is_coasting() && o.run.u[j] == 0.0,
                "u {} at {}",
                o.run.u[j],
                o.run.t[j]
            );
        }
    }
}

#[test]
fn stuck_count_is_detected_and_the_drive_coasts() {
    let o = inject(Injected::Stuck);
    report("stuck", &o);
    stops_the_drive(&o, SensorFault::Stuck);
}

#[test]
fn swapped_lines_are_detected_and_the_drive_coasts() {
    let o = inject(Injected::Swapped);
    report("swapped", &o);
    stops_the_drive(&o, SensorFault::Reversed);
}

#[test]
fn a_persistent_jump_is_one_glitch() {
    let o = inject(Injected::Jump(30_000));
    report("jump", &o);
    assert_eq!(o.fault, None);
    assert_eq!(o.glitches, 1);
    assert!(o.run.status.iter().all(|&s| !Status(s).is_fault()));
    let dev = (o.peak - SET_POINT).max(SET_POINT - o.low);
    assert!(
        dev <= 0.02 * SET_POINT,
        "true speed {}..{} rpm",
        o.low,
        o.peak
    );
    assert!(o.low > 0.0, "reversed: {} rpm", o.low);
}

#[test]
fn no_false_trip_on_the_paper_scenarios() {
    for id in ["step", "square", "load", "uncertain"] {
        let sc = case(id, 1.0);
        let mut w = Watch {
            inner: stack(),
            d_peak: 0.0,
        };
        let run = simulate(&sc, &mut w).expect("runs");
        let c = &w.inner;
        eprintln!(
            "{id}: fault {:?}, glitches {}, largest |D^| {:.0} krpm/s^2 (limit {:.0})",
            c.fault(),
            c.supervisor.glitches(),
            w.d_peak,
            c.supervisor.limits().d_limit
        );
        assert_eq!(c.fault(), None, "{id}");
        assert_eq!(c.supervisor.glitches(), 0, "{id}");
        assert!(run.status.iter().all(|&s| !Status(s).is_fault()), "{id}");
    }
}

/// The same faults as scenario parts: the sensor's `EncoderFault` and the
/// setup's supervision (`ControllerSetup::with_supervision`, what Python's
/// `with_supervision` and `Sensor(fault=...)` build) give the runs of the
/// hand-built stack with the injected count, bit for bit.
#[test]
fn sensor_faults_and_the_supervised_setup_are_the_injected_stack() {
    use motor_plant::ControllerSetup;
    use motor_plant::sensor::EncoderFault;
    use smc_core::spec::{ControllerSpec, ObserverSpec, SupervisionSpec};
    let setup = ControllerSetup::new(ControllerSpec::prrl())
        .with_observer(ObserverSpec::Model {
            cpr: paper::ENCODER_CPR,
            counter_bits: paper::COUNTER_BITS,
            counter_modulus: None,
            bandwidth: None,
            feed_forward: false,
        })
        .with_supervision(SupervisionSpec::default());
    for (kind, fault) in [
        (Injected::Stuck, EncoderFault::Stuck { at: FAULT_AT }),
        (Injected::Swapped, EncoderFault::Swapped { at: FAULT_AT }),
        (
            Injected::Jump(30_000),
            EncoderFault::Jump {
                at: FAULT_AT,
                counts: 30_000,
            },
        ),
    ] {
        let mut sc = case("step", 1.0);
        sc.sensor.fault = Some(fault);
        let mut c = setup.build().expect("builds");
        let run = simulate(&sc, &mut c).expect("runs");
        let injected = inject(kind);
        assert_eq!(run.u, injected.run.u, "{kind:?}: the command");
        assert_eq!(run.y_true, injected.run.y_true, "{kind:?}: the speed");
        assert_eq!(c.fault(), injected.fault, "{kind:?}");
    }
}
