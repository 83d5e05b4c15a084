"""The paper's claims, computed from the runs (``evaluate_claims``), and
the observer study with the targets it is held to (``observer_study``)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from smc import _native
from smc.results import SimulationResult
from smc.paper.metrics import PLANTS, PaperRun, _window

#: The PID overshoot the paper reports (%).
PAPER_PID_OVERSHOOT = 57.8
#: The speed variation the paper reports for the 2-SMC at 1500 rpm (rpm).
PAPER_RIPPLE_RPM = 7.0


def _lt(a: float, b: float) -> bool:
    return bool(math.isfinite(a) and math.isfinite(b) and a < b)


# -- outputs -----------------------------------------------------------------


@dataclass
class Claim:
    """One claim of the paper checked on one plant."""

    id: str
    text: str
    plant: str
    evidence: str
    holds: bool

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "text": self.text,
            "plant": self.plant,
            "evidence": self.evidence,
            "holds": self.holds,
        }


def _find(runs: Sequence[PaperRun], case: str, plant: str, controller: str) -> PaperRun | None:
    for r in runs:
        if (r.case, r.plant, r.controller) == (case, plant, controller):
            return r
    return None


def evaluate_claims(runs: Sequence[PaperRun]) -> list[Claim]:
    """Each claim of the paper, computed from the runs, per plant."""
    claims: list[Claim] = []
    for plant in PLANTS:
        prrl = _find(runs, "step", plant, "prrl")
        eker = _find(runs, "step", plant, "eker")
        smc = _find(runs, "step", plant, "smc")
        pid = _find(runs, "step", plant, "pid_zn")
        if prrl is None or eker is None or smc is None or pid is None:
            continue
        p, e = prrl.metrics, eker.metrics
        claims.append(
            Claim(
                "prrl_settles_faster",
                "PRRL 2-SMC settles faster than the 2-SMC (0 -> 1000 rpm step)",
                plant,
                f"settling {p['settling_time_ms']:.1f} ms vs {e['settling_time_ms']:.1f} ms",
                _lt(p["settling_time_ms"], e["settling_time_ms"]),
            )
        )
        claims.append(
            Claim(
                "prrl_chatters_less",
                "PRRL 2-SMC chatters less than the 2-SMC (total variation of u, step)",
                plant,
                f"TV(u) {p['total_variation_v']:.1f} V vs {e['total_variation_v']:.1f} V",
                _lt(p["total_variation_v"], e["total_variation_v"]),
            )
        )
        implicit = _find(runs, "step", plant, "prrl_implicit")
        for cid, which, run in (
            ("prrl_chatters_less_steady", "PRRL 2-SMC", prrl),
            ("prrl_implicit_chatters_less_steady", "PRRL 2-SMC, implicit discretisation,", implicit),
        ):
            if run is None:
                continue
            m = run.metrics
            for suffix, key, what, short in (
                ("std", "std_u_v", "std(u)", "std(u)"),
                (
                    "rms50",
                    "rms_above_cutoff_v",
                    "RMS of u above 50 Hz, linear trend removed",
                    "RMS above 50 Hz",
                ),
            ):
                claims.append(
                    Claim(
                        f"{cid}_{suffix}",
                        f"{which} chatters less than the 2-SMC in steady state "
                        f"({what}, last 40 % of the step)",
                        plant,
                        f"{short} {m[key]:.3g} V vs {e[key]:.3g} V",
                        _lt(m[key], e[key]),
                    )
                )
        for name, other in (("first-order SMC", smc), ("PID", pid)):
            for ctl, run in (("2-SMC", eker), ("PRRL 2-SMC", prrl)):
                cid = f"{'prrl' if run is prrl else 'eker'}_overshoot_below_{other.controller}"
                claims.append(
                    Claim(
                        cid,
                        f"{ctl} overshoots less than the {name} (step)",
                        plant,
                        f"overshoot {run.metrics['overshoot_pct']:.2f} % vs "
                        f"{other.metrics['overshoot_pct']:.2f} %",
                        _lt(run.metrics["overshoot_pct"], other.metrics["overshoot_pct"]),
                    )
                )
        sq = _find(runs, "square", plant, "eker")
        if sq is not None:
            ripple = sq.metrics["ripple_rpm"]
            claims.append(
                Claim(
                    "eker_ripple_7rpm",
                    "2-SMC speed variations about +-7 rpm at 1500 rpm (square wave); "
                    "holds if ours are at most +-7 rpm",
                    plant,
                    f"+-{ripple:.2f} rpm (true speed, settled half-periods)",
                    bool(math.isfinite(ripple) and ripple <= PAPER_RIPPLE_RPM),
                )
            )
    for plant in (*PLANTS, "fopdt", "fopdt_unlimited"):
        pid = _find(runs, "step", plant, "pid_zn")
        if pid is None:
            continue
        os_ = pid.metrics["overshoot_pct"]
        claims.append(
            Claim(
                "pid_overshoot_57.8",
                "ZN-tuned PID overshoots by 57.8 %; holds if ours is within +-10 points",
                plant,
                f"overshoot {os_:.1f} %",
                bool(math.isfinite(os_) and abs(os_ - PAPER_PID_OVERSHOOT) <= 10.0),
            )
        )
    return claims


#: The encoders of the observer study: (counts per revolution, sample
#: period s), both read through a 16-bit counter: the paper's 16-bit
#: encoder at 10 kHz, and a 2048-line quadrature encoder at 5 kHz.
OBSERVER_STUDY_ENCODERS: tuple[tuple[int, float], ...] = ((65536, 1e-4), (8192, 2e-4))

#: The targets the model-based observer is held to on the drive (the PRRL
#: 2-SMC, 0 -> 1000 rpm): per encoder, the bounds on std(u) (V) and on the
#: steady error of the true speed (rpm).
OBSERVER_TARGETS: dict[int, tuple[float, float]] = {65536: (0.01, 0.5), 8192: (0.05, 1.0)}


@dataclass
class ObserverRow:
    """One run of the observer study."""

    cpr: int
    dt: float
    controller: str
    front: str
    metrics: dict[str, float]


def observer_study(duration: float = 0.5) -> list[ObserverRow]:
    """The drive through an encoder, 0 -> 1000 rpm, with the PRRL 2-SMC and
    the 2-SMC fed three ways: the count difference per period with the
    default filtered difference for ``y'`` (the baseline), the tracking
    observer, the model-based observer, and the model-based observer with
    its disturbance estimate fed forward, each with its tuning rule (no
    hand tuning), for each encoder of ``OBSERVER_STUDY_ENCODERS``."""
    rows: list[ObserverRow] = []
    for cpr, dt in OBSERVER_STUDY_ENCODERS:
        sc = _native.Scenario(
            plant=_native.DrivePlant(),
            sensor=_native.Sensor(encoder_cpr=cpr, counter_bits=16),
            dt=dt,
            substeps=10,
            duration=duration,
            measure_y_dot=False,
        )
        for cid, make in (("prrl", _native.Prrl2Smc), ("eker", _native.Eker2Smc)):
            fronts: list[tuple[str, _native.EncoderObserver | None]] = [
                ("count difference", None),
                ("tracking observer", _native.TrackingObserver(cpr, counter_bits=16, dt=dt)),
                ("model observer", _native.ModelObserver(cpr, counter_bits=16, dt=dt)),
                (
                    "model observer, D fed forward",
                    _native.ModelObserver(cpr, counter_bits=16, dt=dt, feed_forward=True),
                ),
            ]
            for front, obs in fronts:
                ctl: _native.Controller = make(dt=dt, estimator=_native.FilteredDifference(1e-3, dt))
                if obs is not None:
                    ctl = ctl.with_observer(obs)
                res = SimulationResult(_native.simulate(ctl, sc))
                m = res.metrics()
                tail = _window(res, 0.6 * duration, duration)
                m["steady_error_rpm"] = float(np.mean((res.r - res.y_true)[tail]))
                rows.append(ObserverRow(cpr, dt, cid, front, m))
    return rows
