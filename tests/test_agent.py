"""Two Agents (DSC and OSC) wired by hand over an ISL, against the FM paper's principles.

Facts used ([FM] Table 2 and text):
* principle 5: only an active member delegates, and it demotes itself before promoting the
  other - so the two are never active at once;
* principle 4 / Figure 13 row 2: a link blackout switches no role (both assume responsibility),
  the active "cautiously" increases separation (Revert to Standby);
* Figure 13 rows 5/6 are mirror images: the member with the capability the other lacks becomes
  active (send on the failing active, receive on the healthy passive);
* L1: SW error -> power cycle, at most "a few" times per off-nominal episode, "counter is reset
  upon entry into the ground-controlled regime";
* L3: imminent collision -> CAM and Escape; after one CAM no further autonomous Escape;
* an FSW assert sends an emergency shutdown message to the remote before the app stops.
Persistence thresholds the papers do not give (marked ASSUMPTION in the spec) are not hard-coded
here: the harness ticks until the diagnosis appears, within a bound.
"""
from __future__ import annotations

from visors_logic import Agent, GroundCommand
from visors_logic.runtime.messages import RoleSwitchCommand, ShutdownNotice, StateOfHealth

IDS = ("dsc", "osc")
OTHER = {"dsc": "osc", "osc": "dsc"}
RISK_NONE = 1.0e9      # GNC-046 service: no risk within 24 h
RISK_NOW = 60.0        # a predicted violation one minute from now


class Formation:
    """Two agents, a clock at 1 Hz and a link that delivers each message at the next tick."""

    def __init__(self, runtime):
        self.runtime = runtime
        self.agents = {sc: Agent(runtime, sc) for sc in IDS}
        self.t = 0.0
        self.pending = {sc: [] for sc in IDS}
        self.link = True            # False: every message is lost (a blackout)
        self.outs = {}
        self.role_history = []

    @property
    def dsc(self):
        return self.agents["dsc"]

    @property
    def osc(self):
        return self.agents["osc"]

    def tick(self, telemetry=None, ground=None, events=None, bus_event=None, inject=None,
             bus_warning=()):
        telemetry, ground, events = telemetry or {}, ground or {}, events or {}
        bus_event, inject = bus_event or {}, inject or {}
        outs = {}
        for sc, agent in self.agents.items():
            inbox = self.pending[sc] + list(inject.get(sc, ()))
            self.pending[sc] = []
            outs[sc] = agent.tick(self.t, telemetry.get(sc), inbox, events.get(sc, ()),
                                  ground.get(sc, ()), bus_event.get(sc), sc in bus_warning)
        if self.link:
            for sc, out in outs.items():
                self.pending[OTHER[sc]].extend(out.messages)
        self.outs = outs
        self.t += 1.0
        roles = tuple(self.agents[sc].state.role for sc in IDS)
        self.role_history.append(roles)
        # principle 5: never both active, never both maneuvering, at any tick
        assert roles != ("active", "active"), f"both active at t={self.t - 1}"
        assert not (self.dsc.maneuvering and self.osc.maneuvering), f"both maneuvering at t={self.t - 1}"
        return outs

    def run(self, seconds, **kwargs):
        for _ in range(int(seconds)):
            self.tick(**kwargs)

    def until(self, predicate, limit=600, **kwargs):
        """Tick until ``predicate(outs)`` holds; return the number of ticks it took."""
        for n in range(1, limit + 1):
            outs = self.tick(**kwargs)
            if predicate(outs):
                return n
        raise AssertionError(f"condition not reached within {limit} s")

    def both(self, *commands):
        return {sc: list(commands) for sc in IDS}


