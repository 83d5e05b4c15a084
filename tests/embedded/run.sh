#!/usr/bin/env bash
# The embedded proof of smc-core: builds the Cortex-M4F firmware, runs it on
# QEMU's mps2-an386 with a time limit, runs the same computation on the host,
# and fails unless every RESULT line matches bit for bit. Then prints the
# footprint table measured from the firmware (Markdown, on stdout) and checks
# the targets of the PRRL 2-SMC (<= 4 KiB of step text with its callees,
# <= 64 B of state) and of its implicit discretisation (<= 64 B of state, and
# its step at alpha = 1/2 <= 40 instructions more than the explicit one),
# checks the encoder supervision's fault cases, and checks the supervised
# loop against its targets (<= 4 KiB, <= 500 instructions per step) and the
# PRRL step against its 220 instructions (failures in the release profile,
# notes in the size profile).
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
qemu-system-arm --version | sed -n 1p   # sed reads it all: no SIGPIPE

rustup target add "$target" >/dev/null 2>&1 || true
rustup component add llvm-tools >/dev/null 2>&1 || true
llvm_bin="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"
have_llvm=yes
for t in llvm-nm llvm-objdump; do
    [ -x "$llvm_bin/$t" ] || have_llvm=no
done

# --- build -----------------------------------------------------------------
profiles="release size"   # opt-level 3 and "s", see Cargo.toml
for profile in $profiles; do
    cargo build --profile "$profile" --target "$target" -p firmware
done
cargo build --release -p host
host="$here/target/release/host"
host_triple="$(rustc -vV | sed -n 's/^host: //p')"

# Bit-for-bit agreement relies on both sides using the pure-Rust libm
# through num-traits, not the platform's: num-traits' `std` feature must be
# off on both targets.
for t in "$target" "$host_triple"; do
    pkg=host
    [ "$t" = "$target" ] && pkg=firmware
    tree_err="$out/cargo-tree-$t.stderr"
    feats="$(cargo tree -p "$pkg" --target "$t" -e features -i num-traits 2>"$tree_err" || true)"
    # Here-strings, not `echo | grep -q`: bash's echo writes line by line,
    # and grep -q leaving at the first match would kill it with SIGPIPE,
    # which pipefail turns into a failed test (seen once in CI).
    if grep -q 'num-traits feature "std"' <<<"$feats"; then
        fail "num-traits has its std feature on $t"
    elif grep -q 'num-traits feature "libm"' <<<"$feats"; then
        pass "num-traits uses libm, not std, on $t"
    else
        fail "could not read num-traits features on $t"
        sed 's/^/    cargo tree: /' "$tree_err"
    fi
done

"$host" >"$out/host.log"
grep '^RESULT ' "$out/host.log" >"$out/host.results" || true
# The controllers built by the compiler (a `static`, const constructors)
# equal the ones built at run time and step alike: each static case's
# RESULT line equals its run-time twin's.
result_of() { grep "^RESULT $1 " "$out/host.results" | sed 's/^RESULT [A-Z0-9_]* //' || true; }
static_twin() {   # STATIC_CASE RUNTIME_CASE WHAT
    local a b
    a="$(result_of "$1")"
    b="$(result_of "$2")"
    if [ -n "$a" ] && [ "$a" = "$b" ]; then
        pass "the const-built $3 ($1, a static) equals the run-time one ($2) and steps alike"
    else
        fail "the const-built $3 ($1) differs from the run-time one ($2)"
    fi
}
static_twin PRRL2SMC_STATIC PRRL2SMC_SQRT "PRRL 2-SMC"
static_twin PRRL2SMC_IMPLICIT_STATIC PRRL2SMC_IMPLICIT "implicit PRRL 2-SMC"
static_twin PRRL2SMC_MODELOBS_STATIC PRRL2SMC_MODELOBS "PRRL 2-SMC + model observer"
# The encoder supervision (loop-core's PRRL2SMC_SUPERVISED* cases; the
# firmware's lines equal these, checked below). On a sound encoder it
# changes no command: the supervised loop's u bits equal the observed
# loop's. A persistent jump of the count is one glitch, absorbed whole. A
# count stuck or mirrored from sample FAULT_FROM on (cases.rs) is the
# fault it names, detected within the design's detection time, 46 samples
# (4.6 ms; smc-core's supervision docs) of the first faulted difference.
field_of() { grep "^RESULT $1 " "$out/host.results" | tr ' ' '\n' | sed -n "s/^$2=//p" || true; }
fault_from=2500
detect_steps=46
a="$(field_of PRRL2SMC_SUPERVISED checksum)"
if [ -n "$a" ] && [ "$a" = "$(field_of PRRL2SMC_MODELOBS checksum)" ] &&
    [ "$(field_of PRRL2SMC_SUPERVISED sensor_fault)/$(field_of PRRL2SMC_SUPERVISED glitches)" = none/0 ]; then
    pass "the supervised PRRL 2-SMC + model observer on a sound encoder: no fault, no glitch, u bit for bit as without supervision"
