"""Every member's spec logic in the fleet loop (issue 12 items 5-6, visors_logic/fleet/logic.py).

A fleet scenario that names a spec gives each member the runtime Agent of that spec; the
correction monitor's verdict on each remote reaches the Agent's FD through the channel
spec/visors declares for the remote's maneuver execution, and ``response: spec`` takes a remote
out of the member's virtual centre when the status the spec's roles.yaml ``exclusion`` names
is lost in that pair's diagnosis.

Facts these tests hold the loop to, written from the papers and the spec, not from the code:

* [AFF] Section III.C: "If two or more spacecraft experience a similar fault, the formation will
  break"; the members that fail are the ones that stop correcting (members 1 and 3 here).
* spec/visors/monitors.yaml: maneuver_execution_remote is diagnosed from the remote's execution
  channel with persistence 0, so an observer's diagnosis follows its correction monitor's
  verdict within one FD period; the monitor applies the persistence (principle 1 of [FM]
  Table 2: the evidence is filtered once, where it is made). With persistence p instead, FD
  diagnoses the status p seconds after the condition starts to hold ([FM] Fault Detection
  Implementation: "if it evaluates to true for longer than the persistence duration").
* [FM] L2 table row 8 ("1111110"): the remote's execution lost, everything else working.
"""
from __future__ import annotations

import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from visors_logic.errors import ScenarioError, SpecError
from visors_logic.fleet import scenario as fs
from visors_logic.fleet.logic import FleetLogic
from visors_logic.fleet.sim import FleetResult, run
from visors_logic.runtime.messages import RoleSwitchCommand
from visors_logic.spec.load import load_spec

REPO = Path(__file__).resolve().parents[2]
AFF = REPO / "scenarios" / "aff"
AFF5 = REPO / "spec" / "aff5"
VISORS = REPO / "spec" / "visors"
HOURS_4 = 4 * 3600.0  # both faulty members are excluded by every healthy observer by then (seed 11)


def _pairs(res: FleetResult) -> dict[tuple[int, int], float]:
    ex = res.excluded_at
    assert ex is not None
    return {(int(i), int(j)): float(ex[i, j]) for i, j in zip(*np.nonzero(~np.isnan(ex)))}


def _copy_aff5(tmp_path: Path, name: str = "aff5x") -> Path:
    """spec/aff5 in a temporary directory, still extending spec/visors."""
    d = tmp_path / name
    shutil.copytree(AFF5, d)
    m = d / "mission.yaml"
    m.write_text(m.read_text().replace("spec: ../visors", f"spec: {VISORS}"))
    return d


def _standalone_aff5(tmp_path: Path) -> Path:
    """spec/aff5 with spec/visors's member files copied in (no extends), so a test can change them."""
    d = tmp_path / "aff5_own"
    shutil.copytree(AFF5, d)
    for kind in ("bus", "modes", "monitors", "fault_response"):
        shutil.copy(VISORS / f"{kind}.yaml", d / f"{kind}.yaml")
    m = d / "mission.yaml"
    text = m.read_text()
    start = text.index("extends:")
    m.write_text(text[:start] + text[text.index("fd_period_s"):])
    return d


@pytest.fixture(scope="module")
def two_faults():
    """The two-fault scenario (seed 11), 4 h: built-in exclusion and the spec's."""
    sc = fs.load(AFF / "fault_two_no_correction_spec.yaml")
    spec_cfg = replace(sc.config, duration_s=HOURS_4)
    builtin_cfg = replace(spec_cfg, spec=None, response="exclude")
    return sc, run(builtin_cfg), run(spec_cfg)


@pytest.mark.slow
def test_spec_exclusion_equals_the_built_in_one(two_faults):
    sc, builtin, by_spec = two_faults
    spec = sc.config.spec
    assert spec is not None and spec.exclusion is not None
    assert spec.exclusion.status == "maneuver_execution_remote"
    b, s = _pairs(builtin), _pairs(by_spec)
    assert set(b) == set(s)
    assert all(abs(b[p] - s[p]) <= spec.fd_period_s for p in b)
    # [AFF] III.C: the members that stopped correcting are the ones every healthy observer drops
    faulty = {f.member for f in sc.config.faults}
    healthy = [i for i in range(sc.config.n) if i not in faulty]
    for i in healthy:
        assert {j for (o, j) in s if o == i} == faulty
    assert by_spec.summary()["false_exclusions"] == 0
    # the logic acted: each healthy observer diagnosed the remote's execution lost, and its FR
    # answered with the L2 row for it ([FM] Figure 13 "1111110": row 8 in file order)
    lg = by_spec.logic
    assert lg is not None
    for i in healthy:
        m = lg["members"][i]
        lost = {d["remote"] for d in m["diagnoses"] if "maneuver_execution_remote" in d["off_nominal"]}
        assert lost == {spec.spacecraft[j].id for j in faulty}
        assert m["decisions"][0]["rule"] == "l2.row8"
        first_diag = min(d["t"] for d in m["diagnoses"])
        assert m["decisions"][0]["t"] == first_diag
    # the healthy members keep their formation (the expectation of the scenario's 12 h run)
    h = by_spec.healthy()
    assert by_spec.healthy_err is not None
    assert float(np.sqrt(np.mean(by_spec.healthy_err[by_spec.t > 2 * 3600][:, h] ** 2))) < 1.0


