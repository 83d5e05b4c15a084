//! The Monte Carlo runs of the formula law's batched test and of the
//! `formula_montecarlo` example: the engine's metric options, runs of
//! 0.2 s of the default scenario, and `dA`, `dB`, `dC` drawn within 20 %.

use motor_plant::Scenario;
use motor_plant::batch::MetricOptions;
use motor_plant::uncertainty::UncertaintySpec;

/// The metrics of the runs: a 2 % settling band, the steady state over
/// the whole run, a reaching band of 0.01.
pub const OPTS: MetricOptions = MetricOptions {
    band: 0.02,
    window: None,
    reaching_eps: 0.01,
};

/// The default scenario, 0.2 s long.
pub fn base() -> Scenario {
    Scenario {
        duration: 0.2,
        ..Scenario::default()
    }
}

/// `runs` scenarios of `base` with `dA`, `dB`, `dC` drawn uniformly within
/// 20 %, run `i` from the seed `first_seed + i`.
pub fn drawn(base: &Scenario, runs: u64, first_seed: u64) -> Vec<Scenario> {
    (0..runs)
        .map(|i| {
            let mut sc = base.clone();
            sc.uncertainty = UncertaintySpec::Uniform {
                da_max: 0.2,
                db_max: 0.2,
                dc_max: 0.2,
                seed: first_seed + i,
            };
            sc
        })
        .collect()
}
