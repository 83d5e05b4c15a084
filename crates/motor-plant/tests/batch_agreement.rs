//! The batched Monte Carlo engine against the scalar simulation: every
//! metric of every lane within 1e-9 relative of the scalar run's (NaN
//! where it is NaN), over many runs with drawn plant parameters, for the
//! controllers and scenarios the engine covers (the power rate law in
//! both discretisations; bit for bit where every operation of the lane is
//! an IEEE one), including runs that do not settle; a lane is left to the scalar path exactly when its run
//! diverges there (or, near the largest `f64`, may overflow); and the
//! results are independent of the grouping.

use motor_plant::batch::{
    BatchSetup, Coefficients, LANES, LaneOutcome, MetricOptions, lane_plant, scalar_chattering,
    scalar_metrics,
};
use motor_plant::controllers::{ReachingSpec, SurfaceSpec, SwitchingSpec};
use motor_plant::rng::Rng;
use motor_plant::uncertainty::UncertaintySpec;
use motor_plant::{ControllerSetup, ControllerSpec, Scenario, simulate};

const OPTS: MetricOptions = MetricOptions {
    band: 0.02,
    window: None,
    reaching_eps: 0.01,
};

/// `n` scenarios of `base` with uncertainty drawn from `seed`, and their
/// plants (`None` where the draw is refused).
fn draws(
    base: &Scenario,
    n: usize,
    seed: u64,
    bounds: (f64, f64, f64),
) -> Vec<(Scenario, Option<Coefficients>)> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let mut s = base.clone();
            s.uncertainty = UncertaintySpec::Uniform {
                da_max: bounds.0,
                db_max: bounds.1,
                dc_max: bounds.2,
                seed: rng.next_u64(),
            };
            let p = lane_plant(&s).ok();
            (s, p)
        })
        .collect()
}

/// The scalar run left the common path of the step: it diverged, or a
/// step after the first faulted or restarted.
fn left_the_common_path(run: &motor_plant::Run) -> bool {
    run.diverged_at.is_some()
        || run.status.iter().skip(1).any(|&b| {
            let st = smc_core::Status(b);
            st.is_fault() || st.is_started()
        })
}

/// The drawn `runs` (as `draws` gives them) whose plant is accepted, each
/// with the engine's outcome and its scalar run. The engine is set up on
/// the first run's scenario: the runs differ only in the uncertainty
/// drawn, which the engine takes from each lane's plant.
fn lanes(
    setup: &ControllerSetup,
    runs: &[(Scenario, Option<Coefficients>)],
    opts: &MetricOptions,
) -> Vec<(Scenario, LaneOutcome, motor_plant::Run)> {
    let base = &runs.first().expect("some runs").0;
    let b = BatchSetup::new(setup, base, opts)
        .expect("valid")
        .expect("covered");
    let ok: Vec<_> = runs.iter().filter(|(_, p)| p.is_some()).collect();
    let plants: Vec<_> = ok.iter().filter_map(|(_, p)| *p).collect();
    let mut out = vec![LaneOutcome::Pending; plants.len()];
    b.run(&plants, &mut out);
    ok.iter()
        .zip(out)
        .map(|((s, _), o)| {
            let mut ctrl = setup.build().unwrap();
            let run = simulate(s, &mut ctrl).unwrap();
            (s.clone(), o, run)
        })
        .collect()
}

