"""Closed-loop formation simulation: the verified logic in the loop.

Both spacecraft run the real :class:`visors_logic.runtime.agent.Agent` at 1 Hz. Each second:

1. injected faults start or end (scenario timeline) and ground commands fall due;
2. each member's telemetry channels are derived from the simulation (prop temperature /
   pressure / heartbeat, ISL radio current, FSW assert, nav_converged, planner_ok and
   gnc_time_to_risk_s from the GNC-046 service); only channels whose value changed are written;
3. messages due on the simulated ISL (link.py) are delivered, GNC events of the previous
   second (orbit_reached, campaign_complete, cam_complete) are handed over, and both agents
   tick (bus_warning / bus_event on a bus exit from FRP);
4. a member whose agent says ``Runtime.maneuvering(state)`` (active role, maneuvering mode,
   app running) plans with its GNC stand-in and executes the burns that fall due, if its
   propulsion works; a member that is not maneuvering drops its plan;
5. GNC-046 is re-evaluated when its cache is stale (gnc.py), navigation covariance evolves,
   and transfer completion / campaign length / CAM completion generate the agents' events.

Dynamics (plant.py) are queried when the navigation filter takes a measurement (once a minute),
when GNC needs a model and at the end for the recorded history (vectorised). The GNC never sees
the plant's state directly: it works from its navigation filter's mean-ROE estimate (gnc.py).

The plant, the navigation filters and the telemetry derivation are the three seams of
interfaces.py (typing.Protocol): ``Simulation(..., plant=, navigation=, telemetry=)`` takes a
user's own. The engine names no mission id: modes, GNC events, subsystems and members come
from the spec's meanings (meanings.py). With event stepping (events.py, the default) the
agents are ticked only at the seconds where something can change them; the result is exactly
that of ticking them every second (tests/sim/test_events.py).
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..runtime.agent import Agent
from ..runtime.state import GroundCommand
from ..runtime.step import Runtime
from ..spec import ir
from . import gnc as G
from . import meanings as _meanings
from .interfaces import Dynamics, NavigationFactory, NavigationFilter, TelemetrySource, builtin_navigation
from .link import LINK_MISBEHAVIOUR, Link, LinkConfig
from .plant import chief_from_config, make_plant
from .scenario import Scenario

MEMBERS = ("dsc", "osc")  # the VISORS pair (kept for importers; the engine reads spec.spacecraft)
NAV_LINK_TIMEOUT_S = 10.0  # no remote GNSS data for this long: relative navigation degrades
# The [CONOPS] holding period and chief auto-switch buffer are timers whose end is an event of
# the spec (fault_response holding.event, auto_switch.buffer_event); the ConOps gives no length.
# ASSUMPTION: 60 s holding, 300 s buffer; a scenario's ``timers: {hold_s, buffer_s}`` overrides.
DEFAULT_TIMERS_S = {"hold_s": 60.0, "buffer_s": 300.0}


@dataclass
class MemberSim:
    id: str
    agent: Agent
    nav: NavigationFilter
    risk: G.CollisionRiskService
    guidance: G.Guidance
    faults: dict = field(default_factory=dict)      # active fault kind -> Fault
    events: list = field(default_factory=list)      # GNC events for the next tick
    last_rx: float = 0.0
    dv_total: float = 0.0
    dv_log: list = field(default_factory=list)      # (t, |dv|, purpose)
    burns_skipped: int = 0
    cams: int = 0
    written: dict = field(default_factory=dict)     # last value written per channel
    science_since: float | None = None
    campaign_sent: bool = False
    transfer_ctx: tuple = ()
    reached_sent: bool = False
    prop_cycles_seen: int = 0
    isl_cycles_seen: int = 0
    pending_bus: list = field(default_factory=list)  # (t, bus_event)
    timers: dict = field(default_factory=dict)  # FR timer event (hold/buffer) -> due time


@dataclass
class SimResult:
    scenario: Scenario
    times: np.ndarray
    rtn: np.ndarray
    roe: np.ndarray
    rn_sep: np.ndarray
    sigma: np.ndarray            # (K, 2) nav RN 1-sigma of dsc, osc
    timeline: list               # (t, member, bus, app_running, mode, role, regime)
    final: dict
    dv_log: dict
    dv_total: dict
    cams: dict
    both_active_s: float
    both_active_autonomous_s: float
    both_maneuvering_s: float
    role_switches: int
    events: list                 # (t, member, text)
    link_stats: dict
    risk_evaluations: dict
    wall_s: float
    a_m: float
    final_roe: np.ndarray
    period_s: float
    final_model: object = None   # the GNC's mean-element model at the end (final_roe's epoch)
    l2_rows: dict = field(default_factory=dict)  # member -> {"l2.rowN": first time fired}


class Simulation:
    """The closed loop of one scenario. ``plant``, ``navigation`` and ``telemetry`` replace the
    built-in dynamics, navigation filter and telemetry derivation with the user's own
    (interfaces.py: Dynamics, NavigationFactory, TelemetrySource); None: the built-ins (the
    scenario's ``dynamics:`` plant, gnc.Navigation, :meth:`fault_telemetry`)."""

    def __init__(self, scenario: Scenario, spec: ir.Spec, runtime: Runtime | None = None,
                 event_stepping: bool = True, plant: Dynamics | None = None,
                 navigation: NavigationFactory | None = None, telemetry: TelemetrySource | None = None):
        if plant is not None:
            import dataclasses
            scenario = dataclasses.replace(scenario, dynamics=str(getattr(plant, "kind", "user")))
        self.sc = scenario
        self.telemetry: TelemetrySource = telemetry if telemetry is not None else Simulation.fault_telemetry
        self.meanings = _meanings.of(spec)
        self.ids = self.meanings.members
        self.event_stepping = event_stepping
        self.spec = spec
        self.rt = runtime or Runtime(spec)
        rng = np.random.default_rng(scenario.seed)
        orbit = scenario.orbit
        self.chief = chief_from_config(float(orbit.get("altitude_km", 600.0)) * 1e3, orbit.get("inclination_deg"),
                                       float(orbit.get("eccentricity", 1e-3)))
        a = self.a = self.chief.a_m
        form = scenario.formation
        angle = math.radians(float(form.get("angle_deg", 90.0)))
        self.targets = {"standby": G.standby_roe(a, angle), "science": G.science_roe(a, angle)}
        kind = form.get("relative_orbit", "standby")
        roe0 = np.asarray(form["roe_m"], float) / a if kind == "custom" else self.targets[kind]
        j2, drag = bool(orbit.get("j2", True)), bool(orbit.get("drag", True))
        self.plant: Dynamics = plant if plant is not None else make_plant(
            scenario.dynamics, self.chief, roe0, tuple(float(scenario.ballistic[m]) for m in self.ids), j2, drag)
        model = self.plant.model_at(0.0)
        f = model.factors
        self.period = 2 * math.pi / (f.arg_latitude_rate if j2 else f.n)
        g = scenario.gnc
        gcfg_args: dict[str, Any] = {k: (int(v) if k in ("transfer_orbits", "science_orbits") else float(v))
                                     for k, v in g.items() if k in G.GuidanceConfig.__dataclass_fields__}
        gcfg = G.GuidanceConfig(**gcfg_args)
        ncfg = G.NavConfig(meas_sigma_m=float(g.get("nav_sigma_m", G.NavConfig.meas_sigma_m)),
                           meas_period_s=float(g.get("nav_meas_period_s", G.NavConfig.meas_period_s)),
                           accel_noise=float(g.get("nav_accel_noise", G.NavConfig.accel_noise)))
        rcfg = G.RiskConfig(period_s=float(g.get("risk_period_s", 600.0)), grid_s=float(g.get("risk_grid_s", 30.0)))
        self.gcfg, self.ncfg, self.rcfg = gcfg, ncfg, rcfg
        link = scenario.link
        outages = [(f_.at_s, f_.end_s) for f_ in scenario.faults if f_.what == "isl_outage"]
        self.link = Link(LinkConfig(float(link.get("latency_s", 1.0)), float(link.get("loss_probability", 0.0)),
                                    outages, **{k: float(v) for k, v in link.items() if k in LINK_MISBEHAVIOUR}),
                         self.ids, rng, allowed=spec.link, tick_s=spec.fd_period_s)
        self.rng = rng
        self.members: dict[str, MemberSim] = {}
        for m in self.ids:
            agent = Agent(self.rt, m, state=self._initial_state(scenario.spacecraft[m]))
            nav = (navigation or builtin_navigation)(m, ncfg, a, np.random.default_rng(rng.integers(1 << 32)),
                                                     self.plant.mean_roe(0.0), self.plant.model_at(0.0))
            self.members[m] = MemberSim(m, agent, nav,
                                        G.CollisionRiskService(rcfg), G.Guidance(gcfg, self._sign(m)))
        self.sub = {s: i for i, s in enumerate(self.rt.subsystems)}
        fr = spec.fault_response
        delays = {**DEFAULT_TIMERS_S, **scenario.timers}
        self.timer_delays = {}  # state flag -> (event, delay)
        if fr.holding is not None:
            self.timer_delays["holding"] = (fr.holding.event, float(delays["hold_s"]))
        if fr.auto_switch is not None:
            self.timer_delays["switch_pending"] = (fr.auto_switch.buffer_event, float(delays["buffer_s"]))

    def _initial_state(self, cfg: dict):
        rt, spec = self.rt, self.spec
        s = rt.initial_state()
        bus = cfg.get("bus", spec.bus.hosts_software)
        running = bool(cfg.get("app_running", bus == spec.bus.hosts_software))
        variables = list(s.variables)
        tv = self.meanings.transfer_target
        if tv is not None and "transfer_target" in cfg and tv in rt.var_index:
            variables[rt.var_index[tv]] = cfg["transfer_target"]
        return s.evolve(bus=bus, app_running=running, mode=cfg.get("mode", self.meanings.mode["standby"]),
                        role=cfg.get("role", rt.passive) if running else rt.passive,
                        regime=cfg.get("regime", self.meanings.nominal_regime), variables=tuple(variables),
                        epoch=int(cfg.get("epoch", 0)), commissioned=True)

    # ------------------------------------------------------------ meanings (meanings.py)
    def mode_meaning(self, st) -> str:
        """What the member's mode is to the GNC (standby, transfer, science, safe, escape, "")."""
        return self.meanings.meaning(st.mode)

    def target_meaning(self, st) -> str:
        """The meaning of a Transfer's target mode (standby when the spec has no target variable)."""
        tv = self.meanings.transfer_target
        if tv is None or tv not in self.rt.var_index:
            return "standby"
        value = str(st.variables[self.rt.var_index[tv]])  # an enum variable: its value is a mode id
        return self.meanings.meaning(value) or value

    def _sign(self, member: str) -> float:
        """+1 for the ROE's deputy, -1 for the reference (a reference burn changes the ROE by minus
        its GVE effect)."""
        return -1.0 if self.meanings.reference(member) else 1.0

    def _on(self, st, subsystem: str | None) -> bool:
        return st.subsystem_on[self.sub[subsystem]] if subsystem in self.sub else True

    # ------------------------------------------------------------ telemetry
    def _telemetry(self, ms: MemberSim, t: float) -> dict:
        """The channels whose value changed since the last write (written to the agent)."""
        values = self._telemetry_values(ms, t)
        w = ms.written
        changed = {k: v for k, v in values.items() if w.get(k) != v}
        w.update(changed)
        return changed

    def _telemetry_values(self, ms: MemberSim, t: float) -> dict:
        """Every simulated telemetry channel of a member at t (pure: no side effect), from the
        telemetry source (interfaces.TelemetrySource; default fault_telemetry)."""
        return dict(self.telemetry(self, ms, t))

    def fault_telemetry(self, ms: MemberSim, t: float) -> dict:
        """The built-in telemetry source: the channels derived from the injected faults, the
        subsystems' power and the GNC-046 service (the scenario fault kinds, scenario.py)."""
        f = ms.faults
        st = ms.agent.state
        prop_on = self._on(st, self.meanings.prop_subsystem)
        isl_on = self._on(st, self.meanings.link_subsystem)
        values = {
            "prop_temperature_c": 60.0 if ("prop_hw" in f and prop_on) else 20.0,
            "prop_heartbeat_age_s": (t - f["prop_sw"].at_s) if ("prop_sw" in f and prop_on) else 0.0,
            "isl_radio_current_a": (2.0 if ("isl_hw" in f and f["isl_hw"].signature == "overcurrent") else 0.4)
            if isl_on else 0.0,
            "fsw_assert": "fsw_assert" in f,
            "nav_converged": "nav_diverged" not in f,
            "planner_ok": "planner_fail" not in f,
            "adcs_pointing_error_deg": f["adcs_pointing"].value if "adcs_pointing" in f else 0.1,
        }
        if "collision_risk_forced" in f:
            values["gnc_time_to_risk_s"] = f["collision_risk_forced"].value
        else:
            values["gnc_time_to_risk_s"] = ms.risk.value(t)
        return values

    def _radio_ok(self, ms: MemberSim) -> bool:
        st = ms.agent.state
        isl_on = self._on(st, self.meanings.link_subsystem)
        return isl_on and "isl_hw" not in ms.faults

    def _prop_ok(self, ms: MemberSim) -> bool:
        st = ms.agent.state
        prop_on = self._on(st, self.meanings.prop_subsystem)
        return (prop_on and "prop_hw" not in ms.faults and "prop_sw" not in ms.faults
                and "adcs_pointing" not in ms.faults)

    # ------------------------------------------------------------ main loop
    def run(self, progress: Callable[[float], None] | None = None) -> SimResult:
        wall0 = time.perf_counter()
        sc, rt, plant = self.sc, self.rt, self.plant
        n_steps = int(round(sc.duration_s))
        rec_every = max(1, int(round(sc.record_step_s)))
        rec_t = np.arange(0, n_steps + 1, rec_every, dtype=float)
        # the recorded nav sigmas, as segments (first record index, token of each member): a
        # token is the filter's covariance (sigma_token), the sigmas are computed for all at the
        # end in one batched call (_sigmas)
        sig_segments: list[tuple[int, Any, Any]] = []
        starts = sorted(sc.faults, key=lambda f: f.at_s)
        ends = sorted([f for f in sc.faults if f.duration_s is not None], key=lambda f: f.end_s)
        ground = sorted(sc.ground, key=lambda g: g.at_s)
        gi = si = ei = 0
        timeline: list = []
        events: list = []
        self._events = events  # the run's event log (the event stepper's inline GNC checks append)
        prev: dict[str, Any] = {}
        both_active = both_active_auto = both_man = 0
        role_switches = 0
        autonomous = rt.autonomous_regimes
        active_role = rt.active
        mem = self.members
        order = [mem[m] for m in self.ids]
        # per member: what its sigma now will be computed from (events.py records changes too)
        tokens = self._sigma_tokens = [getattr(ms.nav, "sigma_token", None) or (lambda nav=ms.nav: float(nav.sigma))
                                       for ms in order]
        l2_rows: dict[str, dict] = {m: {} for m in self.ids}
        app_down_row = next((f"l2.row{r.index}" for r in self.spec.fault_response.l2.rows
                             if r.pattern.startswith("0") and set(r.pattern[1:]) <= {"-"}), None)
        next_nav = 0.0
        prog_every = max(1, n_steps // 100)
        k_rec = 0
        stepper = EventStepper(self) if self.event_stepping else None
        self.ticks = 0
        step = 0
        gnc_only = False  # this second has only GNC duties: the agents' tick was fast-forwarded
        while step <= n_steps:
            t = float(step)
            before: dict | None = None
            outs: dict | None = None
            if not gnc_only:
                before = {ms.id: ms.agent.state for ms in order}
                # 1. faults and ground commands
                while si < len(starts) and starts[si].at_s <= t:
                    f = starts[si]
                    si += 1
                    ms = mem[f.spacecraft]
                    if f.what == "bus_exit_sudden":
                        ms.pending_bus.append((t, f.bus_event, False))
                    elif f.what == "bus_exit_warning":
                        ms.pending_bus.append((t, None, True))
                        ms.pending_bus.append((t + f.warning_s, f.bus_event, False))
                    elif f.what != "isl_outage":
                        ms.faults[f.what] = f
                    events.append((t, f.spacecraft, f"fault starts: {f.what}"))
                while ei < len(ends) and ends[ei].end_s <= t:
                    f = ends[ei]
                    ei += 1
                    ms = mem[f.spacecraft]
                    if ms.faults.get(f.what) is f:
                        del ms.faults[f.what]
                        events.append((t, f.spacecraft, f"fault ends: {f.what}"))
                cmds: dict[str, list] = {m: [] for m in self.ids}
                while gi < len(ground) and ground[gi].at_s <= t:
                    g = ground[gi]
                    gi += 1
                    cmds[g.spacecraft].append(GroundCommand(g.kind, g.name, g.epoch))
                    events.append((t, g.spacecraft, f"ground: {g.kind} {g.name}"))
                # 2-3. telemetry, link, tick
                outs = {}
                for ms in order:
                    m = ms.id
                    inbox = self.link.receive(t, m, self._radio_ok(ms))
                    if inbox:
                        ms.last_rx = t
                    bus_event, warning = None, False
                    if ms.pending_bus and ms.pending_bus[0][0] <= t:
                        _, bus_event, warning = ms.pending_bus.pop(0)
                    tel = self._telemetry(ms, t)
                    ev = ms.events
                    ms.events = []
                    if ms.timers:
                        due = [e for e, at in ms.timers.items() if at <= t]
                        for e in due:
                            del ms.timers[e]
                        ev = ev + due
                    outs[m] = ms.agent.tick(t, tel, inbox, ev, cmds[m], bus_event, warning)
                    self.ticks += 1
                    dec = outs[m].decision
                    if dec is not None and dec.level == "L2" and dec.rule.startswith("l2.row"):
                        l2_rows[m].setdefault(dec.rule, t)
                    elif app_down_row and any(line.startswith("app stopping: shutdown notice") for line in outs[m].log):
                        # the assert handler / bus warning path: FR decided on the dying app's statuses,
                        # which only the fsw_app_local = 0 row matches (runtime step._shutdown)
                        l2_rows[m].setdefault(app_down_row, t)
                    for flag, (e, delay) in self.timer_delays.items():
                        was, now = getattr(before[m], flag), getattr(ms.agent.state, flag)
                        if now and (not was or e in ev):
                            ms.timers[e] = t + delay
                        elif not now:
                            ms.timers.pop(e, None)
                    if "fsw_assert" in ms.faults and not ms.agent.state.app_running:
                        del ms.faults["fsw_assert"]  # the assert was handled: the app is down
                for ms in order:
                    other = self.meanings.other(ms.id)
                    self.link.send(t, ms.id, other, outs[ms.id].messages, self._radio_ok(ms))
                # timelines, role bookkeeping, invariants
                a_s, b_s = order[0].agent.state, order[1].agent.state
                for ms, st in ((order[0], a_s), (order[1], b_s)):
                    key = (st.bus, st.app_running, st.mode, st.role, st.regime)
                    old = prev.get(ms.id)
                    if key != old:
                        if old is not None and old[3] != key[3]:
                            role_switches += 1
                        prev[ms.id] = key
                        timeline.append((t, ms.id) + key)
                    for line in outs[ms.id].log:
                        events.append((t, ms.id, line))
                    self._power_cycle_repairs(ms, st)
                if a_s.role == active_role and b_s.role == active_role and a_s.app_running and b_s.app_running:
                    both_active += 1
                    if a_s.regime in autonomous or b_s.regime in autonomous:
                        both_active_auto += 1
            # 4. guidance and execution
            man = 0
            for ms in order:
                if rt.maneuvering(ms.agent.state):
                    man += 1
                    self._guide(ms, t, events)
                elif ms.guidance.plan or ms.guidance.context:
                    ms.guidance.reset()
            if man == 2:
                both_man += 1
            # 5. navigation, GNC-046, GNC events (cheap checks every tick, work when due)
            if t >= next_nav:
                next_nav = t + 10.0
                # the measurements first, all members' together (gnc.measure; a member's GNC-046
                # and GNC events read only its own filter)
                due = [ms.nav for ms in order if ms.nav.measurement_due(t, self._nav_degraded(ms, t))]
                if due:
                    G.measure(due, t, plant.mean_roe(t), plant.model_at(t))
                for ms in order:
                    if ms.agent.state.app_running:
                        if ms.risk.due_for(t, ms.nav):
                            self._evaluate_risk(ms, t)
                        self._gnc_events(ms, t, events)
            if k_rec < rec_t.size and step == rec_t[k_rec]:
                sig_segments.append((k_rec, tokens[0](), tokens[1]()))
                k_rec += 1
            if progress and step % prog_every == 0:
                progress(step / max(1, n_steps))
            gnc_only = False
            if stepper is not None:
                bounds: list[float] = [n_steps + 1]
                if si < len(starts):
                    bounds.append(starts[si].at_s)
                if ei < len(ends):
                    bounds.append(ends[ei].end_s)
                if gi < len(ground):
                    bounds.append(ground[gi].at_s)
                bounds.extend(at for ms in order for at in ms.timers.values())
                t_next, limit = stepper.quiet_until(step, before, outs, next_nav, min(bounds))
                if limit >= step + 1:
                    now = (tokens[0](), tokens[1]())
                    target = t_next if t_next <= limit else t_next - 1
                    reached, gnc_only, sigma_changes = stepper.fast_forward(step, target, next_nav,
                                                                            t_next <= limit)
                    t_next = reached if gnc_only else reached + 1
                    # the seconds fast-forwarded (a GNC-only second among them: its guidance
                    # counts its own both-maneuvering second)
                    n_skip = reached - step
                    a_s, b_s = order[0].agent.state, order[1].agent.state
                    if a_s.role == active_role and b_s.role == active_role and a_s.app_running and b_s.app_running:
                        both_active += n_skip
                        if a_s.regime in autonomous or b_s.regime in autonomous:
                            both_active_auto += n_skip
                    if man == 2:
                        both_man += n_skip - (1 if gnc_only else 0)
                    # the records before t_next: the sigmas of the skip's start, then of each change
                    # from the first record at or after it
                    k_end = k_rec + int(np.searchsorted(rec_t[k_rec:], t_next, side="left"))
                    if k_end > k_rec:
                        sig_segments.append((k_rec, now[0], now[1]))
                        for change in sigma_changes:
                            k = k_rec + int(np.searchsorted(rec_t[k_rec:k_end], change[0], side="left"))
                            if k >= k_end:
                                break
                            sig_segments.append((k, change[1], change[2]))
                        k_rec = k_end
                    # nav slots skipped had nothing due; the next is the first 10 s slot >= t_next
                    if next_nav < t_next:
                        next_nav = next_nav + 10.0 * math.ceil((t_next - next_nav) / 10.0)
                    step = t_next
                    continue
            step += 1
        rtn, roe = plant.history(rec_t)
        rn = np.hypot(rtn[:, 0], rtn[:, 2])
        sigma = self._sigmas(order, sig_segments, rec_t.size)
        final = {m: {"bus": ms.agent.state.bus, "app_running": ms.agent.state.app_running,
                     "mode": ms.agent.state.mode, "role": ms.agent.state.role, "regime": ms.agent.state.regime,
                     "epoch": ms.agent.state.epoch} for m, ms in mem.items()}
        if progress:
            progress(1.0)
        return SimResult(sc, rec_t, rtn, roe, rn, sigma, timeline, final,
                         {m: ms.dv_log for m, ms in mem.items()}, {m: ms.dv_total for m, ms in mem.items()},
                         {m: ms.cams for m, ms in mem.items()}, float(both_active), float(both_active_auto),
                         float(both_man), role_switches, events,
                         {"sent": dict(self.link.sent), "delivered": dict(self.link.delivered),
                          "lost": dict(self.link.lost), "duplicated": dict(self.link.duplicated),
                          "reordered": dict(self.link.reordered)},
                         {m: ms.risk.evaluations for m, ms in mem.items()}, time.perf_counter() - wall0,
                         self.a, plant.mean_roe(float(n_steps)), self.period,
                         final_model=plant.model_at(float(n_steps)), l2_rows=l2_rows)

    # ------------------------------------------------------------ pieces
    @staticmethod
    def _sigmas(order: list[MemberSim], segments: list[tuple[int, Any, Any]], n: int) -> np.ndarray:
        """The recorded sigmas (n, 2) from segments (first record, token per member): a segment
        holds until the next one's first record (a later one with the same start replaces it)."""
        sigma = np.zeros((n, 2))
        if not segments:
            return sigma
        starts = [seg[0] for seg in segments] + [n]
        for j, ms in enumerate(order):
            toks = [seg[1 + j] for seg in segments]
            resolve = getattr(ms.nav, "sigmas", None)
            values = resolve(toks) if resolve is not None else np.asarray(toks, float)
            sigma[starts[0]:, j] = np.repeat(values, np.diff(starts))
        return sigma

    def _power_cycle_repairs(self, ms: MemberSim, st) -> None:
        """A power cycle (L1) clears a non-persistent SW fault of that subsystem."""
        prop = self.meanings.prop_subsystem
        if prop in self.sub:
            n = st.power_cycles[self.sub[prop]]
            if n != ms.prop_cycles_seen:
                ms.prop_cycles_seen = n
                f = ms.faults.get("prop_sw")
                if f is not None and not f.persistent:
                    del ms.faults["prop_sw"]

    @staticmethod
    def _nav_degraded(ms: MemberSim, t: float) -> bool:
        """No usable relative measurement: navigation fault, or no remote GNSS data over the ISL."""
        return "nav_diverged" in ms.faults or t - ms.last_rx > NAV_LINK_TIMEOUT_S

    def _estimate(self, ms: MemberSim, t: float, with_model: bool = True):
        """The member's navigation filter's mean-ROE estimate at t and its model (epoch t)."""
        x = ms.nav.estimate(t)
        return (ms.nav.model if with_model else None), x

    def _evaluate_risk(self, ms: MemberSim, t: float) -> None:
        model, x = self._estimate(ms, t)
        ms.risk.evaluate(t, model, x, ms.nav.covariance(), ms.nav.sigma, 0.0, ms.nav.q_rn)

    def _guide(self, ms: MemberSim, t: float, events: list) -> None:
        st = ms.agent.state
        gd = ms.guidance
        mode, target = self.mode_meaning(st), self.target_meaning(st)
        context = (mode, target if mode == "transfer" else "")
        if "planner_fail" not in ms.faults and (context != gd.context or t >= gd.next_cycle):
            model, x = self._estimate(ms, t)
            risk = ms.risk.value(t)
            gd.replan(t, mode, target, model, x, ms.nav.sigma, self.targets, ms.nav.covariance(),
                      risk if risk < G.NO_RISK_S else None)
        burn = gd.due(t)
        if burn is None:
            return
        if not self._prop_ok(ms):
            ms.burns_skipped += 1
            events.append((t, ms.id, f"burn skipped (propulsion unavailable): {burn.purpose}"))
            return
        dv = G.execute(burn.dv, self.gcfg, self.rng)
        self.plant.impulse(t, self.ids.index(ms.id), dv)
        # the filters learn the commanded burn: the member's own, and the remote's if the ISL
        # carries its announcement; the execution error is added to their covariance
        sign = self._sign(ms.id)
        exec_sigma = np.hypot(self.gcfg.exec_scale * np.abs(burn.dv), self.gcfg.exec_abs_m_s)
        link_up = not self.link.out(t) and all(self._radio_ok(o) for o in self.members.values())
        for other in self.members.values():
            if other is ms or link_up:
                other.nav.impulse(t, burn.dv, sign, exec_sigma)
        mag = float(np.linalg.norm(dv))
        ms.dv_total += mag
        ms.dv_log.append((t, mag, burn.purpose))
        events.append((t, ms.id, f"burn {burn.purpose}: {mag * 1e3:.2f} mm/s"))
        for other in self.members.values():
            other.risk.invalidate()
        if burn.purpose == "cam":
            ms.cams += 1
            ms.events.append(self.meanings.gnc_event["cam_complete"])

    def _gnc_events(self, ms: MemberSim, t: float, events: list) -> None:
        st = ms.agent.state
        mode = self.mode_meaning(st)
        if mode == "science":
            if ms.science_since is None:
                ms.science_since, ms.campaign_sent = t, False
            elif not ms.campaign_sent and t - ms.science_since >= self.gcfg.science_orbits * self.period:
                ms.events.append(self.meanings.gnc_event["campaign_complete"])
                ms.campaign_sent = True
                events.append((t, ms.id, "GNC: campaign_complete"))
        else:
            ms.science_since = None
        if mode == "transfer":
            target = self.target_meaning(st)
            if ms.transfer_ctx != ("transfer", target):
                ms.transfer_ctx, ms.reached_sent = ("transfer", target), False
            if not ms.reached_sent and t % 60.0 == 0.0 and not ms.guidance.plan:
                _, x = self._estimate(ms, t, with_model=False)
                if ms.guidance.transfer_done(x, self.targets[target], self.a, target):
                    ms.events.append(self.meanings.gnc_event["orbit_reached"])
                    ms.reached_sent = True
                    events.append((t, ms.id, f"GNC: orbit_reached ({target})"))
        else:
            ms.transfer_ctx = ()


def run_scenario(scenario: Scenario, spec: ir.Spec, progress=None, dynamics: str | None = None,
                 event_stepping: bool = True) -> SimResult:
    """Run one scenario; ``dynamics`` ("truth" | "roe") overrides the scenario's plant;
    ``event_stepping=False`` ticks every second (the reference the event stepping must equal)."""
    if dynamics is not None:
        import dataclasses
        scenario = dataclasses.replace(scenario, dynamics=dynamics)
    return Simulation(scenario, spec, event_stepping=event_stepping).run(progress)


from .events import EventStepper  # noqa: E402  (uses MemberSim / NAV_LINK_TIMEOUT_S above)
