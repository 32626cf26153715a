"""One member's flight software for an external simulator, independent of the simulator.

:class:`MemberLogic` is what a simulator module (the Basilisk module in :mod:`.basilisk`, or a
user's own loop) calls once per FD period with the spacecraft's inertial state. It runs:

* the spec's :class:`visors_logic.runtime.agent.Agent` (FD, FR, modes, roles, regimes) -- the
  logic that ``visors-logic prove`` proves;
* the ISL through an :class:`.isl.IslLink`: the agent's messages, and the member's GNSS state
  and burn announcements (the ConOps: "the XLINK subsystem must maintain a continuous link ...
  to enable the exchange of GNSS data between the spacecraft", [CONOPS] Transfer mode);
* the GNC stand-ins of :mod:`visors_logic.sim.gnc`: relative navigation on the mean ROE (a
  measurement once a minute from the own state and the remote's GNSS packet, both mapped to
  mean elements), GNC-046 (the ``gnc_time_to_risk_s`` channel), the maneuver planner (science
  and standby keeping, transfers, the GNC-047 CAM) and the GNC events the agent expects
  (``orbit_reached``, ``campaign_complete``, ``cam_complete``).

Only a member whose agent says :meth:`Runtime.maneuvering` plans and burns; a burn is returned
to the caller as an ECI delta-v (the caller applies it, impulsively or as a finite burn).
Faults are injected as telemetry overrides (:attr:`MemberLogic.telemetry_overrides`, channel ->
value, e.g. ``{"prop_temperature_c": 60.0}``) and as hardware flags (:attr:`radio_ok`,
:attr:`propulsion_ok`); ground commands through :attr:`ground` and bus exits through :attr:`bus`
(consumed at the next tick).
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..runtime.agent import Agent
from ..runtime.state import AgentState, GroundCommand
from ..runtime.step import Runtime
from ..spec import ir
from .isl import IslLink

NAV_LINK_TIMEOUT_S = 10.0  # remote GNSS data older than this: no relative measurement


@dataclass(frozen=True)
class GnssPacket:
    """The sender's own inertial state (m, m/s) at ``t``, shared over the ISL."""

    sender: str
    t: float
    state: tuple[float, ...]


@dataclass(frozen=True)
class BurnAnnouncement:
    """A burn the sender executed (RTN delta-v of the sender, m/s), so the receiver's filter
    learns it; ``exec_sigma`` is the 1-sigma execution error per RTN axis."""

    sender: str
    t: float
    dv_rtn: tuple[float, ...]
    exec_sigma: tuple[float, ...]


@dataclass
class BurnRecord:
    t: float
    member: str
    purpose: str
    dv_rtn: tuple[float, ...]
    dv_m_s: float
    executed: bool


@dataclass
class MemberConfig:
    """Initial payload state and GNC settings of one member."""

    mode: str = "science"
    role: str | None = None          # None: the spec's non-maneuvering role
    regime: str = "autonomous_nominal"
    epoch: int = 0
    transfer_target: str | None = None
    formation_angle_deg: float = 90.0
    transfer_orbits: int = 5
    science_orbits: int = 10
    seed: int = 0


@dataclass
class TimelineEntry:
    t: float
    bus: str
    app_running: bool
    mode: str
    role: str
    regime: str


def rtn_basis(state: np.ndarray) -> np.ndarray:
    """Rows R, T, N of the RTN frame of an ECI state (6,)."""
    r, v = state[:3], state[3:]
    r_hat = r / np.linalg.norm(r)
    n_vec = np.cross(r, v)
    n_hat = n_vec / np.linalg.norm(n_vec)
    return np.stack([r_hat, np.cross(n_hat, r_hat), n_hat])


