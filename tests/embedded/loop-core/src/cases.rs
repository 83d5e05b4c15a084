//! The controllers under test, built once here so that the firmware and the
//! host construct exactly the same objects.

use core::mem::size_of;

use smc_core::controller::pid::{Pid, PidState};
use smc_core::controller::second_order::{Eker2Smc, Prrl2Smc, SecondOrderConfig, SecondOrderState};
use smc_core::controller::smc::{Smc, SmcConfig, SmcState};
use smc_core::controller::super_twisting::{
    SuperTwisting, SuperTwistingConfig, SuperTwistingState,
};
use smc_core::reaching::{ConstantRate, Implicit, PowerRate};
use smc_core::switching::Sign;
use smc_core::tuning::{ZnRule, ultimate_gain};
use smc_core::{
    Controller, Design, Encoder, EncoderObserver, EquivalentForm, Fopdt, Measurement,
    ModelObserver, NominalModel, Observed, Output, Prrl2SmcImplicit, Prrl2SmcSqrt, ReachingTerm,
    Reference, SensorFault, SpeedLoop, SqrtRate, Status, Supervised, Supervisor, Tanh,
};

use crate::{CountFault, H, U_MAX};
use smc_core::observer::Limits;
use smc_core::speed_loop::{LoopDesign, PrrlSpeedLoop};

/// Static facts about one case.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    /// Short name printed in every line.
    pub name: &'static str,
    /// `size_of` the controller as stepped (configuration and state).
    pub struct_bytes: usize,
    /// `size_of` its mutable state alone, where the type separates it.
    pub state_bytes: Option<usize>,
    /// The fault injected into the count the loop feeds.
    pub count_fault: CountFault,
}

impl Case {
    /// The case `name` of the controller `_ctrl` (its size), its state
    /// `state_bytes` large, with no fault in the count.
    pub fn of<C>(name: &'static str, state_bytes: Option<usize>, _ctrl: &C) -> Self {
        Self {
            name,
            struct_bytes: size_of::<C>(),
            state_bytes,
            count_fault: CountFault::None,
        }
    }
}

/// What a controller's encoder supervision reports after a run: the
/// latched fault and the glitches ignored, for a supervised controller
/// (`None`, the default, for the others).
pub trait Supervision {
    /// The latched fault and the glitch count, if supervised.
    fn supervision(&self) -> Option<(Option<SensorFault>, u32)> {
        None
    }
}

impl<C: Controller<f32>, O: EncoderObserver<f32>> Supervision for Supervised<C, O, f32> {
    fn supervision(&self) -> Option<(Option<SensorFault>, u32)> {
        Some((self.fault(), self.supervisor.glitches()))
    }
}

impl Supervision for Prrl2Smc<f32> {}
impl Supervision for Prrl2SmcSqrt<f32> {}
impl Supervision for Prrl2SmcImplicit<f32> {}
impl<C, O> Supervision for Observed<C, O> {}
impl Supervision for SpeedLoopIsr {}
impl Supervision for Eker2Smc<f32, Sign> {}
impl Supervision for Smc<f32, ConstantRate<f32, Sign>> {}
impl Supervision for SuperTwisting<f32> {}
impl Supervision for Pid<f32> {}
impl Supervision for Proportional {}

/// Receives each case in turn with its concrete controller type, so that
/// the firmware can monomorphise its probes per controller.
pub trait Visit {
    /// Called once per case.
    fn visit<C: Controller<f32> + Supervision>(&mut self, case: &Case, ctrl: C);
}

// Gains: the designed defaults of `smc_core::Design::paper()` (the procedure
// of `smc_core::design`, written up in docs/DESIGN.md), in f32, so that the
// firmware runs the configuration the project ships. The design's sample
// period and input limit equal `H` and `U_MAX`.
fn design() -> Design<f32> {
    Design::paper()
}

fn built<C>(r: smc_core::Result<C>, name: &str) -> C {
    match r {
        Ok(c) => c,
        Err(e) => panic!("{name}: {e}"),
    }
}

