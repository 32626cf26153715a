"""The hypothesis state machine that fuzzes a World.

Rules. Every input rule queues inputs for the next tick and then lets ``wait`` ticks pass
(0: the next rule's inputs share the tick), so time moves on whatever rules hypothesis picks:

* ``advance(ticks)`` - 1 to 301 FD cycles, so persistence durations (1-5 min) and the 2-minute
  ISL silence timeout elapse; every tick is checked;
* ``telemetry_fault`` / ``telemetry_clear(member, fault)`` - set a local channel to a value
  that trips one of the spec's monitor conditions (prop temperature or pressure, heartbeats,
  radio current, planner failure, nav not converged, pointing error, collision risk from
  ``gnc_time_to_risk_s`` ...), or back to nominal; writes persist;
* ``link(sender, behaviour)`` - the behaviour of one direction of the ISL from now on
  (deliver, drop, delay, duplicate, reorder; :mod:`.harness`); with more than two members the
  rule picks a direction (sender, receiver), so one pair can lose contact while the others keep it;
* ``gnc_event`` - ``orbit_reached``, ``campaign_complete``, ``cam_complete`` (and a variant's
  timers), mostly one that has an enabled edge now, sometimes any;
* ``outage(member, what)`` - an autonomous bus event (bus fault, low battery, recharged), a
  bus-exit warning, or an FSW assert (momentary);
* ``ground_command`` - one ground command of any kind to one member; ``ground_procedure`` -
  the same kind of command to every member in one tick (take control, assign all roles with
  one epoch, start autonomy, a formation mode or bus command). Ground rules offer only commands
  the environment assumptions in force allow (:mod:`.assumptions`), judged on the state the
  command will meet and on the other commands of the same tick; with nothing allowed a ground
  rule only waits. (No preconditions: a rule whose precondition is often false is picked
  rarely by hypothesis.)

The ``initialize`` rule starts the run at launch, or brings the formation up as the ground would
(deploy, enter FRP, assign roles with a fresh epoch - ``max_active`` members active, the rest
passive -, commission, start autonomy, optionally a science campaign) through the same
checked ticks, so a trace is complete from launch; and it picks ``hands_off`` runs, in which
the ground never takes control, sets roles or cycles the bus (the run stays autonomous, where
the fault logic is).

Faults are local: a telemetry fault is written to the member's own channels (with more than two
members every pair's database gets it, as ``Agent`` writes it); what differs between the pairs
of one member is what each remote's state of health says and whether its direction of the link
delivers, which the ``link`` rule chooses per direction.
"""
from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field

from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from ..runtime.state import GroundCommand
from ..spec import ir
from . import assumptions as A
from .harness import FROM_SPEC, World, allowed_behaviours
from .properties import Checker, FuzzProperty, Violation

TICKS = (1, 2, 5, 10, 30, 61, 121, 301)
# Where a run starts; repeated entries weight the draw (shrinking prefers the first).
STARTS = ("autonomous", "science", "autonomous", "science", "frp", "launch")
# Ticks an input rule lets pass afterwards; shrinks towards 1.
WAIT = st.sampled_from((1, 0, 1, 2, 3, 5, 10, 30, 61, 121))
GROUND_KINDS = ("mode", "regime", "role", "mode", "bus", "other")
# Kinds of ground procedure (repeats weight the draw: roles and regimes matter most).
PROCEDURE_KINDS = ("regime", "roles", "mode", "regime", "roles", "mode", "bus")
HANDS_OFF = ("mode", "other")


class PropertyViolation(AssertionError):
    """A named property failed; carries the world (its trace) for the report."""

    def __init__(self, violation: Violation, world: World):
        self.violation, self.world = violation, world
        super().__init__(f"{violation.property} violated at step {violation.step}: {violation.message}")


_VIOLATION_TYPES: dict[str, type] = {}


