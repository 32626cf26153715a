"""Mission-mode transitions against [CONOPS] Mission Modes / Figure 7 and [FM] modes and regimes.

Facts used (paper text, not the spec):
* [CONOPS] "while it is always possible to command a transition between any two modes, the
  transitions in Figure 7 are labeled as command if the only way to make the transition is by a
  ground command, meaning that transition cannot occur autonomously";
* command-only: Preliminary Operations -> Standby ("each spacecraft is commanded to perform its
  initial formation acquisition and move into Standby"), Standby -> Transfer ("the spacecraft can
  be commanded to enter Science mode from its Standby mode, thus requiring the spacecraft to
  first enter Transfer"), Safe -> Standby ("The spacecraft cannot exit Safe mode without a
  ground command");
* [FM] Safe "can be exited via ground command, or if a collision risk is detected and a CAM
  maneuver needs to be executed - in which case a transition to Escape mode occurs. Once the CAM
  has been executed, the spacecraft will transition back to Safe mode, with future autonomous
  transitions to Escape mode prevented";
* nominal flow Standby -> Transfer -> Science -> Transfer -> Standby;
* [FM] ground-controlled regime: "autonomous transitions between them are prohibited".
"""
from __future__ import annotations

import itertools

import pytest

from visors_logic import GroundCommand, StepInputs

from spec_helpers import healthy_statuses

MODES = ("preliminary_operations", "standby", "transfer", "science", "safe", "escape")
REGIMES = ("ground_controlled", "autonomous_nominal", "autonomous_offnominal")
AUTONOMOUS_REGIMES = REGIMES[1:]
ROLES = ("active", "passive")
STATUSES = healthy_statuses()


def valuations(spec):
    """Every valuation of the spec's mode variables (they are bool or enum)."""
    domains = []
    for v in spec.variables:
        if v.type.kind == "bool":
            domains.append((False, True))
        else:
            assert v.type.kind == "enum", v
            domains.append(v.type.values)
    return list(itertools.product(*domains))


def autonomous_triggers(spec):
    return [t.id for t in spec.triggers if t.source == "autonomous"]


def ground_triggers(spec):
    return [t.id for t in spec.triggers if t.source == "ground"]


def var(spec, variables, name):
    return variables[[v.id for v in spec.variables].index(name)]


def make_vars(spec, **values):
    return tuple(values.get(v.id, v.initial) for v in spec.variables)


def test_mode_vocabulary_is_the_papers(visors_spec):
    assert set(visors_spec.mode_ids) == set(MODES)
    assert set(visors_spec.regime_ids) == set(REGIMES)
    assert visors_spec.mode_initial == "preliminary_operations"   # [CONOPS] initial default mode
    assert visors_spec.boot_default_mode == "safe"                 # after commissioning


def all_autonomous_firings(runtime):
    spec = runtime.spec
    for mode, trigger, role, regime, variables in itertools.product(
            MODES, autonomous_triggers(spec), ROLES, REGIMES, valuations(spec)):
        yield (mode, trigger, role, regime, variables,
               runtime.modes.fire(mode, variables, trigger, "autonomous", role, regime, STATUSES))


def test_safe_is_left_autonomously_only_to_escape(runtime):
    seen = set()
    for mode, trigger, role, regime, variables, (after, _, _taken) in all_autonomous_firings(runtime):
        if mode == "safe":
            assert after in ("safe", "escape"), (trigger, role, regime, variables, after)
            seen.add(after)
    assert seen == {"safe", "escape"}   # Escape from Safe is reachable autonomously


def test_preliminary_operations_to_standby_only_by_command(runtime):
    for mode, trigger, _role, _regime, _variables, (after, _, _) in all_autonomous_firings(runtime):
        if mode == "preliminary_operations":
            assert after != "standby", trigger
    after, _, taken = runtime.modes.fire("preliminary_operations", make_vars(runtime.spec),
                                         "cmd_formation_acquired", "ground", "passive",
                                         "ground_controlled", STATUSES)
    assert after == "standby" and taken is not None


def test_standby_to_transfer_only_by_command(runtime):
    for mode, trigger, _role, _regime, _variables, (after, _, _) in all_autonomous_firings(runtime):
        if mode == "standby":
            assert after != "transfer", trigger
    for regime in REGIMES:
        after, variables, _ = runtime.modes.fire("standby", make_vars(runtime.spec), "cmd_start_campaign",
                                                 "ground", "active", regime, STATUSES)
        assert after == "transfer"
        assert var(runtime.spec, variables, "transfer_target") == "science"