fn second_order_config() -> SecondOrderConfig<f32> {
    SecondOrderConfig {
        dt: H,
        u_max: U_MAX,
        ..design().second_order()
    }
}

/// The paper's controller: PRRL 2-SMC, `tanh` switching.
pub fn prrl2smc() -> Prrl2Smc<f32> {
    built(
        Prrl2Smc::prrl(
            second_order_config(),
            design().k,
            design().alpha,
            design().omega,
        ),
        "PRRL2SMC",
    )
}

/// The paper's controller at the designed `alpha = 1/2` with the exponent
/// in its type (`Prrl2SmcSqrt`): the same numbers as [`prrl2smc`], bit
/// for bit, without the software `powf`.
pub fn prrl2smc_sqrt() -> Prrl2SmcSqrt<f32> {
    built(
        Prrl2SmcSqrt::prrl_sqrt(second_order_config(), design().k, design().omega),
        "PRRL2SMC_SQRT",
    )
}

/// The paper's controller with the power rate law in its implicit
/// (backward Euler) discretisation at the controller's period: the
/// numbers of [`prrl2smc`] (`alpha = 1/2`, the closed-form root).
pub fn prrl2smc_implicit() -> Prrl2SmcImplicit<f32> {
    built(
        Prrl2SmcImplicit::prrl_implicit(
            second_order_config(),
            design().k,
            design().alpha,
            design().omega,
        ),
        "PRRL2SMC_IMPLICIT",
    )
}

/// The designed configuration of [`prrl2smc_sqrt`] written out as numbers
/// (the f32 bits `Design::<f32>::paper()` gives, as
/// `smc.Design.to_rust(form="const")` prints them).
const STATIC_CONFIG: SecondOrderConfig<f32> = SecondOrderConfig {
    model: NominalModel {
        an: f32::from_bits(0x42ec_539c),
        bn: f32::from_bits(0x4443_e4e1),
        cn: f32::from_bits(0x4421_0661),
    },
    kp: 40.0,
    ki: 2.0,
    kd: 0.5,
    beta: 160.0,
    lambda1: f32::from_bits(0x429e_fb4b),
    ks: f32::from_bits(0x3fbe_c727),
    dt: H,
    u_max: U_MAX,
    bumpless: true,
    on_surface: false,
    form: EquivalentForm::Derived,
};

/// [`prrl2smc_sqrt`] built by the compiler, in a `static`: the const
/// constructors, which compute `exp_m1(-beta dt)` as the run-time build
/// does.
pub static PRRL2SMC_STATIC: Prrl2SmcSqrt<f32> = PRRL2SMC_CONST;

/// [`prrl2smc_implicit`] built by the compiler, in a `static`: the same
/// configuration as [`PRRL2SMC_STATIC`], the law discretised at the
/// configuration's period.
pub static PRRL2SMC_IMPLICIT_STATIC: Prrl2SmcImplicit<f32> =
    match Prrl2SmcImplicit::<f32>::new_const(
        &STATIC_CONFIG,
        match PowerRate::<f32>::new_const(20.0, 0.5) {
            Ok(law) => match Implicit::<PowerRate<f32>, f32>::new_const(law, STATIC_CONFIG.dt) {
                Ok(r) => ReachingTerm(r),
                Err(e) => e.fail_build(),
            },
            Err(e) => e.fail_build(),
        },
        TANH_CONST,
    ) {
        Ok(c) => c,
        Err(e) => e.fail_build(),
    };

/// The designed `tanh` switching (`omega`) of the static cases.
const TANH_CONST: Tanh<f32> = match Tanh::<f32>::new_const(f32::from_bits(0x3fc0_0001)) {
    Ok(w) => w,
    Err(e) => e.fail_build(),
};

/// [`prrl2smc_observed`] built by the compiler, in a `static`: the model
/// observer's const constructor at the designed bandwidth (`2 omega_s`,
/// 320 rad/s).
pub static PRRL2SMC_MODELOBS_STATIC: Observed<Prrl2SmcSqrt<f32>, ModelObserver<f32>> =
    PRRL2SMC_MODELOBS_CONST;

