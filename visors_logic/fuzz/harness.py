"""The fuzzing world: the spec's N runtime :class:`~visors_logic.Agent` s, a clock and a faulty ISL.

This drives the real code (``Agent.tick``, the same object a flight simulation imports), not the
Z3 model. One :meth:`World.tick` is one FD cycle of every member:

1. each direction of the link hands its receiver what its current *behaviour* lets through;
2. each member ticks with its telemetry writes, received messages, at most one ground command,
   at most one GNC event, at most one autonomous bus event and an optional bus warning (the
   inputs the formation model of :mod:`visors_logic.verify.formation` has per step);
3. the messages each member sent go onto its outgoing link;
4. the named properties are checked on the transition and on the new formation state.

**The link** (one :class:`Link` per direction, i.e. per ordered pair of members, in the order of
:func:`visors_logic.spec.observables.link_directions`) has a behaviour that persists until changed:
``deliver`` (everything in flight, in order), ``drop`` (everything in flight is lost), ``delay``
(nothing is delivered, everything stays), ``duplicate`` (everything is delivered and kept for
one more delivery) and ``reorder`` (everything is delivered in reverse order); only ``deliver``
and the misbehaviours the spec's ``link`` (assumptions.yaml) allows are offered. Without
``drop`` a link that keeps as many control messages as it holds delivers the oldest, so a new
one is never lost (the formation model's environment must free a slot likewise). The link is
bounded like the formation model's channel slots (default: the spec's link capacity): at most
``role_bound`` control messages
(role-switch commands, delegating shutdown notices, role-switch flags) per direction - one sent
into a full link is lost - and at most ``other_bound`` other messages (state of health, plain
shutdown notices), where the oldest gives way.

**More than two members.** A member's inbox is what every direction into it delivers, in sender
order (the formation model's). A control message addressed to one member (``to``: a handover or
delegating shutdown notice of an FR call about that peer) goes only on the direction to its
addressee, as the formation model's channels carry it; every other message (state of health,
plain shutdown notice, a broadcast handover) goes on every direction from its sender. With two
members every message goes on the one direction to the other member, as before.

**Observation.** To check the properties with exactly the meaning of
:mod:`visors_logic.verify.properties` the world records, per member and tick, the FR call
(``Runtime.responder.decide``: the statuses and the regime it saw) and the mode-machine firings
(``Runtime.modes.fire``) through the runtime's recording, on the world's own ``Runtime``
instance; its ``step`` is wrapped there so that the several definition steps of one tick of a
member of more than two (one per changed pair, ``Agent._tick_pairs``) are all recorded. Nothing
in the runtime is changed.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

from ..runtime import messages as _messages
from ..runtime.agent import Agent
from ..runtime.messages import Message, RoleSwitchCommand, ShutdownNotice, StateOfHealth, carries_role
from ..runtime.state import AgentState, GroundCommand, StepOutputs
from ..runtime.step import Recording, Runtime
from ..spec import ir
from ..spec.observables import link_directions

BEHAVIOURS = ("deliver", "drop", "delay", "duplicate", "reorder")
DEFAULT_ROLE_BOUND = 2
DEFAULT_OTHER_BOUND = 4
FROM_SPEC: Any = "spec"  # World's role_bound default: the spec's link capacity


def allowed_behaviours(link: ir.Link) -> tuple[str, ...]:
    """``deliver`` and the misbehaviours ``link`` allows, in the order of BEHAVIOURS."""
    return tuple(b for b in BEHAVIOURS if b == "deliver" or getattr(link, b))


class FuzzSetupError(ValueError):
    """The spec cannot be fuzzed (e.g. it declares fewer than two spacecraft)."""


# ---------------------------------------------------------------- ground command names

def ground_name(cmd: GroundCommand) -> str:
    """The formation model's name of a ground command (``mode__cmd_start_campaign``, ...)."""
    return cmd.model_name


def parse_ground(name: str, epoch: int = 0) -> GroundCommand:
    return GroundCommand.from_model_name(name, epoch)


