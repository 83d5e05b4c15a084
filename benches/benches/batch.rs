//! The batched Monte Carlo engine (`motor_plant::batch`): one group of
//! runs (64 lanes) of the designed PRRL 2-SMC on the nominal plant with
//! `dB`, `dC` drawn within 20 %, over 0.5 s at 10 kHz (5000 samples), with the
//! instruction set chosen at run time and with the portable code, and the
//! same for Eker's 2-SMC and a PRRL at `alpha = 0.3` (the lane-wise
//! power), and the designed PRRL and the one at `alpha = 0.3` in the
//! implicit discretisation (the closed form; the Newton iteration with
//! the lane-wise power). Throughput is in lane-steps (one sample of one run), so the
//! reported time per element is the cost of one lane-step.

mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motor_plant::batch::{BatchSetup, Coefficients, LANES, LaneOutcome, MetricOptions};
use motor_plant::controllers::{SurfaceSpec, SwitchingSpec};
use motor_plant::rng::Rng;
use motor_plant::{ControllerSetup, ControllerSpec, Scenario};
use smc_core::NominalModel;

/// `LANES` plants with `dB`, `dC` drawn within 20 % of `Bn`, `Cn`.
fn plants() -> Vec<Coefficients> {
    let m = NominalModel::<f64>::paper();
    let mut rng = Rng::new(1);
    (0..LANES)
        .map(|_| {
            let db = rng.uniform(-0.2, 0.2) * m.bn;
            let dc = rng.uniform(-0.2, 0.2) * m.cn;
            (m.an, m.bn + db, m.cn + dc)
        })
        .collect()
}

fn batch(c: &mut Criterion) {
    let opts = MetricOptions {
        band: 0.02,
        window: None,
        reaching_eps: 0.01,
    };
    let scenario = Scenario::default();
    let p = plants();
    let mut g = c.benchmark_group("batch_lane_step");
    g.throughput(Throughput::Elements((LANES * scenario.samples()) as u64));
    let prrl_03 = ControllerSpec::Prrl {
        surface: SurfaceSpec::default(),
        lambda1: 0.5,
        ks: 0.5,
        omega: 50.0,
        k: 20.0,
        alpha: 0.3,
        bumpless: true,
        printed: false,
        discretisation: smc_core::Discretisation::Explicit,
    };
    let implicit = |mut spec: ControllerSpec| {
        if let ControllerSpec::Prrl { discretisation, .. } = &mut spec {
            *discretisation = smc_core::Discretisation::Implicit;
        }
        spec
    };
    for (name, spec) in [
        ("prrl", ControllerSpec::prrl()),
        ("prrl_implicit", implicit(ControllerSpec::prrl())),
        (
            "eker_tanh",
            ControllerSpec::eker(SwitchingSpec::Tanh { omega: 50.0 }),
        ),
        ("prrl_alpha_0.3", prrl_03),
        ("prrl_alpha_0.3_implicit", implicit(prrl_03)),
    ] {
        let setup = ControllerSetup::new(spec);
        let b = BatchSetup::new(&setup, &scenario, &opts)
            .expect("valid")
            .expect("covered");
        let mut out = vec![LaneOutcome::Pending; LANES];
        g.bench_function(format!("{name}/dispatched"), |bn| {
            bn.iter(|| b.run(black_box(&p), &mut out))
        });
        if name == "prrl" {
            g.bench_function(format!("{name}/portable"), |bn| {
                bn.iter(|| b.run_portable(black_box(&p), &mut out))
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = common::config(Duration::from_secs(3), 20);
    targets = batch
}
criterion_main!(benches);
