"""The formation-cost safe mode of [AFF] Section III.C in spec/aff5 (the fleet's spec logic).

Facts these tests hold the loop to, from the paper and the spec, not from the code:

* [AFF] Section III.C: "If two or more spacecraft experience a similar fault, the formation will
  break. In this case, such a fault is detectable by evaluating the center state cost in Eq. 13.
  If this cost gets large, the formation can be considered to have failed. Although the system
  is not able to detect which spacecraft have failed, once the cost rises above a certain
  threshold, the formation can be set to a safe mode": so every member (it does not know who
  failed, the failed ones included) goes to Safe, on its own cost, before the break.
* spec/aff5/monitors.yaml: formation_intact is lost when formation_cost_m2 (the member's
  Eq. 13 cost) stays above the threshold for the persistence; [FM] Fault Detection
  Implementation (spec/visors's DECISION): a condition first true at t0 is diagnosed at
  t0 + persistence on the 1 Hz samples. The FD reads the cost of the member's last AFF epoch.
* spec/aff5/fault_response.yaml: the L2 row for a lost formation_intact switches to Safe, a mode
  modes.yaml declares non-maneuvering.
* A healthy member keeps its error within its 1 m ellipse, so a clean fleet never trips.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from visors_logic.errors import Location, ScenarioError
from visors_logic.fleet import scenario as fs
from visors_logic.fleet.sim import FleetResult, run
from visors_logic.spec.load import load_spec

REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "scenarios" / "aff" / "fault_two_no_correction_spec.yaml"
SAFE_SCENARIO = REPO / "scenarios" / "aff" / "fault_two_no_correction_safe_mode.yaml"
AFF5, VISORS = REPO / "spec" / "aff5", REPO / "spec" / "visors"
STATUS = "formation_intact"


def _cost_monitor(spec):
    """(threshold m^2, persistence s) of the monitor on the formation_cost channel."""
    channel = spec.facts.channel["formation_cost"]
    (cond,) = [c for m in spec.monitors if m.status == STATUS for c in m.conditions]
    assert cond.channel == channel and cond.compare == ">"
    return float(cond.value), float(cond.persistence_s)


def _safe_entries(res: FleetResult, safe: str) -> list[float]:
    assert res.logic is not None
    return [min((s["t"] for s in m["states"] if s["mode"] == safe), default=math.nan)
            for m in res.logic["members"]]


def _expected_diagnosis(res: FleetResult, i: int, threshold: float, persistence: float, period: float) -> float:
    """When member i's FD diagnoses the lost formation from its recorded costs (module docstring)."""
    t_fd = np.arange(period, res.t[-1] + period / 2, period)
    k = np.searchsorted(res.t, t_fd + 1e-9, side="right") - 1  # the last AFF epoch at or before
    high = np.where(k >= 0, res.cost[np.maximum(k, 0), i], 0.0) > threshold
    start = math.nan
    for t, h in zip(t_fd, high):
        start = (t if math.isnan(start) else start) if h else math.nan
        if h and t - start >= persistence - 1e-9:
            return float(t)
    return math.nan


