//! Reaching laws `s' = -rate(s)` as data: the spec and built enums from
//! the members' table in [`crate::reaching`] (`reaching_table!`), and what
//! the data form does beyond building (sums of laws, the discretised
//! build, the implicit step's dispatch).

use super::switching::{AnySwitching, SwitchingSpec};
use crate::error::Error;
use crate::formula::{Params, Text};
use crate::reaching::{Discretisation, Discretised, ImplicitRate, ReachingLaw};

crate::reaching_table!(family {
    /// A reaching law `s' = -rate(s)`.
    pub enum ReachingSpec;
    /// A built reaching law.
    pub enum AnyReaching: ReachingLaw;
    build();
    dispatch {
        #[inline(always)]
        ref fn rate(s: T) -> T;
    }
});

formula_member!(ReachingSpec::FormulaRate, "`rate(s) = expr`");

impl ReachingSpec {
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

/// A formula's text being written: at most [`crate::formula::MAX_TEXT`]
/// bytes.
#[derive(Clone, Copy)]
struct TextBuf {
    bytes: [u8; crate::formula::MAX_TEXT],
    len: usize,
}

impl TextBuf {
    const fn new() -> Self {
        Self {
            bytes: [0; crate::formula::MAX_TEXT],
            len: 0,
        }
    }
    fn as_str(&self) -> &str {
        // whole `&str`s are all that is written
        core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl core::fmt::Write for TextBuf {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        let to = self.bytes.get_mut(self.len..end).ok_or(core::fmt::Error)?;
        to.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// A sum's text beyond the capacity of a formula.
const SUM_TOO_LONG: Error = Error::Formula(crate::formula::FormulaError::whole(
    crate::formula::Fault::TooLong,
));

/// The refusal of a law a sum cannot hold.
const NOT_IN_A_SUM: Error = Error::Inconsistent {
    name: "reaching",
    why: "a sum holds ConstantRate, Exponential, PowerRate and DoublePower with Sign, Tanh, \
          Saturation or Smooth switching, and formula laws; write another law into one formula",
};

/// The parameter `name_i` of value `v`.
fn push_indexed(params: &mut Params, name: &str, i: usize, v: f64) -> Result<(), Error> {
    use core::fmt::Write;
    let mut n = TextBuf::new();
    write!(n, "{name}_{i}").map_err(|_| SUM_TOO_LONG)?;
    params.push(n.as_str(), v).map_err(Error::Formula)
}

/// Writes the switching function `w` of the `i`-th law of a sum, in `s`.
fn write_switching(
    text: &mut TextBuf,
    params: &mut Params,
    w: &SwitchingSpec,
    i: usize,
) -> Result<(), Error> {
    use core::fmt::Write;
    let r = match *w {
        SwitchingSpec::Sign => write!(text, "sign(s)"),
        SwitchingSpec::Tanh { omega } => {
            push_indexed(params, "omega", i, omega)?;
            write!(text, "tanh(s/omega_{i})")
        }
        SwitchingSpec::Saturation { phi } => {
            push_indexed(params, "phi", i, phi)?;
            write!(text, "sat(s/phi_{i})")
        }
        SwitchingSpec::Smooth { delta } => {
            push_indexed(params, "delta", i, delta)?;
            write!(text, "s/(abs(s) + delta_{i})")
        }
        SwitchingSpec::FormulaSwitching { .. } => return Err(NOT_IN_A_SUM),
    };
    r.map_err(|_| SUM_TOO_LONG)
}

/// Writes the `i`-th law of a sum, in parentheses.
fn write_law(
    text: &mut TextBuf,
    params: &mut Params,
    law: &ReachingSpec,
    i: usize,
) -> Result<(), Error> {
    use core::fmt::Write;
    let long = |_| SUM_TOO_LONG;
    match *law {
        ReachingSpec::ConstantRate { eps, switching } => {
            push_indexed(params, "eps", i, eps)?;
            write!(text, "(eps_{i}*").map_err(long)?;
            write_switching(text, params, &switching, i)?;
            write!(text, ")").map_err(long)
        }
        ReachingSpec::Exponential { eps, q, switching } => {
            push_indexed(params, "eps", i, eps)?;
            write!(text, "(eps_{i}*").map_err(long)?;
            write_switching(text, params, &switching, i)?;
            push_indexed(params, "q", i, q)?;
            write!(text, " + q_{i}*s)").map_err(long)
        }
        ReachingSpec::PowerRate { k, alpha: 0.5 } => {
            push_indexed(params, "k", i, k)?;
            write!(text, "(k_{i}*(sign(s)*sqrt(abs(s))))").map_err(long)
        }
        ReachingSpec::PowerRate { k, alpha } => {
            push_indexed(params, "k", i, k)?;
            push_indexed(params, "alpha", i, alpha)?;
            write!(text, "(k_{i}*(sign(s)*abs(s)^alpha_{i}))").map_err(long)
        }
        ReachingSpec::DoublePower {
            k1,
            alpha1,
            k2,
            alpha2,
        } => {
            push_indexed(params, "k1", i, k1)?;
            push_indexed(params, "alpha1", i, alpha1)?;
            push_indexed(params, "k2", i, k2)?;
            push_indexed(params, "alpha2", i, alpha2)?;
            write!(
                text,
                "(k1_{i}*(sign(s)*abs(s)^alpha1_{i}) + k2_{i}*(sign(s)*abs(s)^alpha2_{i}))"
            )
            .map_err(long)
        }
        ReachingSpec::FormulaRate { expr, params: own } => {
            for (n, v) in own.iter() {
                params.push(n, v).map_err(Error::Formula)?;
            }
            write!(text, "({})", expr.as_str()).map_err(long)
        }
        // a law whose formula is not written here does not join a sum
        #[allow(unreachable_patterns)]
        _ => Err(NOT_IN_A_SUM),
    }
}

impl ReachingSpec {
    /// The law `rate(s) = sum_i rate_i(s) + q s` of `laws` and a linear
    /// term `q s` (1/s; none when 0), as one [`ReachingSpec::FormulaRate`]:
    /// each shipped law is written as the formula of its own operations,
    /// in its own order, with its parameters named `name_i` for the `i`-th
    /// law (from 1: `k_1`, `alpha_1`, `eps_2`, `omega_2`), and the linear
    /// gain `q`; a formula law joins with its text in parentheses and its
    /// parameters as they are. The power rate at `alpha = 1/2` is written
    /// with `sqrt`, as the law computes it, and has no `alpha_i`. The
    /// shipped switching functions are written `sign(s)`, `tanh(s/omega)`,
    /// `sat(s/phi)` and `s/(abs(s) + delta)`; `Tanh` and `Saturation`
    /// multiply by the inverse width instead, so a sum holding them agrees
    /// with its laws to rounding, and bit for bit otherwise. Refused, naming
    /// `reaching`, for a law with a formula switching function, and naming
    /// `formula` beyond a formula's capacity or for a repeated parameter.
    pub fn sum(laws: &[ReachingSpec], q: f64) -> Result<Self, Error> {
        use core::fmt::Write;
        let mut text = TextBuf::new();
        let mut params = Params::EMPTY;
        for (j, law) in laws.iter().enumerate() {
            if j > 0 {
                text.write_str(" + ").map_err(|_| SUM_TOO_LONG)?;
            }
            // the first index from the law's place whose names are free,
            // so that `(a + b) + c` numbers `c` past the names of `a + b`
            let mut i = j + 1;
            loop {
                let (mut t, mut p) = (text, params);
                match write_law(&mut t, &mut p, law, i) {
                    Ok(()) => {
                        (text, params) = (t, p);
                        break;
                    }
                    Err(Error::Formula(e))
                        if matches!(e.fault, crate::formula::Fault::BadParameterName(_))
                            && i <= j + crate::formula::MAX_PARAMS =>
                    {
                        i += 1;
                    }
                    Err(e) => return Err(e),
                }
            }
        }
        if q != 0.0 || laws.is_empty() {
            if !laws.is_empty() {
                text.write_str(" + ").map_err(|_| SUM_TOO_LONG)?;
            }
            params.push("q", q).map_err(Error::Formula)?;
            text.write_str("q*s").map_err(|_| SUM_TOO_LONG)?;
        }
        let expr = Text::new(text.as_str()).map_err(Error::Formula)?;
        Ok(Self::FormulaRate { expr, params })
    }
}

/// The laws whose implicit step [`AnyReaching`] has, for the error that
/// refuses the others.
pub(super) const IMPLICIT_LAWS: &str = "the implicit discretisation exists for PowerRate, DoublePower, \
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
        self.build_discretised_as(d, dt)
    }

    /// [`build_discretised`](Self::build_discretised) in the precision `T`
    /// (as [`build_as`](Self::build_as); `dt` rounded to the nearest `T`).
    pub fn build_discretised_as<T: crate::Real>(
        &self,
        d: Discretisation,
        dt: f64,
    ) -> Result<Discretised<AnyReaching<T>, T>, Error> {
        let law = self.build_as::<T>()?;
        if d == Discretisation::Implicit && !law.has_implicit() {
            return Err(Error::Inconsistent {
                name: "discretisation",
                why: IMPLICIT_LAWS,
            });
        }
        Discretised::new(law, d, T::c(dt))
    }
}

impl<T: crate::Real> AnyReaching<T> {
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
            // the formulas, and a law whose implicit step is not dispatched here
            _ => false,
        }
    }
}

