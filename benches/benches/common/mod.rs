//! The criterion set-up the benchmark targets share.

use std::time::Duration;

use criterion::Criterion;

/// Criterion warmed up for 500 ms, then measuring for `measurement` in
/// `samples` samples.
pub fn config(measurement: Duration, samples: usize) -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(measurement)
        .sample_size(samples)
}
