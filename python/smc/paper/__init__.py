"""The paper's comparison, end to end: ``python -m smc paper --out DIR``.

Runs every scenario of the paper (Section 5.2) on both plants with every
controller of the comparison, then writes into ``DIR``:

- ``metrics.csv`` and ``metrics.md``: one row per (scenario, plant,
  controller) with rise and settling time, overshoot, steady-state error,
  peak deviation and recovery under load, IAE, ITAE, total variation of u
  (chattering), control energy and reaching time;
- ``claims.md`` and ``claims.json``: each claim of the paper with our number
  and whether it holds, on which plant;
- ``RESULTS.md``: both tables with the set-up, as a document;
- ``observers.md``, ``discretisation.md`` and ``faults.md``: the
  encoder-observer study on the drive, the PRRL 2-SMC's reaching law
  explicit against implicit at 10 kHz and 1 kHz on the nominal plant, and
  the encoder faults on the supervised drive;
- ``figures/*.png``: the paper's figures (tracking, control effort,
  response to the speed change, control signal, phase plane, sliding
  surface, for the 2-SMC and the PRRL 2-SMC) and the combined comparisons
  of Figs. 15-17, plus every controller on the step, the load and the
  uncertain plant, and the steady-state command of the explicit and the
  implicit law (``u_steady_explicit_vs_implicit.png``);
- ``mcap/*.mcap``: the log of every run (readable by the ``mcap`` reader
  and Foxglove).

The scenarios, plants and controllers are defined once, in Rust
(``motor_plant::paper``); this package runs them, measures and reports:
``metrics`` (the runs and their metrics), ``claims`` (the paper's claims
and the observer study), ``discretisation`` (the discretisation study),
``faults`` (the encoder-fault study),
``report`` (tables, documents, the command line) and ``figures``.
"""

from __future__ import annotations

from smc.paper.claims import (
    OBSERVER_STUDY_ENCODERS,
    OBSERVER_TARGETS,
    Claim,
    ObserverRow,
    evaluate_claims,
    observer_study,
)
from smc.paper.discretisation import (
    DISCRETISATION_STUDY_CONTROLLERS,
    DISCRETISATION_STUDY_DT,
    DiscretisationRow,
    discretisation_study,
)
from smc.paper.faults import FAULTS, FaultRow, fault_study
from smc.paper.metrics import METRIC_COLUMNS, PLANTS, PaperRun, law_label, load_controllers, run_all
from smc.paper.report import main, write_outputs

__all__ = [
    "DISCRETISATION_STUDY_CONTROLLERS",
    "DISCRETISATION_STUDY_DT",
    "FAULTS",
    "METRIC_COLUMNS",
    "OBSERVER_STUDY_ENCODERS",
    "OBSERVER_TARGETS",
    "PLANTS",
    "Claim",
    "DiscretisationRow",
    "FaultRow",
    "ObserverRow",
    "PaperRun",
    "discretisation_study",
    "evaluate_claims",
    "fault_study",
    "law_label",
    "load_controllers",
    "main",
    "observer_study",
    "run_all",
    "write_outputs",
]