class MemberLogic:
    """One member: agent + ISL + GNC stand-ins (module docstring)."""

    def __init__(self, spec: ir.Spec, member: str, link: IslLink, config: MemberConfig | None = None,
                 runtime: Runtime | None = None):
        from ..sim import gnc as G  # the GNC stand-ins (numpy only)
        self.G = G
        self.spec, self.id, self.link = spec, member, link
        self.cfg = c = config if config is not None else MemberConfig()
        self.rt = rt = runtime if runtime is not None else Runtime(spec)
        self.agent = Agent(rt, member, state=self._initial_state(c))
        ids = [s.id for s in spec.spacecraft]
        self.reference = ids[0]  # the ROE are those of the other member relative to the first ([CONOPS] DSC)
        self.sign = -1.0 if member == self.reference else 1.0
        self.rng = np.random.default_rng(c.seed)
        self.gcfg = G.GuidanceConfig(transfer_orbits=c.transfer_orbits, science_orbits=c.science_orbits)
        self.guidance = G.Guidance(self.gcfg, self.sign)
        self.risk = G.CollisionRiskService(G.RiskConfig())
        self.nav: Any = None  # G.Navigation, created at the first relative measurement
        self.angle = math.radians(c.formation_angle_deg)
        self.telemetry_overrides: dict[str, Any] = {}
        self.radio_ok = True
        self.propulsion_ok = True
        self.ground: list[GroundCommand] = []
        #: bus exits for the next ticks, one per tick: (bus event or None, warning), e.g.
        #: (None, True) then ("bus_fault", False) for a bus exit announced ~5 min ahead ([FM])
        self.bus: list[tuple[str | None, bool]] = []
        self.events: list[str] = []            # GNC events for the next tick
        self.history: deque[tuple[float, np.ndarray]] = deque(maxlen=64)
        self.remote: GnssPacket | None = None
        self.last_rx = -math.inf
        self.next_meas = 0.0
        self.written: dict[str, Any] = {}
        self.burns: list[BurnRecord] = []
        self.timeline: list[TimelineEntry] = []
        self.log: list[tuple[float, str]] = []
        self.science_since: float | None = None
        self.campaign_sent = False
        self.reached: tuple = ()
        self.sub = {s: i for i, s in enumerate(rt.subsystems)}

    def _initial_state(self, c: MemberConfig) -> AgentState:
        rt = self.rt
        s = rt.initial_state()
        variables = list(s.variables)
        if c.transfer_target is not None and "transfer_target" in rt.var_index:
            variables[rt.var_index["transfer_target"]] = c.transfer_target
        return s.evolve(bus=self.spec.bus.hosts_software, app_running=True, mode=c.mode,
                        role=c.role if c.role is not None else rt.passive, regime=c.regime,
                        variables=tuple(variables), epoch=c.epoch, commissioned=True)

    # ------------------------------------------------------------ helpers
    def _on(self, subsystem: str) -> bool:
        st = self.agent.state
        return st.subsystem_on[self.sub[subsystem]] if subsystem in self.sub else True

    @property
    def radio_working(self) -> bool:
        """The XLINK radio can send and receive: not failed, not turned off by L1. (A dying app's
        shutdown notice still goes out on it; the GNSS packets stop with the app.)"""
        return self.radio_ok and self._on("isl")

    @property
    def propulsion_working(self) -> bool:
        return self.propulsion_ok and self._on("prop")

    def _models(self, own: np.ndarray, t_own: float) -> tuple[Any, np.ndarray] | None:
        """(mean-element model, true mean ROE) from the own state and the remote's packet, both at
        the packet's time (the own state from the history), or None if no fresh packet."""
        p = self.remote
        if p is None or t_own - p.t > NAV_LINK_TIMEOUT_S:
            return None
        mine = next((s for (tt, s) in self.history if abs(tt - p.t) < 1e-6), None)
        if mine is None:
            return None
        from ..sim.meanosc import mean_roe_of_states
        from ..sim.roe import ChiefOrbit, RelativeOrbitModel
        remote = np.asarray(p.state, float)
        ref, dep = (mine, remote) if self.id == self.reference else (remote, mine)
        chief, roe = mean_roe_of_states(ref, dep)
        return RelativeOrbitModel(ChiefOrbit.from_array(chief), j2=True), roe

    def _telemetry(self, t: float) -> dict[str, Any]:
        """The channels whose value changed: GNC-046's prediction, the overrides, and the nominal
        value of a channel whose override was removed (the fault cleared)."""
        nominal = self.agent.db.nominal
        values: dict[str, Any] = {k: nominal[k] for k in self.written if k in nominal}
        values["gnc_time_to_risk_s"] = self.risk.value(t)
        values.update(self.telemetry_overrides)
        changed = {k: v for k, v in values.items() if self.written.get(k) != v}
        self.written.update(changed)
        return changed

    # ------------------------------------------------------------ one FD period
    def step(self, t: float, state_eci: np.ndarray) -> np.ndarray | None:
        """One FD period at simulation time ``t`` [s] with the spacecraft's ECI state (r, v).
        Returns the ECI delta-v [m/s] to apply now, or None."""
        G = self.G
        own = np.asarray(state_eci, float).reshape(6)
        self.history.append((t, own))
        nav_fault = self.telemetry_overrides.get("nav_converged") is False
        # ISL in: agent messages, GNSS packets, burn announcements
        inbox = []
        for m in self.link.receive(t, self.id, self.radio_working):
            self.last_rx = t
            if isinstance(m, GnssPacket):
                if self.remote is None or m.t > self.remote.t:
                    self.remote = m
            elif isinstance(m, BurnAnnouncement):
                if self.nav is not None:
                    self.nav.impulse(m.t, np.array(m.dv_rtn), -self.sign, np.array(m.exec_sigma))
                self.risk.invalidate()
            else:
                inbox.append(m)
        # navigation: one relative measurement a minute while the remote's GNSS data arrive
        if t >= self.next_meas and not nav_fault:
            got = self._models(own, t)
            if got is not None and self.remote is not None:
                model, roe = got
                t_meas = self.remote.t  # the remote's GNSS time; the own state is taken at it too
                if self.nav is None:
                    self.nav = G.Navigation(G.NavConfig(), model.chief.a_m, self.rng, roe, model, t0=t_meas)
                self.nav.update(t_meas, roe, model)
                self.next_meas = t + self.nav.c.meas_period_s
        if self.nav is not None and self.agent.state.app_running and self.risk.due(t, self.nav.sigma):
            x = self.nav.estimate(t)
            self.risk.evaluate(t, self.nav.model, x, self.nav.covariance(), self.nav.sigma, 0.0, self.nav.q_rn)
        # the agent
        events, self.events = self.events, []
        ground, self.ground = self.ground, []
        bus_event, warning = self.bus.pop(0) if self.bus else (None, False)
        was_running = self.agent.state.app_running
        out = self.agent.tick(t, self._telemetry(t), inbox, events, ground, bus_event, warning)
        if self.agent.state.app_running and not was_running:
            self.written = {}  # a booting app starts from a nominal database: write every channel again
        for line in out.log:
            self.log.append((t, line))
        st = self.agent.state
        key = (st.bus, st.app_running, st.mode, st.role, st.regime)
        if not self.timeline or key != (self.timeline[-1].bus, self.timeline[-1].app_running, self.timeline[-1].mode,
                                        self.timeline[-1].role, self.timeline[-1].regime):
            self.timeline.append(TimelineEntry(t, *key))
        # ISL out: the agent's messages and the own GNSS state
        payloads: list[Any] = list(out.messages)
        if st.app_running:
            payloads.append(GnssPacket(self.id, t, tuple(float(v) for v in own)))
        dv_eci = None
        if self.rt.maneuvering(st) and self.nav is not None:
            dv_eci = self._guide(t, own, payloads)
        elif self.guidance.plan or self.guidance.context:
            self.guidance.reset()
        self._gnc_events(t)
        self.link.send(t, self.id, payloads, self.radio_working)
        return dv_eci

    def _guide(self, t: float, own: np.ndarray, payloads: list[Any]) -> np.ndarray | None:
        G, st, gd, nav = self.G, self.agent.state, self.guidance, self.nav
        target = (str(st.variables[self.rt.var_index["transfer_target"]]) if "transfer_target" in self.rt.var_index
                  else "standby")
        context = (st.mode, target if st.mode == "transfer" else "")
        planner_fails = self.telemetry_overrides.get("planner_ok") is False
        if not planner_fails and (context != gd.context or t >= gd.next_cycle):
            a = nav.model.chief.a_m
            targets = {"standby": G.standby_roe(a, self.angle), "science": G.science_roe(a, self.angle)}
            risk = self.risk.value(t)
            gd.replan(t, st.mode, target, nav.model, nav.estimate(t), nav.sigma, targets, nav.covariance(),
                      risk if risk < G.NO_RISK_S else None)
        burn = gd.due(t)
        if burn is None:
            return None
        dv_rtn = np.asarray(burn.dv, float)
        if not self.propulsion_working:
            self.burns.append(BurnRecord(t, self.id, burn.purpose, tuple(dv_rtn.tolist()), 0.0, False))
            self.log.append((t, f"burn skipped (propulsion unavailable): {burn.purpose}"))
            return None
        dv = G.execute(dv_rtn, self.gcfg, self.rng)
        exec_sigma = np.hypot(self.gcfg.exec_scale * np.abs(dv_rtn), self.gcfg.exec_abs_m_s)
        nav.impulse(t, dv_rtn, self.sign, exec_sigma)
        self.risk.invalidate()
        payloads.append(BurnAnnouncement(self.id, t, tuple(float(v) for v in dv_rtn),
                                         tuple(float(v) for v in exec_sigma)))
        self.burns.append(BurnRecord(t, self.id, burn.purpose, tuple(float(v) for v in dv),
                                     float(np.linalg.norm(dv)), True))
        self.log.append((t, f"burn {burn.purpose}: {np.linalg.norm(dv) * 1e3:.2f} mm/s"))
        if burn.purpose == "cam":
            self.events.append("cam_complete")
        return rtn_basis(own).T @ dv

    def _gnc_events(self, t: float) -> None:
        """campaign_complete after ``science_orbits`` orbits of Science, orbit_reached when a
        transfer's target is within tolerance (as the built-in simulation derives them)."""
        st, nav = self.agent.state, self.nav
        if nav is None or not st.app_running:
            return
        f = nav.model.factors
        period = 2 * math.pi / f.arg_latitude_rate
        if st.mode == "science":
            if self.science_since is None:
                self.science_since, self.campaign_sent = t, False
            elif not self.campaign_sent and t - self.science_since >= self.cfg.science_orbits * period:
                self.events.append("campaign_complete")
                self.campaign_sent = True
        else:
            self.science_since = None
        if st.mode == "transfer" and "transfer_target" in self.rt.var_index:
            target = str(st.variables[self.rt.var_index["transfer_target"]])
            if self.reached[:1] != (target,):
                self.reached = (target, False)
            if not self.reached[1] and t % 60.0 == 0.0 and not self.guidance.plan:
                a = nav.model.chief.a_m
                goal = (self.G.standby_roe if target == "standby" else self.G.science_roe)(a, self.angle)
                if self.guidance.transfer_done(nav.estimate(t), goal, a, target):
                    self.events.append("orbit_reached")
                    self.reached = (target, True)
        else:
            self.reached = ()

    def summary(self) -> dict[str, Any]:
        st = self.agent.state
        return {"final": {"bus": st.bus, "app_running": st.app_running, "mode": st.mode, "role": st.role,
                          "regime": st.regime, "epoch": st.epoch},
                "modes": [e.mode for k, e in enumerate(self.timeline) if k == 0 or e.mode != self.timeline[k - 1].mode],
                "roles": [e.role for k, e in enumerate(self.timeline) if k == 0 or e.role != self.timeline[k - 1].role],
                "timeline": [{"t": e.t, "mode": e.mode, "role": e.role, "regime": e.regime,
                              "app_running": e.app_running} for e in self.timeline],
                "burns": [{"t": b.t, "purpose": b.purpose, "dv_mm_s": round(b.dv_m_s * 1e3, 3),
                           "executed": b.executed} for b in self.burns],
                "delta_v_mm_s": round(sum(b.dv_m_s for b in self.burns) * 1e3, 3),
                "link": vars(self.link.stats[self.id]).copy()}
