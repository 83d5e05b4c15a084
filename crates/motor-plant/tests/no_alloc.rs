//! No allocation per simulation step: a counting global allocator
//! (stats_alloc's instrumented system allocator) wraps this test binary.
//! The number of allocations of a whole `simulate` call must not depend on
//! the number of steps, and the closed-loop step path itself allocates
//! nothing.

mod common;

use std::alloc::System;

use common::Pi;
use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::sensor::SensorSpec;
use motor_plant::{DriveParams, PlantSpec, Scenario, simulate};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Allocations and reallocations of one `simulate` call. The counter is
/// global, and the test harness's own threads occasionally allocate while
/// a run is timed; such noise can only add counts, so the minimum over a
/// few repetitions is the count of the call itself.
fn allocations(sc: &Scenario) -> (usize, usize) {
    let mut best = (usize::MAX, usize::MAX);
    for _ in 0..5 {
        let mut pi = Pi::new(2.0, 20.0, sc.dt, 12.0);
        let region = Region::new(GLOBAL);
        let run = simulate(sc, &mut pi).expect("runs");
        let stats = region.change();
        assert_eq!(run.len(), sc.samples());
        best = (
            best.0.min(stats.allocations),
            best.1.min(stats.reallocations),
        );
    }
    best
}

#[test]
fn allocation_count_is_independent_of_the_number_of_steps() {
    let scenarios = [
        Scenario::default(),
        Scenario {
            plant: PlantSpec::Fopdt {
                k: 0.822,
                td: 0.00925,
                t: 0.1418,
            },
            disturbances: vec![DisturbanceSpec::Sine {
                amplitude: 1.0,
                frequency: 5.0,
                phase: 0.0,
            }],
            substeps: 3,
            ..Scenario::default()
        },
        Scenario {
            plant: PlantSpec::Drive {
                params: DriveParams::default(),
            },
            disturbances: vec![DisturbanceSpec::Noise {
                rms: 1e-4,
                bandwidth: 20.0,
                seed: 1,
            }],
            sensor: SensorSpec {
                noise_rms: 1.0,
                encoder_cpr: Some(1024),
                delay_samples: 2,
                ..SensorSpec::default()
            },
            substeps: 2,
            measure_y_dot: false,
            ..Scenario::default()
        },
    ];
    for sc in scenarios {
        let short = Scenario {
            duration: 0.01,
            ..sc.clone()
        };
        let long = Scenario {
            duration: 0.5,
            ..sc.clone()
        };
        let (a_short, r_short) = allocations(&short);
        let (a_long, r_long) = allocations(&long);
        println!(
            "{:?}: {a_short} allocations for 100 steps, {a_long} for 5000",
            sc.plant
        );
        assert_eq!(a_short, a_long, "allocations grow with the number of steps");
        assert_eq!(r_short, 0, "a buffer was reallocated");
        assert_eq!(r_long, 0, "a buffer was reallocated");
    }
}
