"""The family sections of the stub python/smc/_native.pyi, from the Rust
tables of crates/smc-py (and, for the reaching laws, of crates/smc-core).

Each family of the native module (switching functions, reaching laws,
references, disturbances, uncertainties, `y'` estimators, plants, encoder
observers, controllers) is one ``py_family!`` table in crates/smc-py/src:
one entry per member class, with its docs, its pyo3 signature, its
arguments' Rust types, its getters and its own methods. The reaching
laws' classes are derived from their members' table in
crates/smc-core/src/reaching/mod.rs (``reaching_classes!`` in
crates/smc-py/src/laws.rs), read here by the same conventions. This script
reads those tables and writes, between the markers of each family in the
stub, one stub class per member (``__new__``, properties, methods,
docstrings), and the members' names as the stub's ``__all__`` (what the
package's ``from smc._native import *`` takes, as the extension's
``__all__`` does). The base classes stay written by hand above the markers
(their methods are the family's own). python/tests/test_stubgen.py fails
when the committed stub is not what this script writes.

    python scripts/stubgen.py          # rewrite the family sections
    python scripts/stubgen.py --check  # exit 1 when they differ

Needs only the sources (not the built extension).
"""

from __future__ import annotations

import pathlib
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TypeVar

ROOT = pathlib.Path(__file__).resolve().parents[1]
SRC = ROOT / "crates" / "smc-py" / "src"
STUB = ROOT / "python" / "smc" / "_native.pyi"

WIDTH = 106
"""The stub's line width (what its hand-written parts are formatted to)."""

ALL_MARKER = "    # the members of the families, what `from smc._native import *` takes (scripts/stubgen.py)"

def begin_marker(base: str) -> str:
    return f"# -- the members of {base} (scripts/stubgen.py) --"


def end_marker(base: str) -> str:
    return f"# -- end of the members of {base} --"


# ---------------------------------------------------------------------------
# Reading the Rust tables


def _skip_string(text: str, i: int) -> int:
    """The index after the string literal starting at `text[i]` (a `"`)."""
    i += 1
    while text[i] != '"':
        i += 2 if text[i] == "\\" else 1
    return i + 1


def _balanced(text: str, i: int) -> int:
    """The index after the bracketed group opening at `text[i]`."""
    pairs = {"(": ")", "[": "]", "{": "}"}
    stack = [pairs[text[i]]]
    i += 1
    while stack:
        c = text[i]
        if c == '"':
            i = _skip_string(text, i)
            continue
        if text.startswith("//", i):
            i = text.index("\n", i)
            continue
        if c in pairs:
            stack.append(pairs[c])
        elif c in ")]}":
            assert c == stack.pop(), f"unbalanced {c!r} at {i}"
        i += 1
    return i


def _until(text: str, i: int, stop: str) -> int:
    """The index of the first `stop` character at depth 0 from `i`
    (outside strings and comments)."""
    while text[i] != stop:
        if text.startswith("//", i):
            i = text.index("\n", i)
        elif text[i] == '"':
            i = _skip_string(text, i)
        elif text[i] in "([{":
            i = _balanced(text, i)
        else:
            i += 1
    return i


def _split(text: str) -> list[str]:
    """`text` split on its commas outside brackets, quotes and `<...>`."""
    out, depth, cur, i = [], 0, "", 0
    while i < len(text):
        c = text[i]
        if c == '"':
            j = _skip_string(text, i)
            cur += text[i:j]
            i = j
            continue
        if c in "([{<":
            depth += 1
        elif c in ")]}>" and not (c == ">" and text[i - 1] == "-"):
            depth -= 1
        if c == "," and depth == 0:
            out.append(cur.strip())
            cur = ""
        else:
            cur += c
        i += 1
    if cur.strip():
        out.append(cur.strip())
    return out


def _docs(lines: list[str]) -> str:
    return "\n".join(line[4:] if line.startswith("/// ") else line[3:] for line in lines)


_ITEM = re.compile(r"\s*(///[^\n]*|#\[|fn\s)")