def _bare(x):
    """``x`` with every source location dropped (the files differ, the content must not)."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return (type(x).__name__, tuple((f.name, _bare(getattr(x, f.name))) for f in dataclasses.fields(x)
                                        if not isinstance(getattr(x, f.name), Location)))
    if isinstance(x, (list, tuple)):
        return tuple(_bare(v) for v in x)
    return x


@pytest.fixture(scope="module")
def spec():
    return load_spec(AFF5)


@pytest.mark.slow
def test_two_non_correcting_members_set_every_member_to_safe_before_the_formation_breaks(spec):
    sc = fs.load(SAFE_SCENARIO)
    # no exclusion response: the formation of [AFF] III.C breaks (members 1 and 3 stop at 600 s)
    assert sc.config.response == "none" and len(sc.config.faults) == 2
    res = run(sc.config)
    assert all(ok for _name, ok, _detail in fs.evaluate(sc, res))  # the scenario's own expectations
    threshold, persistence = _cost_monitor(spec)
    safe = spec.facts.mode["safe"]
    assert not spec.mode[safe].maneuvers
    brk = res.summary()["formation_break_s"]
    assert not math.isnan(brk)  # it does break (the cost of Eq. 13 past 4 N e_max^2)
    entries = _safe_entries(res, safe)
    assert res.logic is not None
    for i, (m, t_safe) in enumerate(zip(res.logic["members"], entries)):
        # every member, the failed ones too: none knows who failed
        assert not math.isnan(t_safe), m["id"]
        assert t_safe < brk, (m["id"], t_safe, brk)
        # on its own cost, after the monitor's persistence, within two FD periods of the diagnosis
        t_diag = _expected_diagnosis(res, i, threshold, persistence, spec.fd_period_s)
        assert t_diag <= t_safe <= t_diag + 2 * spec.fd_period_s, (m["id"], t_diag, t_safe)
        assert any(STATUS in d["off_nominal"] and d["t"] == pytest.approx(t_diag) for d in m["diagnoses"])
        # Safe is held (exit by ground command only) and was the last state change
        assert m["mode"] == safe and m["states"][-1]["mode"] == safe
    # a measured warning: the first member in Safe at least 20 min before the break (seed 11: 31 min)
    assert brk - min(entries) > 1200.0


@pytest.mark.slow
def test_a_clean_fleet_never_trips_the_formation_cost_monitor(spec):
    sc = fs.load(SCENARIO)
    res = run(replace(sc.config, faults=[], response="none", duration_s=12 * 3600))
    threshold, _ = _cost_monitor(spec)
    assert res.cost.max() < threshold
    assert all(math.isnan(t) for t in _safe_entries(res, spec.facts.mode["safe"]))
    assert res.logic is not None and res.logic["diagnosis_changes"] == 0


@pytest.mark.parametrize("name", ["aff5", "aff16"])
def test_the_threshold_lies_between_a_healthy_cost_and_a_broken_formation(name):
    # healthy: every member within its ellipse, cost <= N e_max^2; the fleet's break mark is
    # 4 N e_max^2 (visors_logic/fleet/monitor.py); e_max = 1 m ([AFF] Section III.C)
    spec = load_spec(REPO / "spec" / name)
    n, e_max = len(spec.spacecraft), 1.0
    threshold, persistence = _cost_monitor(spec)
    assert n * e_max**2 < threshold < 4 * n * e_max**2 and persistence > 0


@pytest.mark.parametrize("name", ["aff5", "aff16"])
def test_the_fleet_specs_member_files_are_spec_visors_plus_the_formation_cost_monitor(name):
    """spec/aff5's and aff16's monitors and fault response are their own copies (extends takes
    whole files): all but the formation-cost channel, status, monitor and L2 column/row is
    spec/visors's."""
    spec = load_spec(REPO / "spec" / name)
    base = load_spec(VISORS)
    channel = spec.facts.channel["formation_cost"]
    assert _bare([c for c in spec.channels if c.id != channel]) == _bare(list(base.channels))
    assert _bare([s for s in spec.statuses if s.id != STATUS]) == _bare(list(base.statuses))
    assert _bare([m for m in spec.monitors if m.status != STATUS]) == _bare(list(base.monitors))
    fr, fb = spec.fault_response, base.fault_response
    assert _bare([fr.order, fr.offnominal_gate, fr.l1, fr.l3]) == _bare([fb.order, fb.offnominal_gate, fb.l1, fb.l3])
    assert fr.l2.inputs == (*fb.l2.inputs, STATUS)
    rows, extra = fr.l2.rows[:len(fb.l2.rows)], fr.l2.rows[len(fb.l2.rows):]
    for mine, theirs in zip(rows, fb.l2.rows):
        # [FM]'s rows: the same answers; the app and link rows do not read the formation cost
        assert mine.pattern[:-1] == theirs.pattern
        assert mine.pattern[-1] == ("-" if "0" in theirs.pattern[:3] else "1")
        assert (mine.if_active, mine.if_passive, mine.mode, mine.priority) == \
            (theirs.if_active, theirs.if_passive, theirs.mode, theirs.priority)
    (row,) = extra  # [AFF] III.C: a failed formation goes to Safe, no role change
    assert row.pattern[-1] == "0" and set(row.pattern[3:-1]) == {"-"}
    assert (row.if_active, row.if_passive, row.mode) == ("no_switch", "no_switch", "switch_to_safe")


def test_safe_mode_before_break_needs_a_spec(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("kind: fleet\nname: t\nduration_s: 100\nspacecraft: 3\nexpect:\n  safe_mode_before_break: true\n")
    with pytest.raises(ScenarioError) as exc:
        fs.load(p)
    (d,) = exc.value.diagnostics
    assert "needs a spec" in d.message and d.location.line == 6