def test_safe_to_standby_only_by_command(runtime):
    for mode, _trigger, _role, _regime, _variables, (after, _, _) in all_autonomous_firings(runtime):
        if mode == "safe":
            assert after != "standby"
    for regime in REGIMES:
        after, _, _ = runtime.modes.fire("safe", make_vars(runtime.spec), "cmd_resume_standby",
                                         "ground", "passive", regime, STATUSES)
        assert after == "standby"


def test_ground_triggers_never_fire_as_autonomous(runtime):
    spec = runtime.spec
    for mode, trigger, role, regime, variables in itertools.product(
            MODES, ground_triggers(spec), ROLES, REGIMES, valuations(spec)):
        assert runtime.modes.fire(mode, variables, trigger, "autonomous", role, regime, STATUSES) == (
            mode, variables, None)


def test_autonomous_triggers_never_fire_as_ground_commands(runtime):
    spec = runtime.spec
    for mode, trigger, role, regime, variables in itertools.product(
            MODES, autonomous_triggers(spec), ROLES, REGIMES, valuations(spec)):
        assert runtime.modes.fire(mode, variables, trigger, "ground", role, regime, STATUSES) == (
            mode, variables, None)


@pytest.mark.parametrize("regime", AUTONOMOUS_REGIMES)
def test_safe_to_escape_only_without_a_cam_in_the_episode(runtime, regime):
    spec = runtime.spec
    for role in ROLES:
        after, variables, _ = runtime.modes.fire("safe", make_vars(spec, cam_done=False), "fr_escape",
                                                 "autonomous", role, regime, STATUSES)
        assert after == "escape"
        assert var(spec, variables, "cam_done") is True
        after, _, taken = runtime.modes.fire("safe", make_vars(spec, cam_done=True), "fr_escape",
                                             "autonomous", role, regime, STATUSES)
        assert after == "safe" and taken is None


def test_no_autonomous_escape_after_a_cam_from_any_mode(runtime):
    for mode, trigger, _role, _regime, variables, (after, _, _) in all_autonomous_firings(runtime):
        if var(runtime.spec, variables, "cam_done") and mode != "escape":
            assert after != "escape", (mode, trigger)


@pytest.mark.parametrize("regime", AUTONOMOUS_REGIMES)
def test_escape_back_to_safe_on_cam_complete(runtime, regime):
    for variables in valuations(runtime.spec):
        after, _, _ = runtime.modes.fire("escape", variables, "cam_complete", "autonomous",
                                         "active", regime, STATUSES)
        assert after == "safe"


def test_nominal_flow_in_autonomous_nominal(runtime):
    spec = runtime.spec
    regime = "autonomous_nominal"
    mode, variables = "standby", make_vars(spec)
    path = [mode]
    for trigger, origin in [("cmd_start_campaign", "ground"), ("orbit_reached", "autonomous"),
                            ("campaign_complete", "autonomous"), ("orbit_reached", "autonomous")]:
        mode, variables, taken = runtime.modes.fire(mode, variables, trigger, origin, "active",
                                                    regime, STATUSES)
        assert taken is not None, trigger
        path.append(mode)
    assert path == ["standby", "transfer", "science", "transfer", "standby"]


def test_early_exit_from_science_goes_back_to_standby(runtime):
    """[CONOPS]: a ground command to exit Science early -> Transfer -> return to Standby."""
    spec = runtime.spec
    mode, variables, _ = runtime.modes.fire("science", make_vars(spec, transfer_target="science"),
                                            "cmd_end_science", "ground", "active", "autonomous_nominal", STATUSES)
    assert mode == "transfer"
    mode, variables, _ = runtime.modes.fire(mode, variables, "orbit_reached", "autonomous", "active",
                                            "autonomous_nominal", STATUSES)
    assert mode == "standby"


@pytest.mark.parametrize("trigger", ["orbit_reached", "campaign_complete", "cam_complete",
                                     "fr_switch_to_safe", "fr_revert_to_standby", "fr_escape"])
