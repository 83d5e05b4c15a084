#!/usr/bin/env python3
"""Writes the seed corpus of the `observer_sequence` fuzz target to
fuzz/corpus/observer_sequence/ (deterministic: the same files every run).

The bytes follow the `arbitrary` 1.x encoding of the target's input
(src/observer_sequence.rs): integers little-endian, a bool the low bit of
a byte, an enum variant `k` of `n` a u32 `v` with `(v * n) >> 32 == k`,
then fields in declaration order; after the header, operations until the
bytes run out. Scenarios drive each harness through its contract's
clauses (wrap-around, glitches, a latched fault and its clear, coasting,
bad buses); a few pseudo-random files follow.

    python3 fuzz/scripts/observer_corpus.py
"""

import math
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "corpus", "observer_sequence")


def variant(k, n):
    return struct.pack("<I", -(-k * 2**32 // n))


def i8(x):
    return struct.pack("<b", x)


def u8(x):
    return struct.pack("<B", x)


def i16(x):
    return struct.pack("<h", x)


def u32(x):
    return struct.pack("<I", x & 0xFFFFFFFF)


def boolean(b):
    return u8(1 if b else 0)


def num(x):
    """A `Num`: NaN and +-inf by tag, a value within +-32.767 in
    thousandths, any other as raw bits."""
    if isinstance(x, float) and math.isnan(x):
        return u8(0)
    if x == math.inf:
        return u8(1)
    if x == -math.inf:
        return u8(0x81)
    v = round(abs(x) * 1000)
    if v > 32767:
        return u8(7) + struct.pack("<d", x)
    return u8(0x8A if x < 0 else 0x0A) + i16(v)


HARNESS = {"observer": 0, "supervised": 1, "speed_loop": 2}
OBSERVER = {"model": 0, "tracking": 1, "tracking_no_dead_band": 2}
CONTROLLER = {"prrl": 0, "pid": 1, "super_twisting": 2}
CPR = {"small": 0, "quadrature": 1, "paper": 2}
BITS = {16: 0, 32: 1}


def header(harness, single, observer, controller, cpr="paper", bits=16, dt=0,
           bandwidth=0, model=(0, 0, 0), u_max=0, dmax=0, feed_forward=False, modulus=None):
    """`modulus`: None (2^bits), "cpr" or a number."""
    b = variant(HARNESS[harness], 3) + boolean(single)
    b += variant(OBSERVER[observer], 3) + variant(CONTROLLER[controller], 3)
    b += variant(CPR[cpr], 4)
    b += variant(BITS[bits], 3) if bits in BITS else variant(2, 3) + u8(bits)
    b += i8(dt) + i8(bandwidth) + b"".join(i8(m) for m in model)
    b += i8(u_max) + i8(dmax) + boolean(feed_forward)
    if modulus is None:
        b += variant(0, 3)
    elif modulus == "cpr":
        b += variant(1, 3)
    else:
        b += variant(2, 3) + u32(modulus)
    return b


def op(k):
    return variant(k, 9)


def counts(k):
    return op(0) + variant(k, 6)


def ramp(speed, accel, n):
    return counts(0) + i16(speed) + i8(accel) + u8(n)


def jump(j):
    return counts(1) + u32(j)


def stuck(n):
    return counts(2) + u8(n)


def raw(x):
    return counts(3) + u32(x)


def near_wrap(b):
    return counts(4) + u8(b)


def dither(d, n):
    return counts(5) + i8(d) + u8(n)


def command(u):
    return op(1) + num(u)


def set_point(r, r_dot=0.0, r_ddot=0.0):
    return op(2) + num(r) + num(r_dot) + num(r_ddot)


def retune(*b):
    return op(3) + b"".join(i8(x) for x in b)


CLEAR, RESET, ENABLE, DISABLE = op(4), op(5), op(6), op(7)


def vbus(v):
    return op(8) + num(v)


def xorshift(seed):
    x = seed
    while True:
        x ^= (x << 13) & 0xFFFFFFFFFFFFFFFF
        x ^= x >> 7
        x ^= (x << 17) & 0xFFFFFFFFFFFFFFFF
        yield x & 0xFF


SCENARIOS = {
    # spin-up through the 16-bit wrap, a counter upset, a stuck encoder
    # under a large command (latched, then coasting), clear, spin again
    "supervised-prrl-f64-stuck-clear": header("supervised", False, "model", "prrl")
    + set_point(1.0) + ramp(0, 1, 109) + ramp(109, 0, 255) + near_wrap(3) + ramp(109, 0, 20)
    + jump(30000) + ramp(109, 0, 50) + stuck(120) + stuck(20) + CLEAR + stuck(0)
    + ramp(0, 1, 100) + set_point(-1.0) + ramp(100, -2, 100),
    # 32-bit counter near its wrap, dithering edges, a NaN set point (held
    # then coasting), re-tunes, applied commands of any value
    "supervised-pid-f32-wrap32": header("supervised", True, "tracking", "pid", cpr="quadrature", bits=32)
    + set_point(0.5) + near_wrap(10) + ramp(7, 0, 40) + dither(1, 60) + set_point(math.nan)
    + ramp(7, 0, 15) + set_point(0.5, 1.0) + retune(10, -10, 20, 0) + command(math.inf)
    + command(30.0) + ramp(7, 1, 80) + raw(0xFFFF_FFF0) + ramp(3, 0, 30) + RESET + ramp(0, 0, 10),
    # reversed encoder: the count runs against the command
    "supervised-st-f64-reversed": header("supervised", False, "model", "super_twisting", feed_forward=True)
    + set_point(2.0) + ramp(0, -1, 200) + ramp(-200, 0, 200) + CLEAR + ramp(0, 1, 50),
    # a bridge on a bus: disabled, enabled, a sagging, lost and infinite
    # bus, re-tune, disable and enable again
    "speed-loop-prrl-f32": header("speed_loop", True, "model", "prrl", feed_forward=True)
    + ramp(5, 0, 20) + ENABLE + set_point(1.0) + ramp(0, 1, 100) + vbus(6.0) + ramp(100, 0, 50)
    + vbus(0.0) + ramp(100, 0, 5) + vbus(math.nan) + ramp(100, 0, 3) + vbus(math.inf)
    + ramp(100, 0, 3) + vbus(24.0) + retune(-20, 5, 5, 0) + ramp(100, 0, 60) + DISABLE
    + ramp(100, -1, 50) + ENABLE + set_point(math.inf) + ramp(50, 0, 15) + set_point(0.2)
    + ramp(50, 0, 50) + command(-1e3),
    "speed-loop-pid-f64-small-encoder": header("speed_loop", False, "tracking_no_dead_band", "pid", cpr="small")
    + ENABLE + set_point(0.3) + ramp(0, 1, 30) + ramp(3, 0, 200) + jump(0x8000) + stuck(60)
    + RESET + ramp(3, 0, 40),
    # observers alone: wrap, jumps, raw values, commands of any value,
    # init at a speed, reset
    "observer-model-f32": header("observer", True, "model", "prrl")
    + ramp(0, 2, 100) + ramp(200, 0, 255) + jump(0xFFFF_0000) + command(math.nan) + command(12.0)
    + ramp(200, -3, 150) + raw(12345) + ENABLE + set_point(1.5) + ENABLE + ramp(160, 0, 20)
    + retune(40) + ramp(160, 0, 30) + RESET + stuck(3),
    # a 500-line encoder on a 16-bit timer reloading at 1999: the count
    # wraps every revolution; raw values beyond it, a jump, a stuck count
    # latched and cleared
    "supervised-prrl-f64-modulo-cpr": header("supervised", False, "model", "prrl", cpr="small",
                                             modulus="cpr")
    + set_point(1.0) + ramp(0, 1, 30) + ramp(30, 0, 255) + near_wrap(2) + ramp(30, 0, 40)
    + raw(2000) + ramp(30, 0, 20) + raw(0xFFFF_FFFF) + raw(70000) + ramp(30, 0, 20) + jump(900)
    + ramp(30, 0, 50) + stuck(120) + CLEAR + ramp(0, 1, 60) + set_point(-1.0) + ramp(60, -2, 80),
    # a counter of an odd modulus, observers alone: a raw value beyond it
    # first (nothing starts), wraps both ways, init, reset
    "observer-model-f32-modulo-odd": header("observer", True, "model", "pid", cpr="quadrature",
                                            modulus=4001)
    + raw(4001) + raw(5) + ramp(0, 2, 100) + ramp(200, 0, 200) + raw(123456) + ramp(200, -4, 100)
    + near_wrap(0) + ENABLE + set_point(1.0) + ENABLE + ramp(-200, 0, 60) + RESET + raw(9999)
    + stuck(3),
    "observer-tracking-f64": header("observer", False, "tracking", "super_twisting", bits=12, cpr="quadrature")
    + ramp(0, 1, 200) + near_wrap(0) + dither(-1, 100) + command(math.inf) + jump(2048)
    + ramp(-30, 0, 100) + retune(-60) + ramp(-30, 0, 50),
}


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, data in SCENARIOS.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    for i, n in enumerate([64, 256, 1024, 4096]):
        g = xorshift(0x9E3779B97F4A7C15 + i)
        data = bytes(next(g) for _ in range(n))
        with open(os.path.join(OUT, f"random-{i:02}"), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
