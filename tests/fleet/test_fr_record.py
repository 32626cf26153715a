"""The fleet record keeps every FR decision that ran (spec/aff5, five members).

A member of more than two makes one FR call per changed pair in a tick (``Agent._tick_pairs``).
spec/aff5's formation cost is the member's own measurement, written into every pair's database,
so all four pairs lose formation_intact in the same tick: the first call runs L2's Safe row, the
three after it are held back (the member is already in the episode). The record must hold the
call that ran, not the last one made; the facts checked come from the runtime's own recording
of its FR calls (``Runtime.recorder``), not from the code under test.
"""
from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from visors_logic.fleet import scenario as fs
from visors_logic.fleet.logic import FleetLogic
from visors_logic.fleet.sim import run
from visors_logic.runtime.step import Recording
from visors_logic.spec.load import load_spec

REPO = Path(__file__).resolve().parents[2]
AFF5 = REPO / "spec" / "aff5"
SAFE_SCENARIO = REPO / "scenarios" / "aff" / "fault_two_no_correction_safe_mode.yaml"


@pytest.fixture(scope="module")
def spec():
    return load_spec(AFF5)


def _safe_rules(spec) -> set[str]:
    """The rules of the L2 rows whose mode response is Safe (the runtime names them l2.row<k>)."""
    return {f"l2.row{r.index}" for r in spec.fault_response.l2.rows if r.mode == "switch_to_safe"}


def test_every_fr_call_that_ran_in_a_tick_is_in_the_fleet_record(spec):
    n = len(spec.spacecraft)
    logic = FleetLogic(spec, n)
    logic.bring_up()
    recording = Recording()
    logic.agents[0].runtime.recorder = recording  # one Runtime shared by every member
    outs: dict[int, dict[float, tuple]] = {i: {} for i in range(n)}  # t -> (output, decisions)
    for i, agent in enumerate(logic.agents):  # the tick's own answer, beside the record
        def tick(t, *args, _agent=agent, _tick=agent.tick, _i=i, **kw):
            out = _tick(t, *args, **kw)
            outs[_i][t] = (out, getattr(_agent, "decisions", ()))
            return out
        agent.tick = tick  # type: ignore[method-assign]

    ok = np.ones((n, n), dtype=bool)
    cost = np.full(n, 1e3)  # far above the monitor's threshold: every member's formation is lost
    safe = spec.facts.mode["safe"]
    t, many = 0.0, 0
    for _ in range(200):
        t += logic.period
        recording.clear()
        logic.tick(t, ok, cost)
        ran = Counter((d.level, d.rule) for _args, d in recording.decides if d.level is not None)
        recorded = Counter((lv, rule) for rec in logic.records for tt, lv, rule in rec.decisions if tt == t)
        assert recorded == ran, t
        many += sum(any(d.level is None for d in outs[i][t][1]) and any(d.level for d in outs[i][t][1])
                    for i in range(n))
        if all(a.state.mode == safe for a in logic.agents):
            break
    assert all(a.state.mode == safe for a in logic.agents)
    assert many > 0, "no tick ran one pair's response and held back another's (the case under test)"
    for i, rec in enumerate(logic.records):
        t_safe = min(tt for tt, _ro, mode, _re in rec.states if mode == safe)
        assert any(tt == t_safe and rule in _safe_rules(spec) for tt, _lv, rule in rec.decisions), (i, rec.decisions)
        # the tick's decision is the one that ran, not a later pair's held-back call
        out, ds = outs[i][t_safe]
        assert out.decision is not None and out.decision.level is not None and out.decision in ds
        assert out.decision.rule in _safe_rules(spec)


@pytest.mark.slow
def test_the_safe_mode_scenario_records_every_members_safe_response(spec):
    sc = fs.load(SAFE_SCENARIO)
    res = run(sc.config)
    assert res.logic is not None
    safe, rules = spec.facts.mode["safe"], _safe_rules(spec)
    for m in res.logic["members"]:
        entries = [s["t"] for s in m["states"] if s["mode"] == safe]
        assert entries, m["id"]
        t_safe = min(entries)
        assert not math.isnan(t_safe)
        assert any(d["t"] == t_safe and d["rule"] in rules for d in m["decisions"]), (m["id"], m["decisions"])
    assert res.logic["fr_decisions"] == sum(len(m["decisions"]) for m in res.logic["members"])
