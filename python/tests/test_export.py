"""The Rust export of a controller (`Controller.to_rust`, `Design.to_rust`,
motor_plant::export::to_rust) compiles as printed in a scratch cargo
project that depends on smc-core by path (built offline), and builds the
controller the Python object holds: every family, both floats, with its
`y'` estimator and its encoder observer, stepped on one recorded sequence
of measurements (measured `y` and `y'`; `y` alone, through the
estimator; the raw count, through either observer). In f64 the outputs
are the Python controller's bit for bit (for the count, which Python
does not step, the outputs of the controller built in Rust from the
Python object's JSON, `ControllerSetup::build`, the object Python holds).
In f32 the outputs are bit for bit those of the Python object's f32
controller (`with_float("f32")`; for the count, `build_as::<f32>` of its
JSON), and within f32's drift of the f64 outputs; the const form equals
the fn form bit for bit."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import smc

ROOT = Path(__file__).resolve().parents[2]
DESIGNED = ("prrl", "eker", "smc", "super_twisting", "pid")
N = 400
CPR, BITS = 65536, 16
FAULT = 4


def design() -> smc.Design:
    return smc.Design(smc.Fopdt(0.125, 0.004, 0.06), u_max=24.0, uncertainty=0.1, speed=1200.0,
                      load=1500.0, bandwidth=40.0)


def families() -> dict[str, smc.Controller]:
    """One controller per family and member: every switching function and
    reaching law of the spec tables, both estimators."""
    return {
        "prrl": smc.Prrl2Smc(),
        "prrl_printed": smc.Prrl2Smc(printed=True, alpha=0.7),
        "prrl_on_surface": smc.Prrl2Smc(on_surface=True),
        "eker_tanh": smc.Eker2Smc(),
        "eker_sign": smc.Eker2Smc(switching=smc.Sign()),
        "eker_sat": smc.Eker2Smc(switching=smc.Saturation(0.5)),
        "eker_smooth": smc.Eker2Smc(switching=smc.Smooth(0.2), bumpless=False),
        "r2_constant": smc.Reaching2Smc(reaching=smc.ConstantRate(2.0, smc.Tanh(0.5))),
        "r2_exponential": smc.Reaching2Smc(reaching=smc.Exponential(2.0, 5.0), switching=smc.Sign()),
        "r2_power": smc.Reaching2Smc(reaching=smc.PowerRate(20.0, 0.6)),
        "r2_double": smc.Reaching2Smc(reaching=smc.DoublePower(2.0, 1.5, 3.0, 0.5)),
        "smc": smc.Smc(),
        "smc_reaching": smc.SmcReaching(reaching=smc.Exponential(2.0, 5.0, smc.Smooth(0.3))),
        "super_twisting": smc.SuperTwisting(),
        "pid": smc.Pid(kp=2.0, ki=20.0, kd=0.01),
        "pid_zn": smc.PidZn(),
        "pid_zn_curve": smc.PidZn(method="reaction_curve", derivative_on_error=False),
        "prrl_levant": smc.Prrl2Smc(estimator=smc.Levant(2000.0, substeps=2)),
        "smc_difference": smc.Smc(estimator=smc.FilteredDifference(0.0)),
        "prrl_implicit": smc.Prrl2Smc(discretisation="implicit"),
        "r2_power_implicit": smc.Reaching2Smc(reaching=smc.PowerRate(20.0, 0.6), discretisation="implicit"),
        "smc_implicit": smc.Smc(discretisation="implicit"),
        "super_twisting_implicit": smc.SuperTwisting(discretisation="implicit"),
        "smc_reaching_implicit": smc.SmcReaching(reaching=smc.ConstantRate(200.0), discretisation="implicit"),
        "prrl_shaped": smc.Prrl2Smc().with_shaper(20_000.0, 500_000.0),
        "eker_shaped": smc.Eker2Smc().with_shaper(20_000.0, 500_000.0),
        "r2_formula": smc.Reaching2Smc(
            reaching=smc.FormulaRate("k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s", k=20.0, phi=0.5, q=1.0)),
        "eker_formula": smc.Eker2Smc(switching=smc.FormulaSwitching("x/sqrt(x^2 + delta^2)", delta=0.2)),
    }


def observed(name: str, c: smc.Controller) -> dict[str, smc.Controller]:
    """`c` fed by either observer (the model observer's feed-forward too,
    where the controller takes it)."""
    out = {
        f"{name}_tracking": c.with_observer(smc.TrackingObserver(CPR, counter_bits=BITS)),
        f"{name}_model": c.with_observer(smc.ModelObserver(CPR, counter_bits=BITS)),
    }
    if not name.startswith("pid"):
        out[f"{name}_ff"] = c.with_observer(smc.ModelObserver(CPR, counter_bits=BITS, feed_forward=True))
    return out


def inputs() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A reference of 2000 rpm, a measured speed that rises with some
    ripple (rpm, rpm/s), and the count of a 16-bit counter on an encoder
    of 65,536 counts per revolution turning at that speed."""
    i = np.arange(N)
    y = 2000.0 * (1.0 - np.exp(-i / 80.0)) + 15.0 * np.sin(i / 7.0)
    y_dot = np.gradient(y, 1e-4)
    revs = np.cumsum(y / 60.0 * 1e-4)
    counts = np.floor(revs * CPR).astype(np.int64) % (1 << BITS)
    return np.full(N, 2000.0), y, y_dot, counts


