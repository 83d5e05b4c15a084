"""MCAP round trip: the Rust writer's file read back with the Python
`mcap` reader."""

from __future__ import annotations

import json
import pathlib

import numpy as np
from mcap.reader import make_reader

import smc


def test_mcap_round_trip(tmp_path: pathlib.Path) -> None:
    res = smc.simulate(
        smc.Eker2Smc(),
        smc.Scenario(duration=0.02, disturbances=[smc.StepDisturbance(at=0.01, amplitude=-100.0)]),
    )
    path = tmp_path / "run.mcap"
    written = res.to_mcap(path)
    assert pathlib.Path(written) == path and path.stat().st_size > 0
    by_topic: dict[str, list[dict[str, object]]] = {}
    times: dict[str, list[int]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == 5 * res.n_samples
        for schema, channel, message in reader.iter_messages():
            assert channel.message_encoding == "json"
            assert schema is not None and schema.encoding == "jsonschema"
            by_topic.setdefault(channel.topic, []).append(json.loads(message.data))
            times.setdefault(channel.topic, []).append(message.log_time)
    assert sorted(by_topic) == ["/controller", "/disturbance", "/measurement", "/plant", "/reference"]
    ctrl = by_topic["/controller"]
    np.testing.assert_array_equal([m["u"] for m in ctrl], res.u)
    np.testing.assert_array_equal([m["status"] for m in ctrl], res.status)
    np.testing.assert_array_equal([m["y"] for m in by_topic["/plant"]], res.y_true)
    np.testing.assert_array_equal([m["r"] for m in by_topic["/reference"]], res.r)
    np.testing.assert_array_equal([m["d"] for m in by_topic["/disturbance"]], res.d)
    np.testing.assert_array_equal([m["y"] for m in by_topic["/measurement"]], res.y_meas)
    states = by_topic["/plant"][-1]["states"]
    assert isinstance(states, dict) and list(states) == res.state_names
    np.testing.assert_array_equal(list(states.values()), res.states[-1])
    ns = np.round(res.t * 1e9).astype(np.int64)
    np.testing.assert_array_equal(times["/controller"], ns)


def test_mcap_into_a_missing_folder_is_an_os_error(tmp_path: pathlib.Path) -> None:
    res = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.001))
    try:
        res.to_mcap(tmp_path / "missing" / "run.mcap")
    except OSError as e:
        assert "path" in str(e)
    else:  # pragma: no cover
        raise AssertionError("expected OSError")


def test_mcap_says_which_controller_and_scenario_produced_it(tmp_path: pathlib.Path) -> None:
    ctrl = smc.Prrl2Smc(k=17.25, u_max=24.0)
    scen = smc.Scenario(duration=0.01, reference=smc.StepReference(0.0, 1500.0))
    res = smc.simulate(ctrl, scen)
    path = tmp_path / "meta.mcap"
    res.to_mcap(path)
    with open(path, "rb") as f:
        records = list(make_reader(f).iter_metadata())
    assert [m.name for m in records] == ["smc.run"]
    meta = records[0].metadata
    assert meta["library"].startswith("smc ")
    assert smc.Controller.from_json(meta["controller"]).to_json() == ctrl.to_json()
    assert smc.Scenario.from_json(meta["scenario"]).to_json() == scen.to_json()
    # the log reproduces its run
    again = smc.simulate(smc.Controller.from_json(meta["controller"]), smc.Scenario.from_json(meta["scenario"]))
    np.testing.assert_array_equal(again.u, res.u)
