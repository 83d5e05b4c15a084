"""The main job, ``python -m smc paper``: its scenarios run, its outputs are
written and read back, and the claims we report as holding in
docs/claims.json still hold (so a change that breaks one fails here)."""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np
import pytest
from mcap.reader import make_reader

from smc import paper
from smc.__main__ import main as cli_main

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def full_runs() -> list[paper.PaperRun]:
    return paper.run_all(1.0, progress=False)


def test_every_case_and_controller_runs(full_runs: list[paper.PaperRun]) -> None:
    cases = {(r.case, r.plant) for r in full_runs}
    assert {c for c, _ in cases} == {"step", "square", "load", "uncertain"}
    assert {p for _, p in cases} == {
        "nominal", "drive", "drive_observer", "fopdt", "fopdt_unlimited"
    }
    controllers = {r.controller for r in full_runs}
    assert controllers == {
        "pid_zn", "smc", "eker", "prrl", "super_twisting", "prrl_printed",
        "prrl_implicit", "smc_implicit", "super_twisting_implicit",
    }
    for r in full_runs:
        assert r.result.diverged_at is None, (r.case, r.plant, r.controller)
        assert set(r.metrics) == set(paper.METRIC_COLUMNS)
        for name in ("iae", "total_variation_v", "control_energy"):
            assert math.isfinite(r.metrics[name]), (r.case, r.plant, r.controller, name)


def test_claims_reported_as_holding_still_hold(full_runs: list[paper.PaperRun]) -> None:
    recorded = json.loads((ROOT / "docs" / "claims.json").read_text())
    computed = {(c.id, c.plant): c for c in paper.evaluate_claims(full_runs)}
    assert len(recorded) == len(computed)
    for rec in recorded:
        key = (rec["id"], rec["plant"])
        assert key in computed, f"claim {key} is no longer evaluated"
        if rec["holds"]:
            assert computed[key].holds, f"claim {key} reported as holding no longer holds: {computed[key].evidence}"


def test_results_document_matches_the_claims(full_runs: list[paper.PaperRun]) -> None:
    doc = (ROOT / "docs" / "RESULTS.md").read_text()
    for c in paper.evaluate_claims(full_runs):
        assert c.text in doc


def test_discretisation_study() -> None:
    """The implicit PRRL 2-SMC has no limit cycle at 10 kHz nor at 1 kHz
    (std(u) <= 1e-5 V where the explicit law's is millivolts) and settles
    within 1 % of the explicit law's time."""
    rows = {(r.dt, r.controller): r.metrics for r in paper.discretisation_study()}
    for dt in paper.DISCRETISATION_STUDY_DT:
        explicit, implicit = rows[dt, "prrl"], rows[dt, "prrl_implicit"]
        assert implicit["std_u"] <= 1e-5 < 1e-3 < explicit["std_u"]
        assert abs(implicit["settling_time"] / explicit["settling_time"] - 1.0) <= 0.01


def test_metric_of_a_known_run(full_runs: list[paper.PaperRun]) -> None:
    # the PRRL step on the nominal plant: the design's headline numbers
    prrl = next(r for r in full_runs if (r.case, r.plant, r.controller) == ("step", "nominal", "prrl"))
    assert prrl.metrics["overshoot_pct"] < 1.0
    assert 30.0 < prrl.metrics["settling_time_ms"] < 80.0


