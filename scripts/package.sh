#!/usr/bin/env bash
# `make package`: cargo package of the two published crates, verified
# together (motor-plant builds against the packaged smc-core through cargo's
# local registry overlay, as it will resolve on the registry).
#
# Cargo extracts the packaged crates into its home under
# registry/src/-<hash>/, where <hash> depends only on the overlay's path
# (target/package/tmp-registry of the checkout), and it never re-extracts a
# crate whose directory is already there: registry sources are taken to be
# immutable. A checkout at a path packaged before, with the version number
# unchanged, would therefore verify against the old sources. So the
# extractions of *our* crates from local registries (the directories whose
# name starts with "-"; real registries are named after their host) are
# removed first. Nothing else in the cargo home is touched.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo_home="${CARGO_HOME:-$HOME/.cargo}"
crates=(smc-core motor-plant)
shopt -s nullglob
for src in "$cargo_home"/registry/src/-*/; do
    for crate in "${crates[@]}"; do
        for stale in "$src$crate"-[0-9]*; do
            rm -rf -- "$stale"
        done
    done
done
args=()
for crate in "${crates[@]}"; do args+=(-p "$crate"); done
exec "${CARGO:-cargo}" package "${args[@]}" "$@"