def bring_up(runtime, science=False):
    """Deploy, enter FRP, set roles (DSC active) with an epoch, commission to Standby, go
    autonomous nominal - as the ground would."""
    f = Formation(runtime)
    f.tick(bus_event={sc: "deployed" for sc in IDS})
    assert all(a.state.bus == "sun_point" for a in f.agents.values())
    f.tick(ground=f.both(GroundCommand("bus", "cmd_enter_frp")))
    for a in f.agents.values():
        assert a.state.app_running and a.state.bus == "fine_reference_point"
        assert a.state.mode == "preliminary_operations" and a.state.regime == "ground_controlled"
    f.tick(ground={"dsc": [GroundCommand("role", "active", 1)], "osc": [GroundCommand("role", "passive", 1)]})
    f.tick(ground=f.both(GroundCommand("mode", "cmd_formation_acquired")))
    f.tick(ground=f.both(GroundCommand("regime", "cmd_regime_autonomous_nominal")))
    f.run(5)
    for sc, role in (("dsc", "active"), ("osc", "passive")):
        s = f.agents[sc].state
        assert (s.role, s.mode, s.regime, s.epoch) == (role, "standby", "autonomous_nominal", 1)
    if science:
        f.tick(ground=f.both(GroundCommand("mode", "cmd_start_campaign")))
        f.tick(events={sc: ["orbit_reached"] for sc in IDS})
        assert all(a.state.mode == "science" for a in f.agents.values())
        f.run(3)
    # a healthy formation makes no decision at all
    assert all(out.decision is None or out.decision.level is None for out in f.outs.values())
    return f


def messages(out, kind):
    return [m for m in out.messages if isinstance(m, kind)]


def test_bring_up_exchanges_state_of_health(runtime):
    f = bring_up(runtime)
    for sc in IDS:
        soh = messages(f.outs[sc], StateOfHealth)
        assert len(soh) == 1 and soh[0].sender == sc
        assert f.agents[sc].statuses["isl_connected"] is True


# ------------------------------------------------------------------ (a) FSW assert

def test_fsw_assert_on_active_delegates_through_shutdown_notice(runtime):
    f = bring_up(runtime, science=True)
    outs = f.tick(telemetry={"dsc": {"fsw_assert": True}})
    notices = messages(outs["dsc"], ShutdownNotice)
    assert len(notices) == 1 and notices[0].delegate is True
    assert notices[0].epoch == 2                     # the next epoch after the ground's 1
    # demote before promote: the dying DSC is passive and stopped, the OSC not yet active
    assert not f.dsc.state.app_running and f.dsc.state.role == "passive"
    assert f.osc.state.role == "passive"
    f.tick()
    assert f.osc.state.role == "active" and f.osc.state.epoch == 2
    assert f.osc.state.regime == "autonomous_offnominal"
    # row 3 "110----" for the OSC: revert to Standby (Science -> Transfer towards Standby)
    assert f.osc.statuses["fsw_app_remote"] is False and f.osc.statuses["isl_connected"] is True
    assert f.outs["osc"].decision.rule == "l2.row3"
    assert f.osc.state.mode == "transfer"
    # the 2-minute silence then reads as row 2; nothing the first response did is undone
    f.run(200)
    assert f.osc.statuses["isl_connected"] is False
    assert f.osc.state.role == "active"
    assert ("active", "active") not in f.role_history
    assert f.role_history[-1] == ("passive", "active")
    # the ground restarts DSC's software (out of FRP and back in): it boots passive, and its
    # first messages clear the shutdown notice on OSC (the assert itself is over)
    f.tick(ground={"dsc": [GroundCommand("bus", "cmd_exit_frp")]}, telemetry={"dsc": {"fsw_assert": False}})
    f.tick(ground={"dsc": [GroundCommand("bus", "cmd_enter_frp")]})
    assert f.dsc.state.app_running and f.dsc.state.role == "passive" and f.dsc.state.epoch == 2
    f.run(3)
    assert f.osc.statuses["fsw_app_remote"] is True and f.osc.statuses["isl_connected"] is True
    assert f.osc.state.role == "active"


def test_fsw_assert_on_passive_hands_over_nothing(runtime):
    f = bring_up(runtime)
    outs = f.tick(telemetry={"osc": {"fsw_assert": True}})
    notice = messages(outs["osc"], ShutdownNotice)
    assert len(notice) == 1 and notice[0].delegate is False
    f.run(3)
    assert f.dsc.state.role == "active"          # the active keeps its role (row 3, no switch)
    assert f.outs["dsc"].decision is None or f.outs["dsc"].decision.role_response != "send_switch"


