#!/usr/bin/env python3
"""Scaling of ``smc.montecarlo``: time against the number of runs and
against the run length, with 1 and 2 threads, on the batched engine and on
the scalar path, and the memory per run; writes a plot
(``docs/scaling.png``, with matplotlib) and a Markdown table
(``docs/scaling.md``).

The configuration is the benchmark's: the designed PRRL 2-SMC, the
nominal plant with dA, dB, dC drawn within 20 % of An, Bn, Cn (as in compare.py),
10 kHz, the per-run metrics. Each point is the best of ``--reps`` runs
(wall clock); the scalar path is timed up to ``--scalar-max`` runs (it
scales linearly beyond). Memory: what each path holds while it runs,
from the sizes of its buffers. Run with the package installed (``bash
scripts/python-test.sh`` builds it into ``.venv``)::

    .venv/bin/python benches/scaling.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# compare.py's spread: dA, dB, dC within 20 % of An, Bn, Cn
AN, BN, CN = 118.16329728882623, 783.5762419683435, 644.0996708979784
BOUNDS = dict(da_max=0.2 * AN, db_max=0.2 * BN, dc_max=0.2 * CN)


def cpu_model() -> str:
    """The processor's model name (Linux), or the platform's description."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    import platform

    return platform.processor() or platform.machine()


def timed(n: int, duration: float, threads: int, engine: str, reps: int) -> float:
    import smc

    ctrl, scen = smc.Prrl2Smc(), smc.Scenario(duration=duration)
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        smc.montecarlo(ctrl, scen, n, seed=1, n_threads=threads, engine=engine, **BOUNDS)
        best = min(best, time.perf_counter() - t0)
    return best


# Memory: what each path holds while it runs, from the sizes of its
# buffers (a peak resident set measured around a call moved by less than
# the allocator's and numpy's own noise in a first version of this script).
ROW_BYTES = 12 * 8 + 5 * 8 + 2  # metrics, run/seed/dA/dB/dC, ok/diverged
BATCH_LANE_BYTES = 42 * 8  # the group's state per lane (39 f64 fields, 3 masks)
SCALAR_SAMPLE_BYTES = (17 + 2) * 8 + 1  # a Run's f64 buffers, states, status


def memory(samples: int, threads: int) -> dict[str, str]:
    """Bytes per run held by each path for `samples` samples per run."""
    return {
        "batched": f"{ROW_BYTES} B per run (results) + {BATCH_LANE_BYTES} B per run in flight "
                   f"(64 x {threads} in flight), whatever the run length",
        "scalar": f"{ROW_BYTES} B per run (results) + {SCALAR_SAMPLE_BYTES * samples / 1024:.0f} KiB "
                  f"of recorded signals per worker thread ({threads}), {SCALAR_SAMPLE_BYTES} B per "
                  "sample",
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer points and repetitions")
    ap.add_argument("--reps", type=int, default=None)
    ap.add_argument("--scalar-max", type=int, default=10_000)
    ap.add_argument("--out", default=str(ROOT / "docs" / "scaling"))
    args = ap.parse_args()
    reps = args.reps or (1 if args.quick else 3)
    counts = [100, 1_000, 10_000] + ([] if args.quick else [100_000])
    lengths = [0.05, 0.1, 0.25, 0.5, 1.0] + ([] if args.quick else [2.0])
    n_len = 1_000
    cores = os.cpu_count() or 1
    threads = sorted({1, min(2, cores)})
    res: dict[str, dict[str, list[list[float]]]] = {"runs": {}, "length": {}}
    for engine in ("batched", "scalar"):
        for t in threads:
            key = f"{engine}, {t} thread{'s' if t > 1 else ''}"
            res["runs"][key] = [
                [n, timed(n, 0.5, t, engine, reps)]
                for n in counts if engine == "batched" or n <= args.scalar_max
            ]
            res["length"][key] = [[d, timed(n_len, d, t, engine, reps)] for d in lengths]
            print(key, res["runs"][key], res["length"][key], flush=True)
    mem = memory(5000, threads[-1])
    load = os.getloadavg()[0]
    lines = [
        "# Monte Carlo scaling",
        "",
        "Written by `benches/scaling.py`: the designed PRRL 2-SMC on the nominal plant "
        "(dA, dB, dC drawn within 20 %), 10 kHz, the per-run metrics; best of "
        f"{reps} wall-clock run(s); load average {load:.2f} on {cores} CPU(s) "
        f"({cpu_model()}) at the end "
        "(a shared machine's figures are noisy).",
        "",
        "## Time against the number of runs (0.5 s each)",
        "",
        "| path | " + " | ".join(f"{n:,} runs" for n in counts) + " | ns per run-step (largest) |",
        "| --- | " + " | ".join("---" for _ in counts) + " | --- |",
    ]
    for key, pts in res["runs"].items():
        cells = {int(n): s for n, s in pts}
        big = max(cells)
        lines.append(
            f"| {key} | " + " | ".join(f"{cells[n]:.3f} s" if n in cells else "-" for n in counts)
            + f" | {cells[big] / (big * 5000) * 1e9:.1f} |"
        )
    lines += [
        "",
        f"## Time against the run length ({n_len:,} runs)",
        "",
        "| path | " + " | ".join(f"{d} s" for d in lengths) + " |",
        "| --- | " + " | ".join("---" for _ in lengths) + " |",
    ]
    for key, pts in res["length"].items():
        lines.append(f"| {key} | " + " | ".join(f"{s:.3f} s" for _, s in pts) + " |")
    lines += [
        "",
        f"## Memory (runs of 0.5 s, {threads[-1]} thread(s))",
        "",
        "| path | held while running |",
        "| --- | --- |",
    ] + [f"| {e} | {m} |" for e, m in mem.items()] + [""]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text("\n".join(lines))
    out.with_suffix(".json").write_text(json.dumps({"results": res, "memory": mem,
                                                    "load_average": load}, indent=2))
    print("\n".join(lines))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot", file=sys.stderr)
        return 0
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for key, pts in res["runs"].items():
        a.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=key)
    a.set_xlabel("runs (0.5 s each)")
    a.set_ylabel("wall time, s")
    a.set_title("time against the number of runs")
    a.grid(True, which="both", alpha=0.3)
    a.legend(fontsize=8)
    for key, pts in res["length"].items():
        b.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=key)
    b.set_xlabel("run length, s")
    b.set_ylabel("wall time, s")
    b.set_title(f"time against the run length ({n_len:,} runs)")
    b.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"smc.montecarlo, batched engine vs scalar path (load average {load:.1f})")
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=110)
    print(f"wrote {out.with_suffix('.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
