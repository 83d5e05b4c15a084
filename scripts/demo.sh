#!/usr/bin/env bash
# The main job: sets up the repo's .venv with the `smc` package (first run
# only takes long: it installs the pinned requirements and compiles the
# Rust crates) and runs the paper's comparison. Extra arguments go to
# `python -m smc paper` (default output folder: out/paper).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
echo "== setting up .venv and building the smc package"
# shellcheck source=scripts/venv.sh
source "$ROOT/scripts/venv.sh"
echo "== python -m smc paper $*"
exec python -m smc paper "$@"