def test_no_autonomous_mode_change_in_ground_controlled(runtime, trigger):
    spec = runtime.spec
    assert trigger in autonomous_triggers(spec)
    for mode, role, variables in itertools.product(MODES, ROLES, valuations(spec)):
        assert runtime.modes.fire(mode, variables, trigger, "autonomous", role,
                                  "ground_controlled", STATUSES) == (mode, variables, None)


def test_every_autonomous_trigger_is_checked_in_ground_controlled(runtime):
    for mode, trigger, _role, regime, variables, result in all_autonomous_firings(runtime):
        if regime == "ground_controlled":
            assert result == (mode, variables, None), (mode, trigger)


@pytest.mark.parametrize("regime", REGIMES)
def test_ground_may_command_any_mode_from_any_mode(runtime, regime):
    spec = runtime.spec
    for source, target, role, variables in itertools.product(MODES, MODES, ROLES, valuations(spec)):
        if source == target:
            continue
        after, _, taken = runtime.modes.fire(source, variables, f"cmd_mode_{target}", "ground",
                                             role, regime, STATUSES)
        assert after == target and taken is not None, (source, target)


# ------------------------------------------------------------------ the same through Runtime.step

def up(runtime, mode="standby", regime="autonomous_nominal", role="active", **variables):
    """A member with its software running in FRP."""
    state = runtime.initial_state()
    return state.evolve(bus=runtime.spec.bus.hosts_software, app_running=True, mode=mode,
                        regime=regime, role=role, variables=make_vars(runtime.spec, **variables))


def step(runtime, state, statuses=None, changed=False, events=(), ground=()):
    return runtime.step(state, StepInputs(dict(statuses or STATUSES), changed, tuple(events),
                                          tuple(ground)))


def test_step_events_in_ground_controlled_change_nothing(runtime):
    for mode in MODES:
        state = up(runtime, mode=mode, regime="ground_controlled")
        for event in autonomous_triggers(runtime.spec):
            after, out = step(runtime, state, events=[event])
            assert after.mode == mode, (mode, event)


def test_step_faults_in_ground_controlled_change_no_mode(runtime):
    for mode in MODES:
        state = up(runtime, mode=mode, regime="ground_controlled")
        for bad in [dict(STATUSES, isl_connected=False), dict(STATUSES, collision_risk=True),
                    dict(STATUSES, maneuver_planning_local=False, maneuver_planning_remote=False),
                    dict(STATUSES, prop_hw_error=True)]:
            after, out = step(runtime, state, bad, changed=True)
            assert (after.mode, after.role, after.regime) == (mode, "active", "ground_controlled")
            assert out.decision is None or out.decision.level is None


def test_step_nominal_flow(runtime):
    state = up(runtime, mode="standby")
    state, _ = step(runtime, state, ground=[GroundCommand("mode", "cmd_start_campaign")])
    assert state.mode == "transfer"
    state, _ = step(runtime, state, events=["orbit_reached"])
    assert state.mode == "science"
    state, _ = step(runtime, state, events=["campaign_complete"])
    assert state.mode == "transfer"
    state, _ = step(runtime, state, events=["orbit_reached"])
    assert state.mode == "standby"
    # and nothing autonomous moves Standby on to Transfer
    for event in autonomous_triggers(runtime.spec):
        if event.startswith("fr_"):
            continue
        after, _ = step(runtime, state, events=[event])
        assert after.mode == "standby"


def test_step_safe_left_only_by_ground_or_escape(runtime):
    state = up(runtime, mode="safe", regime="autonomous_offnominal")
    for event in autonomous_triggers(runtime.spec):
        after, _ = step(runtime, state, events=[event])
        assert after.mode in ("safe", "escape")
    # FR faults of every L2 row do not take a member out of Safe
    for name in ("fsw_app_remote", "isl_connected", "maneuver_planning_local", "maneuver_execution_remote"):
        after, _ = step(runtime, state, dict(STATUSES, **{name: False}), changed=True)
        assert after.mode == "safe", name
    after, _ = step(runtime, state, ground=[GroundCommand("mode", "cmd_resume_standby")])
    assert after.mode == "standby"


