//! The loop of one group of [`LANES`] runs: structure of arrays of
//! [`V`] (eight lanes each), every stage of a sample straight-line vector
//! code whose only branches are on whole vectors (a shorter path that every
//! lane of the vector may take, such as the `tanh` polynomial, giving each
//! lane the bits it would get alone; see the module docs of [`super`]).

use super::lane::{Lane, Mk, V, W};
use super::{BatchSetup, Coefficients, LANES, LaneOutcome, Switch, Term, math};
use crate::plant::Rk4Map;
use smc_core::RPM_PER_UNIT;
use smc_core::formula::LANE_REGISTERS;
use smc_core::reaching::implicit::NEWTON_STEPS;

/// Vectors per group.
const C: usize = LANES / W;

/// `1 / RPM_PER_UNIT`, correctly rounded (for [`math::div_by`]).
const INV_RPM: f64 = 1.0 / RPM_PER_UNIT;

type L = [V; C];
type M = [Mk; C];

#[inline(always)]
fn c(x: f64) -> V {
    V::splat(x)
}

const fn splat(x: f64) -> L {
    [V([x; W]); C]
}

const FALSE: M = [Mk([0; W]); C];

/// `sign(x)` with `sign(0) = 0` (NaN: 0), as `smc_core::real::sign`; the
/// vector interpreter of formulas uses it too.
#[inline(always)]
pub(super) fn sign(x: V) -> V {
    V::select(
        x.gt(c(0.0)),
        c(1.0),
        V::select(x.lt(c(0.0)), c(-1.0), c(0.0)),
    )
}

/// The state of a group: plant, controller and metric accumulators, one
/// entry per lane.
struct Group {
    // the plant's RK4 substep as its map (`Rk4Map`: P by rows, Q) and
    // its state (krpm, krpm/s)
    p00: L,
    p01: L,
    p10: L,
    p11: L,
    q0: L,
    q1: L,
    x0: L,
    x1: L,
    // surface filter state
    z: L,
    s: L,
    // the equivalent-control term's part in `s` (`TermFn::of_s`) of the
    // next sample
    of_s: L,
    // the check of every lane (see the probe in `group_loop`): zero
    // while the lane's run has stayed on the common path of the scalar
    // step, NaN from the sample on where it may have left it
    probe: L,
    // metrics: initial speed, rise crossings, settling exit, extremes
    y_init: L,
    l10: L,
    l90: L,
    tol: L,
    t10: L,
    t90: L,
    // per vector: some lane has not crossed both levels yet (while false,
    // the crossings are not computed: they cannot change)
    crossing: [bool; C],
    // the direction of the step (`dy > 0`), from the first sample
    up: M,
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
    // the chattering of the steady window: its first command (the shift
    // of the sums), the sums of u - u_0 and (u - u_0)^2, and the total
    // variation over the window, and the previous sample's command
    w_u0: L,
    w_last: L,
    w_s1: L,
    w_s2: L,
    w_tv: L,
}

impl Group {
    fn new(plants: &[Coefficients], h: f64) -> Self {
        let pad = plants.first().copied().unwrap_or((1.0, 1.0, 1.0));
        let z = splat(0.0);
        let mut g = Group {
            p00: z,
            p01: z,
            p10: z,
            p11: z,
            q0: z,
            q1: z,
            x0: z,
            x1: z,
            z,
            s: z,
            of_s: z,
            probe: z,
            y_init: z,
            l10: z,
            l90: z,
            tol: z,
            t10: splat(f64::NAN),
            t90: splat(f64::NAN),
            crossing: [true; C],
            up: FALSE,
            y_prev: z,
            dev_prev: z,
            exit_t0: z,
            exit_t1: z,
            exit_d0: z,
            exit_d1: z,
            has_exit: FALSE,
            y_max: splat(f64::NEG_INFINITY),
            y_min: splat(f64::INFINITY),
            sse: z,
            iae: splat(-0.0),
            ise: splat(-0.0),
            itae: splat(-0.0),
            tv: splat(-0.0),
            energy: splat(-0.0),
            f_iae: z,
            f_ise: z,
            f_itae: z,
            u_prev: z,
            ua_prev: z,
            reach_t: z,
            max_u: z,
            s_last: z,
            w_u0: z,
            w_last: z,
            w_s1: z,
            w_s2: z,
            w_tv: splat(-0.0),
        };
        for l in 0..LANES {
            let (a, b, cc) = plants.get(l).copied().unwrap_or(pad);
            // the simulator's map of the same plant, so the same bits
            let m = Rk4Map::new(a, b, cc, h);
            let (j, i) = (l / W, l % W);
            g.p00[j].0[i] = m.p[0][0];
            g.p01[j].0[i] = m.p[0][1];
            g.p10[j].0[i] = m.p[1][0];
            g.p11[j].0[i] = m.p[1][1];
            g.q0[j].0[i] = m.q[0];
            g.q1[j].0[i] = m.q[1];
        }
        g
    }
}

impl Group {
    /// One RK4 substep of vector `j` from `(x0, x1)` with the command `ua`
    /// held, as `Rk4Map::apply` without a disturbance.
    #[inline(always)]
    fn substep(&self, j: usize, x0: V, x1: V, ua: V) -> (V, V) {
        (
            (self.p00[j] * x0 + self.p01[j] * x1) + self.q0[j] * ua,
            (self.p10[j] * x0 + self.p11[j] * x1) + self.q1[j] * ua,
        )
    }
}

