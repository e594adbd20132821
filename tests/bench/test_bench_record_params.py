"""Every bench record carries the planner's resolved parameters and wolfnav's version."""

from __future__ import annotations

import json

import pytest

from wolfnav import __version__
from wolfnav.bench import run_sweep
from wolfnav.bench.config import make_tasks
from wolfnav.bench.tasks import config_record
from wolfnav.planners import available, make
from wolfnav.sim import planner_spec


@pytest.mark.parametrize("name", available())
def test_the_configuration_record_of_every_planner_round_trips_with_its_parameters(name, tiny):
    (task,) = make_tasks([tiny], [name], [0], {}, None)
    record = config_record(task)
    assert json.loads(json.dumps(record, allow_nan=False)) == record
    assert record["wolfnav_version"] == __version__
    assert record["params"] == {}
    assert record["planner_params"] == make(name).params(planner_spec(tiny))
    assert all(v is not None for v in record["planner_params"].values())


def test_a_sweep_records_overrides_resolved_and_a_bad_one_as_none(tmp_path, tiny):
    records = run_sweep(
        tiny,
        "mgwo,dstar-lite",
        1,
        out=tmp_path,
        max_steps=5,
        params={"cell_size": 0.25},
        progress=False,
        figures=False,
    )
    for record in records:
        assert record["params"] == {"cell_size": 0.25}
        assert record["planner_params"]["cell_size"] == 0.25
        assert record["planner_params"]["safety_margin"] > 0  # derived, resolved
    written = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert [r["planner_params"] for r in written] == [r["planner_params"] for r in records]
    (task,) = make_tasks([tiny], ["mgwo"], [0], {"n_agents": 1}, None)
    assert config_record(task)["planner_params"] is None  # the episode records the error
