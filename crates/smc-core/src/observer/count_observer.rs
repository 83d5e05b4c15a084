//! The linear count observer both encoder observers are built on.
//!
//! States are kept in counts and samples, so that every number is of the
//! order of one whatever the encoder and the sample rate:
//!
//! - `x[0]`: position in counts, measured from an integer anchor (the
//!   anchor follows the count, so `x[0]` stays in `[0, 1)` after every
//!   step and keeps its full precision however far the shaft turns);
//! - `x[1]`: speed, counts per sample;
//! - `x[2]`: acceleration, counts per sample^2;
//! - `x[3]` (model-based observer only): the lumped disturbance, counts
//!   per sample^3.
//!
//! Each sample: predict with the exactly discretised model and the
//! command applied over the last period (`x = F x + G u`), compare with the
//! count (`nu = count + 1/2 - x[0]`: a count of `N` means the position is
//! in `[N, N + 1)`, whose middle is `N + 1/2`), correct (`x += L nu`), and
//! move the integer part of `x[0]` into the anchor.
//!
//! The count is a hardware counter of `M` values ([`Encoder`](super::Encoder):
//! `2^bits`, or a counter modulus): the difference to the anchor is taken
//! modulo `M` and read as signed, so the counter may wrap any number of
//! times, and the anchor is kept in `[0, M)`. The innovation is limited to
//! half the counter range or half a revolution, whichever is smaller: a
//! count farther away than that cannot be told apart from an alias, and
//! the limit keeps a glitch of any size (a bit flip, a counter reset) a
//! bounded disturbance whose effect decays at the observer's rate. A raw
//! value at or beyond a counter modulus is no count: the step takes the
//! count the prediction expects instead (a correction within half a
//! count of none), and the first count waits for a valid one.
//!
//! (`N` below is the number of states, not the counter's modulus.)
//!
//! The step on a running `2^bits` counter is the common case and the
//! cheap one: one test of `phase` tells it from every other (not started,
//! another modulus), which is taken out of line.

use super::Estimate;
use super::counter::{Counter, Modulus, PowerOfTwo};
use crate::real::Real;

/// `phase`: started, on a `2^bits` counter.
pub(crate) const RUNNING: u8 = 0;
/// `phase` bit: not started (the next valid count initialises).
pub(crate) const IDLE: u8 = 1;
/// `phase` bit: a counter whose modulus is not a power of two (`wrap` is
/// the modulus).
pub(crate) const MODULAR: u8 = 2;

/// `update_other` of an encoder observer on a [`CountObserver`] in its
/// field `core`, with the observer's own method `$report` (where given)
/// applied to the estimate the core returns on a start. One definition
/// for both encoder observers.
macro_rules! update_other {
    ($($report:ident)?) => {
        /// The step off the count observer's fast path (see
        /// `CountObserver::begin_other`): through this observer's own
        /// `update`, so that the step's code exists once.
        #[cold]
        #[inline(never)]
        fn update_other(&mut self, count: u32) -> Estimate<T> {
            match self.core.begin_other(count) {
                None => {
                    let e = self.core.estimate();
                    $(let e = self.$report(e);)?
                    e
                }
                Some(r) => {
                    let e = self.update(r.count());
                    self.core.end_other(r);
                    e
                }
            }
        }
    };
}
pub(crate) use update_other;

/// The observer's matrices and state; `N` = 3 (tracking) or 4 (model).
/// Built by `from_f64` ([`crate::const_build`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CountObserver<T, const N: usize> {
    /// Transition matrix, per sample.
    pub(crate) f: [[T; N]; N],
    /// Input vector, states per volt.
    pub(crate) g: [T; N],
    /// Correction gain.
    pub(crate) l: [T; N],
    /// Largest innovation taken, counts.
    pub(crate) nu_max: T,
    /// Integer anchor of the position, counts, in `[0, M)` (`M` the
    /// counter's modulus).
    pub(crate) anchor: u32,
    /// Scaled states, see the module docs.
    pub(crate) x: [T; N],
    /// Command applied over the current sample period, V.
    pub(crate) u: T,
    /// [`RUNNING`], or the bits [`IDLE`] and [`MODULAR`].
    pub(crate) phase: u8,
    /// A `2^bits` counter: the mask `2^bits - 1` and the shift that
    /// sign-extends a `bits`-bit difference; with [`MODULAR`], the
    /// modulus (and `shift` 0).
    pub(crate) wrap: u32,
    pub(crate) shift: u32,
    /// From counts per sample (and per sample^2, ^3) to krpm (krpm/s,
    /// krpm/s^2): `60 / (cpr dt RPM_PER_UNIT)`, then divided by `dt` once
    /// and twice.
    pub(crate) to_speed: T,
    pub(crate) to_accel: T,
    pub(crate) to_dist: T,
    pub(crate) dt: T,
}

