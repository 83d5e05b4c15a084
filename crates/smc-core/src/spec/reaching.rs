//! Reaching laws `s' = -rate(s)` as data: one entry per member of
//! [`crate::reaching`]. A new law is its file in `reaching/` and one entry
//! here.

use super::switching::{AnySwitching, SwitchingSpec};
use crate::error::Error;
use crate::formula::{Formula, Params, Text};
use crate::reaching::{
    ConstantRate, Discretisation, Discretised, DoublePower, Exponential, FormulaRate, ImplicitRate,
    PowerRate, ReachingLaw,
};

family! {
    /// A reaching law `s' = -rate(s)`.
    pub enum ReachingSpec;
    /// A built reaching law.
    pub enum AnyReaching: ReachingLaw;
    build();
    dispatch {
        #[inline(always)]
        ref fn rate(s: f64) -> f64;
    }

    /// `eps w(s)`.
    ConstantRate {
        /// Rate, units of `s` per second.
        eps: f64,
        /// Switching function.
        switching: SwitchingSpec,
    } => ConstantRate<f64, AnySwitching> = ConstantRate::new(eps, switching.build()?)?,
        example Self::ConstantRate { eps: 2.0, switching: SwitchingSpec::Sign };
    /// `eps w(s) + q s`.
    Exponential {
        /// Rate, units of `s` per second.
        eps: f64,
        /// Proportional rate, 1/s.
        q: f64,
        /// Switching function.
        switching: SwitchingSpec,
    } => Exponential<f64, AnySwitching> = Exponential::new(eps, q, switching.build()?)?,
        example Self::Exponential { eps: 2.0, q: 5.0, switching: SwitchingSpec::Tanh { omega: 0.5 } };
    /// `k |s|^alpha sign(s)` (Eq. 21).
    PowerRate {
        /// Gain.
        k: f64,
        /// Exponent in (0, 1).
        alpha: f64,
    } => PowerRate<f64> = PowerRate::new(k, alpha)?,
        example Self::PowerRate { k: 20.0, alpha: 0.5 };
    /// `k1 |s|^alpha1 sign(s) + k2 |s|^alpha2 sign(s)`.
    DoublePower {
        /// Far-field gain.
        k1: f64,
        /// Far-field exponent (> 1).
        alpha1: f64,
        /// Near-field gain.
        k2: f64,
        /// Near-field exponent in (0, 1).
        alpha2: f64,
    } => DoublePower<f64> = DoublePower::new(k1, alpha1, k2, alpha2)?,
        example Self::DoublePower { k1: 2.0, alpha1: 1.5, k2: 3.0, alpha2: 0.5 };
    /// `rate(s)` given by a formula in `s` ([`crate::formula`]).
    FormulaRate {
        /// The formula, for example `k*abs(s)^alpha*sign(s) + q*s`.
        expr: Text,
        /// Its parameters by name, `{"k": 20, ...}`.
        params: Params,
    } => FormulaRate<f64> = FormulaRate::from_formula(&Formula { expr, params })?,
        example Self::formula_example();
}

impl ReachingSpec {
    /// The law `rate(s) = expr` with `params`; its text and parameters are
    /// checked here, the formula itself when it is built.
    pub fn formula(expr: &str, params: &[(&str, f64)]) -> Result<Self, Error> {
        let Formula { expr, params } = Formula::new(expr, params).map_err(Error::Formula)?;
        Ok(Self::FormulaRate { expr, params })
    }

    /// The formula of a [`ReachingSpec::FormulaRate`], `None` for the
    /// other members.
    pub fn as_formula(&self) -> Option<Formula> {
        match *self {
            Self::FormulaRate { expr, params } => Some(Formula { expr, params }),
            _ => None,
        }
    }

    /// The example of [`ReachingSpec::FormulaRate`]: the adaptive power rate.
    fn formula_example() -> Self {
        Self::formula(
            "k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s",
            &[("k", 20.0), ("phi", 0.5), ("q", 1.0)],
        )
        .unwrap_or(Self::PowerRate {
            k: 20.0,
            alpha: 0.5,
        })
    }
}

/// The laws whose implicit step [`AnyReaching`] has, for the error that
/// refuses the others.
const IMPLICIT_LAWS: &str = "the implicit discretisation exists for PowerRate, DoublePower, \
     ConstantRate with Sign or Saturation, and Exponential with Sign";

impl ReachingSpec {
    /// The law built in the discretisation `d` at the sample period `dt`
    /// (s) of the controller that holds it. The implicit form is refused,
    /// naming `discretisation`, for a law that has none.
    pub fn build_discretised(
        &self,
        d: Discretisation,
        dt: f64,
    ) -> Result<Discretised<AnyReaching, f64>, Error> {
        let law = self.build()?;
        if d == Discretisation::Implicit && !law.has_implicit() {
            return Err(Error::Inconsistent {
                name: "discretisation",
                why: IMPLICIT_LAWS,
            });
        }
        Discretised::new(law, d, dt)
    }
}

