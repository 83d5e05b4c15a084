#![doc = include_str!("../README.md")]

mod callable;
mod controller_args;
mod controllers;
mod convert;
mod data;
mod design;
mod dynamics;
mod family;
mod laws;
mod mc;
mod models;
mod observers;
mod paper;
mod signals;
mod sim;
mod step_output;
mod surfaces;
mod tools;

use pyo3::prelude::*;

/// The extension's allocator: mimalloc instead of the C library's.
///
/// The signals a simulation records are handed to numpy without a copy,
/// and freed with the array. With glibc's allocator, buffers of 128 KiB and
/// more (a signal of 16,384 samples and up) were mapped afresh for every
/// call and unmapped when freed, and a heap whose top was free was
/// trimmed, so each call faulted its output pages in again: minor page
/// faults per `simulate` recording t, y and u, 46 at 1 s, 124 at 2 s, 359
/// at 5 s; recording every signal, 153 at 0.5 s and 715 at 2 s. On the
/// machine of BENCHMARKS.md ("Mimalloc") that made a 2 s run 1.5x as
/// slow per step as with mimalloc, and recording every signal of a 0.5 s
/// run 2-3x as slow. mimalloc keeps freed pages for reuse: the same calls
/// fault no page (`python/tests/test_memory.py` counts them), and a call
/// that faulted none before runs the same instructions. It is the
/// extension's own choice (the Rust crates set no allocator), and only
/// the extension's Rust code allocates through it: numpy, Python and other
/// extensions keep theirs. The local-dynamic TLS model (Cargo.toml)
/// because Python loads the extension with `dlopen`.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The native module `smc._native`; the `smc` package re-exports it.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("RPM_PER_UNIT", smc_core::RPM_PER_UNIT)?;
    m.add("METRIC_NAMES", sim::METRIC_NAMES.to_vec())?;
    m.add("MC_CHATTERING_NAMES", mc::MC_CHATTERING_NAMES.to_vec())?;
    m.add("SIGNAL_NAMES", sim::SIGNAL_NAMES.to_vec())?;
    // not in `__all__`: the units `SimulationResult.units` reads
    m.setattr("_SIGNAL_UNITS", sim::signal_units())?;
    m.add("CHATTERING_NAMES", sim::CHATTERING_NAMES.to_vec())?;
    // laws
    laws::register_switching(m)?;
    laws::register_reaching(m)?;
    m.add_class::<callable::CallableRate>()?;
    // not in `__all__`: the families as the package and its tests see them
    m.setattr("_FAMILIES", laws::families(m.py())?)?;
    m.add_class::<surfaces::LinearSurface>()?;
    m.add_class::<surfaces::PidSurface>()?;
    m.add_class::<models::NominalModel>()?;
    m.add_class::<models::Fopdt>()?;
    // signals
    signals::register_references(m)?;
    signals::register_disturbances(m)?;
    m.add_class::<signals::Sensor>()?;
    signals::register_uncertainties(m)?;
    // dynamics
    dynamics::register_estimators(m)?;
    dynamics::register_plants(m)?;
    // encoder observers
    observers::register_observers(m)?;
    // controllers
    m.add_class::<step_output::StepOutput>()?;
    controllers::register_controllers(m)?;
    // simulation
    m.add_class::<sim::Scenario>()?;
    m.add_class::<sim::Run>()?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::chattering_metrics, m)?)?;
    m.add_class::<mc::Progress>()?;
    m.add_function(wrap_pyfunction!(mc::montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(mc::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(mc::sweep_controllers, m)?)?;
    m.add_function(wrap_pyfunction!(mc::montecarlo_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(mc::montecarlo_plants, m)?)?;
    m.add_function(wrap_pyfunction!(mc::py_run_seed, m)?)?;
    // tools
    m.add_class::<tools::Identification>()?;
    for f in [
        wrap_pyfunction!(tools::rise_time, m)?,
        wrap_pyfunction!(tools::settling_time, m)?,
        wrap_pyfunction!(tools::overshoot, m)?,
        wrap_pyfunction!(tools::steady_state_error, m)?,
        wrap_pyfunction!(tools::iae, m)?,
        wrap_pyfunction!(tools::ise, m)?,
        wrap_pyfunction!(tools::itae, m)?,
        wrap_pyfunction!(tools::total_variation, m)?,
        wrap_pyfunction!(tools::control_energy, m)?,
        wrap_pyfunction!(tools::reaching_time, m)?,
        wrap_pyfunction!(tools::disturbance_recovery, m)?,
        wrap_pyfunction!(tools::identify_step, m)?,
        wrap_pyfunction!(tools::paper_design, m)?,
        wrap_pyfunction!(paper::paper_cases, m)?,
        wrap_pyfunction!(paper::paper_controllers, m)?,
    ] {
        m.add_function(f)?;
    }
    // design for any plant
    m.add_class::<design::PyDesign>()?;
    m.add_function(wrap_pyfunction!(design::py_dmax_from_uncertainty, m)?)?;
    family::members_as_all(m)
}
