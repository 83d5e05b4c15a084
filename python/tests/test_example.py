"""examples/own_motor.py runs end to end and meets its targets:
identification within 5 % from the raw log, a design from requirements
only that holds, a step without overshoot (<= 1 %), the load step removed
within 1 % no later than 1.2 times the surface's closed form, >= 99 % of a
2000-run Monte Carlo over +-20 % settled; it writes its CSV, figure, MCAP
log and snippet."""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def load_example() -> object:
    spec = importlib.util.spec_from_file_location("own_motor", ROOT / "examples" / "own_motor.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["own_motor"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_own_motor_example_meets_the_targets(tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    mod = load_example()
    numbers = mod.main(["--out", str(tmp_path), "--runs", "2000"])  # type: ignore[attr-defined]
    for n in ("k", "td", "t"):
        assert abs(numbers[f"ident_err_{n}"]) < 0.05, (n, numbers)
    assert numbers["prrl_recovery_tau"] <= 1.2 * numbers["prrl_recovery_predicted_tau"], numbers
    assert numbers["prrl_overshoot"] <= 1.0 and numbers["eker_overshoot"] <= 1.0, numbers
    assert numbers["mc_settled"] >= 0.99, numbers
    for name in ("step_log.csv", "own_motor.png", "own_motor_prrl.mcap", "own_motor_controller.rs"):
        assert (tmp_path / name).stat().st_size > 0, name
    text = capsys.readouterr().out
    assert "2000 runs" in text and "| settling_time | s |" in text
    assert "pub fn controller()" in (tmp_path / "own_motor_controller.rs").read_text()
