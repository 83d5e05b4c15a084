//! Pieces every model-based controller of this module shares: reading and
//! checking the inputs, saturating the command, and the fault output.

use super::{Measurement, Output, Reference, Status};
use crate::error::{Result, check};
use crate::model::NominalModel;
use crate::real::{Real, clamp_sym};

/// The checked inputs of one step.
#[derive(Clone, Copy)]
pub(crate) struct Inputs<T> {
    pub e: T,
    pub e_dot: T,
    pub y: T,
    pub y_dot: T,
    pub r_ddot: T,
}

/// Reads one sample; `None` when an input is non-finite or y' is missing.
#[inline(always)]
pub(crate) fn read_inputs<T: Real>(r: &Reference<T>, m: &Measurement<T>) -> Option<Inputs<T>> {
    let y_dot = m.y_dot?;
    let inp = Inputs {
        e: r.r - m.y,
        e_dot: r.r_dot - y_dot,
        y: m.y,
        y_dot,
        r_ddot: r.r_ddot,
    };
    // e and e' are finite only if r, r', y, y' are (and their differences
    // do not overflow).
    if inp.e.is_finite() && inp.e_dot.is_finite() && inp.r_ddot.is_finite() {
        Some(inp)
    } else {
        None
    }
}

/// The output of a faulted step: the last good command, every other field
/// zero, and the FAULT flag.
#[inline(always)]
pub(crate) fn fault_output<T: Real>(last_u: T) -> Output<T> {
    Output {
        u: last_u,
        status: Status::FAULT,
        ..Output::default()
    }
}

/// Clamps the command. `None` for a NaN command (which a plain clamp would
/// silently map to a limit).
#[inline(always)]
pub(crate) fn saturate<T: Real>(u_raw: T, u_max: T) -> Option<(T, Status)> {
    if u_raw.is_nan() {
        return None;
    }
    let u = clamp_sym(u_raw, u_max);
    let status = if u != u_raw {
        Status::SATURATED
    } else {
        Status::NONE
    };
    Some((u, status))
}

/// Validated parameters shared by the model-based controllers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Plant<T> {
    pub model: NominalModel<T>,
    pub u_max: T,
    pub dt: T,
}

impl<T: Real> Plant<T> {
    pub fn new(model: NominalModel<T>, dt: T, u_max: T) -> Result<Self> {
        Ok(Self {
            model: NominalModel::new(model.an, model.bn, model.cn)?,
            dt: check::positive("dt", dt)?,
            u_max: check::positive("u_max", u_max)?,
        })
    }

    /// `yr'' + An ym' + Bn ym`: the model part of `e''` (Eq. 9, D = 0).
    #[inline(always)]
    pub fn model_terms(&self, inp: &Inputs<T>) -> T {
        inp.r_ddot + self.model.an * inp.y_dot + self.model.bn * inp.y
    }
}

/// A value that is only logged, made finite: an overflow keeps its sign
/// at the largest finite magnitude, and NaN (`0 * inf` of a difference
/// quotient over a subnormal `dt`, whose true value is 0) becomes 0.
#[inline(always)]
pub(crate) fn logged<T: Real>(x: T) -> T {
    if x.is_nan() {
        T::zero()
    } else {
        clamp_sym(x, T::max_value())
    }
}