def violation_error(violation: Violation, world: World) -> PropertyViolation:
    """A PropertyViolation subclass per property, so hypothesis shrinks each one separately
    (it tells failures apart by exception type and location)."""
    cls = _VIOLATION_TYPES.get(violation.property)
    if cls is None:
        name = "Violation_" + "".join(c if c.isalnum() else "_" for c in violation.property)
        cls = _VIOLATION_TYPES[violation.property] = type(name, (PropertyViolation,), {})
    return cls(violation, world)


@dataclass
class Config:
    spec: ir.Spec
    properties: list[FuzzProperty]
    in_force: tuple[str, ...]
    role_bound: int | None = FROM_SPEC  # default: the spec's link capacity
    other_bound: int | None = 4
    on_example: Callable[[World], None] = field(default=lambda world: None)


# ---------------------------------------------------------------- what the spec offers

def trip_value(channel: ir.Channel, compare: str, value):
    """A channel value for which ``channel <compare> value`` holds."""
    if channel.type.kind == "bool":
        if compare == "==":
            return bool(value)
        if compare == "!=":
            return not bool(value)
        return None
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return value if compare == "==" else None
    margin = max(1.0, abs(float(value)) * 0.5)
    result = {">": value + margin, ">=": value + margin, "<": value - margin, "<=": value - margin,
              "==": value, "!=": value + margin}.get(compare)
    if result is None:
        return None
    return int(result) if channel.type.kind == "int" else float(result)


def fault_catalog(spec: ir.Spec) -> list[tuple[str, object]]:
    """(local channel, value that trips a monitor condition) for every Table-3 style condition."""
    local = {c.id: c for c in spec.channels if c.source == "local"}
    out: list[tuple[str, object]] = []
    for m in spec.monitors:
        for c in m.conditions:
            if c.channel in local and c.compare:
                v = trip_value(local[c.channel], c.compare, c.value)
                if v is not None and (c.channel, v) not in out:
                    out.append((c.channel, v))
    return out


def gnc_events(spec: ir.Spec) -> list[str]:
    fr = set(spec.facts.mode_response_trigger.values())
    return [t.id for t in spec.triggers if t.source == "autonomous" and t.id not in fr]


def useful_events(world: World, events: list[str]) -> list[tuple[str, str]]:
    """(member, event) pairs that would do something in the current state."""
    rt = world.runtime
    timers = {getattr(getattr(rt, "holding", None), "event", None),
              getattr(getattr(rt, "auto_switch", None), "buffer_event", None)} - {None}
    out = []
    for x in world.ids:
        s = world.state(x)
        if not s.app_running:
            continue
        env = rt.guard_env(s, world.agents[x].statuses)
        for ev in events:
            if ev in timers or rt.modes.enabled(s.mode, ev, "autonomous", s.regime, env) is not None:
                out.append((x, ev))
    return out


def bus_events(spec: ir.Spec) -> list[str]:
    return sorted({t.trigger for t in spec.bus.transitions if t.kind == "autonomous"})


def ground_candidates(world: World, kind: str, x: str) -> list[GroundCommand]:
    spec = world.spec
    if kind == "mode":
        return [GroundCommand("mode", t.id) for t in spec.triggers if t.source == "ground"]
    if kind == "regime":
        return [GroundCommand("regime", t) for t in sorted({r.trigger for r in spec.regime_transitions
                                                            if r.kind == "command"})]
    if kind == "role":
        top = world.max_epoch()
        return [GroundCommand("role", r, e) for r in spec.role_ids for e in range(max(0, top - 1), top + 3)]
    if kind == "bus":
        return [GroundCommand("bus", t) for t in sorted({b.trigger for b in spec.bus.transitions
                                                        if b.kind == "command"})]
    if kind == "other":
        return [GroundCommand("power_on", s) for s in spec.fault_response.l1.subsystems] + \
            [GroundCommand("commissioned")]
    raise ValueError(kind)


