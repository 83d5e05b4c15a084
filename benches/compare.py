#!/usr/bin/env python3
"""The paper's closed loop in six simulators, timed and cross-checked.

Scenario (the same everywhere): the paper plant Cn / (s^2 + An s + Bn) of
the FOPDT (k, Td, T) = (0.822 krpm/V, 9 ms, 0.1418 s), a speed step
0 -> 1000 rpm at t = 0, control at 10 kHz with the command held over each
sample, RK4 with one step per sample, 0.5 s, 12 V limit, y and y' measured.

Simulators:

* ``ours``: ``smc.simulate`` (Rust, through the Python API), PRRL 2-SMC with
  the designed gains;
* ``numpy``: the same PRRL 2-SMC law and RK4 written out in Python (floats
  in a loop, numpy arrays for the records); it must agree with ours to
  ~1e-9 (it uses the platform's ``tanh`` where ours takes a polynomial
  within 2 ulp of it, and the RK4 stages where ours takes their linear map,
  so it agrees to rounding, about 1e-11);
* ``python-control``: ``control.input_output_response`` on a discrete-time
  ``nlsys`` whose update is the same law plus the same RK4 step, so it must
  agree as closely;
* ``numba`` (``@njit``) and ``JAX`` (``lax.scan`` under ``jit``, float64):
  the same law, written as a performance-minded user would
  (``fast_peers.py``), compiled before timing; numba must agree to ~1e-11
  (as numpy), JAX to ~1e-9 (XLA's own ``tanh``); their Monte
  Carlo versions (``prange``, ``vmap``) return the final speed only;
* ``OpenSMC`` 2.0.0: it has no second-order SMC and no power-rate 2-SMC; its
  closest controller is ``ClassicalSMC`` (first-order, s = e' + c e) with
  its ``PowerRate`` reaching law, run by its own RK4 ``Simulator``. Its
  trajectory is a different controller's, so only that both reach the set
  point is checked, and the time per step is compared.

Then a 10,000-run Monte Carlo (uniform deviations of An, Bn, Cn), ours on
1 thread and on all cores against numba's and JAX's, and the
Python-vs-native overhead of one run (the native figure comes from the Rust
example ``sim_loop``).

Every time is a best of several calls. Where ours is compared with numba
and JAX (one run, alpha = 0.7, the Monte Carlo) the calls take turns, one
of each per round, so that a change of the machine's speed during the
comparison reaches all of them alike (``interleaved``).

Run from anywhere: ``python3 benches/compare.py``. On first use it makes
``benches/.venv``, installs the pinned peers of ``benches/requirements.txt``
and our package (``pip install .`` from the repository root), and re-runs
itself there; our package is rebuilt whenever its sources changed since the
last install (a stale build would time old code). ``--reinstall`` forces
the rebuild; ``--quick`` uses fewer
repetitions and 1,000 Monte Carlo runs. Results go to stdout and, as JSON,
to ``target/compare.json`` (``--out``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
VENV = HERE / ".venv"
REQUIREMENTS = HERE / "requirements.txt"

# The scenario, in the units of each piece.
DT = 1e-4
DURATION = 0.5
N = round(DURATION / DT)
U_MAX = 12.0
R_RPM = 1000.0
RPM = 1000.0  # rpm per model unit (krpm)
FOPDT = (0.822, 0.009, 0.1418)


def paper_model() -> tuple[float, float, float]:
    """(An, Bn, Cn) of the FOPDT with its dead time as a lag, computed in
    the same order as ``NominalModel::paper``."""
    k, td, t = FOPDT
    p = td * t
    return (td + t) / p, 1.0 / p, k / p


# --------------------------------------------------------------------------
# virtual environment


def venv_python() -> Path:
    return VENV / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def source_digest() -> str:
    """A hash of everything our installed package is built from: the Rust
    crates, the Python package and the build files."""
    h = hashlib.sha256()
    files = [ROOT / "Cargo.toml", ROOT / "Cargo.lock", ROOT / "pyproject.toml"]
    for top in (ROOT / "crates", ROOT / "python" / "smc"):
        files += sorted(p for p in top.rglob("*") if p.is_file() and "target" not in p.parts)
    for f in files:
        if f.exists():
            h.update(str(f.relative_to(ROOT)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def ensure_venv(reinstall: bool) -> None:
    """Creates benches/.venv with the pinned peers and our package, then
    re-executes this script in it."""
    py = venv_python()
    if not py.exists():
        print(f"creating {VENV.relative_to(ROOT)}", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
    pip = [str(py), "-m", "pip", "--disable-pip-version-check", "--quiet"]
    stamp = VENV / ".requirements.sha256"
    want = hashlib.sha256(REQUIREMENTS.read_bytes()).hexdigest()
    if not stamp.exists() or stamp.read_text().strip() != want:
        print("installing the pinned peers (benches/requirements.txt)", flush=True)
        subprocess.run([*pip, "install", "-r", str(REQUIREMENTS)], check=True)
        stamp.write_text(want)
    has_smc = subprocess.run([str(py), "-c", "import smc"], capture_output=True).returncode == 0
    built = VENV / ".smc-sources.sha256"
    digest = source_digest()
    stale = not built.exists() or built.read_text().strip() != digest
    if reinstall or not has_smc or stale:
        print("building and installing our package (pip install . from the repository root)",
              flush=True)
        env = dict(os.environ)
        env.setdefault("CARGO_TARGET_DIR", str(ROOT / "target" / "compare"))
        subprocess.run([*pip, "install", "--force-reinstall", "--no-deps", str(ROOT)],
                       check=True, env=env)
        built.write_text(digest)
    args = [a for a in sys.argv[1:] if a != "--reinstall"]
    os.execv(str(py), [str(py), str(Path(__file__).resolve()), "--in-venv", *args])


# --------------------------------------------------------------------------
# timing


def best_time(fn, reps: int) -> tuple[float, object]:
    """Best wall time of ``reps`` calls of ``fn`` and the last result."""
    return interleaved({"only": fn}, reps)["only"]


def interleaved(fns: dict, reps: int) -> dict:
    """Best wall time of ``reps`` calls of each function of ``fns`` and its
    last result, by name. The calls take turns (one of each per round, the
    order rotated every round), so that a change in the machine's speed
    during the comparison (a shared virtual machine runs the same code up
    to 1.6x slower for seconds to minutes at a time) reaches every
    contender alike, and the ratio of two best times compares them under
    the same conditions; timed one after the other, each best-of saw
    different minutes."""
    names = list(fns)
    best = {n: math.inf for n in names}
    out: dict = {}
    for k in range(reps):
        for n in names[k % len(names):] + names[:k % len(names)]:
            t0 = time.perf_counter()
            out[n] = fns[n]()
            best[n] = min(best[n], time.perf_counter() - t0)
    return {n: (best[n], out[n]) for n in names}


# --------------------------------------------------------------------------
# the PRRL 2-SMC written out in Python (mirrors smc-core's arithmetic order)


class PrrlParams:
    """The designed PRRL 2-SMC gains, read from our package so that both
    implementations use the same numbers."""

    def __init__(self, controller_dict: dict) -> None:
        c = controller_dict["controller"]
        self.kp = c["surface"]["kp"]
        self.ki = c["surface"]["ki"]
        self.kd = c["surface"]["kd"]
        self.beta = c["surface"]["beta"]
        self.lambda1 = c["lambda1"]
        self.ks = c["ks"]
        self.omega = c["omega"]
        self.k = c["k"]
        self.alpha = c["alpha"]
        self.an, self.bn, self.cn = paper_model()
        self.inv_kd_cn = 1.0 / (self.kd * self.cn)
        self.inv_omega = 1.0 / self.omega
        em1 = math.expm1(-self.beta * DT)
        self.decay = 1.0 + em1
        self.gain = -em1 / self.beta


def sign(x: float) -> float:
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def prrl_step(p: PrrlParams, state: list, r: float, y: float, y_dot: float) -> float:
    """One PRRL 2-SMC step (model units); ``state = [z, s, started]`` is
    updated in place; returns the command u (V)."""
    e = r - y
    e_dot = 0.0 - y_dot
    z, s, started = state
    if not started:
        z = 0.0
        s = (p.kp * e + p.ki * z + p.kd * e_dot) / p.beta
    sigma = p.kp * e + p.ki * z + p.kd * e_dot
    s_dot = sigma - p.beta * s
    model_terms = 0.0 + p.an * y_dot + p.bn * y
    # ours takes the square root at alpha = 1/2 (within an ulp of the power)
    power = math.sqrt(abs(s)) if p.alpha == 0.5 else abs(s) ** p.alpha
    term = p.beta * (p.k * (sign(s) * power))
    numerator = p.ki * e + p.kp * e_dot + p.kd * model_terms + term
    u_eq = numerator * p.inv_kd_cn
    u_sw = p.lambda1 * s + p.ks * math.tanh(s_dot * p.inv_omega)
    u_raw = u_eq + u_sw
    u = min(max(u_raw, -U_MAX), U_MAX)
    hold_up = u_raw > U_MAX
    hold_down = u_raw < -U_MAX
    s_new = p.decay * s + p.gain * sigma
    z_new = z + DT * e
    if not ((hold_up and s_new > s) or (hold_down and s_new < s)):
        s = s_new
    if not ((hold_up and z_new > z) or (hold_down and z_new < z)):
        z = z_new
    state[0], state[1], state[2] = z, s, True
    return u


def rk4_plant(a: float, b: float, c: float, x0: float, x1: float, u: float, h: float):
    """One RK4 step of y'' = -a y' - b y + c u (model units), in the order
    of motor-plant's ``rk4_step``."""
    half = 0.5 * h

    def f(y, yd):
        return yd, -a * yd - b * y + c * u + 0.0

    k1 = f(x0, x1)
    k2 = f(x0 + k1[0] * half, x1 + k1[1] * half)
    k3 = f(x0 + k2[0] * half, x1 + k2[1] * half)
    k4 = f(x0 + k3[0] * h, x1 + k3[1] * h)
    w = h / 6.0
    return (
        x0 + (k1[0] + (k2[0] + k3[0]) * 2.0 + k4[0]) * w,
        x1 + (k1[1] + (k2[1] + k3[1]) * 2.0 + k4[1]) * w,
    )


