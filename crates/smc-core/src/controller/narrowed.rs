//! An `f32` controller stepped by an `f64` caller.

use super::{Controller, Measurement, Output, Reference};

/// The `f32` controller `C` as a [`Controller<f64>`]: each input rounded
/// to the nearest `f32` (as firmware would receive it), each output
/// widened to `f64` exactly. A simulation in `f64` thus runs the very
/// controller an `f32` firmware build runs, on the same numbers: the one
/// the `f32` export constructs (`ControllerSetup::build_as::<f32>()` with
/// the `serde` feature).
///
/// The sample period and input limit it reports are the `f32` ones
/// widened, within `f32`'s rounding (about `6e-8` relative) of the
/// numbers it was built from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Narrowed<C>(pub C);

impl<C: Controller<f32>> Controller<f64> for Narrowed<C> {
    #[inline]
    fn step(&mut self, reference: &Reference<f64>, measurement: &Measurement<f64>) -> Output<f64> {
        let r = Reference::new(
            reference.r as f32,
            reference.r_dot as f32,
            reference.r_ddot as f32,
        );
        let m = Measurement {
            y: measurement.y as f32,
            y_dot: measurement.y_dot.map(|v| v as f32),
            count: measurement.count,
        };
        let o = self.0.step(&r, &m);
        Output {
            u: f64::from(o.u),
            u_eq: f64::from(o.u_eq),
            u_sw: f64::from(o.u_sw),
            s: f64::from(o.s),
            s_dot: f64::from(o.s_dot),
            e: f64::from(o.e),
            e_dot: f64::from(o.e_dot),
            status: o.status,
        }
    }
    #[inline]
    fn applied(&mut self, u: f64) {
        self.0.applied(u as f32);
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn dt(&self) -> f64 {
        f64::from(self.0.dt())
    }
    fn u_max(&self) -> f64 {
        f64::from(self.0.u_max())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Design;

    /// Stepping the wrapper is stepping the `f32` controller on the
    /// rounded inputs, bit for bit, the status included.
    #[test]
    fn narrowed_is_the_f32_controller_on_rounded_inputs() {
        let d = Design::<f32>::paper();
        let build = || crate::Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
        let (mut wide, mut bare) = (Narrowed(build()), build());
        for k in 0..300 {
            // numbers that are not f32s, so the rounding is exercised
            let (r, y) = (1.0 + 1e-9 * k as f64, 0.003 * k as f64 + 1e-10);
            let y_dot = (k % 7 != 0).then_some(2.0 - 0.01 * k as f64);
            let m = Measurement {
                y,
                y_dot,
                count: None,
            };
            let a = wide.step(&Reference::constant(r), &m);
            let b = bare.step(
                &Reference::constant(r as f32),
                &Measurement {
                    y: y as f32,
                    y_dot: y_dot.map(|v| v as f32),
                    count: None,
                },
            );
            assert_eq!(a.u.to_bits(), f64::from(b.u).to_bits(), "sample {k}");
            assert_eq!(a.s.to_bits(), f64::from(b.s).to_bits(), "sample {k}");
            assert_eq!(a.status, b.status, "sample {k}");
        }
        assert_eq!(wide.dt(), f64::from(bare.dt()));
        assert_eq!(wide.u_max(), 12.0);
    }
}
