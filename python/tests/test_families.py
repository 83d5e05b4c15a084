"""Every member of every family of controller parts (switching functions,
reaching laws, estimators, encoder observers) is present in every layer.

The families come from the Rust tables themselves (``smc_core::spec``, one
``family!`` table per family), through ``smc._native._FAMILIES``: for each
base class, the member classes and one example of each as JSON. A member
added in Rust and forgotten in a layer fails here: no class in the
package, no entry in the stub, or no JSON round trip."""

from __future__ import annotations

import ast
import json
import pathlib
import pickle

import pytest

import smc
from smc import _native

STUB = pathlib.Path(smc.__file__).with_name("_native.pyi")

MEMBERS = [(base, name, text) for base, members in _native._FAMILIES.items() for name, text in members]


def _stub_classes() -> dict[str, list[str]]:
    tree = ast.parse(STUB.read_text())
    return {
        node.name: [b.id for b in node.bases if isinstance(b, ast.Name)]
        for node in tree.body
        if isinstance(node, ast.ClassDef)
    }


def _stub_all() -> list[str]:
    tree = ast.parse(STUB.read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            return list(ast.literal_eval(node.value))
    raise AssertionError("the stub has no __all__")


def test_the_families_are_the_rust_tables() -> None:
    assert set(_native._FAMILIES) == {"SwitchingFunction", "ReachingLaw", "Differentiator", "EncoderObserver"}
    names = {base: [n for n, _ in members] for base, members in _native._FAMILIES.items()}
    # the paper's members, in the tables' order (new members come after)
    assert names["SwitchingFunction"][:4] == ["Sign", "Tanh", "Saturation", "Smooth"]
    assert names["ReachingLaw"][:4] == ["ConstantRate", "Exponential", "PowerRate", "DoublePower"]
    assert names["Differentiator"][:2] == ["FilteredDifference", "Levant"]
    assert names["EncoderObserver"][:2] == ["TrackingObserver", "ModelObserver"]


@pytest.mark.parametrize(("base", "name", "text"), MEMBERS, ids=[m[1] for m in MEMBERS])
def test_every_member_has_a_class_a_stub_entry_and_a_json_round_trip(base: str, name: str, text: str) -> None:
    # the package exports its class, a subclass of the family's base
    cls = getattr(smc, name)
    assert name in smc.__all__
    assert issubclass(cls, getattr(smc, base))
    assert cls is getattr(_native, name)
    # the stub declares it, under the same base, and exports it
    assert _stub_classes().get(name) == [base], f"{name} is missing from the stub"
    assert name in _stub_all()
    # the example reads back into that class, and round-trips
    base_cls = getattr(smc, base)
    if not hasattr(base_cls, "from_json"):
        return
    obj = base_cls.from_json(text)
    assert type(obj) is cls
    assert json.loads(obj.to_json()) == json.loads(text)
    assert pickle.loads(pickle.dumps(obj)) == obj
    assert repr(obj).startswith(f"{name}(")


LAWS = [(name, text) for base, name, text in MEMBERS if base == "ReachingLaw" and name != "FormulaRate"]


@pytest.mark.parametrize(("name", "text"), LAWS, ids=[m[0] for m in LAWS])
def test_a_reaching_law_class_takes_its_fields_in_order_and_reads_its_numbers(name: str, text: str) -> None:
    # the classes derived from the members' table of smc-core: the data
    # form's fields are the constructor's arguments in their order, each
    # number a getter, `switching` an optional switching function
    data = json.loads(text)
    kind = data.pop("kind")
    args = []
    for field, value in data.items():
        if field == "switching":
            args.append(smc.SwitchingFunction.from_json(json.dumps(value)))
        else:
            args.append(value)
    law = getattr(smc, name)(*args)
    assert json.loads(law.to_json()) == {"kind": kind, **data}
    for field, value in data.items():
        if field != "switching":
            assert getattr(law, field) == value
    if "switching" in data:
        without = getattr(smc, name)(*args[:-1])
        assert json.loads(without.to_json())["switching"] == {"kind": "sign"}
