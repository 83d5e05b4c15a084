//! The JSON form of controllers and scenarios is exact: every finite f64
//! written by `serde_json` parses back to the same bits (the workspace
//! enables serde_json's `float_roundtrip`; its default parser is off by
//! one ulp for about one float in ten). Pickled controllers and the
//! executor shards of a Monte Carlo travel as this JSON, so an inexact
//! parse would make them differ from a local run.

use motor_plant::Scenario;
use motor_plant::controllers::{ControllerSetup, ControllerSpec, SurfaceSpec};
use proptest::prelude::*;

/// Any finite f64: random bit patterns (every exponent, both signs),
/// subnormals, and the extremes.
fn finite_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => any::<u64>().prop_map(f64::from_bits).prop_filter("finite", |x| x.is_finite()),
        2 => -1e6f64..1e6,
        1 => (1u64..(1u64 << 52)).prop_map(f64::from_bits),
        1 => prop_oneof![
            Just(f64::MAX),
            Just(f64::MIN),
            Just(f64::MIN_POSITIVE),
            Just(f64::EPSILON),
            Just(f64::from_bits(1)),
            Just(-f64::from_bits(1)),
            Just(-0.0),
            Just(0.1 + 0.2),
            Just(1.0 / 3.0),
        ],
    ]
}

fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

fn roundtrip<T: serde::Serialize + serde::de::DeserializeOwned>(x: &T) -> T {
    let text = serde_json::to_string(x).expect("encodes");
    serde_json::from_str(&text).expect("decodes")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]

    #[test]
    fn bare_float_roundtrips(x in finite_f64()) {
        let back: f64 = roundtrip(&x);
        prop_assert!(same_bits(x, back), "{x:e} -> {back:e}");
    }

    #[test]
    fn controller_setup_roundtrips_bit_for_bit(
        kp in finite_f64(), ki in finite_f64(), kd in finite_f64(), beta in finite_f64(),
        lambda1 in finite_f64(), ks in finite_f64(), k in finite_f64(), dt in finite_f64(),
        u_max in finite_f64(),
    ) {
        let mut setup = ControllerSetup::new(ControllerSpec::Prrl {
            surface: SurfaceSpec { kp, ki, kd, beta, on_surface: false },
            lambda1,
            ks,
            omega: 1.5,
            k,
            alpha: 0.5,
            bumpless: true,
            printed: false,
            discretisation: smc_core::Discretisation::Explicit,
        });
        setup.dt = dt;
        setup.u_max = u_max;
        let back = roundtrip(&setup);
        let (ControllerSpec::Prrl { surface: s, lambda1: l1, ks: k_s, k: kk, .. }, ControllerSpec::Prrl { surface: s2, lambda1: l2, ks: k_s2, k: kk2, .. }) = (setup.controller, back.controller) else {
            return Err(TestCaseError::fail("kind changed"));
        };
        for (a, b) in [
            (s.kp, s2.kp), (s.ki, s2.ki), (s.kd, s2.kd), (s.beta, s2.beta),
            (l1, l2), (k_s, k_s2), (kk, kk2), (setup.dt, back.dt), (setup.u_max, back.u_max),
        ] {
            prop_assert!(same_bits(a, b), "{a:e} -> {b:e}");
        }
    }

    #[test]
    fn scenario_roundtrips_bit_for_bit(dt in finite_f64(), duration in finite_f64(), limit in finite_f64()) {
        let s = Scenario { dt, duration, actuator_limit: Some(limit), ..Scenario::default() };
        let back = roundtrip(&s);
        prop_assert!(same_bits(s.dt, back.dt));
        prop_assert!(same_bits(s.duration, back.duration));
        prop_assert!(same_bits(limit, back.actuator_limit.unwrap_or(f64::NAN)));
    }
}

/// A misspelt field of a scenario's JSON, at any depth, is refused naming
/// it, as a controller setup's is: it would otherwise take its default
/// and run another scenario than the one written.
#[test]
fn a_misspelt_field_is_refused_naming_it() {
    let cases = [
        (r#"{"duraton": 2.0}"#, "duraton"),
        (
            r#"{"plant": {"kind": "nominal", "modle": {"kind": "paper"}}}"#,
            "modle",
        ),
        (
            r#"{"plant": {"kind": "nominal", "model": {"kind": "coefficients", "an": 50, "bn": 100, "cn": 300, "dn": 7}}}"#,
            "dn",
        ),
        (
            r#"{"plant": {"kind": "drive", "params": {"jll": 1e-5}}}"#,
            "jll",
        ),
        (
            r#"{"sensor": {"encoder_cpr": 1024, "counter_bit": 16}}"#,
            "counter_bit",
        ),
        (
            r#"{"reference": {"kind": "step", "initial": 0, "final": 1, "at": 0}}"#,
            "final",
        ),
        (
            r#"{"disturbances": [{"kind": "step", "at": 0.1, "amplitud": 1}]}"#,
            "amplitud",
        ),
        (
            r#"{"uncertainty": {"kind": "fixed", "da": 1, "dbb": 2}}"#,
            "dbb",
        ),
    ];
    for (text, field) in cases {
        let e = serde_json::from_str::<Scenario>(text).expect_err(text);
        assert!(
            e.to_string().contains(&format!("unknown field `{field}`")),
            "{text}: {e}"
        );
    }
    serde_json::from_str::<Scenario>(
        r#"{"plant": {"kind": "nominal", "model": {"kind": "paper"}}, "duration": 0.2}"#,
    )
    .expect("a scenario without a typo");
}
