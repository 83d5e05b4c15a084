#!/usr/bin/env python3
"""Plot of the benchmark results: criterion's estimates (controller steps
against the PRRL floor) and the comparison script's output (time per
simulated step of each simulator). Writes ``docs/benchmarks.png``.

Run after ``cargo bench`` and ``benches/compare.py``, with the Python of
``benches/.venv`` (it has matplotlib):
``benches/.venv/bin/python benches/plot.py``. The criterion directory is
``$CARGO_TARGET_DIR/criterion`` or ``target/criterion``; ``--criterion`` and
``--compare`` override the inputs.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def median(crit: Path, group: str, bench: str) -> float | None:
    f = crit / group / bench / "new" / "estimates.json"
    if not f.exists():
        return None
    return json.loads(f.read_text())["median"]["point_estimate"]


def main() -> None:
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--criterion", default=str(target / "criterion"))
    ap.add_argument("--compare", default=str(ROOT / "target" / "compare.json"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.png"))
    args = ap.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    crit = Path(args.criterion)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 4.8))

    names = ["prrl", "eker_tanh", "eker_sign", "smc", "super_twisting", "pid"]
    width = 0.38
    for i, prec in enumerate(["f32", "f64"]):
        vals = [median(crit, f"step_{prec}", n) or 0.0 for n in names]
        xs = [j + (i - 0.5) * width for j in range(len(names))]
        ax1.bar(xs, vals, width, label=f"step, {prec}")
        f = median(crit, f"floor_{prec}", "pow_tanh")
        if f is not None:
            ax1.axhline(f, color=f"C{i}", linestyle="--", linewidth=1,
                        label=f"power (sqrt at 1/2) + tanh floor, {prec}")
    ax1.set_xticks(range(len(names)), names, rotation=20)
    ax1.set_ylabel("ns per step (criterion median)")
    ax1.set_title("Controller step against the PRRL floor")
    ax1.legend(fontsize=7)

    cmp_path = Path(args.compare)
    if cmp_path.exists():
        data = json.loads(cmp_path.read_text())
        per = data["ns_per_step"]
        labels = list(per)
        ax2.barh(labels, [per[k] for k in labels], color=["C2", "C0", "C1", "C3"])
        ax2.set_xscale("log")
        ax2.set_xlabel("ns per simulated step (log scale)")
        ax2.set_title("Same closed loop, 0.5 s at 10 kHz")
        for j, k in enumerate(labels):
            ax2.text(per[k], j, f" {per[k]:,.0f}", va="center", fontsize=8)
        ax2.invert_yaxis()
    else:
        ax2.text(0.5, 0.5, "run benches/compare.py first", ha="center")
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
