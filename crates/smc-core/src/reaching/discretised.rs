//! The discretisation of a reaching law as a choice: [`Discretisation`]
//! names it, [`Discretised`] is a law built in either, so one controller
//! type (and one spec) carries both.
//!
//! The explicit form is the law itself, bit for bit; the implicit form is
//! [`Implicit`] at the controller's sample period
//! ([`crate::reaching::implicit`] gives the construction and its cost).

use super::implicit::{Implicit, ImplicitRate};
use super::{ConstantRate, ReachingLaw};
use crate::error::Result;
use crate::real::{Real, clamp_sym};
use crate::switching::Saturation;

/// How a sampled controller evaluates its reaching law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Discretisation {
    /// Forward Euler: the rate at the sample, `rate(s)` (the paper's).
    #[default]
    Explicit,
    /// Backward Euler: the rate at the end of the step,
    /// [`ImplicitRate::implicit_rate`]; no numerical chattering.
    Implicit,
}

impl Discretisation {
    /// `true` for [`Discretisation::Explicit`] (serde skips the field then,
    /// so a spec's JSON names the choice only when it is not the default).
    pub fn is_explicit(&self) -> bool {
        *self == Discretisation::Explicit
    }
    /// The name used in JSON and Python, `"explicit"` or `"implicit"`.
    pub fn name(&self) -> &'static str {
        match self {
            Discretisation::Explicit => "explicit",
            Discretisation::Implicit => "implicit",
        }
    }
    /// The discretisation named `name` (as [`Discretisation::name`] gives).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "explicit" => Some(Discretisation::Explicit),
            "implicit" => Some(Discretisation::Implicit),
            _ => None,
        }
    }
}

/// A reaching law in the discretisation chosen at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Discretised<R, T> {
    /// The law as it is.
    Explicit(R),
    /// The law's implicit step at the sample period it holds.
    Implicit(Implicit<R, T>),
}

impl<T: Real, R: ImplicitRate<T>> Discretised<R, T> {
    /// `law` in the discretisation `d`; `dt > 0` (s) is the sample period
    /// of the controller that holds it (checked for the implicit form only).
    pub fn new(law: R, d: Discretisation, dt: T) -> Result<Self> {
        Ok(match d {
            Discretisation::Explicit => Discretised::Explicit(law),
            Discretisation::Implicit => Discretised::Implicit(Implicit::new(law, dt)?),
        })
    }
    /// Which discretisation this is.
    pub fn discretisation(&self) -> Discretisation {
        match self {
            Discretised::Explicit(_) => Discretisation::Explicit,
            Discretised::Implicit(_) => Discretisation::Implicit,
        }
    }
    /// The law.
    pub fn law(&self) -> &R {
        match self {
            Discretised::Explicit(law) => law,
            Discretised::Implicit(i) => i.law(),
        }
    }
}

impl<T: Real, R: ImplicitRate<T>> ReachingLaw<T> for Discretised<R, T> {
    #[inline(always)]
    fn rate(&self, s: T) -> T {
        match self {
            Discretised::Explicit(law) => law.rate(s),
            Discretised::Implicit(i) => i.rate(s),
        }
    }
}