/// The designed speed loop (`PrrlSpeedLoop`: the PRRL 2-SMC with the
/// general power rate law, fed by the model observer) from its numbers,
/// as `Design::<f32>::paper().loop_design(..)` writes them, built by the
/// compiler: equal to `PrrlSpeedLoop::from_design` at run time (checked
/// with the [`SPEED_LOOP`] case).
pub static DESIGNED_LOOP: PrrlSpeedLoop<f32> = match PrrlSpeedLoop::<f32>::new_const(&LoopDesign {
    config: STATIC_CONFIG,
    k: 20.0,
    alpha: 0.5,
    omega: f32::from_bits(0x3fc0_0001),
    observer_bandwidth: 320.0,
    encoder: Encoder {
        cpr: crate::CPR,
        counter_bits: crate::COUNTER_BITS,
        counter_modulus: None,
    },
}) {
    Ok(l) => l,
    Err(e) => e.fail_build(),
};

/// The example speed loop around it, built by the compiler too (disabled,
/// as `SpeedLoop::new` leaves it).
pub static SPEED_LOOP: SpeedLoop<f32, Prrl2SmcSqrt<f32>, ModelObserver<f32>> =
    SpeedLoop::new(PRRL2SMC_MODELOBS_CONST);

const PRRL2SMC_MODELOBS_CONST: Observed<Prrl2SmcSqrt<f32>, ModelObserver<f32>> =
    match Observed::<Prrl2SmcSqrt<f32>, ModelObserver<f32>>::new_const(
        PRRL2SMC_CONST,
        match ModelObserver::<f32>::new_const(
            &STATIC_CONFIG.model,
            match Encoder::new(crate::CPR, crate::COUNTER_BITS) {
                Ok(e) => e,
                Err(e) => e.fail_build(),
            },
            H,
            320.0,
        ) {
            Ok(o) => o,
            Err(e) => e.fail_build(),
        },
    ) {
        Ok(c) => c,
        Err(e) => e.fail_build(),
    };

const PRRL2SMC_CONST: Prrl2SmcSqrt<f32> = match Prrl2SmcSqrt::<f32>::new_const(
    &STATIC_CONFIG,
    match SqrtRate::<f32>::new_const(20.0) {
        Ok(r) => ReachingTerm(r),
        Err(e) => e.fail_build(),
    },
    TANH_CONST,
) {
    Ok(c) => c,
    Err(e) => e.fail_build(),
};

/// The paper's controller (at `alpha = 1/2`, as firmware would build it)
/// fed by the model-based encoder observer on the raw 16-bit count: no
/// speed or acceleration measured at all.
pub fn prrl2smc_observed() -> Observed<Prrl2SmcSqrt<f32>, ModelObserver<f32>> {
    let enc = built(
        Encoder::new(crate::CPR, crate::COUNTER_BITS),
        "PRRL2SMC_MODELOBS",
    );
    let obs = built(ModelObserver::designed(&design(), enc), "PRRL2SMC_MODELOBS");
    built(Observed::new(prrl2smc_sqrt(), obs), "PRRL2SMC_MODELOBS")
}

/// The supervised loop: the designed PRRL 2-SMC (`Prrl2Smc::prrl`) fed
/// by the model observer on the raw count, behind the encoder supervisor
/// of the design (`Supervisor::designed`).
pub type Prrl2SmcSupervised = Supervised<Prrl2Smc<f32>, ModelObserver<f32>, f32>;

/// The same with the exponent in the controller's type, as
/// [`prrl2smc_observed`] has it.
pub type Prrl2SmcSqrtSupervised = Supervised<Prrl2SmcSqrt<f32>, ModelObserver<f32>, f32>;

fn encoder(name: &str) -> Encoder {
    built(Encoder::new(crate::CPR, crate::COUNTER_BITS), name)
}