@dataclass
class Fn:
    """A method of a class: its docs, attributes, parameters and return type."""

    name: str
    doc: str
    attrs: list[str]
    params: list[tuple[str, str]]
    ret: str


@dataclass
class Member:
    """One entry of a family's table."""

    cls: str
    doc: str
    sig: str | None = None
    args: list[tuple[str, str]] = field(default_factory=list)
    getters: list[tuple[str, str, str]] = field(default_factory=list)
    methods: list[Fn] = field(default_factory=list)


@dataclass
class Family:
    base: str
    source: str
    members: list[Member]


def _fns(text: str) -> list[Fn]:
    """The `fn` items of a block of methods, with their docs and attributes."""
    out: list[Fn] = []
    i, docs, attrs = 0, [], []
    while True:
        m = _ITEM.match(text, i)
        if not m:
            return out
        tok = m.group(1)
        if tok.startswith("///"):
            docs.append(tok)
            i = m.end()
        elif tok == "#[":
            j = _balanced(text, m.end() - 1)
            attrs.append(text[m.end() - 2 : j])
            i = j
        else:
            name = re.match(r"\s*(\w+)", text[m.end() :])
            assert name
            j = m.end() + name.end()
            j = text.index("(", j)
            k = _balanced(text, j)
            params = []
            for p in _split(text[j + 1 : k - 1]):
                if ":" in p:
                    n, t = p.split(":", 1)
                    params.append((n.strip(), t.strip()))
            body = text.index("{", k)
            ret = text[k:body].strip()
            ret = ret[2:].strip() if ret.startswith("->") else ""
            out.append(Fn(name.group(1), _docs(docs), attrs, params, ret))
            i = _balanced(text, body)
            docs, attrs = [], []


def _entry_head(text: str, i: int, head: str) -> tuple[list[str], re.Match[str]] | None:
    """The `///` lines of the entry of a table at `text[i]` and the match
    of `head` after them; None at the end of the table (an error when
    anything but blanks is left)."""
    docs = []
    while True:
        m = re.compile(r"\s*(///[^\n]*)").match(text, i)
        if not m:
            break
        docs.append(m.group(1))
        i = m.end()
    m = re.compile(head).match(text, i)
    if not m:
        assert not text[i:].strip(), f"cannot read the entry at: {text[i : i + 80]!r}"
        return None
    return docs, m


_T = TypeVar("_T")


def _entries(text: str, head: str, read: Callable[[list[str], re.Match[str]], tuple[_T, int]]) -> list[_T]:
    """The entries of a table `text`, one after the other: `read` gets the
    `///` lines of an entry and the match of `head` after them
    (`_entry_head`) and gives the entry and the index after it."""
    out: list[_T] = []
    i = 0
    while True:
        head_match = _entry_head(text, i, head)
        if head_match is None:
            return out
        entry, i = read(*head_match)
        out.append(entry)


_FIELD = re.compile(r"((?:\s*///[^\n]*)*)\s*(\w+)\s*:\s*([^,]+?)\s*(?:,|$)")
"""A field of a braced list, `/// docs name: Type,`."""


def _fields(body: str) -> list[tuple[str, str, str]]:
    """The fields of the braced list `body` (a `get` list, a table's
    fields): name, type and docs."""
    out = []
    for f in _FIELD.finditer(body):
        lines = [line.strip() for line in f.group(1).strip().split("\n") if line.strip()]
        out.append((f.group(2), f.group(3), _docs(lines)))
    return out


FORMULA_MEMBER = (
    "expr, params = None, **kwargs",
    [("expr", "&str"), ("params", "Option<&Bound<'_, PyDict>>"), ("kwargs", "Option<&Bound<'_, PyDict>>")],
    [("expr", "String", "The formula's text."), ("params", "Bound<'_, PyDict>", "The parameters, by name.")],
)
"""The signature, arguments and getters of a member that is a formula
(`Class = Variant formula("x");`, crates/smc-py/src/family.rs)."""


