//! The paper's closed loop (nominal plant, PRRL 2-SMC, 10 kHz, 0.5 s) run
//! `REPS` times (first argument, default 200) through `motor_plant`, for
//! profiling (`valgrind --tool=callgrind`) and quick per-step figures.
//! The last line is JSON (best of `REPS`, ns per simulated step), read by
//! `benches/compare.py` as the native reference for the Python API:
//!
//! * `into_concrete`: `simulate_into` (reused buffers), concrete `Prrl2Smc`;
//! * `fresh_concrete`: `simulate` (fresh buffers), concrete `Prrl2Smc`;
//! * `fresh_any`: `simulate_any_into` into a fresh `Run` with the
//!   `AnyController` that the Python package builds (what `smc.simulate`
//!   runs, minus the conversion);
//! * `into_any`: `simulate_any_into` with the `AnyController` into a
//!   reused `Run` (what every worker of `smc.montecarlo` runs per run,
//!   minus the metrics);
//! * `into_lean`, `into_lean_alpha_0_7`: `simulate_into` recording the
//!   true speed and the command only (what `smc.simulate(...,
//!   record=...)` runs), at the designed `alpha = 1/2` (concrete
//!   controller) and at `alpha = 0.7` (`AnyController` through
//!   `simulate_any_into`, the general power).
//!
//! `cargo run --release -p smc-benches --example sim_loop -- 200`

use std::time::Instant;

use motor_plant::{ControllerSetup, Record, Run, Scenario};

fn best_of(reps: usize, mut f: impl FnMut() -> usize) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let start = Instant::now();
        let n = f();
        best = best.min(start.elapsed().as_secs_f64() / n as f64);
    }
    best * 1e9
}