def ground_options(world: World, kind: str, in_force: tuple[str, ...]) -> list[tuple[str, GroundCommand]]:
    """Every (member, command) of ``kind`` the assumptions in force allow for the next tick."""
    queued = {y: g for y in world.ids if (g := world.pending[y].ground) is not None}
    options = []
    for x in world.ids:
        if x in queued:
            continue
        for cmd in ground_candidates(world, kind, x):
            trial = dict(queued)
            trial[x] = cmd
            if A.allowed(world, trial, in_force):
                options.append((x, cmd))
    return options


def procedures(world: World, in_force: tuple[str, ...]) -> list[tuple[str, dict]]:
    """Ground procedures: the same kind of command to every member in one tick, as operators
    run them (take control, assign all roles with one epoch, start autonomy, a mode or bus
    command for the formation). Only those the assumptions in force allow."""
    spec, ids = world.spec, world.ids
    if any(world.pending[x].ground is not None for x in ids):
        return []
    out: list[tuple[str, dict]] = []
    regimes = sorted({t.trigger for t in spec.regime_transitions if t.kind == "command"})
    for trigger in regimes:
        out.append((f"regime {trigger}", {x: GroundCommand("regime", trigger) for x in ids}))
    top = world.max_epoch()
    for roles in itertools.product(spec.role_ids, repeat=len(ids)):
        for e in range(max(0, top - 1), top + 2):
            out.append((f"roles {'/'.join(roles)}@e{e}",
                        {x: GroundCommand("role", r, e) for x, r in zip(ids, roles)}))
    for kind in ("mode", "bus"):
        for cmd in ground_candidates(world, kind, ids[0]):
            out.append((f"{kind} {cmd.name}", {x: cmd for x in ids}))
    return [(name, cmds) for name, cmds in out if A.allowed(world, cmds, in_force)]


# ---------------------------------------------------------------- bring-up

def _raise_first(world: World, found: list[Violation]) -> None:
    if found:
        raise violation_error(found[0], world)


def queue_checked(world: World, x: str, cmd: GroundCommand, in_force: tuple[str, ...]) -> bool:
    queued = {y: g for y in world.ids if (g := world.pending[y].ground) is not None}
    queued[x] = cmd
    if world.pending[x].ground is not None or not A.allowed(world, queued, in_force):
        return False
    world.queue_ground(x, cmd)
    return True



def _command_next_nominal_mode(world, in_force) -> bool:
    """Ground-command every member along the first explicit command edge from their mode into a
    nominal mode (e.g. Preliminary Operations -> Standby); True if there was one."""
    spec, ids = world.spec, world.ids
    mode = world.state(ids[0]).mode
    edge = next((t for t in spec.mode_transitions if t.kind == "command" and not t.generated
                 and t.source == mode and spec.mode[t.target].nominal), None)
    if edge is None:
        return False
    for x in ids:
        queue_checked(world, x, GroundCommand("mode", edge.trigger), in_force)
    _raise_first(world, world.tick())
    return True