def _members(text: str) -> list[Member]:
    def read(docs: list[str], m: re.Match[str]) -> tuple[Member, int]:
        member = Member(m.group(1), _docs(docs))
        i = m.end()
        formula = re.compile(r'formula\("\w+"\)\s*').match(text, i)
        if formula:
            # py_family!'s formula member: its constructor and getters
            sig, args, getters = FORMULA_MEMBER
            member.sig, member.args, member.getters = sig, list(args), list(getters)
            i = formula.end()
        elif text[i] == "(":
            j = _balanced(text, i)
            member.sig = text[i + 1 : j - 1]
            i = text.index("(", j)
            j = _balanced(text, i)
            for a in _split(text[i + 1 : j - 1]):
                n, t = a.split(":", 1)
                member.args.append((n.strip(), t.strip()))
            i = _until(text, j, ";")
        assert text[i] == ";", f"expected `;` after {member.cls}"
        i += 1
        get = re.compile(r"\s*get\s*").match(text, i)
        if get:
            i = get.end()
            j = _balanced(text, i)
            member.getters = _fields(text[i + 1 : j - 1])
            i = j
        i = text.index("{", i)
        j = _balanced(text, i)
        member.methods = _fns(text[i + 1 : j - 1])
        return member, j

    return _entries(text, r"\s*(\w+)\s*=\s*(\w+)\s*", read)


def _table_entries(text: str) -> list[tuple[str, str, list[tuple[str, str]]]]:
    """The entries of a members' table of crates/smc-core (the grammar of
    `family!`): each member's name, docs and fields (name and docs)."""

    def read(docs: list[str], m: re.Match[str]) -> tuple[tuple[str, str, list[tuple[str, str]]], int]:
        name, i = m.group(1), m.end()
        fields = []
        if text[i] == "{":
            j = _balanced(text, i)
            fields = [(f, doc) for f, _, doc in _fields(text[i + 1 : j - 1])]
            i = j
        return (name, _docs(docs), fields), _until(text, i, ";") + 1

    return _entries(text, r"\s*(\w+)\s*", read)


SWITCHING_DEFAULT = "The switching function `switching` defaults to `Sign()`."
"""The docstring line of a derived class with a `switching` field
(crates/smc-py/src/laws.rs, `reaching_classes!`)."""


def _derived_members(table: pathlib.Path, text: str) -> list[Member]:
    """The members of a family whose classes crates/smc-py derives from a
    members' table of crates/smc-core (`reaching_classes!` in `text`, the
    source of crates/smc-py/src/laws.rs): each derived class takes its
    fields in order (`switching` an optional switching function, the
    others floats with a getter); an arm of `reaching_class!` writes its
    member's entry itself, after the table's docs (`[$($doc)*]`) or
    without them (`[]`)."""
    body = table.read_text()
    start = body.index("$($pre)*") + len("$($pre)*")
    end = _until(body, start, "}")
    custom = {}
    arm = re.compile(
        r"\(\$head:tt \$acc:tt (?:\[\$\(\$doc:tt\)\*\]|\$doc:tt) (\w+) \$fields:tt \$rest:tt\) => \{\s*"
        r"reaching_classes!\(@push \$head \$acc (\[\$\(\$doc\)\*\]|\[\]) "
    )
    for m in arm.finditer(text):
        j = _balanced(text, m.end())
        [entry] = _members(text[m.end() + 1 : j - 1])
        custom[m.group(1)] = (entry, m.group(2) != "[]")
    out = []
    for name, doc, fields in _table_entries(body[start:end]):
        if name in custom:
            entry, with_docs = custom.pop(name)
            if with_docs:
                entry.doc = "\n".join(d for d in (doc, entry.doc) if d)
            out.append(entry)
            continue
        member = Member(name, doc)
        sig = []
        for f, fdoc in fields:
            if f == "switching":
                member.doc += "\n" + SWITCHING_DEFAULT
                sig.append("switching = None")
                member.args.append(("switching", "Option<PyRef<'_, SwitchingFunction>>"))
            else:
                sig.append(f)
                member.args.append((f, "f64"))
                member.getters.append((f, "f64", fdoc))
        member.sig = ", ".join(sig)
        out.append(member)
    assert not custom, f"arms of reaching_class! for members the table lacks: {sorted(custom)}"
    return out


