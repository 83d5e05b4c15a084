#!/usr/bin/env bash
# The Python side of the test command: builds the `smc` package (crates/smc-py
# with maturin) into the repo's .venv, checks the stub, runs pytest, and
# checks that a wheel installs into a clean venv. Exits non-zero on any
# failure. Run from anywhere: bash scripts/python-test.sh
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

step() { printf '\n== %s\n' "$*"; }

step "venv, pinned dev requirements, build and install the package (maturin develop --release)"
# shellcheck source=scripts/venv.sh
source "$ROOT/scripts/venv.sh"

TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

step "Rust reference runs (crates/smc-py/tests/rust_reference.rs)"
SMC_REFERENCE_OUT="$TMP/rust-reference.json" \
    cargo test -p smc-py --test rust_reference --quiet
export SMC_REFERENCE_JSON="$TMP/rust-reference.json"

step "stubtest of smc._native"
python -m mypy.stubtest smc._native --allowlist python/stubtest-allowlist.txt

step "mypy --strict on the pure-Python modules"
python -m mypy --no-incremental

step "pytest"
python -m pytest -p no:cacheprovider -q python/tests

step "a wheel from maturin build installs into a clean venv"
maturin build --release --quiet -o "$TMP/wheels"
"$PYTHON" -m venv "$TMP/venv"
"$TMP/venv/bin/python" -m pip install --quiet --disable-pip-version-check "$TMP"/wheels/*.whl
(cd "$TMP" && "$TMP/venv/bin/python" - <<'EOF'
import smc
res = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.2))
assert abs(res.y_true[-1] - 1000.0) < 5.0, res.y_true[-1]
assert smc.__file__.startswith(__import__("sys").prefix), smc.__file__
print("wheel ok:", smc.__version__, smc.__file__)
EOF
)

step "python tests passed"