/// The closed loop as the numba peer of `benches/fast_peers.py` writes it:
/// the same law and RK4 in the same arithmetic order, no contract (no
/// input checks, fault handling, status or breakdown), recording only the
/// true speed and the command. Its time is what this arithmetic costs on
/// this machine, whoever compiles it: the per-sample chain (command ->
/// RK4 -> speed -> `s'` -> `tanh` -> command) is serial. With `MAP` the
/// plant's substep is our RK4 map (`motor_plant::plant::Rk4Map`) instead
/// of numba's four stages and the `tanh` is ours (`smc_core::math`)
/// instead of the platform's: then it computes our trajectory bit for bit.
/// `alpha` is the power rate's exponent (the designed 1/2, or 0.7 for the
/// general power). Returns the final speed, rpm, and fills `y` and `u`.
/// It clears the upper register state first (`motor_plant::cpu`), as
/// `simulate` does before each block of samples, so that both loops are
/// timed under the same conditions.
fn minimal_loop<const MAP: bool>(y_rec: &mut [f64], u_rec: &mut [f64], alpha: f64) -> f64 {
    motor_plant::cpu::clear_upper_state();
    let d = smc_core::Design::<f64>::paper();
    let m = smc_core::NominalModel::<f64>::paper();
    let (kp, ki, kd, beta) = (d.spec.kp, d.spec.ki, d.spec.kd, d.beta);
    let (lambda1, ks, k) = (d.lambda1, d.ks, d.k);
    let inv_omega = 1.0 / d.omega;
    let (an, bn, cn) = (m.an, m.bn, m.cn);
    let inv_kd_cn = 1.0 / (kd * cn);
    let dt = d.spec.dt;
    let u_max = d.spec.u_max;
    let em1 = (-beta * dt).exp_m1();
    let (decay, gain) = (1.0 + em1, -em1 / beta);
    let rpm = smc_core::RPM_PER_UNIT;
    let map = motor_plant::plant::Rk4Map::new(an, bn, cn, dt);
    let r = 1.0;
    let (mut x0, mut x1, mut z, mut s) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut started = false;
    let sign = |v: f64| {
        if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        }
    };
    for (yk, uk) in y_rec.iter_mut().zip(u_rec.iter_mut()) {
        let y = x0 * rpm;
        let y_dot = x1 * rpm;
        let ym = y / rpm;
        let ydm = y_dot / rpm;
        let e = r - ym;
        let e_dot = 0.0 - ydm;
        if !started {
            z = 0.0;
            s = (kp * e + ki * z + kd * e_dot) / beta;
            started = true;
        }
        let sigma = kp * e + ki * z + kd * e_dot;
        let s_dot = sigma - beta * s;
        let model_terms = 0.0 + an * ydm + bn * ym;
        // the designed alpha = 1/2 by the square root, as ours and numba's
        let power = if alpha == 0.5 {
            s.abs().sqrt()
        } else {
            s.abs().powf(alpha)
        };
        let term = beta * (k * (sign(s) * power));
        let numerator = ki * e + kp * e_dot + kd * model_terms + term;
        let u_eq = numerator * inv_kd_cn;
        // numba's tanh is the platform's; ours (`smc_core::math`) is a
        // polynomial below 0.5, where the loop spends nearly all its steps
        let x = s_dot * inv_omega;
        let u_sw = lambda1 * s
            + ks * if MAP {
                smc_core::math::tanh_f64(x)
            } else {
                x.tanh()
            };
        let u_raw = u_eq + u_sw;
        let u = u_raw.max(-u_max).min(u_max);
        let (hold_up, hold_down) = (u_raw > u_max, u_raw < -u_max);
        let s_new = decay * s + gain * sigma;
        let z_new = z + dt * e;
        if !((hold_up && s_new > s) || (hold_down && s_new < s)) {
            s = s_new;
        }
        if !((hold_up && z_new > z) || (hold_down && z_new < z)) {
            z = z_new;
        }
        // RK4 of y'' = -an y' - bn y + cn u over one sample
        if MAP {
            [x0, x1] = map.apply([x0, x1], u, [0.0; 3]);
        } else {
            let f = |p0: f64, p1: f64| (p1, -an * p1 - bn * p0 + cn * u + 0.0);
            let half = 0.5 * dt;
            let (k10, k11) = f(x0, x1);
            let (k20, k21) = f(x0 + k10 * half, x1 + k11 * half);
            let (k30, k31) = f(x0 + k20 * half, x1 + k21 * half);
            let (k40, k41) = f(x0 + k30 * dt, x1 + k31 * dt);
            let w = dt / 6.0;
            x0 += (k10 + (k20 + k30) * 2.0 + k40) * w;
            x1 += (k11 + (k21 + k31) * 2.0 + k41) * w;
        }
        *yk = y;
        *uk = u;
    }
    x0 * rpm
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let sc = Scenario::default();
    let mut prrl = smc_benches::prrl::<f64>();
    let mut any = ControllerSetup::default()
        .build()
        .expect("the default controller builds");
    let mut run = Run::default();
    let into_concrete = best_of(reps, || {
        motor_plant::simulate_into(&sc, &mut prrl, &mut run).expect("runs");
        run.len()
    });
    let fresh_concrete = best_of(reps, || {
        motor_plant::simulate(&sc, &mut prrl).expect("runs").len()
    });
    let fresh_any = best_of(reps, || {
        let mut fresh = Run::default();
        motor_plant::simulate_any_into(&sc, &mut any, &mut fresh).expect("runs");
        fresh.len()
    });
    let into_any = best_of(reps, || {
        motor_plant::simulate_any_into(&sc, &mut any, &mut run).expect("runs");
        run.len()
    });
    let mut lean = Run::recording(Record::from_names(["y_true", "u"]).expect("known names"));
    let into_lean = best_of(reps, || {
        motor_plant::simulate_into(&sc, &mut prrl, &mut lean).expect("runs");
        lean.len()
    });
    // alpha = 0.7: the general power (`powf`) in every step
    let mut spec07 = motor_plant::ControllerSpec::prrl();
    if let motor_plant::ControllerSpec::Prrl { alpha, .. } = &mut spec07 {
        *alpha = 0.7;
    }
    let mut any07 = ControllerSetup::new(spec07)
        .build()
        .expect("the alpha = 0.7 controller builds");
    let mut lean07 = Run::recording(Record::from_names(["y_true", "u"]).expect("known names"));
    let into_lean_07 = best_of(reps, || {
        motor_plant::simulate_any_into(&sc, &mut any07, &mut lean07).expect("runs");
        lean07.len()
    });
    let n = sc.samples();
    let (mut y_min, mut u_min) = (vec![0.0; n], vec![0.0; n]);
    let minimal = best_of(reps, || {
        std::hint::black_box(minimal_loop::<false>(&mut y_min, &mut u_min, 0.5));
        n
    });
    // numba's stages: our trajectory to rounding (else the comparison is void)
    let worst = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let stages_dy = worst(&y_min, &lean.y_true);
    let (mut y_map, mut u_map) = (vec![0.0; n], vec![0.0; n]);
    let minimal_map = best_of(reps, || {
        std::hint::black_box(minimal_loop::<true>(&mut y_map, &mut u_map, 0.5));
        n
    });
    // alpha = 0.7 (`powf`): both bare loops
    let (mut y07, mut u07) = (vec![0.0; n], vec![0.0; n]);
    let minimal_07 = best_of(reps, || {
        std::hint::black_box(minimal_loop::<false>(&mut y07, &mut u07, 0.7));
        n
    });
    let minimal_map_07 = best_of(reps, || {
        std::hint::black_box(minimal_loop::<true>(&mut y07, &mut u07, 0.7));
        n
    });
    let same_07 = y07 == lean07.y_true && u07 == lean07.u;
    // our map: our trajectory bit for bit
    let same = y_map == lean.y_true && u_map == lean.u;
    println!(
        "ns/step, best of {reps}: simulate_into {into_concrete:.1}, simulate {fresh_concrete:.1}, \
         simulate with AnyController {fresh_any:.1}, simulate_into with AnyController {into_any:.1}, \
         simulate_into recording y and u {into_lean:.1}, the same at alpha = 0.7 \
         (AnyController) {into_lean_07:.1}; the bare loop (numba's arithmetic, \
         no contract) {minimal:.1}, within {stages_dy:.1e} rpm of ours; the bare loop with our \
         RK4 map and tanh {minimal_map:.1}, bit for bit our trajectory: {same}; at \
         alpha = 0.7 the bare loop {minimal_07:.1}, with our map and tanh {minimal_map_07:.1} \
         (bit for bit ours: {same_07})"
    );
    println!(
        "{{\"reps\": {reps}, \"into_concrete\": {into_concrete:.3}, \
         \"fresh_concrete\": {fresh_concrete:.3}, \"fresh_any\": {fresh_any:.3}, \
         \"into_any\": {into_any:.3}, \"into_lean\": {into_lean:.3}, \"into_lean_alpha_0_7\": {into_lean_07:.3}, \
         \"bare_loop\": {minimal:.3}, \"bare_loop_dy\": {stages_dy:e}, \
         \"bare_loop_map\": {minimal_map:.3}, \"bare_loop_map_same_bits\": {same}, \
         \"bare_loop_alpha_0_7\": {minimal_07:.3}, \"bare_loop_map_alpha_0_7\": {minimal_map_07:.3}, \
         \"bare_loop_map_alpha_0_7_same_bits\": {same_07}}}"
    );
}
