//! The worker pool: the results' memory reserved up front, a pool of its
//! own per call, the runs with the GIL released, progress and
//! cancellation.

use std::sync::atomic::Ordering;

use motor_plant::Run as CoreRun;
use motor_plant::sim::Record;
use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError};
use pyo3::prelude::*;
use rayon::prelude::*;

use super::Progress;
use super::runs::Row;
use crate::convert::{usize_arg, value_error};

/// An empty vector with room for `n` items, reserved fallibly: a size the
/// arguments admit but memory does not raises a `MemoryError` naming
/// `param` (an infallible `Vec` growth would abort the interpreter).
pub(super) fn room<T>(n: usize, param: &str) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        let mib = n.saturating_mul(size_of::<T>()) >> 20;
        PyMemoryError::new_err(format!(
            "parameter `{param}`: no memory for the results of {n} runs \
             (one array of them needs {mib} MiB)"
        ))
    })?;
    Ok(v)
}

/// A pool of `n_threads` (all cores for `None`) of its own for every call
/// (not rayon's global one), so that a worker process forked after an
/// earlier call still works.
pub(super) fn pool_of(n_threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = n_threads {
        builder = builder.num_threads(t);
    }
    builder
        .build()
        .map_err(|e| value_error(format!("`n_threads`: cannot start the pool: {e}")))
}

/// The `n_threads` argument: `None` for all cores, else 1 to 1024.
pub(super) fn threads_arg(n_threads: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    n_threads
        .map(|t| usize_arg("n_threads", t, 1, 1024))
        .transpose()
}

/// Runs `jobs(i)` for every `i` in `0..n` on a pool of `n_threads` (all
/// cores for `None`), with the GIL released. The results' memory is
/// reserved before any run (a `MemoryError` naming `param` when it cannot
/// be); `KeyboardInterrupt` when cancelled.
pub(super) fn run_parallel<F>(
    py: Python<'_>,
    n: usize,
    param: &str,
    n_threads: Option<usize>,
    progress: Option<&Progress>,
    job: F,
) -> PyResult<Vec<Option<Row>>>
where
    F: Fn(usize, &mut CoreRun) -> Row + Send + Sync,
{
    let pool = pool_of(n_threads)?;
    let done = progress.map(|p| p.done.clone());
    let cancel = progress.map(|p| p.cancel.clone());
    let mut rows: Vec<Option<Row>> = room(n, param)?;
    py.detach(|| {
        pool.install(|| {
            (0..n)
                .into_par_iter()
                .map_init(
                    || CoreRun::recording(Record::METRICS),
                    |run, i| {
                        if cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed)) {
                            return None;
                        }
                        let row = job(i, run);
                        if let Some(d) = &done {
                            d.fetch_add(1, Ordering::Relaxed);
                        }
                        Some(row)
                    },
                )
                // into the reserved room: no reallocation
                .collect_into_vec(&mut rows);
        });
    });
    if rows.iter().any(Option::is_none) {
        return Err(PyKeyboardInterrupt::new_err("cancelled"));
    }
    Ok(rows)
}
