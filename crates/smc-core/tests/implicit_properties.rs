//! Property tests of the implicit (backward Euler) reaching steps over
//! random valid law parameters, `s` and `h`: with `V = |s|`, the reaching
//! law alone (`s+ = s - h implicit_rate(s)`) never increases `V` and never
//! carries `s` across the surface by more than rounding; the implicit
//! rate has the sign of `s`, is odd, and is never larger than the explicit
//! one. The implicit super-twisting step is 0 inside its band and on the
//! side of `s - h v` outside it, and its rate is `(s - s~) / h`.
//!
//! Case counts: `PROPTEST_CASES` overrides the default below.

mod strategies;

use proptest::prelude::*;
use smc_core::reaching::{
    ConstantRate, DoublePower, Exponential, ImplicitRate, ImplicitSuperTwisting, PowerRate,
};
use smc_core::switching::Sign;

fn config() -> ProptestConfig {
    strategies::config("tests/proptest-regressions/implicit_properties.txt", 2000)
}

/// A value of either sign over `[10^lo, 10^hi]` in magnitude, log-uniform.
fn signed_log(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi, any::<bool>()).prop_map(|(e, neg)| {
        let x = 10f64.powf(e);
        if neg { -x } else { x }
    })
}

/// A positive value over `[10^lo, 10^hi]`, log-uniform.
fn pos_log(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e| 10f64.powf(e))
}

/// `V = |s|` never increases under the implicit step, the step ends on
/// the side of `s` (to the rounding of `s - h r`), and the rate is odd,
/// of the sign of `s` and at most the explicit rate.
fn lyapunov<L: ImplicitRate<f64>>(law: &L, s: f64, h: f64) -> Result<(), TestCaseError> {
    let r = law.implicit_rate(s, h);
    prop_assert!(r.is_finite(), "rate {r} at {s:e}, {h:e}");
    prop_assert!(r * s >= 0.0, "sign: {r:e} at {s:e}");
    prop_assert_eq!(law.implicit_rate(-s, h), -r);
    prop_assert!(
        r.abs() <= law.rate(s).abs(),
        "{r:e} above {:e}",
        law.rate(s)
    );
    let next = s - h * r;
    prop_assert!(next.abs() <= s.abs(), "V rose: {s:e} -> {next:e}");
    prop_assert!(
        next * s >= 0.0 || next.abs() <= 4.0 * f64::EPSILON * s.abs(),
        "crossed: {s:e} -> {next:e}"
    );
    // and the next step from there does not increase V either
    let after = next - h * law.implicit_rate(next, h);
    prop_assert!(after.abs() <= next.abs(), "V rose: {next:e} -> {after:e}");
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn power_rate_never_increases_v(
        k in pos_log(-3.0, 4.0), alpha in 0.01f64..0.99,
        s in signed_log(-15.0, 8.0), h in pos_log(-7.0, 0.0),
    ) {
        lyapunov(&PowerRate::new(k, alpha).unwrap(), s, h)?;
        lyapunov(&PowerRate::new(k, 0.5).unwrap(), s, h)?;
    }

    #[test]
    fn constant_rate_never_increases_v(
        eps in pos_log(-3.0, 4.0), s in signed_log(-15.0, 8.0), h in pos_log(-7.0, 0.0),
    ) {
        lyapunov(&ConstantRate::new(eps, Sign).unwrap(), s, h)?;
    }

    #[test]
    fn exponential_never_increases_v(
        eps in pos_log(-3.0, 4.0), q in pos_log(-3.0, 4.0),
        s in signed_log(-15.0, 8.0), h in pos_log(-7.0, 0.0),
    ) {
        lyapunov(&Exponential::new(eps, q, Sign).unwrap(), s, h)?;
    }

    #[test]
    fn double_power_never_increases_v(
        k1 in pos_log(-3.0, 4.0), a1 in 1.001f64..6.0,
        k2 in pos_log(-3.0, 4.0), a2 in 0.01f64..0.99,
        s in signed_log(-15.0, 8.0), h in pos_log(-7.0, 0.0),
    ) {
        lyapunov(&DoublePower::new(k1, a1, k2, a2).unwrap(), s, h)?;
    }

    /// The implicit super-twisting step: `s~` is 0 inside the band
    /// `|s - h v| <= h^2 k2` and of the sign of `s - h v` with
    /// `|s~| <= |s - h v| - h^2 k2` outside it; the integral term moves by
    /// at most `h k2`, except on landing, where it is `s / h`; the rate is
    /// `(s - s~) / h` to rounding.
    #[test]
    fn super_twisting_step_is_consistent(
        k1 in pos_log(-2.0, 3.0), k2 in pos_log(-2.0, 4.0),
        s in signed_log(-12.0, 6.0), v in signed_log(-12.0, 6.0), h in pos_log(-6.0, -1.0),
    ) {
        let law = ImplicitSuperTwisting::new(k1, k2).unwrap();
        let st = law.step(s, v, h);
        prop_assert!(st.s_end.is_finite() && st.v.is_finite() && st.rate.is_finite());
        let z = s - h * v;
        let band = h * h * k2;
        if z.abs() <= band {
            prop_assert_eq!(st.s_end, 0.0);
            prop_assert_eq!(st.v, s / h);
        } else {
            prop_assert!(st.s_end * z >= 0.0);
            prop_assert!(st.s_end.abs() <= (z.abs() - band) * (1.0 + 1e-12));
            // to the rounding of `v + h k2`
            let ulps = 4.0 * f64::EPSILON * v.abs();
            prop_assert!((st.v - v).abs() <= h * k2 * (1.0 + 1e-12) + ulps);
        }
        let rate = (s - st.s_end) / h;
        let scale = s.abs() / h + v.abs() + h * k2 + k1 * st.s_end.abs().sqrt();
        prop_assert!((st.rate - rate).abs() <= 1e-11 * scale, "{} vs {rate}", st.rate);
    }
}