/// Max relative difference per metric (0 where both are NaN; inf where
/// only one is), the count of lanes that the engine left to the scalar
/// path (each of which, it is asserted, left the common path there:
/// diverged, faulted or restarted) and the count of lanes compared.
fn compare(
    setup: &ControllerSetup,
    runs: &[(Scenario, Option<Coefficients>)],
    opts: &MetricOptions,
) -> ([f64; 15], usize, usize) {
    let mut worst = [0.0f64; 15];
    let (mut to_scalar, mut compared) = (0, 0);
    for (s, o, run) in lanes(setup, runs, opts) {
        let mut want = [f64::NAN; 15];
        want[..12].copy_from_slice(&scalar_metrics(&run, opts));
        want[12..].copy_from_slice(&scalar_chattering(&run, opts));
        match o {
            LaneOutcome::NeedsScalar => {
                assert!(left_the_common_path(&run), "{s:?}");
                to_scalar += 1;
            }
            LaneOutcome::Done {
                metrics: m,
                chattering,
            } => {
                let mut metrics = [f64::NAN; 15];
                metrics[..12].copy_from_slice(&m);
                metrics[12..].copy_from_slice(&chattering);
                // a lane that the engine finished did not diverge, and
                // took the common path throughout
                assert!(!left_the_common_path(&run), "{s:?}");
                compared += 1;
                for j in 0..15 {
                    let (g, w) = (metrics[j], want[j]);
                    let rel = if g.is_nan() && w.is_nan() {
                        0.0
                    } else if g.is_nan() || w.is_nan() {
                        f64::INFINITY
                    } else if g == w {
                        0.0
                    } else {
                        (g - w).abs() / w.abs().max(g.abs())
                    };
                    worst[j] = worst[j].max(rel);
                }
            }
            other => panic!("lane {other:?}"),
        }
    }
    (worst, to_scalar, compared)
}

fn assert_agree(name: &str, r: ([f64; 15], usize, usize)) {
    let (worst, _, compared) = r;
    assert!(compared > 0, "{name}: nothing compared");
    for (j, w) in worst.iter().enumerate() {
        assert!(
            *w <= 1e-9,
            "{name}: metric {j} (in the order of scalar_metrics, then scalar_chattering) \
             differs by {w:e} relative"
        );
    }
    println!("{name}: {compared} runs, worst {worst:?}");
}

fn paper_bounds() -> (f64, f64, f64) {
    // the benchmark's (benches/compare.py): dA, dB, dC within 20 % of An,
    // Bn, Cn
    (23.6, 156.7, 128.8)
}

/// Asserts that the engine agrees with the scalar path (`assert_agree`)
/// for `setup` on `n` runs of the default scenario with the benchmark's
/// spread drawn from `seed`.
fn assert_agrees_on_default(what: &str, setup: &ControllerSetup, n: usize, seed: u64) {
    let runs = draws(&Scenario::default(), n, seed, paper_bounds());
    assert_agree(what, compare(setup, &runs, &OPTS));
}

#[test]
fn prrl_designed_agrees() {
    let setup = ControllerSetup::default();
    assert_agrees_on_default("prrl", &setup, 200, 1);
}

#[test]
fn prrl_user_gains_and_alpha_agree() {
    for (alpha, k, bumpless, printed) in [
        (0.3, 40.0, true, false),
        (0.7, 15.0, false, false),
        (0.5, 25.0, true, true),
    ] {
        let setup = ControllerSetup::new(ControllerSpec::Prrl {
            surface: SurfaceSpec {
                kp: 30.0,
                ..SurfaceSpec::default()
            },
            lambda1: 0.8,
            ks: 0.7,
            omega: 40.0,
            k,
            alpha,
            bumpless,
            printed,
            discretisation: smc_core::Discretisation::Explicit,
        });
        assert_agrees_on_default(&format!("prrl alpha {alpha}"), &setup, 96, 2);
    }
}

#[test]
fn start_on_the_surface_agrees() {
    // the critically damped surface of a design at lambda = 40
    let surface = SurfaceSpec {
        kp: 40.0,
        ki: 800.0,
        kd: 0.5,
        beta: 80.0,
        on_surface: true,
    };
    let prrl = ControllerSetup::new(ControllerSpec::Prrl {
        surface,
        lambda1: 0.8,
        ks: 0.7,
        omega: 40.0,
        k: 20.0,
        alpha: 0.5,
        bumpless: true,
        printed: false,
        discretisation: smc_core::Discretisation::Explicit,
    });
    assert_agrees_on_default("prrl on the surface", &prrl, 96, 5);
    let eker = ControllerSetup::new(ControllerSpec::Eker {
        surface,
        lambda1: 0.8,
        ks: 0.7,
        switching: SwitchingSpec::Tanh { omega: 30.0 },
        bumpless: true,
        discretisation: smc_core::Discretisation::Explicit,
    });
    assert_agrees_on_default("eker on the surface", &eker, 64, 6);
}

