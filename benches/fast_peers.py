"""The paper's closed loop as a performance-minded Python user writes it:
numba (``@njit``, ``prange`` over runs) and JAX (``lax.scan`` over steps,
``vmap`` over runs, ``jit``, float64 on the CPU).

Both are the same PRRL 2-SMC law and RK4 step as ``compare.py``'s numpy
re-implementation (and so as ours), in the same arithmetic order, with the
square root that ours takes at ``alpha = 1/2``; the single runs record the
true speed (rpm) and the command (V) of every step, the Monte Carlo
versions only the final speed of each run (what those tools would be asked
for). Imported by ``compare.py``; the peers are pinned in
``requirements.txt``.
"""

from __future__ import annotations

import math

RPM = 1000.0


def rk4(a, b, c, x0, x1, u, dt):
    """One RK4 step of y'' = -a y' - b y + c u over one sample, in the order
    of motor-plant's ``rk4_step``: plain arithmetic, which numba compiles
    and JAX traces alike."""
    half = 0.5 * dt
    k10, k11 = x1, -a * x1 - b * x0 + c * u + 0.0
    p0, p1 = x0 + k10 * half, x1 + k11 * half
    k20, k21 = p1, -a * p1 - b * p0 + c * u + 0.0
    p0, p1 = x0 + k20 * half, x1 + k21 * half
    k30, k31 = p1, -a * p1 - b * p0 + c * u + 0.0
    p0, p1 = x0 + k30 * dt, x1 + k31 * dt
    k40, k41 = p1, -a * p1 - b * p0 + c * u + 0.0
    w = dt / 6.0
    return (x0 + (k10 + (k20 + k30) * 2.0 + k40) * w,
            x1 + (k11 + (k21 + k31) * 2.0 + k41) * w)


def errors(x0, x1, r):
    """What the law sees of the state ``(x0, x1)`` (krpm, krpm/s) for the
    reference ``r`` (krpm): the recorded speed ``y`` (rpm), the measured
    speed and acceleration ``ym``, ``ydm`` (krpm, krpm/s, through rpm as
    ours records them) and the error ``e`` with its derivative ``e_dot``;
    plain arithmetic, as ``rk4``."""
    y = x0 * RPM
    y_dot = x1 * RPM
    ym = y / RPM
    ydm = y_dot / RPM
    return y, ym, ydm, r - ym, 0.0 - ydm


def params_tuple(p, dt: float, u_max: float) -> tuple:
    """The numbers of the law, in a flat tuple (numba and JAX take them so)."""
    return (p.kp, p.ki, p.kd, p.beta, p.lambda1, p.ks, p.inv_omega, p.k, p.alpha,
            p.an, p.bn, p.cn, p.inv_kd_cn, p.decay, p.gain, dt, u_max)


# --------------------------------------------------------------------------
# numba


def numba_runner():
    """Compiled single run and ``prange`` Monte Carlo; compiled on first call
    (``compare.py`` calls each once before timing)."""
    import numba as nb
    import numpy as np

    rk4_nb = nb.njit(inline="always")(rk4)
    errors_nb = nb.njit(inline="always")(errors)

    @nb.njit(inline="always")
    def sign(x):
        return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)

    @nb.njit(inline="always")
    def step(pr, a, b, c, r, st):
        (kp, ki, kd, beta, lambda1, ks, inv_omega, k, alpha,
         an, bn, cn, inv_kd_cn, decay, gain, dt, u_max) = pr
        x0, x1, z, s, started = st
        y, ym, ydm, e, e_dot = errors_nb(x0, x1, r)
        if not started:
            z = 0.0
            s = (kp * e + ki * z + kd * e_dot) / beta
        sigma = kp * e + ki * z + kd * e_dot
        s_dot = sigma - beta * s
        model_terms = 0.0 + an * ydm + bn * ym
        if alpha == 0.5:
            pw = sign(s) * math.sqrt(abs(s))
        else:
            pw = sign(s) * abs(s) ** alpha
        term = beta * (k * pw)
        numerator = ki * e + kp * e_dot + kd * model_terms + term
        u_eq = numerator * inv_kd_cn
        u_sw = lambda1 * s + ks * math.tanh(s_dot * inv_omega)
        u_raw = u_eq + u_sw
        u = min(max(u_raw, -u_max), u_max)
        hold_up = u_raw > u_max
        hold_down = u_raw < -u_max
        s_new = decay * s + gain * sigma
        z_new = z + dt * e
        if not ((hold_up and s_new > s) or (hold_down and s_new < s)):
            s = s_new
        if not ((hold_up and z_new > z) or (hold_down and z_new < z)):
            z = z_new
        x0n, x1n = rk4_nb(a, b, c, x0, x1, u, dt)
        return y, u, (x0n, x1n, z, s, True)

    @nb.njit
    def run(pr, r, n):
        y_rec = np.empty(n)
        u_rec = np.empty(n)
        st = (0.0, 0.0, 0.0, 0.0, False)
        a, b, c = pr[9], pr[10], pr[11]
        for i in range(n):
            y, u, st = step(pr, a, b, c, r, st)
            y_rec[i] = y
            u_rec[i] = u
        return y_rec, u_rec

    @nb.njit
    def final_speed(pr, a, b, c, r, n):
        st = (0.0, 0.0, 0.0, 0.0, False)
        for _ in range(n):
            _, _, st = step(pr, a, b, c, r, st)
        return st[0] * RPM

    # The run is a function of its own: numba's parfor analysis rejects the
    # tuple state when the loop is written inside the prange body.
    @nb.njit(parallel=True)
    def montecarlo(pr, r, n, da, db, dc):
        runs = da.shape[0]
        final = np.empty(runs)
        for j in nb.prange(runs):
            final[j] = final_speed(pr, pr[9] + da[j], pr[10] + db[j], pr[11] + dc[j], r, n)
        return final

    return run, montecarlo


