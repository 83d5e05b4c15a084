use super::*;
use crate::reaching::{FormulaRate, PowerRate, ReachingLaw};
use crate::switching::{FormulaSwitching, SwitchingFunction};

/// Values of `s` over many decades, both signs and 0.
fn points() -> impl Iterator<Item = f64> {
    (-120..=120_i32)
        .map(|i| {
            let m = [1.0, 1.37, 2.9, 7.77][i.unsigned_abs() as usize % 4];
            let x = m * 10f64.powf(f64::from(i) / 20.0);
            if i % 2 == 0 { x } else { -x }
        })
        .chain([0.0, -0.0])
}

fn program(expr: &str, params: &[(&str, f64)]) -> Program<f64> {
    compile(expr, "s", &Params::new(params).unwrap()).unwrap()
}

fn fault(expr: &str, params: &[(&str, f64)]) -> FormulaError {
    match FormulaRate::<f64>::new(expr, params) {
        Err(crate::Error::Formula(f)) => f,
        other => panic!("{expr}: {other:?}"),
    }
}

/// The adaptive power rate written in Rust, in the formula's order of
/// operations.
fn adaptive<T: Real>(s: T, k: T, phi: T, q: T) -> T {
    let a = T::c(0.5) + T::c(0.4) * crate::math::tanh(s.abs() / phi);
    k * s.abs().powf(a) * sign(s) + q * s
}

const ADAPTIVE: &str = "k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s";

#[test]
fn adaptive_power_rate_equals_its_rust_form() {
    let (k, phi, q) = (20.0, 0.5, 1.0);
    let law = FormulaRate::new(ADAPTIVE, &[("k", k), ("phi", phi), ("q", q)]).unwrap();
    for s in points() {
        assert_eq!(
            law.rate(s).to_bits(),
            adaptive(s, k, phi, q).to_bits(),
            "s = {s}"
        );
    }
    let law32 = FormulaRate::new(ADAPTIVE, &[("k", 20.0_f32), ("phi", 0.5), ("q", 1.0)]).unwrap();
    for s in points() {
        let s = s as f32;
        assert_eq!(
            law32.rate(s).to_bits(),
            adaptive(s, 20.0, 0.5, 1.0).to_bits(),
            "s = {s}"
        );
    }
    // abs(s) is computed once
    let abs = law
        .program()
        .code()
        .iter()
        .filter(|i| i.op == Op::Abs)
        .count();
    assert_eq!(abs, 1);
}

#[test]
fn the_power_rate_as_a_formula_is_the_power_rate() {
    for alpha in [0.3, 0.5, 0.77] {
        let shipped = PowerRate::new(20.0, alpha).unwrap();
        let general =
            FormulaRate::new("k*(sign(s)*abs(s)^alpha)", &[("k", 20.0), ("alpha", alpha)]).unwrap();
        let root = FormulaRate::new("k*(sign(s)*sqrt(abs(s)))", &[("k", 20.0)]).unwrap();
        for s in points() {
            let want = shipped.rate(s).to_bits();
            if alpha == 0.5 {
                assert_eq!(root.rate(s).to_bits(), want, "s = {s}");
            } else {
                assert_eq!(general.rate(s).to_bits(), want, "s = {s}");
            }
        }
    }
}