#[test]
fn eker_and_reaching_agree() {
    for sw in [
        SwitchingSpec::Tanh { omega: 30.0 },
        SwitchingSpec::Sign,
        SwitchingSpec::Saturation { phi: 20.0 },
        SwitchingSpec::Smooth { delta: 5.0 },
    ] {
        let setup = ControllerSetup::new(ControllerSpec::eker(sw));
        assert_agrees_on_default(&format!("eker {sw:?}"), &setup, 64, 3);
    }
    let setup = ControllerSetup::new(ControllerSpec::Reaching2Smc {
        surface: SurfaceSpec::default(),
        lambda1: 0.5,
        ks: 0.5,
        switching: SwitchingSpec::Smooth { delta: 10.0 },
        reaching: ReachingSpec::PowerRate {
            k: 30.0,
            alpha: 0.6,
        },
        bumpless: true,
        discretisation: smc_core::Discretisation::Explicit,
    });
    assert_agrees_on_default("reaching 2-smc", &setup, 64, 4);
}

/// Scenarios off the default: substeps, no limit, a tight limit (never
/// settles), other metric options, a short run; a long sample period on
/// which RK4 is unstable for most drawn plants (diverged runs); draws
/// wide enough that some plants are refused.
#[test]
fn scenarios_off_the_default_agree() {
    let setup = ControllerSetup::default();
    let mut s = Scenario {
        substeps: 3,
        actuator_limit: None,
        ..Scenario::default()
    };
    assert_agree(
        "substeps",
        compare(&setup, &draws(&s, 64, 5, paper_bounds()), &OPTS),
    );
    s.actuator_limit = Some(1.0);
    s.substeps = 1;
    let (w, _, _) = compare(&setup, &draws(&s, 64, 6, paper_bounds()), &OPTS);
    assert_agree("tight limit", (w, 0, 1));
    let opts = MetricOptions {
        band: 0.05,
        window: Some(0.02),
        reaching_eps: 0.0,
    };
    let short = Scenario {
        duration: 0.05,
        ..Scenario::default()
    };
    assert_agree(
        "options",
        compare(&setup, &draws(&short, 64, 7, (10.0, 3000.0, 100.0)), &opts),
    );
    // dt = 30 ms: An dt = 3.5, beyond RK4's stability bound (2.79)
    let slow = ControllerSetup {
        dt: 0.03,
        ..ControllerSetup::default()
    };
    let s = Scenario {
        dt: 0.03,
        duration: 30.0,
        ..Scenario::default()
    };
    let r = compare(&slow, &draws(&s, 64, 8, (60.0, 2000.0, 60.0)), &OPTS);
    assert!(r.1 > 0, "no diverged run");
    assert_agree("diverging", r);
    // refused draws (Bn + dB < 0 for some) are skipped by lane_plant
    let wide = draws(&Scenario::default(), 64, 9, (0.0, 1e6, 0.0));
    assert!(wide.iter().any(|(_, p)| p.is_none()));
}

