"""The docstrings of the stub python/smc/_native.pyi, from the extension.

The native module's docs are the Rust doc comments of crates/smc-py (pyo3
makes them the ``__doc__`` of each class, function, method and property).
An IDE reads the stub, not the extension, so the stub carries the same
text; this script writes it there, and python/tests/test_stub_docs.py
fails when the two differ (a doc comment changed in Rust and not
regenerated, or a stub entry without its docstring).

    python scripts/stub_docs.py          # rewrite the stub's docstrings
    python scripts/stub_docs.py --check  # exit 1 when they differ

Runs in the repo's .venv, with the extension built (scripts/venv.sh).
"""

from __future__ import annotations

import ast
import inspect
import pathlib
import sys
from collections.abc import Iterator
from typing import Any

import smc._native as native

STUB = pathlib.Path(__file__).resolve().parents[1] / "python" / "smc" / "_native.pyi"


def _runtime_doc(obj: Any) -> str | None:
    doc = getattr(obj, "__doc__", None)
    if not isinstance(doc, str) or not doc.strip():
        return None
    # Python's own inherited docs (object.__init__, property) are not ours.
    if doc in {object.__doc__, type.__doc__, property.__doc__}:
        return None
    return inspect.cleandoc(doc)


def targets(tree: ast.Module) -> Iterator[tuple[ast.ClassDef | ast.FunctionDef, str | None]]:
    """Every class, function, method and property of the stub that the
    extension documents, with the runtime docstring (None: undocumented)."""
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            yield node, _runtime_doc(getattr(native, node.name, None))
        elif isinstance(node, ast.ClassDef):
            cls = getattr(native, node.name, None)
            yield node, _runtime_doc(cls)
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("__"):
                    attr = cls.__dict__.get(item.name) if cls is not None else None
                    # a static method's own docs, not those of `staticmethod`
                    if isinstance(attr, staticmethod):
                        attr = attr.__func__
                    yield item, _runtime_doc(attr)


def differences(text: str) -> list[str]:
    """The entries whose stub docstring is not the extension's."""
    out = []
    for node, want in targets(ast.parse(text)):
        have = ast.get_docstring(node)
        if have != want:
            out.append(f"{node.name} (line {node.lineno})")
    return out


def _literal(doc: str, indent: str) -> str:
    body = doc.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    lines = body.split("\n")
    if len(lines) == 1:
        return f'{indent}"""{body}"""'
    inner = "\n".join((indent + line) if line else "" for line in lines[1:])
    return f'{indent}"""{lines[0]}\n{inner}\n{indent}"""'


def rewrite(text: str) -> str:
    """The stub with every documented entry's docstring set to the
    extension's (edits applied from the end so positions stay valid)."""
    lines = text.split("\n")
    edits: list[tuple[int, int, int, int, str]] = []
    for node, want in targets(ast.parse(text)):
        body = node.body
        indent = " " * (node.col_offset + 4)
        first = body[0]
        has_doc = isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str)
        if has_doc:
            assert first.end_lineno is not None and first.end_col_offset is not None
            if want is None:
                rest = body[1:]
                if not rest:
                    edits.append((first.lineno, first.col_offset, first.end_lineno, first.end_col_offset, "..."))
                else:
                    edits.append((first.lineno, 0, rest[0].lineno, 0, ""))
            else:
                lit = _literal(want, indent).lstrip()
                edits.append((first.lineno, first.col_offset, first.end_lineno, first.end_col_offset, lit))
            continue
        if want is None:
            continue
        lit = _literal(want, indent)
        if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and first.value.value is Ellipsis:
            # `def f(...) -> T: ...` (or a body of `...`): the ellipsis
            # becomes the docstring, on its own line.
            assert first.end_lineno is not None and first.end_col_offset is not None
            edits.append((first.lineno, first.col_offset, first.end_lineno, first.end_col_offset, "\n" + lit))
        else:
            # a class with members: the docstring goes first in its body
            # (above the first member's decorators)
            decorators = getattr(first, "decorator_list", [])
            line = decorators[0].lineno if decorators else first.lineno
            edits.append((line, 0, line, 0, lit + "\n"))
    for l0, c0, l1, c1, new in sorted(edits, reverse=True):
        head = lines[l0 - 1][:c0]
        tail = lines[l1 - 1][c1:]
        replaced = (head + new + tail).split("\n")
        lines[l0 - 1 : l1] = replaced
    out = "\n".join(lines)
    # a line left holding only the colon's trailing spaces
    return "\n".join(line.rstrip() for line in out.split("\n"))


def main() -> int:
    text = STUB.read_text()
    if "--check" in sys.argv[1:]:
        diff = differences(text)
        for d in diff:
            print(f"stub docstring differs from the extension: {d}")
        return 1 if diff else 0
    STUB.write_text(rewrite(text))
    left = differences(STUB.read_text())
    for d in left:
        print(f"could not set: {d}")
    return 1 if left else 0


if __name__ == "__main__":
    raise SystemExit(main())