def test_bus_exit_with_warning_delegates(runtime):
    """A bus exit from FRP with a ~5 min warning ([CONOPS]) lets the active delegate first."""
    f = bring_up(runtime)
    outs = f.tick(bus_warning=("dsc",))
    notice = messages(outs["dsc"], ShutdownNotice)
    assert len(notice) == 1 and notice[0].delegate
    assert f.dsc.state.role == "passive" and not f.dsc.state.app_running
    f.tick(bus_event={"dsc": "bus_fault"})
    assert f.dsc.state.bus == "sun_point"
    assert f.osc.state.role == "active"
    # no autonomous way back into FRP: the bus stays out until the ground commands it
    f.run(10, bus_event={"dsc": "recharged"})
    assert f.dsc.state.bus == "sun_point" and not f.dsc.state.app_running
    f.tick(ground={"dsc": [GroundCommand("bus", "cmd_enter_frp")]})
    assert f.dsc.state.app_running and f.dsc.state.role == "passive"
    assert f.dsc.state.regime == "ground_controlled"


def test_sudden_bus_exit_of_active_leaves_no_active(runtime):
    """[FM] FMECA #13: a sudden FRP exit on the active - no warning, no notice. The passive
    must not promote itself on silence (principle 4); the formation ends passive-passive."""
    f = bring_up(runtime)
    outs = f.tick(bus_event={"dsc": "bus_fault"})
    assert messages(outs["dsc"], ShutdownNotice) == []
    assert not f.dsc.state.app_running
    f.run(300)
    assert f.osc.state.role == "passive"
    assert f.osc.statuses["isl_connected"] is False


# ------------------------------------------------------------------ (b) stale / duplicated commands

def fail_planning(f, sc):
    """Make ``sc``'s guidance fail until its FR acts; return the ticks it took."""
    return f.until(lambda outs: outs[sc].decision is not None and outs[sc].decision.level is not None,
                   telemetry={sc: {"planner_ok": False}})


def test_duplicated_role_switch_is_refused(runtime):
    f = bring_up(runtime)
    fail_planning(f, "dsc")
    cmd = messages(f.outs["dsc"], RoleSwitchCommand)
    assert len(cmd) == 1
    # the link duplicates the command: two copies arrive in the same tick
    f.pending["osc"].append(cmd[0])
    f.tick()
    assert f.osc.state.role == "active" and f.osc.state.epoch == cmd[0].epoch
    # and the same command replayed later changes nothing
    f.tick(inject={"osc": [cmd[0]]})
    assert f.osc.state.role == "active" and f.dsc.state.role == "passive"


def test_stale_role_switch_replayed_after_ground_reset_is_refused(runtime):
    f = bring_up(runtime)
    fail_planning(f, "dsc")
    old = messages(f.outs["dsc"], RoleSwitchCommand)[0]
    f.tick()
    assert f.osc.state.role == "active"
    # the ground takes back control, repairs DSC, re-assigns roles with a fresh epoch and
    # returns the formation to autonomy (assumption ground.role_epoch_fresh)
    f.tick(telemetry={"dsc": {"planner_ok": True}},
           ground=f.both(GroundCommand("regime", "cmd_regime_ground_controlled")))
    f.tick(ground={"dsc": [GroundCommand("role", "active", 10)],
                   "osc": [GroundCommand("role", "passive", 10)]})
    f.tick(ground=f.both(GroundCommand("regime", "cmd_regime_autonomous_nominal")))
    f.run(70)
    assert (f.dsc.state.role, f.osc.state.role) == ("active", "passive")
    assert f.osc.statuses["maneuver_planning_local"] and f.osc.state.regime == "autonomous_nominal"
    # OSC is passive, healthy and autonomous, so only the epoch can refuse the old command
    f.tick(inject={"osc": [old]})
    assert f.osc.state.role == "passive"
    assert any("stale epoch" in line for line in f.outs["osc"].log)