def bring_up(world: World, start: str, active, in_force: tuple[str, ...]) -> None:
    """Reach the start situation through ordinary, assumption-respecting ticks. ``active``: the
    member (or members, as many as roles.yaml's max_active) the ground makes active."""
    if start == "launch":
        return
    spec, ids = world.spec, world.ids
    actives = {active} if isinstance(active, str) else set(active)
    hosts = spec.bus.hosts_software
    # deploy: autonomous bus events until a command edge leads into FRP
    for _ in range(len(spec.bus.states)):
        bus = world.state(ids[0]).bus
        if any(t.source == bus and t.target == hosts and t.kind == "command" for t in spec.bus.transitions):
            break
        edge = next((t for t in spec.bus.transitions if t.source == bus and t.kind == "autonomous"), None)
        if edge is None:
            break
        for x in ids:
            world.queue_bus(x, edge.trigger)
        _raise_first(world, world.tick())
    enter = next((t for t in spec.bus.transitions if t.source == world.state(ids[0]).bus
                  and t.target == hosts and t.kind == "command"), None)
    if enter is not None:
        for x in ids:
            queue_checked(world, x, GroundCommand("bus", enter.trigger), in_force)
        _raise_first(world, world.tick())
    if start == "frp":
        return
    epoch = world.max_epoch() + 1
    for x in ids:
        role = spec.maneuvering_role if x in actives else spec.non_maneuvering_role
        queue_checked(world, x, GroundCommand("role", role, epoch), in_force)
    _raise_first(world, world.tick())
    _command_next_nominal_mode(world, in_force)
    nominal = spec.facts.nominal_regime
    go = next((t for t in spec.regime_transitions if t.kind == "command" and t.target == nominal
               and t.source == world.state(ids[0]).regime), None)
    if go is not None:
        for x in ids:
            queue_checked(world, x, GroundCommand("regime", go.trigger), in_force)
        _raise_first(world, world.tick())
    if start == "science":
        if _command_next_nominal_mode(world, in_force):
            # the Transfer's target orbit is reached ([CONOPS]): Science
            reached = spec.facts.gnc_event.get("orbit_reached") or next(iter(gnc_events(spec)), None)
            if reached:
                for x in ids:
                    world.queue_event(x, reached)
                _raise_first(world, world.tick())


# ---------------------------------------------------------------- the machine

