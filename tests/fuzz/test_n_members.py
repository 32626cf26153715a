"""The fuzzer on formations of more than two members (spec/hub3: a hub and two reflectors,
max_active 1; spec/hub4: four members, max_active 2): N agents over one faulty link per
ordered pair, the same property definitions as prove, the assumptions as the formation model
states them for N members."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from visors_logic import GroundCommand, load_spec
from visors_logic.fuzz import FuzzOptions, run_fuzz
from visors_logic.fuzz import assumptions as A
from visors_logic.fuzz.harness import World
from visors_logic.fuzz.machine import bring_up
from visors_logic.fuzz.properties import Checker, catalogue
from visors_logic.fuzz.report import to_text
from visors_logic.runtime.messages import RoleSwitchCommand, StateOfHealth
from visors_logic.verify.formation import ENV_ASSUMPTIONS, FormationModel

from .conftest import REPO, assert_round_trip, z3_assumption_value
from spec_helpers import copy_spec_dir

HUB3 = REPO / "spec" / "hub3"
HUB4 = REPO / "spec" / "hub4"
ALL = tuple(ENV_ASSUMPTIONS)


@pytest.fixture(scope="module")
def hub3():
    return load_spec(HUB3)


def make_world(spec):
    w = World(spec)
    w.checker = Checker(spec, w.runtime, catalogue(spec))
    return w


def with_property(tmp_path: Path, ident: str, always: str) -> Path:
    """spec/hub3 copied, with one more ``always`` property."""
    target = copy_spec_dir(HUB3, tmp_path / "hub3_false")
    doc = yaml.safe_load((target / "properties.yaml").read_text(encoding="utf-8"))
    doc["properties"].append({"id": ident, "text": f"deliberately false: {always}", "always": always})
    (target / "properties.yaml").write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return target


# ------------------------------------------------------------------ the world of N agents

def test_one_link_per_ordered_pair_in_link_directions_order(hub3):
    w = World(hub3)
    assert w.ids == ("hub", "r1", "r2")
    assert w.directions == (("hub", "r1"), ("hub", "r2"), ("r1", "hub"), ("r1", "r2"), ("r2", "hub"), ("r2", "r1"))
    assert len({id(link) for link in w.channels.values()}) == 6
    w.set_link(("r1", "r2"), "drop")
    assert [d for d, link in w.channels.items() if link.behaviour != "deliver"] == [("r1", "r2")]
    w.set_link("hub", "delay")  # a sender alone: every direction from it
    assert {d for d, link in w.channels.items() if link.behaviour == "delay"} == {("hub", "r1"), ("hub", "r2")}
    with pytest.raises(ValueError, match="no single other member"):
        w.other("hub")


def test_a_handover_travels_only_to_its_addressee(hub3):
    """The active reflector r1 loses its planner ([FM] Figure 13 row 11101--: the active member
    that lost a capability its peer has sends the switch). Its handover is addressed to one
    remote and rides only the direction to it (the formation model's channel); its state of
    health goes to every remote. Delivered, the addressee alone becomes active."""
    w = make_world(hub3)
    bring_up(w, "science", ("r1",), ALL)
    assert [w.state(x).role for x in w.ids] == ["passive", "active", "passive"]
    assert all(w.state(x).regime == "autonomous_nominal" for x in w.ids) and w.violations == []
    w.set_link("r1", "delay")  # keep what r1 sends in flight
    w.queue_telemetry("r1", "planner_ok", False)
    for _ in range(400):
        w.advance(1)
        if w.in_flight_role_messages():
            break
    [(to, msg)] = w.in_flight_role_messages()
    assert isinstance(msg, RoleSwitchCommand) and msg.sender == "r1" and msg.to == to
    assert w.channels[("r1", to)].role_messages() == [msg]
    third = next(x for x in w.ids if x not in ("r1", to))
    assert w.channels[("r1", third)].role_messages() == []
    soh = [m for m, _ in w.channels[("r1", third)].items if isinstance(m, StateOfHealth)]
    assert soh and all(m.sender == "r1" for m in soh)
    # the observables of prove, per direction
    env = w.checker.observe(w._snapshot())
    assert env[f"link.r1_to_{to}.in_flight"] == 1 and env[f"link.r1_to_{third}.in_flight"] == 0
    assert sum(v for k, v in env.items() if k.endswith(".in_flight")) == 1
    w.set_link("r1", "deliver")
    assert w.advance(5) == []
    assert {x: w.state(x).role for x in w.ids} == {"hub": "passive", "r1": "passive", to: "active"} | \
        {third: "passive"}
    assert w.state(to).epoch == msg.epoch and w.state(third).epoch < msg.epoch


def test_program_round_trip_and_replay_with_three_members(hub3):
    w = make_world(hub3)
    bring_up(w, "autonomous", ("hub",), ALL)
    w.set_link(("hub", "r2"), "drop")
    w.set_link(("r1", "hub"), "delay")
    w.queue_telemetry("hub", "planner_ok", False)
    w.advance(150)
    program = assert_round_trip(w, lambda: make_world(hub3), ALL)
    assert any(kind == "link" and v == ("hub", "drop") and x == "r2" for t in program.ticks for kind, x, v in t)


# ------------------------------------------------------------------ assumptions = the Z3 model's, N = 3

_MODELS: dict = {}
_ROLE = st.sampled_from(["active", "passive"])
_REGIME = st.sampled_from(["ground_controlled", "autonomous_nominal", "autonomous_offnominal"])
_GROUND = st.one_of(
    st.none(),
    st.builds(GroundCommand, st.just("role"), _ROLE, st.integers(0, 6)),
    st.sampled_from([GroundCommand("regime", "cmd_regime_autonomous_nominal"),
                     GroundCommand("regime", "cmd_regime_ground_controlled"),
                     GroundCommand("mode", "cmd_mode_safe")]))
situation3 = st.fixed_dictionaries({
    "roles": st.tuples(_ROLE, _ROLE, _ROLE), "regimes": st.tuples(_REGIME, _REGIME, _REGIME),
    # mostly equal epochs, so the autonomy assumption is also seen true
    "epochs": st.one_of(st.integers(0, 3).map(lambda e: (e, e, e)), st.tuples(*[st.integers(0, 3)] * 3)),
    "ground": st.tuples(_GROUND, _GROUND, _GROUND),
})


@settings(max_examples=120, deadline=None, database=None, suppress_health_check=list(HealthCheck))
@given(situation3)
def test_assumptions_agree_with_the_formation_model_for_three_members(hub3, case):
    model = _MODELS.get(id(hub3)) or _MODELS.setdefault(id(hub3), FormationModel(hub3, bound=2))
    world = World(hub3)
    for x, role, regime, epoch in zip(world.ids, case["roles"], case["regimes"], case["epochs"]):
        world.agents[x].state = world.state(x).evolve(role=role, regime=regime, epoch=epoch)
    ground = {x: c for x, c in zip(world.ids, case["ground"]) if c is not None}
    for name in A.GROUND_ASSUMPTIONS:
        assert A.GROUND_ASSUMPTIONS[name](world, ground) == z3_assumption_value(model, world, ground, name), name


def test_autonomy_needs_max_active_members_active(hub3):
    """hub4 (max_active 2): autonomy starts with exactly two active, the others passive, one
    epoch; hub3 (max_active 1) with exactly one."""
    hub4 = load_spec(HUB4)
    start = GroundCommand("regime", "cmd_regime_autonomous_nominal")
    for spec, good in ((hub3, ("active", "passive", "passive")),
                       (hub4, ("active", "passive", "active", "passive"))):
        world = World(spec)

        def allowed(roles, epochs=None, ground=None, world=world):
            for x, r, e in zip(world.ids, roles, epochs or [3] * len(roles)):
                world.agents[x].state = world.state(x).evolve(role=r, regime="ground_controlled", epoch=e)
            return A.allowed(world, ground or {world.ids[0]: start}, ALL)

        assert allowed(good)
        assert not allowed(("active",) * len(good))
        assert not allowed(("passive",) * len(good))
        assert not allowed(good, epochs=[3] * (len(good) - 1) + [2])
        assert not allowed(good, ground={world.ids[0]: start,
                                         world.ids[1]: GroundCommand("role", "passive", 9)})
    assert not allowed(("active", "active", "active", "passive"))  # hub4: three active


# ------------------------------------------------------------------ campaigns

@pytest.mark.parametrize("spec_dir", [HUB3, HUB4], ids=lambda p: p.name)
def test_a_small_campaign_finds_no_violation(spec_dir):
    spec = load_spec(spec_dir)
    result = run_fuzz(spec, FuzzOptions(examples=8, steps=15, seed=0, shrink_seconds=2))
    assert result.passed, to_text(result)
    assert result.examples == 8 and result.ticks > 0
    assert "formation.at_most_max_active" in result.properties and "fr.one_level_per_call" in result.properties
    assert set(result.in_force) == set(ENV_ASSUMPTIONS) | {A.LINK_BOUNDED}


@pytest.mark.parametrize("ident,always", [
    ("false.no_active_in_autonomy", "formation.autonomous > 0 implies formation.active == 0"),
    ("false.hub_never_active", "hub.role != 'active'"),
])
def test_a_false_property_is_found_violated(tmp_path, ident, always):
    """Autonomy starts with one member active (the ground's procedure), and the bring-up makes
    any member the active one: both properties are false, and the shrunk trace shows why."""
    spec = load_spec(with_property(tmp_path, ident, always))
    result = run_fuzz(spec, FuzzOptions(examples=50, steps=10, seed=0, only=[ident], shrink_seconds=4))
    assert not result.passed and result.violation.property == ident, to_text(result)
    trace = result.trace
    assert trace["members"] == ["hub", "r1", "r2"]
    final = trace["steps"][trace["failing_step"]]["members"]
    roles = {m["id"]: m["role"] for m in final}
    if ident == "false.hub_never_active":
        assert roles["hub"] == "active"
    else:
        assert "active" in roles.values() and any(m["regime"].startswith("autonomous") for m in final)
    text = to_text(result)
    assert f"VIOLATED {ident}" in text
    assert all(f"  {x}  " in text for x in ("hub", "r1", "r2"))  # a row per member


@pytest.mark.parametrize("spec_dir", [HUB3, HUB4], ids=lambda p: p.name)
def test_without_no_roles_in_autonomy_one_too_many_become_active(tmp_path, spec_dir):
    """The ground assumption that keeps roles out of autonomy is needed for N = 3, 4 as for
    N = 2: without it, a role command to a member still on the ground while another flies
    autonomously makes max_active + 1 active (formation.at_most_max_active)."""
    save = tmp_path / "cex.yaml"
    spec = load_spec(spec_dir)
    opts = FuzzOptions(examples=200, steps=15, seed=0, only=["formation.at_most_max_active"],
                       drop=("ground.no_roles_in_autonomy",), shrink_seconds=60)
    result = run_fuzz(spec, opts)
    assert not result.passed and result.violation.property == "formation.at_most_max_active", to_text(result)
    steps = result.trace["steps"]
    k = result.trace["failing_step"]
    assert sum(m["role"] == "active" for m in steps[k]["members"]) == spec.role_switch.max_active + 1
    assert any(m["regime"] != "ground_controlled" for m in steps[k]["members"])
    before = steps[k - 1]
    assert any((e["ground"] or "").startswith("role__") for e in before["inputs"])
    # the saved scenario replays to the same violation
    from visors_logic.fuzz.report import scenario
    from visors_logic.fuzz.shrink import replay_scenario
    doc = scenario(result)
    save.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    world, violation = replay_scenario(spec, yaml.safe_load(save.read_text()))
    assert violation is not None and violation.property == "formation.at_most_max_active"
    assert violation.step == doc["failing_step"]