/// Precedence and associativity, every function, and the folding of
/// constants, against the same arithmetic written in Rust.
#[test]
fn the_language() {
    type Case = (&'static str, fn(f64) -> f64);
    let cases: &[Case] = &[
        ("-s^2 + 3*s", |s| -(s.powf(2.0)) + 3.0 * s),
        ("s*2^3^0.5", |s| s * 2f64.powf(3f64.powf(0.5))),
        ("s**3 - s/4", |s| s.powf(3.0) - s / 4.0),
        ("(1 + 2)*s - -s", |s| 3.0 * s - -s),
        ("pow(abs(s), 1.5)*sign(s)", |s| s.abs().powf(1.5) * sign(s)),
        ("sat(s/0.1) + atan(s)", |s| {
            clamp_sym(s / 0.1, 1.0) + s.atan()
        }),
        ("cbrt(s) + s*exp(-abs(s))", |s| {
            s.cbrt() + s * (-s.abs()).exp()
        }),
        ("s*ln(1 + abs(s))", |s| s * (1.0 + s.abs()).ln()),
        ("min(s, 2) + max(s, -2)", |s| {
            Op::Min.apply(s, 2.0) + Op::Max.apply(s, -2.0)
        }),
        ("tanh(s)", crate::math::tanh),
        ("s*sqrt(2)", |s| s * 2f64.sqrt()),
    ];
    for (expr, f) in cases {
        let p = program(expr, &[]);
        for s in points() {
            assert_eq!(p.eval(s).to_bits(), f(s).to_bits(), "{expr} at {s}");
        }
    }
    // `(1 + 2)` and `sqrt(2)` are constants: folded, no operation
    assert_eq!(program("s*sqrt(2)", &[]).ops(), 1);
    assert_eq!(program("(1 + 2)*s", &[]).ops(), 1);
    // min and max keep a NaN
    assert!(Op::Min.apply(1.0, f64::NAN).is_nan());
    assert!(Op::Max.apply(f64::NAN, 1.0).is_nan());
}

#[test]
fn parameters_are_registers_and_can_be_set() {
    let p = program("k*s + q", &[("k", 2.0), ("q", 0.0)]);
    assert_eq!(p.eval(3.0), 6.0);
    let p = p.with_param(0, 5.0).with_param(1, 1.0);
    assert_eq!(p.eval(3.0), 16.0);
    assert_eq!(p.with_param(7, 9.0), p);
}

#[test]
fn refusals_name_the_fault_and_its_span() {
    let e = fault("k*abs(s)^a", &[("k", 1.0)]);
    assert_eq!((e.fault, e.start, e.end), (Fault::UnknownName, 9, 10));
    let e = fault("k*absx(s)", &[("k", 1.0)]);
    assert_eq!(e.fault, Fault::UnknownFunction);
    assert_eq!(fault("tanh(s, 2)", &[]).fault, Fault::ArgumentCount);
    assert_eq!(fault("min(s)", &[]).fault, Fault::ArgumentCount);
    assert_eq!(fault("s > 0 ? 1 : -1", &[]).fault, Fault::Unsupported);
    assert_eq!(fault("s % 2", &[]).fault, Fault::Unsupported);
    assert_eq!(fault("s*3!", &[]).fault, Fault::Unsupported);
    assert_eq!(fault("2*(s", &[]).fault, Fault::Syntax);
    assert_eq!(fault("2 * * s", &[]).fault, Fault::Syntax);
    let e = fault("s*ln(0)", &[]);
    assert_eq!((e.fault, e.start, e.end), (Fault::NonFiniteConstant, 2, 7));
    assert_eq!(fault("s/(1-1)", &[]).fault, Fault::NotFiniteAtZero);
    assert_eq!(
        fault("k*s", &[("k", 1.0), ("q", 2.0)]).fault,
        Fault::UnusedParameter(1)
    );
    assert_eq!(fault("k", &[("k", 1.0)]).fault, Fault::Constant);
    assert_eq!(fault("3", &[]).fault, Fault::Constant);
    assert_eq!(
        fault("s*k", &[("s", 1.0), ("k", 1.0)]).fault,
        Fault::BadParameterName(0)
    );
    assert_eq!(
        fault("s*k", &[("k", 1.0), ("k", 2.0)]).fault,
        Fault::BadParameterName(1)
    );
    assert_eq!(
        fault("s*k", &[("1k", 1.0)]).fault,
        Fault::BadParameterName(0)
    );
    assert_eq!(
        fault("s*k", &[("k", f64::NAN)]).fault,
        Fault::NonFiniteParameter(0)
    );
    let many: Vec<(String, f64)> = (0..=MAX_PARAMS).map(|i| (format!("p{i}"), 1.0)).collect();
    let many: Vec<(&str, f64)> = many.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    assert_eq!(fault("s", &many).fault, Fault::TooManyParameters);
    assert_eq!(
        fault(&format!("{}s", "s+".repeat(MAX_TEXT / 2 + 5)), &[]).fault,
        Fault::TooLong
    );
    let deep = format!("{}s{}", "(".repeat(60), ")".repeat(60));
    assert_eq!(fault(&deep, &[]).fault, Fault::TooLong);
    let long: String = (0..MAX_CODE + 1).map(|i| format!("+s^{}", i + 2)).collect();
    assert_eq!(fault(&long[1..], &[]).fault, Fault::TooLong);
    // the contract of a reaching law
    assert_eq!(fault("-k*s", &[("k", 1.0)]).fault, Fault::WrongSignAt(0));
    assert_eq!(fault("s + 1", &[]).fault, Fault::NonZeroAtZero);
    assert_eq!(fault("s*ln(abs(s))^2", &[]).fault, Fault::NotFiniteAtZero);
    assert_eq!(
        fault("s/(abs(s) - 1e-9)^2", &[]).fault,
        Fault::NotFiniteAt(0)
    );
    assert_eq!(fault("s*exp(s^2)", &[]).fault, Fault::NotFiniteAt(10));
    assert_eq!(fault("s - s^3", &[]).fault, Fault::WrongSignAt(7));
    // the message
    let e = crate::Error::Formula(fault("k*abs(s)^a", &[("k", 1.0)]));
    assert_eq!(e.name(), "formula");
    assert_eq!(
        e.to_string(),
        "parameter `formula`: unknown name (bytes 9..10)"
    );
}

#[test]
fn switching_functions_are_checked_for_their_bounds() {
    let w = FormulaSwitching::new("x/sqrt(x^2 + delta^2)", &[("delta", 0.1_f64)]).unwrap();
    assert_eq!(w.eval(0.0), 0.0);
    assert!((w.eval(1e6) - 1.0).abs() < 1e-12);
    assert!(w.eval(-0.05) < 0.0);
    let refused = |expr: &str| match FormulaSwitching::<f64>::new(expr, &[]) {
        Err(crate::Error::Formula(e)) => e.fault,
        other => panic!("{expr}: {other:?}"),
    };
    assert_eq!(refused("2*tanh(x)"), Fault::UnboundedAt(7));
    assert_eq!(refused("-sat(x)"), Fault::WrongSignAt(0));
    assert_eq!(refused("sat(x) + 0.5"), Fault::NonZeroAtZero);
    // the reaching law's variable is not the switching function's
    assert_eq!(refused("tanh(s)"), Fault::UnknownName);
    // a dead zone is allowed: never opposite to x
    FormulaSwitching::<f64>::new("sat(max(abs(x) - 0.01, 0)*100)*sign(x)", &[]).unwrap();
}

#[test]
fn text_and_names_hold_their_capacity() {
    assert_eq!(
        Text::new(&"s".repeat(MAX_TEXT)).unwrap().as_str().len(),
        MAX_TEXT
    );
    assert_eq!(
        Text::new(&"s".repeat(MAX_TEXT + 1)).unwrap_err().fault,
        Fault::TooLong
    );
    assert_eq!(Text::new("k·s").unwrap().as_str(), "k·s");
    assert!(Name::new(&"a".repeat(MAX_NAME)).is_some());
    assert!(Name::new(&"a".repeat(MAX_NAME + 1)).is_none());
    assert!(Name::new("").is_none());
    assert!(Name::new("_k2").is_some());
    let p = Params::new(&[("k", 1.0), ("phi", 0.5)]).unwrap();
    assert_eq!(p.get("phi"), Some(0.5));
    assert_eq!(p.iter().map(|(n, _)| n).collect::<Vec<_>>(), ["k", "phi"]);
    assert_eq!(format!("{p:?}"), r#"{"k": 1.0, "phi": 0.5}"#);
}

#[cfg(feature = "serde")]
#[test]
fn json_forms() {
    let spec =
        crate::spec::ReachingSpec::formula(ADAPTIVE, &[("k", 20.0), ("phi", 0.5), ("q", 1.0)])
            .unwrap();
    let text = serde_json::to_string(&spec).unwrap();
    assert_eq!(
        text,
        format!(
            r#"{{"kind":"formula_rate","expr":"{ADAPTIVE}","params":{{"k":20.0,"phi":0.5,"q":1.0}}}}"#
        )
    );
    let back: crate::spec::ReachingSpec = serde_json::from_str(&text).unwrap();
    assert_eq!(back, spec);
    let bad = r#"{"kind":"formula_rate","expr":"s","params":{"1k":2}}"#;
    let e = serde_json::from_str::<crate::spec::ReachingSpec>(bad).unwrap_err();
    assert!(e.to_string().contains("formula parameter `1k`"), "{e}");
    let long = format!(
        r#"{{"kind":"formula_rate","expr":"{}","params":{{}}}}"#,
        "s".repeat(MAX_TEXT + 40)
    );
    let e = serde_json::from_str::<crate::spec::ReachingSpec>(&long).unwrap_err();
    assert!(e.to_string().contains("formula: too long"), "{e}");
    // a bad formula reads (it is data) and is refused when built
    let unknown = r#"{"kind":"formula_rate","expr":"k*s","params":{}}"#;
    let spec: crate::spec::ReachingSpec = serde_json::from_str(unknown).unwrap();
    assert_eq!(spec.build().unwrap_err().name(), "formula");
}

/// `FUNCTIONS` lists what the compiler takes, and nothing else.
#[test]
fn every_listed_function_compiles() {
    for f in FUNCTIONS {
        let args = if ["min", "max", "pow"].contains(&f) {
            "(s, 2)"
        } else {
            "(s)"
        };
        compile(&format!("{f}{args}"), "s", &Params::EMPTY).unwrap();
    }
    let e = compile("erf(s)", "s", &Params::EMPTY).unwrap_err();
    assert_eq!(e.fault, Fault::UnknownFunction);
}

/// The evaluation form (fused steps, the accumulator, the allocated
/// registers) gives the bits of the operations one at a time, in `f64`
/// and `f32`, on formulas that take every fusion and none.
#[test]
fn the_evaluation_form_is_the_operations_bit_for_bit() {
    let cases: &[(&str, &[(&str, f64)])] = &[
        (ADAPTIVE, &[("k", 20.0), ("phi", 0.5), ("q", 1.0)]),
        ("k*(sign(s)*abs(s)^alpha)", &[("k", 20.0), ("alpha", 0.3)]),
        ("k*(sign(s)*sqrt(abs(s)))", &[("k", 20.0)]),
        ("s/(abs(s) + d)", &[("d", 0.1)]),
        ("s*s - 2*s*s + s*3 - 0.5*s*s*s", &[]),
        (
            "a*s + b*s^2 - (c*s - s*d)",
            &[("a", 1.0), ("b", 2.0), ("c", 3.0), ("d", 4.0)],
        ),
        ("tanh(s/w) + tanh(s*w) + tanh(s)*w", &[("w", 0.7)]),
        ("sign(s)*sign(s)*s + s*sign(s) + sign(s)*abs(s)", &[]),
        ("abs(s)^2 + abs(s)^0.5*abs(s) + pow(abs(s), s)", &[]),
        (
            "min(s, 2) + max(s, -2)*exp(-abs(s)) + atan(s) + cbrt(s) + ln(1 + abs(s))",
            &[],
        ),
        ("sat(s/0.1) - -s + sat(s)*s*s", &[]),
        ("(s + 1)*(s - 1) - (s*s - 1) + s", &[]),
    ];
    for (expr, params) in cases {
        let p = program(expr, params);
        assert!(p.steps() <= p.ops(), "{expr}");
        assert!(p.registers() <= SLOTS, "{expr}");
        let p32 = p.cast::<f32>();
        for s in points() {
            assert_eq!(
                p.eval(s).to_bits(),
                p.eval_reference(s).to_bits(),
                "{expr} at {s}"
            );
            let s = s as f32;
            assert_eq!(
                p32.eval(s).to_bits(),
                p32.eval_reference(s).to_bits(),
                "{expr} at {s}"
            );
        }
        for s in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, 5e-324] {
            let (a, b) = (p.eval(s), p.eval_reference(s));
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{expr} at {s}"
            );
        }
    }
    // the adaptive power rate: 11 operations in 4 steps on few registers
    let p = program(ADAPTIVE, &[("k", 20.0), ("phi", 0.5), ("q", 1.0)]);
    assert_eq!((p.ops(), p.steps()), (11, 4));
    assert!(p.registers() <= 8, "{}", p.registers());
    // a long formula still runs in the registers it has
    let long: String = (0..MAX_CODE / 2).map(|i| format!("+s^{}", i + 2)).collect();
    let p = program(&long[1..], &[]);
    for s in points() {
        assert_eq!(p.eval(s).to_bits(), p.eval_reference(s).to_bits(), "{s}");
    }
}

