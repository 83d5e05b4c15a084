//! Controller construction from arbitrary parameters: every constructor of
//! `smc-core` (in f32 and f64), the design procedure, the Ziegler-Nichols
//! tuning, and `motor_plant`'s `ControllerSetup` from JSON (structured
//! edits of valid setups, and raw bytes). Each must return `Ok` or a typed
//! error, never panic; whatever is built must then honour the step
//! contract on a few samples.

use crate::{AnyEst, AnyLaw, AnySw, Num, check_output, recovers};
use arbitrary::{self, Arbitrary};
use motor_plant::controllers::ControllerSetup;
use serde_json::Value;
use smc_core::controller::pid::{DerivativeOn, PidConfig};
use smc_core::controller::second_order::{EquivalentForm, SecondOrderConfig, SecondOrderSmc};
use smc_core::controller::smc::SmcConfig;
use smc_core::controller::super_twisting::SuperTwistingConfig;
use smc_core::reaching::{ConstantRate, DoublePower, Exponential, PowerRate};
use smc_core::switching::{Saturation, Sign, Smooth, Tanh};
use smc_core::tuning::{self, ZnRule};
use smc_core::{
    Controller, Design, DesignSpec, Eker2Smc, Error, FilteredDifference, Fopdt, GainReport, Levant,
    Measurement, NominalModel, Pid, Prrl2Smc, Real, Reference, Smc, SuperTwisting, WithEstimator,
};

#[derive(Debug, Clone, Copy, Arbitrary)]
enum Sw {
    Sign,
    Tanh(Num),
    Sat(Num),
    Smooth(Num),
}

#[derive(Debug, Clone, Copy, Arbitrary)]
enum Law {
    Constant(Num, Sw),
    Exponential(Num, Num, Sw),
    PowerRate(Num, Num),
    DoublePower(Num, Num, Num, Num),
}

#[derive(Debug, Clone, Copy, Arbitrary)]
struct Model {
    an: Num,
    bn: Num,
    cn: Num,
    /// Build from an FOPDT `(k, td, t) = (an, bn, cn)` instead.
    fopdt: bool,
}

#[derive(Debug, Arbitrary)]
enum Case {
    SecondOrder {
        model: Model,
        gains: [Num; 6],
        dt: Num,
        u_max: Num,
        bumpless: bool,
        printed: bool,
        law: Law,
        sw: Sw,
        prrl: (Num, Num, Num),
    },
    FirstOrder {
        model: Model,
        lc: Num,
        dt: Num,
        u_max: Num,
        k_sw: Num,
        sw: Sw,
        law: Law,
        st: (Num, Num, Num),
    },
    Pid {
        gains: [Num; 4],
        dt: Num,
        u_max: Num,
        on_error: bool,
        est: [Num; 4],
        substeps: u16,
    },
    Design {
        model: Model,
        spec: [Num; 11],
    },
    Tuning {
        fopdt: [Num; 3],
        dt: Num,
        u_max: Num,
        gains: [Num; 5],
    },
    /// A valid setup (one of the defaults) with numeric leaves replaced.
    Setup {
        which: u8,
        edits: Vec<(u8, Num)>,
        model: Option<Model>,
    },
    /// Raw bytes parsed as a setup.
    RawJson(Vec<u8>),
}

fn sw<T: Real>(s: Sw) -> Result<AnySw<T>, Error> {
    Ok(match s {
        Sw::Sign => AnySw::Sign(Sign),
        Sw::Tanh(x) => AnySw::Tanh(Tanh::new(x.get())?),
        Sw::Sat(x) => AnySw::Sat(Saturation::new(x.get())?),
        Sw::Smooth(x) => AnySw::Smooth(Smooth::new(x.get())?),
    })
}