@pytest.mark.slow
def test_without_the_exclusion_section_the_agents_diagnose_and_the_formation_breaks(tmp_path, two_faults):
    sc, _builtin, by_spec = two_faults
    d = _copy_aff5(tmp_path)
    roles = d / "roles.yaml"
    text = roles.read_text()
    roles.write_text(text[:text.index("exclusion:")])
    spec = load_spec(d)
    assert spec.exclusion is None
    res = run(replace(sc.config, spec=spec, duration_s=HOURS_4))
    assert _pairs(res) == {}
    assert res.logic is not None and res.logic["diagnosis_changes"] > 0  # detected, not answered
    s = res.summary()
    assert not math.isnan(s["formation_break_s"])  # [AFF] III.C: two such faults break it
    assert math.isnan(by_spec.summary()["formation_break_s"])  # and with the section it holds


@pytest.mark.slow
def test_the_spec_monitor_persistence_delays_the_detection(tmp_path, two_faults):
    sc, _builtin, by_spec = two_faults
    d = _standalone_aff5(tmp_path)
    mon = d / "monitors.yaml"
    row = '{channel: remote_maneuver_execution_ok, compare: "==", value: false, persistence_s: 0'
    text = mon.read_text()
    assert text.count(row) == 1
    mon.write_text(text.replace(row, row[:-1] + "60"))
    spec60 = load_spec(d)
    first0 = min(_pairs(by_spec).items(), key=lambda kv: kv[1])
    res = run(replace(sc.config, spec=spec60, duration_s=first0[1] + 300.0))
    first60 = min(_pairs(res).items(), key=lambda kv: kv[1])
    # the runs are the same up to the first exclusion; FD then needs 60 s more of the condition
    assert first60[0] == first0[0]
    assert first60[1] == pytest.approx(first0[1] + 60.0, abs=1e-6)


def test_a_clean_run_diagnoses_nothing_and_excludes_no_one():
    sc = fs.load(AFF / "fault_two_no_correction_spec.yaml")
    res = run(replace(sc.config, faults=[], duration_s=3600.0))
    lg = res.logic
    assert lg is not None
    spec = sc.config.spec
    assert lg["agent_ticks"] >= 3600 / spec.fd_period_s
    assert lg["diagnosis_changes"] == 0 and lg["fr_decisions"] == 0
    assert _pairs(res) == {}
    # brought up to the nominal autonomous regime, max_active (roles.yaml) members active
    assert {m["regime"] for m in lg["members"]} == {spec.facts.nominal_regime}
    assert sum(m["role"] == spec.maneuvering_role for m in lg["members"]) == spec.role_switch.max_active
    assert all(m["running"] for m in lg["members"])


def test_a_handover_is_delivered_to_its_addressee_only_one_fd_period_later():
    spec = load_spec(AFF5)
    lg = FleetLogic(spec, 5)
    lg.bring_up(0.0)
    ok = np.ones((5, 5), dtype=bool)
    passive = [i for i, a in enumerate(lg.agents) if a.state.role == spec.non_maneuvering_role]
    to, other = passive[0], passive[1]
    epoch = max(a.state.epoch for a in lg.agents) + 1
    lg.inflight.append((0, RoleSwitchCommand(spec.spacecraft[0].id, epoch, seq=10**6, to=spec.spacecraft[to].id)))
    lg.tick(1.0, ok)
    assert lg.agents[to].state.role == spec.maneuvering_role
    assert lg.agents[other].state.role == spec.non_maneuvering_role


def test_the_loaded_exclusion_is_in_the_ir_with_its_citation():
    spec = load_spec(AFF5)
    assert spec.exclusion is not None
    assert "[AFF]" in spec.exclusion.cite
    assert spec.status[spec.exclusion.status].polarity == "working"
    assert spec.exclusion.loc.file.endswith("roles.yaml")
    assert load_spec(REPO / "spec" / "hub3").exclusion is None


# ---------------------------------------------------------------- located errors: the spec

