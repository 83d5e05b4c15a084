//! The loop of one group of [`LANES`] runs: structure of arrays, one
//! branch-free loop over the lanes per stage of a sample (see the module
//! docs of [`super`]).

use super::{BatchSetup, Coefficients, LANES, LaneOutcome, Switch, Term, math};
use smc_core::RPM_PER_UNIT;

type L = [f64; LANES];
type M = [bool; LANES];

const ZERO: L = [0.0; LANES];

/// `sign(x)` with `sign(0) = 0`, as `smc_core::real::sign`.
#[inline(always)]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The state of a group: plant, controller and metric accumulators, one
/// entry per lane.
struct Group {
    // plant coefficients and state (krpm, krpm/s)
    a: L,
    b: L,
    c: L,
    x0: L,
    x1: L,
    // surface filter state
    z: L,
    s: L,
    // the voltage applied this sample
    ua: L,
    // lane flags: diverged, needs the scalar path
    diverged: M,
    rare: M,
    // metrics: initial speed, rise crossings, settling exit, extremes
    y_init: L,
    l10: L,
    l90: L,
    tol: L,
    t10: L,
    t90: L,
    y_prev: L,
    dev_prev: L,
    exit_t0: L,
    exit_t1: L,
    exit_d0: L,
    exit_d1: L,
    has_exit: M,
    y_max: L,
    y_min: L,
    // sums, in the scalar order
    sse: L,
    iae: L,
    ise: L,
    itae: L,
    tv: L,
    energy: L,
    f_iae: L,
    f_ise: L,
    f_itae: L,
    u_prev: L,
    ua_prev: L,
    reach_t: L,
    max_u: L,
    s_last: L,
}

impl Group {
    fn new(plants: &[Coefficients]) -> Self {
        let pad = plants.first().copied().unwrap_or((1.0, 1.0, 1.0));
        let mut g = Group {
            a: ZERO,
            b: ZERO,
            c: ZERO,
            x0: ZERO,
            x1: ZERO,
            z: ZERO,
            s: ZERO,
            ua: ZERO,
            diverged: [false; LANES],
            rare: [false; LANES],
            y_init: ZERO,
            l10: ZERO,
            l90: ZERO,
            tol: ZERO,
            t10: [f64::NAN; LANES],
            t90: [f64::NAN; LANES],
            y_prev: ZERO,
            dev_prev: ZERO,
            exit_t0: ZERO,
            exit_t1: ZERO,
            exit_d0: ZERO,
            exit_d1: ZERO,
            has_exit: [false; LANES],
            y_max: [f64::NEG_INFINITY; LANES],
            y_min: [f64::INFINITY; LANES],
            sse: ZERO,
            iae: [-0.0; LANES],
            ise: [-0.0; LANES],
            itae: [-0.0; LANES],
            tv: [-0.0; LANES],
            energy: [-0.0; LANES],
            f_iae: ZERO,
            f_ise: ZERO,
            f_itae: ZERO,
            u_prev: ZERO,
            ua_prev: ZERO,
            reach_t: ZERO,
            max_u: ZERO,
            s_last: ZERO,
        };
        for l in 0..LANES {
            let (a, b, c) = plants.get(l).copied().unwrap_or(pad);
            g.a[l] = a;
            g.b[l] = b;
            g.c[l] = c;
        }
        g
    }
}

/// One group: `plants.len() <= LANES` runs into `out`.
#[inline(always)]
pub(super) fn run_group(b: &BatchSetup, plants: &[Coefficients], out: &mut [LaneOutcome]) {
    // one monomorphised loop per term and switching function, so that the
    // lane loops carry no dispatch
    match (b.term, b.switch) {
        (Term::PowerRate { half: true, k, .. }, sw) => {
            with_switch(b, plants, out, sw, move |s| k * (sign(s) * s.abs().sqrt()))
        }
        (Term::PowerRate { k, alpha, .. }, sw) => with_switch(b, plants, out, sw, move |s| {
            k * (sign(s) * math::pow_pos(s.abs(), alpha))
        }),
        (Term::Measured, sw) => with_measured(b, plants, out, sw),
    }
}

