"""Every ``python`` code block of the repository's README.md runs, each in
a namespace of its own (nothing leaks from one block into the next), from
a scratch directory (files a block writes land there). A traceback points
at the README's own line numbers."""

from __future__ import annotations

import pathlib
import re
from dataclasses import dataclass

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = ROOT / "README.md"

# A fenced block whose info string is exactly `python`.
_FENCE = re.compile(r"^```python[ \t]*\n(?P<code>.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


@dataclass(frozen=True)
class Block:
    line: int  # README line of the block's first code line
    code: str


def python_blocks(text: str) -> list[Block]:
    """The ``python`` blocks of a Markdown text, in order."""
    return [
        Block(text.count("\n", 0, m.start("code")) + 1, m.group("code"))
        for m in _FENCE.finditer(text)
    ]


BLOCKS = python_blocks(README.read_text(encoding="utf-8"))


def test_the_extraction_finds_each_block_and_its_line() -> None:
    text = "# t\n\n```python\nx = 1\n```\n\n```sh\nls\n```\n```python\ny = 2\nz = 3\n```\n"
    assert python_blocks(text) == [Block(4, "x = 1\n"), Block(11, "y = 2\nz = 3\n")]


def test_the_readme_has_python_blocks() -> None:
    # The quick start and the cluster example at least; a README whose
    # fences stopped matching would otherwise pass without running anything.
    assert len(BLOCKS) >= 2, BLOCKS


@pytest.mark.parametrize("block", BLOCKS, ids=[f"README.md:{b.line}" for b in BLOCKS])
def test_readme_block_runs(
    block: Block, tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.delenv("SMC_DASK_SCHEDULER", raising=False)
    # Pad with empty lines so that line numbers in a traceback are README's.
    source = "\n" * (block.line - 1) + block.code
    code = compile(source, str(README), "exec")
    namespace: dict[str, object] = {"__name__": "__readme__"}
    exec(code, namespace)  # noqa: S102 - the README is this repository's own text
