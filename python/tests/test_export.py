"""The firmware snippet of smc.Design.to_rust() compiles as printed in a
scratch cargo project that depends on smc-core by path (built offline),
and the controller it builds steps like the Python one: bit for bit in
f64, within f32 rounding in f32."""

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
CONTROLLERS = ("prrl", "eker", "smc", "super_twisting", "pid")
N = 400


def design() -> smc.Design:
    return smc.Design(smc.Fopdt(0.125, 0.004, 0.06), u_max=24.0, uncertainty=0.1, speed=1200.0,
                      load=1500.0, bandwidth=40.0)


def inputs() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A reference of 2000 rpm and a measured speed that rises with some
    ripple (rpm, rpm/s)."""
    i = np.arange(N)
    y = 2000.0 * (1.0 - np.exp(-i / 80.0)) + 15.0 * np.sin(i / 7.0)
    y_dot = np.gradient(y, 1e-4)
    return np.full(N, 2000.0), y, y_dot


def python_run(ctrl: smc.Controller) -> np.ndarray:
    r, y, y_dot = inputs()
    return np.array([ctrl.step(r[k], y[k], y_dot[k]).u for k in range(N)])


def toolchain() -> str | None:
    text = (ROOT / "rust-toolchain.toml").read_text()
    m = re.search(r'channel\s*=\s*"([^"]+)"', text)
    return m.group(1) if m else None


def test_snippet_text_names_only_root_exports() -> None:
    d = design()
    for c in CONTROLLERS:
        text = d.to_rust(c, "f32")
        assert "use smc_core::{" in text and "pub fn controller()" in text
        assert "smc_core::controller::" not in text and "smc_core::switching::" not in text
        assert "_f32" in text and "_f64" not in text
    with pytest.raises(ValueError, match="controller"):
        d.to_rust("lqr")
    with pytest.raises(ValueError, match="float"):
        d.to_rust("prrl", "f16")
    with pytest.raises(ValueError, match="name"):
        d.to_rust("prrl", name="not an ident")


@pytest.mark.skipif(shutil.which("cargo") is None, reason="needs cargo")
def test_snippets_compile_and_match_the_python_controllers(tmp_path: Path) -> None:
    d = design()
    r, y, y_dot = inputs()
    k = 1.0 / smc.RPM_PER_UNIT  # the Python API's rpm -> krpm, as the bindings do it
    def bits(x: float) -> str:
        return f"0x{int(np.float64(x).view(np.uint64)):016x}"

    rows = ",\n".join(f"    ({bits(a * k)}, {bits(b * k)}, {bits(c * k)})" for a, b, c in zip(r, y, y_dot))
    (tmp_path / "src").mkdir()
    mods, calls = [], []
    for c in CONTROLLERS:
        for fl in ("f32", "f64"):
            name = f"{c}_{fl}"
            (tmp_path / "src" / f"{name}.rs").write_text(d.to_rust(c, fl))
            mods.append(f"mod {name};")
            calls.append(f'    run_{fl}("{name}", {name}::controller().expect("builds"));')
    main = (
        "\n".join(mods)
        + "\nuse smc_core::{Controller, Measurement, Reference};\n"
        + "fn hex(b: u64) -> f64 {\n    f64::from_bits(b)\n}\n"
        + f"const INPUTS: [(u64, u64, u64); {N}] = [\n{rows}\n];\n"
        + "fn run_f64(name: &str, mut c: impl Controller<f64>) {\n"
        + "    for (r, y, yd) in INPUTS {\n"
        + "        let o = c.step(&Reference::new(hex(r), 0.0, 0.0), &Measurement::full(hex(y), hex(yd)));\n"
        + "        println!(\"{name} {}\", o.u.to_bits());\n"
        + "    }\n"
        + "}\n"
        + "fn run_f32(name: &str, mut c: impl Controller<f32>) {\n"
        + "    for (r, y, yd) in INPUTS {\n"
        + "        let o = c.step(&Reference::new(hex(r) as f32, 0.0, 0.0), &Measurement::full(hex(y) as f32, hex(yd) as f32));\n"
        + "        println!(\"{name} {}\", (o.u as f64).to_bits());\n"
        + "    }\n"
        + "}\n"
        + "fn main() {\n" + "\n".join(calls) + "\n}\n"
    )
    (tmp_path / "src" / "main.rs").write_text(main)
    core = (ROOT / "crates" / "smc-core").as_posix()
    (tmp_path / "Cargo.toml").write_text(
        '[package]\nname = "snippet-check"\nversion = "0.0.0"\nedition = "2024"\npublish = false\n\n'
        f'[dependencies]\nsmc-core = {{ path = "{core}" }}\n'
        # The bindings are built with num-traits' `std` (nalgebra enables
        # it), so powf/exp are the host's; enable it here too, so that the
        # f64 comparison is bit for bit (firmware uses libm's).
        'num-traits = { version = "0.2.19", default-features = false, features = ["std", "libm"] }\n'
        "\n[workspace]\n"
    )
    shutil.copy(ROOT / "Cargo.lock", tmp_path / "Cargo.lock")
    env = dict(os.environ)
    tc = toolchain()
    if tc:
        env["RUSTUP_TOOLCHAIN"] = tc
    env["CARGO_TARGET_DIR"] = str(tmp_path / "target")
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--offline"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900
    )
    assert out.returncode == 0, out.stderr[-4000:]
    got: dict[str, list[float]] = {}
    for line in out.stdout.split("\n"):
        if line:
            name, bits = line.split()
            got.setdefault(name, []).append(float(np.uint64(int(bits)).view(np.float64)))
    ctrls = d.controllers()
    for c in CONTROLLERS:
        want = python_run(ctrls[c])
        f64 = np.array(got[f"{c}_f64"])
        assert np.array_equal(f64.view(np.uint64), want.view(np.uint64)), c
        f32 = np.array(got[f"{c}_f32"])
        assert np.all(np.isfinite(f32)), c
        # f32 state drifts a little from f64 over the run; the command agrees
        # to well within a percent of the input limit
        assert np.max(np.abs(f32 - want)) <= 0.01 * 24.0, (c, np.max(np.abs(f32 - want)))


def _scratch_project(tmp_path: Path, modules: dict[str, str], main: str) -> dict[str, str]:
    """A cargo project depending on smc-core by path, with num-traits
    without `std`: smc-core then computes exp_m1 and exp with the libm
    crate, as on a microcontroller."""
    (tmp_path / "src").mkdir(exist_ok=True)
    for name, text in modules.items():
        (tmp_path / "src" / f"{name}.rs").write_text(text)
    (tmp_path / "src" / "main.rs").write_text("\n".join(f"mod {m};" for m in modules) + "\n" + main)
    core = (ROOT / "crates" / "smc-core").as_posix()
    (tmp_path / "Cargo.toml").write_text(
        '[package]\nname = "const-check"\nversion = "0.0.0"\nedition = "2024"\npublish = false\n\n'
        f'[dependencies]\nsmc-core = {{ path = "{core}" }}\n\n[workspace]\n'
    )
    shutil.copy(ROOT / "Cargo.lock", tmp_path / "Cargo.lock")
    env = dict(os.environ)
    tc = toolchain()
    if tc:
        env["RUSTUP_TOOLCHAIN"] = tc
    env["CARGO_TARGET_DIR"] = str(tmp_path / "target")
    return env


@pytest.mark.skipif(shutil.which("cargo") is None, reason="needs cargo")
def test_const_snippets_equal_the_run_time_controllers(tmp_path: Path) -> None:
    """form="const": the static the compiler builds steps bit for bit like
    the controller the fn form builds at run time (on a build without std,
    as firmware is), with and without the observer; a bad number in it
    fails the build and the message names the parameter."""
    d = design()
    cases = [("prrl", "f32"), ("prrl", "f64"), ("eker", "f32")]
    modules: dict[str, str] = {}
    for c, fl in cases:
        modules[f"{c}_{fl}_fn"] = d.to_rust(c, fl)
        modules[f"{c}_{fl}_const"] = d.to_rust(c, fl, name="designed", form="const")
    modules["obs_const"] = d.to_rust("prrl", "f32", name="designed", form="const", encoder=(65536, 16))
    assert "pub static DESIGNED: Observed<" in modules["obs_const"]
    with pytest.raises(ValueError, match="form"):
        d.to_rust("smc", "f32", form="const")
    with pytest.raises(ValueError, match="form"):
        d.to_rust("prrl", "f32", form="static")
    with pytest.raises(ValueError, match="encoder"):
        d.to_rust("prrl", "f32", encoder=(65536, 16))
    dt = d.gains["dt"]
    bw = min(2.0 * d.gains["omega_s"], 0.25 / dt)
    compare = "".join(
        f'    same("{c}_{fl}", {c}_{fl}_fn::controller().expect("builds"), {c}_{fl}_const::DESIGNED);\n'
        for c, fl in cases
    )
    main = (
        "use smc_core::{Controller, Encoder, Measurement, ModelObserver, Real, Reference};\n"
        "fn same<T: Real, A: Controller<T>, B: Controller<T>>(name: &str, mut a: A, mut b: B) {\n"
        "    for k in 0..2000 {\n"
        "        let y = T::c(2.0 * (1.0 - (-(k as f64) / 300.0).exp()) + 0.01 * (k as f64 / 7.0).sin());\n"
        "        let m = Measurement::full(y, T::c(0.5));\n"
        "        let r = Reference::constant(T::c(2.0));\n"
        "        assert_eq!(a.step(&r, &m), b.step(&r, &m), \"{name} at {k}\");\n"
        "    }\n"
        "    println!(\"same {name}\");\n"
        "}\n"
        "fn main() {\n"
        + compare
        + "    let s = obs_const::DESIGNED;\n"
        + "    let enc = Encoder::new(65536, 16).unwrap();\n"
        + f"    let runtime = ModelObserver::<f32>::new(&obs_const::DESIGNED_CONFIG.model, enc, {dt!r}_f64 as f32, {bw!r}_f64 as f32).unwrap();\n"
        + "    assert_eq!(s.observer, runtime);\n"
        + "    same(\"obs_inner\", prrl_f32_fn::controller().expect(\"builds\"), s.inner);\n"
        + "    let mut c = s;\n"
        + "    for k in 0..500u32 {\n"
        + "        let o = c.step(&Reference::constant(2.0), &Measurement::count(k * 3));\n"
        + "        assert!(o.u.is_finite());\n"
        + "    }\n"
        + "    println!(\"same observer\");\n"
        + "}\n"
    )
    env = _scratch_project(tmp_path, modules, main)
    out = subprocess.run(["cargo", "run", "--quiet", "--offline"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-4000:]
    for c, fl in cases:
        assert f"same {c}_{fl}" in out.stdout
    assert "same observer" in out.stdout
    # a mistyped number: the build fails, naming the parameter
    bad = re.sub(r"lambda1: [0-9.e+-]+", "lambda1: -1.0", modules["prrl_f32_const"], count=1)
    assert bad != modules["prrl_f32_const"]
    (tmp_path / "src" / "prrl_f32_const.rs").write_text(bad)
    out = subprocess.run(["cargo", "build", "--quiet", "--offline"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=900)
    assert out.returncode != 0
    assert "evaluation panicked: lambda1" in out.stderr, out.stderr[-3000:]