/// The same runs in other groupings (fewer, offset, one at a time, the
/// portable code) give the same bits.
#[test]
fn grouping_does_not_matter() {
    let setup = ControllerSetup::default();
    let b = BatchSetup::new(&setup, &Scenario::default(), &OPTS)
        .unwrap()
        .unwrap();
    let runs = draws(&Scenario::default(), 3 * LANES + 5, 10, paper_bounds());
    let plants: Vec<_> = runs.iter().filter_map(|(_, p)| *p).collect();
    let mut all = vec![LaneOutcome::Pending; plants.len()];
    b.run(&plants, &mut all);
    let bits = |o: &LaneOutcome| match o {
        LaneOutcome::Done {
            metrics,
            chattering,
        } => metrics
            .iter()
            .chain(chattering)
            .map(|x| x.to_bits())
            .collect::<Vec<_>>(),
        other => panic!("{other:?}"),
    };
    for off in [1, 7, LANES - 1] {
        let mut part = vec![LaneOutcome::Pending; plants.len() - off];
        b.run(&plants[off..], &mut part);
        for (a, p) in all[off..].iter().zip(&part) {
            assert_eq!(bits(a), bits(p));
        }
    }
    let mut one = [LaneOutcome::Pending];
    b.run(&plants[17..18], &mut one);
    assert_eq!(bits(&all[17]), bits(&one[0]));
    let mut portable = vec![LaneOutcome::Pending; plants.len()];
    b.run_portable(&plants, &mut portable);
    for (a, p) in all.iter().zip(&portable) {
        assert_eq!(bits(a), bits(p));
    }
}

/// Set points near the largest `f64`: the engine's check is a sum of the
/// sample's values, which overflows there, so some lanes go to the scalar
/// path although their scalar run stays on the common path (a false
/// alarm costs time, never a result); every lane the engine finishes
/// agrees with its scalar run.
#[test]
fn huge_set_points_agree_or_go_to_the_scalar_path() {
    let setup = ControllerSetup::default();
    let opts = OPTS;
    let mut flagged_any = false;
    for value in [1e306, 1.5e308, 1.79e308] {
        let base = Scenario {
            reference: motor_plant::reference::ReferenceSpec::Constant { value },
            duration: 0.05,
            ..Scenario::default()
        };
        let all = lanes(&setup, &draws(&base, 64, 11, paper_bounds()), &opts);
        let mut flagged = 0;
        for (_, o, run) in &all {
            match *o {
                LaneOutcome::NeedsScalar => flagged += 1,
                LaneOutcome::Done { metrics, .. } => {
                    assert!(!left_the_common_path(run));
                    let want = scalar_metrics(run, &opts);
                    for (g, w) in metrics.iter().zip(&want) {
                        assert!(
                            g.to_bits() == w.to_bits() || (g - w).abs() <= 1e-9 * w.abs(),
                            "set point {value:e}: {g:e} against {w:e}"
                        );
                    }
                }
                other => panic!("{other:?}"),
            }
        }
        println!(
            "set point {value:e}: {flagged} of {} lanes to the scalar path",
            all.len()
        );
        flagged_any |= flagged > 0;
        if value < 1e307 {
            assert_eq!(flagged, 0, "set point {value:e}");
        }
    }
    // the overflowing sum is caught, not missed
    assert!(flagged_any);
}

/// The PRRL with its power rate law in the implicit discretisation.
fn implicit_prrl(k: f64, alpha: f64) -> ControllerSetup {
    ControllerSetup::new(ControllerSpec::Prrl {
        surface: SurfaceSpec::default(),
        lambda1: 0.8,
        ks: 0.7,
        omega: 40.0,
        k,
        alpha,
        bumpless: true,
        printed: false,
        discretisation: smc_core::Discretisation::Implicit,
    })
}

/// The implicit discretisation is covered: the PRRL and the power-rate
/// reaching-law 2-SMC take the batched path; an implicit law other than
/// the power rate does not.
#[test]
fn implicit_setup_is_covered() {
    let reaching = |reaching| {
        ControllerSetup::new(ControllerSpec::Reaching2Smc {
            surface: SurfaceSpec::default(),
            lambda1: 0.5,
            ks: 0.5,
            switching: SwitchingSpec::Tanh { omega: 30.0 },
            reaching,
            bumpless: true,
            discretisation: smc_core::Discretisation::Implicit,
        })
    };
    let power = reaching(ReachingSpec::PowerRate {
        k: 30.0,
        alpha: 0.6,
    });
    for setup in [implicit_prrl(20.0, 0.5), implicit_prrl(20.0, 0.3), power] {
        assert!(matches!(
            BatchSetup::new(&setup, &Scenario::default(), &OPTS),
            Ok(Ok(_))
        ));
    }
    let double = reaching(ReachingSpec::DoublePower {
        k1: 2.0,
        alpha1: 1.5,
        k2: 3.0,
        alpha2: 0.5,
    });
    assert!(matches!(
        BatchSetup::new(&double, &Scenario::default(), &OPTS),
        Ok(Err(_))
    ));
}