def run_numpy(p: PrrlParams):
    import numpy as np

    y_rec = np.empty(N)
    u_rec = np.empty(N)
    x0 = x1 = 0.0
    state = [0.0, 0.0, False]
    a, b, c = p.an, p.bn, p.cn
    r = R_RPM / RPM
    for k in range(N):
        y = x0 * RPM
        y_dot = x1 * RPM
        u = prrl_step(p, state, r, y / RPM, y_dot / RPM)
        u = min(max(u, -U_MAX), U_MAX)
        y_rec[k] = y
        u_rec[k] = u
        x0, x1 = rk4_plant(a, b, c, x0, x1, u, DT)
    return y_rec, u_rec


def run_python_control(p: PrrlParams):
    import control as ct
    import numpy as np

    a, b, c = p.an, p.bn, p.cn

    def update(t, x, u_in, params):
        x0, x1, z, s, started = x
        state = [z, s, started > 0.5]
        y = x0 * RPM
        y_dot = x1 * RPM
        u = prrl_step(p, state, u_in[0] / RPM, y / RPM, y_dot / RPM)
        u = min(max(u, -U_MAX), U_MAX)
        x0, x1 = rk4_plant(a, b, c, x0, x1, u, DT)
        return [x0, x1, state[0], state[1], 1.0]

    def output(t, x, u_in, params):
        return [x[0] * RPM]

    sys_ = ct.nlsys(update, output, inputs=["r"], outputs=["y"],
                    states=["y", "y_dot", "z", "s", "started"], dt=DT, name="prrl_loop")
    t = np.arange(N) * DT
    resp = ct.input_output_response(sys_, t, np.full(N, R_RPM), [0.0] * 5)
    return np.asarray(resp.outputs).reshape(-1)


