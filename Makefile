# The two commands of the README:
#   make demo   - the paper's comparison with defaults (the main job)
#   make test   - every test, lint and build check (what CI runs)
SHELL := /bin/bash
.DEFAULT_GOAL := help
CARGO ?= cargo
EMBEDDED_TARGET := thumbv7em-none-eabihf

.PHONY: help demo test test-rust lint doc embedded-build embedded-test python-test

help:
	@echo "make demo   run the paper's comparison (writes out/paper)"
	@echo "make test   run every test and check (CI runs this)"

## The main job: the paper's comparison with defaults (sets up .venv first).
demo:
	bash scripts/demo.sh --out out/paper

## Everything CI checks, in order of increasing cost.
test: lint test-rust doc embedded-build embedded-test python-test
	@echo "make test: all checks passed"

lint:
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

test-rust:
	$(CARGO) test --workspace

doc:
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps

## smc-core must build for a Cortex-M4F; the pinned toolchain file lists the
## target, and the explicit add covers a toolchain installed without it.
embedded-build:
	rustup target add $(EMBEDDED_TARGET) >/dev/null 2>&1 || true
	$(CARGO) build -p smc-core --target $(EMBEDDED_TARGET) --release

## The firmware on an emulated Cortex-M4F (QEMU mps2-an386), compared bit
## for bit with the host; installs qemu-system-arm if missing.
embedded-test:
	bash tests/embedded/run.sh

## The Python package: builds it into .venv, stubtest, mypy, pytest, and a
## wheel installed into a clean venv.
python-test:
	bash scripts/python-test.sh
