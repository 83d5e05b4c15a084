"""Live re-tuning from Python: the encoder observer's bandwidth
(`Controller.set_observer_bandwidth`), on a controller stepped on raw
counts as firmware steps it."""

from __future__ import annotations

import json

import pytest

import smc

CPR, BITS = 65536, 16
STARTED = 16


def _counts(n: int) -> list[int]:
    """A shaft accelerating to 1000 rpm (about 109 counts per sample)."""
    out, count = [], 0
    for k in range(n):
        count = (count + min(k // 10, 109)) % (1 << BITS)
        out.append(count)
    return out


def test_observer_bandwidth_retunes_without_a_restart() -> None:
    c = smc.Prrl2Smc().with_observer(smc.ModelObserver(CPR, counter_bits=BITS))
    counts = _counts(3000)
    for n in counts[:1500]:
        out = c.step_count(1000.0, n)
        c.applied(out.u)
    c.set_observer_bandwidth(500.0)
    assert c.observer is not None and c.observer["bandwidth"] == 500.0
    assert json.loads(c.to_json())["observer"]["bandwidth"] == 500.0
    first = c.step_count(1000.0, counts[1500])
    assert not first.status & STARTED, "the loop does not restart"
    # no bump: the command moves by what a sample changes
    assert abs(first.u - out.u) < 0.5
    c.applied(first.u)
    for n in counts[1501:]:
        last = c.step_count(1000.0, n)
        c.applied(last.u)
        assert not last.status & STARTED


def test_bad_bandwidth_and_no_observer_are_refused() -> None:
    c = smc.Prrl2Smc().with_observer(smc.TrackingObserver(CPR, counter_bits=BITS))
    before = c.to_json()
    with pytest.raises(ValueError, match="bandwidth"):
        c.set_observer_bandwidth(-3.0)
    with pytest.raises(ValueError, match="bandwidth"):
        c.set_observer_bandwidth(float("nan"))
    assert c.to_json() == before
    with pytest.raises(ValueError, match="observer"):
        smc.Prrl2Smc().set_observer_bandwidth(300.0)
