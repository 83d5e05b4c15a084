# The two commands of the README:
#   make demo   - the paper's comparison with defaults (the main job)
#   make test   - every test, lint and build check (what CI runs)
SHELL := /bin/bash
.DEFAULT_GOAL := help
CARGO ?= cargo
EMBEDDED_TARGET := thumbv7em-none-eabihf
# The property tests draw their cases from a fixed seed under `make test`,
# so a CI verdict is reproducible: the same cases every run, and a failure
# reruns exactly. `make explore` draws fresh random cases (run it before a
# change to the core lands; a failure it finds is persisted under
# crates/smc-core/tests/proptest-regressions and then replayed by every run).
PROPTEST_RNG_SEED ?= 20261214
export PROPTEST_RNG_SEED

.PHONY: help demo test explore self-contained test-rust test-properties lint doc package python-doc embedded-build embedded-test python-test test-reliability

help:
	@echo "make demo   run the paper's comparison (writes out/paper)"
	@echo "make test   run every test and check (CI runs this)"
	@echo "make explore  property tests on 100,000 fresh random cases each"
	@echo "make package  cargo package of smc-core and motor-plant"
	@echo "make python-doc  the Python API reference -> target/python-doc"

## The main job: the paper's comparison with defaults (sets up .venv first).
demo:
	bash scripts/demo.sh --out out/paper

## Everything CI checks, in order of increasing cost.
test: self-contained lint test-rust test-properties doc package embedded-build embedded-test fuzz-replay python-test test-reliability
	@echo "make test: all checks passed"

## Random exploration of the property tests: 100,000 fresh cases per
## property (not part of `make test`; about 10 minutes on 2 cores).
explore:
	env -u PROPTEST_RNG_SEED PROPTEST_CASES=100000 $(CARGO) test -p smc-core --release --test core_properties --test lyapunov_properties

## The repository stands on its own: nothing cites the reading notes of
## the paper kept outside it (the specification is docs/PAPER.md).
self-contained:
	bash scripts/check-self-contained.sh

lint:
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

test-rust:
	$(CARGO) test --workspace

## The core safety properties at 10,000 cases each (bounded finite output,
## Lyapunov non-increase), in release mode; and the firmware's own f32
## square root against IEEE sqrt on all 2^32 inputs (about 26 s of
## processor time).
test-properties:
	PROPTEST_CASES=10000 $(CARGO) test -p smc-core --release --test core_properties --test lyapunov_properties
	$(CARGO) test -p smc-core --release --lib -- --ignored sqrt_every_f32

doc:
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps

## The two published crates package and build from their .crate files,
## together: cargo verifies motor-plant against the packaged smc-core
## through a local registry overlay, as it will resolve on the registry
## (the script first drops cargo's cached extractions of our own crates,
## which cargo would otherwise reuse across checkouts at the same path).
## CI packages its clean clone as is; elsewhere uncommitted changes are
## allowed (PACKAGE_FLAGS= to refuse them as CI does).
PACKAGE_FLAGS ?= $(if $(CI),,--allow-dirty)
package:
	CARGO="$(CARGO)" bash scripts/package.sh $(PACKAGE_FLAGS)

## The Python API reference (pdoc, warnings are errors) in
## target/python-doc; python-test builds it too.
python-doc:
	bash scripts/python-doc.sh

## smc-core must build for a Cortex-M4F; the pinned toolchain file lists the
## target, and the explicit add covers a toolchain installed without it.
embedded-build:
	rustup target add $(EMBEDDED_TARGET) >/dev/null 2>&1 || true
	$(CARGO) build -p smc-core --target $(EMBEDDED_TARGET) --release

## The firmware on an emulated Cortex-M4F (QEMU mps2-an386), compared bit
## for bit with the host; installs qemu-system-arm if missing.
embedded-test:
	bash tests/embedded/run.sh

## Every committed corpus file of every fuzz target through the target's
## body, on the pinned stable toolchain without libFuzzer (fuzz/ is its own
## workspace; fuzz/README.md has the contracts and the nightly runs).
.PHONY: fuzz-replay
fuzz-replay:
	$(CARGO) test --manifest-path fuzz/Cargo.toml --locked

## The Python package: builds it into .venv, stubtest, mypy, pytest (the
## Dask cluster and README tests included), the API reference, the abi3
## manylinux2014 wheel installed into a clean venv without Rust and tested
## there, and the sdist built and installed into another.
python-test:
	bash scripts/python-test.sh

## Slow reliability tests (release): 10^8 closed-loop steps, and an MCAP
## writer killed by SIGKILL read back with the Python reader of .venv
## (built by python-test).
test-reliability:
	$(CARGO) test -p smc-tests --release --test long_run -- --ignored
	$(CARGO) test -p smc-tests --release --test mcap_crash -- --ignored
