//! Closed-loop simulation of a controller and a plant.
//!
//! A [`Scenario`] (see [`crate::scenario`]: the specification and its
//! validation) is plain data (serde), so it can be built in code, read
//! from a JSON file or sent from Python. [`simulate`] runs it with any
//! [`smc_core::Controller`]:
//!
//! * the controller runs every `dt` seconds; its command is held (zero-order
//!   hold) and clamped to the actuator limit;
//! * the plant is integrated over each sample by `substeps` RK4 substeps of
//!   `h = dt / substeps`, with the disturbance sampled at the start, middle
//!   and end of each substep;
//! * at every sample `k` (time `t_k = k dt`, `k = 0 .. n-1`,
//!   `n = round(duration / dt)`) the reference, the true and measured
//!   output, the whole controller breakdown, the plant state and the
//!   disturbance are recorded into a [`Run`], whose buffers are allocated
//!   once with exact capacity before the loop (nothing is allocated per
//!   step); [`simulate_into`] reuses the buffers of an earlier run, so that
//!   a loop of runs (a Monte Carlo study, a benchmark) allocates nothing.
//!
//! # Performance
//!
//! The loop is monomorphised on the plant, the controller, an ideal sensor
//! and the presence of a disturbance, records into a block of samples on
//! the stack that is appended to the [`Run`] every 64 samples, and
//! converts the reference to model units only when it changes. None of
//! this changes a bit of the results: `tests/sim_checksum.rs` compares
//! every buffer of a set of scenarios with stored checksums of the
//! straightforward loop. [`simulate_any_into`] runs a built
//! [`ControllerSetup`](crate::ControllerSetup) with the parts its scenario
//! leaves idle (a `y'` estimator when `y'` is measured) out of the loop.
//!
//! # Units
//!
//! Speeds in the scenario and in the [`Run`] are in rpm (references,
//! true and measured speed), derivatives in rpm/s and rpm/s^2; the
//! controller works in model units (krpm, V, s) and the conversion uses
//! [`smc_core::RPM_PER_UNIT`]. The recorded controller breakdown (`e`, `e'`,
//! `s`, `s'`) stays in the controller's units. The plant states are in the
//! plant's own units (see [`crate::plant`]).
//!
//! # Order of events within sample `k`
//!
//! 1. `r(t_k)`; true output `y(t_k)`, `y'(t_k)` (with the command of the
//!    previous sample acting); measurement through the sensor model.
//! 2. Controller step (given the encoder's raw count too, where the sensor
//!    has an encoder); command clamped to `actuator_limit`, and the
//!    clamped value told to the controller
//!    ([`Controller::applied`](smc_core::Controller::applied), which an
//!    encoder observer uses to predict the next sample).
//! 3. Everything recorded.
//! 4. Plant integrated from `t_k` to `t_{k+1}` with that command held.
//!
//! A sample whose true speed lies beyond [`MAX_SPEED_RPM`] (1e7 rpm, the
//! physical range) or is not finite ends the run at step 1: the run
//! diverged, [`Run::diverged_at`] says when, and the buffers end before
//! that sample.
//!
//! # Layout
//!
//! * `signals`: the signal table ([`SIGNALS`]: names, units, order, MCAP
//!   fields) and what it generates: the run ([`Run`]), its row
//!   ([`Sample`]), the set of recorded signals ([`Record`]) and the block
//!   of samples the loop records into;
//! * `entry`: the entry points ([`simulate`], [`simulate_into`],
//!   [`simulate_any_into`], [`simulate_plant`], [`simulate_plant_into`]);
//! * `closed_loop`: the loop itself.

mod closed_loop;
mod entry;
mod signals;

pub use crate::scenario::{MAX_SAMPLES, ModelSpec, PlantSpec, Scenario, SimError};
pub use entry::{
    DT_TOLERANCE, simulate, simulate_any_into, simulate_built_into, simulate_into, simulate_plant,
    simulate_plant_into,
};
pub(crate) use signals::Value;
pub use signals::{Column, ColumnMut, LogField, Record, Run, SIGNALS, Sample, Signal, SignalKind};

/// The physical range of a simulated speed, rpm: a run whose true speed
/// leaves `[-MAX_SPEED_RPM, MAX_SPEED_RPM]` has diverged
/// ([`Run::diverged_at`]). 1e7 rpm is ten times the fastest electric
/// machines built, and a rotor of 1 mm radius turning at it has a tip
/// speed of 1 km/s, beyond the burst speed of any rotor material: no
/// drive reaches it, so a speed beyond it is the closed loop or the
/// integration diverging (a sample period or RK4 step too long for the
/// plant, gains that destabilise it), not a motor. The loop tests it where
/// it tests that the speed is finite, at no cost per sample.
pub const MAX_SPEED_RPM: f64 = 1e7;