/// The power rate law's formulas are one step each.
#[test]
fn the_power_rate_is_one_step() {
    let p = program("k*(sign(s)*abs(s)^alpha)", &[("k", 20.0), ("alpha", 0.3)]);
    assert_eq!((p.ops(), p.steps()), (5, 1));
    let p = program("k*abs(s)^alpha*sign(s)", &[("k", 20.0), ("alpha", 0.3)]);
    assert_eq!((p.ops(), p.steps()), (5, 1));
    let p = program("abs(s)^alpha*sign(s)", &[("alpha", 0.3)]);
    assert_eq!((p.ops(), p.steps()), (4, 1));
}

/// Four lanes, each the scalar arithmetic: the evaluation on lanes is
/// `eval` lane by lane, bit for bit.
#[derive(Clone, Copy)]
struct Four([f64; 4]);

impl Arith for Four {
    fn apply(op: Op, a: Self, b: Self) -> Self {
        Four(core::array::from_fn(|i| op.apply(a.0[i], b.0[i])))
    }
}

#[test]
fn lanes_evaluate_as_the_scalar_program() {
    let p = program(ADAPTIVE, &[("k", 20.0), ("phi", 0.5), ("q", 1.0)]);
    let xs: Vec<f64> = points().collect();
    for ch in xs.chunks(4) {
        let v = Four(core::array::from_fn(|i| ch.get(i).copied().unwrap_or(1.0)));
        let got = p.eval_lanes(v, |x| Four([x; 4])).expect("few registers");
        for (g, x) in got.0.iter().zip(v.0) {
            assert_eq!(g.to_bits(), p.eval(x).to_bits(), "{x}");
        }
    }
    // a program beyond the lanes' register file is refused
    let long: String = (0..MAX_CODE / 2).map(|i| format!("+s*{}", i + 2)).collect();
    let big = program(&long[1..], &[]);
    if big.registers() > LANE_REGISTERS {
        assert!(big.eval_lanes(Four([1.0; 4]), |x| Four([x; 4])).is_none());
        assert!(big.lane_file(|x| Four([x; 4])).is_none());
    }
}

