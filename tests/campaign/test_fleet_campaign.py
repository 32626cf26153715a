"""Fleet campaigns (issue 12 items 5-6): a campaign whose base is a ``kind: fleet`` scenario runs
through the same command, store, executors, summary and report as a VISORS campaign.

* validation: every new key has a located error (file:line:column, a fix, exit 2), and the keys
  of the other kind of campaign are refused where they are written;
* each run's record is what its scenario file gives when run alone by the fleet loop;
* a real Dask cluster, the local pool and this process give the same records;
* outcome classes on runs whose outcome physics decides: two members that stop correcting break
  the formation without a response ([AFF] Section III.C); a clean run passes; a fault injected
  10 minutes before the end cannot be flagged (the monitor waits grace_s = 600 s without a
  maneuver, then persistence_s); a monitor threshold below the measurement noise flags healthy
  members.
"""
from __future__ import annotations

import hashlib
import json
import math
import re
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from visors_logic.campaign.model import CampaignError, load_campaign
from visors_logic.campaign.sampling import latent, run_scenario_dict, scenario, values
from visors_logic.cli import main

from .conftest import HERE, REPO, SMALL, comparable

FLEET_SMALL = HERE / "campaigns" / "fleet_small.yaml"
AFF = REPO / "scenarios" / "aff"
RUNS = 4


def _source_digest() -> str:
    """visors_logic's Python source as it is on disk now."""
    h = hashlib.sha256()
    for p in sorted((REPO / "visors_logic").rglob("*.py")):
        h.update(str(p.relative_to(REPO)).encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


# A Dask worker is a fresh process: it imports visors_logic from disk when the test runs, while
# this process (the serial records) and the local pool (forked from it) run what was imported at
# collection. The records are seeded and hold no wall time but wall_s (the same in fresh processes,
# in any run order, under any hash seed), so an edit of the source in between (a shared working
# tree) makes them differ with no bug in the code: the message says so when it happened.
_SOURCE_AT_IMPORT = _source_digest()


def _source_note() -> str:
    return ("" if _source_digest() == _SOURCE_AT_IMPORT else
            "visors_logic's source changed on disk during this session: the Dask workers ran the new code, "
            "the serial and pool records the code imported before")


def _records(out: Path) -> list[dict]:
    con = sqlite3.connect(out / "results.sqlite")
    try:
        return [json.loads(r) for (r,) in con.execute("SELECT record FROM runs ORDER BY idx")]
    finally:
        con.close()


def _edit(tmp_path: Path, source: Path, old: str, new: str) -> Path:
    text = source.read_text(encoding="utf-8")
    assert old in text, old
    target = tmp_path / "bad.yaml"
    target.write_text(text.replace(old, new).replace("../../../", str(REPO) + "/"), encoding="utf-8")
    return target


FLEET_BAD = [
    ("what: {choice: [no_correction, stuck_thrusters]}", "what: {choice: [no_correction, stuck_thruster]}",
     "unknown fleet fault kind 'stuck_thruster'"),
    ("at_s: {uniform: [300, 1800]}", "at_s: {uniform: [300, 1800]}\n      member: 7",
     "the fleet has members 0 to 4"),
    ("at_s: {uniform: [300, 1800]}", "at_s: {uniform: [300, 1800]}\n      member: {uniform: [0, 4]}",
     "must be a member's index"),
    ("at_s: {uniform: [300, 1800]}", "at_s: {uniform: [300, 9000]}", "outside the run"),
    ("at_s: {uniform: [300, 1800]}", "at_s: {uniform: [300, 1800]}\n      count: 5",
     "at least one member must stay healthy"),
    ("at_s: {uniform: [300, 1800]}", "at_s: {uniform: [300, 1800]}\n      count: {uniform: [1, 2]}",
     "whole number of faults"),
    ("response: {choice: [none, exclude]}", "response: {choice: [none, exclud]}", "unknown response 'exclud'"),
    ("response: {choice: [none, exclude]}", "response: {choice: [none, spec]}", "response: spec needs a spec"),
    ("range_sigma_m: {uniform: [0.01, 0.04]}", "range_sigma_m: {uniform: [0, 0.04]}", "it must be > 0"),
    ("window: {integer: [8, 12]}", "window: {uniform: [8, 12]}", "takes whole numbers"),
    ("range_sigma_m: {uniform: [0.01, 0.04]}", "range_sigma: {uniform: [0.01, 0.04]}", "unknown key 'range_sigma'"),
    ("  monitor:", "  navigation: {nav_sigma_m: 0.1}\n  monitor:", "vary.navigation is a VISORS campaign key"),
    ("  monitor:", "  link_outages: {at_s: 10, duration_s: 10}\n  monitor:", "vary.link_outages is a VISORS"),
    ("at_s: {uniform: [300, 1800]}", "at_s: {uniform: [300, 1800]}\n      spacecraft: active",
     "vary.faults[0].spacecraft is a VISORS fault key"),
    ("at_s: {uniform: [300, 1800]}", "at_s: {uniform: [300, 1800]}\n      duration_s: 60",
     "vary.faults[0].duration_s is a VISORS fault key"),
    ("probability: 0.7", "probability: 1.5", "maximum"),
]
VISORS_BAD = [  # fleet keys on a VISORS base
    ("  navigation:", "  response: {choice: [none, exclude]}\n  navigation:", "vary.response is a fleet campaign key"),
    ("  navigation:", "  monitor: {factor: 1.1}\n  navigation:", "vary.monitor is a fleet campaign key"),
    ("      probability: 0.8", "      probability: 0.8\n      member: 1", "vary.faults[0].member is a fleet fault key"),
    ("      probability: 0.8", "      probability: 0.8\n      count: 2", "vary.faults[0].count is a fleet fault key"),
]


@pytest.mark.parametrize("source,old,new,message",
                         [pytest.param(FLEET_SMALL, *c, id=f"fleet-{c[2]}") for c in FLEET_BAD]
                         + [pytest.param(SMALL, *c, id=f"visors-{c[2]}") for c in VISORS_BAD])
def test_bad_fleet_campaigns_are_located_errors(tmp_path, capsys, source, old, new, message):
    path = _edit(tmp_path, source, old, new)
    with pytest.raises(CampaignError) as exc:
        load_campaign(path)
    assert any(message in d.message for d in exc.value.diagnostics), exc.value.render()
    assert main(["campaign", str(path), "--check"]) == 2
    err = capsys.readouterr().err
    added = next(t for t in new.splitlines() if t not in old.splitlines()).strip()  # the line added or changed
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if added in text)
    assert re.search(rf"{re.escape(str(path))}:{line}:\d+: error: ", err), err
    assert "fix:" in err and "Traceback" not in err