/// The equivalent-control term `term(s, s')` of a 2-SMC (structs with
/// inlined methods rather than closures, which the compiler may keep out
/// of line and so out of the SIMD context), in two parts: [`of_s`] of the
/// state `s` alone (the whole of a reaching law's term), which
/// `group_loop` computes for the next sample once every vector of the
/// group has made its `s`, and [`with_sd`], which adds what needs the
/// sample's `s'` (Eker's term).
///
/// [`of_s`]: TermFn::of_s
/// [`with_sd`]: TermFn::with_sd
trait TermFn: Copy {
    /// The part of the term that depends on `s` only.
    fn of_s(&mut self, s: V) -> V;
    /// The term, from [`of_s`](TermFn::of_s)'s value and `s'`.
    #[inline(always)]
    fn with_sd(&self, of_s: V, _sd: V) -> V {
        of_s
    }
    /// [`of_s`](TermFn::of_s) of each vector of a group's `s`.
    #[inline(always)]
    fn of_s_group(&mut self, s: &L, out: &mut L) {
        of_s_each(self, s, out);
    }
    /// The term of `(s, s')` at once.
    #[cfg(test)]
    fn term(&mut self, s: V, sd: V) -> V {
        let a = self.of_s(s);
        self.with_sd(a, sd)
    }
}

/// A switching function `w(s')`.
trait SwitchFn: Copy {
    fn eval(&self, x: V) -> V;
}

/// `beta k sqrt(|s|) sign(s)`.
#[derive(Clone, Copy)]
struct SqrtTerm {
    beta: f64,
    k: f64,
}

impl TermFn for SqrtTerm {
    #[inline(always)]
    fn of_s(&mut self, s: V) -> V {
        c(self.beta) * (c(self.k) * (sign(s) * s.abs().sqrt()))
    }
}

/// `beta k |s|^alpha sign(s)`.
#[derive(Clone, Copy)]
struct PowTerm {
    beta: f64,
    k: f64,
    alpha: f64,
}

impl TermFn for PowTerm {
    #[inline(always)]
    fn of_s(&mut self, s: V) -> V {
        c(self.beta) * (c(self.k) * (sign(s) * math::pow_pos(s.abs(), c(self.alpha))))
    }
}

/// `beta k q sign(s)`, the power rate law's implicit step at `alpha =
/// 1/2` (`smc_core::reaching::implicit`, `half_root`): `q = 2 |s| / (hk +
/// sqrt(hk^2 + 4 |s|))`, or `min(sqrt|s|, |s| / hk)` where the square root
/// overflows (`|s|` or `hk` beyond about 1e154), in the scalar step's
/// operations and order, the branch a selection per lane.
#[derive(Clone, Copy)]
struct ImplicitSqrtTerm {
    beta: f64,
    k: f64,
    hk: f64,
}

impl TermFn for ImplicitSqrtTerm {
    #[inline(always)]
    fn of_s(&mut self, s: V) -> V {
        let a = s.abs();
        let hk = c(self.hk);
        let root = (hk * hk + c(4.0) * a).sqrt();
        let closed = c(2.0) * a / (hk + root);
        // the overflow fallback is computed only where some lane needs it;
        // `root < inf` is `root.is_finite()` for a root that is not
        // negative (a NaN takes the fallback, NaN too), a second test so
        // that the branch's mask is not kept packed for the selection
        // (see `math::div_by`)
        let q = if root.is_finite().all() {
            closed
        } else {
            V::select(root.lt(c(f64::INFINITY)), closed, a.sqrt().min(a / hk))
        };
        c(self.beta) * (c(self.k) * (sign(s) * q))
    }
}

/// `beta k q sign(s)`, the power rate law's implicit step at any `alpha`
/// (`smc_core::reaching::implicit`, `power_root`): `q` the root of
/// `q^p + hk q = |s|` (`p = 1 / alpha`, `pm1 = p - 1`) by
/// [`NEWTON_STEPS`] Newton iterations from `min(|s|^alpha, |s| / hk)`, an
/// iterate taken only where it decreases to a value `>= 0`, 0 at `s = 0`;
/// the scalar step's operations and order, with its `powf` replaced by
/// [`math::pow_pos`] (so the same root to rounding, not bit for bit).
#[derive(Clone, Copy)]
struct ImplicitPowTerm {
    beta: f64,
    k: f64,
    hk: f64,
    alpha: f64,
    p: f64,
    pm1: f64,
}

impl ImplicitPowTerm {
    /// `p = 1 / alpha` and `pm1 = p - 1` as the scalar step forms them.
    #[inline(always)]
    fn new(beta: f64, k: f64, hk: f64, alpha: f64) -> Self {
        let p = 1.0 / alpha;
        Self {
            beta,
            k,
            hk,
            alpha,
            p,
            pm1: p - 1.0,
        }
    }
}

