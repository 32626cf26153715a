"""A campaign's run is the run of its replay file alone: the record run_task returns (the
scenario built from the sampled mapping, no YAML written) equals the record of runs/<i>.yaml
(command.write_run) read by load_scenario, run by run_scenario and evaluated by results.evaluate
-- what ``visors-logic sim`` does with that file."""
from __future__ import annotations

import dataclasses
import re

import pytest

from visors_logic.campaign import outcome
from visors_logic.campaign.command import _jsonable, write_run
from visors_logic.campaign.executor import _spec, run_task
from visors_logic.campaign.model import load_campaign
from visors_logic.campaign.sampling import latent, scenario, values
from visors_logic.errors import SpecError
from visors_logic.sim import results as R
from visors_logic.sim.engine import DEFAULT_TIMERS_S, run_scenario
from visors_logic.sim.scenario import load_scenario, scenario_from_data

from .conftest import REPO, comparable

PAIR_DAY = REPO / "scenarios" / "campaigns" / "visors_pair_day.yaml"


def _task(campaign, i: int):
    u = latent(campaign, i)
    return (str(campaign.spec_dir), scenario(campaign, u, i), i,
            {k: _jsonable(v) for k, v in values(campaign, u).items()})


def _alone(campaign, directory, i: int, sc: dict, params: dict) -> dict:
    """The record of run i from its replay file, as visors-logic sim would run it."""
    spec = _spec(str(campaign.spec_dir))
    where = write_run(campaign, directory, i)
    result = run_scenario(load_scenario(where, spec), spec)
    buffer_s = None
    if spec.fault_response.auto_switch is not None:
        buffer_s = float((sc.get("timers") or {}).get("buffer_s", DEFAULT_TIMERS_S["buffer_s"]))
    return outcome.record(result, R.evaluate(result), i, sc, params, buffer_s)


def _fields(s) -> dict:
    return {f.name: getattr(s, f.name) for f in dataclasses.fields(s) if f.name not in ("file", "raw")}


@pytest.mark.parametrize("which, indices", [("small", range(8)), ("pair_day", (0, 1))])
def test_a_runs_record_is_its_replay_file_run_alone(which, indices, small, tmp_path):
    campaign = small if which == "small" else load_campaign(PAIR_DAY)
    for i in indices:
        task = _task(campaign, i)
        got = run_task(task)
        assert got["outcome"] != "crashed", got
        want = _alone(campaign, tmp_path, i, task[1], task[3])
        assert comparable([got]) == comparable([want])


def test_the_scenario_from_the_mapping_is_the_scenario_from_the_file(small, tmp_path):
    """Field by field, the one built from memory is the one read back from the written file."""
    spec = _spec(str(small.spec_dir))
    for i in range(small.runs):
        sc = scenario(small, latent(small, i), i)
        body = {k: v for k, v in sc.items() if k != "spec"}
        from_file = load_scenario(write_run(small, tmp_path, i), spec)
        from_data = scenario_from_data(body, spec, f"{sc['name']}.yaml")
        # the task's mapping has no spec: (the worker has the spec already), the file has its path
        assert from_data.spec is None and from_file.spec is not None
        assert {**_fields(from_data), "spec": from_file.spec} == _fields(from_file)
        assert dict(from_data.raw) == {k: v for k, v in from_file.raw.items() if k != "spec"}


@pytest.mark.parametrize("change, message", [
    (lambda sc: sc.update(bogus=1), "unknown key 'bogus'"),
    (lambda sc: sc["faults"].append({"what": "prop_hw", "spacecraft": "dsc", "at_s": 1e9}),
     "after the end of the run"),
    (lambda sc: sc["faults"].append({"what": "prop_hw", "spacecraft": "dsc", "at_s": float("nan")}),
     "not a finite number"),
])
def test_a_bad_mapping_is_refused_as_the_file_would_be(small, change, message):
    spec = _spec(str(small.spec_dir))
    task = _task(small, 0)
    change(task[1])
    body = {k: v for k, v in task[1].items() if k != "spec"}
    with pytest.raises(SpecError, match=message):
        scenario_from_data(body, spec, "run0.yaml")
    rec = run_task(task)  # a crash record with the error located in the written file, as before
    assert rec["outcome"] == "crashed" and message in rec["error"]
    where = re.search(r"small_run0\.yaml:(\d+):(\d+): error", rec["error"])
    assert where is not None and int(where.group(1)) > 1, rec["error"]
