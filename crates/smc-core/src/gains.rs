//! The gain conditions of the 2-SMC (printed with Eq. 15, corrected by
//! docs/PAPER.md, E8): `lambda1 > 1 / (Cn kd)` and `ks > Dmax / Cn`.
//!
//! The second condition is what makes the Lyapunov function
//! `V = kd Cn lambda1 s^2/2 + s'^2/2` decrease despite a disturbance
//! `|D| <= Dmax`: `V' <= -kd |s'| (Cn ks - Dmax)` with `w = sign` (docs/PAPER.md).
//! The first is the paper's; with the corrected Lyapunov function it is no
//! longer needed for stability but is kept as the paper states it.

use core::fmt;

use crate::error::{Result, check};
use crate::real::Real;

/// One inequality `value > bound`, with its margin `value - bound`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition<T> {
    /// The gain's value.
    pub value: T,
    /// The strict lower bound it must exceed.
    pub bound: T,
}

impl<T: Real> Condition<T> {
    /// True when `value > bound`.
    pub fn holds(&self) -> bool {
        self.value > self.bound
    }
    /// `value - bound`: positive when the condition holds.
    pub fn margin(&self) -> T {
        self.value - self.bound
    }
}

/// Both gain conditions evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainReport<T> {
    /// `lambda1 > 1 / (Cn kd)`.
    pub lambda1: Condition<T>,
    /// `ks > Dmax / Cn`.
    pub ks: Condition<T>,
}

/// Which conditions fail, and by how much: returned by
/// [`GainReport::ensure`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainViolation<T>(pub GainReport<T>);

impl<T: Real> GainReport<T> {
    /// Evaluates the conditions for model gain `cn > 0`, surface gain
    /// `kd > 0`, switching gains `lambda1`, `ks` (V) and disturbance bound
    /// `dmax >= 0` (krpm/s^2).
    pub fn new(cn: T, kd: T, lambda1: T, ks: T, dmax: T) -> Result<Self> {
        let cn = check::positive("cn", cn)?;
        let kd = check::positive("kd", kd)?;
        let lambda1 = check::finite("lambda1", lambda1)?;
        let ks = check::finite("ks", ks)?;
        let dmax = check::non_negative("dmax", dmax)?;
        Ok(Self {
            lambda1: Condition {
                value: lambda1,
                bound: T::one() / (cn * kd),
            },
            ks: Condition {
                value: ks,
                bound: dmax / cn,
            },
        })
    }
    /// True when both conditions hold.
    pub fn holds(&self) -> bool {
        self.lambda1.holds() && self.ks.holds()
    }
    /// `Ok(self)` when both hold, otherwise the violation.
    pub fn ensure(self) -> core::result::Result<Self, GainViolation<T>> {
        if self.holds() {
            Ok(self)
        } else {
            Err(GainViolation(self))
        }
    }
}

impl<T: Real + fmt::Display> fmt::Display for GainViolation<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = &self.0;
        let mut first = true;
        for (name, c, rule) in [
            ("lambda1", &r.lambda1, "1/(Cn kd)"),
            ("ks", &r.ks, "Dmax/Cn"),
        ] {
            if !c.holds() {
                if !first {
                    write!(f, "; ")?;
                }
                first = false;
                write!(
                    f,
                    "gain condition {name} > {rule} fails: {name} = {} but the bound is {} (short by {})",
                    c.value,
                    c.bound,
                    -c.margin()
                )?;
            }
        }
        Ok(())
    }
}

impl<T: Real + fmt::Display> core::error::Error for GainViolation<T> {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_numbers() {
        // Cn = 644.0997, kd = 0.5: 1/(Cn kd) = 0.0031051...; Dmax = 100: ks > 0.15526
        let r = GainReport::new(644.0997_f64, 0.5, 0.01, 0.2, 100.0).unwrap();
        assert!((r.lambda1.bound - 1.0 / 322.04985).abs() < 1e-12);
        assert!((r.ks.bound - 100.0 / 644.0997).abs() < 1e-12);
        assert!(r.holds());
        assert!(r.ensure().is_ok());
    }

    #[test]
    fn says_which_fails_and_by_how_much() {
        let r = GainReport::new(100.0_f64, 0.5, 0.01, 1.0, 200.0).unwrap();
        // lambda1 bound 0.02 (fails by 0.01); ks bound 2 (fails by 1)
        assert!(!r.lambda1.holds() && !r.ks.holds());
        let v = r.ensure().unwrap_err();
        let msg = std::format!("{v}");
        assert!(
            msg.contains("lambda1 = 0.01 but the bound is 0.02 (short by 0.01)"),
            "{msg}"
        );
        assert!(
            msg.contains("ks = 1 but the bound is 2 (short by 1)"),
            "{msg}"
        );
        let r = GainReport::new(100.0_f64, 0.5, 0.03, 1.0, 200.0).unwrap();
        let msg = std::format!("{}", r.ensure().unwrap_err());
        assert!(
            !msg.contains("lambda1") && msg.starts_with("gain condition ks"),
            "{msg}"
        );
        assert_eq!(
            GainReport::new(100.0_f64, 0.5, 0.03, 1.0, -1.0),
            Err(crate::Error::Negative("dmax"))
        );
    }
}