def test_equal_epoch_is_stale(runtime):
    f = bring_up(runtime)
    f.tick(inject={"osc": [RoleSwitchCommand("dsc", 1)]})      # the ground's epoch is 1
    assert f.osc.state.role == "passive"
    f.tick(inject={"osc": [RoleSwitchCommand("dsc", 0)]})
    assert f.osc.state.role == "passive"


# ------------------------------------------------------------------ (c) maneuver planning failure

def test_planning_failure_on_active_swaps_roles(runtime):
    f = bring_up(runtime)
    fail_planning(f, "dsc")
    d = f.outs["dsc"].decision
    # DSC sees its own planning down and the remote's working: row 6 "11101--", SendSwitch
    assert (d.level, d.rule, d.role_response, d.mode_response) == (
        "L2", "l2.row6", "send_switch", "no_mode_switch")
    assert f.dsc.state.role == "passive"                 # demoted in the same step
    assert f.osc.state.role == "passive"                 # not yet promoted
    cmd = messages(f.outs["dsc"], RoleSwitchCommand)
    assert len(cmd) == 1 and cmd[0].epoch == f.dsc.state.epoch == 2
    f.tick()
    # OSC sees the mirror, row 5 "11110--", RecvSwitch: it promotes on the received command
    assert f.osc.state.role == "active" and f.osc.state.epoch == 2
    assert f.osc.statuses["maneuver_planning_remote"] is False
    f.run(30)
    assert (f.dsc.state.role, f.osc.state.role) == ("passive", "active")
    assert f.dsc.state.regime == f.osc.state.regime == "autonomous_offnominal"
    assert f.dsc.state.mode == f.osc.state.mode == "standby"     # no mode switch


def test_passive_does_not_promote_without_the_command(runtime):
    """Losing the command on the link leaves both passive (a safe outcome), never both active."""
    f = bring_up(runtime)
    fail_planning(f, "dsc")
    f.pending["osc"] = [m for m in f.pending["osc"] if not isinstance(m, RoleSwitchCommand)]
    f.run(30)
    assert (f.dsc.state.role, f.osc.state.role) == ("passive", "passive")


def test_unhealthy_passive_refuses_the_role(runtime):
    """Principles 1/3: only a healthy member assumes responsibility."""
    f = bring_up(runtime)
    f.until(lambda outs: f.osc.statuses["maneuver_planning_local"] is False,
            telemetry={"osc": {"planner_ok": False}})
    f.run(2)
    f.tick(inject={"osc": [RoleSwitchCommand("dsc", 5)]})
    assert f.osc.state.role == "passive"


# ------------------------------------------------------------------ (d) sudden silence

def test_sudden_silence_switches_no_role(runtime):
    f = bring_up(runtime, science=True)
    start = len(f.role_history)
    f.link = False
    f.tick()                   # the messages sent just before the blackout still arrive here
    last_heard = f.t - 1
    f.until(lambda outs: not f.dsc.statuses["isl_connected"] or not f.osc.statuses["isl_connected"])
    # disconnected exactly when the silence exceeds 2 minutes ([FM] Table 3), on both sides
    assert f.t - 1 - last_heard == 121
    assert not f.dsc.statuses["isl_connected"] and not f.osc.statuses["isl_connected"]
    for sc in IDS:
        d = f.outs[sc].decision
        assert (d.level, d.rule, d.role_response, d.mode_response) == (
            "L2", "l2.row2", "no_switch", "revert_to_standby")
        assert messages(f.outs[sc], RoleSwitchCommand) == []
    f.run(300)
    assert (f.dsc.state.role, f.osc.state.role) == ("active", "passive")
    assert f.dsc.state.mode == f.osc.state.mode == "transfer"     # heading back to Standby
    assert f.dsc.state.variables[[v.id for v in runtime.spec.variables].index("transfer_target")] == "standby"
    assert set(f.role_history[start:]) == {("active", "passive")}


