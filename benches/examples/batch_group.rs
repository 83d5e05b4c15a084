//! Runs groups of the batched Monte Carlo engine for a profiler or a CPU
//! timer: `batch_group [dispatched|portable] [groups] [threads]` runs that
//! many groups of 64 lanes (default 20) of the designed PRRL 2-SMC over
//! the default scenario, on that many threads (default 1; each takes an
//! equal share of the groups), and prints the CPU-independent count of
//! lane-steps, a checksum of the final speeds and a hash of the bits of
//! every metric.

use motor_plant::batch::{BatchSetup, LANES, LaneOutcome, MetricOptions};
use motor_plant::rng::Rng;
use motor_plant::{ControllerSetup, Scenario};
use smc_core::NominalModel;

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "dispatched".to_owned());
    let groups: usize = args.next().and_then(|g| g.parse().ok()).unwrap_or(20);
    let threads: usize = args
        .next()
        .and_then(|t| t.parse().ok())
        .unwrap_or(1)
        .clamp(1, groups.max(1));
    let opts = MetricOptions {
        band: 0.02,
        window: None,
        reaching_eps: 0.01,
    };
    let scenario = Scenario::default();
    let Ok(Ok(b)) = BatchSetup::new(&ControllerSetup::default(), &scenario, &opts) else {
        eprintln!("the default setup is not covered");
        std::process::exit(1);
    };
    let m = NominalModel::<f64>::paper();
    let mut rng = Rng::new(1);
    let plants: Vec<_> = (0..groups * LANES)
        .map(|_| {
            (
                m.an,
                m.bn + rng.uniform(-0.2, 0.2) * m.bn,
                m.cn + rng.uniform(-0.2, 0.2) * m.cn,
            )
        })
        .collect();
    let mut out = vec![LaneOutcome::Pending; plants.len()];
    let start = std::time::Instant::now();
    let share = groups.div_ceil(threads).max(1) * LANES;
    std::thread::scope(|scope| {
        for (p, o) in plants.chunks(share).zip(out.chunks_mut(share)) {
            let b = &b;
            let portable = mode == "portable";
            scope.spawn(move || {
                if portable {
                    b.run_portable(p, o);
                } else {
                    b.run(p, o);
                }
            });
        }
    });
    let secs = start.elapsed().as_secs_f64();
    let sum: f64 = out
        .iter()
        .map(|o| match o {
            LaneOutcome::Done { metrics, .. } => metrics[11],
            _ => f64::NAN,
        })
        .sum();
    // every bit of every metric of every lane (FNV-1a over the bits, in
    // order), for checking that a change of the engine gives the same bits
    let bits = out
        .iter()
        .flat_map(|o| match o {
            LaneOutcome::Done { metrics, .. } => metrics.map(f64::to_bits),
            _ => [u64::MAX; 12],
        })
        .fold(0xcbf2_9ce4_8422_2325_u64, |h, x| {
            (h ^ x).wrapping_mul(0x0000_0100_0000_01b3)
        });
    let steps = plants.len() * b.samples();
    println!(
        "{mode}: {steps} lane-steps in {secs:.3} s wall ({:.2} ns per lane-step), checksum {sum}, metric bits {bits:016x}",
        secs * 1e9 / steps as f64
    );
}