/// [`Prrl2SmcSupervised`] as built for the check: the designed controller,
/// observer and supervisor for the loop's encoder.
pub fn prrl2smc_supervised() -> Prrl2SmcSupervised {
    let name = "PRRL2SMC_SUPERVISED";
    let obs = built(ModelObserver::designed(&design(), encoder(name)), name);
    let sup = built(Supervisor::designed(&design(), encoder(name)), name);
    Supervised::new(built(Observed::new(prrl2smc(), obs), name), sup)
}

/// [`Prrl2SmcSqrtSupervised`] as built for the check.
pub fn prrl2smc_sqrt_supervised() -> Prrl2SmcSqrtSupervised {
    let name = "PRRL2SMC_SQRT_SUPERVISED";
    let sup = built(Supervisor::designed(&design(), encoder(name)), name);
    Supervised::new(prrl2smc_observed(), sup)
}

/// [`prrl2smc_sqrt_supervised`] built by the compiler, in a `static`: the
/// supervisor's const constructors from the design's numbers (its model,
/// `Dmax` = 800 krpm/s^2, `u_max`, the encoder, `dt`).
pub static PRRL2SMC_SQRT_SUPERVISED_STATIC: Prrl2SmcSqrtSupervised =
    Supervised::<_, _, f32>::new_const(
        PRRL2SMC_MODELOBS_CONST,
        match Limits::<f32>::from_numbers_const(
            &STATIC_CONFIG.model,
            800.0,
            U_MAX,
            Encoder {
                cpr: crate::CPR,
                counter_bits: crate::COUNTER_BITS,
                counter_modulus: None,
            },
            H,
        ) {
            Ok(limits) => match Supervisor::<f32>::new_const(
                limits,
                Encoder {
                    cpr: crate::CPR,
                    counter_bits: crate::COUNTER_BITS,
                    counter_modulus: None,
                },
            ) {
                Ok(s) => s,
                Err(e) => e.fail_build(),
            },
            Err(e) => e.fail_build(),
        },
    );

/// The sample the count faults of the supervised cases start at: 0.25 s,
/// the loop settled at the set point.
pub const FAULT_FROM: u32 = 2500;

/// The persistent jump of the count in `PRRL2SMC_SUPERVISED_JUMP`, counts.
pub const JUMP_COUNTS: u32 = 30_000;

/// The example speed loop (`smc_core::speed_loop`) as the timer interrupt
/// of a firmware: the raw count in, the voltage on an 11 V bus out (the
/// bus limits the 12 V controller in the transient), disabled for the first
/// 100 ticks and then enabled (bumpless start), and a live re-tuning of
/// `lambda1` at tick 2500 (bumpless too).
#[derive(Debug, Clone, Copy)]
pub struct SpeedLoopIsr {
    sl: SpeedLoop<f32, Prrl2SmcSqrt<f32>, ModelObserver<f32>>,
    fresh: SpeedLoop<f32, Prrl2SmcSqrt<f32>, ModelObserver<f32>>,
    ticks: u32,
}

/// The bus voltage of the speed-loop case, V.
pub const VBUS: f32 = 11.0;

impl SpeedLoopIsr {
    /// The loop around [`prrl2smc_observed`]: the [`SPEED_LOOP`] static,
    /// which equals the run-time construction (else the case is renamed
    /// and run.sh fails on the missing line).
    pub fn new() -> Self {
        let sl = SPEED_LOOP;
        Self {
            sl,
            fresh: sl,
            ticks: 0,
        }
    }
}

impl Default for SpeedLoopIsr {
    fn default() -> Self {
        Self::new()
    }
}

impl Controller<f32> for SpeedLoopIsr {
    fn step(&mut self, r: &Reference<f32>, m: &Measurement<f32>) -> Output<f32> {
        if self.ticks == 100 {
            self.sl.enable();
        }
        if self.ticks == 2500 {
            let ctl = &mut self.sl.controller_mut().inner;
            let mut cfg = ctl.config();
            cfg.lambda1 *= 1.25;
            // validated; a refused configuration would leave the old one
            let _ = ctl.set_config(cfg);
        }
        self.ticks = self.ticks.wrapping_add(1);
        let t = self.sl.tick(r, m.count.unwrap_or(0), VBUS);
        Output {
            u: t.u_applied,
            status: t.status,
            ..Output::default()
        }
    }
    fn reset(&mut self) {
        self.sl = self.fresh;
        self.ticks = 0;
    }
    fn dt(&self) -> f32 {
        H
    }
    fn u_max(&self) -> f32 {
        VBUS
    }
}

