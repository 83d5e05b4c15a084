#!/usr/bin/env bash
# The embedded proof of smc-core: builds the Cortex-M4F firmware, runs it on
# QEMU's mps2-an386 with a time limit, runs the same computation on the host,
# and fails unless every RESULT line matches bit for bit. Then prints the
# footprint table measured from the firmware (Markdown, on stdout) and checks
# the PRRL 2-SMC targets (<= 4 KiB of step text, <= 64 B of state).
#
# Usage: bash tests/embedded/run.sh       (from anywhere; needs no arguments)
# Installs qemu-system-arm with apt-get if it is missing (as root, or with
# sudo), the rustup target and llvm-tools. Environment:
#   QEMU_TIMEOUT   seconds allowed for the firmware run (default 300)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here"

target=thumbv7em-none-eabihf
qemu_timeout="${QEMU_TIMEOUT:-300}"
out="$here/target/embedded-check"
mkdir -p "$out"
passed=0
failed=0
pass() { echo "ok: $1"; passed=$((passed + 1)); }
fail() { echo "FAILED: $1"; failed=$((failed + 1)); }

# --- tools -----------------------------------------------------------------
if ! command -v qemu-system-arm >/dev/null 2>&1; then
    echo "qemu-system-arm missing: installing it with apt-get"
    sudo=""
    if [ "$(id -u)" != 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends qemu-system-arm
fi
qemu-system-arm --version | head -n 1

rustup target add "$target" >/dev/null 2>&1 || true
rustup component add llvm-tools >/dev/null 2>&1 || true
llvm_bin="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"
have_llvm=yes
for t in llvm-nm llvm-objdump; do
    [ -x "$llvm_bin/$t" ] || have_llvm=no
done

# --- build -----------------------------------------------------------------
cargo build --release --target "$target" -p firmware
cargo build --release -p host
firmware="$here/target/$target/release/firmware"
host="$here/target/release/host"

# Bit-for-bit agreement relies on both sides using the pure-Rust libm
# through num-traits, not the platform's: num-traits' `std` feature must be
# off on both targets.
for t in "$target" "$(rustc -vV | sed -n 's/^host: //p')"; do
    pkg=host
    [ "$t" = "$target" ] && pkg=firmware
    feats="$(cargo tree -p "$pkg" --target "$t" -e features -i num-traits 2>/dev/null || true)"
    if echo "$feats" | grep -q 'num-traits feature "std"'; then
        fail "num-traits has its std feature on $t"
    elif echo "$feats" | grep -q 'num-traits feature "libm"'; then
        pass "num-traits uses libm, not std, on $t"
    else
        fail "could not read num-traits features on $t"
    fi
done

# --- run -------------------------------------------------------------------
# -icount shift=6: virtual time advances 64 ns per instruction, so the 25 MHz
# SysTick (40 ns) ticks at least once per instruction and the firmware can
# count instructions; the results do not depend on it.
set +e
timeout "$qemu_timeout" qemu-system-arm -M mps2-an386 -nographic \
    -semihosting-config enable=on,target=native \
    -icount shift=6,align=off,sleep=off \
    -kernel "$firmware" </dev/null >"$out/firmware.log" 2>&1
qemu_rc=$?
set -e
cat "$out/firmware.log"
if [ "$qemu_rc" = 0 ] && grep -q '^DONE' "$out/firmware.log"; then
    pass "firmware ran to completion under QEMU and exited 0"
else
    fail "firmware run: exit code $qemu_rc (124 = timed out after ${qemu_timeout}s)"
fi

"$host" >"$out/host.log"
grep '^RESULT ' "$out/firmware.log" | tr -d '\r' >"$out/firmware.results" || true
grep '^RESULT ' "$out/host.log" >"$out/host.results" || true
n="$(wc -l <"$out/host.results")"
if [ "$n" -gt 0 ] && diff -u "$out/host.results" "$out/firmware.results"; then
    pass "all $n RESULT lines identical on Cortex-M4F (QEMU) and host"
else
    fail "RESULT lines differ between host (-) and firmware (+)"
fi

# --- footprint -------------------------------------------------------------
if [ "$have_llvm" = yes ]; then
    python3 "$here/footprint.py" "$llvm_bin" "$firmware" "$out/firmware.log" | tee "$out/footprint.md"
    row="$(grep '^| PRRL2SMC ' "$out/footprint.md" || true)"
    if [ -n "$row" ]; then
        text="$(echo "$row" | awk -F'|' '{gsub(/ /, "", $4); print $4}')"
        state="$(echo "$row" | awk -F'|' '{gsub(/ /, "", $7); print $7}')"
        if [ "$text" -le 4096 ]; then pass "PRRL2SMC step text ${text} B <= 4096 B"
        else fail "PRRL2SMC step text ${text} B > 4096 B"; fi
        if [ "$state" != n/a ] && [ "$state" -le 64 ]; then pass "PRRL2SMC state ${state} B <= 64 B"
        else fail "PRRL2SMC state ${state} B, target <= 64 B"; fi
    else
        echo "note: no PRRL2SMC case in this build; footprint targets not checked"
    fi
else
    echo "note: llvm-tools not available; footprint table skipped"
fi

echo "embedded: $passed passed, $failed failed"
[ "$failed" = 0 ]