# --------------------------------------------------------------------------
# JAX


def jax_runner(pr: tuple, r: float, n: int):
    """Jitted single run (``lax.scan``) and Monte Carlo (``vmap`` of it,
    final speed only), float64 on the CPU."""
    import jax

    jax.config.update("jax_enable_x64", True)
    jax.config.update("jax_platforms", "cpu")
    import jax.numpy as jnp
    from jax import lax

    (kp, ki, kd, beta, lambda1, ks, inv_omega, k, alpha,
     an, bn, cn, inv_kd_cn, decay, gain, dt, u_max) = pr

    def power(s):
        if alpha == 0.5:
            return jnp.sign(s) * jnp.sqrt(jnp.abs(s))
        return jnp.sign(s) * jnp.abs(s) ** alpha

    def make_step(a, b, c):
        def step(st, _):
            x0, x1, z, s, started = st
            y, ym, ydm, e, e_dot = errors(x0, x1, r)
            z = jnp.where(started, z, 0.0)
            s = jnp.where(started, s, (kp * e + ki * z + kd * e_dot) / beta)
            sigma = kp * e + ki * z + kd * e_dot
            s_dot = sigma - beta * s
            model_terms = 0.0 + an * ydm + bn * ym
            term = beta * (k * power(s))
            numerator = ki * e + kp * e_dot + kd * model_terms + term
            u_eq = numerator * inv_kd_cn
            u_sw = lambda1 * s + ks * jnp.tanh(s_dot * inv_omega)
            u_raw = u_eq + u_sw
            u = jnp.clip(u_raw, -u_max, u_max)
            hold_up = u_raw > u_max
            hold_down = u_raw < -u_max
            s_new = decay * s + gain * sigma
            z_new = z + dt * e
            s = jnp.where((hold_up & (s_new > s)) | (hold_down & (s_new < s)), s, s_new)
            z = jnp.where((hold_up & (z_new > z)) | (hold_down & (z_new < z)), z, z_new)
            x0n, x1n = rk4(a, b, c, x0, x1, u, dt)
            return (x0n, x1n, z, s, jnp.bool_(True)), (y, u)
        return step

    init = (jnp.float64(0.0), jnp.float64(0.0), jnp.float64(0.0), jnp.float64(0.0),
            jnp.bool_(False))

    @jax.jit
    def run():
        _, (y, u) = lax.scan(make_step(an, bn, cn), init, None, length=n)
        return y, u

    def final_speed(da, db, dc):
        st, _ = lax.scan(make_step(an + da, bn + db, cn + dc), init, None, length=n)
        return st[0] * RPM

    montecarlo = jax.jit(jax.vmap(final_speed))
    return run, montecarlo, jax.__version__


def uniform_deviations(runs: int, an: float, bn: float, cn: float, seed: int = 1):
    """dA, dB, dC uniform within 20 % of An, Bn, Cn (the spread of ours)."""
    import numpy as np

    rng = np.random.default_rng(seed)
    return (rng.uniform(-0.2 * an, 0.2 * an, runs), rng.uniform(-0.2 * bn, 0.2 * bn, runs),
            rng.uniform(-0.2 * cn, 0.2 * cn, runs))
