"""The simulated ISL misbehaves only as the spec's link allows: seeded duplicates and reordering."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from visors_logic.runtime.messages import RoleSwitchCommand, StateOfHealth
from visors_logic.sim.engine import Simulation
from visors_logic.sim.link import Link, LinkConfig, LinkConfigError
from visors_logic.sim.results import evaluate
from visors_logic.sim.scenario import load_scenario
from visors_logic.spec import ir
from visors_logic.spec.errors import SpecError
from visors_logic.spec.load import load_spec

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "scenarios" / "visors" / "isl_duplicate_reorder_handover.yaml"
MEMBERS = ("dsc", "osc")


@pytest.fixture(scope="module")
def spec():
    return load_spec(ROOT / "spec" / "visors")


def _soh(seq: int) -> StateOfHealth:
    return StateOfHealth("dsc", seq, True, True, "passive", "science", "autonomous_nominal", 0)


def _fly(seed: int, capacity: int = 2, n: int = 400):
    link = Link(LinkConfig(latency_s=1.0, duplicate_probability=0.3, duplicate_lag_s=4, reorder_probability=0.3,
                           reorder_lag_s=4), MEMBERS, np.random.default_rng(seed), allowed=ir.Link(capacity=capacity))
    got, most_roles = [], 0
    for t in range(n):
        # one state of health per tick and, every 50 ticks, a role message (a member sends at most one)
        messages = [_soh(t)] + ([RoleSwitchCommand("dsc", t // 50 + 1, seq=t)] if t % 50 == 0 else [])
        link.send(float(t), "dsc", "osc", messages, True)
        most_roles = max(most_roles, sum(isinstance(m, RoleSwitchCommand) for _, m in link.queues["osc"]))
        got += [(t, m) for m in link.receive(float(t), "osc", True)]
    return link, got, most_roles


def test_duplicates_and_reordering_within_the_spec_bounds():
    link, got, most_roles = _fly(seed=3)
    keys = [(type(m).__name__, m.seq) for _, m in got]
    counts = {k: keys.count(k) for k in set(keys)}
    # every message is delivered (no loss asked), none more than twice; the duplicates counted
    sent = {("StateOfHealth", t) for t in range(400 - 10)} | {("RoleSwitchCommand", t) for t in range(0, 390, 50)}
    assert sent <= set(counts) and max(counts.values()) <= 2
    assert sum(c - 1 for c in counts.values()) == sum(link.duplicated.values()) > 0
    # reordered: some message arrives after one sent later than it
    soh = [m.seq for _, m in got if isinstance(m, StateOfHealth)]
    assert any(b < a for a, b in zip(soh, soh[1:]))
    assert sum(link.reordered.values()) > 0
    # bounded delay: latency 1 + reorder lag <= 4 + duplicate lag <= 4
    assert all(0 < t - m.seq <= 9 for t, m in got)
    # never more role messages in flight than the spec's capacity
    assert most_roles <= 2
    assert _fly(seed=1, capacity=1)[2] <= 1


def test_misbehaviour_is_seeded():
    assert [(t, m.seq) for t, m in _fly(seed=5)[1]] == [(t, m.seq) for t, m in _fly(seed=5)[1]]
    assert [(t, m.seq) for t, m in _fly(seed=5)[1]] != [(t, m.seq) for t, m in _fly(seed=6)[1]]


def test_a_link_the_spec_forbids_to_duplicate_or_reorder_is_refused(spec, tmp_path):
    rng = np.random.default_rng(0)
    with pytest.raises(LinkConfigError, match="may not duplicate"):
        Link(LinkConfig(duplicate_probability=0.1), MEMBERS, rng, allowed=ir.Link(duplicate=False))
    with pytest.raises(LinkConfigError, match="reorder"):
        Link(LinkConfig(reorder_probability=0.1), MEMBERS, rng, allowed=ir.Link(reorder=False))
    # in a scenario: a located error at the key
    strict = dataclasses.replace(spec, link=ir.Link(duplicate=False, reorder=False))
    with pytest.raises(SpecError) as err:
        load_scenario(SCEN, strict)
    text = err.value.render()
    lines = SCEN.read_text().splitlines()
    line = next(i for i, x in enumerate(lines, 1) if x.startswith("link:"))
    assert f"{SCEN}:{line}:" in text and "may not duplicate" in text and "reorder" in text


def _run(spec, seed: int):
    sc = dataclasses.replace(load_scenario(SCEN, spec), seed=seed, dynamics="roe")
    sim = Simulation(sc, spec)
    log: list = []
    receive = sim.link.receive

    def spy(t, member, radio_ok):
        out = receive(t, member, radio_ok)
        log.extend((t, m) for m in out)
        return out

    sim.link.receive = spy
    return sim.run(), log


def test_handover_over_a_duplicating_reordering_link(spec):
    """The planner-failure handover (L2 rows 5/6) with the role-switch command itself duplicated
    and overtaken: the papers' logic gives the same single handover as on a clean link."""
    result, log = _run(spec, load_scenario(SCEN, spec).seed)
    assert not [c.name for c in evaluate(result) if not c.passed]
    commands = [(t, m) for t, m in log if isinstance(m, RoleSwitchCommand)]
    assert len(commands) == 2 and commands[0][1] is commands[1][1]  # the same command, twice
    first_t, command = commands[0]
    assert any(isinstance(m, StateOfHealth) and m.sender == command.sender and m.seq > command.seq
               and t <= first_t for t, m in log)  # a later state of health overtook it
    assert result.role_switches == 2 and result.both_active_autonomous_s == 0
    # not seed luck: other seeds give the same outcome
    for seed in (1, 7, 9):
        other, _ = _run(spec, seed)
        assert not [c.name for c in evaluate(other) if not c.passed], seed