/// A step off the fast path that the wrapping observer completes: step as
/// on a running `2^32` counter on `count` (the offset from the anchor),
/// then hand this to [`CountObserver::end_other`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Resume {
    count: u32,
    anchor: u32,
    modulus: u32,
}

impl Resume {
    /// The count to step on.
    pub(crate) fn count(&self) -> u32 {
        self.count
    }
}

impl<T: Real, const N: usize> CountObserver<T, N> {
    /// The `2^bits` counter (meaningful without [`MODULAR`]).
    #[inline(always)]
    fn power_of_two(&self) -> PowerOfTwo {
        PowerOfTwo {
            mask: self.wrap,
            shift: self.shift,
        }
    }

    /// True when started on a `2^bits` counter: the step is
    /// [`update_running`](Self::update_running); otherwise it is
    /// [`begin_other`](Self::begin_other).
    #[inline(always)]
    pub(crate) fn is_running(&self) -> bool {
        self.phase == RUNNING
    }

    /// The step, started on a `2^bits` counter: predict, correct, re-anchor.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // x = F x + G u, read as algebra
    pub(crate) fn update_running(&mut self, count: u32) -> Estimate<T> {
        let c = self.power_of_two();
        // Predict.
        let mut p = [T::zero(); N];
        for i in 0..N {
            let mut s = self.g[i] * self.u;
            for j in 0..N {
                s = s + self.f[i][j] * self.x[j];
            }
            p[i] = s;
        }
        // Innovation, limited.
        let z = T::c(f64::from(c.diff(count & c.mask, self.anchor))) + T::c(0.5);
        let nu = crate::real::clamp_sym(z - p[0], self.nu_max);
        let mut x = p;
        for i in 0..N {
            x[i] = x[i] + self.l[i] * nu;
        }
        if !crate::real::all_finite(x) {
            return self.estimate();
        }
        // Re-anchor: the integer part of the position moves to the anchor
        // (when it is within i32). `x - floor(x)` is never -0, and `+ 0`
        // makes the one difference of `whole`, +0 where `floor(-0)` is -0,
        // none.
        if let Some((n, whole)) = crate::real::floor_i32(x[0]) {
            x[0] = x[0] - whole + T::zero();
            self.anchor = c.advance(self.anchor, n);
        }
        self.x = x;
        self.estimate()
    }

    /// The step when not running: the first count initialises (a raw
    /// value beyond a counter modulus is none: the observer waits), and
    /// `None` is returned. On a running counter of another modulus, the
    /// step is that of a `2^32` counter on the count's offset from the
    /// anchor (modulo the counter): the observer is switched to it and the
    /// offset returned, for the caller to step on with
    /// [`update_running`](Self::update_running) and to switch back with
    /// [`end_other`](Self::end_other). (The wrapping observer steps through
    /// its own out-of-line `update`, so the step's code exists once.) A
    /// raw value beyond the modulus is taken as the count the prediction
    /// expects, so the correction is within half a count of none.
    #[cold]
    #[inline(never)]
    pub(crate) fn begin_other(&mut self, count: u32) -> Option<Resume> {
        if self.phase & MODULAR == 0 {
            self.start(self.power_of_two().reduce(count));
            return None;
        }
        let m = Modulus(self.wrap);
        if self.phase & IDLE != 0 {
            self.start(m.reduce(count));
            return None;
        }
        let offset = match m.reduce(count) {
            Some(c) => m.diff(c, self.anchor),
            None => self.predicted_offset(),
        };
        let resume = Resume {
            count: offset as u32,
            anchor: self.anchor,
            modulus: m.0,
        };
        let whole = PowerOfTwo::of_bits(32);
        self.phase = RUNNING;
        self.wrap = whole.mask;
        self.shift = whole.shift;
        self.anchor = 0;
        Some(resume)
    }

    /// Back to the counter of another modulus after the step on
    /// [`Resume::count`]: the whole counts the step moved into the anchor
    /// move the anchor, modulo the counter.
    #[cold]
    #[inline(never)]
    pub(crate) fn end_other(&mut self, resume: Resume) {
        let m = Modulus(resume.modulus);
        let moved = self.anchor as i32;
        self.phase = MODULAR;
        self.wrap = m.0;
        self.shift = 0;
        self.anchor = m.advance(resume.anchor, moved);
    }

