#!/usr/bin/env bash
# The Python API reference: pdoc renders the `smc` package (its
# docstrings) and its native module `smc._native` (the docstrings of the
# Rust bindings with the signatures and types of python/smc/_native.pyi) to
# target/python-doc/ (under the ignored target/, never committed). Any
# warning of pdoc is an error. Sets up .venv first unless the caller
# (scripts/python-test.sh) already did. Run from anywhere:
#   bash scripts/python-doc.sh        then open target/python-doc/index.html
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
if [ -z "${SMC_VENV_READY:-}" ]; then
    # shellcheck source=scripts/venv.sh
    source "$ROOT/scripts/venv.sh"
fi

OUT="$ROOT/target/python-doc"
rm -rf "$OUT"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
# -W error turns pdoc's warnings (an unresolvable name in __all__, a
# docstring it cannot parse, ...) into a failure; the grep catches any
# that pdoc reports without the warnings module.
if ! python -W error -m pdoc --docformat restructuredtext -o "$OUT" smc smc._native 2>"$log"; then
    cat "$log" >&2
    echo "error: pdoc failed (a warning is an error here)" >&2
    exit 1
fi
if grep -q . "$log"; then
    cat "$log" >&2
    echo "error: pdoc printed warnings" >&2
    exit 1
fi
test -s "$OUT/smc.html" && test -s "$OUT/smc/_native.html"
echo "API reference: target/python-doc/index.html"