/// One register file, built once, serves every evaluation: each gives
/// the bits of the scalar program, whatever the evaluations before it
/// left in the file.
#[test]
fn one_lane_file_serves_every_evaluation() {
    let xs: Vec<f64> = points().collect();
    for (text, params) in [
        (ADAPTIVE, &[("k", 20.0), ("phi", 0.5), ("q", 1.0)][..]),
        (
            "s*exp(-abs(s)) + k*s*s - sign(s)*min(abs(s), 2)",
            &[("k", 3.0)][..],
        ),
    ] {
        let p = program(text, params);
        let mut file = p.lane_file(|x| Four([x; 4])).expect("few registers");
        for ch in xs.chunks(4) {
            let v = Four(core::array::from_fn(|i| ch.get(i).copied().unwrap_or(1.0)));
            let got = p.eval_lanes_on(&mut file, v);
            for (g, x) in got.0.iter().zip(v.0) {
                assert_eq!(g.to_bits(), p.eval(x).to_bits(), "{text} at {x}");
            }
        }
    }
}

/// The block evaluation (the program once for `B` columns) gives each
/// column the bits of the scalar program, for the adaptive law and for
/// random formulas (their fused and plain steps), with one file over many
/// blocks.
#[test]
fn blocks_evaluate_as_the_scalar_program() {
    let xs: Vec<f64> = points().collect();
    let check = |p: &Program<f64>, text: &str| {
        let Some(mut file) = p.block_file::<Four, 3>(|x| Four([x; 4])) else {
            assert!(p.registers() > LANE_REGISTERS, "{text}");
            return false;
        };
        for ch in xs.chunks(12) {
            let at = |i: usize| ch.get(i).copied().unwrap_or(1.0);
            let v: [Four; 3] =
                core::array::from_fn(|c| Four(core::array::from_fn(|l| at(4 * c + l))));
            let got = p.eval_block_on(&mut file, &v);
            for (gc, vc) in got.iter().zip(&v) {
                for (g, &x) in gc.0.iter().zip(&vc.0) {
                    let w = p.eval(x);
                    assert!(
                        g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan()),
                        "{text} at {x}: {g} vs {w}"
                    );
                }
            }
        }
        true
    };
    let adaptive = program(ADAPTIVE, &[("k", 20.0), ("phi", 0.5), ("q", 1.0)]);
    assert!(check(&adaptive, ADAPTIVE));
    let mut x = 0xb10c_u64;
    let mut checked = 0;
    for _ in 0..600 {
        let (text, compiled) = random_program(&mut x);
        if let Ok(p) = compiled {
            checked += usize::from(check(&p, &text));
        }
    }
    assert!(checked > 150, "{checked}");
}