/// The power-rate term `beta rate(s)`, with switching function `sw`.
#[inline(always)]
fn with_switch(
    b: &BatchSetup,
    plants: &[Coefficients],
    out: &mut [LaneOutcome],
    sw: Switch,
    rate: impl Fn(f64) -> f64 + Copy,
) {
    let beta = b.beta;
    let term = move |s: f64, _sd: f64| beta * rate(s);
    dispatch_switch(b, plants, out, sw, term);
}

/// Eker's term `-beta s'`.
#[inline(always)]
fn with_measured(b: &BatchSetup, plants: &[Coefficients], out: &mut [LaneOutcome], sw: Switch) {
    let beta = b.beta;
    dispatch_switch(b, plants, out, sw, move |_s: f64, sd: f64| -beta * sd);
}

#[inline(always)]
fn dispatch_switch(
    b: &BatchSetup,
    plants: &[Coefficients],
    out: &mut [LaneOutcome],
    sw: Switch,
    term: impl Fn(f64, f64) -> f64 + Copy,
) {
    match sw {
        Switch::Tanh { inv_omega } => {
            group_loop(b, plants, out, term, move |x| math::tanh(x * inv_omega))
        }
        Switch::Sign => group_loop(b, plants, out, term, sign),
        Switch::Saturation { inv_phi } => group_loop(b, plants, out, term, move |x| {
            let v = x * inv_phi;
            // clamp_sym of smc-core: NaN stays NaN
            v.clamp(-1.0, 1.0)
        }),
        Switch::Smooth { delta } => group_loop(b, plants, out, term, move |x| {
            let r = x / (x.abs() + delta);
            if r.is_nan() && !x.is_nan() {
                x.signum()
            } else {
                r
            }
        }),
    }
}