def python_run(ctrl: smc.Controller, measured: bool) -> tuple[np.ndarray, np.ndarray]:
    r, y, y_dot, _ = inputs()
    ctrl.reset()
    outs = [ctrl.step(r[k], y[k], y_dot[k] if measured else None) for k in range(N)]
    return np.array([o.u for o in outs]), np.array([o.status for o in outs])


def toolchain() -> str | None:
    text = (ROOT / "rust-toolchain.toml").read_text()
    m = re.search(r'channel\s*=\s*"([^"]+)"', text)
    return m.group(1) if m else None


def _bits(x: float) -> str:
    return f"0x{int(np.float64(x).view(np.uint64)):016x}"


def _inputs_table() -> str:
    r, y, y_dot, counts = inputs()
    k = smc.RPM_PER_UNIT  # the Python API's rpm -> krpm, as the bindings (and simulate) do it
    rows = ",\n".join(
        f"    ({_bits(a / k)}, {_bits(b / k)}, {_bits(c / k)}, {int(n)})" for a, b, c, n in zip(r, y, y_dot, counts)
    )
    return f"const INPUTS: [(u64, u64, u64, u32); {N}] = [\n{rows}\n];\n"


RUN = """use smc_core::{Controller, Measurement, Real, Reference};
fn hex(b: u64) -> f64 {
    f64::from_bits(b)
}
/// `sensing`: 0 measured y and y', 1 y alone, 2 the raw count.
fn outputs<T: Real, C: Controller<T>>(sensing: u8, mut c: C) -> Vec<(u64, u8)> {
    INPUTS
        .iter()
        .map(|&(r, y, yd, n)| {
            let m = match sensing {
                0 => Measurement::full(T::c(hex(y)), T::c(hex(yd))),
                1 => Measurement::speed(T::c(hex(y))),
                _ => Measurement::count(n),
            };
            let o = c.step(&Reference::new(T::c(hex(r)), T::zero(), T::zero()), &m);
            (o.u.to_f64_lossless().to_bits(), o.status.0)
        })
        .collect()
}
fn run<T: Real, C: Controller<T>>(name: &str, sensing: u8, c: C) {
    for (u, status) in outputs(sensing, c) {
        println!("{name} {u} {status}");
    }
}
"""