/// The boundary layer `eps clamp(s / phi, -1, 1)`: its implicit step is
/// the same law with the layer widened by `h eps`,
/// `eps clamp(s / (phi + h eps), -1, 1)`. (Inside the layer the equation
/// `s~ + h eps s~ / phi = s` is linear, `s~ = s phi / (phi + h eps)`;
/// outside it `s~ = s - h eps sign(s)`, and the two meet at
/// `|s| = phi + h eps`.) At `phi -> 0` it is the implicit sign law,
/// `eps sat(s / (h eps))`.
impl<T: Real> ImplicitRate<T> for ConstantRate<T, Saturation<T>> {
    #[inline]
    fn implicit_rate(&self, s: T, h: T) -> T {
        let inv_phi = self.switching().inv_phi();
        // s / (phi + h eps) in the form that stays finite as phi -> 0
        let x = s * inv_phi / (T::one() + h * self.eps * inv_phi);
        self.eps * clamp_sym(x, T::one())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reaching::PowerRate;
    use crate::switching::Sign;

    #[test]
    fn explicit_is_the_law_bit_for_bit() {
        let law = PowerRate::new(20.0_f64, 0.5).unwrap();
        let d = Discretised::new(law, Discretisation::Explicit, 1e-4).unwrap();
        for s in [-3.0, -1e-9, 0.0, 2e-7, 0.4, 17.0] {
            assert_eq!(d.rate(s).to_bits(), law.rate(s).to_bits());
        }
        let i = Discretised::new(law, Discretisation::Implicit, 1e-4).unwrap();
        for s in [-3.0, -1e-9, 0.0, 2e-7, 0.4, 17.0] {
            assert_eq!(i.rate(s).to_bits(), law.implicit_rate(s, 1e-4).to_bits());
        }
        assert_eq!(i.discretisation(), Discretisation::Implicit);
        assert_eq!(i.law(), &law);
    }

    #[test]
    fn implicit_needs_a_positive_period() {
        let law = PowerRate::new(20.0_f64, 0.5).unwrap();
        assert_eq!(
            Discretised::new(law, Discretisation::Implicit, 0.0),
            Err(crate::Error::NotPositive("dt"))
        );
        // the explicit law does not use it
        assert!(Discretised::new(law, Discretisation::Explicit, 0.0).is_ok());
    }

    #[test]
    fn names_round_trip() {
        for d in [Discretisation::Explicit, Discretisation::Implicit] {
            assert_eq!(Discretisation::from_name(d.name()), Some(d));
        }
        assert_eq!(Discretisation::from_name("euler"), None);
        assert!(Discretisation::default().is_explicit());
    }

    /// The implicit boundary layer solves `s~ + h rate(s~) = s` with
    /// `rate(s~) = eps clamp(s~ / phi)`: inside the widened layer the
    /// linear equation `r (phi + h eps) = eps s` (relative residual
    /// `1e-12`), outside it `r = eps sign(s)`; the step never crosses the
    /// surface, is continuous across the layer's edge, and tends to the
    /// implicit sign law as `phi -> 0`.
    #[test]
    fn boundary_layer_solves_its_equation() {
        let (eps, h) = (3.0_f64, 1e-3);
        for phi in [1e-9, 1e-3, 0.5, 40.0] {
            let law = ConstantRate::new(eps, Saturation::new(phi).unwrap()).unwrap();
            let edge = phi + h * eps;
            for i in -400..=400 {
                let s = f64::from(i) * edge / 200.0;
                let r = law.implicit_rate(s, h);
                if s.abs() <= edge {
                    let residual = (r * edge - eps * s).abs();
                    assert!(residual <= 1e-12 * eps * edge, "phi {phi}, s {s}");
                } else {
                    assert_eq!(r, eps * s.signum(), "phi {phi}, s {s}");
                }
                assert!((s - h * r) * s >= -1e-15 * s * s, "crossed the surface");
            }
            let below = law.implicit_rate(edge * (1.0 - 1e-12), h);
            let above = law.implicit_rate(edge * (1.0 + 1e-12), h);
            assert!((below - above).abs() <= 1e-9 * eps);
        }
        let sign = ConstantRate::new(eps, Sign).unwrap();
        let thin = ConstantRate::new(eps, Saturation::new(1e-300).unwrap()).unwrap();
        for s in [-1.0, -1e-3, -1e-6, 0.0, 2e-3, 5e-3, 0.3] {
            let gap = (thin.implicit_rate(s, h) - sign.implicit_rate(s, h)).abs();
            assert!(gap <= 1e-12, "s {s}: {gap}");
        }
    }

    #[test]
    fn boundary_layer_in_f32_is_finite() {
        let law = ConstantRate::new(2.0_f32, Saturation::new(0.5).unwrap()).unwrap();
        for s in [f32::MAX, -f32::MAX, 1e-40, 0.0, -0.0, 0.3] {
            let r = law.implicit_rate(s, 1e-4);
            assert!(r.is_finite() && r.abs() <= 2.0, "{s}: {r}");
        }
    }
}
