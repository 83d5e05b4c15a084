//! The simulation loop is bit-reproducible: every buffer of a [`Run`] of
//! a set of scenarios that exercises each branch of the loop (plants,
//! substeps, sensor models, disturbances, uncertainty, speed-only
//! measurement, actuator limit, references) hashes to a value stored here.
//!
//! The stored values were computed with the straightforward loop before it
//! was optimised (buffer reuse, branches hoisted out of the loop), so the
//! optimised loop is checked to give exactly the previous results; the
//! reused-buffer entry point must give the same bits as a fresh run.

use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::reference::{ReferenceSpec, SmoothShape};
use motor_plant::sensor::SensorSpec;
use motor_plant::sim::Column;
use motor_plant::uncertainty::UncertaintySpec;
use motor_plant::{
    ControllerSetup, ControllerSpec, DriveParams, PlantSpec, Record, Run, Scenario, simulate,
    simulate_any_into, simulate_into,
};

/// The per-sample `f64` buffers of a run, in the order of its fields (and
/// of [`Record::NAMES`]).
fn f64_fields(run: &Run) -> [&Vec<f64>; 17] {
    [
        &run.t,
        &run.r,
        &run.r_dot,
        &run.r_ddot,
        &run.y_true,
        &run.y_dot_true,
        &run.y_meas,
        &run.y_dot_meas,
        &run.u,
        &run.u_applied,
        &run.u_eq,
        &run.u_sw,
        &run.s,
        &run.s_dot,
        &run.e,
        &run.e_dot,
        &run.d,
    ]
}

/// FNV-1a over the bit patterns of every recorded value.
fn checksum(run: &Run) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    eat(run.len() as u64);
    eat(run.diverged_at.map_or(u64::MAX, f64::to_bits));
    for v in f64_fields(run).into_iter().chain([&run.states]) {
        eat(v.len() as u64);
        for x in v {
            eat(x.to_bits());
        }
    }
    for s in &run.status {
        eat(u64::from(*s));
    }
    h
}

fn scenarios() -> Vec<(&'static str, Scenario, ControllerSpec)> {
    let noisy = SensorSpec {
        noise_rms: 2.0,
        y_dot_noise_rms: 50.0,
        seed: 11,
        encoder_cpr: None,
        delay_samples: 0,
        counter_bits: 32,
        counter_modulus: None,
        fault: None,
    };
    let encoder = SensorSpec {
        noise_rms: 0.5,
        y_dot_noise_rms: 0.0,
        seed: 3,
        encoder_cpr: Some(1024),
        delay_samples: 2,
        counter_bits: 32,
        counter_modulus: None,
        fault: None,
    };
    let disturbances = vec![
        DisturbanceSpec::Step {
            at: 0.2,
            amplitude: -150.0,
        },
        DisturbanceSpec::Sine {
            amplitude: 20.0,
            frequency: 7.0,
            phase: 0.3,
        },
        DisturbanceSpec::Noise {
            rms: 10.0,
            bandwidth: 200.0,
            seed: 5,
        },
        DisturbanceSpec::Pulse {
            start: 0.1,
            period: 0.05,
            width: 0.01,
            amplitude: 30.0,
        },
    ];
    let square = ReferenceSpec::Square {
        offset: 1500.0,
        amplitude: 100.0,
        period: 0.1,
        start: 0.05,
    };
    vec![
        ("paper default", Scenario::default(), ControllerSpec::prrl()),
        (
            "square, noise, disturbances, uncertainty",
            Scenario {
                reference: square,
                sensor: noisy,
                disturbances: disturbances.clone(),
                uncertainty: UncertaintySpec::Uniform {
                    da_max: 20.0,
                    db_max: 30.0,
                    dc_max: 100.0,
                    seed: 9,
                },
                ..Scenario::default()
            },
            ControllerSpec::prrl(),
        ),
        (
            "speed only, encoder and delay, smooth step, 3 substeps",
            Scenario {
                reference: ReferenceSpec::SmoothStep {
                    initial: 200.0,
                    final_value: 1200.0,
                    at: 0.02,
                    duration: 0.1,
                    shape: SmoothShape::Quintic,
                },
                sensor: encoder,
                measure_y_dot: false,
                substeps: 3,
                ..Scenario::default()
            },
            ControllerSpec::eker_tanh(),
        ),
        (
            "drive, encoder on the load angle, disturbances, 10 substeps",
            Scenario {
                plant: PlantSpec::Drive {
                    params: DriveParams::default(),
                },
                sensor: encoder,
                disturbances: vec![DisturbanceSpec::Step {
                    at: 0.25,
                    amplitude: 2e-3,
                }],
                substeps: 10,
                duration: 0.3,
                ..Scenario::default()
            },
            ControllerSpec::prrl(),
        ),
        (
            "fopdt, ramp, no actuator limit, super-twisting",
            Scenario {
                plant: PlantSpec::Fopdt {
                    k: 0.822,
                    td: 0.009,
                    t: 0.1418,
                },
                reference: ReferenceSpec::Ramp {
                    initial: 0.0,
                    slope: 4000.0,
                    at: 0.01,
                    final_value: 800.0,
                },
                actuator_limit: None,
                measure_y_dot: false,
                substeps: 2,
                ..Scenario::default()
            },
            ControllerSpec::super_twisting(),
        ),
        (
            "nominal, fixed uncertainty, sine disturbance, PID",
            Scenario {
                uncertainty: UncertaintySpec::Fixed {
                    da: -10.0,
                    db: 5.0,
                    dc: -60.0,
                },
                disturbances: vec![disturbances[1]],
                actuator_limit: Some(9.0),
                ..Scenario::default()
            },
            ControllerSpec::pid_zn(),
        ),
    ]
}