def _cargo(tmp_path: Path, deps: str) -> dict[str, str]:
    core = (ROOT / "crates" / "smc-core").as_posix()
    (tmp_path / "Cargo.toml").write_text(
        '[package]\nname = "export-check"\nversion = "0.0.0"\nedition = "2024"\npublish = false\n\n'
        "[dependencies]\n" + deps.replace("CORE", core) + "\n[workspace]\n"
    )
    shutil.copy(ROOT / "Cargo.lock", tmp_path / "Cargo.lock")
    env = dict(os.environ)
    tc = toolchain()
    if tc:
        env["RUSTUP_TOOLCHAIN"] = tc
    env["CARGO_TARGET_DIR"] = str(tmp_path / "target")
    return env


def _parse(stdout: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    rows: dict[str, list[tuple[int, int]]] = {}
    for line in stdout.split("\n"):
        if line:
            name, u, status = line.split()
            rows.setdefault(name, []).append((int(u), int(status)))
    return {
        name: (np.array([u for u, _ in v], dtype=np.uint64).view(np.float64), np.array([s for _, s in v]))
        for name, v in rows.items()
    }


def test_snippet_text_and_refusals() -> None:
    d = design()
    for c in DESIGNED:
        text = d.to_rust(c, "f32")
        assert "pub fn controller()" in text and "use smc_core::{" in text
        assert "smc_core::controller::" not in text and "smc_core::switching::" not in text
        assert "_f32" in text and "_f64" not in text
        assert "WithEstimator::checked" in text and "FilteredDifference::new" in text
    assert "ModelObserver::new" in d.to_rust("prrl", "f64", encoder=(CPR, BITS))
    with pytest.raises(ValueError, match="controller"):
        d.to_rust("lqr")
    with pytest.raises(ValueError, match="float"):
        d.to_rust("prrl", "f16")
    with pytest.raises(ValueError, match="name"):
        d.to_rust("prrl", name="not an ident")
    with pytest.raises(ValueError, match="encoder"):
        d.to_rust("prrl", encoder=(0, 16))
    c = smc.Prrl2Smc()
    for kwargs, param in [({"float": "f16"}, "float"), ({"form": "static"}, "form"),
                          ({"name": "fn"}, "name"), ({"name": "9a"}, "name")]:
        with pytest.raises(ValueError, match=f"`{param}`"):
            c.to_rust(**kwargs)
    # what has no const constructor: refused naming `form`
    fams = families()
    for name in ("smc", "smc_reaching", "super_twisting", "pid", "pid_zn", "eker_sat", "eker_smooth",
                 "r2_constant", "r2_exponential", "r2_double", "prrl_levant", "r2_formula", "eker_formula"):
        with pytest.raises(ValueError, match="`form`"):
            fams[name].to_rust("f32", form="const")
    with pytest.raises(ValueError, match="`form`.*tracking"):
        fams["prrl"].with_observer(smc.TrackingObserver(CPR, counter_bits=BITS)).to_rust(form="const")
    with pytest.raises(ValueError, match="`k2`"):
        smc.SuperTwisting(k2=1e40).to_rust("f32")


def test_loop_design_text_and_refusals() -> None:
    """The speed loop's numbers: every number as the Rust literal of the
    design's own (the nearest f32 in f32), the encoder written out; bad
    arguments refused naming them. (The compile test below builds the
    loop from this text.)"""
    d = design()
    for fl in ("f32", "f64"):
        text = d.loop_design((1000, 16, 4000), float=fl)
        assert text.startswith("smc_core::speed_loop::LoopDesign {") and text.endswith("}")
        assert "encoder: smc_core::Encoder { cpr: 1000, counter_bits: 16, counter_modulus: Some(4000) }" in text
        lam = re.search(r" lambda1: ([^,]+),", text)
        assert lam is not None
        want = d.gains["lambda1"]
        if fl == "f32":  # the shortest literal of the f32, read as an f32
            assert np.float32(lam.group(1)) == np.float32(want)
        else:
            assert float(lam.group(1)) == want
    assert "counter_modulus: None" in d.loop_design((CPR, BITS))
    with pytest.raises(ValueError, match="float"):
        d.loop_design((CPR, BITS), float="f16")
    with pytest.raises(ValueError, match="`encoder`"):
        d.loop_design((0, 16))


@pytest.mark.skipif(shutil.which("cargo") is None, reason="needs cargo")
def test_exports_build_the_python_controllers(tmp_path: Path) -> None:
    """Every family x float x sensing, `fn` form, in one scratch crate
    (with num-traits' `std`, as the bindings are built: the f64 comparison
    is bit for bit)."""
    d = design()
    ctrls: dict[str, smc.Controller] = {}
    for name, c in families().items():
        ctrls[name] = c
        ctrls.update(observed(name, c))
    for c in DESIGNED:
        ctrls[f"design_{c}"] = d.controllers()[c]
    ctrls["design_prrl_implicit"] = d.prrl_implicit()
    ctrls["design_prrl_encoder"] = d.controllers()["prrl"].with_observer(smc.ModelObserver(CPR, counter_bits=BITS))
    # a counter of another modulus (the counts here wrap at 2^16: values
    # beyond 40,000 are none of its counts; supervised, that is a fault,
    # which this test does not expect)
    modulo = smc.ModelObserver(CPR, counter_bits=BITS, counter_modulus=40_000)
    ctrls["prrl_model_modulo"] = families()["prrl"].with_observer(modulo)
    ctrls["prrl_tracking_modulo"] = families()["prrl"].with_observer(
        smc.TrackingObserver(CPR, counter_bits=BITS, counter_modulus=40_000))
    (tmp_path / "src").mkdir()
    mods, calls = [], []
    for name, c in ctrls.items():
        sensings = (2,) if c.observer is not None else (0, 1)
        for fl in ("f32", "f64"):
            mod = f"{name}_{fl}"
            if name.startswith("design_"):
                enc = (CPR, BITS) if name.endswith("_encoder") else None
                text = d.to_rust(name.removeprefix("design_").removesuffix("_encoder"), fl, encoder=enc)
            else:
                text = c.to_rust(fl)
            (tmp_path / "src" / f"{mod}.rs").write_text(text)
            mods.append(f"mod {mod};")
            for s in sensings:
                calls.append(f'    run("{mod}_{s}", {s}, {mod}::controller().expect("builds"));')
        for s in sensings:
            # the controller Python holds, built in Rust from its JSON, in
            # f64 and (the f32 object's JSON) in f32
            calls.append(f'    reference("{name}_ref_{s}", {s}, r#"{c.to_json()}"#);')
            calls.append(f'    reference("{name}_ref32_{s}", {s}, r#"{c.with_float("f32").to_json()}"#);')
    main = (
        "\n".join(mods) + "\n" + RUN + _inputs_table()
        + "fn reference(name: &str, sensing: u8, json: &str) {\n"
        + "    let setup: smc_core::spec::ControllerSetup = serde_json::from_str(json).unwrap();\n"
        + "    match setup.float {\n"
        + "        smc_core::spec::Float::F64 => run::<f64, _>(name, sensing, setup.build().unwrap()),\n"
        + "        smc_core::spec::Float::F32 => run::<f32, _>(name, sensing, setup.build_as::<f32>().unwrap()),\n"
        + "    }\n}\n"
        + "fn main() {\n" + "\n".join(calls) + "\n}\n"
    )
    (tmp_path / "src" / "main.rs").write_text(main)
    env = _cargo(
        tmp_path,
        'smc-core = { path = "CORE", features = ["serde"] }\n'
        'serde_json = { version = "1.0", features = ["float_roundtrip"] }\n'
        # The bindings are built with num-traits' `std` (nalgebra enables
        # it), so powf is the host's; enable it here too, so that the f64
        # comparison is bit for bit (firmware uses libm's).
        'num-traits = { version = "0.2.19", default-features = false, features = ["std", "libm"] }\n',
    )
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--offline"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=1800
    )
    assert out.returncode == 0, out.stderr[-4000:]
    got = _parse(out.stdout)
    for name, c in ctrls.items():
        sensings = (2,) if c.observer is not None else (0, 1)
        for s in sensings:
            ref_u, ref_status = got[f"{name}_ref_{s}"]
            if s < 2:
                # the JSON round trip builds the controller Python steps
                want_u, want_status = python_run(c, measured=s == 0)
                assert np.array_equal(ref_u.view(np.uint64), want_u.view(np.uint64)), (name, s)
                assert np.array_equal(ref_status, want_status), (name, s)
            u, status = got[f"{name}_f64_{s}"]
            assert np.array_equal(u.view(np.uint64), ref_u.view(np.uint64)), (name, s)
            assert np.array_equal(status, ref_status), (name, s)
            assert not np.any(status & FAULT), (name, s)
            u32, status32 = got[f"{name}_f32_{s}"]
            ref32_u, ref32_status = got[f"{name}_ref32_{s}"]
            assert np.array_equal(u32.view(np.uint64), ref32_u.view(np.uint64)), (name, s)
            assert np.array_equal(status32, ref32_status), (name, s)
            if s < 2:
                # the f32 controller Python holds steps as the f32 export
                want_u, want_status = python_run(c.with_float("f32"), measured=s == 0)
                assert np.array_equal(u32.view(np.uint64), want_u.view(np.uint64)), (name, s)
                assert np.array_equal(status32, want_status), (name, s)
            assert np.all(np.isfinite(u32)) and not np.any(status32 & FAULT), (name, s)
            u_max = c.u_max
            assert np.max(np.abs(u32 - ref_u)) <= TOLERANCE.get(name, 0.01) * u_max, (
                name, s, np.max(np.abs(u32 - ref_u)) / u_max)


