#!/usr/bin/env python3
"""Footprint table of the embedded check, from the firmware ELF and its log.

usage: footprint.py LLVM_BIN_DIR FIRMWARE_ELF QEMU_LOG

Reads the firmware's `FOOT` and `CALIB` lines from QEMU_LOG, the symbol
table (llvm-nm) and the disassembly (llvm-objdump) of FIRMWARE_ELF, and
prints a Markdown table on stdout, and on stderr, for run.sh's checks, a
`PANICS name n_panic_functions n_indirect_calls names` and an
`INSNS name mean min max` line (instructions per step) per case:

- step text: size of the `#[inline(never)]` function `step_of::<C>` (the
  controller's step, inlined into it), and the same plus every function it
  reaches through direct calls (libm, compiler builtins), each counted once;
- RAM: `size_of` the controller and of its state, printed by the firmware;
- stack: painted high-water mark of one `step_of` call, over all steps;
- instructions per step: mean, fewest and most over the closed loop, from SysTick under
  QEMU `-icount` (virtual time advances a fixed amount per instruction),
  calibrated with a loop of known instruction count. These are executed
  instructions, not cycles: QEMU models no pipeline, wait states or FPU
  latencies.
"""

import re
import subprocess
import sys


# The symbols of Rust's panic machinery (demangled names).
PANIC = re.compile(
    r"core::panicking|panic_bounds_check|panic_fmt|unwrap_failed|expect_failed|"
    r"slice_(start|end)?_?index|rust_begin_unwind|panic_handler|core::panic"
)


def tool(bin_dir, name, *args):
    return subprocess.run(
        [f"{bin_dir}/{name}", *args], check=True, capture_output=True, text=True
    ).stdout


def parse_kv(line):
    return dict(kv.split("=", 1) for kv in line.split()[2:] if "=" in kv)


def main():
    bin_dir, elf, log = sys.argv[1:4]
    lines = open(log, encoding="utf-8", errors="replace").read().splitlines()
    calib = next(parse_kv("x " + l) for l in lines if l.startswith("CALIB "))
    foots = [(l.split()[1], parse_kv(l)) for l in lines if l.startswith("FOOT ")]

    # Functions: address -> (size, name); Thumb bit cleared.
    funcs = {}
    for l in tool(bin_dir, "llvm-nm", "--print-size", "--demangle", elf).splitlines():
        m = re.match(r"([0-9a-f]+) ([0-9a-f]+) [tTwW] (.*)", l)
        if m:
            funcs[int(m.group(1), 16) & ~1] = (int(m.group(2), 16), m.group(3))

    # Direct call/branch edges between functions, from the disassembly.
    edges, fused, indirect, current = {}, {}, {}, None
    # calls, branches and conditional branches (a conditional tail call
    # reaches its target as a call does)
    cond = "eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le"
    branch = re.compile(rf"\s(bl|b(?:{cond})?|bx|blx)(?:\.w)?\s+0x([0-9a-f]+)\s")
    for l in tool(bin_dir, "llvm-objdump", "-d", "--no-show-raw-insn", elf).splitlines():
        m = re.match(r"([0-9a-f]+) <.*>:$", l)
        if m:
            current = int(m.group(1), 16)
            edges.setdefault(current, set())
            continue
        if current is None:
            continue
        b = branch.search(l)
        if b:
            target = int(b.group(2), 16)
            size = funcs.get(current, (0, ""))[0]
            if not current <= target < current + size:
                edges[current].add(target)
        if re.search(r"\svf(n)?m[as]\.f32\s", l):
            fused[current] = fused.get(current, 0) + 1
        if re.search(r"\sblx\s+r\d+", l):
            indirect[current] = indirect.get(current, 0) + 1

    def closure(root):
        seen, todo = set(), [root]
        while todo:
            f = todo.pop()
            if f in seen:
                continue
            seen.add(f)
            todo.extend(t for t in edges.get(f, ()) if t in funcs)
        return seen

    known_insns = int(calib["known_insns"])
    known_ticks = int(calib["known_ticks"])
    insn_per_tick = known_insns / known_ticks if known_ticks else 0.0
    empty = int(calib["empty_interval_ticks"]) / int(calib["intervals"])

    print("| controller (f32) | step text, B | step + callees, B | callees | "
          "struct RAM, B | state RAM, B | stack of one step, B | instructions/step, mean (min-max) |")
    print("|---|---:|---:|---|---:|---:|---:|---:|")
    for name, kv in foots:
        root = int(kv["step_fn"], 16)
        own = funcs.get(root, (0, "?"))[0]
        reach = closure(root)
        total = sum(funcs[f][0] for f in reach)
        callees = sorted(
            re.sub(r"::h[0-9a-f]{16}$", "", funcs[f][1]) for f in reach if f != root
        )
        callees = ", ".join(c.split("::")[-1] for c in callees) or "none"
        nfused = sum(fused.get(f, 0) for f in reach)
        if nfused:
            callees += f" ({nfused} fused FP instr.)"
        # A panic path: any reachable function of the panic machinery
        # (core::panicking, the unwrap/expect/index failure helpers, the
        # panic handler). Direct calls only: the step makes no indirect
        # ones (a `blx rN` would show as an unresolved edge, counted below).
        panics = sorted(
            re.sub(r"::h[0-9a-f]{16}$", "", funcs[f][1])
            for f in reach
            if PANIC.search(funcs[f][1])
        )
        indirect_calls = sum(indirect.get(f, 0) for f in reach)
        print(f"PANICS {name} {len(panics)} {indirect_calls} {'; '.join(panics)}", file=sys.stderr)
        state = kv["state_bytes"]
        state = "n/a" if state == "-1" else state
        steps = int(kv["steps"])
        if insn_per_tick:
            def count(ticks):
                return ticks * insn_per_tick - empty * insn_per_tick

            mean = count(int(kv["step_ticks"]) / steps)
            lo, hi = count(int(kv["min_ticks"])), count(int(kv["max_ticks"]))
            insns = f"{mean:.0f} ({lo:.0f}-{hi:.0f})"
            print(f"INSNS {name} {mean:.2f} {lo:.0f} {hi:.0f}", file=sys.stderr)
        else:
            insns = "n/a"
        print(f"| {name} | {own} | {total} | {callees} | {kv['struct_bytes']} | "
              f"{state} | {kv['stack_bytes']} | {insns} |")
    print()
    print(f"Calibration: {known_insns} known instructions = {known_ticks} SysTick "
          f"ticks ({insn_per_tick:g} instructions/tick); timer-read overhead "
          f"{empty * insn_per_tick:.1f} instructions per interval, subtracted.")


if __name__ == "__main__":
    main()