def families() -> list[Family]:
    """Every `py_family!` table of crates/smc-py/src with members (and
    the reaching laws, derived from their table in crates/smc-core), in
    the order of the files and of the tables in them."""
    out = []
    for path in sorted(SRC.glob("*.rs")):
        text = path.read_text()
        derived = text.find("smc_core::reaching_table!(reaching_classes {")
        for m in re.finditer(r"(?m)^py_family! \{|^smc_core::reaching_table!\(reaching_classes \{", text):
            if m.start() == derived:
                base = re.search(r"base (\w+)\(", text[m.end() :])
                assert base
                table = ROOT / "crates" / "smc-core" / "src" / "reaching" / "mod.rs"
                out.append(Family(base.group(1), path.name, _derived_members(table, text)))
                continue
            start = m.end() - 1
            block = text[start + 1 : _balanced(text, start) - 1]
            head = re.match(r"\s*(base|class)\s+(\w+)", block)
            assert head, f"{path.name}: cannot read a table's header"
            if head.group(1) == "class":
                continue
            reg = re.search(r"register \w+;", block)
            assert reg
            i = reg.end()
            meth = re.compile(r"\s*methods\s*").match(block, i)
            if meth:
                i = _balanced(block, meth.end())
            out.append(Family(head.group(2), path.name, _members(block[i:])))
    return out


# ---------------------------------------------------------------------------
# Writing the stub


def _py_type(rust: str, in_new: bool) -> str:
    """The Python type of an argument or return value of Rust type `rust`."""
    rust = re.sub(r"\s+", " ", rust.strip())
    m = re.fullmatch(r"PyResult<(.*)>", rust)
    if m:
        return _py_type(m.group(1), in_new)
    m = re.fullmatch(r"Option<(.*)>", rust)
    if m:
        return f"{_py_type(m.group(1), in_new)} | None"
    m = re.fullmatch(r"PyRef<'\w+, (\w+)>", rust)
    if m:
        return m.group(1)
    if re.fullmatch(r"LawArg<'\w+>", rust):
        # crates/smc-py/src/controllers.rs: a law as data, or a callable
        return "ReachingLaw | CallableRate | Callable[[float], float]"
    m = re.fullmatch(r"\((.*)\)", rust)
    if m:
        return "tuple[" + ", ".join(_py_type(t, in_new) for t in _split(m.group(1))) + "]"
    if re.fullmatch(r"&Bound<'\w+, PyAny>", rust):
        # a constructor's untyped arguments are the integers it checks
        # itself (`seed`, `cpr`, `counter_bits`, `substeps`); a method's are
        # a float or an array
        return "int" if in_new else "_ArrayLike"
    if re.fullmatch(r"Bound<'\w+, PyAny>", rust):
        return "Any"
    if re.fullmatch(r"&?Bound<'\w+, PyDict>", rust):
        return "dict[str, float]"
    simple = {"f64": "float", "bool": "bool", "&str": "str", "String": "str", "u32": "int", "u64": "int"}
    assert rust in simple, f"no Python type for the Rust type {rust!r}"
    return simple[rust]


def _py_default(rust: str) -> str:
    if rust in ("true", "false"):
        return rust.capitalize()
    if rust == "None" or rust.startswith('"'):
        return rust
    if re.fullmatch(r"-?\d+(\.\d*)?(e-?\d+)?", rust):
        return repr(float(rust)) if ("." in rust or "e" in rust) else rust
    raise AssertionError(f"no Python default for the Rust default {rust!r}")


def _params(sig: str | None, params: list[tuple[str, str]], in_new: bool) -> list[str]:
    """The Python parameters, from the pyo3 signature (or, without one, the
    Rust parameters in order) and the Rust types."""
    types = {n: t for n, t in params if n not in ("slf", "py", "self", "_cls")}
    out = []
    items = _split(sig) if sig is not None else list(types)
    for item in items:
        if item in ("*", "/"):
            out.append(item)
            continue
        name, _, default = (s.strip() for s in item.partition("="))
        if name.startswith("**"):
            # keyword arguments: a dict of floats (a formula's parameters)
            out.append(f"{name}: float")
            continue
        text = f"{name}: {_py_type(types[name], in_new)}"
        if default:
            text += f" = {_py_default(default)}"
        out.append(text)
    return out


