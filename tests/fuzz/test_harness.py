"""The fuzzing world: the link model, the tick, the assumptions (against the Z3 model's own
predicates) and the property checks on hand-built situations."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from visors_logic import GroundCommand
from visors_logic.fuzz import assumptions as A
from visors_logic.fuzz.harness import Link, World
from visors_logic.fuzz.machine import bring_up, fault_catalog
from visors_logic.fuzz.properties import Checker, catalogue
from visors_logic.runtime.messages import RoleSwitchCommand, ShutdownNotice, StateOfHealth
from visors_logic.verify.formation import ENV_ASSUMPTIONS, FormationModel

from .conftest import assert_round_trip, z3_assumption_value

ALL = tuple(ENV_ASSUMPTIONS)


def soh(seq):
    return StateOfHealth("dsc", seq, True, True, "active", "standby", "autonomous_nominal", 1)


def make_world(spec, **kw):
    w = World(spec, **kw)
    w.checker = Checker(spec, w.runtime, catalogue(spec))
    return w


# ------------------------------------------------------------------ the link

def test_link_behaviours():
    link = Link()
    for i in (1, 2):
        link.push(soh(i))
    assert [m.seq for m in link.transfer()] == [1, 2] and link.items == []
    link.push(soh(3))
    link.behaviour = "delay"
    assert link.transfer() == [] and len(link.items) == 1
    link.behaviour = "duplicate"
    assert [m.seq for m in link.transfer()] == [3]
    assert [m.seq for m in link.transfer()] == [3]   # delivered twice, then gone
    assert link.transfer() == []
    link.push(soh(4)), link.push(soh(5))
    link.behaviour = "reorder"
    assert [m.seq for m in link.transfer()] == [5, 4]
    link.push(soh(6))
    link.behaviour = "drop"
    assert link.transfer() == [] and link.items == []


def test_link_bounds_role_messages_separately():
    link = Link(role_bound=2, other_bound=2)
    link.behaviour = "delay"
    for e in (1, 2, 3):
        link.push(RoleSwitchCommand("dsc", e, seq=e))
    for i in range(10, 15):
        link.push(soh(i))
    # a role message sent into a full link is lost; state of health keeps the newest
    assert [m.epoch for m in link.role_messages()] == [1, 2]
    assert [m.seq for m, _ in link.items if isinstance(m, StateOfHealth)] == [13, 14]
    assert not any(isinstance(m, ShutdownNotice) for m, _ in link.items)
    unbounded = Link(role_bound=None, other_bound=None)
    for e in range(6):
        unbounded.push(RoleSwitchCommand("dsc", e))
    assert len(unbounded.role_messages()) == 6


# ------------------------------------------------------------------ the world

def test_bring_up_reaches_autonomy_through_checked_ticks(spec):
    w = make_world(spec)
    bring_up(w, "science", "osc", ALL)
    s = {x: w.state(x) for x in w.ids}
    assert (s["osc"].role, s["dsc"].role) == ("active", "passive")
    assert all(st.regime == "autonomous_nominal" and st.mode == "science" for st in s.values())
    assert w.violations == []
    # the whole bring-up is in the trace, from launch
    assert w.trace()["steps"][0]["members"][0]["bus"] == spec.bus.initial


def test_fsw_assert_is_momentary_and_faults_persist(spec):
    w = make_world(spec)
    bring_up(w, "autonomous", "dsc", ALL)
    assert "fsw_assert" in w.momentary
    assert ("prop_temperature_c", 75.0) in fault_catalog(spec)
    w.queue_telemetry("osc", "fsw_assert", True)
    w.queue_telemetry("dsc", "prop_temperature_c", 75.0)
    w.advance(2)
    assert w.agents["osc"].db.values["fsw_assert"] is False       # back to nominal after one tick
    assert not w.state("osc").app_running
    assert w.agents["dsc"].db.values["prop_temperature_c"] == 75.0


def test_cam_counter_counts_autonomous_escape_entries(spec):
    w = make_world(spec)
    bring_up(w, "autonomous", "dsc", ALL)
    w.queue_telemetry("dsc", "gnc_time_to_risk_s", 60.0)
    w.advance(2)
    assert w.state("dsc").mode == "escape" and w.cams["dsc"] == 1
    w.queue_ground("dsc", GroundCommand("mode", "cmd_mode_escape"))  # the ground's own: not counted
    w.queue_event("dsc", "cam_complete")
    w.advance(2)
    assert w.cams["dsc"] == 1
    w.queue_ground("dsc", GroundCommand("regime", "cmd_regime_ground_controlled"))
    w.advance(1)
    assert w.cams["dsc"] == 0                                    # a new episode


def test_program_round_trip_and_replay(spec):
    w = make_world(spec)
    bring_up(w, "autonomous", "dsc", ALL)
    w.set_link("osc", "delay")
    w.queue_telemetry("dsc", "planner_ok", False)
    w.advance(70)
    assert_round_trip(w, lambda: make_world(spec), ALL)


# ------------------------------------------------------------------ assumptions = the Z3 model's

_MODELS: dict = {}
situation = st.fixed_dictionaries({
    "roles": st.tuples(st.sampled_from(["active", "passive"]), st.sampled_from(["active", "passive"])),
    "regimes": st.tuples(*[st.sampled_from(["ground_controlled", "autonomous_nominal", "autonomous_offnominal"])] * 2),
    "epochs": st.tuples(st.integers(0, 4), st.integers(0, 4)),
    "flight": st.tuples(st.lists(st.integers(0, 5), max_size=2), st.lists(st.integers(0, 5), max_size=2)),
    "ground": st.tuples(*[st.one_of(
        st.none(),
        st.builds(GroundCommand, st.just("role"), st.sampled_from(["active", "passive"]), st.integers(0, 6)),
        st.sampled_from([GroundCommand("regime", "cmd_regime_autonomous_nominal"),
                         GroundCommand("regime", "cmd_regime_ground_controlled"),
                         GroundCommand("mode", "cmd_mode_safe")]))] * 2),
})


@settings(max_examples=150, deadline=None, database=None, suppress_health_check=list(HealthCheck))
@given(situation)
def test_assumptions_agree_with_the_formation_model(spec, case):
    model = _MODELS.get(id(spec)) or _MODELS.setdefault(id(spec), FormationModel(spec, bound=2))
    world = World(spec)
    for x, role, regime, epoch in zip(world.ids, case["roles"], case["regimes"], case["epochs"]):
        world.agents[x].state = world.state(x).evolve(role=role, regime=regime, epoch=epoch)
    for x, epochs in zip(world.ids, case["flight"]):
        for e in epochs:
            world.links[x].push(RoleSwitchCommand(x, e))
    ground = {x: c for x, c in zip(world.ids, case["ground"]) if c is not None}
    for name in A.GROUND_ASSUMPTIONS:
        assert A.GROUND_ASSUMPTIONS[name](world, ground) == z3_assumption_value(model, world, ground, name), name


def test_assumption_names_are_the_formation_models(spec):
    assert set(A.GROUND_ASSUMPTIONS) == set(ENV_ASSUMPTIONS)
    assert set(A.droppable(spec)) == set(ENV_ASSUMPTIONS) | {A.LINK_BOUNDED}


# ------------------------------------------------------------------ properties on built situations

def names(violations):
    return {v.property for v in violations}


def test_invariants_flag_both_active_in_autonomy(spec):
    w = make_world(spec)
    bring_up(w, "autonomous", "dsc", ALL)
    w.agents["osc"].state = w.state("osc").evolve(role="active")
    found = names(w.checker.check_state(w))
    assert {"formation.never_both_active", "formation.never_both_maneuvering"} <= found
    assert "regimes.offnominal_roles" not in found           # both still nominal
    w.agents["osc"].state = w.state("osc").evolve(regime="autonomous_offnominal")
    assert "regimes.offnominal_roles" in names(w.checker.check_state(w))


def test_both_active_on_the_ground_is_allowed(spec):
    w = make_world(spec)
    bring_up(w, "frp", "dsc", ALL)
    for x in w.ids:
        w.queue_ground(x, GroundCommand("role", "active", 1))
    assert w.advance(3) == []


def test_step_properties_on_real_ticks(spec):
    w = make_world(spec)
    bring_up(w, "autonomous", "dsc", ALL)
    w.queue_ground("dsc", GroundCommand("mode", "cmd_mode_safe"))
    assert w.advance(1) == []
    # The runtime leaves Safe only by command or escape; a forged step shows the check works.
    # The spec's step properties are evaluated on the (before, after, inputs) of a tick.
    from visors_logic.verify.observe import step_env
    chk = w.checker
    before = w._snapshot()
    w.agents["dsc"].state = w.state("dsc").evolve(mode="standby")
    inputs = chk.observer.inputs([{"ground": "none", "statuses": dict(w.agents[x].statuses)} for x in w.ids])
    env = step_env(chk.observe(before), chk.observe(w._snapshot()), inputs)
    props = {p.name: p for p in catalogue(spec)}
    assert not chk.observer.holds_in(props["modes.safe_exit_by_command_or_escape"].definition, env)
    assert chk.observer.holds_in(props["bus.no_autonomous_into_frp"].definition, env)
    # ... and by a ground command it is allowed
    cmd = {"ground": "mode__cmd_mode_standby", "statuses": dict(w.agents["dsc"].statuses)}
    inputs = chk.observer.inputs([cmd, {"ground": "none", "statuses": dict(w.agents["osc"].statuses)}])
    env = step_env(chk.observe(before), chk.observe(w._snapshot()), inputs)
    assert chk.observer.holds_in(props["modes.safe_exit_by_command_or_escape"].definition, env)
