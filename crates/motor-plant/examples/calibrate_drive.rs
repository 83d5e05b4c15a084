//! Repeats the calculation behind `DriveParams::default()`: starting from
//! a first guess, Newton's method adjusts the armature inductance `La`, the
//! load inertia `JL` and the total viscous friction `Rm + RL` (split 40/60)
//! until Smith's two-point identification of the 0 -> `IDENT_STEP_V` step
//! response returns the paper's `k = 0.822 krpm/V`, `Td = 0.009 s`,
//! `T = 0.1418 s`. Prints the iterates and the calibrated parameters.
//!
//! Run: `cargo run --release -p motor-plant --example calibrate_drive`

use motor_plant::plant::drive::IDENT_STEP_V;
use motor_plant::{DriveParams, DrivePlant, identify_step};

fn identify(p: &DriveParams) -> [f64; 3] {
    let plant = DrivePlant::new(p).expect("valid parameters");
    let (t, y) = plant
        .step_response(IDENT_STEP_V, 2e-5, 2.0)
        .expect("valid run");
    let id = identify_step(&t, &y, IDENT_STEP_V).expect("identifies");
    [id.fopdt.k, id.fopdt.td, id.fopdt.t]
}

fn with(p: &DriveParams, v: &[f64; 3]) -> DriveParams {
    DriveParams {
        la: v[0],
        jl: v[1],
        rm: 0.4 * v[2],
        rl: 0.6 * v[2],
        ..*p
    }
}

fn main() {
    let target = [0.822, 0.009, 0.1418];
    let base = DriveParams::default();
    let mut v = [base.la, base.jl, base.rm + base.rl];
    for it in 0..8 {
        let f = identify(&with(&base, &v));
        let r: Vec<f64> = (0..3).map(|i| f[i] / target[i] - 1.0).collect();
        println!(
            "iter {it}: La = {:.6e} H, JL = {:.6e} kg m^2, Rm+RL = {:.6e} N m s/rad -> k = {:.5}, Td = {:.6}, T = {:.6} (rel. err {:+.2e} {:+.2e} {:+.2e})",
            v[0], v[1], v[2], f[0], f[1], f[2], r[0], r[1], r[2]
        );
        if r.iter().all(|e| e.abs() < 1e-4) {
            break;
        }
        // Finite-difference Jacobian of the relative errors.
        let mut jac = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut vp = v;
            vp[j] *= 1.001;
            let fp = identify(&with(&base, &vp));
            for i in 0..3 {
                jac[i][j] = (fp[i] / target[i] - 1.0 - r[i]) / (0.001 * v[j]);
            }
        }
        let m = nalgebra::Matrix3::from_fn(|i, j| jac[i][j]);
        let rhs = nalgebra::Vector3::new(-r[0], -r[1], -r[2]);
        let dv = m.lu().solve(&rhs).expect("non-singular Jacobian");
        for j in 0..3 {
            v[j] += dv[j];
        }
    }
    let p = with(&base, &v);
    println!("{p:#?}");
}