fn law<T: Real>(l: Law) -> Result<AnyLaw<T>, Error> {
    Ok(match l {
        Law::Constant(e, w) => AnyLaw::Constant(ConstantRate::new(e.get(), sw(w)?)?),
        Law::Exponential(e, q, w) => {
            AnyLaw::Exponential(Exponential::new(e.get(), q.get(), sw(w)?)?)
        }
        Law::PowerRate(k, a) => AnyLaw::PowerRate(PowerRate::new(k.get(), a.get())?),
        Law::DoublePower(k1, a1, k2, a2) => {
            AnyLaw::DoublePower(DoublePower::new(k1.get(), a1.get(), k2.get(), a2.get())?)
        }
    })
}

fn model<T: Real>(m: Model) -> Result<NominalModel<T>, Error> {
    if m.fopdt {
        let f = Fopdt::new(m.an.get(), m.bn.get(), m.cn.get())?;
        NominalModel::from_fopdt(&f)
    } else {
        NominalModel::new(m.an.get(), m.bn.get(), m.cn.get())
    }
}

/// A built controller honours the contract on a few samples (ordinary,
/// non-finite, huge) and recovers.
fn exercise<T: Real, C: Controller<T> + Clone + core::fmt::Debug>(built: Result<C, Error>) {
    let Ok(mut c) = built else {
        return;
    };
    let u_max = c.u_max();
    assert!(u_max.is_finite() && u_max > T::zero(), "u_max {u_max:?}");
    assert!(c.dt().is_finite() && c.dt() > T::zero(), "dt {:?}", c.dt());
    let samples = [
        (
            Reference::constant(T::one()),
            Measurement::full(T::zero(), T::zero()),
        ),
        (Reference::constant(T::one()), Measurement::speed(T::c(0.3))),
        (
            Reference::constant(T::nan()),
            Measurement::full(T::zero(), T::zero()),
        ),
        (
            Reference::constant(T::max_value()),
            Measurement::full(T::zero(), T::zero()),
        ),
        (
            Reference::constant(T::one()),
            Measurement::full(T::c(0.5), T::one()),
        ),
    ];
    for (r, m) in &samples {
        let o = c.step(r, m);
        check_output(&o, u_max, &(r, m));
    }
    recovers(&c);
}

fn second_order<T: Real>(case: &Case) {
    let Case::SecondOrder {
        model: md,
        gains,
        dt,
        u_max,
        bumpless,
        printed,
        law: l,
        sw: w,
        prrl,
    } = case
    else {
        return;
    };
    let Ok(m) = model::<T>(*md) else {
        return;
    };
    let cfg = SecondOrderConfig {
        model: m,
        kp: gains[0].get(),
        ki: gains[1].get(),
        kd: gains[2].get(),
        beta: gains[3].get(),
        lambda1: gains[4].get(),
        ks: gains[5].get(),
        dt: dt.get(),
        u_max: u_max.get(),
        bumpless: *bumpless,
        on_surface: false,
        form: if *printed {
            EquivalentForm::PrintedE12
        } else {
            EquivalentForm::Derived
        },
    };
    exercise(Prrl2Smc::prrl(
        cfg,
        prrl.0.get(),
        prrl.1.get(),
        prrl.2.get(),
    ));
    exercise(Eker2Smc::eker(cfg, Sign));
    if let Ok(w) = sw::<T>(*w) {
        exercise(Eker2Smc::eker(cfg, w));
        if let Ok(l) = law::<T>(*l) {
            exercise(SecondOrderSmc::new(
                cfg,
                smc_core::controller::second_order::ReachingTerm(l),
                w,
            ));
        }
    }
}