/// The closed loop of one group, in the order of events of
/// [`crate::sim`]: output, controller step, command clamped, recorded
/// (here: the metrics updated), plant integrated.
#[inline(always)]
fn group_loop(
    b: &BatchSetup,
    plants: &[Coefficients],
    out: &mut [LaneOutcome],
    term: impl Fn(f64, f64) -> f64 + Copy,
    sw: impl Fn(f64) -> f64 + Copy,
) {
    let mut g = Group::new(plants);
    let n = b.n;
    let dt = b.dt;
    let h = dt / f64::from(b.substeps);
    let half = 0.5 * h;
    let h6 = h / 6.0;
    let (kp, ki, kd, beta) = (b.kp, b.ki, b.kd, b.beta);
    let (decay, gain, c_dt) = (b.decay, b.gain, b.c_dt);
    let (lambda1, ks, an, bn, inv) = (b.lambda1, b.ks, b.an, b.bn_used, b.inv_kd_cn);
    let (u_max, limit, bumpless) = (b.u_max, b.limit, b.bumpless);
    let t_last = n.saturating_sub(1) as f64 * dt;
    let r_fin = b.reference.eval(t_last).r;
    let duration = t_last - 0.0 * dt;
    let window = b
        .opts
        .window
        .unwrap_or(0.1 * duration)
        .max(f64::MIN_POSITIVE);
    let t_from = t_last - window;
    let (band, eps) = (b.opts.band, b.opts.reaching_eps);
    let mut sse_count = 0usize;
    let mut t_prev = 0.0;
    for k in 0..n {
        let t = k as f64 * dt;
        let t_next = (k + 1) as f64 * dt;
        let rs = b.reference.eval(t);
        let (rm, rdm, rddm) = (
            rs.r / RPM_PER_UNIT,
            rs.r_dot / RPM_PER_UNIT,
            rs.r_ddot / RPM_PER_UNIT,
        );
        let first = k == 0;
        let in_window = t >= t_from;
        if in_window {
            sse_count += 1;
        }
        let dts = t - t_prev;
        for l in 0..LANES {
            let y = g.x0[l] * RPM_PER_UNIT;
            let yd = g.x1[l] * RPM_PER_UNIT;
            let live0 = !g.diverged[l] & !g.rare[l];
            let fin = y.is_finite() & yd.is_finite();
            g.diverged[l] |= live0 & !fin;
            let live = live0 & fin;
            // the controller step (smc-core's SecondOrderSmc)
            let my = y / RPM_PER_UNIT;
            let myd = yd / RPM_PER_UNIT;
            let e = rm - my;
            let ed = rdm - myd;
            let inputs_ok = e.is_finite() & ed.is_finite() & rddm.is_finite();
            let s_start = if bumpless {
                (kp * e + ki * 0.0 + kd * ed) / beta
            } else {
                0.0
            };
            let z0 = if first { 0.0 } else { g.z[l] };
            let s0 = if first { s_start } else { g.s[l] };
            let sigma = kp * e + ki * z0 + kd * ed;
            let sd = sigma - beta * s0;
            let model_terms = rddm + an * myd + bn * my;
            let numerator = ki * e + kp * ed + kd * model_terms + term(s0, sd);
            let u_eq = numerator * inv;
            let u_sw = lambda1 * s0 + ks * sw(sd);
            let u_raw = u_eq + u_sw;
            let u = if u_raw.is_nan() {
                u_raw
            } else {
                u_raw.max(-u_max).min(u_max)
            };
            let hold_up = u_raw > u_max;
            let hold_down = u_raw < -u_max;
            let s_new = decay * s0 + gain * sigma;
            let s_adm = if (hold_up & (s_new > s0)) | (hold_down & (s_new < s0)) {
                s0
            } else {
                s_new
            };
            let z_new = z0 + c_dt * e;
            let z_adm = if (hold_up & (z_new > z0)) | (hold_down & (z_new < z0)) {
                z0
            } else {
                z_new
            };
            // the simulator: the command clamped to the actuator limit
            let ua = if u < -limit { -limit } else { u };
            let ua = if ua > limit { limit } else { ua };
            let e_rpm = rs.r - y;
            let ok = inputs_ok
                & !sd.is_nan()
                & !u_raw.is_nan()
                & s_adm.is_finite()
                & z_adm.is_finite()
                & e_rpm.is_finite();
            g.rare[l] |= live & !ok;
            let live = live & ok;
            g.z[l] = if live { z_adm } else { g.z[l] };
            g.s[l] = if live { s_adm } else { g.s[l] };
            g.ua[l] = if live { ua } else { 0.0 };

            // the metrics, as StepMetrics::compute on the recorded signals
            let y_init = if first { y } else { g.y_init[l] };
            let dy = r_fin - y_init;
            let up = dy > 0.0;
            let l10 = if first { y_init + 0.1 * dy } else { g.l10[l] };
            let l90 = if first { y_init + 0.9 * dy } else { g.l90[l] };
            let tol = if first {
                band * (r_fin - y_init).abs()
            } else {
                g.tol[l]
            };
            let yp = g.y_prev[l];
            let a_int = |level: f64| {
                let a = if y != yp {
                    (level - yp) / (y - yp)
                } else {
                    1.0
                };
                t_prev + a * (t - t_prev)
            };
            let r10 = if up { y >= l10 } else { y <= l10 };
            let r90 = if up { y >= l90 } else { y <= l90 };
            let c10 = if first { t } else { a_int(l10) };
            let c90 = if first { t } else { a_int(l90) };
            let t10 = g.t10[l];
            let t90 = g.t90[l];
            let t10 = if t10.is_nan() & r10 { c10 } else { t10 };
            let t90 = if t90.is_nan() & r90 { c90 } else { t90 };
            let dev = (y - r_fin).abs();
            let exit = !first & (dev <= tol) & (g.dev_prev[l] > tol);
            let f_iae = e_rpm.abs();
            let f_ise = e_rpm * e_rpm;
            let f_itae = (t - 0.0 * dt) * e_rpm.abs();
            let trap = |f0: f64, f1: f64| 0.5 * (f0 + f1) * dts;
            let sums_on = live & !first;
            if live {
                g.y_init[l] = y_init;
                g.l10[l] = l10;
                g.l90[l] = l90;
                g.tol[l] = tol;
                g.t10[l] = t10;
                g.t90[l] = t90;
            }
            if live & exit {
                g.exit_t0[l] = t_prev;
                g.exit_t1[l] = t;
                g.exit_d0[l] = g.dev_prev[l];
                g.exit_d1[l] = dev;
                g.has_exit[l] = true;
            }
            if live {
                g.dev_prev[l] = dev;
                g.y_prev[l] = y;
                g.y_max[l] = g.y_max[l].max(y);
                g.y_min[l] = g.y_min[l].min(y);
                if in_window {
                    g.sse[l] += rs.r - y;
                }
            }
            if sums_on {
                g.iae[l] += trap(g.f_iae[l], f_iae);
                g.ise[l] += trap(g.f_ise[l], f_ise);
                g.itae[l] += trap(g.f_itae[l], f_itae);
                g.tv[l] += (u - g.u_prev[l]).abs();
                g.energy[l] += g.ua_prev[l] * g.ua_prev[l] * dts;
            }
            if live {
                g.f_iae[l] = f_iae;
                g.f_ise[l] = f_ise;
                g.f_itae[l] = f_itae;
                g.u_prev[l] = u;
                g.ua_prev[l] = ua;
                if s0.abs() > eps {
                    g.reach_t[l] = t_next;
                }
                g.max_u[l] = g.max_u[l].max(u.abs());
                g.s_last[l] = s0;
            }
        }
        // the plant: `substeps` RK4 steps with the command held
        for _ in 0..b.substeps {
            for l in 0..LANES {
                let (a, bb, c, u) = (g.a[l], g.b[l], g.c[l], g.ua[l]);
                let f = |x0: f64, x1: f64| (x1, -a * x1 - bb * x0 + c * u + 0.0);
                let (x0, x1) = (g.x0[l], g.x1[l]);
                let (k1a, k1b) = f(x0, x1);
                let (k2a, k2b) = f(x0 + k1a * half, x1 + k1b * half);
                let (k3a, k3b) = f(x0 + k2a * half, x1 + k2b * half);
                let (k4a, k4b) = f(x0 + k3a * h, x1 + k3b * h);
                g.x0[l] = x0 + (k1a + (k2a + k3a) * 2.0 + k4a) * h6;
                g.x1[l] = x1 + (k1b + (k2b + k3b) * 2.0 + k4b) * h6;
            }
        }
        t_prev = t;
        if k % 256 == 255 && (0..LANES).all(|l| g.diverged[l] | g.rare[l]) {
            break;
        }
    }
    let count = sse_count as f64;
    for (l, o) in out.iter_mut().enumerate().take(LANES) {
        *o = if g.rare[l] {
            LaneOutcome::NeedsScalar
        } else if g.diverged[l] {
            LaneOutcome::Done {
                metrics: [f64::NAN; 12],
                diverged: true,
            }
        } else {
            LaneOutcome::Done {
                metrics: finish(&g, l, n, r_fin, count, eps),
                diverged: false,
            }
        };
    }
}

