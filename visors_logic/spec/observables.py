"""What a property in ``properties.yaml`` may read: the observables of the formation.

A property is an expression of the spec's expression language (:mod:`.expr`) over these names,
so it has exactly two interpreters, like guards: Python (``fuzz``, ``sim``) and Z3 (``prove``).
This module is the one list of names and types; :mod:`visors_logic.verify.observe` gives each
name its meaning over the member encoding (once, over an ``ops`` object, so the same function
reads a Z3 frame and a concrete runtime state).

Per member ``<m>`` (a spacecraft id of ``mission.yaml``)::

    <m>.role  <m>.mode  <m>.regime  <m>.bus     enum values of roles/modes/regimes/bus.yaml
    <m>.running                                 the hosted software (app) is running
    <m>.autonomous                              in a regime with autonomous transitions
    <m>.maneuvering                             running, in the maneuvering role, in a maneuvering mode
    <m>.epoch                                   the member's role epoch
    <m>.cams                                    autonomous entries into the CAM mode this episode

    <m>.<variable>                              each mode variable of modes.yaml (e.g. cam_done)

Of the whole formation, for any number of spacecraft (counts over the members)::

    formation.active                            members in the maneuvering role (roles.yaml)
    formation.maneuvering                       members maneuvering (as <m>.maneuvering)
    formation.autonomous                        members in an autonomous regime
    formation.running                           members whose hosted software runs
    formation.max_active                        the spec's bound K (roles.yaml max_active)
    formation.size                              the number of spacecraft (mission.yaml)

Per direction of the link ``link.<a>_to_<b>``: ``in_flight`` (messages in the channel) and
``fresh`` (messages in it the receiver would accept by epoch). In ``step`` properties every name
``x`` also has ``next(x)``, its value after the step, and the step's inputs can be read::

    <m>.ground_command                          the kind of ground command the member got this
                                                step: none, mode, regime, role, power_on,
                                                commissioned, bus
    <m>.event                                   the on-board event (GNC trigger) of the step,
                                                or none, e.g. cam_complete
    <m>.<status>                                each status of the diagnosis FD hands over
                                                this step (monitors.yaml), e.g. collision_risk
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from . import expr as E
from . import ir

# Names of the properties built into prove and fuzz (they read what the language cannot: FR
# decisions, inputs, counters). A properties.yaml entry may not reuse one; a test keeps this
# list equal to the built-in catalogues.
BUILT_IN_PROPERTIES = frozenset({
    "l2.complete", "l2.deterministic", "l2.role_wellformed", "l2.congruent",
    "fd.single_definition", "fd.conditions_can_fire", "fr.power_cycle_bounded",
    "modes.cam_flown_when_needed", "modes.safe_response_executed", "fr.no_handover_without_link",
    "fr.one_level_per_call", "fr.l3_preempts", "runtime.no_crash",
})

MEMBER_FIELDS: tuple[str, ...] = ("role", "mode", "regime", "bus", "running", "autonomous",
                                  "maneuvering", "epoch", "cams")
LINK_FIELDS: tuple[str, ...] = ("in_flight", "fresh")
# Counts over the members (``formation.<field>``), and the spec's constants beside them.
FORMATION_COUNTS: tuple[str, ...] = ("active", "maneuvering", "autonomous", "running")
FORMATION_CONSTANTS: tuple[str, ...] = ("max_active", "size")
# Spacecraft ids that would shadow the formation's and the link's own names.
RESERVED_MEMBER_IDS = frozenset({"formation", "link"})
# The kinds of ground command (the runtime's GroundCommand.kind), 'none' for no command.
GROUND_COMMAND_KINDS: tuple[str, ...] = ("none", "mode", "regime", "role", "power_on", "commissioned", "bus")


@dataclass(frozen=True)
class Vocabulary:
    """The ids the observables are typed with."""

    members: tuple[str, ...]
    roles: tuple[str, ...]
    modes: tuple[str, ...]
    regimes: tuple[str, ...]
    bus_states: tuple[str, ...]
    variables: tuple[tuple[str, E.Type], ...] = ()
    statuses: tuple[str, ...] = ()
    events: tuple[str, ...] = ()  # on-board (autonomous) triggers

    @staticmethod
    def of(spec: ir.Spec) -> Vocabulary:
        return Vocabulary(tuple(s.id for s in spec.spacecraft), spec.role_ids, spec.mode_ids,
                          spec.regime_ids, spec.bus.state_ids,
                          tuple((v.id, v.type) for v in spec.variables), tuple(s.id for s in spec.statuses),
                          tuple(t.id for t in spec.triggers if t.source == "autonomous"))

    def member_field_types(self) -> dict[str, E.Type]:
        return {"role": E.enum(*self.roles), "mode": E.enum(*self.modes),
                "regime": E.enum(*self.regimes), "bus": E.enum(*self.bus_states),
                "running": E.BOOL, "autonomous": E.BOOL, "maneuvering": E.BOOL,
                "epoch": E.INT, "cams": E.INT}


def link_directions(n: int) -> tuple[tuple[int, int], ...]:
    """The directions of the link between ``n`` members, as (sender, receiver) indices, sender
    first: for two members ((0, 1), (1, 0)), so direction ``x`` is what member ``x`` sends."""
    return tuple((x, y) for x in range(n) for y in range(n) if x != y)


def link_name(sender: str, receiver: str, field: str) -> str:
    return f"link.{sender}_to_{receiver}.{field}"


def reserved_clashes(vocab: Vocabulary) -> list[str]:
    """Variable or status ids that would shadow a member field (``<m>.role``) or each other."""
    taken = set(MEMBER_FIELDS) | {"ground_command", "event"}
    out = [v for v, _ in vocab.variables if v in taken]
    out += [st for st in vocab.statuses if st in taken or st in dict(vocab.variables)]
    return out


def state_symbols(vocab: Vocabulary) -> dict[str, E.Type]:
    """Every name an ``always`` property may read, with its type."""
    types = vocab.member_field_types()
    out: dict[str, E.Type] = {}
    for m in vocab.members:
        out.update({f"{m}.{f}": types[f] for f in MEMBER_FIELDS})
        out.update({f"{m}.{v}": t for v, t in vocab.variables if v not in types})
    out.update({f"formation.{f}": E.INT for f in (*FORMATION_COUNTS, *FORMATION_CONSTANTS)})
    for a in vocab.members:
        for b in vocab.members:
            if a != b:
                out.update({link_name(a, b, f): E.INT for f in LINK_FIELDS})
    return out


def input_symbols(vocab: Vocabulary) -> dict[str, E.Type]:
    """The inputs of a step a ``step`` property may read."""
    out: dict[str, E.Type] = {}
    state = state_symbols(vocab)
    for m in vocab.members:
        out[f"{m}.ground_command"] = E.enum(*GROUND_COMMAND_KINDS)
        out[f"{m}.event"] = E.enum("none", *vocab.events)
        out.update({f"{m}.{st}": E.BOOL for st in vocab.statuses if f"{m}.{st}" not in state})
    return out


def step_symbols(vocab: Vocabulary) -> dict[str, E.Type]:
    """The names of a ``step`` property: the state's, ``next(x)`` for each, and the inputs."""
    now = state_symbols(vocab)
    return {**now, **{next_name(n): t for n, t in now.items()}, **input_symbols(vocab)}


def next_name(name: str) -> str:
    return f"{E.NEXT}({name})"


def uses_next(tree: E.Expr) -> bool:
    return any(n.startswith(E.NEXT + "(") for n in E.names(tree))


def symbols_for(kind: str, vocab: Vocabulary) -> Mapping[str, E.Type]:
    return step_symbols(vocab) if kind == "step" else state_symbols(vocab)