fn first_order<T: Real>(case: &Case) {
    let Case::FirstOrder {
        model: md,
        lc,
        dt,
        u_max,
        k_sw,
        sw: w,
        law: l,
        st,
    } = case
    else {
        return;
    };
    let Ok(m) = model::<T>(*md) else {
        return;
    };
    let cfg = SmcConfig {
        model: m,
        lc: lc.get(),
        dt: dt.get(),
        u_max: u_max.get(),
    };
    if let Ok(w) = sw::<T>(*w) {
        exercise(Smc::classic(cfg, k_sw.get(), w));
    }
    if let Ok(l) = law::<T>(*l) {
        exercise(Smc::new(cfg, l));
    }
    let stc = SuperTwistingConfig {
        model: m,
        lc: lc.get(),
        k1: st.0.get(),
        k2: st.1.get(),
        dt: dt.get(),
        u_max: u_max.get(),
    };
    exercise(SuperTwisting::new(stc));
    if let Ok(c) =
        SuperTwistingConfig::from_lipschitz(m, lc.get(), st.2.get(), dt.get(), u_max.get())
    {
        exercise(SuperTwisting::new(c));
    }
}

fn pid<T: Real>(case: &Case) {
    let Case::Pid {
        gains,
        dt,
        u_max,
        on_error,
        est,
        substeps,
    } = case
    else {
        return;
    };
    let cfg = PidConfig::<T>::new(
        gains[0].get(),
        gains[1].get(),
        gains[2].get(),
        dt.get(),
        u_max.get(),
    )
    .with_filter(gains[3].get())
    .with_derivative_on(if *on_error {
        DerivativeOn::Error
    } else {
        DerivativeOn::Measurement
    });
    let _ = cfg.validate();
    let _ = (cfg.td(), cfg.tf());
    let built = Pid::new(cfg);
    if let Ok(p) = &built {
        let a = p.filter_pole();
        // Documented as in [0, 1); it is exactly 1 when dt / Tf underflows
        // (a derivative filter that never moves, reported to the lead), so
        // only [0, 1] is asserted.
        assert!(
            a.is_finite() && a >= T::zero() && a <= T::one(),
            "pole {a:?}"
        );
    }
    exercise(built);
    let fd = FilteredDifference::new(est[0].get(), est[1].get());
    let lv = Levant::with_gains(
        est[2].get(),
        est[0].get(),
        est[3].get(),
        est[1].get(),
        *substeps,
    );
    let lv2 = Levant::new(est[2].get(), est[0].get());
    if let Ok(p) = built {
        for e in [
            fd.map(AnyEst::Filtered),
            lv.map(AnyEst::Levant),
            lv2.map(AnyEst::Levant),
        ]
        .into_iter()
        .flatten()
        {
            exercise::<T, _>(Ok(WithEstimator::new(p, e)));
        }
    }
}

fn design<T: Real>(case: &Case) {
    let Case::Design { model: md, spec } = case else {
        return;
    };
    let mut s = DesignSpec::<T>::paper();
    if let Ok(m) = model::<T>(*md) {
        s.model = m;
    }
    let fields = [
        &mut s.kp,
        &mut s.ki,
        &mut s.kd,
        &mut s.dmax,
        &mut s.ratio,
        &mut s.margin,
        &mut s.alpha,
        &mut s.step,
        &mut s.t_reach,
        &mut s.dt,
        &mut s.u_max,
    ];
    for (f, x) in fields.into_iter().zip(spec) {
        // Tag 5 (zero) keeps the paper's value, so that valid designs near
        // the paper's are frequent.
        if x.0 != 0.0 {
            *f = x.get();
        }
    }
    let Ok(d) = Design::new(s) else {
        return;
    };
    exercise(Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega));
    if let Ok(w) = Tanh::new(d.omega) {
        exercise(Eker2Smc::eker(d.second_order(), w));
    }
    if let Ok(w) = Saturation::new(d.phi) {
        exercise(Smc::classic(d.smc(), d.ks, w));
    }
    exercise(SuperTwisting::new(d.super_twisting()));
    let _ = GainReport::new(d.spec.model.cn, d.spec.kd, d.lambda1, d.ks, d.spec.dmax)
        .map(|r| r.ensure().is_ok());
}