def _def(name: str, params: list[str], ret: str, body: str) -> list[str]:
    """`def name(params) -> ret:` in the stub's format: on one line when it
    fits, else the parameters on one line of their own, else one a line."""
    one = f"    def {name}({', '.join(params)}) -> {ret}:{body}"
    if len(one) <= WIDTH:
        return [one]
    inner = f"        {', '.join(params)}"
    if len(inner) <= WIDTH:
        return [f"    def {name}(", inner, f"    ) -> {ret}:{body}"]
    return [f"    def {name}(", *(f"        {p}," for p in params), f"    ) -> {ret}:{body}"]


def _literal(doc: str, indent: str) -> list[str]:
    lines = doc.replace("\\", "\\\\").replace('"""', '\\"\\"\\"').split("\n")
    if len(lines) == 1:
        return [f'{indent}"""{lines[0]}"""']
    return [f'{indent}"""{lines[0]}', *((indent + line) if line else "" for line in lines[1:]), f'{indent}"""']


def _with_doc(lines: list[str], doc: str) -> list[str]:
    if not doc:
        return lines
    assert lines[-1].endswith(" ...")
    return [*lines[:-1], lines[-1][: -len(" ...")], *_literal(doc, "        ")]


def member_stub(base: str, member: Member) -> list[str]:
    out = ["@final", f"class {member.cls}({base}):", *_literal(member.doc, "    ")]
    new = [f for f in member.methods if any(a.startswith("#[new]") for a in f.attrs)]
    if member.sig is not None:
        out += _def("__new__", ["cls", *_params(member.sig, member.args, True)], "Self", " ...")
    elif new:
        f = new[0]
        sig = next((re.search(r"signature = \((.*)\)\)\]$", a, re.S) for a in f.attrs if "signature" in a), None)
        params = _params(sig.group(1) if sig else None, f.params, True)
        out += _def("__new__", ["cls", *params], "Self", " ...")
    for name, ty, doc in member.getters:
        out += ["    @property", *_with_doc(_def(name, ["self"], _py_type(ty, False), " ..."), doc)]
    for f in member.methods:
        if f in new:
            continue
        sig = next((re.search(r"signature = \((.*)\)\)\]$", a, re.S) for a in f.attrs if "signature" in a), None)
        params = ["self", *_params(sig.group(1) if sig else None, f.params, False)]
        lines = _def(f.name, params, _py_type(f.ret, False) if f.ret else "None", " ...")
        if any(a.startswith("#[getter]") for a in f.attrs):
            lines = ["    @property", *lines]
        out += _with_doc(lines, f.doc)
    return out


def generate(text: str) -> str:
    """The stub `text` with every family's section and the members' part
    of `__all__` written from the Rust tables."""
    fams = families()
    for fam in fams:
        begin, end = begin_marker(fam.base), end_marker(fam.base)
        assert begin in text and end in text, f"the stub has no markers for the members of {fam.base}"
        head, rest = text.split(begin + "\n", 1)
        _, tail = rest.split(end, 1)
        body: list[str] = []
        for member in fam.members:
            body += ["", *member_stub(fam.base, member)]
        text = head + begin + "\n" + "\n".join([*body, ""]) + "\n" + end + tail
    head, rest = text.split(ALL_MARKER + "\n", 1)
    tail = rest[rest.index("]\n") :]
    names = [m.cls for fam in fams for m in fam.members]
    return head + ALL_MARKER + "\n" + "".join(f'    "{n}",\n' for n in names) + tail


def main() -> int:
    stale = []
    for path, gen in ((STUB, generate),):
        text = path.read_text()
        want = gen(text)
        if want != text:
            stale.append(path.relative_to(ROOT))
            if "--check" not in sys.argv[1:]:
                path.write_text(want)
    if "--check" in sys.argv[1:]:
        for path in stale:
            print(f"{path}: the members differ from the Rust tables; run scripts/stubgen.py")
        return 1 if stale else 0
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
