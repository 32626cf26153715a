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


def test_a_link_that_may_not_drop_holds_role_messages_over_capacity_at_the_sender():
    """[FM] principle 5's channel as proved: at most ``capacity`` role messages in flight. A link
    that may delay but not drop must hold the one too many at the sender, not queue it (nor lose it)."""
    cap = 1
    link = Link(LinkConfig(latency_s=1.0, reorder_probability=0.5, reorder_lag_s=5, delay_probability=0.5,
                           max_extra_delay_s=5), MEMBERS, np.random.default_rng(7),
                allowed=ir.Link(capacity=cap, drop=False))
    sent = received = 0
    for t in range(1500):  # one command a second for 100 s, then time to drain the held ones
        batch = [RoleSwitchCommand("dsc", t + 1, seq=t)] if t < 100 else []
        sent += len(batch)
        link.send(float(t), "dsc", "osc", batch, True)
        assert sum(isinstance(m, RoleSwitchCommand) for _, m in link.queues["osc"]) <= cap
        received += len(link.receive(float(t), "osc", True))
    assert received == sent == 100  # held back, never lost
    assert link.stats("dsc").held_for_capacity > 0 and link.stats("dsc").lost == 0


def test_a_link_that_may_neither_drop_nor_delay_refuses_a_sender_over_capacity():
    link = Link(LinkConfig(), MEMBERS, np.random.default_rng(0),
                allowed=ir.Link(capacity=1, drop=False, delay=False, reorder=False))
    link.send(0.0, "dsc", "osc", [RoleSwitchCommand("dsc", 1, seq=0)], True)
    with pytest.raises(LinkConfigError, match="neither drop nor delay"):
        link.send(0.0, "dsc", "osc", [RoleSwitchCommand("dsc", 2, seq=1)], True)


def test_the_adapters_link_is_this_link():
    """One ISL model: the adapters' IslLink delivers exactly what this Link delivers for the same
    seed and the same misbehaviour (its options mapped onto the link's: lags of one tick)."""
    from visors_logic.adapters.isl import IslLink, LinkOptions

    opts = LinkOptions(drop_probability=0.1, delay_probability=0.2, max_extra_delay_s=4, duplicate_probability=0.2,
                       reorder_probability=0.2, outages=((100.0, 130.0),))
    isl = IslLink(ir.Link(), MEMBERS, opts, seed=9)
    link = Link(LinkConfig(latency_s=1.0, loss_probability=0.1, outages=[(100.0, 130.0)], duplicate_probability=0.2,
                           duplicate_lag_s=1, reorder_probability=0.2, reorder_lag_s=1, delay_probability=0.2,
                           max_extra_delay_s=4), MEMBERS, np.random.default_rng(9), allowed=ir.Link())
    a, b = [], []
    for t in range(300):
        batch = [_soh(t)] + ([RoleSwitchCommand("dsc", t, seq=t)] if t % 7 == 0 else [])
        isl.send(float(t), "dsc", batch)
        link.send(float(t), "dsc", "osc", batch, True)
        a += [(t, m) for m in isl.receive(float(t), "osc")]
        b += [(t, m) for m in link.receive(float(t), "osc", True)]
    assert a == b and len(a) > 200
    assert isl.stats["dsc"] == link.stats("dsc")


def test_a_scenario_may_ask_for_random_delays_where_the_spec_allows_them(spec, tmp_path):
    import yaml

    doc = yaml.safe_load(SCEN.read_text(encoding="utf-8"))
    doc["link"] = {"latency_s": 1.0, "delay_probability": 0.3, "max_extra_delay_s": 4}
    where = tmp_path / "delays.yaml"
    where.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    sc = load_scenario(where, spec)
    sim = Simulation(dataclasses.replace(sc, dynamics="roe"), spec)
    assert sim.link.c.delay_probability == 0.3 and not sim.link.predictable
    result = sim.run()
    assert sum(sim.link.delayed.values()) > 0
    assert not [c.name for c in evaluate(result) if not c.passed]  # the same single handover holds
    with pytest.raises(SpecError) as err:
        load_scenario(where, dataclasses.replace(spec, link=ir.Link(delay=False, reorder=False, duplicate=False)))
    line = next(i for i, x in enumerate(where.read_text().splitlines(), 1) if x.strip().startswith("delay_probability"))
    assert f"{where}:{line}:" in err.value.render() and "may not delay" in err.value.render()
