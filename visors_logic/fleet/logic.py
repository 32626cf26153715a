"""Every member's spec logic in the fleet loop: one runtime :class:`~visors_logic.runtime.agent.Agent`
per spacecraft (issue 12 items 5-6).

A fleet scenario that names a spec (``spec: ../../spec/aff5``) runs, beside each member's
filter, centre and controller (:mod:`.sim`), that member's payload software: the Agent the
VISORS simulation and the fuzzer run, built from the same IR (one :class:`Runtime` shared by
all members, as identical code; each Agent its own state, one telemetry database and one FD
history per remote). The loop ticks every Agent at each multiple of the spec's FD period
(``fd_period_s``), after the AFF epoch that ends then if one does; an FD time inside a coarser
fleet tick reads the verdicts that held during that tick.

What the Agents are fed, all by the spec's declared meanings (no mission id here):

* **The correction monitor's verdicts** (:class:`.monitor.CorrectionMonitor`, per observer i
  and remote j): through the channel the spec declares with ``meaning: remote_execution``
  (spec/visors: ``remote_maneuver_execution_ok``, read by the monitor of
  ``maneuver_execution_remote``). The runtime's telemetry database fills that channel per
  remote from the state of health it receives from that remote ([FM] Figure 10), and a
  member in [AFF]'s undetectable fault still reports its execution as working (it does not
  know: Section III.C). So the fleet's link delivers j's state of health to i with the
  execution bit set to j's own report AND i's monitor verdict on j: the observer's channel
  then says what its external evidence says. The persistence is the correction monitor's
  (held ``persistence_s`` before it flags), so the spec's monitor has persistence 0 (principle
  1: the evidence is filtered once, where it is made).
* **The member's centre cost** (Eq. 13, unweighted, positions; :class:`.monitor.CorrectionMonitor`
  ``cost``): into the channel the spec declares with ``meaning: formation_cost`` if it has one
  (spec/aff5: ``formation_cost_m2``, read by the monitor of ``formation_intact``, [AFF]
  Section III.C: "such a fault is detectable by evaluating the center state cost in Eq. 13"),
  the same value in every pair's database (it is the member's own measurement).
* **Every other channel at its declared nominal value**: the fleet models no bus, subsystem or
  link fault (the telemetry database starts at nominal and the fleet writes nothing else).
* **Role messages** (handovers, shutdown notices): sent at one tick and delivered at the next
  (one FD period later), a message addressed ``to`` a member to that member only, the others
  to every remote; states of health likewise, to every remote. Nothing is lost.

**Bring-up** (before t = 0, one FD period apart, spec-driven like the fuzzer's): the bus
events that lead to the state that hosts the software, the ground command into it, one role
assignment with one fresh epoch (the first ``max_active`` members get the maneuvering role),
the first ground command from the boot mode into a nominal mode, the ground command into the
nominal autonomous regime. A spec without one of these steps skips it; what was reached is in
the record.

**Modes**: a member whose Agent is in a mode the spec declares non-maneuvering (modes.yaml
``maneuvers: false``, e.g. Safe: "no maneuvers"), or whose software does not run, makes no
correction (:attr:`FleetLogic.may_correct`; the fleet holds its controller). Roles do not gate
the corrections (spec/aff5 roles.yaml: the role is the FM protocol's authority over the
maneuvers the fault manager commands, [AFF]'s station keeping is every member's).

**The response** (``response: spec``): member i leaves remote j out of its virtual centre when
the status the spec's ``exclusion`` section names (roles.yaml; ``ir.Exclusion``) is lost in
i's diagnosis of its pair with j (:attr:`FleetLogic.lost`). Without that section the Agents
diagnose and decide, and nothing is excluded.

**The record** (:meth:`FleetLogic.summary`): per member, the diagnosis changes (time, remote,
statuses off nominal), the FR decisions that ran a response (time, level and rule; every one of a
cycle, one per changed pair, in call order: ``Agent.decisions``; a held-back call is not one), and
every change of role, mode and regime, with counts.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..runtime.agent import Agent
from ..runtime.messages import Message, StateOfHealth
from ..runtime.state import GroundCommand
from ..runtime.step import Runtime
from ..spec import ir


def requirements(spec: ir.Spec, n: int) -> list[str]:
    """What keeps ``spec`` from hosting an ``n``-member fleet (empty: nothing)."""
    out = []
    if len(spec.spacecraft) != n:
        out.append(f"the spec has {len(spec.spacecraft)} spacecraft and the scenario {n}")
    if not spec.facts.channel.get("remote_execution"):
        out.append("the spec declares no channel with 'meaning: remote_execution' (the fleet feeds its "
                   "correction monitor's verdict on each remote there)")
    return out


@dataclass
class MemberRecord:
    diagnoses: list[tuple[float, str, tuple[str, ...]]] = field(default_factory=list)  # (t, remote, off nominal)
    decisions: list[tuple[float, str, str]] = field(default_factory=list)  # (t, level, rule)
    states: list[tuple[float, str, str, str]] = field(default_factory=list)  # (t, role, mode, regime)


class FleetLogic:
    """The N Agents of one fleet run and the link between them."""

    def __init__(self, spec: ir.Spec, n: int, t0: float = 0.0):
        problems = requirements(spec, n)
        if problems:
            raise ValueError("; ".join(problems))
        self.spec = spec
        self.n = n
        self.period = spec.fd_period_s
        runtime = Runtime(spec)
        self.ids = [s.id for s in spec.spacecraft]
        self.index = {x: i for i, x in enumerate(self.ids)}
        self.agents = [Agent(runtime, x, t0=t0) for x in self.ids]
        # each member's (telemetry db, FD) per remote, by remote index
        self.pairs = [{self.index[r]: p for r, p in (a.pairs or {a.remotes[0]: (a.db, a.fd)}).items()}
                      for a in self.agents]
        self._reported = [{j: fd.last_reported for j, (_db, fd) in p.items()} for p in self.pairs]
        self.healthy = dict(self.agents[0].fd.healthy)
        ex = spec.exclusion
        self.exclusion = ex.status if ex is not None else None
        # the value of the exclusion status that means "lost": false for a working status
        self._lost_value = (spec.status[ex.status].polarity != "working") if ex is not None else None
        self.lost = np.zeros((n, n), dtype=bool)  # lost[i, j]: i's pair with j has lost the status
        self.inflight: list[tuple[int, Message]] = []
        self.records = [MemberRecord() for _ in range(n)]
        # may_correct[i]: member i's software runs in a mode the spec declares maneuvering
        # (modes.yaml ``maneuvers``); the fleet holds the corrections of the others
        self._maneuvering_modes = frozenset(spec.facts.maneuvering_modes)
        self.may_correct = np.ones(n, dtype=bool)
        self._state = [None] * n
        # the channel of the member's centre cost ("": the spec declares none, nothing is written)
        self.cost_channel = spec.facts.channel.get("formation_cost", "")
        self.ticks = 0
        self.t = t0

    # ------------------------------------------------------------------ bring-up
    def bring_up(self, t_end: float = 0.0) -> None:
        """Reach the nominal autonomous regime with ordinary ticks ending at ``t_end`` (module
        docstring). Every member gets the same command in one tick, as operators run them."""
        spec = self.spec
        steps: list[dict] = []
        bus, hosts = spec.bus.initial, spec.bus.hosts_software
        for _ in range(len(spec.bus.states)):
            if any(t.source == bus and t.target == hosts and t.kind == "command" for t in spec.bus.transitions):
                break
            edge = next((t for t in spec.bus.transitions if t.source == bus and t.kind == "autonomous"), None)
            if edge is None:
                break
            steps.append({"bus_event": edge.trigger})
            bus = edge.target
        enter = next((t for t in spec.bus.transitions if t.source == bus and t.target == hosts
                      and t.kind == "command"), None)
        if enter is not None:
            steps.append({"ground": [GroundCommand("bus", enter.trigger)] * self.n})
        k = spec.role_switch.max_active
        epoch = spec.role_switch.epoch_initial + 1
        steps.append({"ground": [GroundCommand("role", spec.maneuvering_role if i < k else spec.non_maneuvering_role,
                                               epoch) for i in range(self.n)]})
        steps.append({"mode": True})
        nominal = spec.facts.nominal_regime
        go = next((t for t in spec.regime_transitions if t.kind == "command" and t.target == nominal
                   and t.source == spec.role_switch.regime_on_boot), None)
        if go is not None:
            steps.append({"ground": [GroundCommand("regime", go.trigger)] * self.n})
        t = t_end - (len(steps) - 1) * self.period
        for st in steps:
            ground = st.get("ground")
            if st.get("mode"):
                mode = self.agents[0].state.mode
                into = next((e for e in spec.mode_transitions if e.kind == "command" and not e.generated
                             and e.source == mode and spec.mode[e.target].nominal), None)
                ground = [GroundCommand("mode", into.trigger)] * self.n if into is not None else None
            self._tick(t, None, ground=ground, bus_event=st.get("bus_event"))
            t += self.period

    # ------------------------------------------------------------------ the loop
    def tick(self, t: float, ok: np.ndarray, cost: np.ndarray | None = None) -> None:
        """One FD period of every member at time ``t``; ``ok[i, j]``: i's correction monitor
        finds j's maneuver execution working; ``cost[i]``: i's centre cost (Eq. 13, m^2)."""
        self._tick(t, ok, cost=cost)

    def _tick(self, t: float, ok: np.ndarray | None, ground=None, bus_event: str | None = None,
              cost: np.ndarray | None = None) -> None:
        n = self.n
        inbox: list[list[Message]] = [[] for _ in range(n)]
        for s, m in self.inflight:
            if isinstance(m, StateOfHealth):
                if ok is None or not m.maneuver_execution_ok or ok[:, s].all():
                    for i in range(n):
                        if i != s:
                            inbox[i].append(m)
                    continue
                bad = replace(m, maneuver_execution_ok=False)
                for i in range(n):
                    if i != s:
                        inbox[i].append(m if ok[i, s] else bad)
                continue
            to = getattr(m, "to", "")
            for i in ([self.index[to]] if to else range(n)):
                if i != s:
                    inbox[i].append(m)
        sent: list[tuple[int, Message]] = []
        for i, agent in enumerate(self.agents):
            telemetry = ({self.cost_channel: float(cost[i])} if cost is not None and self.cost_channel
                         else None)
            out = agent.tick(t, telemetry, inbox[i], ground=(ground[i],) if ground else (), bus_event=bus_event)
            sent += [(i, m) for m in out.messages]
            rec = self.records[i]
            for d in agent.decisions:
                if d.level is not None:
                    rec.decisions.append((t, d.level, d.rule))
            for j, (_db, fd) in self.pairs[i].items():
                if fd.last_reported is not self._reported[i][j]:
                    before, self._reported[i][j] = self._reported[i][j], fd.last_reported
                    diag = fd.last_reported
                    if diag == before:  # a boot's reset to the healthy diagnosis it had
                        continue
                    rec.diagnoses.append((t, self.ids[j], tuple(s for s, v in diag.items() if v != self.healthy[s])))
                    if self.exclusion is not None:
                        self.lost[i, j] = diag[self.exclusion] == self._lost_value
            st = agent.state
            self.may_correct[i] = st.app_running and st.mode in self._maneuvering_modes
            now = (st.role, st.mode, st.regime) if st.app_running else ("-", "-", "-")
            if now != self._state[i]:
                self._state[i] = now  # type: ignore[call-overload]
                rec.states.append((t, *now))
        self.inflight = sent
        self.ticks += 1
        self.t = t

    # ------------------------------------------------------------------ the record
    def summary(self) -> dict:
        members = []
        for x, a, rec in zip(self.ids, self.agents, self.records):
            st = a.state
            members.append({
                "id": x, "role": st.role, "mode": st.mode, "regime": st.regime, "running": st.app_running,
                "diagnosis_changes": len(rec.diagnoses), "fr_decisions": len(rec.decisions),
                "state_changes": len(rec.states),
                "diagnoses": [{"t": t, "remote": r, "off_nominal": list(s)} for t, r, s in rec.diagnoses],
                "decisions": [{"t": t, "level": lv, "rule": rule} for t, lv, rule in rec.decisions],
                "states": [{"t": t, "role": ro, "mode": mo, "regime": re} for t, ro, mo, re in rec.states],
            })
        return {"spec": self.spec.name, "fd_period_s": self.period, "agent_ticks": self.ticks,
                "exclusion_status": self.exclusion,
                "diagnosis_changes": sum(m["diagnosis_changes"] for m in members),
                "fr_decisions": sum(m["fr_decisions"] for m in members), "members": members}
