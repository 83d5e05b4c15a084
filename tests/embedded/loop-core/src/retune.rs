//! The live re-tune cases: the closed loop of [`crate::run`] (no count
//! fault) with the 2-SMC re-tuned between samples, `lambda1` scaled by
//! [`LAMBDA1_SCALE`] before samples [`RETUNE_AT`] (the other gains kept),
//! with `set_config`, which rebases the surface filter state so that the
//! command stays continuous. The firmware times each re-tune call and
//! measures its code; the host runs the same and both print a `RESULT`
//! line, compared bit for bit.

use core::mem::size_of;

use smc_core::controller::second_order::{EquivalentTerm, SecondOrderSmc, SecondOrderState};
use smc_core::switching::SwitchingFunction;
use smc_core::{Controller, Measurement, NominalModel, Reference};

use crate::cases::{Case, eker2smc, prrl2smc, prrl2smc_implicit, prrl2smc_sqrt};
use crate::{H, LoopResult, Plant, SET_POINT, STEPS, Tally};

/// The samples before which the controller is re-tuned.
pub const RETUNE_AT: [u32; 4] = [1000, 2000, 3000, 4000];
/// The factor on the designed `lambda1` of each re-tune.
pub const LAMBDA1_SCALE: [f32; 4] = [1.5, 0.7, 2.0, 1.0];

/// A re-tune of `lambda1` of a 2-SMC: the `i`-th one of [`RETUNE_AT`].
/// Returns whether `set_config` accepted the gains.
pub fn retune_lambda1<E, W>(c: &mut SecondOrderSmc<f32, E, W>, base: f32, i: usize) -> bool
where
    E: EquivalentTerm<f32> + Clone,
    W: SwitchingFunction<f32> + Clone,
{
    let mut cfg = c.config();
    cfg.lambda1 = base * LAMBDA1_SCALE.get(i).copied().unwrap_or(1.0);
    c.set_config(cfg).is_ok()
}

/// Receives each re-tune case with its concrete controller type and its
/// re-tune (`retune(c, i)` before sample `RETUNE_AT[i]`).
pub trait VisitRetune {
    /// Called once per case.
    fn visit_retune<C: Controller<f32>, F: Fn(&mut C, usize) -> bool>(
        &mut self,
        case: &Case,
        ctrl: C,
        retune: F,
    );
}

/// The closed loop of [`crate::run`] from rest with the re-tunes: `retune`
/// is called with the controller and the index of the re-tune before
/// samples [`RETUNE_AT`]. A refused re-tune counts as a flagged step.
pub fn run_retuned<C: Controller<f32>>(
    ctrl: &mut C,
    mut retune: impl FnMut(&mut C, usize) -> bool,
) -> LoopResult {
    let model = NominalModel::<f32>::paper();
    let reference = Reference::constant(SET_POINT);
    let mut plant = Plant::default();
    let mut tally = Tally::new();
    let mut next = 0;
    for k in 0..STEPS {
        if next < RETUNE_AT.len() && k == RETUNE_AT[next] {
            if !retune(ctrl, next) {
                tally.flag();
            }
            next += 1;
        }
        let m = Measurement::full(plant.y, plant.v);
        let out = ctrl.step(&reference, &m);
        tally.add(&out);
        plant.rk4(&model, out.u, H);
    }
    tally.result(plant.y, None)
}

/// The case's facts: its name and sizes.
fn case<C>(name: &'static str, c: &C) -> Case {
    Case::of(name, Some(size_of::<SecondOrderState<f32>>()), c)
}

/// Visits every re-tune case, in the order the lines are printed.
pub fn for_each_retune_case<V: VisitRetune>(v: &mut V) {
    let c = prrl2smc();
    let base = c.lambda1();
    v.visit_retune(&case("RETUNE_PRRL2SMC", &c), c, move |c, i| {
        retune_lambda1(c, base, i)
    });
    let c = prrl2smc_sqrt();
    v.visit_retune(&case("RETUNE_PRRL2SMC_SQRT", &c), c, move |c, i| {
        retune_lambda1(c, base, i)
    });
    let c = prrl2smc_implicit();
    v.visit_retune(&case("RETUNE_PRRL2SMC_IMPLICIT", &c), c, move |c, i| {
        retune_lambda1(c, base, i)
    });
    let c = eker2smc();
    v.visit_retune(&case("RETUNE_EKER2SMC_SIGN", &c), c, move |c, i| {
        retune_lambda1(c, base, i)
    });
}