def test_command_writes_figures_tables_and_mcap(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "paper"
    assert cli_main(["paper", "--out", str(out), "--horizon", "0.2", "--no-progress"]) == 0
    for name in ("metrics.md", "metrics.csv", "claims.md", "claims.json", "RESULTS.md"):
        assert (out / name).stat().st_size > 0, name
    figures = sorted((out / "figures").glob("*.png"))
    expected = {
        f"{kind}_{plant}.png"
        for plant in ("nominal", "drive", "drive_observer")
        for kind in (
            "tracking",
            "control_effort",
            "speed_change",
            "control_signal",
            "phase_plane",
            "sliding_surface",
            "fig15_speed",
            "fig16_control_signal",
            "fig17_phase_trajectory",
        )
    }
    expected.add("u_prrl_drive_baseline_vs_observer.png")
    expected.add("u_steady_explicit_vs_implicit.png")
    assert expected <= {f.name for f in figures}
    for f in figures:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 5000, f.name
    logs = sorted((out / "mcap").glob("*.mcap"))
    assert len(logs) == 110  # 3 plants x 4 scenarios x 9 controllers + 2 PID on the FOPDT
    for path in logs:
        with path.open("rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            assert summary is not None and summary.statistics is not None
            n = summary.statistics.message_count
            topics = {ch.topic for ch in summary.channels.values()}
            assert n > 0 and "/controller" in topics
            assert sum(1 for _ in reader.iter_messages(topics=["/controller"])) == n // 5


def test_transient_metrics_are_never_negative(full_runs: list[paper.PaperRun]) -> None:
    # times and overshoots are measured from the start of their window
    for r in full_runs:
        for name in ("rise_time_ms", "settling_time_ms", "overshoot_pct", "reaching_time_ms"):
            v = r.metrics[name]
            assert math.isnan(v) or v >= 0.0, (r.case, r.plant, r.controller, name, v)


def test_square_wave_settling_is_measured_from_the_set_point_change(
    full_runs: list[paper.PaperRun],
) -> None:
    # the first edge is at 0.4 s (1500 -> 1600 rpm); the PRRL 2-SMC on the
    # nominal plant settles within the half-period, in tens of ms
    r = next(r for r in full_runs if (r.case, r.plant, r.controller) == ("square", "nominal", "prrl"))
    assert 5.0 < r.metrics["settling_time_ms"] < 200.0, r.metrics["settling_time_ms"]


def test_observer_study_meets_its_targets() -> None:
    rows = paper.observer_study()
    assert len(rows) == 2 * 2 * 4
    for r in rows:
        if r.controller == "prrl" and r.front == "model observer":
            std_max, err_max = paper.OBSERVER_TARGETS[r.cpr]
            assert r.metrics["std_u"] <= std_max, (r.cpr, r.metrics)
            assert abs(r.metrics["steady_error_rpm"]) <= err_max, (r.cpr, r.metrics)
        if r.cpr == 65536 and r.controller == "prrl" and r.front == "model observer":
            assert r.metrics["chattering_index"] <= 100.0
            assert r.metrics["settling_time"] <= 0.055
            assert r.metrics["overshoot"] <= 1.0
    # the observer is what removes the chattering
    by = {(r.cpr, r.controller, r.front): r.metrics for r in rows}
    for cpr, _ in paper.OBSERVER_STUDY_ENCODERS:
        base = by[(cpr, "prrl", "count difference")]["std_u"]
        assert by[(cpr, "prrl", "model observer")]["std_u"] < base / 20.0


def test_cli_rejects_bad_arguments(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["nonsense"]) == 2
    with pytest.raises(SystemExit):
        cli_main(["paper", "--horizon", "-1"])
    with pytest.raises(ValueError, match="horizon"):
        paper.run_all(float("nan"))


def test_extra_controllers_run_every_case_labelled_by_their_law(tmp_path: pathlib.Path) -> None:
    """A researcher's controllers join the comparison: from Python
    (`run_all(extra=...)`) and from a JSON file (`--controllers`); each
    runs every case on every plant, is labelled by its law, and equals its
    own `simulate` on the same scenario."""
    import smc

    double = smc.Reaching2Smc(reaching=smc.DoublePower(2.0, 1.5, 3.0, 0.5))
    power = smc.Reaching2Smc(reaching=smc.PowerRate(20.0, 0.6), switching=smc.Sign())
    runs = paper.run_all(0.2, progress=False, pid_on_fopdt=False,
                         extra={"double": double, "power": (power, "my power law")})
    by = {(r.case, r.plant, r.controller): r for r in runs}
    cases = {(r.case, r.plant) for r in runs}
    assert len(cases) == 12
    for case, plant in cases:
        assert (case, plant, "double") in by and (case, plant, "power") in by
    label = by[("step", "nominal", "double")].label
    assert label == "reaching-law 2-SMC: DoublePower(k1=2, alpha1=1.5, k2=3, alpha2=0.5), Tanh(omega=1.5)"
    assert by[("step", "nominal", "power")].label == "my power law"
    # two reaching-law 2-SMCs with different laws: two labels
    assert paper.law_label(double) != paper.law_label(power)
    assert paper.law_label(smc.Prrl2Smc()) == "PRRL 2-SMC"
    # the run is the controller's own simulation of the case
    case = next(c for c in smc._native.paper_cases(0.2) if c["id"] == "step" and c["plant"] == "nominal")
    own = smc.simulate(double, smc.Scenario.from_json(case["scenario"]))
    assert np.array_equal(own.u, by[("step", "nominal", "double")].result.u)
    with pytest.raises(ValueError, match="already"):
        paper.run_all(0.2, progress=False, extra={"prrl": double})
    with pytest.raises(TypeError, match="extra"):
        paper.run_all(0.2, progress=False, extra={"x": lambda s: s})
    # the same from a file, on the command line
    spec = json.loads(double.to_json())
    spec["label"] = "double power, from a file"
    path = tmp_path / "mine.json"
    path.write_text(json.dumps({"double": spec, "power": json.loads(power.to_json())}))
    out = tmp_path / "paper"
    assert cli_main(["paper", "--out", str(out), "--horizon", "0.2", "--no-progress", "--no-figures",
                     "--no-mcap", "--controllers", str(path)]) == 0
    text = (out / "metrics.md").read_text()
    assert "double power, from a file" in text
    assert "reaching-law 2-SMC: PowerRate(k=20, alpha=0.6), Sign" in text
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"x": {"controller": {"kind": "nonsense"}}}))
    with pytest.raises(SystemExit):
        cli_main(["paper", "--out", str(out), "--controllers", str(bad)])
