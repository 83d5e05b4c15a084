# Sourced by scripts/python-test.sh and scripts/demo.sh: makes the repo's
# .venv (python3 -m venv), installs the pinned development requirements
# when python/requirements-dev.txt changed, puts the venv first on PATH and
# builds the `smc` package into it (maturin develop --release).
# Expects ROOT (the repository root) to be set.

PYTHON="${PYTHON:-python3}"
VENV="$ROOT/.venv"
REQ="$ROOT/python/requirements-dev.txt"
# A target folder of its own, so that these scripts and plain cargo
# commands do not wait on each other's lock; maturin honours it too.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target/py}"

if [ ! -x "$VENV/bin/python" ]; then
    "$PYTHON" -m venv "$VENV"
fi
stamp="$VENV/.requirements-dev.sha256"
want="$(sha256sum "$REQ" | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$REQ"
    echo "$want" > "$stamp"
fi
export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"
# The extension is built for the stable ABI (abi3): a per-interpreter
# build left by an older checkout (`_native.cpython-*.so`) would shadow it,
# since Python prefers the more specific suffix.
rm -f "$ROOT"/python/smc/_native.cpython-*.so
(cd "$ROOT" && maturin develop --release --quiet)
