"""The family sections of the stub and its `__all__` are what
scripts/stubgen.py writes from the ``py_family!`` tables of crates/smc-py
(and the reaching laws' table of crates/smc-core): a member added, removed
or changed in Rust and not regenerated fails here. Regenerate with
``python scripts/stubgen.py``."""

from __future__ import annotations

import importlib.util
import pathlib
import sys
import types

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _stubgen() -> types.ModuleType:
    spec = importlib.util.spec_from_file_location("stubgen", ROOT / "scripts" / "stubgen.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    # registered first: its dataclasses look their module up by name
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_the_stub_is_the_generated_one() -> None:
    stubgen = _stubgen()
    text = stubgen.STUB.read_text()
    assert stubgen.generate(text) == text, "run `python scripts/stubgen.py`"


def test_every_family_and_member_is_read() -> None:
    stubgen = _stubgen()
    names = {fam.base: [m.cls for m in fam.members] for fam in stubgen.families()}
    assert set(names) == {
        "SwitchingFunction",
        "ReachingLaw",
        "Reference",
        "Disturbance",
        "Uncertainty",
        "Differentiator",
        "Plant",
        "EncoderObserver",
        "Controller",
    }
    assert names["ReachingLaw"][:4] == ["ConstantRate", "Exponential", "PowerRate", "DoublePower"]
    assert names["Controller"][:2] == ["Prrl2Smc", "Eker2Smc"]