def test_short_outage_changes_nothing(runtime):
    f = bring_up(runtime)
    f.link = False
    f.run(100)
    f.link = True
    f.run(10)
    assert (f.dsc.state.role, f.osc.state.role) == ("active", "passive")
    assert f.dsc.state.regime == "autonomous_nominal"


# ------------------------------------------------------------------ (e) L1 power cycles

def prop_index(runtime):
    return list(runtime.subsystems).index("prop")


def hang_prop(f, sc):
    """Hang the prop controller (no heartbeat) until FD diagnoses a prop SW error."""
    f.until(lambda outs: f.agents[sc].statuses["prop_sw_error"], telemetry={sc: {"prop_heartbeat_age_s": 1000.0}})
    return f.outs[sc].decision


def recover_prop(f, sc):
    f.tick(telemetry={sc: {"prop_heartbeat_age_s": 0.0}})
    assert not f.agents[sc].statuses["prop_sw_error"]


def _at_least(runtime):
    """The same spec with the ``offnominal_gate: at_least`` option (equal priorities answered)."""
    import dataclasses

    from visors_logic import Runtime
    spec = runtime.spec
    fr = dataclasses.replace(spec.fault_response, offnominal_gate="at_least")
    return Runtime(dataclasses.replace(spec, fault_response=fr))


def test_prop_sw_error_power_cycled_once_per_episode_by_default(runtime):
    """[FM] Operating Regimes: a later anomaly gets a response only "if it is considered a
    'higher priority' fault". All L1 rules share one priority, so with the default gate the
    recurring SW error is not power cycled a second time in the episode."""
    assert runtime.spec.fault_response.offnominal_gate == "higher"
    f = bring_up(runtime)
    p = prop_index(runtime)
    d = hang_prop(f, "dsc")
    assert (d.level, d.subsystem_action) == ("L1", ("prop", "power_cycle"))
    recover_prop(f, "dsc")
    d = hang_prop(f, "dsc")
    assert d.level is None and d.gated and d.subsystem_action == ("prop", "power_cycle")
    assert f.dsc.state.power_cycles[p] == 1


def test_prop_sw_error_power_cycled_at_most_limit_times(runtime):
    """[FM] "a subsystem is never power cycled more than a few times (counter is reset upon
    entry into the ground-controlled regime)". Repeated power cycles in one episode need the
    ``at_least`` gate (see the test above for the default)."""
    runtime = _at_least(runtime)
    limit = runtime.spec.fault_response.l1.power_cycle_limit
    assert 1 <= limit <= 5                                   # "a few times"
    f = bring_up(runtime)
    p = prop_index(runtime)
    for n in range(1, limit + 1):
        d = hang_prop(f, "dsc")
        assert (d.level, d.subsystem_action) == ("L1", ("prop", "power_cycle")), n
        assert f.dsc.state.power_cycles[p] == n
        assert f.dsc.state.regime == "autonomous_offnominal"
        recover_prop(f, "dsc")
    # the fault comes back once more: no power cycle left
    d = hang_prop(f, "dsc")
    assert d is None or d.level != "L1"
    assert f.dsc.state.power_cycles[p] == limit
    # left unresolved, it escalates to L2 once maneuver execution is diagnosed lost: the
    # active hands its role over (row 9 "1111101")
    f.until(lambda outs: outs["dsc"].decision is not None and outs["dsc"].decision.level == "L2")
    assert f.outs["dsc"].decision.role_response == "send_switch"
    assert f.dsc.state.power_cycles[p] == limit
    f.run(2)
    assert (f.dsc.state.role, f.osc.state.role) == ("passive", "active")

    # entering the ground-controlled regime resets the counter
    f.tick(ground=f.both(GroundCommand("regime", "cmd_regime_ground_controlled")))
    assert f.dsc.state.power_cycles == (0,) * len(runtime.subsystems)
    # no power cycling in the ground-controlled regime at all
    recover_prop(f, "dsc")
    assert hang_prop(f, "dsc") is None or f.outs["dsc"].decision.level is None
    assert f.dsc.state.power_cycles[p] == 0
    recover_prop(f, "dsc")
    # back in autonomy, a new episode has the full budget again
    f.tick(ground={"dsc": [GroundCommand("role", "active", 20)], "osc": [GroundCommand("role", "passive", 20)]})
    f.tick(ground=f.both(GroundCommand("regime", "cmd_regime_autonomous_nominal")))
    f.run(130)
    d = hang_prop(f, "dsc")
    assert (d.level, d.subsystem_action) == ("L1", ("prop", "power_cycle"))
    assert f.dsc.state.power_cycles[p] == 1