/// Checksums of the loop before its optimisation (see the module docs).
/// They changed twice since, on purpose:
/// - the second and fourth (the PRRL 2-SMC at `alpha = 1/2`): the power
///   rate of `alpha = 1/2` takes a square root instead of `powf` (equal
///   within an ulp per step; the trajectories are compared with the `powf`
///   law in `alpha_half_square_root_is_the_power_law` below);
/// - the four on the nominal plant (first, second, third, sixth): its RK4
///   substep is the linear map of the four stages (`plant::Rk4Map`; equal
///   in exact arithmetic, within 1e-15 per substep in floating point;
///   the trajectories are compared with the stages in
///   `the_nominal_map_is_the_stages_in_closed_loop` below);
/// - the first three (`tanh` switching on the nominal plant):
///   `smc_core::math::tanh` is a polynomial for `|x| < 0.5` (within 2 ulp
///   of the platform's `tanh`; the trajectories are compared with the
///   platform's in `our_tanh_is_the_platforms_in_closed_loop` below). The
///   fourth, the drive through an encoder, kept its bits (no sample of
///   it changed).
const EXPECTED: [u64; 6] = [
    0xd455_3c3f_88ff_40ac,
    0xba17_8027_0b95_1770,
    0xb9d4_2193_6907_75d9,
    0x0540_9cc3_70fa_372c,
    0x7a7c_c027_d803_a2a2,
    0x2f32_a17f_b22f_6f37,
];

/// The largest differences between two runs of scenario `name`, which
/// must have the same length: of the command (V) and of the true speed
/// (rpm), over every sample.
fn worst_du_dy(a: &Run, b: &Run, name: &str) -> (f64, f64) {
    assert_eq!(a.len(), b.len(), "{name}");
    let worst = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    (worst(&a.u, &b.u), worst(&a.y_true, &b.y_true))
}

/// The nominal plant integrated stage by stage (the default
/// [`Plant::advance`]) instead of by its map.
struct Stages(motor_plant::NominalPlant);