/// A random formula in `s` and the parameters `k1`, `k2` of at most `depth`
/// levels, from the generator state `x`.
fn random_formula(x: &mut u64, depth: u32) -> String {
    let mut next = |n: u64| {
        *x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*x >> 33) % n
    };
    if depth == 0 || next(5) == 0 {
        return ["s", "s", "k1", "k2", "0.5", "2", "abs(s)", "sign(s)"][next(8) as usize].into();
    }
    let leaf = next(16);
    let mut sub = || random_formula(x, depth - 1);
    match leaf {
        0 => format!("({} + {})", sub(), sub()),
        1 => format!("({} - {})", sub(), sub()),
        2 | 3 => format!("({} * {})", sub(), sub()),
        4 => format!("({} / {})", sub(), sub()),
        5 => format!("abs({})^{}", sub(), sub()),
        6 => format!("sign({})", sub()),
        7 => format!("abs({})", sub()),
        8 => format!("tanh({})", sub()),
        9 => format!("-{}", sub()),
        10 => format!("sat({})", sub()),
        11 => format!("min({}, {})", sub(), sub()),
        12 => format!("sqrt(abs({}))", sub()),
        13 => format!("({} * abs(s)^{} * sign(s))", sub(), sub()),
        14 => format!("({} + {} * {})", sub(), sub(), sub()),
        _ => format!("exp(-abs({}))", sub()),
    }
}