/// The metrics of lane `l` at the end of a run of `n` samples, as
/// `StepMetrics::compute` and the Monte Carlo's row give them.
fn finish(g: &Group, l: usize, n: usize, y1: f64, count: f64, eps: f64) -> [f64; 12] {
    let nan = f64::NAN;
    if n < 2 {
        return [nan; 12];
    }
    let y0 = g.y_init[l];
    let dy = y1 - y0;
    let rise = if dy == 0.0 { nan } else { g.t90[l] - g.t10[l] };
    let settle = if dy.abs() == 0.0 || g.dev_prev[l] > g.tol[l] {
        nan
    } else if !g.has_exit[l] {
        0.0
    } else {
        let (d0, d1, tol) = (g.exit_d0[l], g.exit_d1[l], g.tol[l]);
        let a = if d0 != d1 {
            (d0 - tol) / (d0 - d1)
        } else {
            1.0
        };
        let (ti, tj) = (g.exit_t0[l], g.exit_t1[l]);
        ti + a * (tj - ti) - 0.0
    };
    let overshoot = if dy == 0.0 {
        nan
    } else {
        let peak = if dy > 0.0 { g.y_max[l] } else { g.y_min[l] };
        (100.0 * (peak - y1) / dy).max(0.0)
    };
    let reach = if g.s_last[l].abs() > eps {
        nan
    } else {
        g.reach_t[l] - 0.0
    };
    [
        rise,
        settle,
        overshoot,
        g.sse[l] / count,
        g.iae[l],
        g.ise[l],
        g.itae[l],
        g.tv[l],
        g.energy[l],
        reach,
        g.max_u[l],
        g.y_prev[l],
    ]
}