def test_step_one_cam_per_episode(runtime):
    state = up(runtime, mode="safe", regime="autonomous_offnominal")
    risk = dict(STATUSES, collision_risk=True)
    state, out = step(runtime, state, risk, changed=True)
    assert out.decision.level == "L3" and state.mode == "escape"
    state, _ = step(runtime, state, risk, events=["cam_complete"])
    assert state.mode == "safe"
    state, _ = step(runtime, state, STATUSES, changed=True)     # risk clears
    state, out = step(runtime, state, risk, changed=True)         # and comes back
    assert out.decision is not None and out.decision.level == "L3"
    assert state.mode == "safe"                                   # no second Escape
    # ground takes back control (ends the episode) and later hands autonomy back
    state, _ = step(runtime, state, ground=[GroundCommand("regime", "cmd_regime_ground_controlled")])
    assert state.regime == "ground_controlled"
    state, _ = step(runtime, state, ground=[GroundCommand("regime", "cmd_regime_autonomous_nominal")])
    state, out = step(runtime, state, risk, changed=True)
    assert state.mode == "escape"                                 # a new episode allows one CAM


@pytest.mark.parametrize("regime", REGIMES)
def test_step_ground_commands_any_mode(runtime, regime):
    for source, target in itertools.product(MODES, MODES):
        if source == target:
            continue
        state = up(runtime, mode=source, regime=regime)
        after, _ = step(runtime, state, ground=[GroundCommand("mode", f"cmd_mode_{target}")])
        assert after.mode == target, (source, target)


def test_unknown_trigger_is_an_error(runtime):
    with pytest.raises(KeyError):
        runtime.modes.fire("standby", make_vars(runtime.spec), "cmd_warp", "ground", "active",
                           "autonomous_nominal", STATUSES)


# ------------------------------------------------------------------ episodes of the off-nominal regime

def test_offnominal_gate_and_episode_reset(runtime):
    """[FM] Operating Regimes: in the off-nominal regime a new fault gets a response only if it
    is considered a "higher priority" fault (strictly higher, fault_response.yaml); the episode
    ends on entry to the ground-controlled regime."""
    state = up(runtime, mode="science", regime="autonomous_nominal", role="active")
    state, out = step(runtime, state, dict(STATUSES, isl_connected=False), changed=True)
    assert out.decision.rule == "l2.row2" and state.regime == "autonomous_offnominal"
    first = state.episode_priority
    assert first >= 0
    # a lesser formation fault in the same episode is held back: no role handed over
    state2, out = step(runtime, state, dict(STATUSES, maneuver_planning_local=False), changed=True)
    assert out.decision.level is None and out.decision.gated
    assert state2.role == "active" and state2.epoch == state.epoch
    # a collision risk always gets its response (L3 ranks highest)
    state3, out = step(runtime, state, dict(STATUSES, collision_risk=True), changed=True)
    assert out.decision.level == "L3" and state3.mode == "escape"
    assert state3.episode_priority > first
    # ground takes back control: the episode's priority and CAM flag are reset
    state4, _ = step(runtime, state3, ground=[GroundCommand("regime", "cmd_regime_ground_controlled")])
    assert state4.episode_priority == -1
    assert var(runtime.spec, state3.variables, "cam_done") is True
    assert var(runtime.spec, state4.variables, "cam_done") is False   # a new episode may fly a CAM
    state5, _ = step(runtime, state4, ground=[GroundCommand("regime", "cmd_regime_autonomous_nominal"),
                                              GroundCommand("mode", "cmd_mode_science")])
    state6, out = step(runtime, state5, dict(STATUSES, isl_connected=False), changed=True)
    assert out.decision.rule == "l2.row2" and state6.episode_priority == first
    # a fault of the same rank in the same episode is not "higher priority": held back
    state7, out = step(runtime, state6, dict(STATUSES, fsw_app_remote=False), changed=True)
    assert out.decision.level is None and out.decision.gated and out.decision.rule == "l2.row3"


def test_l3_after_a_cam_degrades_to_safe(runtime):
    """After one CAM in the episode Escape is prevented ([FM]); the L3 response then safes the
    spacecraft instead (spec DECISION in fault_response.yaml)."""
    for mode in ("standby", "transfer", "science"):
        state = up(runtime, mode=mode, regime="autonomous_offnominal", cam_done=True)
        after, out = step(runtime, state, dict(STATUSES, collision_risk=True), changed=True)
        assert out.decision.level == "L3"
        assert after.mode == "safe", mode
        assert not runtime.maneuvering(after)