impl<T: crate::Real> ImplicitRate<T> for AnyReaching<T> {
    #[inline]
    fn implicit_rate(&self, s: T, h: T) -> T {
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
            // the laws without an implicit step (`has_implicit`)
            other => other.rate(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reaching::{ConstantRate, DoublePower, Exponential, PowerRate};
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

    /// A sum of laws is the sum of their rates: bit for bit for laws whose
    /// formula is their own operations, to rounding with `Tanh` (which
    /// multiplies by the inverse width); its parameters are named `name_i`.
    #[test]
    fn a_sum_is_the_sum_of_its_laws() {
        let laws = [
            ReachingSpec::PowerRate {
                k: 20.0,
                alpha: 0.5,
            },
            ReachingSpec::Exponential {
                eps: 2.0,
                q: 5.0,
                switching: SwitchingSpec::Sign,
            },
            ReachingSpec::DoublePower {
                k1: 2.0,
                alpha1: 1.5,
                k2: 3.0,
                alpha2: 0.3,
            },
            ReachingSpec::ConstantRate {
                eps: 0.5,
                switching: SwitchingSpec::Smooth { delta: 0.1 },
            },
        ];
        let sum = ReachingSpec::sum(&laws, 0.7).unwrap();
        let ReachingSpec::FormulaRate { params, .. } = sum else {
            panic!("a formula");
        };
        let names: Vec<&str> = params.iter().map(|(n, _)| n).collect();
        assert_eq!(
            names,
            [
                "k_1", "eps_2", "q_2", "k1_3", "alpha1_3", "k2_3", "alpha2_3"
            ]
            .into_iter()
            .chain(["eps_4", "delta_4", "q"])
            .collect::<Vec<_>>()
        );
        let built = sum.build().unwrap();
        let parts: Vec<AnyReaching> = laws.iter().map(|l| l.build().unwrap()).collect();
        for s in [-30.0, -2.0, -0.3, -1e-4, 0.0, 1e-7, 0.05, 1.0, 7.5, 400.0] {
            let want = parts.iter().fold(0.0, |acc, l| acc + l.rate(s)) + 0.7 * s;
            // the fold starts from 0: the first term is exact either way
            assert_eq!(built.rate(s).to_bits(), want.to_bits(), "s = {s}");
        }
        let tanh = ReachingSpec::ConstantRate {
            eps: 2.0,
            switching: SwitchingSpec::Tanh { omega: 0.3 },
        };
        let with_tanh = ReachingSpec::sum(&[tanh], 0.0).unwrap().build().unwrap();
        let alone = tanh.build().unwrap();
        for s in [-3.0, -0.1, 0.02, 0.5, 9.0] {
            let (a, b) = (with_tanh.rate(s), alone.rate(s));
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * b.abs(), "{a} {b}");
        }
        // `(a + b) + c` numbers `c` past the names of `a + b`
        let p = ReachingSpec::PowerRate { k: 2.0, alpha: 0.5 };
        let ab = ReachingSpec::sum(&[p, p], 0.0).unwrap();
        let abc = ReachingSpec::sum(&[ab, p], 0.0).unwrap();
        let ReachingSpec::FormulaRate { params, .. } = abc else {
            panic!("a formula");
        };
        assert_eq!(
            params.iter().map(|(n, _)| n).collect::<Vec<_>>(),
            ["k_1", "k_2", "k_3"]
        );
        assert_eq!(abc.build().unwrap().rate(4.0), 12.0);
        // a linear law alone
        let linear = ReachingSpec::sum(&[], 3.0).unwrap().build().unwrap();
        assert_eq!(linear.rate(2.0), 6.0);
        // what a sum cannot hold
        let formula_w = ReachingSpec::ConstantRate {
            eps: 1.0,
            switching: SwitchingSpec::formula("tanh(x)", &[]).unwrap(),
        };
        assert_eq!(
            ReachingSpec::sum(&[formula_w], 1.0).unwrap_err().name(),
            "reaching"
        );
        let own_q = ReachingSpec::formula("q*s", &[("q", 2.0)]).unwrap();
        assert_eq!(
            ReachingSpec::sum(&[own_q], 1.0).unwrap_err().name(),
            "formula"
        );
        let many = [laws[2]; 4];
        assert_eq!(ReachingSpec::sum(&many, 0.0).unwrap_err().name(), "formula");
    }
}