    /// The predicted position's whole counts from the anchor (0 when not
    /// finite or beyond `i32`): `floor` by [`crate::real::floor_i32`], the
    /// same integer without the software `floor` of a Cortex-M4F.
    #[allow(clippy::needless_range_loop)]
    fn predicted_offset(&self) -> i32 {
        let mut s = self.g[0] * self.u;
        for j in 0..N {
            s = s + self.f[0][j] * self.x[j];
        }
        crate::real::floor_i32(s).map_or(0, |(n, _)| n)
    }

    /// The whole step, for the tests (the observers step through
    /// `is_running`, `update_running` and `begin_other` themselves).
    #[cfg(test)]
    pub(crate) fn update(&mut self, count: u32) -> Estimate<T> {
        if self.is_running() {
            return self.update_running(count);
        }
        match self.begin_other(count) {
            None => self.estimate(),
            Some(r) => {
                let e = self.update_running(r.count());
                self.end_other(r);
                e
            }
        }
    }

    /// Initialises at the count `count` (at rest), or waits for one.
    fn start(&mut self, count: Option<u32>) {
        if let Some(count) = count {
            self.anchor = count;
            self.x = [T::zero(); N];
            self.x[0] = T::c(0.5);
            self.phase &= !IDLE;
        }
    }

    /// The command of the coming period. A command is a fault, taken as
    /// 0 V, when it is not finite or when by itself it would change the
    /// speed within one sample by more than the innovation limit
    /// (`|g[1] u| > nu_max`, counts per sample: a speed the count cannot
    /// tell from an alias, so no drive can apply it and no count could
    /// correct it). The tracking observer's `g` is zero: it only refuses
    /// a non-finite command.
    #[inline]
    pub(crate) fn apply(&mut self, u: T) {
        let plausible = u.is_finite() && (self.g[1] * u).abs() <= self.nu_max;
        self.u = if plausible { u } else { T::zero() };
    }

    /// The largest command (V) [`apply`](Self::apply) takes, `nu_max /
    /// |g[1]|` (infinite for the tracking observer).
    #[cfg(test)]
    pub(crate) fn u_limit(&self) -> T {
        self.nu_max / self.g[1].abs()
    }

    pub(crate) fn init(&mut self, count: u32, y: T) {
        self.reset();
        let count = if self.phase & MODULAR == 0 {
            self.power_of_two().reduce(count)
        } else {
            Modulus(self.wrap).reduce(count)
        };
        // a raw value beyond a counter modulus is no count: not started
        let Some(count) = count else {
            return;
        };
        self.anchor = count;
        self.x[0] = T::c(0.5);
        // a speed whose count rate is not finite (beyond the float range)
        // starts at rest, as a non-finite one does
        let rate = y / self.to_speed;
        if rate.is_finite() {
            self.x[1] = rate;
        }
        self.phase &= !IDLE;
    }

    pub(crate) fn reset(&mut self) {
        self.x = [T::zero(); N];
        self.anchor = 0;
        self.u = T::zero();
        self.phase |= IDLE;
    }

    /// The state of `old` (estimate, anchor, command, whether started) in
    /// this observer's matrices: for a live re-tuning, where only the
    /// gains change.
    pub(crate) fn take_state(&mut self, old: &Self) {
        self.x = old.x;
        self.anchor = old.anchor;
        self.u = old.u;
        // whether started; the counter kind is the same in both
        self.phase = (self.phase & !IDLE) | (old.phase & IDLE);
    }

    #[inline(always)]
    pub(crate) fn speed_counts(&self) -> T {
        self.x[1]
    }

    #[inline(always)]
    pub(crate) fn speed_scale(&self) -> T {
        self.to_speed
    }

    #[inline]
    pub(crate) fn estimate(&self) -> Estimate<T> {
        Estimate {
            y: self.x[1] * self.to_speed,
            y_dot: self.x[2] * self.to_accel,
            d: if N > 3 {
                self.x[N - 1] * self.to_dist
            } else {
                T::zero()
            },
        }
    }

    pub(crate) fn is_started(&self) -> bool {
        self.phase & IDLE == 0
    }

    pub(crate) fn dt(&self) -> T {
        self.dt
    }

    pub(crate) fn gain(&self) -> [T; N] {
        self.l
    }

    /// The position, counts, modulo the counter: the anchor and the
    /// fraction above it.
    #[cfg(test)]
    pub(crate) fn position_counts(&self) -> (u32, T) {
        (self.anchor, self.x[0])
    }
}