impl TermFn for ImplicitPowTerm {
    #[inline(always)]
    fn of_s(&mut self, s: V) -> V {
        let a = s.abs();
        let (hk, p, pm1) = (c(self.hk), c(self.p), c(self.pm1));
        let mut q = math::pow_pos(a, c(self.alpha)).min(a / hk);
        for _ in 0..NEWTON_STEPS {
            let qp = math::pow_pos(q, pm1);
            let f = q * qp + hk * q - a;
            let next = q - f / (p * qp + hk);
            q = V::select(next.lt(q) & next.ge(c(0.0)), next, q);
        }
        let q = V::select(a.eq(c(0.0)), c(0.0), q);
        c(self.beta) * (c(self.k) * (sign(s) * q))
    }
}

/// Eker's `-beta s'`.
#[derive(Clone, Copy)]
struct MeasuredTerm {
    beta: f64,
}

impl TermFn for MeasuredTerm {
    #[inline(always)]
    fn of_s(&mut self, _s: V) -> V {
        c(0.0)
    }

    #[inline(always)]
    fn with_sd(&self, _of_s: V, sd: V) -> V {
        c(-self.beta) * sd
    }
}

/// `tanh(x / omega)`, by its inverse width.
#[derive(Clone, Copy)]
struct TanhSw(f64);

impl SwitchFn for TanhSw {
    #[inline(always)]
    fn eval(&self, x: V) -> V {
        math::tanh(x * c(self.0))
    }
}

/// `sign(x)`.
#[derive(Clone, Copy)]
struct SignSw;

impl SwitchFn for SignSw {
    #[inline(always)]
    fn eval(&self, x: V) -> V {
        sign(x)
    }
}

/// `clamp_sym(x / phi, 1)` (NaN stays NaN), by the inverse width.
#[derive(Clone, Copy)]
struct SatSw(f64);

impl SwitchFn for SatSw {
    #[inline(always)]
    fn eval(&self, x: V) -> V {
        let v = x * c(self.0);
        V::select(v.is_nan(), v, v.max(c(-1.0)).min(c(1.0)))
    }
}

/// `x / (|x| + delta)`, its sign where that is NaN.
#[derive(Clone, Copy)]
struct SmoothSw(f64);

impl SwitchFn for SmoothSw {
    #[inline(always)]
    fn eval(&self, x: V) -> V {
        let r = x / (x.abs() + c(self.0));
        V::select(r.is_nan() & !x.is_nan(), x.signum(), r)
    }
}

/// One group: `plants.len() <= LANES` runs into `out`.
#[inline(always)]
pub(super) fn run_group(b: &BatchSetup, plants: &[Coefficients], out: &mut [LaneOutcome]) {
    // a loop monomorphised for the PRRL with the tanh switching (the
    // paper's design, at alpha = 1/2 and at any other alpha, and at
    // alpha = 1/2 in the implicit discretisation), where the lane code
    // carries no dispatch; every other pairing of a term and a switching
    // function shares one loop that chooses them by a branch per vector
    // (taken the same way in every sample, so predicted), which keeps the
    // build time and the code size in check (monomorphising all 20
    // pairings per instruction set would take minutes to compile;
    // BENCHMARKS.md, "Shared loop")
    let beta = b.beta;
    if let Switch::Tanh { inv_omega } = b.switch {
        let tanh = TanhSw(inv_omega);
        match b.term {
            Term::PowerRate { half: true, k, .. } => {
                return group_loop(b, plants, out, SqrtTerm { beta, k }, tanh);
            }
            Term::PowerRate {
                k,
                alpha,
                half: false,
            } => return group_loop(b, plants, out, PowTerm { beta, k, alpha }, tanh),
            Term::ImplicitPowerRate {
                half: true, k, hk, ..
            } => return group_loop(b, plants, out, ImplicitSqrtTerm { beta, k, hk }, tanh),
            _ => {}
        }
    }
    group_loop(
        b,
        plants,
        out,
        AnyTerm::new(b.term, beta),
        AnySwitch(b.switch),
    )
}

/// Any term, chosen by a branch; for a law written as a formula, with the
/// register file its program runs on for the eight lanes
/// (`super::formula`), built once for the group: its parameters and
/// constants splatted, each evaluation writing the variable and the
/// intermediate values only (`None` for another term, or a program of
/// more registers than the vector evaluation has, which runs lane by lane
/// by the scalar program).
#[derive(Clone, Copy)]
struct AnyTerm {
    term: Term,
    beta: f64,
    file: Option<[V; LANE_REGISTERS]>,
    /// The file of the group's evaluation (`TermFn::of_s_group`): each
    /// register a column per vector of the group.
    block: Option<[[V; C]; LANE_REGISTERS]>,
}

impl AnyTerm {
    fn new(term: Term, beta: f64) -> AnyTerm {
        let (file, block) = match term {
            Term::Formula(ref program) => {
                (program.lane_file(V::splat), program.block_file(V::splat))
            }
            _ => (None, None),
        };
        AnyTerm {
            term,
            beta,
            file,
            block,
        }
    }
}

