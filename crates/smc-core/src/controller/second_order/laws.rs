//! The two laws of the second-order SMC: the damping terms of the
//! equivalent control (Eker's [`MeasuredRate`], the reaching law's
//! [`ReachingTerm`]), the aliases of the controllers built on them
//! ([`Prrl2Smc`], [`Prrl2SmcSqrt`], [`Prrl2SmcImplicit`], [`Eker2Smc`])
//! and their constructors.

use super::{SecondOrderConfig, SecondOrderSmc};
use crate::error::Result;
use crate::reaching::{Implicit, PowerRate, ReachingLaw, SqrtRate};
use crate::real::Real;
use crate::switching::{Sign, SwitchingFunction, Tanh};

/// The damping term of the equivalent control; see [the module docs](super).
pub trait EquivalentTerm<T: Real> {
    /// The term added inside the bracket of `u_eq`, given `beta`, `s`, `s'`.
    fn term(&self, beta: T, s: T, s_dot: T) -> T;
}

/// Eker's term `-beta s'`, from `s'' = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MeasuredRate;

impl<T: Real> EquivalentTerm<T> for MeasuredRate {
    #[inline(always)]
    fn term(&self, beta: T, _s: T, s_dot: T) -> T {
        -beta * s_dot
    }
}

/// The reaching-law term `beta rate(s)`, from `s'' = 0` and
/// `s' = -rate(s)` (Eq. 23 with the PRRL; any [`ReachingLaw`] works).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachingTerm<R>(pub R);

impl<T: Real, R: ReachingLaw<T>> EquivalentTerm<T> for ReachingTerm<R> {
    #[inline(always)]
    fn term(&self, beta: T, s: T, _s_dot: T) -> T {
        beta * self.0.rate(s)
    }
}

/// The paper's controller: 2-SMC with the power rate reaching law and
/// `tanh` switching.
pub type Prrl2Smc<T> = SecondOrderSmc<T, ReachingTerm<PowerRate<T>>, Tanh<T>>;

/// The paper's controller at the designed `alpha = 1/2`, with the
/// exponent in the type ([`SqrtRate`]): the same numbers as [`Prrl2Smc`]
/// at `alpha = 0.5`, bit for bit, without a general power in its step (the
/// smaller firmware).
pub type Prrl2SmcSqrt<T> = SecondOrderSmc<T, ReachingTerm<SqrtRate<T>>, Tanh<T>>;

/// The paper's controller with the power rate law in its implicit
/// (backward Euler) discretisation: no numerical chattering in steady
/// state ([`crate::reaching::implicit`]).
pub type Prrl2SmcImplicit<T> = SecondOrderSmc<T, ReachingTerm<Implicit<PowerRate<T>, T>>, Tanh<T>>;

/// Eker's 2-SMC with switching function `W` ([`Sign`], Eq. 15, or
/// [`Tanh`], Eq. 17).
pub type Eker2Smc<T, W = Sign> = SecondOrderSmc<T, MeasuredRate, W>;

impl<T: Real> Prrl2Smc<T> {
    /// The PRRL 2-SMC with reaching gain `k > 0`, exponent `alpha` in
    /// `(0, 1)` and `tanh` width `omega > 0` (units of `s'`).
    pub fn prrl(config: SecondOrderConfig<T>, k: T, alpha: T, omega: T) -> Result<Self> {
        Self::new(
            config,
            ReachingTerm(PowerRate::new(k, alpha)?),
            Tanh::new(omega)?,
        )
    }
}

impl<T: Real> Prrl2Smc<T> {
    /// [`retune`](SecondOrderSmc::retune) of the PRRL 2-SMC: new gains,
    /// reaching gain `k`, exponent `alpha` and `tanh` width `omega`,
    /// validated as by [`prrl`](Self::prrl); bumpless.
    pub fn retune_prrl(
        &mut self,
        config: SecondOrderConfig<T>,
        k: T,
        alpha: T,
        omega: T,
    ) -> Result<()> {
        self.retune(
            config,
            ReachingTerm(PowerRate::new(k, alpha)?),
            Tanh::new(omega)?,
        )
    }
}

impl<T: Real> Prrl2SmcImplicit<T> {
    /// The PRRL 2-SMC with the power rate law in its implicit
    /// discretisation at the controller's sample period
    /// ([`Implicit`]); the parameters as for
    /// [`Prrl2Smc::prrl`].
    pub fn prrl_implicit(config: SecondOrderConfig<T>, k: T, alpha: T, omega: T) -> Result<Self> {
        let law = Implicit::new(PowerRate::new(k, alpha)?, config.dt)?;
        Self::new(config, ReachingTerm(law), Tanh::new(omega)?)
    }
}

impl<T: Real> Prrl2SmcSqrt<T> {
    /// The PRRL 2-SMC at `alpha = 1/2` with reaching gain `k > 0` and
    /// `tanh` width `omega > 0`.
    pub fn prrl_sqrt(config: SecondOrderConfig<T>, k: T, omega: T) -> Result<Self> {
        Self::new(config, ReachingTerm(SqrtRate::new(k)?), Tanh::new(omega)?)
    }
}

impl<T: Real, W: SwitchingFunction<T>> Eker2Smc<T, W> {
    /// Eker's 2-SMC with switching function `w`.
    pub fn eker(config: SecondOrderConfig<T>, w: W) -> Result<Self> {
        Self::new(config, MeasuredRate, w)
    }
}