@pytest.mark.parametrize("section, words", [
    ("exclusion:\n  status: maneuver_excution_remote\n  cite: x\n", "unknown status"),
    ("exclusion:\n  status: maneuver_execution_local\n  cite: x\n", "own telemetry only"),
    ("exclusion:\n  status: prop_hw_error\n  cite: x\n", "own telemetry only"),
    ("exclusion:\n  status: maneuver_execution_remote\n", "cite"),
    ("exclusion:\n  status: maneuver_execution_remote\n  cite: x\n  when: always\n", "when"),
])
def test_exclusion_errors_are_located(tmp_path, section, words):
    d = _copy_aff5(tmp_path)
    roles = d / "roles.yaml"
    text = roles.read_text()
    head = text[:text.index("exclusion:")]
    roles.write_text(head + section)
    with pytest.raises(SpecError) as exc:
        load_spec(d)
    diags = exc.value.diagnostics
    assert any(words in dg.message for dg in diags), [dg.message for dg in diags]
    dg = next(dg for dg in diags if words in dg.message)
    assert dg.location.file.endswith("roles.yaml")
    assert dg.location.line >= head.count("\n") + 1 and dg.location.column >= 1
    assert dg.hint


# ---------------------------------------------------------------- located errors: the scenario

BASE = "kind: fleet\nname: t\nduration_s: 100\nspacecraft: 5\n"


def _scenario(tmp_path: Path, extra: str) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(BASE + extra, encoding="utf-8")
    return p


@pytest.mark.parametrize("extra, words", [
    ("spec: no_such_dir\n", "does not exist"),
    ("response: spec\n", "needs a spec"),
])
def test_scenario_spec_errors_are_located(tmp_path, extra, words):
    with pytest.raises(ScenarioError) as exc:
        fs.load(_scenario(tmp_path, extra))
    dg = next(dg for dg in exc.value.diagnostics if words in dg.message)
    assert dg.location.line == 5 and dg.location.column > 1 and dg.hint


def test_scenario_spec_of_another_size_or_invalid_is_located(tmp_path):
    d = _copy_aff5(tmp_path)
    p = tmp_path / "s.yaml"
    p.write_text(BASE.replace("spacecraft: 5", "spacecraft: 4") + f"spec: {d.name}\n")
    with pytest.raises(ScenarioError) as exc:
        fs.load(p)
    dg = exc.value.diagnostics[0]
    assert "5 spacecraft and the scenario 4" in dg.message and dg.location.line == 5
    (d / "roles.yaml").write_text((d / "roles.yaml").read_text().replace("max_active: 1", "max_active: 9"))
    p.write_text(BASE + f"spec: {d.name}\n")
    with pytest.raises(ScenarioError) as exc:
        fs.load(p)
    dg = exc.value.diagnostics[0]
    assert "is not valid" in dg.message and "max_active" in dg.message and dg.location.line == 5
    assert "visors-logic check" in dg.hint


def test_a_spec_without_the_remote_execution_channel_cannot_host_the_fleet(tmp_path):
    d = _standalone_aff5(tmp_path)
    mon = d / "monitors.yaml"
    mon.write_text(mon.read_text().replace(", meaning: remote_execution}", "}"))
    load_spec(d)  # a valid spec ...
    p = tmp_path / "s.yaml"
    p.write_text(BASE + f"spec: {d.name}\n")
    with pytest.raises(ScenarioError) as exc:  # ... that the fleet has no channel to feed
        fs.load(p)
    assert any("remote_execution" in dg.message and dg.location.line == 5 for dg in exc.value.diagnostics)


def test_the_shipped_spec_scenarios_name_their_specs():
    two = fs.load(AFF / "fault_two_no_correction_spec.yaml").config
    sixteen = fs.load(AFF / "sixteen_l2_hour_spec.yaml").config
    assert two.spec.name == "aff5" and two.response == "spec" and two.n == 5
    assert sixteen.spec.name == "aff16" and sixteen.response == "spec" and sixteen.n == 16
    # the same runs as their built-in twins but for the spec and its response
    base = fs.load(AFF / "fault_two_no_correction_excluded.yaml").config
    assert replace(two, spec=None, response="exclude", name=base.name) == base


def test_a_member_in_a_mode_the_spec_declares_non_maneuvering_makes_no_correction(tmp_path):
    # [FM]/[CONOPS] Safe and the other modes with `maneuvers: false`: no maneuvers. The fleet's
    # Agents come up in Standby; a spec in which Standby does not maneuver holds every controller.
    sc = fs.load(AFF / "fault_two_no_correction_spec.yaml")
    cfg = replace(sc.config, faults=[], duration_s=7200.0)  # a healthy member first fires after ~40 min
    d = _standalone_aff5(tmp_path)
    modes = d / "modes.yaml"
    text = modes.read_text()
    block = text[text.index("  - id: standby"):]
    block = block[:block.index("maneuvers: true") + len("maneuvers: true")]
    modes.write_text(text.replace(block, block.replace("maneuvers: true", "maneuvers: false")))
    still = load_spec(d)
    assert not still.mode["standby"].maneuvers
    held, normal = run(replace(cfg, spec=still)), run(cfg)
    assert held.logic is not None and {m["mode"] for m in held.logic["members"]} == {"standby"}
    assert held.firings.sum() == 0 and held.fuel_m_s.sum() == 0.0
    assert normal.firings.sum() > 0  # the same run with the shipped spec corrects