impl TermFn for AnyTerm {
    #[inline(always)]
    fn of_s(&mut self, s: V) -> V {
        let beta = self.beta;
        match self.term {
            Term::PowerRate { half: true, k, .. } => SqrtTerm { beta, k }.of_s(s),
            Term::PowerRate { k, alpha, .. } => PowTerm { beta, k, alpha }.of_s(s),
            Term::ImplicitPowerRate {
                half: true, k, hk, ..
            } => ImplicitSqrtTerm { beta, k, hk }.of_s(s),
            Term::ImplicitPowerRate { k, alpha, hk, .. } => {
                ImplicitPowTerm::new(beta, k, hk, alpha).of_s(s)
            }
            Term::Measured => MeasuredTerm { beta }.of_s(s),
            // the program once for the eight lanes, each operation on the
            // vector (`super::formula`); lane by lane where it needs more
            // registers than the vector evaluation has
            Term::Formula(ref program) => {
                let rate = match self.file {
                    Some(ref mut file) => program.eval_lanes_on(file, s),
                    None => V(s.0.map(|x| program.eval(x))),
                };
                c(beta) * rate
            }
        }
    }

    #[inline(always)]
    fn of_s_group(&mut self, s: &L, out: &mut L) {
        match (&self.term, &mut self.block) {
            (Term::Formula(program), Some(block)) => {
                let rate = program.eval_block_on(block, s);
                for j in 0..C {
                    let j = opaque(j);
                    out[j] = c(self.beta) * rate[j];
                }
            }
            _ => of_s_each(self, s, out),
        }
    }

    #[inline(always)]
    fn with_sd(&self, of_s: V, sd: V) -> V {
        match self.term {
            Term::Measured => MeasuredTerm { beta: self.beta }.with_sd(of_s, sd),
            _ => of_s,
        }
    }
}

/// Any switching function, chosen by a branch.
#[derive(Clone, Copy)]
struct AnySwitch(Switch);

impl SwitchFn for AnySwitch {
    #[inline(always)]
    fn eval(&self, x: V) -> V {
        match self.0 {
            Switch::Tanh { inv_omega } => TanhSw(inv_omega).eval(x),
            Switch::Sign => SignSw.eval(x),
            Switch::Saturation { inv_phi } => SatSw(inv_phi).eval(x),
            Switch::Smooth { delta } => SmoothSw(delta).eval(x),
        }
    }
}

/// `term.of_s` of each vector of `s`, one vector at a time.
#[inline(always)]
fn of_s_each(term: &mut impl TermFn, s: &L, out: &mut L) {
    for j in 0..C {
        let j = opaque(j);
        out[j] = term.of_s(s[j]);
    }
}

/// `term.of_s(s)` out of line, for the first sample of a run.
#[inline(never)]
fn first_of_s(term: &mut impl TermFn, s: V) -> V {
    term.of_s(s)
}

/// The index of a vector of the group, hidden from the optimiser.
///
/// The loop over the `C` vectors of a group is a loop, not written out:
/// written out, a sample's code is about 85 KB per loop on AVX2, more
/// than the 32 KiB L1 instruction cache, and the core fetches it from L2
/// every sample (cachegrind: an I1 miss rate of 11 %, 12 misses per
/// lane-step; BENCHMARKS.md, "Instruction cache"). As a loop, the body is one
/// vector's code, which stays in the cache. But the compiler then
/// vectorises the loop across the vectors (lane `i` of vectors `0..C` as
/// one register), which turns every field access into a gather or scatter
/// (1352 of them in the AVX-512 copy); the index passed through
/// [`core::hint::black_box`] is opaque to it, so it keeps one vector per
/// iteration. The remainder by `C` (a mask: `C` is a power of two) lets
/// it drop the bounds checks.
#[inline(always)]
fn opaque(j: usize) -> usize {
    const _: () = assert!(C.is_power_of_two());
    core::hint::black_box(j) % C
}

/// `a.max(b)` for operands that are not NaN (the same value: `b` where
/// `b > a`, else `a`), one instruction instead of `f64::max`'s three
/// (`vmaxpd` and the selection that gives the non-NaN operand).
#[inline(always)]
fn max_nn(a: V, b: V) -> V {
    V::select(b.gt(a), b, a)
}

/// `a.min(b)` for operands that are not NaN, as [`max_nn`].
#[inline(always)]
fn min_nn(a: V, b: V) -> V {
    V::select(b.lt(a), b, a)
}

/// One trapezoid of the metric integrals, `0.5 (f0 + f1) dt`, by the
/// half step `half_dt = 0.5 dt`: `(f0 + f1) half_dt`, one multiplication
/// fewer. The same bits as the scalar metrics' `0.5 (f0 + f1) dt` wherever
/// `f0 + f1` is 0 or at least `2^-1021` (halving it is then exact, and both
/// forms round the same product once); below that, a difference of
/// 1e-308 scale in one term.
#[inline(always)]
fn trap(f0: V, f1: V, half_dt: V) -> V {
    (f0 + f1) * half_dt
}

/// The first crossing of a level by the speed `y` (from `yp` at
/// `t_prev` to `y` at `t`, upwards for `up`), as `first_crossing` of the
/// metrics: at the first sample its time, later interpolated linearly.
struct Crossing {
    y: V,
    yp: V,
    up: Mk,
    t: V,
    t_prev: V,
    first: bool,
}

