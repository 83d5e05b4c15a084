//! Switching functions `w` as data: one entry per member of
//! [`crate::switching`].

use crate::formula::{Params, Text};
use crate::switching::{FormulaSwitching, Saturation, Sign, Smooth, SwitchingFunction, Tanh};

family! {
    /// A switching function `w`.
    pub enum SwitchingSpec;
    /// A built switching function.
    pub enum AnySwitching: SwitchingFunction;
    build();
    dispatch {
        #[inline(always)]
        ref fn eval(x: T) -> T;
    }

    /// `sign(x)`.
    Sign => Sign = Sign, example Self::Sign;
    /// `tanh(x / omega)`.
    Tanh {
        /// Width, units of the switched variable.
        omega: f64,
    } => Tanh<T> = Tanh::new(T::c(omega))?, example Self::Tanh { omega: 0.5 };
    /// `sat(x / phi)`.
    Saturation {
        /// Boundary-layer half-width.
        phi: f64,
    } => Saturation<T> = Saturation::new(T::c(phi))?, example Self::Saturation { phi: 0.1 };
    /// `x / (|x| + delta)`.
    Smooth {
        /// Width.
        delta: f64,
    } => Smooth<T> = Smooth::new(T::c(delta))?, example Self::Smooth { delta: 0.2 };
    /// `w(x)` given by a formula in `x` ([`crate::formula`]).
    FormulaSwitching {
        /// The formula, for example `x/sqrt(x^2 + delta^2)`.
        expr: Text,
        /// Its parameters by name, `{"delta": 0.1}`.
        params: Params,
    } => FormulaSwitching<T> = FormulaSwitching::from_formula(&super::formula_as::<T>(expr, params)?)?,
        example Self::formula_example();
}

formula_member!(SwitchingSpec::FormulaSwitching, "`w(x) = expr`");

impl SwitchingSpec {
    /// The example of [`SwitchingSpec::FormulaSwitching`].
    fn formula_example() -> Self {
        Self::formula("x/sqrt(x^2 + delta^2)", &[("delta", 0.2)]).unwrap_or(Self::Sign)
    }

    /// The switching term `g w(x)` of a loop `x' = -g w(x) + ...` in its
    /// implicit (backward Euler) discretisation over `width = h g` (units
    /// of `x`): the sign becomes the boundary layer `sat(x / width)` (the
    /// classic implicit sign), a boundary layer of half-width `phi` the
    /// layer `phi + width` (as for the reaching laws,
    /// [`crate::reaching::discretised`]). The smooth functions have no such
    /// form: an error naming `discretisation`. A `width` that is not finite
    /// and positive (from parameters the controller refuses itself) leaves
    /// the function as it is.
    pub fn implicit(&self, width: f64) -> Result<SwitchingSpec, crate::Error> {
        if !(width.is_finite() && width > 0.0) {
            return Ok(*self);
        }
        match *self {
            SwitchingSpec::Sign => Ok(SwitchingSpec::Saturation { phi: width }),
            SwitchingSpec::Saturation { phi } => Ok(SwitchingSpec::Saturation { phi: phi + width }),
            SwitchingSpec::Tanh { .. }
            | SwitchingSpec::Smooth { .. }
            | SwitchingSpec::FormulaSwitching { .. } => Err(crate::Error::Inconsistent {
                name: "discretisation",
                why: "the implicit discretisation of a switching function exists for Sign and \
                      Saturation",
            }),
        }
    }
}