def test_fleet_draws_land_where_the_campaign_says(tmp_path):
    """Brute force over latent vectors: distinct faulty members, always one healthy member,
    bounds, and the member pick uniform over the healthy members."""
    path = tmp_path / "two.yaml"
    path.write_text(f"kind: campaign\nname: two\nbase: {AFF / 'fault_one_no_correction.yaml'}\nruns: 1\nseed: 1\n"
                    "vary:\n  faults:\n    - {what: no_correction, at_s: {uniform: [100, 200]},"
                    " count: {integer: [0, 2]}, probability: 0.5}\n"
                    "    - {what: {choice: [no_correction, stuck_thrusters]}, member: 2, at_s: 50}\n"
                    "  noise_n: {uniform: [1.0e-7, 2.0e-7]}\n")
    c = load_campaign(path)
    rng = np.random.default_rng(3)
    first = {m: 0 for m in range(5)}
    for _ in range(3000):
        u = rng.random(c.dims)
        v = values(c, u)
        sc = scenario(c, u, 0)
        base = [f for f in sc["faults"] if f["at_s"] == 600]  # the base scenario's fault on member 2
        varied = [f for f in sc["faults"] if f["at_s"] != 600]
        members = [f["member"] for f in sc["faults"]]
        assert len(set(members)) == len(members) <= 4 and base == [{"member": 2, "at_s": 600, "what": "no_correction"}]
        count = int(v["faults[0].count"]) if v["faults[0].occurs"] else 0
        assert len(varied) == count + 1
        assert all(100 <= f["at_s"] <= 200 for f in varied[:count])
        assert varied[-1]["member"] != 2 and varied[-1]["at_s"] == 50  # member 2 taken: the next healthy one
        assert 1e-7 <= sc["noise_n"] <= 2e-7
        if count:
            first[varied[0]["member"]] += 1
    assert first[2] == 0
    picks = [first[m] for m in (0, 1, 3, 4)]
    total = sum(picks)
    assert all(abs(k - total / 4) < 4 * math.sqrt(total * 0.25 * 0.75) for k in picks), first
    assert [run_scenario_dict(c, i) for i in range(5)] == [run_scenario_dict(load_campaign(path), i) for i in range(5)]


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The first RUNS runs of fleet_small in this process, and the failing ones written out."""
    out = tmp_path_factory.mktemp("fleet") / "serial"
    code = main(["-q", "campaign", str(FLEET_SMALL), "--out", str(out), "--runs", str(RUNS), "--workers", "1"])
    assert code in (0, 1)
    return out, code


@pytest.mark.slow
def test_each_fleet_record_is_its_scenario_run_alone(serial):
    from visors_logic.fleet.scenario import evaluate, load
    from visors_logic.fleet.sim import run

    out, _ = serial
    records = _records(out)
    assert [r["index"] for r in records] == list(range(RUNS))
    campaign = load_campaign(FLEET_SMALL)
    assert main(["-q", "campaign", str(FLEET_SMALL), "--out", str(out), "--write-runs",
                 ",".join(map(str, range(RUNS)))]) == 0
    for rec in records:
        path = out / "runs" / f"{rec['index']}.yaml"
        sc = load(path)  # the replay file is a fleet scenario; its seed is the run's derived seed
        assert sc.config.seed == rec["seed"] == run_scenario_dict(campaign, rec["index"])["seed"]
        result = run(sc.config)
        s = result.summary()
        assert s["rms_formation_error_m"] == rec["rms_formation_error_m"]
        assert s["max_centre_spread_m"] == rec["max_centre_spread_m"]
        assert [round(x * 1e3, 4) for x in s["fuel_m_s"]] == rec["delta_v_by_member_mm_s"]
        assert sum(s["firings"]) == rec["firings"] and s["false_alarms"] == rec["false_alarms"]
        assert [(f["member"], f["at_s"], f["kind"]) for f in s["faults"]] == \
            [(f["member"], f["at_s"], f["kind"]) for f in rec["faults"]]
        alarms = [f["first_alarm_s"] for f in s["faults"]]
        assert [None if math.isnan(a) else a for a in alarms] == [f["first_alarm_s"] for f in rec["faults"]]
        assert [n for n, ok, _ in evaluate(sc, result) if not ok] == rec["failed_checks"]
        # and the command replays it alone (exit 0 or 1 by its expectations, never 2)
        assert main(["-q", "sim", str(path)]) == (0 if not rec["failed_checks"] else 1)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] == "fleet" and sum(summary["outcomes"].values()) == RUNS
    f = summary["fleet"]
    assert f["faults_injected"] == sum(len(r["faults"]) for r in records)
    assert f["detection_latency_s"]["count"] == sum(r["faults_detected"] for r in records)
    assert f["healthy_member_hours"] == pytest.approx(sum((5 - len(r["faults"])) * 1.5 for r in records))
    page = (out / "report.html").read_text()
    assert page.count('src="data:image/png;base64,') == 4 and "false alarms" in page and "http" not in page


@pytest.mark.slow
def test_dask_cluster_and_local_pool_give_the_serial_fleet_records(serial, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, code = serial
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        assert main(["-q", "campaign", str(FLEET_SMALL), "--out", str(tmp_path / "dask"), "--runs", str(RUNS),
                     "--scheduler", cluster.scheduler_address]) == code
        with distributed.Client(cluster.scheduler_address) as client:
            assert len(client.scheduler_info()["workers"]) == 2
    assert main(["-q", "campaign", str(FLEET_SMALL), "--out", str(tmp_path / "pool"), "--runs", str(RUNS),
                 "--workers", "2"]) == code
    dask, pool, alone = _records(tmp_path / "dask"), _records(tmp_path / "pool"), _records(out)
    assert comparable(dask) == comparable(pool) == comparable(alone), _source_note()
    s_dask, s_serial = (json.loads((d / "summary.json").read_text()) for d in (tmp_path / "dask", out))
    for key in ("outcomes", "fleet", "worst_runs", "failing_runs"):
        assert s_dask[key] == s_serial[key], _source_note()


def _campaign(tmp_path: Path, name: str, base: str, body: str) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"kind: campaign\nname: {name}\nbase: {AFF / base}\nruns: 1\nseed: 3\n{body}", encoding="utf-8")
    return path


def _one(tmp_path: Path, path: Path) -> tuple[int, dict]:
    out = tmp_path / path.stem
    code = main(["-q", "campaign", str(path), "--out", str(out), "--workers", "1"])
    (rec,) = _records(out)
    return code, rec


@pytest.mark.slow
def test_two_members_that_stop_correcting_break_the_formation(tmp_path):
    """[AFF] Section III.C: "If two or more spacecraft experience a similar fault, the formation
    will break." Both drift on their own biases, apart, for 12 h; without a response the healthy
    observers' centre cost passes its threshold. (With ``response: exclude`` they keep their own
    formation: tests/fleet/test_exclusion.py.)"""
    path = _campaign(tmp_path, "two", "fault_two_no_correction.yaml",
                     "set: {faults: []}\nexpect: {}\nvary:\n  faults:\n"
                     "    - {what: no_correction, at_s: 600, count: 2}\n"
                     "  response: none\n")
    code, rec = _one(tmp_path, path)
    assert len({f["member"] for f in rec["faults"]}) == 2
    assert rec["outcome"] == "formation_break" and rec["formation_break_s"] > 600 and code == 1
    summary = json.loads((tmp_path / "two" / "summary.json").read_text())
    assert summary["fleet"]["formation_breaks"]["count"] == 1
    assert summary["failing_runs"] == [0] and (tmp_path / "two" / "runs" / "0.yaml").is_file()


@pytest.mark.slow
def test_clean_missed_and_false_alarm_runs_are_classified(tmp_path):
    clean = _campaign(tmp_path, "clean", "fault_one_no_correction.yaml",
                      "set: {duration_s: 3600, faults: []}\nexpect: {no_false_alarms: true, formation_breaks: false}\n")
    code, rec = _one(tmp_path, clean)
    assert (code, rec["outcome"], rec["flags"], rec["faults"]) == (0, "passed", [], [])
    assert rec["healthy_member_hours"] == 5.0
    # a fault 10 min before the end: no maneuver for grace_s = 600 s (then persistence_s) is
    # the monitor's condition, so it cannot have been flagged
    late = _campaign(tmp_path, "late", "fault_one_no_correction.yaml",
                     "set: {duration_s: 1200, faults: []}\nexpect: {}\nvary:\n  faults:\n"
                     "    - {what: no_correction, at_s: 600}\n")
    code, rec = _one(tmp_path, late)
    assert (code, rec["outcome"], rec["faults_missed"]) == (1, "fault_missed", 1)
    assert rec["healthy_member_hours"] == pytest.approx(4 / 3)
    # a threshold at 1 % of the ellipsoid and no grace: healthy members' errors are above it
    # between their maneuvers, so the monitor flags healthy members (and the expectation fails too)
    jumpy = _campaign(tmp_path, "jumpy", "fault_one_no_correction.yaml",
                      "set: {duration_s: 1200, faults: []}\nexpect: {no_false_alarms: true}\nvary:\n"
                      "  monitor: {factor: 0.01, grace_s: 0, persistence_s: 0}\n")
    code, rec = _one(tmp_path, jumpy)
    assert (code, rec["outcome"]) == (1, "false_alarm")
    assert rec["false_alarms"] > 0 and rec["flags"] == ["false_alarm", "failed_expectation"]


def test_a_fleet_scenarios_spec_reaches_the_runs_and_their_replays(tmp_path):
    """A base with ``spec:`` (every member's spec Agent in the loop, fleet/logic.py): the runs get
    the spec (absolute in the task, relative in a replay file) and its response."""
    from visors_logic.fleet.scenario import load

    path = _campaign(tmp_path, "spec", "fault_two_no_correction_spec.yaml",
                     "set: {duration_s: 600, faults: []}\nexpect: {}\n")
    c = load_campaign(path)
    assert c.spec_dir == (REPO / "spec" / "aff5").resolve()
    assert run_scenario_dict(c, 0)["spec"] == str(c.spec_dir)
    code, rec = _one(tmp_path, path)
    assert (code, rec["outcome"], rec["response"], rec["fault_class"]) == (0, "passed", "spec", "none / spec")
    replay = tmp_path / "spec" / "replay"
    assert main(["-q", "campaign", str(path), "--out", str(replay), "--write-runs", "0"]) == 0
    import yaml
    spec = yaml.safe_load((replay / "runs" / "0.yaml").read_text())["spec"]
    assert not Path(spec).is_absolute() and (replay / "runs" / spec).resolve() == c.spec_dir  # relative to the file
    assert load(replay / "runs" / "0.yaml").config.spec is not None


def test_falsify_refuses_a_fleet_campaign(tmp_path, capsys):
    assert main(["falsify", str(FLEET_SMALL), "--budget", "2", "--out", str(tmp_path / "f")]) == 2
    assert "falsify searches VISORS campaigns" in capsys.readouterr().err


def test_latent_vector_is_the_campaign_seeds_child_for_fleets_too():
    c = load_campaign(FLEET_SMALL)
    child = np.random.SeedSequence(c.seed).spawn(3)[2]
    assert np.array_equal(latent(c, 2), np.random.Generator(np.random.PCG64(child)).random(c.dims))
    assert c.kind == "fleet" and c.spec_dir is None
