#!/usr/bin/env bash
# The Python side of the test command: builds the `smc` package (crates/smc-py
# with maturin) into the repo's .venv, checks the stub, runs pytest, builds
# the API reference, and checks the release artefacts: the abi3
# manylinux2014 wheel installs into a clean venv without a Rust toolchain
# and passes the suite there, and the sdist builds and installs into
# another. Exits non-zero on any failure. Run from
# anywhere: bash scripts/python-test.sh
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

step() { printf '\n== %s\n' "$*"; }

step "venv, pinned dev requirements, build and install the package (maturin develop --release)"
# shellcheck source=scripts/venv.sh
source "$ROOT/scripts/venv.sh"
export SMC_VENV_READY=1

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

step "API reference (pdoc, warnings are errors) -> target/python-doc"
bash "$ROOT/scripts/python-doc.sh"

# The check run in each clean venv, from outside the repository (so that
# the package comes from the venv, not from python/), with no Rust
# toolchain on PATH.
check_installed() {
    (cd "$TMP" && env -u CARGO_TARGET_DIR -u VIRTUAL_ENV PATH="/usr/bin:/bin" "$1" -c '
import shutil
import sys

import numpy as np

import smc

res = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.2))
assert abs(res.y_true[-1] - 1000.0) < 5.0, res.y_true[-1]
assert isinstance(res.y_true, np.ndarray) and res.y_true.dtype == np.float64
assert smc.__file__.startswith(sys.prefix), smc.__file__
assert shutil.which("cargo") is None and shutil.which("rustc") is None
# The distribution is `sliding-mode` (the import name is `smc`).
from importlib.metadata import version
assert version("sliding-mode") == smc.__version__, version("sliding-mode")
print("installed ok:", smc.__version__, smc.__file__)
')
}

# One wheel serves every CPython >= 3.10 (pyo3's abi3-py310, set in
# pyproject.toml) on any Linux with glibc >= 2.17 (manylinux2014, i.e.
# manylinux_2_17): maturin links it with zig (the pinned `ziglang`) against
# glibc 2.17's symbol versions, whatever the build machine's glibc, and
# checks the policy (`--auditwheel check` fails on a symbol or library the
# policy does not allow, instead of bundling it); auditwheel then checks
# the built wheel again, independently. The zig build has a target folder
# of its own: it compiles the C code and links with other tools than
# `maturin develop`, which would otherwise rebuild after it every time.
MANYLINUX="manylinux_2_17"
step "the abi3 $MANYLINUX wheel (maturin build --zig, auditwheel show)"
CARGO_TARGET_DIR="$ROOT/target/py-zig" maturin build --release --quiet --zig \
    --compatibility manylinux2014 --auditwheel check -o "$TMP/wheels"
wheels=("$TMP"/wheels/*.whl)
[ "${#wheels[@]}" -eq 1 ] || { echo "error: expected one wheel, got: ${wheels[*]}" >&2; exit 1; }
WHEEL="${wheels[0]}"
name="$(basename "$WHEEL")"
echo "wheel: $name"
case "$name" in
    sliding_mode-*-cp310-abi3-*"$MANYLINUX"_*.whl) ;;
    *) echo "error: $name is not tagged cp310-abi3-...$MANYLINUX" >&2; exit 1 ;;
esac
auditwheel show "$WHEEL" | tee "$TMP/auditwheel.txt"
# auditwheel wraps its lines; compare with the whitespace folded.
# (No pipe into grep -q: under pipefail its early exit can fail the writer.)
folded="$(tr -s ' \n' '  ' < "$TMP/auditwheel.txt")"
grep -qF "is consistent with the following platform tag: \"${MANYLINUX}_" <<<"$folded" \
    || { echo "error: auditwheel does not confirm $MANYLINUX for $name" >&2; exit 1; }

step "the wheel installs into a clean venv without a Rust toolchain; pytest against it"
"$PYTHON" -m venv "$TMP/venv"
# Binaries only, and no cargo or rustc on PATH: nothing may be compiled.
no_rust=(env -u CARGO_TARGET_DIR -u VIRTUAL_ENV PATH="/usr/bin:/bin")
(cd "$TMP" && "${no_rust[@]}" "$TMP/venv/bin/python" -m pip install --quiet \
    --disable-pip-version-check --only-binary :all: "$WHEEL")
check_installed "$TMP/venv/bin/python"
# The whole suite on the release artefact itself (abi3 numpy interop, the
# Rust equality checks), with the pinned test requirements and nothing
# that builds.
grep -vE '^(maturin|ziglang|auditwheel|pdoc|mypy)==' "$REQ" > "$TMP/requirements-test.txt"
(cd "$TMP" && "${no_rust[@]}" "$TMP/venv/bin/python" -m pip install --quiet \
    --disable-pip-version-check --only-binary :all: -r "$TMP/requirements-test.txt")
"${no_rust[@]}" "$TMP/venv/bin/python" -c \
    'import smc, sys; assert smc.__file__.startswith(sys.prefix), smc.__file__'
"${no_rust[@]}" "$TMP/venv/bin/python" -m pytest -p no:cacheprovider -q python/tests

step "the sdist (maturin sdist) builds and installs into a clean venv"
maturin sdist --out "$TMP/sdist"
sdists=("$TMP"/sdist/*.tar.gz)
[ "${#sdists[@]}" -eq 1 ] || { echo "error: expected one sdist, got: ${sdists[*]}" >&2; exit 1; }
"$PYTHON" -m venv "$TMP/venv-sdist"
# Built by the pinned maturin (no build isolation), with the pinned
# toolchain and the target folder of .venv's build (CARGO_TARGET_DIR, from
# scripts/venv.sh), so that only the project's own crates compile again.
"$TMP/venv-sdist/bin/python" -m pip install --quiet --disable-pip-version-check \
    "$(grep -E '^maturin==' "$REQ")"
toolchain="$(sed -n 's/^channel *= *"\(.*\)"/\1/p' "$ROOT/rust-toolchain.toml")"
(cd "$TMP" && env -u VIRTUAL_ENV RUSTUP_TOOLCHAIN="$toolchain" PATH="$TMP/venv-sdist/bin:$PATH" \
    "$TMP/venv-sdist/bin/python" -m pip install --quiet --disable-pip-version-check \
    --no-build-isolation --no-binary sliding-mode "${sdists[0]}")
check_installed "$TMP/venv-sdist/bin/python"

step "python tests passed"
