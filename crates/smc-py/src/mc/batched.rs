//! The Monte Carlo on motor-plant's batched engine
//! (`motor_plant::batch`): the runs in groups of lanes, each group a pure
//! function of its runs' indices, on the same rayon pool as the scalar
//! path. A run the engine hands back (a fault or restart of the
//! controller), and one that does not settle (whether it failed with the
//! actuator saturated needs its recorded command, which the engine does
//! not keep), is redone on the scalar path, and a run whose plant draw is
//! refused fails as it does there, so the rows are the scalar path's to
//! rounding (`tanh`, `|s|^alpha`; see the engine's docs), whatever the
//! thread count, the grouping or the shards.

use std::sync::atomic::Ordering;

use motor_plant::Run as CoreRun;
use motor_plant::Scenario as CoreScenario;
use motor_plant::batch::{self, BatchSetup, LANES, LaneOutcome};
use motor_plant::controllers::ControllerSetup;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use rayon::prelude::*;

use super::Progress;
use super::pool::{pool_of, room};
use super::runs::{Row, SETTLING, Span, run_one};
use crate::convert::value_error;
use crate::sim::MetricOptions;

/// Which path runs a Monte Carlo: `engine` is `"auto"` (default: the
/// batched engine where it covers the configuration), `"batched"` (an
/// error naming what it does not cover) or `"scalar"`.
pub(super) fn choose(
    engine: Option<&str>,
    setup: &ControllerSetup,
    scenario: &CoreScenario,
    opts: &MetricOptions,
    span: &Span,
) -> PyResult<Option<BatchSetup>> {
    let mode = engine.unwrap_or("auto");
    if !matches!(mode, "auto" | "batched" | "scalar") {
        return Err(value_error(format!(
            "`engine` must be \"auto\", \"batched\" or \"scalar\", not {mode:?}"
        )));
    }
    if mode == "scalar" {
        return Ok(None);
    }
    let covered = if span.t_start.is_some() || span.t_end.is_some() || span.disturbance_at.is_some()
    {
        Err(batch::NotCovered(
            "metrics over a span (t_start, t_end or disturbance_at)",
        ))
    } else if span.cutoff_hz.is_some() {
        Err(batch::NotCovered(
            "the RMS of the command above a cutoff (`cutoff_hz`), a spectral metric of the \
             recorded command",
        ))
    } else {
        let o = batch::MetricOptions {
            band: opts.band,
            window: opts.window,
            reaching_eps: opts.reaching_eps,
        };
        BatchSetup::new(setup, scenario, &o).map_err(|e| value_error(e.to_string()))?
    };
    match (covered, mode) {
        (Ok(b), _) => Ok(Some(b)),
        (Err(why), "batched") => Err(value_error(format!("`engine`=\"batched\": {why}"))),
        (Err(_), _) => Ok(None),
    }
}

/// Runs per parallel task: a few groups, so that a task's cost dwarfs its
/// scheduling.
const TASK: usize = 2 * LANES;

/// The rows of runs `0..n` on the batched engine, `scenario_of(i)` the
/// scenario of run `i`, on a pool of `n_threads` with the GIL released.
#[allow(clippy::too_many_arguments)]
pub(super) fn run<F>(
    py: Python<'_>,
    n: usize,
    n_threads: Option<usize>,
    progress: Option<&Progress>,
    engine: &BatchSetup,
    setup: &ControllerSetup,
    opts: &MetricOptions,
    span: &Span,
    scenario_of: F,
) -> PyResult<Vec<Option<Row>>>
where
    F: Fn(usize) -> CoreScenario + Send + Sync,
{
    let pool = pool_of(n_threads)?;
    let done = progress.map(|p| p.done.clone());
    let cancel = progress.map(|p| p.cancel.clone());
    let mut rows: Vec<Option<Row>> = room(n, "n_runs")?;
    rows.resize(n, None);
    py.detach(|| {
        pool.install(|| {
            rows.par_chunks_mut(TASK)
                .enumerate()
                .for_each(|(task, chunk)| {
                    if cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed)) {
                        return;
                    }
                    let first = task * TASK;
                    let scenarios: Vec<CoreScenario> =
                        (0..chunk.len()).map(|k| scenario_of(first + k)).collect();
                    // the runs whose plant is drawn; the others fail as on
                    // the scalar path
                    let mut plants = Vec::with_capacity(chunk.len());
                    let mut which = Vec::with_capacity(chunk.len());
                    for (k, s) in scenarios.iter().enumerate() {
                        match batch::lane_plant(s) {
                            Ok(p) => {
                                plants.push(p);
                                which.push(k);
                            }
                            Err(_) => chunk[k] = Some(Row::failed()),
                        }
                    }
                    let mut out = vec![LaneOutcome::Pending; plants.len()];
                    engine.run(&plants, &mut out);
                    let mut scratch: Option<CoreRun> = None;
                    for (&k, o) in which.iter().zip(&out) {
                        chunk[k] = Some(match *o {
                            // a settled run cannot have failed, saturated
                            // or not; one that did not settle is redone on
                            // the scalar path, which records the command
                            // `failed_saturated` reads
                            LaneOutcome::Done {
                                metrics,
                                chattering: [tv, ci, sd],
                            } if !metrics[SETTLING].is_nan() => Row {
                                metrics,
                                chattering: [tv, ci, sd, f64::NAN],
                                ok: true,
                                diverged: false,
                                recovery: [f64::NAN; 2],
                                failed_saturated: false,
                                // the engine runs no encoder supervision
                                sensor_fault: false,
                            },
                            _ => {
                                let run = scratch.get_or_insert_with(CoreRun::default);
                                run_one(setup, &scenarios[k], opts, span, run)
                            }
                        });
                    }
                    if let Some(d) = &done {
                        d.fetch_add(chunk.len(), Ordering::Relaxed);
                    }
                });
        });
    });
    if rows.iter().any(Option::is_none) {
        return Err(PyKeyboardInterrupt::new_err("cancelled"));
    }
    Ok(rows)
}