/// A random formula of at most 4 levels ([`random_formula`]) and its
/// compilation, with `k1 = 0.7` and `k2 = -1.3` where it uses them.
fn random_program(x: &mut u64) -> (String, core::result::Result<Program<f64>, FormulaError>) {
    let text = random_formula(x, 4);
    let used: Vec<(&str, f64)> = [("k1", 0.7), ("k2", -1.3)]
        .into_iter()
        .filter(|(n, _)| text.contains(n))
        .collect();
    let compiled = compile(&text, "s", &Params::new(&used).unwrap());
    (text, compiled)
}

/// The evaluation form of thousands of random formulas (sharing, fusion
/// and register reuse in every combination) gives the bits of their
/// operations one at a time.
#[test]
fn random_formulas_evaluate_as_their_operations() {
    let mut x = 0x5eed_u64;
    let xs: Vec<f64> = points().step_by(7).collect();
    let (mut compiled, mut ops, mut steps) = (0, 0, 0);
    for _ in 0..4000 {
        let (text, program) = random_program(&mut x);
        let Ok(p) = program else {
            continue;
        };
        compiled += 1;
        assert!(p.steps() <= p.ops() && p.registers() <= SLOTS, "{text}");
        ops += p.ops();
        steps += p.steps();
        for &s in &xs {
            let (g, w) = (p.eval(s), p.eval_reference(s));
            assert!(
                g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan()),
                "{text} at {s}: {g} vs {w}"
            );
        }
    }
    assert!(compiled > 1000, "{compiled}");
    // fused: fewer steps than operations
    println!("{compiled} formulas, {ops} operations in {steps} steps");
    assert!(steps * 10 < ops * 9, "{ops} operations in {steps} steps");
}
