"""Shared fixtures: the Rust reference runs of crates/smc-py/tests."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
from typing import Any

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def rust_reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The runs of crates/smc-py/tests/rust_reference.rs, computed by the
    Rust crates alone. scripts/python-test.sh generates them once and
    passes the file in SMC_REFERENCE_JSON; otherwise cargo is run here."""
    given = os.environ.get("SMC_REFERENCE_JSON")
    if given:
        path = pathlib.Path(given)
    else:
        cargo = shutil.which("cargo")
        if cargo is None:
            pytest.fail("cargo is needed to compute the Rust reference runs")
        path = tmp_path_factory.mktemp("rust") / "reference.json"
        env = dict(os.environ, SMC_REFERENCE_OUT=str(path))
        env.setdefault("CARGO_TARGET_DIR", str(ROOT / "target" / "py"))
        subprocess.run(
            [cargo, "test", "-p", "smc-py", "--test", "rust_reference", "--quiet"],
            cwd=ROOT,
            env=env,
            check=True,
        )
    with open(path) as f:
        data: dict[str, Any] = json.load(f)
    return data