_FLAG = getattr(_messages, "RoleSwitchFlag", None)  # the 2022 variant's self-promotion broadcast


def is_control(message: Message) -> bool:
    """A message that can change the receiver's role (the formation model's channel slots):
    a role-switch command, a delegating shutdown notice, or a role-switch flag."""
    return carries_role(message) or (_FLAG is not None and isinstance(message, _FLAG))


def describe(message: Message) -> str:
    if isinstance(message, RoleSwitchCommand):
        return f"role_switch#{message.seq}@e{message.epoch}"
    if isinstance(message, ShutdownNotice):
        return f"shutdown{'+delegate' if message.delegate else ''}#{message.seq}@e{message.epoch}"
    if isinstance(message, StateOfHealth):
        return f"soh#{message.seq}"
    if _FLAG is not None and isinstance(message, _FLAG):
        return f"switch_flag#{message.seq}@e{message.epoch}"
    return type(message).__name__


# ---------------------------------------------------------------- the link

class Link:
    """One direction of the ISL: a bounded queue and a behaviour."""

    def __init__(self, role_bound: int | None = DEFAULT_ROLE_BOUND,
                 other_bound: int | None = DEFAULT_OTHER_BOUND, allowed: ir.Link | None = None):
        self.role_bound = role_bound
        self.other_bound = other_bound
        self.allowed = allowed if allowed is not None else ir.Link()
        self.behaviour = "deliver"
        self.items: list[list] = []  # [message, redeliveries left]
        self.lost = 0

    def push(self, message: Message) -> None:
        role = is_control(message)
        same = [e for e in self.items if is_control(e[0]) == role]
        bound = self.role_bound if role else self.other_bound
        if bound is not None and len(same) >= bound:
            if role:
                self.lost += 1  # sent into a full link: lost (as in the formation model)
                return
            self.items.remove(same[0])
            self.lost += 1
        self.items.append([message, 1])

    def transfer(self) -> list[Message]:
        """What the receiver gets this tick; the queue keeps what the behaviour keeps."""
        msgs = self._transfer()
        if not self.allowed.drop and self.role_bound is not None:
            # A link that may not drop never lets a new control message meet a full link.
            while len(self.role_messages()) >= self.role_bound:
                oldest = next(e for e in self.items if is_control(e[0]))
                self.items.remove(oldest)
                msgs.append(oldest[0])
        return msgs

    def _transfer(self) -> list[Message]:
        b = self.behaviour
        msgs = [m for m, _ in self.items]
        if b == "deliver":
            self.items = []
            return msgs
        if b == "drop":
            self.lost += len(msgs)
            self.items = []
            return []
        if b == "delay":
            return []
        if b == "duplicate":
            self.items = [[m, n - 1] for m, n in self.items if n > 0]
            return msgs
        if b == "reorder":
            self.items = []
            return msgs[::-1]
        raise ValueError(f"unknown link behaviour {b!r}")

    def role_messages(self) -> list[Message]:
        """The control messages in flight (see :func:`is_control`)."""
        return [m for m, _ in self.items if is_control(m)]


# ---------------------------------------------------------------- instrumentation

class Recorder:
    """The FR calls and mode edges of one Runtime's steps (its instrumentation, switched on).

    ``decides``: [(arguments, Decision)]; ``fires``: [(arguments, (None, None, edge taken))]
    with ``origin`` and ``trigger`` among the arguments; ``steps``: the definition's steps run
    (before, inputs, outputs). Each is collected over every ``Runtime.step`` call since
    :meth:`clear` (a member of more than two makes one call per changed pair in a tick), through
    the runtime's :class:`~visors_logic.runtime.step.Recording`."""

    def __init__(self, runtime: Runtime):
        self.runtime = runtime
        self.recording = Recording()
        runtime.recorder = self.recording

    @property
    def decides(self) -> list[tuple[dict, Any]]:
        return self.recording.decides

    @property
    def fires(self) -> list[tuple[dict, Any]]:
        return [({"origin": origin, "trigger": t.trigger}, (None, None, t)) for origin, t in self.recording.fires]

    @property
    def steps(self) -> list:
        return self.recording.steps

    def clear(self) -> None:
        self.recording.clear()


