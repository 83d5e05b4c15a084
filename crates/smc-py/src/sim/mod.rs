//! The scenario, the closed-loop simulation (GIL released) and the metrics
//! of a recorded run: the scenario class and its errors (`scenario`), the
//! metrics of a run and of a recorded command (`metrics`), the recorded
//! run and `simulate` (`run`).

mod metrics;
mod run;
mod scenario;

pub use metrics::{
    CHATTERING_NAMES, METRIC_NAMES, MetricOptions, chattering_metrics, metrics_of,
    metrics_of_signals,
};
pub use run::{Run, SIGNAL_NAMES, signal_units, simulate};
pub use scenario::{Scenario, is_nominal, scenario_err, uniform};