# --------------------------------------------------------------------------
# OpenSMC


def run_opensmc(p: PrrlParams):
    import numpy as np
    from opensmc.controllers import ClassicalSMC
    from opensmc.core import Plant
    from opensmc.reaching import PowerRate
    from opensmc.simulator import Simulator
    from opensmc.surfaces import LinearSurface

    a, b, c = p.an, p.bn, p.cn

    class PaperPlant(Plant):
        """y'' = -An y' - Bn y + Cn sat(u), state [y, y'] in krpm."""

        def __init__(self):
            super().__init__(n_states=2, n_inputs=1, n_outputs=1, name="paper")

        def dynamics(self, t, x, u, d=None):
            v = min(max(float(np.atleast_1d(u)[0]), -U_MAX), U_MAX)
            return np.array([x[1], -a * x[1] - b * x[0] + c * v])

    # First-order SMC on s = e' + lc e (lc = kp / kd = 80 1/s, the sliding
    # bandwidth of our design) with OpenSMC's power-rate law and our k and
    # alpha: u = J k |s|^alpha sign(s). With a pluggable surface OpenSMC's
    # ClassicalSMC has no equivalent control, so J (V per unit of the law)
    # is a plain gain, chosen so that the loop settles within 2 % in 0.5 s.
    lc = p.kp / p.kd
    ctl = ClassicalSMC(surface=LinearSurface(c=lc), reaching=PowerRate(k=p.k, alpha=p.alpha),
                       J=2.5)
    sim = Simulator(dt=DT, T=DURATION - DT, method="rk4")
    res = sim.run(ctl, PaperPlant(), ref_fn=lambda t: np.array([R_RPM / RPM, 0.0]))
    return res["x"][:, 0] * RPM, len(res["t"])