/// Eker's 2-SMC with `sign` switching (Eq. 15).
pub fn eker2smc() -> Eker2Smc<f32, Sign> {
    built(Eker2Smc::eker(second_order_config(), Sign), "EKER2SMC")
}

/// First-order SMC, classic law `u_eq + K sign(s)`.
pub fn smc() -> Smc<f32, ConstantRate<f32, Sign>> {
    let cfg = SmcConfig {
        dt: H,
        u_max: U_MAX,
        ..design().smc()
    };
    built(Smc::classic(cfg, design().ks, Sign), "SMC")
}

/// Super-twisting SMC.
pub fn super_twisting() -> SuperTwisting<f32> {
    let cfg = SuperTwistingConfig {
        dt: H,
        u_max: U_MAX,
        ..design().super_twisting()
    };
    built(SuperTwisting::new(cfg), "SUPERTWISTING")
}

/// PID tuned by the Ziegler-Nichols ultimate-gain rule on the paper's FOPDT
/// (the paper's baseline), default derivative filter, derivative on the
/// measurement.
pub fn pid_zn() -> Pid<f32> {
    let gains = built(ultimate_gain(&Fopdt::<f32>::paper(), ZnRule::Pid), "PID_ZN");
    built(gains.pid_config(H, U_MAX).and_then(Pid::new), "PID_ZN")
}

/// The state size of every second-order SMC case.
const SECOND_ORDER_STATE: Option<usize> = Some(size_of::<SecondOrderState<f32>>());

/// The name of a case stepped from a static: `name` when the static
/// equals the run-time construction (`same`), else `differs` (and
/// run.sh fails on the missing line).
fn static_name(same: bool, name: &'static str, differs: &'static str) -> &'static str {
    if same { name } else { differs }
}

/// Visits the static `$stat` as a case (`visit_case`), named `$name`
/// (default: the static's own name) when it equals the run-time
/// construction `$runtime`, else the static's name with
/// `_DIFFERS_FROM_RUNTIME` (and run.sh fails on the missing line).
macro_rules! visit_static {
    ($v:expr, $stat:ident, $state_bytes:expr, $runtime:expr) => {
        visit_static!($v, stringify!($stat), $stat, $state_bytes, $runtime)
    };
    ($v:expr, $name:expr, $stat:ident, $state_bytes:expr, $runtime:expr) => {
        visit_case(
            $v,
            static_name(
                $stat == $runtime,
                $name,
                concat!(stringify!($stat), "_DIFFERS_FROM_RUNTIME"),
            ),
            $state_bytes,
            $stat,
        )
    };
}

/// Visits `ctrl` as the case `name`, its state `state_bytes` large, with
/// no fault in the count.
fn visit_case<V: Visit, C: Controller<f32> + Supervision>(
    v: &mut V,
    name: &'static str,
    state_bytes: Option<usize>,
    ctrl: C,
) {
    v.visit(&Case::of(name, state_bytes, &ctrl), ctrl);
}

