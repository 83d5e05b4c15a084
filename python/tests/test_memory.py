"""Repeated simulations reuse the memory of the signals they return.

The signals of `smc.simulate` are numpy arrays over buffers the extension
allocated, freed with the arrays. With the C library's allocator, buffers
of 128 KiB and more were mapped afresh for each call and returned to the
system when freed, so each call faulted its pages in again (124 minor
page faults per call for a 2 s run recording t, y and u, 359 at 5 s; 1.5x
the time per step of a 2 s run on the machine of BENCHMARKS.md,
"Mimalloc"). The extension's allocator keeps freed pages for reuse
(crates/smc-py/src/lib.rs). The count is read in a fresh interpreter, away
from whatever the other tests left running; it is a count, not a time.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

PROBE = textwrap.dedent(
    """
    import resource
    import smc

    c = smc.Prrl2Smc()
    for duration, record in [(5.0, ["y_true", "u", "u_applied"]), (2.0, None)]:
        sc = smc.Scenario(duration=duration)
        kw = {} if record is None else {"record": record}
        for _ in range(3):  # the first calls map the allocator's memory
            smc.simulate(c, sc, **kw)
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        for _ in range(20):
            r = smc.simulate(c, sc, **kw)
            del r
        f1 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        print(duration, (f1 - f0) / 20)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="minor page faults as Linux counts them")
def test_repeated_simulations_fault_no_new_pages() -> None:
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True).stdout
    per_call = {float(d): float(f) for d, f in (line.split() for line in out.splitlines())}
    # with the C library's allocator: 359 and 715 faults per call (a 5 s
    # run recording 3 x 50,001 samples, 1.2 MB; a 2 s run recording every
    # signal); with the extension's, 0.05-0.15
    assert set(per_call) == {5.0, 2.0}
    for duration, faults in per_call.items():
        assert faults < 10.0, f"{faults} minor page faults per simulate call ({duration} s run)"
