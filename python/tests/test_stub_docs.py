"""The stub's docstrings are the extension's (the Rust doc comments of
crates/smc-py): an IDE reading python/smc/_native.pyi shows the same text
as ``help()``. Regenerate with ``python scripts/stub_docs.py``."""

from __future__ import annotations

import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_stub_docstrings_are_the_extensions() -> None:
    spec = importlib.util.spec_from_file_location("stub_docs", ROOT / "scripts" / "stub_docs.py")
    assert spec is not None and spec.loader is not None
    stub_docs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stub_docs)
    diff = stub_docs.differences(stub_docs.STUB.read_text())
    assert not diff, f"run `python scripts/stub_docs.py`; differing: {diff}"
    # and it covers the classes of the API: each one's docstring is there
    assert stub_docs.differences("class Prrl2Smc:\n    ...\n") == ["Prrl2Smc (line 1)"]