# ---------------------------------------------------------------- one tick of one member

@dataclass
class Pending:
    """The inputs queued for a member's next tick."""

    ground: GroundCommand | None = None
    event: str | None = None
    bus_event: str | None = None
    bus_warning: bool = False
    telemetry: dict = field(default_factory=dict)


@dataclass
class Observation:
    """What one member did in one tick (what the step properties read)."""

    id: str
    step: int
    before: AgentState
    after: AgentState
    inputs: Pending
    inbox: tuple
    out: StepOutputs
    fr_call: dict | None  # the arguments of the FR call (statuses, role, regime, ...), or None
    fires: list               # [(arguments, (mode, variables, transition taken or None))]
    cams_before: int
    cams_after: int
    statuses: dict
    index: int = 0        # the member's position in the world (as the formation model numbers it)
    steps: list = field(default_factory=list)  # the definition's steps the tick ran: (before, inputs, out)
    members: int = 2      # how many members the formation has


class RuntimeCrash(Exception):
    """``Agent.tick`` raised: a runtime bug (reported like a property violation)."""

    world: World  # the world it happened in, set by World.tick before raising

    def __init__(self, member: str, step: int, exc: BaseException):
        self.member, self.step, self.exc = member, step, exc
        super().__init__(f"Agent.tick of {member} raised at step {step}: {type(exc).__name__}: {exc}")


# ---------------------------------------------------------------- the world