/// The implicit PRRL at `alpha = 1/2` (the closed form, the lanes'
/// operations the scalar step's), `0.3` and `0.7` (the Newton iteration,
/// with the lane-wise power), the designed gain and a larger one.
#[test]
fn implicit_prrl_agrees() {
    for (k, alpha) in [(20.0, 0.5), (200.0, 0.5), (20.0, 0.3), (15.0, 0.7)] {
        let what = format!("implicit prrl k {k} alpha {alpha}");
        assert_agrees_on_default(&what, &implicit_prrl(k, alpha), 96, 12);
    }
}

/// The reaching-law 2-SMC with the implicit power rate law agrees; at
/// `alpha = 1/2` with a switching function of IEEE operations only (the
/// saturation, or the sign), every operation of the lane is the scalar
/// step's, and the metrics are the scalar run's bit for bit.
#[test]
fn implicit_reaching_agrees() {
    for (alpha, switching) in [
        (0.6, SwitchingSpec::Smooth { delta: 10.0 }),
        (0.5, SwitchingSpec::Tanh { omega: 30.0 }),
        (0.5, SwitchingSpec::Saturation { phi: 20.0 }),
        (0.5, SwitchingSpec::Sign),
    ] {
        let setup = ControllerSetup::new(ControllerSpec::Reaching2Smc {
            surface: SurfaceSpec::default(),
            lambda1: 0.5,
            ks: 0.5,
            switching,
            reaching: ReachingSpec::PowerRate { k: 30.0, alpha },
            bumpless: true,
            discretisation: smc_core::Discretisation::Implicit,
        });
        let ieee = alpha == 0.5 && !matches!(switching, SwitchingSpec::Tanh { .. });
        if ieee {
            let mut compared = 0;
            let mut worst_std = 0.0f64;
            for (s, o, run) in lanes(
                &setup,
                &draws(&Scenario::default(), 64, 13, paper_bounds()),
                &OPTS,
            ) {
                let want = scalar_metrics(&run, &OPTS);
                let offline = scalar_chattering(&run, &OPTS);
                match o {
                    LaneOutcome::Done {
                        metrics,
                        chattering,
                    } => {
                        compared += 1;
                        assert_eq!(
                            metrics.map(f64::to_bits),
                            want.map(f64::to_bits),
                            "{switching:?} {s:?}"
                        );
                        // the same commands: the total variation and the
                        // chattering index bit for bit, the streamed
                        // standard deviation the two-pass one's of the
                        // recorded window within 1e-12 relative
                        assert_eq!(chattering[0].to_bits(), offline[0].to_bits());
                        assert_eq!(chattering[1].to_bits(), offline[1].to_bits());
                        let rel = (chattering[2] - offline[2]).abs() / offline[2];
                        assert!(
                            offline[2] > 0.0 && rel <= 1e-12,
                            "{switching:?}: std {rel:e}"
                        );
                        worst_std = worst_std.max(rel);
                    }
                    other => panic!("{other:?}"),
                }
            }
            assert!(compared > 0);
            println!(
                "implicit reaching {switching:?}: {compared} runs bit for bit, \
                 streamed std within {worst_std:e}"
            );
        } else {
            assert_agrees_on_default(
                &format!("implicit reaching alpha {alpha} {switching:?}"),
                &setup,
                64,
                13,
            );
        }
    }
}