impl Crossing {
    /// `old` (NaN: not crossed yet), or the time of this sample's crossing
    /// of `level`; the interpolation (a division) only in the samples
    /// where some lane crosses.
    #[inline(always)]
    fn first_time(&self, old: V, level: V) -> V {
        let (y, yp) = (self.y, self.yp);
        let reached = (self.up & y.ge(level)) | (!self.up & y.le(level));
        let now = old.is_nan() & reached;
        if !now.any() {
            old
        } else if self.first {
            V::select(now, self.t, old)
        } else {
            let a = V::select(y.ne(yp), (level - yp) / (y - yp), c(1.0));
            V::select(now, self.t_prev + a * (self.t - self.t_prev), old)
        }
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
    mut term: impl TermFn,
    sw: impl SwitchFn,
) {
    let n = b.n;
    let dt = b.dt;
    let substeps = b.substeps;
    let mut g = Group::new(plants, dt / f64::from(b.substeps));
    let (kp, ki, kd, beta) = (c(b.kp), c(b.ki), c(b.kd), c(b.beta));
    let (decay, gain, c_dt) = (c(b.decay), c(b.gain), c(b.c_dt));
    let (lambda1, ks, an, bn, inv) = (c(b.lambda1), c(b.ks), c(b.an), c(b.bn_used), c(b.inv_kd_cn));
    let (u_max, ua_max, bumpless) = (c(b.u_max), c(b.u_max.min(b.limit)), b.bumpless);
    let on_surface = b.on_surface;
    let rpm = c(RPM_PER_UNIT);
    let t_last = n.saturating_sub(1) as f64 * dt;
    let r_fin_s = b.reference.eval(t_last).r;
    let r_fin = c(r_fin_s);
    let duration = t_last - 0.0 * dt;
    let window = b
        .opts
        .window
        .unwrap_or(0.1 * duration)
        .max(f64::MIN_POSITIVE);
    let t_from = t_last - window;
    let (band, eps) = (c(b.opts.band), c(b.opts.reaching_eps));
    let mut sse_count = 0usize;
    // the time of the window's first sample
    let mut t_w0 = f64::NAN;
    let mut t_prev_s = 0.0;
    // some sample's r, r' or r'' was not finite (every lane to the scalar
    // path, whose step faults on it)
    let mut refs_bad = false;
    for k in 0..n {
        let t_s = k as f64 * dt;
        let rs = b.reference.eval(t_s);
        let refs = [
            rs.r / RPM_PER_UNIT,
            rs.r_dot / RPM_PER_UNIT,
            rs.r_ddot / RPM_PER_UNIT,
        ];
        refs_bad |= !smc_core::real::all_finite(refs);
        let [rm, rdm, rddm] = refs.map(c);
        let r_rpm = c(rs.r);
        let first = k == 0;
        let fm = Mk::splat(first);
        let in_window = t_s >= t_from;
        let w_first = in_window && sse_count == 0;
        if in_window {
            sse_count += 1;
        }
        if w_first {
            t_w0 = t_s;
        }
        let (t, t_prev, t_next) = (c(t_s), c(t_prev_s), c((k + 1) as f64 * dt));
        let dts = c(t_s - t_prev_s);
        let half_dts = c(0.5 * (t_s - t_prev_s));
        let t_rel = c(t_s - 0.0 * dt);
        for j in 0..C {
            let j = opaque(j);
            let y = g.x0[j] * rpm;
            let yd = g.x1[j] * rpm;
            // the controller step (smc-core's SecondOrderSmc)
            let my = math::div_by(y, RPM_PER_UNIT, INV_RPM);
            let myd = math::div_by(yd, RPM_PER_UNIT, INV_RPM);
            let e = rm - my;
            let ed = rdm - myd;
            // the first step starts the surface (bumpless: s = sigma / beta
            // with z = 0; on the surface: z = -(kp e + kd e') / ki with
            // s = 0), a branch on the sample, not on the lanes
            let (z0, s0) = if first {
                if on_surface {
                    (-(kp * e + kd * ed) / ki, c(0.0))
                } else if bumpless {
                    (c(0.0), (kp * e + ki * c(0.0) + kd * ed) / beta)
                } else {
                    (c(0.0), c(0.0))
                }
            } else {
                (g.z[j], g.s[j])
            };
            let sigma = kp * e + ki * z0 + kd * ed;
            let sd = sigma - beta * s0;
            let model_terms = rddm + an * myd + bn * my;
            // the term's part in `s`, made in the sample before (its state
            // `s` is that sample's `s_adm`), except at the first
            let of_s = if first {
                first_of_s(&mut term, s0)
            } else {
                g.of_s[j]
            };
            let numerator = ki * e + kp * ed + kd * model_terms + term.with_sd(of_s, sd);
            let u_eq = numerator * inv;
            let u_sw = lambda1 * s0 + ks * sw.eval(sd);
            let u_raw = u_eq + u_sw;
            // (a NaN `u_raw` is caught by the probe below)
            let u = min_nn(max_nn(u_raw, -u_max), u_max);
            let hold_up = u_raw.gt(u_max);
            let hold_down = u_raw.lt(-u_max);
            let s_new = decay * s0 + gain * sigma;
            let held_s = (hold_up & s_new.gt(s0)) | (hold_down & s_new.lt(s0));
            let s_adm = V::select(held_s, s0, s_new);
            let z_new = z0 + c_dt * e;
            let held_z = (hold_up & z_new.gt(z0)) | (hold_down & z_new.lt(z0));
            let z_adm = V::select(held_z, z0, z_new);
            // the simulator: the command clamped to the actuator limit
            // clamped to the tighter of the two limits at once (the same
            // value as clamping u, for a u_raw that is not NaN), which
            // takes two of the four dependent operations off the path
            // from the speed to the plant's next state
            let ua = min_nn(max_nn(u_raw, -ua_max), ua_max);
            let e_rpm = r_rpm - y;
            // The probe: the scalar run of a lane leaves the path computed
            // here (a divergence: y or y' not finite; a rare path of the
            // step: e, e' or r'' not finite, a NaN s' or command, a state s
            // or z that overflows) only at a sample where one of these is
            // not finite, so their sum is then not finite (a false alarm
            // where the sum of finite values overflows or s' or u_raw is
            // infinite, which the scalar path allows, only sends the lane
            // to the scalar path too). Times zero and summed over the
            // samples, the probe stays zero until that sample and NaN from
            // it on: y and y' reach it through e_rpm and s' (e' = r' -
            // y'/1000 is in s' = kp e + ki z + kd e' - beta s, and 0 * inf
            // is NaN); r, r' and r'' are tested once per sample for all
            // lanes (`refs_bad`). A lane whose probe ends non-zero is
            // redone on the scalar path, which finds what happened, where
            // and with which outcome (`NeedsScalar`; a diverging run's NaN
            // metrics come from there). One multiply and five additions
            // replace the per-sample masks of the lanes that diverged or
            // needed the scalar path (and the selections that froze them),
            // about 13 instructions per lane-step (BENCHMARKS.md, "Probe
            // per lane").
            let sum = (((e_rpm + u_raw) + sd) + s_adm) + z_adm;
            g.probe[j] = g.probe[j] + sum * c(0.0);
            // The state and the metric fields are stored in every lane: a
            // lane whose probe is no longer zero is never read again (its
            // outcome is `NeedsScalar`, see the end of `group_loop`), so
            // nothing needs freezing. Freezing by `select(live, new,
            // stored)` would make the compiler emit masked stores
            // (`vmaskmovpd`), which are slow on AMD's Zen cores: 15-20 % of
            // the group's time there (BENCHMARKS.md, "Masked stores").
            g.z[j] = z_adm;
            g.s[j] = s_adm;

            // the metrics, as StepMetrics::compute on the recorded signals;
            // the fields fixed by the first sample computed only then
            if first {
                let y_init = y;
                let dy = r_fin - y_init;
                g.y_init[j] = y_init;
                g.up[j] = dy.gt(c(0.0));
                g.l10[j] = y_init + c(0.1) * dy;
                g.l90[j] = y_init + c(0.9) * dy;
                g.tol[j] = band * (r_fin - y_init).abs();
            }
            let tol = g.tol[j];
            if g.crossing[j] {
                let cr = Crossing {
                    y,
                    yp: g.y_prev[j],
                    up: g.up[j],
                    t,
                    t_prev,
                    first,
                };
                let t10 = cr.first_time(g.t10[j], g.l10[j]);
                let t90 = cr.first_time(g.t90[j], g.l90[j]);
                g.t10[j] = t10;
                g.t90[j] = t90;
                g.crossing[j] = (t10.is_nan() | t90.is_nan()).any();
            }
            let dev = (y - r_fin).abs();
            let exit = !fm & dev.le(tol) & g.dev_prev[j].gt(tol);
            let f_iae = e_rpm.abs();
            let f_ise = e_rpm * e_rpm;
            let f_itae = t_rel * e_rpm.abs();
            // fields that change in few samples are stored only then
            if exit.any() {
                g.exit_t0[j] = V::select(exit, t_prev, g.exit_t0[j]);
                g.exit_t1[j] = V::select(exit, t, g.exit_t1[j]);
                g.exit_d0[j] = V::select(exit, g.dev_prev[j], g.exit_d0[j]);
                g.exit_d1[j] = V::select(exit, dev, g.exit_d1[j]);
                g.has_exit[j] = g.has_exit[j] | exit;
            }
            g.dev_prev[j] = dev;
            g.y_prev[j] = y;
            // the extremes by `max_nn` and `min_nn` (y is not NaN in a lane
            // that is read, see the probe), stored through an index the
            // compiler cannot prove equal to `j`: it turns
            // `store(select(m, y, load(p)), p)`, which they are here, into
            // a masked store (`vmaskmovpd`), slow on AMD's Zen cores (with
            // them, the 14 instructions per lane-step the probe saves gain
            // no time; BENCHMARKS.md, "Masked stores")
            let js = opaque(j);
            g.y_max[js] = max_nn(g.y_max[j], y);
            g.y_min[js] = min_nn(g.y_min[j], y);
            if in_window {
                g.sse[j] = g.sse[j] + (r_rpm - y);
            }
            // the integrals and sums, from the second sample on
            if !first {
                g.iae[j] = g.iae[j] + trap(g.f_iae[j], f_iae, half_dts);
                g.ise[j] = g.ise[j] + trap(g.f_ise[j], f_ise, half_dts);
                g.itae[j] = g.itae[j] + trap(g.f_itae[j], f_itae, half_dts);
                g.tv[j] = g.tv[j] + (u - g.u_prev[j]).abs();
                g.energy[j] = g.energy[j] + g.ua_prev[j] * g.ua_prev[j] * dts;
            }
            g.f_iae[j] = f_iae;
            g.f_ise[j] = f_ise;
            g.f_itae[j] = f_itae;
            g.u_prev[j] = u;
            g.ua_prev[j] = ua;
            // every sample, without a branch on `off.any()`: the branch
            // made the compiler pack the mask (about ten instructions), and
            // during the reaching phase it is taken anyway; stored through
            // `js` as the extremes are
            let off = s0.abs().gt(eps);
            g.reach_t[js] = V::select(off, t_next, g.reach_t[j]);
            g.max_u[js] = max_nn(g.max_u[j], u.abs());
            g.s_last[j] = s0;

            // the plant: `substeps` RK4 substeps with the command held, as
            // `Rk4Map::apply` without a disturbance (here, in the vector's
            // own iteration: a lane's plant reads only its own command,
            // and this sample's output was read above)
            let (mut x0, mut x1) = (g.x0[j], g.x1[j]);
            // one substep (the default) without the loop, whose form made
            // the compiler copy the map's coefficients to the stack first
            if substeps == 1 {
                (x0, x1) = g.substep(j, x0, x1, ua);
            } else {
                for _ in 0..substeps {
                    (x0, x1) = g.substep(j, x0, x1, ua);
                }
            }
            g.x0[j] = x0;
            g.x1[j] = x1;
        }
        // the next sample's terms in `s`, once `s` is known for the whole
        // group: a loop of independent evaluations (a formula's program
        // runs once for the group, see `AnyTerm`), whose chains of
        // dependent operations the processor overlaps, instead of one
        // chain in each vector's step, where it lies on the path from the
        // speed to the command (the same operations on the same `s`: the
        // same bits)
        term.of_s_group(&g.s, &mut g.of_s);
        // the chattering of the steady window, as `steady_chattering` on
        // the recorded command: the total variation in the scalar order,
        // the standard deviation from sums shifted by the window's first
        // command `u_0` (`u - u_0` exact by Sterbenz's lemma near it, so
        // the sums hold no cancellation of the mean). A loop of its own
        // over this sample's commands (stored in `u_prev` above), run in
        // the window's samples only: in the loop above, the branch would
        // make the compiler duplicate that loop's body for each side (a
        // fifth slower: the body would not fit the instruction cache).
        if in_window {
            for j in 0..C {
                let u = g.u_prev[j];
                if w_first {
                    g.w_u0[j] = u;
                } else {
                    g.w_tv[j] = g.w_tv[j] + (u - g.w_last[j]).abs();
                }
                let d = u - g.w_u0[j];
                g.w_s1[j] = g.w_s1[j] + d;
                g.w_s2[j] = g.w_s2[j] + d * d;
                g.w_last[j] = u;
            }
        }
        t_prev_s = t_s;
        if k % 256 == 255 && (refs_bad || (0..C).all(|j| g.probe[j].ne(c(0.0)).all())) {
            break;
        }
    }
    let count = sse_count as f64;
    for (l, o) in out.iter_mut().enumerate().take(LANES) {
        let (j, i) = (l / W, l % W);
        // a speed beyond the physical range diverged on the scalar path,
        // which stops the run there: the lane goes to it
        let out_of_range = g.y_max[j].0[i] > crate::sim::MAX_SPEED_RPM
            || g.y_min[j].0[i] < -crate::sim::MAX_SPEED_RPM;
        *o = if refs_bad || g.probe[j].0[i] != 0.0 || out_of_range {
            LaneOutcome::NeedsScalar
        } else {
            LaneOutcome::Done {
                metrics: finish(&g, l, n, r_fin_s, count, b.opts.reaching_eps),
                chattering: finish_chattering(&g, l, n, count, t_last - t_w0),
            }
        };
    }
}

/// The chattering of lane `l` at the end of a run of `n` samples with
/// `count` samples in the steady window, of duration `span` (s), as
/// `scalar_chattering` gives it: total variation, chattering index
/// (`Series::chattering_index`: the total variation over the window's
/// duration) and standard deviation (population, from the shifted sums:
/// `sqrt((S2 - S1 (S1 / count)) / count)`).
fn finish_chattering(g: &Group, l: usize, n: usize, count: f64, span: f64) -> [f64; 3] {
    if n < 2 || count < 2.0 {
        return [f64::NAN; 3];
    }
    let at = |v: &L| v[l / W].0[l % W];
    let (tv, s1, s2) = (at(&g.w_tv), at(&g.w_s1), at(&g.w_s2));
    let var = ((s2 - s1 * (s1 / count)) / count).max(0.0);
    [tv, tv / span, var.sqrt()]
}

/// The metrics of lane `l` at the end of a run of `n` samples, as
/// `StepMetrics::compute` and the Monte Carlo's row give them.
fn finish(g: &Group, l: usize, n: usize, y1: f64, count: f64, eps: f64) -> [f64; 12] {
    let nan = f64::NAN;
    if n < 2 {
        return [nan; 12];
    }
    let at = |v: &L| v[l / W].0[l % W];
    let y0 = at(&g.y_init);
    let dy = y1 - y0;
    let tol = at(&g.tol);
    let rise = if dy == 0.0 {
        nan
    } else {
        at(&g.t90) - at(&g.t10)
    };
    let settle = if dy.abs() == 0.0 || at(&g.dev_prev) > tol {
        nan
    } else if !g.has_exit[l / W].get(l % W) {
        0.0
    } else {
        let (d0, d1) = (at(&g.exit_d0), at(&g.exit_d1));
        let a = if d0 != d1 {
            (d0 - tol) / (d0 - d1)
        } else {
            1.0
        };
        let (ti, tj) = (at(&g.exit_t0), at(&g.exit_t1));
        ti + a * (tj - ti) - 0.0
    };
    let overshoot = if dy == 0.0 {
        nan
    } else {
        let peak = if dy > 0.0 { at(&g.y_max) } else { at(&g.y_min) };
        (100.0 * (peak - y1) / dy).max(0.0)
    };
    let reach = if at(&g.s_last).abs() > eps {
        nan
    } else {
        at(&g.reach_t) - 0.0
    };
    [
        rise,
        settle,
        overshoot,
        at(&g.sse) / count,
        at(&g.iae),
        at(&g.ise),
        at(&g.itae),
        at(&g.tv),
        at(&g.energy),
        reach,
        at(&g.max_u),
        at(&g.y_prev),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use smc_core::{Discretisation, Discretised, PowerRate, ReachingLaw};

    /// `beta` times the scalar step's implicit power rate (the 2-SMC's
    /// reaching term) at each `s`.
    fn scalar(beta: f64, k: f64, alpha: f64, h: f64, s: &[f64]) -> Vec<f64> {
        let law = PowerRate::new(k, alpha).unwrap();
        let d = Discretised::new(law, Discretisation::Implicit, h).unwrap();
        s.iter().map(|&s| beta * d.rate(s)).collect()
    }

    /// `term` over `s`, eight lanes at a time (zero-padded).
    fn lanes(mut term: impl TermFn, s: &[f64]) -> Vec<f64> {
        s.chunks(W)
            .flat_map(|ch| {
                let mut v = [0.0; W];
                v[..ch.len()].copy_from_slice(ch);
                let r = term.term(V(v), c(0.0));
                r.0[..ch.len()].to_vec()
            })
            .collect()
    }

    /// `s` over every binade of `f64`, both signs, and the edge cases
    /// (zeros, subnormals, the largest values, where `sqrt(hk^2 + 4 |s|)`
    /// overflows).
    fn points() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            f64::MAX,
            -f64::MAX,
            4.5e307,
            1e-300,
        ];
        for e in -1074..1024 {
            for m in [1.0, 1.37, 1.9999] {
                let x = m * 2f64.powi(e);
                if x.is_finite() && x > 0.0 {
                    v.push(x);
                    v.push(-x);
                }
            }
        }
        v
    }

