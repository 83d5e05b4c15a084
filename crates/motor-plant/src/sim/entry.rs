//! The entry points: a scenario's plant built and run ([`simulate`],
//! [`simulate_into`]), a built controller setup run without its idle parts
//! ([`simulate_any_into`]), a plant of one's own run ([`simulate_plant`],
//! [`simulate_plant_into`]); each picks the monomorphised loop
//! ([`run_loop`]) of its configuration.

use smc_core::error::check;
use smc_core::{Controller, Fopdt};

use super::closed_loop::run_loop;

/// How far (relative) a controller's sample period may be from the
/// scenario's: four times `f32`'s machine epsilon (`2^-23`), so that a
/// controller built in `f32` from the scenario's period (the nearest
/// `f32`, within `2^-24`) runs; anything further is refused, naming `dt`.
pub const DT_TOLERANCE: f64 = 4.0 * f32::EPSILON as f64;
use super::{PlantSpec, Record, Run, Scenario, SimError};
use crate::ParamError;
use crate::disturbance::Disturbance;
use crate::plant::{DrivePlant, FopdtPlant, NominalPlant, Plant};

/// Runs `scenario` in closed loop with `controller` (reset first). The
/// controller's sample period must equal `scenario.dt`. Allocates a fresh
/// [`Run`]; to run many scenarios without allocating, reuse one with
/// [`simulate_into`].
pub fn simulate<C: Controller<f64>>(
    scenario: &Scenario,
    controller: &mut C,
) -> Result<Run, SimError> {
    let mut run = Run::default();
    simulate_into(scenario, controller, &mut run)?;
    Ok(run)
}

/// [`simulate`] into an existing [`Run`], whose buffers are emptied and
/// reused (grown only when this run is longer than any before): the
/// results are bit-identical to [`simulate`]'s, and a loop of runs
/// allocates nothing after the first. On an error `run` is left untouched.
pub fn simulate_into<C: Controller<f64>>(
    scenario: &Scenario,
    controller: &mut C,
    run: &mut Run,
) -> Result<(), SimError> {
    scenario.validate()?;
    let h = scenario.dt / f64::from(scenario.substeps);
    match &scenario.plant {
        PlantSpec::Nominal { model } => {
            let dev = scenario.uncertainty.resolve()?;
            let plant =
                NominalPlant::with_deviations(&model.model().map_err(SimError::Model)?, &dev)?;
            simulate_plant_into(scenario, plant, controller, run)
        }
        PlantSpec::Fopdt { k, td, t } => {
            let plant = FopdtPlant::new(
                &Fopdt {
                    k: *k,
                    td: *td,
                    t: *t,
                },
                h,
            )?;
            simulate_plant_into(scenario, plant, controller, run)
        }
        PlantSpec::Drive { params } => {
            simulate_plant_into(scenario, DrivePlant::new(params)?, controller, run)
        }
    }
}

/// [`simulate_into`] for the [`AnyController`](crate::AnyController) a
/// [`ControllerSetup`](crate::ControllerSetup) builds (what the Python
/// package and the Monte Carlo run), with the work that the scenario makes
/// idle left out at construction instead of paid per sample. The results
/// are bit for bit those of `simulate_into(scenario, controller, run)`
/// (tested on every scenario of `tests/sim_checksum.rs` with every default
/// controller).
///
/// When the scenario gives the controller `y'` (`measure_y_dot`) and the
/// setup has no encoder observer, the wrapper's `y'` estimator never
/// supplies a value (a measured `y'` passes through it unchanged) and the
/// observer is absent, so the loop steps the inner controller alone; and
/// when that is the PRRL 2-SMC, the loop is monomorphised on it (no enum
/// dispatch per sample). That leaves the estimator not fed during this
/// run: it is reset (as `simulate_into` resets the whole controller
/// first), so a caller who steps the controller afterwards with speed-only
/// samples starts it cold. Otherwise this is `simulate_into` itself.
///
/// The encoder its observer reads must be the scenario's sensor's
/// ([`AnyController::check_sensor`](crate::AnyController::check_sensor)):
/// an error naming `sensor.encoder_cpr`, `sensor.counter_bits` or
/// `sensor.counter_modulus` otherwise, before anything runs.
pub fn simulate_any_into(
    scenario: &Scenario,
    controller: &mut crate::AnyController,
    run: &mut Run,
) -> Result<(), SimError> {
    controller.check_sensor(&scenario.sensor)?;
    // the whole reset (the estimator included) before the inner one is
    // stepped alone
    controller.reset();
    match controller.measured_inner(scenario.measure_y_dot) {
        Some(smc_core::spec::BareController::Prrl(c)) => simulate_into(scenario, c, run),
        Some(inner) => simulate_into(scenario, inner, run),
        None => simulate_into(scenario, controller, run),
    }
}