/// Visits every case, in the order the lines are printed.
pub fn for_each_case<V: Visit>(v: &mut V) {
    visit_case(v, "PRRL2SMC", SECOND_ORDER_STATE, prrl2smc());
    visit_case(v, "PRRL2SMC_SQRT", SECOND_ORDER_STATE, prrl2smc_sqrt());
    // The static equals the run-time construction field for field (then
    // its RESULT line equals PRRL2SMC_SQRT's, which run.sh checks).
    visit_static!(v, PRRL2SMC_STATIC, SECOND_ORDER_STATE, prrl2smc_sqrt());
    visit_case(
        v,
        "PRRL2SMC_IMPLICIT",
        SECOND_ORDER_STATE,
        prrl2smc_implicit(),
    );
    // As above: run.sh checks its RESULT line equals PRRL2SMC_IMPLICIT's.
    visit_static!(
        v,
        PRRL2SMC_IMPLICIT_STATIC,
        SECOND_ORDER_STATE,
        prrl2smc_implicit()
    );
    visit_case(v, "PRRL2SMC_MODELOBS", None, prrl2smc_observed());
    visit_static!(v, PRRL2SMC_MODELOBS_STATIC, None, prrl2smc_observed());
    for (name, count_fault) in [
        ("PRRL2SMC_SUPERVISED", CountFault::None),
        (
            "PRRL2SMC_SUPERVISED_STUCK",
            CountFault::Stuck { from: FAULT_FROM },
        ),
        (
            "PRRL2SMC_SUPERVISED_SWAPPED",
            CountFault::Swapped { from: FAULT_FROM },
        ),
        (
            "PRRL2SMC_SUPERVISED_JUMP",
            CountFault::Jump {
                from: FAULT_FROM,
                by: JUMP_COUNTS,
            },
        ),
    ] {
        v.visit(
            &Case {
                name,
                struct_bytes: size_of::<Prrl2SmcSupervised>(),
                state_bytes: None,
                count_fault,
            },
            prrl2smc_supervised(),
        );
    }
    // the static is stepped; the case is renamed (and run.sh fails on the
    // missing line) unless it equals the run-time construction
    visit_static!(
        v,
        "PRRL2SMC_SQRT_SUPERVISED",
        PRRL2SMC_SQRT_SUPERVISED_STATIC,
        None,
        prrl2smc_sqrt_supervised()
    );
    let designed = design().loop_design(encoder("DESIGNED_LOOP"));
    let name = if SPEED_LOOP == SpeedLoop::new(prrl2smc_observed())
        && DESIGNED_LOOP == built(PrrlSpeedLoop::from_design(&designed), "DESIGNED_LOOP")
    {
        "SPEEDLOOP_ISR"
    } else {
        "SPEEDLOOP_ISR_STATIC_DIFFERS_FROM_RUNTIME"
    };
    visit_case(v, name, None, SpeedLoopIsr::new());
    visit_case(v, "EKER2SMC_SIGN", SECOND_ORDER_STATE, eker2smc());
    visit_case(v, "SMC_SIGN", Some(size_of::<SmcState<f32>>()), smc());
    visit_case(
        v,
        "SUPERTWISTING",
        Some(size_of::<SuperTwistingState<f32>>()),
        super_twisting(),
    );
    visit_case(v, "PID_ZN", Some(size_of::<PidState<f32>>()), pid_zn());
    // Not a library controller: checks the pipeline itself.
    visit_case(
        v,
        "PIPECHECK_P",
        Some(size_of::<f32>()),
        Proportional::new(5.0),
    );
}

/// A proportional speed controller, `u = clamp(kp e)`: not part of
/// smc-core, it only checks the build/QEMU/compare pipeline itself.
#[derive(Debug, Clone, Copy)]
pub struct Proportional {
    kp: f32,
    last_u: f32,
}

impl Proportional {
    /// `kp` in V/krpm.
    pub fn new(kp: f32) -> Self {
        Self { kp, last_u: 0.0 }
    }
}

impl Controller<f32> for Proportional {
    fn step(&mut self, r: &Reference<f32>, m: &Measurement<f32>) -> Output<f32> {
        let e = r.r - m.y;
        let u = (self.kp * e).clamp(-U_MAX, U_MAX);
        self.last_u = u;
        Output {
            u,
            u_eq: 0.0,
            u_sw: u,
            e,
            status: Status::NONE,
            ..Output::default()
        }
    }
    fn reset(&mut self) {
        self.last_u = 0.0;
    }
    fn dt(&self) -> f32 {
        crate::H
    }
    fn u_max(&self) -> f32 {
        U_MAX
    }
}