    /// At `alpha = 1/2` the lane term is the scalar one bit for bit, on
    /// both sides of the overflow fallback (`hk` up to 1e200, `|s|` up to
    /// the largest `f64`), in lanes that mix both.
    #[test]
    fn implicit_sqrt_term_is_the_scalar_bit_for_bit() {
        let s = points();
        for (beta, k, h) in [
            (80.0, 20.0, 1e-4),
            (3.0, 1e-3, 1e-2),
            (1.0, 1e200, 1e-4),
            (0.7, 5e155, 1.0),
        ] {
            let want = scalar(beta, k, 0.5, h, &s);
            let got = lanes(ImplicitSqrtTerm { beta, k, hk: h * k }, &s);
            for ((x, g), w) in s.iter().zip(&got).zip(&want) {
                assert_eq!(
                    g.to_bits(),
                    w.to_bits(),
                    "k {k} h {h} s {x:e}: {g:e} vs {w:e}"
                );
            }
        }
        // NaN in, NaN out
        let nan = lanes(
            ImplicitSqrtTerm {
                beta: 1.0,
                k: 1.0,
                hk: 1e-4,
            },
            &[f64::NAN],
        );
        assert!(nan[0].is_nan());
    }

    /// At `alpha != 1/2` the lane term is the scalar one to rounding (the
    /// lane-wise power within 2 ulp of `powf`, through the Newton
    /// iteration that converges to the same root): within `1e-14`
    /// relative over every binade of `|s|` up to 1e100 (5.2e-16 seen), and
    /// 0 at 0.
    #[test]
    fn implicit_pow_term_is_the_scalar_to_rounding() {
        let s: Vec<f64> = points().into_iter().filter(|x| x.abs() <= 1e100).collect();
        let mut worst: f64 = 0.0;
        for alpha in [0.01, 0.3, 0.6, 0.7, 0.99] {
            for (beta, k, h) in [(80.0, 20.0, 1e-4), (2.0, 300.0, 1e-3), (1.0, 1e-2, 1e-5)] {
                let want = scalar(beta, k, alpha, h, &s);
                let got = lanes(ImplicitPowTerm::new(beta, k, h * k, alpha), &s);
                for ((x, g), w) in s.iter().zip(&got).zip(&want) {
                    if *w == 0.0 {
                        assert_eq!(g.to_bits(), w.to_bits(), "alpha {alpha} s {x:e}");
                        continue;
                    }
                    let rel = (g - w).abs() / w.abs();
                    assert!(
                        rel <= 1e-14,
                        "alpha {alpha} k {k} h {h} s {x:e}: {g:e} vs {w:e} ({rel:e})"
                    );
                    worst = worst.max(rel);
                }
            }
        }
        println!("implicit power term: worst relative difference {worst:e}");
    }
}
