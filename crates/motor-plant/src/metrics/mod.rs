//! Performance metrics of a recorded response, on plain slices checked
//! once.
//!
//! Time `t` in s (strictly increasing), signals in any consistent unit
//! (rpm for speeds, V for the command). An input is checked once, into a
//! [`Signal`] (at least 2 finite samples) or a [`Series`] (a signal on a
//! strictly increasing time of the same length), and every metric is a
//! method of the checked input: the check returns a [`MetricError`] rather
//! than NaN, as does a metric whose parameter is out of range.
//!
//! ```
//! use motor_plant::metrics::{MetricError, Series, Signal};
//! let t = [0.0, 0.1, 0.2, 0.3];
//! let y = [0.0, 0.6, 1.1, 1.0];
//! let s = Series::new(&t, "y", &y)?;
//! assert!(s.rise_time(0.0, 1.0)? > 0.0);
//! assert!((Signal::new("y", &y)?.overshoot(0.0, 1.0)? - 10.0).abs() < 1e-9);
//! assert_eq!(Series::new(&t, "y", &y[..3]), Err(MetricError::LengthMismatch { a: "t", b: "y" }));
//! # Ok::<(), MetricError>(())
//! ```
//!
//! Two concepts: the step response ([`step`]: rise and settling time,
//! overshoot, steady-state error, error integrals, effort, reaching time,
//! disturbance recovery, and all of them at once in [`StepMetrics`]) and
//! chattering with the command's spectrum ([`chattering`]: the chattering
//! index, the RMS above a cutoff, the dominant frequency, standard
//! deviation and RMS, all at once in [`ChatteringMetrics`]).

use core::fmt;

pub mod chattering;
pub mod step;

pub use chattering::{
    ChatteringMetrics, DEFAULT_CUTOFF_HZ, DEFAULT_WINDOW_FRACTION, Detrend, UNIFORM_RTOL,
    UniformSeries, steady_chattering, steady_rms_above_cutoff, steady_window, step_window,
};
pub use step::{Recovery, StepMetrics, StepResponse};

/// Why a metric could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum MetricError {
    /// The named input is empty (or too short: at least 2 samples).
    Empty(&'static str),
    /// Two inputs differ in length.
    LengthMismatch {
        /// First input.
        a: &'static str,
        /// Second input.
        b: &'static str,
    },
    /// The named input or parameter is NaN or infinite.
    NonFinite(&'static str),
    /// `t` is not strictly increasing.
    NotMonotonic(&'static str),
    /// The named parameter is out of its range (for example a zero step
    /// size or a non-positive band).
    BadParameter(&'static str),
    /// The signal never reaches the level the metric needs (for example
    /// the 90 % level of a rise time, or a band it ends outside of).
    NotReached(&'static str),
    /// `t` is not uniformly sampled (to [`UNIFORM_RTOL`]), as a DFT needs.
    NotUniform(&'static str),
}

impl fmt::Display for MetricError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MetricError::Empty(p) => write!(f, "`{p}` needs at least 2 samples"),
            MetricError::LengthMismatch { a, b } => write!(f, "`{a}` and `{b}` differ in length"),
            MetricError::NonFinite(p) => write!(f, "`{p}` must be finite"),
            MetricError::NotMonotonic(p) => write!(f, "`{p}` must be strictly increasing"),
            MetricError::BadParameter(p) => write!(f, "parameter `{p}` is out of range"),
            MetricError::NotReached(what) => write!(f, "the signal never reaches {what}"),
            MetricError::NotUniform(p) => write!(f, "`{p}` must be uniformly sampled"),
        }
    }
}

impl std::error::Error for MetricError {}

type Result<T> = core::result::Result<T, MetricError>;

/// A checked signal: at least 2 samples, all finite. Its name is the one
/// its errors (and those of a [`Series`] of it) give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Signal<'a> {
    name: &'static str,
    x: &'a [f64],
}

impl<'a> Signal<'a> {
    /// Checks `x`: [`MetricError::Empty`] with fewer than 2 samples,
    /// [`MetricError::NonFinite`] with a NaN or infinite one, each naming
    /// `name`.
    pub fn new(name: &'static str, x: &'a [f64]) -> Result<Self> {
        if x.len() < 2 {
            return Err(MetricError::Empty(name));
        }
        // A full pass without an early exit: the compiler vectorises it,
        // where a short-circuiting `any` runs element by element.
        if !x.iter().fold(true, |ok, v| ok & v.is_finite()) {
            return Err(MetricError::NonFinite(name));
        }
        Ok(Self { name, x })
    }

    /// The samples.
    pub fn samples(&self) -> &'a [f64] {
        self.x
    }

    /// The name the errors give.
    pub fn name(&self) -> &'static str {
        self.name
    }
}

/// Whether `t` increases strictly: `!(b > a)` fails, so that a NaN counts
/// as out of order; folded like [`Signal::new`]'s check.
fn increasing(t: &[f64]) -> bool {
    t.windows(2).fold(true, |ok, w| ok & (w[1] > w[0]))
}

/// A checked time series: the time `t` (s) and a signal of the same
/// length, both [`Signal`]s (`t` named `"t"`), `t` strictly increasing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Series<'a> {
    t: &'a [f64],
    x: Signal<'a>,
}

impl<'a> Series<'a> {
    /// Checks, in this order, `t` and `x` as [`Signal::new`] does, their
    /// lengths ([`MetricError::LengthMismatch`] of `"t"` and `name`) and
    /// that `t` increases strictly ([`MetricError::NotMonotonic`]).
    pub fn new(t: &'a [f64], name: &'static str, x: &'a [f64]) -> Result<Self> {
        let tc = Signal::new("t", t)?;
        let xc = Signal::new(name, x)?;
        Self::join(Ok(tc), Ok(xc), increasing(t))
    }

    /// The checks of [`Series::new`] from their parts, each computed once
    /// and shared by the series of one time axis: `t` as a signal, `x` as
    /// a signal, and whether `t` increases.
    pub(crate) fn join(
        t: Result<Signal<'a>>,
        x: Result<Signal<'a>>,
        t_increasing: bool,
    ) -> Result<Self> {
        let (t, x) = (t?, x?);
        if t.x.len() != x.x.len() {
            return Err(MetricError::LengthMismatch { a: "t", b: x.name });
        }
        if !t_increasing {
            return Err(MetricError::NotMonotonic("t"));
        }
        Ok(Self { t: t.x, x })
    }

    /// A series on a time already checked (finite, strictly increasing, of
    /// the length of `x`).
    pub(crate) fn on_checked_time(t: &'a [f64], x: Signal<'a>) -> Self {
        debug_assert!(t.len() == x.x.len() && increasing(t));
        Self { t, x }
    }

    /// The time, s.
    pub fn t(&self) -> &'a [f64] {
        self.t
    }

    /// The signal.
    pub fn signal(&self) -> Signal<'a> {
        self.x
    }

    /// The signal's samples.
    pub fn samples(&self) -> &'a [f64] {
        self.x.x
    }
}

fn finite(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(MetricError::NonFinite(name))
    }
}

/// `x`, finite ([`MetricError::NonFinite`]) and positive
/// ([`MetricError::BadParameter`]), each naming `name`.
fn positive(name: &'static str, x: f64) -> Result<f64> {
    let x = finite(name, x)?;
    if x <= 0.0 {
        return Err(MetricError::BadParameter(name));
    }
    Ok(x)
}