else
    fail "the supervised PRRL 2-SMC on a sound encoder: checksum $a (unsupervised $(field_of PRRL2SMC_MODELOBS checksum)), fault $(field_of PRRL2SMC_SUPERVISED sensor_fault), glitches $(field_of PRRL2SMC_SUPERVISED glitches)"
fi
a="$(result_of PRRL2SMC_SQRT_SUPERVISED)"
if [ -n "$a" ] && [ "$a" = "$(result_of PRRL2SMC_SUPERVISED)" ]; then
    pass "the supervised loop with the exponent in the controller's type (PRRL2SMC_SQRT_SUPERVISED) steps as PRRL2SMC_SUPERVISED"
else
    fail "PRRL2SMC_SQRT_SUPERVISED differs from PRRL2SMC_SUPERVISED"
fi
for pair in STUCK:stuck SWAPPED:reversed; do
    case="PRRL2SMC_SUPERVISED_${pair%%:*}"
    want="${pair#*:}"
    got="$(field_of "$case" sensor_fault)"
    at="$(field_of "$case" detected_at)"
    if [ "$got" = "$want" ] && [ "$at" -gt "$fault_from" ] 2>/dev/null &&
        [ "$at" -le $((fault_from + detect_steps)) ]; then
        pass "$case: $want detected at sample $at, $((at - fault_from)) after the fault (<= $detect_steps)"
    else
        fail "$case: fault ${got:-?} at sample ${at:-?}, want $want within $detect_steps samples of $fault_from"
    fi
done
case=PRRL2SMC_SUPERVISED_JUMP
if [ "$(field_of $case sensor_fault)/$(field_of $case glitches)" = none/1 ] &&
    [ "$(field_of $case checksum)" = "$(field_of PRRL2SMC_SUPERVISED checksum)" ]; then
    pass "$case: the +30000-count jump is one glitch, no fault, u bit for bit as on a sound encoder"
else
    fail "$case: fault $(field_of $case sensor_fault), glitches $(field_of $case glitches), checksum $(field_of $case checksum)"
fi
if grep -q '^RESULT SPEEDLOOP_ISR ' "$out/host.results"; then
    pass "the speed loop in a static (SPEED_LOOP) equals the run-time one"
else
    fail "the speed loop in a static differs from the run-time one"
fi
cat "$out/host.log"