# --------------------------------------------------------------------------


def native_ns_per_step() -> dict | None:
    """Runs the Rust example ``sim_loop`` (release) and returns its JSON."""
    cmd = ["cargo", "run", "--quiet", "--release", "-p", "smc-benches", "--example",
           "sim_loop", "--", "100"]
    try:
        out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError) as err:
        print(f"  (native reference not available: {err})")
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--in-venv", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--no-venv", action="store_true",
                    help="run in the current interpreter (peers must be installed)")
    ap.add_argument("--reinstall", action="store_true", help="rebuild our package")
    ap.add_argument("--quick", action="store_true", help="fewer repetitions, 1,000 MC runs")
    ap.add_argument("--out", default=str(ROOT / "target" / "compare.json"))
    args = ap.parse_args()
    if not (args.in_venv or args.no_venv):
        ensure_venv(args.reinstall)

    import numpy as np
    import smc

    import control
    import opensmc

    reps_fast = 5 if args.quick else 20
    reps_slow = 1 if args.quick else 3
    mc_runs = 1_000 if args.quick else 10_000
    results: dict = {
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                    "load_before": os.getloadavg()[0]},
        "versions": {"smc": smc.__version__, "opensmc": opensmc.__version__,
                     "control": control.__version__, "numpy": np.__version__},
    }

    controller = smc.Prrl2Smc()
    scenario = smc.Scenario()
    assert scenario.n_samples == N
    p = PrrlParams(controller.to_dict())

    print(f"scenario: paper plant, PRRL 2-SMC, step to {R_RPM:.0f} rpm, RK4, "
          f"{1 / DT:.0f} Hz, {DURATION} s ({N} steps)")

    # the lean path: only what the numba and JAX loops record (t, y, u)
    lean = ["y_true", "u", "u_applied"]
    t_np, (y_np, u_np) = best_time(lambda: run_numpy(p), reps_slow)
    # python-control takes about 2 ms per step here: one repetition.
    t_pc, y_pc = best_time(lambda: run_python_control(p), 1)
    t_os, (y_os, n_os) = best_time(lambda: run_opensmc(p), reps_slow)

    # the peers a performance-minded user picks: numba and JAX, compiled
    # before timing (their compile time is reported apart)
    import jax

    import fast_peers as fp

    pr = fp.params_tuple(p, DT, U_MAX)
    r_model = R_RPM / RPM
    t0 = time.perf_counter()
    nb_run, nb_mc = fp.numba_runner()
    nb_run(pr, r_model, N)
    compile_nb = time.perf_counter() - t0
    t0 = time.perf_counter()
    jx_run, jx_mc, jax_version = fp.jax_runner(pr, r_model, N)
    jax.block_until_ready(jx_run())
    compile_jx = time.perf_counter() - t0
    # ours and the two compiled peers take turns (see `interleaved`)
    single = interleaved({
        "ours": lambda: smc.simulate(controller, scenario),
        "lean": lambda: smc.simulate(controller, scenario, record=lean),
        "numba": lambda: nb_run(pr, r_model, N),
        "jax": lambda: jax.block_until_ready(jx_run()),
    }, reps_fast)
    t_ours, res = single["ours"]
    t_lean, res_lean = single["lean"]
    t_nb, (y_nb, u_nb) = single["numba"]
    t_jx, (y_jx, u_jx) = single["jax"]
    y_ours = np.asarray(res.y_true)
    u_ours = np.asarray(res.u_applied)
    assert np.array_equal(np.asarray(res_lean.y_true), y_ours)
    y_jx, u_jx = np.asarray(y_jx), np.asarray(u_jx)
    import numba

    results["versions"].update({"numba": numba.__version__, "jax": jax_version})

    dy_np = float(np.max(np.abs(y_ours - y_np)))
    du_np = float(np.max(np.abs(u_ours - u_np)))
    dy_pc = float(np.max(np.abs(y_ours - y_pc)))
    agree = dy_np <= 1e-9 * R_RPM and du_np <= 1e-9 * U_MAX and dy_pc <= 1e-9 * R_RPM
    print("\nagreement with ours (max abs difference over the run):")
    print(f"  numpy re-implementation: y {dy_np:.3e} rpm, u {du_np:.3e} V"
          f"{'  (bit-identical)' if dy_np == 0.0 and du_np == 0.0 else ''}")
    print(f"  python-control (same law in an nlsys): y {dy_pc:.3e} rpm")
    print(f"  OpenSMC (a different controller): final speed {y_os[-1]:.1f} rpm vs ours "
          f"{y_ours[-1]:.1f} rpm; both within 2 % of the set point: "
          f"{abs(y_os[-1] - R_RPM) < 20 and abs(y_ours[-1] - R_RPM) < 20}")
    dy_nb = float(np.max(np.abs(y_ours - y_nb)))
    du_nb = float(np.max(np.abs(u_ours - u_nb)))
    dy_jx = float(np.max(np.abs(y_ours - y_jx)))
    du_jx = float(np.max(np.abs(u_ours - u_jx)))
    print(f"  numba (@njit, same law and order): y {dy_nb:.3e} rpm, u {du_nb:.3e} V")
    print(f"  JAX (lax.scan, jit, float64): y {dy_jx:.3e} rpm, u {du_jx:.3e} V "
          "(XLA's tanh is its own polynomial, not libm's)")
    agree = agree and dy_nb <= 1e-9 * R_RPM and du_nb <= 1e-9 * U_MAX
    print(f"  -> same-law trajectories agree to 1e-9: {agree}")

    # alpha = 0.7: a general power in every step, ours and numba alike
    ctrl07 = smc.Prrl2Smc(alpha=0.7)
    p07 = PrrlParams(ctrl07.to_dict())
    pr07 = fp.params_tuple(p07, DT, U_MAX)
    nb_run(pr07, r_model, N)
    at07 = interleaved({
        "ours": lambda: smc.simulate(ctrl07, scenario, record=lean),
        "numba": lambda: nb_run(pr07, r_model, N),
    }, reps_fast)
    t_ours07, res07 = at07["ours"]
    t_nb07, (y_nb07, _) = at07["numba"]
    dy_nb07 = float(np.max(np.abs(np.asarray(res07.y_true) - y_nb07)))

    per = {
        "ours (smc.simulate, every signal)": t_ours / N,
        "ours (smc.simulate, record=t, y, u)": t_lean / N,
        "numba @njit loop": t_nb / N,
        "JAX lax.scan (jit)": t_jx / N,
        "numpy (Python loop)": t_np / N,
        "python-control input_output_response": t_pc / N,
        "OpenSMC ClassicalSMC + PowerRate": t_os / n_os,
    }
    base = per["ours (smc.simulate, every signal)"]
    print("\ntime per simulated step (best of the repetitions):")
    for name, s in per.items():
        print(f"  {name:40s} {s * 1e9:12.1f} ns   {s / base:10.1f} x ours")
    ratio_os = per["OpenSMC ClassicalSMC + PowerRate"] / base
    fastest_peer = min(per["numba @njit loop"], per["JAX lax.scan (jit)"])
    print(f"  (compile, not timed above: numba {compile_nb:.2f} s, JAX {compile_jx:.2f} s)")
    base_lean = per["ours (smc.simulate, record=t, y, u)"]
    # the target is set against the numba loop; the faster of the two
    # peers (JAX on some runs) is the stricter comparison, printed as well
    nb_over_lean = per["numba @njit loop"] / base_lean
    print(f"  numba vs ours recording t, y, u: {nb_over_lean:.2f}x "
          f"(target >= 1.3x: {'met' if nb_over_lean >= 1.3 else 'missed'})")
    print(f"  the faster of numba and JAX vs ours: {fastest_peer / base:.2f}x with every signal "
          f"recorded, {fastest_peer / base_lean:.2f}x recording t, y, u "
          f"({'at least' if fastest_peer / base_lean >= 1.3 else 'below'} 1.3x)")
    print(f"  alpha = 0.7 (a general power), recording t, y, u: ours {t_ours07 / N * 1e9:.1f} ns, "
          f"numba {t_nb07 / N * 1e9:.1f} ns per step: numba / ours {t_nb07 / t_ours07:.2f}x "
          f"(target >= 1: {'met' if t_nb07 >= t_ours07 else 'missed'}); trajectories agree to "
          f"{dy_nb07:.1e} rpm")

    native = native_ns_per_step()
    if native is not None:
        over = base * 1e9 / native["fresh_any"] - 1.0
        print(f"\nPython smc.simulate vs the native run of the same controller "
              f"(Rust simulate, AnyController): {base * 1e9:.1f} vs "
              f"{native['fresh_any']:.1f} ns/step: {100 * over:+.1f} % "
              f"(target within 10 %: {'met' if over <= 0.10 else 'missed'})")
        print(f"  native with reused buffers and the concrete controller: "
              f"{native['into_concrete']:.1f} ns/step")

    print(f"\nMonte Carlo, ours: {mc_runs} runs x {DURATION} s at {1 / DT:.0f} Hz, "
          "dA, dB, dC uniform within 20 % of An, Bn, Cn")
    an, bn, cn = paper_model()
    threads = sorted({1, os.cpu_count() or 1})

    def ours_mc(nt: int):
        return smc.montecarlo(controller, scenario, mc_runs, da_max=0.2 * an, db_max=0.2 * bn,
                              dc_max=0.2 * cn, seed=1, n_threads=nt)

    da, db, dc = fp.uniform_deviations(mc_runs, an, bn, cn)
    nb_mc(pr, r_model, N, da[:2], db[:2], dc[:2])
    jax.block_until_ready(jx_mc(da, db, dc))
    # ours on every thread count and the two peers take turns, best of
    # reps_slow each (see `interleaved`)
    contenders = {f"ours {nt}": (lambda nt=nt: ours_mc(nt)) for nt in threads}
    contenders["numba"] = lambda: nb_mc(pr, r_model, N, da, db, dc)
    contenders["jax"] = lambda: jax.block_until_ready(jx_mc(da, db, dc))
    timed = interleaved(contenders, reps_slow)
    mc = {nt: timed[f"ours {nt}"][0] for nt in threads}
    out = timed[f"ours {threads[-1]}"][1]
    for nt in threads:
        el = mc[nt]
        print(f"  {nt} thread(s): {el:.2f} s, {el / (mc_runs * N) * 1e9:.1f} ns/step"
              f"{'' if nt == 1 else f', speed-up {mc[1] / el:.2f}x'}")
    t_nbmc, fin_nb = timed["numba"]
    t_jxmc, fin_jx = timed["jax"]
    print(f"  numba prange (final speed only): {t_nbmc:.2f} s; JAX vmap (final speed only): "
          f"{t_jxmc:.2f} s; both settle near {float(np.median(fin_nb)):.1f} / "
          f"{float(np.median(np.asarray(fin_jx))):.1f} rpm (median final speed)")
    best_mc_peer = min(t_nbmc, t_jxmc)
    print(f"  ours (with the per-run metrics) vs the faster of them: "
          f"{best_mc_peer / mc[threads[-1]]:.2f}x (target >= 2x: "
          f"{'met' if best_mc_peer / mc[threads[-1]] >= 2.0 else 'missed'})")
    all_cores = mc[threads[-1]] * (10_000 / mc_runs)
    print(f"  10,000 runs on {threads[-1]} cores: {all_cores:.2f} s "
          f"(target <= 5 s: {'met' if all_cores <= 5.0 else 'missed'})")
    del out

    results.update({
        "steps": N,
        "ns_per_step": {k: v * 1e9 for k, v in per.items()},
        "opensmc_over_ours": ratio_os,
        "agreement": {"numpy_y": dy_np, "numpy_u": du_np, "python_control_y": dy_pc},
        "native": native,
        "montecarlo": {"runs": mc_runs, "seconds_by_threads": mc,
                       "numba_prange": t_nbmc, "jax_vmap": t_jxmc},
        "alpha_0_7": {"ours_ns_per_step": t_ours07 / N * 1e9, "numba_ns_per_step": t_nb07 / N * 1e9,
                      "agreement_y": dy_nb07},
        "peers": {"numba_ns_per_step": t_nb / N * 1e9, "jax_ns_per_step": t_jx / N * 1e9,
                  "compile_s": {"numba": compile_nb, "jax": compile_jx},
                  "agreement": {"numba_y": dy_nb, "numba_u": du_nb, "jax_y": dy_jx,
                                "jax_u": du_jx}},
        "load_after": os.getloadavg()[0],
    })
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(results, indent=2))
    print(f"\nresults written to {args.out}; load average {os.getloadavg()[0]:.2f}")
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