def test_hw_error_turns_subsystem_off(runtime):
    f = bring_up(runtime)
    f.until(lambda outs: f.osc.statuses["prop_hw_error"], telemetry={"osc": {"prop_temperature_c": 70.0}})
    d = f.outs["osc"].decision
    assert (d.level, d.subsystem_action) == ("L1", ("prop", "turn_off"))
    assert f.osc.state.subsystem_on[prop_index(runtime)] is False


# ------------------------------------------------------------------ (f) collision risk

def test_collision_risk_active_escapes_passive_safes_one_cam(runtime):
    f = bring_up(runtime, science=True)
    risk = {sc: {"gnc_time_to_risk_s": RISK_NOW} for sc in IDS}
    f.tick(telemetry=risk)
    assert f.outs["dsc"].decision.level == "L3" and f.outs["osc"].decision.level == "L3"
    assert f.dsc.state.mode == "escape" and f.dsc.maneuvering        # the active flies the CAM
    assert f.osc.state.mode == "safe" and not f.osc.maneuvering      # the passive never maneuvers
    assert f.dsc.state.regime == f.osc.state.regime == "autonomous_offnominal"
    f.run(20)
    f.tick(events={"dsc": ["cam_complete"]})
    assert f.dsc.state.mode == "safe" and not f.dsc.maneuvering
    # the risk clears and then comes back in the same episode: no second Escape
    f.tick(telemetry={sc: {"gnc_time_to_risk_s": RISK_NONE} for sc in IDS})
    f.run(5)
    f.tick(telemetry=risk)
    assert f.outs["dsc"].decision.level == "L3"
    assert f.dsc.state.mode == "safe" and f.osc.state.mode == "safe"
    f.run(30)
    assert not f.dsc.maneuvering and not f.osc.maneuvering
    assert f.dsc.state.mode == "safe"


def test_collision_risk_preempts_other_faults(runtime):
    """L3 first: with a prop HW error and a collision risk at once, the CAM is chosen."""
    f = bring_up(runtime)
    f.until(lambda outs: outs["dsc"].decision is not None and outs["dsc"].decision.level is not None,
            telemetry={"dsc": {"prop_temperature_c": 70.0, "gnc_time_to_risk_s": RISK_NOW}})
    assert f.outs["dsc"].decision.level == "L3"
    assert f.dsc.state.mode == "escape"


def test_isl_turned_off_by_l1_silences_the_member(runtime):
    """An ISL HW error turns the ISL off (L1); with no link the remote hears nothing and
    diagnoses a disconnection after 2 minutes - no role switch on either side."""
    monitor = next(m for m in runtime.spec.monitors if m.status == "isl_hw_error")
    cond = monitor.conditions[0]
    bad = float(cond.value) + (1.0 if cond.compare.startswith(">") else -1.0)
    f = bring_up(runtime)
    f.until(lambda outs: f.osc.statuses["isl_hw_error"], telemetry={"osc": {cond.channel: bad}})
    d = f.outs["osc"].decision
    assert (d.level, d.subsystem_action) == ("L1", ("isl", "turn_off"))
    isl = list(runtime.subsystems).index("isl")
    assert f.osc.state.subsystem_on[isl] is False
    f.tick()
    assert messages(f.outs["osc"], StateOfHealth) == []
    f.until(lambda outs: not f.dsc.statuses["isl_connected"], limit=200)
    assert f.outs["dsc"].decision.rule == "l2.row2"
    f.run(150)
    assert (f.dsc.state.role, f.osc.state.role) == ("active", "passive")