# --- run and compare, footprint ----------------------------------------------
# -icount shift=6: virtual time advances 64 ns per instruction, so the 25 MHz
# SysTick (40 ns) ticks at least once per instruction and the firmware can
# count instructions; the results do not depend on it.
for profile in $profiles; do
    firmware="$here/target/$target/$profile/firmware"
    log="$out/firmware-$profile.log"
    echo "--- firmware, profile $profile"
    set +e
    timeout "$qemu_timeout" qemu-system-arm -M mps2-an386 -nographic \
        -semihosting-config enable=on,target=native \
        -icount shift=6,align=off,sleep=off \
        -kernel "$firmware" </dev/null >"$log" 2>&1
    qemu_rc=$?
    set -e
    cat "$log"
    if [ "$qemu_rc" = 0 ] && grep -q '^DONE' "$log"; then
        pass "[$profile] firmware ran to completion under QEMU and exited 0"
    else
        fail "[$profile] firmware run: exit code $qemu_rc (124 = timed out after ${qemu_timeout}s)"
    fi

    grep '^RESULT ' "$log" | tr -d '\r' >"$out/firmware-$profile.results" || true
    n="$(wc -l <"$out/host.results")"
    if [ "$n" -gt 0 ] && diff -u "$out/host.results" "$out/firmware-$profile.results"; then
        pass "[$profile] all $n RESULT lines identical on Cortex-M4F (QEMU) and host"
    else
        fail "[$profile] RESULT lines differ between host (-) and firmware (+)"
    fi

    if [ "$have_llvm" != yes ]; then
        echo "note: llvm-tools not available; footprint table skipped"
        continue
    fi
    echo
    echo "Footprint, profile $profile:"
    echo
    checks="$out/footprint-$profile.checks"
    python3 "$here/footprint.py" "$llvm_bin" "$firmware" "$log" 2>"$checks" | tee "$out/footprint-$profile.md"
    # No panic path is reachable from any step (checked on the disassembly:
    # the functions each step reaches by direct calls, and no indirect call).
    while read -r _ case n indirect rest; do
        if [ "$n" = 0 ] && [ "$indirect" = 0 ]; then
            pass "[$profile] $case: no panic path reachable from the step"
        else
            fail "[$profile] $case: $n panic function(s), $indirect indirect call(s) reachable from the step: $rest"
        fi
    done < <(grep '^PANICS ' "$checks")
    # The targets of the PRRL 2-SMC: its step with every function it calls
    # <= 4 KiB, its state <= 64 B; the state of the implicit one <= 64 B
    # too (its code is reported, not held to a target: see README.md).
    for case in PRRL2SMC PRRL2SMC_IMPLICIT; do
        row="$(grep "^| $case " "$out/footprint-$profile.md" || true)"
        if [ -z "$row" ]; then
            fail "[$profile] no $case row in the footprint table"
            continue
        fi
        text="$(awk -F'|' '{gsub(/ /, "", $4); print $4}' <<<"$row")"
        state="$(awk -F'|' '{gsub(/ /, "", $7); print $7}' <<<"$row")"
        if [ "$case" = PRRL2SMC ]; then
            if [ "$text" -le 4096 ]; then pass "[$profile] $case step + callees ${text} B <= 4096 B"
            else fail "[$profile] $case step + callees ${text} B > 4096 B"; fi
        else
            echo "note: [$profile] $case step + callees ${text} B"
        fi
        if [ "$state" != n/a ] && [ "$state" -le 64 ]; then pass "[$profile] $case state ${state} B <= 64 B"
        else fail "[$profile] $case state ${state} B, target <= 64 B"; fi
    done
    # The instruction and size targets: the PRRL 2-SMC's step <= 220
    # instructions (mean over the nominal closed loop); the supervised loop
    # (the designed PRRL 2-SMC, the model observer, the encoder supervisor)
    # <= 500 instructions per step, and with the exponent in the
    # controller's type (PRRL2SMC_SQRT_SUPERVISED; any alpha links libm's
    # powf, about 1.9 KB) its step with every function it calls <= 4 KiB.
    # They fail the run in the release profile, the one firmware ships;
    # in the size profile they are notes with the numbers.
    row_of() { grep "^| $1 " "$out/footprint-$profile.md" || true; }
    col_of() { awk -F'|' -v c="$2" '{gsub(/ /, "", $c); print $c}' <<<"$(row_of "$1")"; }
    mean_of() { awk -v c="$1" '$1 == "INSNS" && $2 == c {print $3, $4, $5}' "$checks"; }
    target() {
        if [ "$1" = yes ]; then pass "[$profile] $2"
        elif [ "$profile" = release ]; then fail "[$profile] $2 (target not met)"
        else echo "note: [$profile] $2 (target not met)"; fi
    }
    for c in PRRL2SMC PRRL2SMC_SUPERVISED PRRL2SMC_SQRT_SUPERVISED; do
        if [ -z "$(row_of $c)" ]; then
            fail "[$profile] no $c row in the footprint table"
            continue
        fi
        read -r mean lo hi < <(mean_of $c) || true
        limit=500
        [ "$c" = PRRL2SMC ] && limit=220
        ok="$(awk -v x="$mean" -v l="$limit" 'BEGIN {print (x <= l) ? "yes" : "no"}')"
        target "$ok" "$c ${mean} instructions per step (mean; ${lo}-${hi}), target <= $limit"
        if [ "$c" = PRRL2SMC_SQRT_SUPERVISED ]; then
            text="$(col_of $c 4)"
            ok=no
            [ "$text" -le 4096 ] && ok=yes
            target "$ok" "$c step + callees ${text} B, target <= 4096 B"
        fi
    done
    # The implicit step at alpha = 1/2 costs at most 40 instructions more
    # than the explicit one (mean over the closed loop, under QEMU -icount).
    # The most per step is reported alongside.
    read -r explicit explicit_max < <(awk '$1 == "INSNS" && $2 == "PRRL2SMC" {print $3, $5}' "$checks") || true
    read -r implicit implicit_max < <(awk '$1 == "INSNS" && $2 == "PRRL2SMC_IMPLICIT" {print $3, $5}' "$checks") || true
    if [ -n "${explicit:-}" ] && [ -n "${implicit:-}" ]; then
        extra="$(awk -v a="$implicit" -v b="$explicit" 'BEGIN {printf "%.1f", a - b}')"
        what="implicit PRRL step ${implicit} instructions (mean; most ${implicit_max}), explicit ${explicit} (most ${explicit_max}): ${extra} more"
        if awk -v x="$extra" 'BEGIN {exit !(x <= 40)}'; then pass "[$profile] $what (<= 40)"
        else fail "[$profile] $what (target <= 40)"; fi
    else
        fail "[$profile] no instruction counts for PRRL2SMC and PRRL2SMC_IMPLICIT"
    fi
done

echo "embedded: $passed passed, $failed failed"
[ "$failed" = 0 ]