/// [`simulate_into`] for the controller a setup builds in its own
/// precision ([`ControllerSetup::build_any`](crate::ControllerSetup::build_any)):
/// an `f64` one by [`simulate_any_into`], an `f32` one as it is (through
/// its [`Narrowed`](smc_core::Narrowed) wrapper, so each sample reaches it
/// rounded to `f32`, as in firmware). Its observer's encoder is checked
/// against the scenario's sensor as in [`simulate_any_into`].
pub fn simulate_built_into(
    scenario: &Scenario,
    controller: &mut smc_core::spec::AnyFloat,
    run: &mut Run,
) -> Result<(), SimError> {
    controller.check_sensor(&scenario.sensor)?;
    match controller {
        smc_core::spec::AnyFloat::F64(c) => simulate_any_into(scenario, c, run),
        smc_core::spec::AnyFloat::F32(c) => simulate_into(scenario, c, run),
    }
}

/// Runs `scenario` with a given `plant` in place of `scenario.plant` (which
/// is then ignored, as is `scenario.uncertainty`): the entry point for a
/// plant of one's own. Monomorphised for the plant and the controller.
pub fn simulate_plant<const N: usize, P: Plant<N>, C: Controller<f64>>(
    scenario: &Scenario,
    plant: P,
    controller: &mut C,
) -> Result<Run, SimError> {
    let mut run = Run::default();
    simulate_plant_into(scenario, plant, controller, &mut run)?;
    Ok(run)
}

/// [`simulate_plant`] into an existing [`Run`] (see [`simulate_into`]).
pub fn simulate_plant_into<const N: usize, P: Plant<N>, C: Controller<f64>>(
    scenario: &Scenario,
    plant: P,
    controller: &mut C,
    run: &mut Run,
) -> Result<(), SimError> {
    let dt = check::positive("dt", scenario.dt)?;
    let c_dt = controller.dt();
    // within f32's rounding: an f32 controller's period is the nearest f32
    if !c_dt.is_finite() || (c_dt - dt).abs() > DT_TOLERANCE * dt {
        return Err(ParamError::Inconsistent {
            name: "dt",
            why: "differs from the controller's sample period",
        }
        .into());
    }
    // Validation of everything but the plant (the plant is given).
    scenario.validate_except_plant()?;
    let dist = Disturbance::new(&scenario.disturbances)?;
    // Hoist the per-step decisions that cost most when taken at run
    // time: an ideal sensor (no sensor model, no angle) and the absence of
    // a disturbance (no evaluation at the substep instants). Each of the
    // four combinations is its own monomorphised loop. The ideal loop
    // without disturbance, the fast path, has a second variant for a run
    // that records no more than `Record::METRICS` (the lean runs and the
    // Monte Carlo workers): it stores only those signals per sample.
    let lean = Record::METRICS.contains(run.recorded);
    match (scenario.sensor.is_ideal(), dist.is_empty(), lean) {
        (true, true, true) => {
            run_loop::<N, P, C, true, false, true>(scenario, plant, controller, dist, run)
        }
        (true, true, false) => {
            run_loop::<N, P, C, true, false, false>(scenario, plant, controller, dist, run)
        }
        (true, false, _) => {
            run_loop::<N, P, C, true, true, false>(scenario, plant, controller, dist, run)
        }
        (false, true, _) => {
            run_loop::<N, P, C, false, false, false>(scenario, plant, controller, dist, run)
        }
        (false, false, _) => {
            run_loop::<N, P, C, false, true, false>(scenario, plant, controller, dist, run)
        }
    }
}