impl motor_plant::Plant<2> for Stages {
    const STATE_NAMES: [&'static str; 2] = motor_plant::NominalPlant::STATE_NAMES;
    fn initial_state(&self) -> nalgebra::SVector<f64, 2> {
        self.0.initial_state()
    }
    fn derivative(
        &self,
        x: &nalgebra::SVector<f64, 2>,
        u: f64,
        d: f64,
    ) -> nalgebra::SVector<f64, 2> {
        self.0.derivative(x, u, d)
    }
    fn output(&self, x: &nalgebra::SVector<f64, 2>, u: f64, d: f64) -> motor_plant::PlantOutput {
        self.0.output(x, u, d)
    }
}

/// The nominal plant's RK4 map changes the closed loop by rounding only:
/// over every nominal scenario above (with uncertainty, disturbances, an
/// encoder, substeps), the command differs from that of the same loop on
/// the stage-by-stage plant by less than 1e-9 V at every sample and the
/// true speed by less than 1e-9 rpm.
#[test]
fn the_nominal_map_is_the_stages_in_closed_loop() {
    let mut compared = 0;
    for (name, sc, spec) in scenarios() {
        if !matches!(sc.plant, PlantSpec::Nominal { .. }) {
            continue;
        }
        let mut c = ControllerSetup::new(spec).build().expect("builds");
        let mapped = simulate(&sc, &mut c).expect(name);
        let PlantSpec::Nominal { model } = &sc.plant else {
            unreachable!()
        };
        let dev = sc.uncertainty.resolve().expect(name);
        let plant = motor_plant::NominalPlant::with_deviations(&model.model().expect(name), &dev)
            .expect(name);
        let mut c = ControllerSetup::new(spec).build().expect("builds");
        let staged = motor_plant::simulate_plant(&sc, Stages(plant), &mut c).expect(name);
        let (du, dy) = worst_du_dy(&mapped, &staged, name);
        assert!(
            du < 1e-9 && dy < 1e-9,
            "{name}: |du| {du:e} V, |dy| {dy:e} rpm"
        );
        compared += 1;
    }
    assert_eq!(compared, 4);
}

/// `tanh(x / omega)` by the platform's `tanh` (the switching function as
/// it was before `smc_core::math::tanh`).
#[derive(Debug, Clone, Copy)]
struct PlatformTanh(f64);

impl smc_core::SwitchingFunction<f64> for PlatformTanh {
    fn eval(&self, x: f64) -> f64 {
        (x * self.0).tanh()
    }
}

/// The designed PRRL 2-SMC at `alpha = 1/2`, as `ControllerSpec::prrl()`
/// builds it, with the switching function `sw`.
fn prrl_with<W: smc_core::SwitchingFunction<f64>>(
    d: &smc_core::Design<f64>,
    sw: W,
) -> impl smc_core::Controller<f64> {
    use smc_core::controller::second_order::{ReachingTerm, SecondOrderSmc};
    let c = SecondOrderSmc::new(
        d.second_order(),
        ReachingTerm(smc_core::SqrtRate::new(d.k).unwrap()),
        sw,
    )
    .unwrap();
    smc_core::WithEstimator::new(
        c,
        smc_core::FilteredDifference::new(d.spec.dt, 1e-3).unwrap(),
    )
}

/// The polynomial `tanh` of `smc_core::math` (within 2 ulp of the
/// platform's) changes the closed loop by rounding only: over every PRRL
/// scenario above, the command differs from that of the same controller
/// with the platform's `tanh` by less than 1e-9 V at every sample and the
/// true speed by less than 1e-9 rpm, and the runs do differ (the
/// comparison is not void).
#[test]
fn our_tanh_is_the_platforms_in_closed_loop() {
    let d = smc_core::Design::<f64>::paper();
    let (mut compared, mut differ) = (0, 0);
    for (name, sc, spec) in scenarios() {
        if !matches!(spec, ControllerSpec::Prrl { .. }) {
            continue;
        }
        let ours = simulate(
            &sc,
            &mut prrl_with(&d, smc_core::Tanh::new(d.omega).unwrap()),
        );
        let theirs = simulate(&sc, &mut prrl_with(&d, PlatformTanh(1.0 / d.omega)));
        let (ours, theirs) = (ours.expect(name), theirs.expect(name));
        let (du, dy) = worst_du_dy(&ours, &theirs, name);
        assert!(
            du < 1e-9 && dy < 1e-9,
            "{name}: |du| {du:e} V, |dy| {dy:e} rpm"
        );
        compared += 1;
        differ += usize::from(du > 0.0);
    }
    assert!(compared >= 2);
    assert!(differ >= 1, "the two tanh gave the same bits everywhere");
}

/// The power rate law by `powf` alone: `k powf(|s|, alpha) sign(s)`,
/// whatever `alpha` (the shipped law takes a square root at `alpha = 1/2`).
#[derive(Debug, Clone, Copy)]
struct PowfRate(f64, f64);

impl smc_core::reaching::ReachingLaw<f64> for PowfRate {
    fn rate(&self, s: f64) -> f64 {
        self.0 * smc_core::real::signed_pow(s, self.1)
    }
}

/// The square root of `alpha = 1/2` changes the closed loop by rounding
/// only: over every PRRL scenario above, the command differs from that of
/// the `powf` law by less than 1e-9 V at every sample and the true speed by
/// less than 1e-9 rpm.
#[test]
fn alpha_half_square_root_is_the_power_law() {
    use smc_core::controller::second_order::{ReachingTerm, SecondOrderSmc};
    let d = smc_core::Design::<f64>::paper();
    let mut compared = 0;
    for (name, sc, spec) in scenarios() {
        if !matches!(spec, ControllerSpec::Prrl { .. }) {
            continue;
        }
        let mut c = ControllerSetup::new(spec).build().expect("builds");
        let sqrt_run = simulate(&sc, &mut c).expect(name);
        let powf = SecondOrderSmc::new(
            d.second_order(),
            ReachingTerm(PowfRate(d.k, d.alpha)),
            smc_core::Tanh::new(d.omega).unwrap(),
        )
        .unwrap();
        let mut powf = smc_core::WithEstimator::new(
            powf,
            smc_core::FilteredDifference::new(d.spec.dt, 1e-3).unwrap(),
        );
        let powf_run = simulate(&sc, &mut powf).expect(name);
        let (du, dy) = worst_du_dy(&sqrt_run, &powf_run, name);
        assert!(
            du < 1e-9 && dy < 1e-9,
            "{name}: |du| {du:e} V, |dy| {dy:e} rpm"
        );
        compared += 1;
    }
    assert!(compared >= 2);
}

#[test]
fn runs_are_bit_identical_to_the_stored_checksums() {
    let mut got = Vec::new();
    for (name, sc, spec) in scenarios() {
        let mut c = ControllerSetup::new(spec).build().expect("builds");
        let run = simulate(&sc, &mut c).expect(name);
        assert!(run.len() > 1000, "{name}");
        got.push(checksum(&run));
    }
    println!("checksums: {got:#018x?}");
    assert_eq!(got, EXPECTED);
}

#[test]
fn a_reused_run_gives_the_same_bits_as_a_fresh_one() {
    // One Run reused across all scenarios (different plants, lengths and
    // state counts), in order and then in reverse order.
    let mut run = Run::default();
    let mut all: Vec<_> = scenarios().into_iter().zip(EXPECTED).collect();
    let reversed: Vec<_> = all.iter().rev().cloned().collect();
    all.extend(reversed);
    for ((name, sc, spec), expected) in all {
        let mut c = ControllerSetup::new(spec).build().expect("builds");
        simulate_into(&sc, &mut c, &mut run).expect(name);
        assert_eq!(checksum(&run), expected, "{name}");
        assert_eq!(run.n_states * run.len(), run.states.len(), "{name}");
    }
}

/// The buffers of `run` by the names of [`Record::NAMES`] (`status` as
/// bits widened to u64).
fn buffers(run: &Run) -> Vec<(&'static str, Vec<u64>)> {
    Record::NAMES
        .iter()
        .map(|&name| {
            let bits = match run.column(name).expect("a signal") {
                Column::F64(v) => v.iter().map(|x| x.to_bits()).collect(),
                Column::U8(v) => v.iter().map(|&b| u64::from(b)).collect(),
            };
            (name, bits)
        })
        .collect()
}

#[test]
fn recording_fewer_signals_changes_no_bit_of_those_recorded() {
    let subsets: [&[&str]; 4] = [
        &["y_true", "u"],
        &[],
        &["r", "y_true", "u", "u_applied", "s"],
        &["states", "status", "d", "e_dot", "y_meas"],
    ];
    // one reused run per subset, across every scenario
    let mut runs: Vec<Run> = subsets
        .iter()
        .map(|names| Run::recording(Record::from_names(names.iter()).expect("known names")))
        .collect();
    for (name, sc, spec) in scenarios() {
        let setup = ControllerSetup::new(spec);
        let full = simulate(&sc, &mut setup.build().expect("builds")).expect(name);
        let full_buffers = buffers(&full);
        for (names, run) in subsets.iter().zip(&mut runs) {
            simulate_into(&sc, &mut setup.build().expect("builds"), run).expect(name);
            assert_eq!(run.len(), full.len(), "{name}: {names:?}");
            assert_eq!(run.diverged_at, full.diverged_at, "{name}");
            for ((signal, got), (_, want)) in buffers(run).into_iter().zip(&full_buffers) {
                if signal == "t" || names.contains(&signal) {
                    assert_eq!(
                        &got, want,
                        "{name}: {signal} differs when recording {names:?}"
                    );
                } else {
                    assert!(
                        got.is_empty(),
                        "{name}: {signal} recorded but not asked for"
                    );
                }
            }
            assert!(run.sample(0).is_none(), "a partial run has no full rows");
        }
    }
    assert!(
        Record::METRICS
            .contains(Record::from_names(["r", "y_true", "u", "u_applied", "s"]).unwrap())
    );
}

#[test]
fn record_names_are_checked_and_round_trip() {
    let err = Record::from_names(["y_true", "speed"]).unwrap_err();
    assert!(err.to_string().contains("record"), "{err}");
    let r = Record::from_names(["u", "states"]).unwrap();
    assert_eq!(r.names().collect::<Vec<_>>(), ["t", "u", "states"]);
    let json = serde_json::to_string(&r).unwrap();
    assert_eq!(json, r#"["t","u","states"]"#);
    assert_eq!(serde_json::from_str::<Record>(&json).unwrap(), r);
    assert!(serde_json::from_str::<Record>(r#"["x"]"#).is_err());
    assert_eq!(Record::default(), Record::ALL);
    assert_eq!(Record::ALL.names().count(), Record::NAMES.len());
    // a run read back from JSON written before `recorded` existed records all
    let run: Run = serde_json::from_str(
        &serde_json::to_string(&Run::default())
            .unwrap()
            .replace(r#""recorded":["t","r","r_dot","r_ddot","y_true","y_dot_true","y_meas","y_dot_meas","u","u_applied","u_eq","u_sw","s","s_dot","e","e_dot","status","d","states"],"#, ""),
    )
    .unwrap();
    assert_eq!(run.recorded, Record::ALL);
}

#[test]
fn the_setup_loop_gives_the_bits_of_the_any_controller_loop() {
    // `simulate_any_into` leaves the idle y' estimator out (and steps the
    // PRRL 2-SMC monomorphised) when y' is measured: every scenario here,
    // with every default controller, must give the same bits as stepping
    // the whole AnyController, through one reused run each.
    let specs = [
        ControllerSpec::prrl(),
        ControllerSpec::prrl_printed(),
        ControllerSpec::eker_tanh(),
        ControllerSpec::smc(),
        ControllerSpec::super_twisting(),
        ControllerSpec::pid_zn(),
    ];
    let (mut full, mut lean) = (Run::default(), Run::default());
    let mut lean_taken = 0;
    for (name, sc, _) in scenarios() {
        for spec in specs {
            let setup = ControllerSetup::new(spec);
            simulate_into(&sc, &mut setup.build().expect("builds"), &mut full).expect(name);
            let mut c = setup.build().expect("builds");
            simulate_any_into(&sc, &mut c, &mut lean).expect(name);
            assert_eq!(buffers(&lean), buffers(&full), "{name}: {spec:?}");
            assert_eq!(lean.diverged_at, full.diverged_at, "{name}: {spec:?}");
            lean_taken += usize::from(sc.measure_y_dot);
        }
    }
    assert!(
        lean_taken >= 20,
        "the lean path was exercised {lean_taken} times"
    );

    // With an encoder observer the whole controller is stepped.
    let mut sc = Scenario::default();
    sc.sensor.encoder_cpr = Some(4096);
    let setup = ControllerSetup {
        observer: Some(motor_plant::controllers::ObserverSpec::Model {
            cpr: 4096,
            counter_bits: sc.sensor.counter_bits,
            counter_modulus: None,
            bandwidth: None,
            feed_forward: false,
        }),
        ..ControllerSetup::default()
    };
    setup.check_sensor(&sc.sensor).expect("matching encoder");
    simulate_into(&sc, &mut setup.build().expect("builds"), &mut full).expect("observer");
    simulate_any_into(&sc, &mut setup.build().expect("builds"), &mut lean).expect("observer");
    assert_eq!(buffers(&lean), buffers(&full), "observer");
}