# f32 state drifts from f64 over the run; the command agrees to within a
# percent of the input limit, except where a discontinuous switching
# function turns on the sign of a sliding variable near zero
TOLERANCE: dict[str, float] = {}


@pytest.mark.skipif(shutil.which("cargo") is None, reason="needs cargo")
def test_const_exports_equal_the_fn_exports(tmp_path: Path) -> None:
    """form="const": the statics the compiler builds step bit for bit like
    the controllers the fn form builds at run time, for every setup the
    const constructors cover, both floats, with the estimator (y alone)
    and the model observer (the raw count), on a build without std (as on
    a microcontroller); a bad number fails the build and the message names
    the parameter."""
    d = design()
    fams = families()
    ctrls: dict[str, smc.Controller] = {}
    for name in ("prrl", "prrl_printed", "prrl_on_surface", "eker_tanh", "eker_sign", "r2_power",
                 "prrl_implicit", "r2_power_implicit", "prrl_shaped", "eker_shaped"):
        c = fams[name]
        ctrls[name] = c
        ctrls[f"{name}_model"] = c.with_observer(smc.ModelObserver(CPR, counter_bits=BITS))
    ctrls["prrl_ff"] = fams["prrl"].with_observer(smc.ModelObserver(CPR, counter_bits=BITS, feed_forward=True))
    ctrls["prrl_model_modulo"] = fams["prrl"].with_observer(
        smc.ModelObserver(CPR, counter_bits=BITS, counter_modulus=40_000))
    ctrls["prrl_plain_difference"] = smc.Prrl2Smc(estimator=smc.FilteredDifference(0.0))
    modules: dict[str, str] = {}
    calls = []
    for name, c in ctrls.items():
        for fl in ("f32", "f64"):
            modules[f"{name}_{fl}_fn"] = c.to_rust(fl)
            modules[f"{name}_{fl}_const"] = c.to_rust(fl, name="exported", form="const")
            for s in ((2,) if c.observer is not None else (0, 1)):
                calls.append(
                    f'    same("{name}_{fl}_{s}", {s}, {name}_{fl}_fn::controller().expect("builds"), '
                    f"{name}_{fl}_const::EXPORTED);"
                )
    for c in ("prrl", "prrl_implicit", "eker"):
        for fl in ("f32", "f64"):
            modules[f"design_{c}_{fl}_fn"] = d.to_rust(c, fl)
            modules[f"design_{c}_{fl}_const"] = d.to_rust(c, fl, name="exported", form="const")
            calls.append(
                f'    same("design_{c}_{fl}_1", 1, design_{c}_{fl}_fn::controller().expect("builds"), '
                f"design_{c}_{fl}_const::EXPORTED);"
            )
    enc = d.to_rust("prrl", "f32", name="exported", form="const", encoder=(CPR, BITS))
    assert "pub static EXPORTED: smc_core::Observed<" in enc
    modules["design_enc_f32_fn"] = d.to_rust("prrl", "f32", encoder=(CPR, BITS))
    modules["design_enc_f32_const"] = enc
    calls.append('    same("design_enc_f32_2", 2, design_enc_f32_fn::controller().expect("builds"), '
                 "design_enc_f32_const::EXPORTED);")
    # the designed speed loop from its numbers, built by the compiler: its
    # controller is the one the fn export of the design builds
    for fl in ("f32", "f64"):
        numbers = d.loop_design((CPR, BITS), float=fl)
        assert numbers.startswith("smc_core::speed_loop::LoopDesign {")
        modules[f"design_loop_{fl}"] = (
            f"pub static LOOP: smc_core::speed_loop::PrrlSpeedLoop<{fl}> =\n"
            f"    match smc_core::speed_loop::PrrlSpeedLoop::<{fl}>::new_const(&{numbers}) {{\n"
            "        Ok(l) => l,\n        Err(e) => e.fail_build(),\n    };\n"
        )
        modules[f"design_enc_{fl}_fn_loop"] = d.to_rust("prrl", fl, encoder=(CPR, BITS))
        calls.append(f'    same("design_loop_{fl}_2", 2, design_enc_{fl}_fn_loop::controller().expect("builds"), '
                     f"*design_loop_{fl}::LOOP.controller());")
    main = (
        "\n".join(f"mod {m};" for m in modules) + "\n" + RUN + _inputs_table()
        + "fn same<T: Real, A: Controller<T>, B: Controller<T>>(name: &str, sensing: u8, a: A, b: B) {\n"
        + "    let (a, b) = (outputs(sensing, a), outputs(sensing, b));\n"
        + "    assert!(a.iter().all(|o| o.1 & 4 == 0), \"{name}: fault\");\n"
        + "    assert_eq!(a, b, \"{name}\");\n"
        + "    println!(\"same {name}\");\n}\n"
        + "fn main() {\n" + "\n".join(calls) + "\n    let _ = run::<f64, smc_core::Pid<f64>>;\n}\n"
    )
    (tmp_path / "src").mkdir()
    for mod, text in modules.items():
        (tmp_path / "src" / f"{mod}.rs").write_text(text)
    (tmp_path / "src" / "main.rs").write_text(main)
    # num-traits without `std`, as on a microcontroller
    env = _cargo(tmp_path, 'smc-core = { path = "CORE" }\n')
    out = subprocess.run(["cargo", "run", "--quiet", "--offline"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=1800)
    assert out.returncode == 0, out.stderr[-4000:]
    for call in calls:
        label = call.split('"')[1]
        assert f"same {label}" in out.stdout, label
    good = modules["prrl_f32_const"]
    for pattern, replacement, panic in [
        # a mistyped number: the build fails, naming the parameter
        (r"lambda1: [0-9.e+-]+", "lambda1: -1.0", "lambda1"),
        # a negative time constant of the estimator
        (r"(FilteredDifference::<f32>::new_const\([^,]+, )[^)]+\)", r"\g<1>-1.0_f32)", "tau"),
    ]:
        bad = re.sub(pattern, replacement, good, count=1)
        assert bad != good
        (tmp_path / "src" / "prrl_f32_const.rs").write_text(bad)
        out = subprocess.run(["cargo", "build", "--quiet", "--offline"], cwd=tmp_path, env=env,
                             capture_output=True, text=True, timeout=900)
        assert out.returncode != 0
        assert f"evaluation panicked: {panic}" in out.stderr, out.stderr[-3000:]