def make_machine(config: Config) -> type[RuleBasedStateMachine]:
    spec = config.spec
    ids = tuple(s.id for s in spec.spacecraft)
    members = st.sampled_from(ids)
    # who the bring-up makes active: max_active members (two members: one of them, drawn as before)
    k = spec.role_switch.max_active
    actives = members if (len(ids), k) == (2, 1) else st.sampled_from(list(itertools.combinations(ids, k)))
    catalog = fault_catalog(spec)
    world0 = World(spec)
    directions = world0.directions
    momentary = [f for f in catalog if f[0] in world0.momentary]
    lasting = [f for f in catalog if f[0] not in world0.momentary]
    events = gnc_events(spec)
    outages = [("bus", b) for b in bus_events(spec)] + [("warning", None)] + \
        [("telemetry", f) for f in momentary]
    in_force = config.in_force

    class FormationFuzz(RuleBasedStateMachine):
        def __init__(self):
            super().__init__()
            self.world = World(spec, role_bound=config.role_bound, other_bound=config.other_bound)
            self.world.checker = Checker(spec, self.world.runtime, config.properties)
            config.on_example(self.world)

        def _ticks(self, n: int) -> None:
            _raise_first(self.world, self.world.advance(n))

        hands_off = False

        # ``hands_off`` runs (a form of swarm testing): the ground sends only mode, power-on and
        # commissioning commands - it never takes control, sets roles or cycles the bus - so the
        # run stays in the autonomous regimes, where most of the fault logic is.
        @initialize(start=st.sampled_from(STARTS), active=actives, hands_off=st.booleans())
        def start(self, start, active, hands_off):
            bring_up(self.world, start, active, in_force)
            self.hands_off = hands_off

        # -- time. Every input rule also lets ``wait`` ticks pass (0: the next rule's inputs
        # share the tick), so time moves on even when hypothesis's own swarm testing switches
        # the plain ``advance`` rule off for a run.
        @rule(ticks=st.sampled_from(TICKS))
        def advance(self, ticks):
            self._ticks(ticks)

        # -- telemetry faults (persist until cleared)
        def _telemetry(self, member, fault, tripped, wait):
            channel, value = fault
            self.world.queue_telemetry(member, channel, value if tripped else self.world.nominal[channel])
            self._ticks(wait)

        if lasting:
            @rule(member=members, fault=st.sampled_from(lasting), wait=WAIT)
            def telemetry_fault(self, member, fault, wait):
                self._telemetry(member, fault, True, wait)

            @rule(member=members, fault=st.sampled_from(lasting), wait=WAIT)
            def telemetry_clear(self, member, fault, wait):
                self._telemetry(member, fault, False, wait)

        # -- the link: one direction's behaviour (two members: the one from ``sender``)
        if len(ids) == 2:
            @rule(sender=members, behaviour=st.sampled_from(allowed_behaviours(spec.link)), wait=WAIT)
            def link(self, sender, behaviour, wait):
                self.world.set_link(sender, behaviour)
                self._ticks(wait)
        else:
            @rule(direction=st.sampled_from(directions), behaviour=st.sampled_from(allowed_behaviours(spec.link)),
                  wait=WAIT)
            def link(self, direction, behaviour, wait):
                self.world.set_link(direction, behaviour)
                self._ticks(wait)

        # -- GNC events: mostly one that does something now (an enabled mode edge, or the timer
        # a holding period / auto-switch buffer waits for), sometimes any event at any time
        if events:
            @rule(data=st.data(), anything=st.booleans(), wait=WAIT)
            def gnc_event(self, data, anything, wait):
                useful = useful_events(self.world, events)
                if useful and not anything:
                    member, event = data.draw(st.sampled_from(useful), label="event")
                else:
                    member = data.draw(members, label="member")
                    event = data.draw(st.sampled_from(events), label="event")
                self.world.queue_event(member, event)
                self._ticks(wait)

        # -- what stops an app: an autonomous bus event, a bus-exit warning, an FSW assert
        # (momentary). One rule for all of them, so runs are not mostly spent with software down.
        @rule(member=members, what=st.sampled_from(outages), wait=WAIT)
        def outage(self, member, what, wait):
            kind, value = what
            if kind == "warning":
                self.world.queue_bus(member, warning=True)
            elif kind == "bus":
                self.world.queue_bus(member, value)
            else:
                self.world.queue_telemetry(member, value[0], value[1])
            self._ticks(wait)

        # -- the ground, within the assumptions in force. No preconditions: a ground rule
        # with nothing allowed just lets time pass (preconditions that are often false make
        # hypothesis pick the rule rarely).
        @rule(data=st.data(), wait=WAIT)
        def ground_command(self, data, wait):
            """One ground command to one member."""
            kinds = [k for k in GROUND_KINDS if (not self.hands_off or k in HANDS_OFF)
                     and ground_options(self.world, k, in_force)]
            if kinds:
                kind = data.draw(st.sampled_from(kinds), label="kind")
                member, cmd = data.draw(st.sampled_from(ground_options(self.world, kind, in_force)),
                                        label="command")
                self.world.queue_ground(member, cmd)
            self._ticks(wait)

        @rule(data=st.data(), wait=WAIT)
        def ground_procedure(self, data, wait):
            """The same kind of ground command to every member in one tick."""
            self._procedure(data)
            self._ticks(wait)

        @rule(data=st.data(), wait=WAIT)
        def ground_procedure_2(self, data, wait):
            """(The same rule twice: operators run procedures more often than anything else.)"""
            self._procedure(data)
            self._ticks(wait)

        def _procedure(self, data):
            options = procedures(self.world, in_force)
            if options and (not self.hands_off or any(o[0].split()[0] in HANDS_OFF for o in options)):
                present = {name.split()[0] for name, _ in options}
                kinds = [k for k in PROCEDURE_KINDS if k in present and (not self.hands_off or k in HANDS_OFF)]
                kind = data.draw(st.sampled_from(kinds), label="kind")
                _, cmds = data.draw(st.sampled_from([o for o in options if o[0].split()[0] == kind]),
                                    label="procedure")
                for member, cmd in cmds.items():
                    self.world.queue_ground(member, cmd)

        @invariant()
        def properties_hold(self):
            checker = self.world.checker
            _raise_first(self.world, checker.check_state(self.world))

    FormationFuzz.__name__ = FormationFuzz.__qualname__ = f"Fuzz_{spec.name}"
    return FormationFuzz