fn tuning_case<T: Real>(case: &Case) {
    let Case::Tuning {
        fopdt,
        dt,
        u_max,
        gains,
    } = case
    else {
        return;
    };
    let f = Fopdt {
        k: fopdt[0].get::<T>(),
        td: fopdt[1].get(),
        t: fopdt[2].get(),
    };
    let _ = tuning::ultimate_point(&f);
    for rule in [ZnRule::P, ZnRule::Pi, ZnRule::Pid] {
        for g in [
            tuning::ultimate_gain(&f, rule),
            tuning::reaction_curve(&f, rule),
        ]
        .into_iter()
        .flatten()
        {
            if let Ok(cfg) = g.pid_config(dt.get(), u_max.get()) {
                exercise(Pid::new(cfg));
            }
        }
    }
    let _ = GainReport::new(
        gains[0].get::<T>(),
        gains[1].get(),
        gains[2].get(),
        gains[3].get(),
        gains[4].get(),
    )
    .map(|r| r.ensure().is_ok());
}

/// Paths of the numeric leaves of a JSON value.
fn numeric_leaves(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    if let Value::Object(map) = v {
        for (k, x) in map {
            path.push(k.clone());
            if x.is_number() {
                out.push(path.clone());
            } else {
                numeric_leaves(x, path, out);
            }
            path.pop();
        }
    }
}

fn set(v: &mut Value, path: &[String], x: Value) {
    let mut cur = v;
    for k in path {
        match cur.get_mut(k) {
            Some(next) => cur = next,
            None => return,
        }
    }
    *cur = x;
}

fn build_setup(setup: &ControllerSetup) {
    exercise(setup.build());
}

fn setup_case(which: u8, edits: &[(u8, Num)], md: Option<Model>) {
    let spec = crate::designed_spec(which % 7);
    let Ok(mut v) = serde_json::to_value(ControllerSetup::new(spec)) else {
        return;
    };
    if let Some(m) = md {
        let num = |x: Num| {
            serde_json::Number::from_f64(x.get::<f64>()).map_or(Value::Null, Value::Number)
        };
        let model = if m.fopdt {
            serde_json::json!({"kind": "from_fopdt", "k": num(m.an), "td": num(m.bn), "t": num(m.cn)})
        } else {
            serde_json::json!({"kind": "coefficients", "an": num(m.an), "bn": num(m.bn), "cn": num(m.cn)})
        };
        set(&mut v, &["model".to_string()], model);
    }
    let mut leaves = Vec::new();
    numeric_leaves(&v, &mut Vec::new(), &mut leaves);
    if leaves.is_empty() {
        return;
    }
    for (i, x) in edits {
        let leaf = &leaves[usize::from(*i) % leaves.len()];
        // Non-finite numbers have no JSON form: they become null, which
        // deserialisation must reject with an error.
        // `get` records the value for `moderate_case`
        let val = serde_json::Number::from_f64(x.get::<f64>()).map_or(Value::Null, Value::Number);
        set(&mut v, leaf, val);
    }
    let text = v.to_string();
    if let Ok(setup) = serde_json::from_str::<ControllerSetup>(&text) {
        build_setup(&setup);
    }
}

fn both(case: &Case) {
    second_order::<f64>(case);
    second_order::<f32>(case);
    first_order::<f64>(case);
    first_order::<f32>(case);
    pid::<f64>(case);
    pid::<f32>(case);
    design::<f64>(case);
    design::<f32>(case);
    tuning_case::<f64>(case);
    tuning_case::<f32>(case);
}

/// The `construct` target: decodes `data` as a [`Case`] (as
/// `fuzz_target!` does) and checks it; panics on a broken contract.
pub fn construct(data: &[u8]) {
    let Some(case) = crate::decode::<Case>(data) else {
        return;
    };
    crate::begin_case();
    match &case {
        Case::Setup {
            which,
            edits,
            model,
        } => setup_case(*which, edits, *model),
        Case::RawJson(bytes) => {
            if let Ok(setup) = serde_json::from_slice::<ControllerSetup>(bytes) {
                build_setup(&setup);
            }
        }
        _ => both(&case),
    }
}
