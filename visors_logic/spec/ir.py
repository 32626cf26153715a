"""The typed, immutable intermediate representation of a spec.

The front end (:mod:`visors_logic.spec.load`) builds one :class:`Spec` from the YAML files and
every backend (runtime, verify, codegen, sim) reads only this. All nodes are frozen dataclasses
holding tuples and frozensets, so a loaded spec cannot change under a running proof or machine.
Each node keeps the :class:`~visors_logic.spec.errors.Location` it came from (excluded from
equality) so backends can point a user back at the YAML.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

from .errors import Location
from .expr import Expr, Type

if TYPE_CHECKING:
    from .facts import Facts

NOWHERE = Location("<generated>")
Value = bool | int | float | str


def _loc() -> Location:
    return field(default=NOWHERE, compare=False, repr=False)


# ------------------------------------------------------------------ bus

@dataclass(frozen=True)
class BusState:
    id: str
    title: str
    loc: Location = _loc()


@dataclass(frozen=True)
class BusTransition:
    id: str
    source: str
    target: str
    trigger: str
    kind: str  # 'autonomous' | 'command'
    warning_s: tuple[float, ...] = ()
    loc: Location = _loc()


@dataclass(frozen=True)
class Bus:
    states: tuple[BusState, ...]
    initial: str
    hosts_software: str
    transitions: tuple[BusTransition, ...]

    @cached_property
    def state_ids(self) -> tuple[str, ...]:
        return tuple(s.id for s in self.states)


# ------------------------------------------------------------------ roles and regimes

@dataclass(frozen=True)
class Role:
    id: str
    maneuvers: bool
    title: str
    loc: Location = _loc()


@dataclass(frozen=True)
class RoleSwitch:
    """The role-switch protocol (roles.yaml ``role_switch``), read by every backend.

    ``epochs``: role messages carry the sender's epoch + 1 and are accepted only when strictly
    fresher than the receiver's; without epochs every role message that reaches a member whose
    ``accept_when`` holds is accepted (and no epoch ever changes). ``recv_switch``: what the L2
    table's RecvSwitch means for a passive member: ``on_command`` (promote only on a received
    handover) or ``self_promote`` (also promote on its own table row when ``accept_when``
    holds). ``demote_before_promote``: false makes a delegating active member send the handover
    and demote itself only at the start of its next step."""

    demote_before_promote: bool
    epoch_initial: int
    accept_when: Expr
    accept_when_text: str
    role_on_boot: str
    regime_on_boot: str
    loc: Location = _loc()
    epochs: bool = True
    recv_switch: str = "on_command"  # 'on_command' | 'self_promote'
    #: at most this many members hold the maneuvering role at once (K; 1 for VISORS)
    max_active: int = 1
    #: more than two members: a handover goes to the FR call's peer ('addressed') or to every
    #: remote ('broadcast'); the same thing with two
    handover: str = "addressed"


@dataclass(frozen=True)
class Regime:
    id: str
    title: str
    allowed_roles: frozenset[tuple[str, ...]]  # one role per spacecraft, in mission order
    autonomous_transitions: bool
    fault_response: bool
    reset_on_entry: tuple[str, ...]
    loc: Location = _loc()

    def role_combinations(self) -> list[tuple[str, ...]]:
        """The allowed roles as written for people: (this member, other member) pairs in both
        orders for two spacecraft; for more, each combination once (the order of members is
        free)."""
        if all(len(c) == 2 for c in self.allowed_roles):
            return sorted(self.allowed_roles)
        return sorted({tuple(sorted(c)) for c in self.allowed_roles})


@dataclass(frozen=True)
class RegimeTransition:
    id: str
    source: str
    target: str
    trigger: str
    kind: str
    loc: Location = _loc()


# ------------------------------------------------------------------ modes

@dataclass(frozen=True)
class Mode:
    id: str
    title: str
    nominal: bool
    maneuvers: bool
    loc: Location = _loc()
    meaning: str = ""  # one of vocabulary.MODE_MEANINGS, or ""


@dataclass(frozen=True)
class Variable:
    id: str
    type: Type
    initial: Value
    loc: Location = _loc()
    meaning: str = ""  # one of vocabulary.VARIABLE_MEANINGS, or ""


@dataclass(frozen=True)
class Trigger:
    id: str
    source: str  # 'ground' | 'autonomous'
    title: str
    loc: Location = _loc()
    meaning: str = ""  # one of vocabulary.TRIGGER_MEANINGS, or ""


@dataclass(frozen=True)
class ModeTransition:
    """One edge of the mission-mode machine.

    ``kind == 'command'`` edges fire only on a ground command trigger; ``autonomous`` edges fire
    only on on-board triggers and only in the listed ``regimes``. ``sets`` assigns mode variables.
    ``generated`` marks the edges expanded from ``command_any_to_any``.
    """

    id: str
    source: str
    target: str
    trigger: str
    kind: str
    guard: Expr | None
    guard_text: str
    sets: tuple[tuple[str, Value], ...]
    regimes: frozenset[str]
    cite: str = ""
    generated: bool = False
    loc: Location = _loc()


# ------------------------------------------------------------------ fault detection

@dataclass(frozen=True)
class Channel:
    id: str
    type: Type
    unit: str
    source: str  # 'local' | 'remote'
    nominal: Value
    title: str
    loc: Location = _loc()
    meaning: str = ""  # one of vocabulary.CHANNEL_MEANINGS, or ""


@dataclass(frozen=True)
class Status:
    """A diagnosed status. ``polarity='fault'``: true means the error is present; ``'working'``:
    true means the function works (the L2 table's 1)."""

    id: str
    group: str  # 'subsystem' | 'formation' | 'safety'
    polarity: str
    title: str
    subsystem: str = ""
    error: str = ""  # 'hw' | 'sw' for subsystem statuses
    loc: Location = _loc()
    meaning: str = ""  # one of vocabulary.STATUS_MEANINGS, or ""
    mirror: str = ""  # this status in the remote's view ("" = shared, or see Facts.mirror)


@dataclass(frozen=True)
class Subsystem:
    """A subsystem FD diagnoses and L1 acts on (monitors.yaml ``subsystems``, or the
    ``subsystem:`` of the subsystem statuses when that list is absent)."""

    id: str
    title: str
    loc: Location = _loc()
    meaning: str = ""  # one of vocabulary.SUBSYSTEM_MEANINGS, or ""


@dataclass(frozen=True)
class Condition:
    """``expr`` must hold continuously for ``persistence_s`` to count. When written as a Table 3
    row (channel, comparison, value) those fields are kept for the parallel-array backends."""

    expr: Expr
    text: str
    persistence_s: float
    channel: str = ""
    compare: str = ""
    value: Value | None = None
    cite: str = ""
    loc: Location = _loc()


@dataclass(frozen=True)
class Monitor:
    """Diagnoses the FAULT of ``status`` when its conditions combine true (``or``/``and``)."""

    status: str
    combine: str
    conditions: tuple[Condition, ...]
    loc: Location = _loc()


# ------------------------------------------------------------------ fault response

@dataclass(frozen=True)
class L1Rule:
    status: str
    subsystem: str
    action: str  # 'turn_off' | 'power_cycle'
    loc: Location = _loc()


@dataclass(frozen=True)
class L1:
    power_cycle_limit: int
    priority: int
    rules: tuple[L1Rule, ...]

    @cached_property
    def subsystems(self) -> tuple[str, ...]:
        seen: list[str] = []
        for r in self.rules:
            if r.subsystem not in seen:
                seen.append(r.subsystem)
        return tuple(seen)


@dataclass(frozen=True)
class L2Row:
    index: int  # 1-based, as printed in the paper
    pattern: str
    if_active: str
    if_passive: str
    mode: str
    priority: int
    loc: Location = _loc()

    def matches(self, bits: tuple[bool, ...]) -> bool:
        return all(c == "-" or (c == "1") == b for c, b in zip(self.pattern, bits))


@dataclass(frozen=True)
class L2Table:
    inputs: tuple[str, ...]
    rows: tuple[L2Row, ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class L3:
    """The escape rule. ``active_override`` (optional) gives an active member for which it holds
    ``override_response`` instead of ``if_active`` (the 2022 ConOps: a deputy responsible for a
    link loss stays in Safe)."""

    status: str
    if_active: str
    if_passive: str
    priority: int
    loc: Location = _loc()
    active_override: Expr | None = None
    active_override_text: str = ""
    override_response: str = "switch_to_safe"


@dataclass(frozen=True)
class AutoSwitch:
    """[CONOPS] chief auto-switch: a member in ``role`` for which ``when`` holds starts a buffer;
    if ``when`` still holds at the ``buffer_event``, it promotes itself without the other's
    approval, broadcasts a role-switch flag and takes the L3 escape. An active member that
    receives a fresher flag demotes itself (no role duplication after contact returns)."""

    role: str
    when: Expr
    when_text: str
    buffer_event: str
    loc: Location = _loc()


@dataclass(frozen=True)
class Holding:
    """[CONOPS] holding period: a new diagnosis is answered only at ``event`` (the end of the
    holding period), on the diagnosis current then, to catch a second, unsynchronized fault."""

    event: str
    loc: Location = _loc()


@dataclass(frozen=True)
class FaultResponse:
    order: tuple[str, ...]
    offnominal_gate: str  # 'at_least' | 'higher'
    l1: L1
    l2: L2Table
    l3: L3
    auto_switch: AutoSwitch | None = None
    holding: Holding | None = None


# ------------------------------------------------------------------ FMECA and assumptions

@dataclass(frozen=True)
class FmecaFault:
    function: str
    member: str
    onset: str
    cause: str = ""


@dataclass(frozen=True)
class FmecaScenario:
    id: str
    severity: int
    likelihood: int
    observability: int
    rpn: int
    faults: tuple[FmecaFault, ...] | None
    stated: str = ""
    loc: Location = _loc()


@dataclass(frozen=True)
class FmecaMatrix:
    id: str
    cite: str
    functions: tuple[str, ...]
    members: tuple[str, ...]
    scenarios: tuple[FmecaScenario, ...]


@dataclass(frozen=True)
class Link:
    """The inter-satellite link's allowed misbehaviour (assumptions.yaml ``link``): per direction
    at most ``capacity`` role messages in flight, and which of drop (lost), delay (kept without
    delivery), duplicate (delivered and kept) and reorder (delivered out of sending order) it
    may do. Without a ``link`` section the link may do all four with capacity 2."""

    capacity: int = 2
    drop: bool = True
    delay: bool = True
    duplicate: bool = True
    reorder: bool = True
    loc: Location = _loc()

    @property
    def behaviours(self) -> tuple[str, ...]:
        """The misbehaviours allowed, in the fixed order drop, delay, duplicate, reorder."""
        return tuple(b for b in ("drop", "delay", "duplicate", "reorder") if getattr(self, b))


@dataclass(frozen=True)
class Exclusion:
    """roles.yaml ``exclusion``: a member leaves out of the formation estimate it shares with the
    others (the virtual centre of seed 002, [AFF] Eqs. 13-20) every remote whose ``status``, in
    the diagnosis of that member's pair with it, is lost: a ``working`` status false, a ``fault``
    status true. ``status`` is one diagnosed from the remote (its monitor reads a ``source:
    remote`` channel), so each pair has its own. Read by the fleet loop
    (:mod:`visors_logic.fleet.sim`) only: no step, table, proof or generated code reads it."""

    status: str
    cite: str
    loc: Location = _loc()


@dataclass(frozen=True)
class Assumption:
    id: str
    text: str
    cite: str
    loc: Location = _loc()


@dataclass(frozen=True)
class PropertyDef:
    """A named principle of ``properties.yaml``: ``always`` (an invariant of the formation state)
    or ``step`` (a predicate of every transition; may read ``next(x)``). See
    :mod:`.observables` for the names it may read."""

    id: str
    text: str
    cite: str
    kind: str  # 'always' | 'step'
    expr: Expr
    source: str  # the expression text as written
    loc: Location = _loc()


@dataclass(frozen=True)
class Spacecraft:
    id: str
    title: str


# ------------------------------------------------------------------ the whole spec

@dataclass(frozen=True)
class Spec:
    name: str
    title: str
    source: str
    spacecraft: tuple[Spacecraft, ...]
    fd_period_s: float
    bus: Bus
    roles: tuple[Role, ...]
    role_switch: RoleSwitch
    regimes: tuple[Regime, ...]
    regime_initial: str
    regime_transitions: tuple[RegimeTransition, ...]
    modes: tuple[Mode, ...]
    mode_initial: str
    boot_default_mode: str
    variables: tuple[Variable, ...]
    triggers: tuple[Trigger, ...]
    mode_transitions: tuple[ModeTransition, ...]
    channels: tuple[Channel, ...]
    statuses: tuple[Status, ...]
    monitors: tuple[Monitor, ...]
    fault_response: FaultResponse
    fmeca: tuple[FmecaMatrix, ...] = ()
    assumptions: tuple[Assumption, ...] = ()
    properties: tuple[PropertyDef, ...] = ()
    link: Link = Link()
    subsystems: tuple[Subsystem, ...] = ()
    exclusion: Exclusion | None = None  # roles.yaml ``exclusion`` (the fleet's centre membership)

    @cached_property
    def facts(self) -> Facts:
        """What the backends know of this spec besides its tables, derived once
        (:mod:`.facts`: the ids' meanings, the regime and mode classes)."""
        from .facts import derive
        return derive(self)

    # Lookups, derived once. (cached_property writes the instance __dict__ directly, which a
    # frozen dataclass allows.)
    @cached_property
    def mode_ids(self) -> tuple[str, ...]:
        return tuple(m.id for m in self.modes)

    @cached_property
    def role_ids(self) -> tuple[str, ...]:
        return tuple(r.id for r in self.roles)

    @cached_property
    def regime_ids(self) -> tuple[str, ...]:
        return tuple(r.id for r in self.regimes)

    @cached_property
    def mode(self) -> dict[str, Mode]:
        return {m.id: m for m in self.modes}

    @cached_property
    def regime(self) -> dict[str, Regime]:
        return {r.id: r for r in self.regimes}

    @cached_property
    def role(self) -> dict[str, Role]:
        return {r.id: r for r in self.roles}

    @cached_property
    def trigger(self) -> dict[str, Trigger]:
        return {t.id: t for t in self.triggers}

    @cached_property
    def status(self) -> dict[str, Status]:
        return {s.id: s for s in self.statuses}

    @cached_property
    def channel(self) -> dict[str, Channel]:
        return {c.id: c for c in self.channels}

    @cached_property
    def variable(self) -> dict[str, Variable]:
        return {v.id: v for v in self.variables}

    @cached_property
    def maneuvering_role(self) -> str:
        return next(r.id for r in self.roles if r.maneuvers)

    @cached_property
    def non_maneuvering_role(self) -> str:
        return next(r.id for r in self.roles if not r.maneuvers)