impl AnyReaching {
    /// Whether [`ImplicitRate::implicit_rate`] is this law's backward Euler
    /// step (for the others it is the explicit rate, and
    /// [`ReachingSpec::build_discretised`] refuses them).
    pub fn has_implicit(&self) -> bool {
        match self {
            AnyReaching::PowerRate(_) | AnyReaching::DoublePower(_) => true,
            AnyReaching::ConstantRate(l) => matches!(
                l.switching(),
                AnySwitching::Sign(_) | AnySwitching::Saturation(_)
            ),
            AnyReaching::Exponential(l) => matches!(l.switching(), AnySwitching::Sign(_)),
            AnyReaching::FormulaRate(_) => false,
        }
    }
}

impl ImplicitRate<f64> for AnyReaching {
    #[inline]
    fn implicit_rate(&self, s: f64, h: f64) -> f64 {
        match self {
            AnyReaching::PowerRate(l) => l.implicit_rate(s, h),
            AnyReaching::ConstantRate(l) => match *l.switching() {
                AnySwitching::Sign(w) => l.with_switching(w).implicit_rate(s, h),
                AnySwitching::Saturation(w) => l.with_switching(w).implicit_rate(s, h),
                _ => l.rate(s),
            },
            AnyReaching::Exponential(l) => match *l.switching() {
                AnySwitching::Sign(w) => l.with_switching(w).implicit_rate(s, h),
                _ => l.rate(s),
            },
            AnyReaching::DoublePower(l) => l.implicit_rate(s, h),
            AnyReaching::FormulaRate(l) => l.rate(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::switching::Sign;

    /// The family's implicit step is its member's, bit for bit, and a law
    /// without one is refused naming `discretisation`.
    #[test]
    fn implicit_dispatch_is_the_members_step() {
        let h = 1e-3;
        let laws = [
            ReachingSpec::PowerRate {
                k: 20.0,
                alpha: 0.5,
            },
            ReachingSpec::PowerRate {
                k: 20.0,
                alpha: 0.3,
            },
            ReachingSpec::DoublePower {
                k1: 2.0,
                alpha1: 1.5,
                k2: 3.0,
                alpha2: 0.5,
            },
            ReachingSpec::ConstantRate {
                eps: 2.0,
                switching: SwitchingSpec::Sign,
            },
            ReachingSpec::ConstantRate {
                eps: 2.0,
                switching: SwitchingSpec::Saturation { phi: 0.1 },
            },
            ReachingSpec::Exponential {
                eps: 2.0,
                q: 5.0,
                switching: SwitchingSpec::Sign,
            },
        ];
        let concrete = |spec: &ReachingSpec, s: f64| -> f64 {
            match *spec {
                ReachingSpec::PowerRate { k, alpha } => {
                    PowerRate::new(k, alpha).unwrap().implicit_rate(s, h)
                }
                ReachingSpec::DoublePower {
                    k1,
                    alpha1,
                    k2,
                    alpha2,
                } => DoublePower::new(k1, alpha1, k2, alpha2)
                    .unwrap()
                    .implicit_rate(s, h),
                ReachingSpec::ConstantRate {
                    eps,
                    switching: SwitchingSpec::Sign,
                } => ConstantRate::new(eps, Sign).unwrap().implicit_rate(s, h),
                ReachingSpec::ConstantRate {
                    eps,
                    switching: SwitchingSpec::Saturation { phi },
                } => {
                    let w = crate::switching::Saturation::new(phi).unwrap();
                    ConstantRate::new(eps, w).unwrap().implicit_rate(s, h)
                }
                ReachingSpec::Exponential {
                    eps,
                    q,
                    switching: SwitchingSpec::Sign,
                } => Exponential::new(eps, q, Sign).unwrap().implicit_rate(s, h),
                _ => unreachable!("not in the list"),
            }
        };
        for spec in laws {
            let law = spec.build_discretised(Discretisation::Implicit, h).unwrap();
            let explicit = spec.build_discretised(Discretisation::Explicit, h).unwrap();
            for s in [-3.0, -0.2, -1e-3, -1e-7, 0.0, 1e-9, 4e-4, 0.05, 2.0] {
                assert_eq!(
                    law.rate(s).to_bits(),
                    concrete(&spec, s).to_bits(),
                    "{spec:?} {s}"
                );
                assert_eq!(
                    explicit.rate(s).to_bits(),
                    spec.build().unwrap().rate(s).to_bits()
                );
            }
        }
        for spec in [
            ReachingSpec::ConstantRate {
                eps: 2.0,
                switching: SwitchingSpec::Tanh { omega: 0.5 },
            },
            ReachingSpec::Exponential {
                eps: 2.0,
                q: 5.0,
                switching: SwitchingSpec::Smooth { delta: 0.1 },
            },
        ] {
            let e = spec
                .build_discretised(Discretisation::Implicit, h)
                .unwrap_err();
            assert_eq!(e.name(), "discretisation");
            assert!(spec.build_discretised(Discretisation::Explicit, h).is_ok());
        }
    }
}
