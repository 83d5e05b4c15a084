//! The one source of every default of the specifications: each function
//! is a rule reading [`Design::paper`](crate::Design::paper) (or the
//! paper's FOPDT, or a fixed constant of this crate), used by the serde
//! defaults, the [`ControllerSpec`](super::ControllerSpec) constructors,
//! the Python constructors and the plant crate's `Scenario::default`. The
//! numbers they give are printed by `smc.paper_design()` and, for the
//! designed gains, in `docs/DESIGN.md`.

use super::design;
use super::switching::SwitchingSpec;
use crate::Fopdt;

/// Sample period `dt`, s: the design's (`DesignSpec::paper`, 10 kHz).
pub fn dt() -> f64 {
    design().spec.dt
}
/// Input limit `u_max`, V: the design's (the paper's 12 V supply).
pub fn u_max() -> f64 {
    design().spec.u_max
}
/// Disturbance bound `Dmax`, krpm/s^2: the design's (800).
pub fn dmax() -> f64 {
    design().spec.dmax
}
/// `lambda1` (V per unit of `s`): the design's.
pub fn lambda1() -> f64 {
    design().lambda1
}
/// `ks` (V): the design's.
pub fn ks() -> f64 {
    design().ks
}
/// The `tanh` width `omega` (units of `s'`): the design's.
pub fn omega() -> f64 {
    design().omega
}
/// Power-rate gain `k`: the design's.
pub fn k() -> f64 {
    design().k
}
/// Power-rate exponent `alpha`: the design's.
pub fn alpha() -> f64 {
    design().alpha
}
/// Slope `lc` (1/s) of the linear surface: the design's `lambda`.
pub fn lc() -> f64 {
    design().lambda
}
/// Super-twisting square-root gain `k1`: the design's.
pub fn k1() -> f64 {
    design().k1
}
/// Super-twisting integral gain `k2`: the design's.
pub fn k2() -> f64 {
    design().k2
}
/// Boundary layer `phi` of the first-order SMC: the design's.
pub fn phi() -> f64 {
    design().phi
}
/// The 2-SMC switching on `s'`: `tanh(s' / omega)` (Eq. 17).
pub fn tanh() -> SwitchingSpec {
    SwitchingSpec::Tanh { omega: omega() }
}
/// The first-order SMC switching: the boundary layer `sat(s / phi)`.
pub fn boundary_layer() -> SwitchingSpec {
    SwitchingSpec::Saturation { phi: phi() }
}
/// PID derivative filter coefficient `N`.
pub fn pid_n() -> f64 {
    crate::controller::pid::DEFAULT_FILTER_N
}
/// FOPDT gain `k` (krpm/V): the paper's.
pub fn fopdt_k() -> f64 {
    Fopdt::<f64>::paper().k
}
/// FOPDT dead time `td` (s): the paper's.
pub fn fopdt_td() -> f64 {
    Fopdt::<f64>::paper().td
}
/// FOPDT time constant `t` (s): the paper's.
pub fn fopdt_t() -> f64 {
    Fopdt::<f64>::paper().t
}
/// `true` (bumpless start, derivative on error for ZN).
pub fn yes() -> bool {
    true
}
