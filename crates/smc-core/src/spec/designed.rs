//! The controllers of a [`Design`], as setups: the one definition of what
//! "the design's PRRL 2-SMC" (or Eker's, the first-order SMC, the
//! super-twisting, the PID) is, with its estimator and, on request, its
//! encoder observer. The Python `Design`'s controllers, its firmware
//! export and the Rust tests of the design all build from here.

use crate::controller::pid::DEFAULT_FILTER_N;
use crate::design::Design;
use crate::error::{Error, Result};
use crate::observer::Encoder;
use crate::{Discretisation, Fopdt};

use super::{
    ControllerSetup, ControllerSpec, EstimatorSpec, ModelSpec, ObserverSpec, SurfaceSpec,
    SwitchingSpec, ZnMethod,
};

/// One of the controllers a design makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Designed {
    /// The paper's PRRL 2-SMC (`"prrl"`).
    Prrl,
    /// The same with the law's implicit discretisation (`"prrl_implicit"`).
    PrrlImplicit,
    /// Eker's 2-SMC with `tanh` switching (`"eker"`).
    Eker,
    /// The first-order SMC with a boundary layer (`"smc"`).
    Smc,
    /// The super-twisting controller (`"super_twisting"`).
    SuperTwisting,
    /// The Ziegler-Nichols PID on the design's FOPDT (`"pid"`).
    Pid,
}

impl Designed {
    /// Every member by its name, in declaration order.
    pub const ALL: [(&'static str, Designed); 6] = [
        ("prrl", Designed::Prrl),
        ("prrl_implicit", Designed::PrrlImplicit),
        ("eker", Designed::Eker),
        ("smc", Designed::Smc),
        ("super_twisting", Designed::SuperTwisting),
        ("pid", Designed::Pid),
    ];

    /// The member named `name` (one of [`ALL`](Self::ALL)'s names).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|&(_, d)| d)
    }
}

impl ControllerSetup {
    /// The setup of `design`'s `controller` for the plant model `model`
    /// (the one the design was made for): its gains, the design's sample
    /// period and input limit, the filtered-difference `y'` estimator of
    /// [`Design::estimator_tau`], and with `encoder` the model-based
    /// observer at its tuning rule's bandwidth. The 2-SMC controllers
    /// start on the surface when the design says so.
    ///
    /// Error: [`Error::OutOfRange`] naming `controller` for the PID of a
    /// design without an FOPDT; those of [`Encoder::validated`].
    pub fn designed(
        design: &Design<f64>,
        model: ModelSpec,
        controller: Designed,
        encoder: Option<Encoder>,
    ) -> Result<Self> {
        let d = design;
        let surface = SurfaceSpec {
            kp: d.spec.kp,
            ki: d.spec.ki,
            kd: d.spec.kd,
            beta: d.beta,
            on_surface: d.spec.on_surface,
        };
        let spec = match controller {
            Designed::Prrl | Designed::PrrlImplicit => ControllerSpec::Prrl {
                surface,
                lambda1: d.lambda1,
                ks: d.ks,
                omega: d.omega,
                k: d.k,
                alpha: d.alpha,
                bumpless: true,
                printed: false,
                discretisation: if controller == Designed::Prrl {
                    Discretisation::Explicit
                } else {
                    Discretisation::Implicit
                },
            },
            Designed::Eker => ControllerSpec::Eker {
                surface,
                lambda1: d.lambda1,
                ks: d.ks,
                switching: SwitchingSpec::Tanh { omega: d.omega },
                bumpless: true,
                discretisation: Discretisation::Explicit,
            },
            Designed::Smc => ControllerSpec::Smc {
                lc: d.lambda,
                k_sw: d.ks,
                switching: SwitchingSpec::Saturation { phi: d.phi },
                discretisation: Discretisation::Explicit,
            },
            Designed::SuperTwisting => ControllerSpec::SuperTwisting {
                lc: d.lambda,
                k1: d.k1,
                k2: d.k2,
                discretisation: Discretisation::Explicit,
            },
            Designed::Pid => {
                let Some(Fopdt { k, td, t }) = d.fopdt else {
                    return Err(Error::OutOfRange {
                        name: "controller",
                        range: "a design with an FOPDT equivalent (the PID is tuned on it)",
                    });
                };
                ControllerSpec::PidZn {
                    method: ZnMethod::UltimateGain,
                    k,
                    td,
                    t,
                    n: DEFAULT_FILTER_N,
                    derivative_on_error: true,
                }
            }
        };
        let observer = match encoder {
            Some(e) => {
                let Encoder {
                    cpr,
                    counter_bits,
                    counter_modulus,
                } = e.validated()?;
                Some(ObserverSpec::Model {
                    cpr,
                    counter_bits,
                    counter_modulus,
                    bandwidth: None,
                    feed_forward: false,
                })
            }
            None => None,
        };
        Ok(Self {
            model,
            dt: d.spec.dt,
            u_max: d.spec.u_max,
            estimator: EstimatorSpec::FilteredDifference {
                tau: d.estimator_tau(),
            },
            observer,
            ..Self::new(spec)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{Bandwidth, Requirements};

    #[test]
    fn every_designed_controller_builds_and_names_its_refusals() {
        let f = Fopdt {
            k: 0.25,
            td: 0.002,
            t: 0.035,
        };
        let mut req = Requirements::new(5e-4, 12.0, 50.0, Bandwidth::Lambda(40.0));
        req.encoder_cpr = Some(4096);
        let d = Design::from_fopdt(f, &req).unwrap();
        let model = ModelSpec::FromFopdt {
            k: f.k,
            td: f.td,
            t: f.t,
        };
        for (name, which) in Designed::ALL {
            assert_eq!(Designed::from_name(name), Some(which));
            let s = ControllerSetup::designed(&d, model, which, None).unwrap();
            assert!(s.build().is_ok(), "{name}");
            assert_eq!((s.dt, s.u_max), (5e-4, 12.0));
            assert_eq!(
                s.estimator,
                EstimatorSpec::FilteredDifference {
                    tau: d.estimator_tau()
                }
            );
        }
        assert_eq!(Designed::from_name("lqr"), None);
        let enc = Encoder::new(4096, 16).unwrap();
        let s = ControllerSetup::designed(&d, model, Designed::Prrl, Some(enc)).unwrap();
        assert!(matches!(
            s.observer,
            Some(ObserverSpec::Model {
                cpr: 4096,
                bandwidth: None,
                ..
            })
        ));
        let bad = Encoder { cpr: 0, ..enc };
        assert!(ControllerSetup::designed(&d, model, Designed::Prrl, Some(bad)).is_err());
        // complex poles: no FOPDT equivalent, so no PID
        let spec = crate::design::DesignSpec {
            model: crate::NominalModel {
                an: 1.0,
                bn: 100.0,
                cn: 1.0,
            },
            ..crate::design::DesignSpec::paper()
        };
        let ringing = Design::new(spec).unwrap();
        assert!(ringing.fopdt.is_none());
        assert!(matches!(
            ControllerSetup::designed(&ringing, model, Designed::Pid, None),
            Err(Error::OutOfRange {
                name: "controller",
                ..
            })
        ));
    }
}