class World:
    """The agents of one spec (every spacecraft it declares) over a faulty link, stepped at the
    FD rate. ``links``: with two members keyed by sender (``links[x]``: from ``x`` to the
    other), with more keyed by direction ``(sender, receiver)``; ``channels`` is always keyed by
    direction, in the order of ``directions`` (:func:`~visors_logic.spec.observables.link_directions`)."""

    def __init__(self, spec: ir.Spec, *, role_bound: int | None = FROM_SPEC,
                 other_bound: int | None = DEFAULT_OTHER_BOUND, checker=None):
        if len(spec.spacecraft) < 2:
            raise FuzzSetupError(f"spec {spec.name!r} declares {len(spec.spacecraft)} spacecraft; "
                                 "the formation fuzzer needs at least two")
        self.spec = spec
        self.runtime = Runtime(spec)
        self.recorder = Recorder(self.runtime)
        self.ids: tuple[str, ...] = tuple(s.id for s in spec.spacecraft)
        self.n = len(self.ids)
        self.agents = {x: Agent(self.runtime, x) for x in self.ids}
        if role_bound is FROM_SPEC:
            role_bound = spec.link.capacity
        self.behaviours = allowed_behaviours(spec.link)
        self.directions: tuple[tuple[str, str], ...] = tuple(
            (self.ids[a], self.ids[b]) for a, b in link_directions(self.n))
        self.remotes = {x: tuple(y for y in self.ids if y != x) for x in self.ids}
        self.channels = {d: Link(role_bound, other_bound, spec.link) for d in self.directions}
        # links[x]: from x (two members); links[(x, y)]: from x to y (more)
        self.links: dict[Any, Link] = {x: self.channels[(x, self.other(x))] for x in self.ids} \
            if self.n == 2 else dict(self.channels)
        self.role_bound, self.other_bound = role_bound, other_bound
        self.period = spec.fd_period_s
        self.step = 0
        self.pending = {x: Pending() for x in self.ids}
        self.cams = {x: 0 for x in self.ids}
        self._reset_next: dict[str, dict] = {x: {} for x in self.ids}  # momentary channels back to nominal
        # Control messages sent towards each member and not yet delivered, in sending order: the
        # in-flight list of a prove counterexample's ``delivered: [k]`` (sim replay).
        self._undelivered: dict[str, list] = {x: [] for x in self.ids}
        self.nominal = {c.id: c.nominal for c in spec.channels}
        self.momentary = frozenset(
            c.channel for m in spec.monitors if m.status == spec.facts.app_status for c in m.conditions
            if c.channel)
        self.steps: list[list] = []  # per tick: [step, snapshot before, per-member inputs/outputs]
        self.checker = checker
        self.violations: list = []
        self.ground_regimes = frozenset(spec.facts.ground_regimes)
        self.escape_mode = spec.facts.escape_mode
        self.ticks = 0
        self.crashed = False

    # -- helpers
    def other(self, x: str) -> str:
        """The other member of a two-member formation."""
        if self.n != 2:
            raise ValueError(f"a formation of {self.n} members has no single other member of {x!r}")
        return self.ids[1] if x == self.ids[0] else self.ids[0]

    def link_key(self, sender: str, receiver: str) -> Any:
        """The key of ``links`` for the direction from ``sender`` to ``receiver``."""
        return sender if self.n == 2 else (sender, receiver)

    def state(self, x: str) -> AgentState:
        return self.agents[x].state

    def in_flight_role_messages(self) -> list[tuple[str, Message]]:
        """(receiver, message) for every control message (see :func:`is_control`) on any direction."""
        return [(y, m) for (x, y) in self.directions for m in self.channels[(x, y)].role_messages()]

    def max_epoch(self) -> int:
        epochs = [self.state(x).epoch for x in self.ids]
        epochs += [m.epoch for _, m in self.in_flight_role_messages()]
        return max(epochs)

    # -- queueing inputs for the next tick
    def queue_ground(self, x: str, cmd: GroundCommand) -> None:
        if self.pending[x].ground is not None:
            raise ValueError(f"{x} already has a ground command this tick")
        self.pending[x].ground = cmd

    def queue_event(self, x: str, event: str) -> None:
        self.pending[x].event = event

    def queue_bus(self, x: str, bus_event: str | None = None, warning: bool = False) -> None:
        if bus_event:
            self.pending[x].bus_event = bus_event
        if warning:
            self.pending[x].bus_warning = True

    def queue_telemetry(self, x: str, channel: str, value) -> None:
        self.pending[x].telemetry[channel] = value

    def set_link(self, key: Any, behaviour: str) -> None:
        """The behaviour of one direction from now on: ``key`` is a direction (sender, receiver),
        or a sender (every direction from it: with two members, the one to the other)."""
        if behaviour not in BEHAVIOURS:
            raise ValueError(f"unknown link behaviour {behaviour!r}")
        if behaviour not in self.behaviours:
            raise ValueError(f"link behaviour {behaviour!r} is not allowed by the spec's link "
                             f"(assumptions.yaml); allowed: {', '.join(self.behaviours)}")
        directions = [key] if isinstance(key, tuple) else [(key, y) for y in self.remotes[key]]
        for d in directions:
            self.channels[d].behaviour = behaviour

    # -- snapshots (the counterexample format of visors_logic.verify.trace). Each tick stores
    # only references (states and messages are immutable); dicts are built by trace().
    def _snapshot(self) -> tuple:
        states = tuple(self.state(x) for x in self.ids)
        cams = tuple(self.cams[x] for x in self.ids)
        links = tuple((link.behaviour, tuple(link.role_messages()), len(link.items))
                      for link in (self.channels[d] for d in self.directions))
        return states, cams, links

    def _member_row(self, x: str, s: AgentState, cams: int) -> dict:
        return {"id": x, "bus": s.bus, "app_running": s.app_running, "mode": s.mode, "role": s.role,
                "regime": s.regime, "epoch": s.epoch, "cams": cams,
                "variables": {v.id: val for v, val in zip(self.spec.variables, s.variables)},
                "power_cycles": list(s.power_cycles), "subsystem_on": list(s.subsystem_on)}

    def _rows(self, step: int, snapshot: tuple) -> dict:
        states, cams, links = snapshot
        return {"step": step, "t": step * self.period,
                "members": [self._member_row(x, s, c) for x, s, c in zip(self.ids, states, cams)],
                "links": [{"from": x, "to": y, "behaviour": behaviour,
                           "in_flight": [{"message": describe(m), "epoch": m.epoch} for m in roles],
                           "other_in_flight": total - len(roles)}
                          for (x, y), (behaviour, roles, total) in zip(self.directions, links)]}

    # -- the tick
    def tick(self) -> list:
        """One FD cycle of every member; returns the property violations it produced."""
        step = self.step
        t = step * self.period
        raw: list[Any] = [step, self._snapshot(), []]
        got_by: dict[str, list] = {x: [] for x in self.ids}
        for d in self.directions:  # sender order into each receiver
            got_by[d[1]] += self.channels[d].transfer()
        inboxes = {x: tuple(got_by[x]) for x in self.ids}
        # the behaviour of the link towards x: a name (two members), {sender: name} (more)
        link_in: dict[str, Any] = {y: self.channels[(x, y)].behaviour for x, y in self.directions} \
            if self.n == 2 else {y: {x: self.channels[(x, y)].behaviour for x in self.remotes[y]}
                                 for y in self.ids}
        observations = {}
        outs = {}
        for x in self.ids:
            p = self.pending[x]
            writes = dict(self._reset_next[x])
            writes.update(p.telemetry)
            self._reset_next[x] = {ch: self.nominal[ch] for ch, v in writes.items()
                                   if ch in self.momentary and v != self.nominal[ch]}
            agent = self.agents[x]
            before = agent.state
            statuses_before = agent.statuses
            pairs_before = dict(agent.pair_statuses) if agent.pairs else {}
            waiting = self._undelivered[x]
            got = [m for m in inboxes[x] if is_control(m)]
            delivered = [k for k, q in enumerate(waiting) if any(q is m for m in got)]
            if delivered:
                self._undelivered[x] = [q for k, q in enumerate(waiting) if k not in delivered]
            self.recorder.clear()
            try:
                out = agent.tick(t, writes or None, inboxes[x], (p.event,) if p.event else (),
                                 (p.ground,) if p.ground else (), p.bus_event, p.bus_warning)
            except Exception as exc:  # a runtime bug: report it with the trace so far
                raw[2].append((x, p, writes, link_in[x], inboxes[x], StepOutputs(), {}, False, delivered, ()))
                self.steps.append(raw)
                self.crashed = True
                crash = RuntimeCrash(x, step, exc)
                crash.world = self
                raise crash from exc
            fr_call = None
            if out.decision is not None and self.recorder.decides:
                args, result = self.recorder.decides[-1]
                if result is out.decision:
                    fr_call = args
            cams_before = self.cams[x]
            cams = cams_before
            if agent.state.regime in self.ground_regimes and before.regime not in self.ground_regimes:
                cams = 0  # an episode ends on entry into the ground-controlled regime
            if self.escape_mode:
                for args, (_, _, taken) in self.recorder.fires:
                    # As the formation model counts: every autonomous (not ground) mode
                    # change into Escape, whatever caused it (FR, an event, an auto-switch).
                    if (taken is not None and args.get("origin") == "autonomous"
                            and taken.target == self.escape_mode and taken.source != self.escape_mode):
                        cams += 1
            self.cams[x] = cams
            statuses = agent.statuses
            peers: tuple[str, ...] = ()
            if agent.pairs:
                # more than two: the pairs whose diagnosis FD handed over (one FR call each); the
                # tick's diagnosis is the last of them (the last definition step's), else the first pair's
                peers = tuple(r for r in agent.remotes if before.app_running
                              and agent.pair_statuses[r] != pairs_before[r])
                if peers:
                    statuses = agent.pair_statuses[peers[-1]]
            # A quiet tick (same state object, no FR call, same CAM count) cannot violate a
            # property that held before: the checks below skip it.
            if not (agent.state is before and out.decision is None and cams == cams_before):
                observations[x] = Observation(x, step, before, agent.state, p, inboxes[x], out, fr_call,
                                              list(self.recorder.fires), cams_before, cams, statuses,
                                              self.ids.index(x), list(self.recorder.steps), self.n)
            outs[x] = out
            # FD hands FR a diagnosis only when it differs from the previous one it handed over,
            # which is the previous tick's diagnosis (FD runs only while the app runs).
            changed = bool(peers) if agent.pairs else before.app_running and statuses != statuses_before
            raw[2].append((x, p, writes, link_in[x], inboxes[x], out, statuses, changed, delivered, peers))
        for x in self.ids:
            for m in outs[x].messages:
                control = is_control(m)
                to = getattr(m, "to", "") if control else ""
                for y in self.remotes[x]:
                    if to and to != y:
                        continue  # addressed to another member: only its direction carries it
                    self.channels[(x, y)].push(m)
                    if control:
                        self._undelivered[y].append(m)
        self.pending = {x: Pending() for x in self.ids}
        self.step += 1
        self.ticks += 1
        self.steps.append(raw)
        # Every tick: a quiet tick leaves the members alone, but the link may still change
        # under them (delivery, loss), which properties over link counters see.
        found = self.checker.check(self, observations) if self.checker else []
        self.violations.extend(found)
        return found

    def _input_row(self, x, p: Pending, writes, link_in, inbox, out, statuses, changed=False,
                   delivered=(), peers=()) -> dict:
        healthy = self.agents[x].fd.healthy
        d = out.decision
        entry = {"id": x, "ground": ground_name(p.ground) if p.ground else None,
                 "event": p.event, "bus_event": p.bus_event, "bus_warning": p.bus_warning,
                 "telemetry": dict(p.telemetry), "link_in": link_in,
                 "received": [self._named(m, m.sender + ":", "") for m in inbox if not isinstance(m, StateOfHealth)],
                 "received_soh": sum(isinstance(m, StateOfHealth) for m in inbox),
                 "unhealthy": sorted(k for k, v in statuses.items() if v != healthy.get(k)),
                 "fr": None if d is None else {"level": d.level, "rule": d.rule, "gated": d.gated,
                                               "role_response": d.role_response,
                                               "mode_response": d.mode_response},
                 "sent": [self._named(m, "", ">" + getattr(m, "to", "")) for m in out.messages
                          if not isinstance(m, StateOfHealth)],
                 "diagnosis_changed": bool(changed), "delivered": list(delivered)}
        if p.ground is not None and p.ground.kind == "role":
            entry["ground_epoch"] = p.ground.epoch
        if self.n > 2:
            entry["peers"] = list(peers)  # the remotes of this tick's FR calls (changed pairs)
        return entry

    def _named(self, m: Message, before: str, after: str) -> str:
        """:func:`describe`, with more than two members also naming the sender (``before``) or
        the addressee (``after``, when the message has one)."""
        if self.n == 2:
            return describe(m)
        return before + describe(m) + (after if after != ">" else "")

    def telemetry_now(self, x: str) -> dict:
        """The channels of member ``x`` that differ from nominal now (what the fuzzer set)."""
        values = self.agents[x].db.values
        return {ch: v for ch, v in values.items() if ch in self.nominal and v != self.nominal[ch]
                and self.spec.channel[ch].source == "local"}

    def advance(self, ticks: int) -> list:
        """Tick ``ticks`` times (inputs queued now apply to the first); stop at a violation."""
        for _ in range(ticks):
            found = self.tick()
            if found:
                return found
        return []

    def clone(self) -> World:
        """An independent copy (agents, links, clock) sharing the spec, runtime and checker."""
        memo = {id(self.spec): self.spec, id(self.runtime): self.runtime, id(self.recorder): self.recorder,
                id(self.checker): self.checker, id(self.steps): list(self.steps), id(self.nominal): self.nominal}
        return copy.deepcopy(self, memo)

    def trace(self, failing_step: int | None = None) -> dict:
        """The run so far as a counterexample dict (shape of :func:`verify.trace.decode`)."""
        steps = []
        for step, snapshot, inputs in self.steps:
            row = self._rows(step, snapshot)
            row["inputs"] = [self._input_row(*i) for i in inputs]
            steps.append(row)
        if not self.crashed:  # a crash aborted the last tick: there is no state after it
            steps.append(self._rows(self.step, self._snapshot()))
        return {"failing_step": self.step - 1 if failing_step is None else failing_step,
                "members": list(self.ids), "steps": steps}
