"""The meaning of each formation observable of :mod:`visors_logic.spec.observables`.

Written once over the member encoding's ``ops``: with :class:`~.ops.Z3Ops` it reads a frame of
the formation model (``prove``), with :class:`~.ops.PyOps` a concrete runtime state converted
by :meth:`~.encode.MemberEncoding.concrete_initial` (``fuzz``). A property of ``properties.yaml``
is therefore one definition evaluated on both, by the expression language's two interpreters.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..semantics.exprs import interpret
from ..semantics.member import MemberEncoding
from ..spec import expr as E
from ..spec import ir
from ..spec.observables import (
    FORMATION_CONSTANTS,
    FORMATION_COUNTS,
    GROUND_COMMAND_KINDS,
    LINK_FIELDS,
    MEMBER_FIELDS,
    Vocabulary,
    link_directions,
    link_name,
    next_name,
    state_symbols,
    step_symbols,
)

Slot = tuple[Any, Any, Any]  # (valid, epoch, is_flag), as in the formation model's channels


def member_values(enc: MemberEncoding, m: dict) -> dict[str, Any]:
    """Each member field of ``m`` (an encoding state) as a term of ``enc.ops``."""
    values = {"role": m["role"], "mode": m["mode"], "regime": m["regime"], "bus": m["bus"],
              "running": m["app"], "autonomous": enc.autonomous(m),
              "maneuvering": enc.maneuvering(m), "epoch": m["epoch"], "cams": m["cams"]}
    assert tuple(values) == MEMBER_FIELDS
    for v in enc.var_ids:
        values.setdefault(v, m["vars"][v])
    return values


def ground_kind(name: str) -> str:
    """The kind of a ground command named as in the encoding's domain (``mode__cmd_x``)."""
    if name == "commissioned":
        return "commissioned"
    kind = name.split("__", 1)[0]
    return kind if kind in GROUND_COMMAND_KINDS else "none"


def input_values(enc: MemberEncoding, inp: dict) -> dict[str, Any]:
    """A member's step inputs: the kind of ground command, the on-board event, and each status
    of the diagnosis."""
    ops = enc.ops
    kinds = GROUND_COMMAND_KINDS
    g = inp["ground"]
    if ops.symbolic:
        kind = ops.enum(kinds, "none")
        for name in enc.d.ground:
            kind = ops.ite(ops.eq(g, ops.enum(enc.d.ground, name)), ops.enum(kinds, ground_kind(name)), kind)
    else:
        kind = ground_kind(g)
    events = ("none", *(t.id for t in enc.spec.triggers if t.source == "autonomous"))
    ev = inp.get("event", "none")
    if ops.symbolic:
        event = ops.enum(events, "none")
        for name in enc.d.events:
            if name in events:
                event = ops.ite(ops.eq(ev, ops.enum(enc.d.events, name)), ops.enum(events, name), event)
    else:
        event = ev if ev in events else "none"
    values: dict[str, Any] = {"ground_command": kind, "event": event}
    for sid, term in inp["statuses"].items():
        values.setdefault(sid, term)
    return values


def link_values(enc: MemberEncoding, channel: Sequence[Slot], receiver: dict) -> dict[str, Any]:
    """The counters of one direction of the link: messages in it, and those the receiver would
    accept by epoch (strictly greater than its own; with ``epochs: false`` in roles.yaml every
    role message in flight is one the receiver would accept)."""
    ops = enc.ops
    one, zero = ops.int(1), ops.int(0)
    in_flight, fresh = zero, zero
    for valid, epoch, _flag in channel:
        in_flight = ops.add(in_flight, ops.ite(valid, one, zero))
        acceptable = ops.gt(epoch, receiver["epoch"]) if enc.epochs else ops.true
        fresh = ops.add(fresh, ops.ite(ops.and_(valid, acceptable), one, zero))
    values = {"in_flight": in_flight, "fresh": fresh}
    assert tuple(values) == LINK_FIELDS
    return values


def formation_values(enc: MemberEncoding, per_member: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The counts over the members (``formation.active`` ...) and the spec's constants."""
    ops = enc.ops
    one, zero = ops.int(1), ops.int(0)
    active = enc.role_c(enc.active)
    tests = {"active": [ops.eq(v["role"], active) for v in per_member],
             "maneuvering": [v["maneuvering"] for v in per_member],
             "autonomous": [v["autonomous"] for v in per_member],
             "running": [v["running"] for v in per_member]}
    assert tuple(tests) == FORMATION_COUNTS
    out: dict[str, Any] = {}
    for name, terms in tests.items():
        total = zero
        for t in terms:
            total = ops.add(total, ops.ite(t, one, zero))
        out[name] = total
    out["max_active"] = ops.int(enc.spec.role_switch.max_active)
    out["size"] = ops.int(len(per_member))
    assert tuple(out) == (*FORMATION_COUNTS, *FORMATION_CONSTANTS)
    return out


def state_env(enc: MemberEncoding, ids: Sequence[str], members: Sequence[dict],
              channels: Sequence[Sequence[Slot]]) -> dict[str, Any]:
    """Name -> term for every observable of one formation state. ``channels[c]`` carries the
    messages of direction ``c`` of :func:`~visors_logic.spec.observables.link_directions` (for
    two members: ``channels[x]`` is what member ``x`` sent to the other)."""
    env: dict[str, Any] = {}
    per_member = []
    for name, m in zip(ids, members):
        values = member_values(enc, m)
        per_member.append(values)
        env.update({f"{name}.{k}": v for k, v in values.items()})
    env.update({f"formation.{k}": v for k, v in formation_values(enc, per_member).items()})
    for c, (x, y) in enumerate(link_directions(len(ids))):
        lv = link_values(enc, channels[c], members[y])
        env.update({link_name(ids[x], ids[y], k): v for k, v in lv.items()})
    return env


def inputs_env(enc: MemberEncoding, ids: Sequence[str], inputs: Sequence[dict]) -> dict[str, Any]:
    """Name -> term for the inputs of one step (``inputs[x]`` as the formation model's)."""
    env: dict[str, Any] = {}
    for x, inp in zip(ids, inputs):
        env.update({f"{x}.{k}": v for k, v in input_values(enc, inp).items()})
    return env


def step_env(now: dict[str, Any], after: dict[str, Any], inputs: dict[str, Any] | None = None) -> dict[str, Any]:
    env = {**now, **{next_name(k): v for k, v in after.items()}}
    if inputs:
        env.update({k: v for k, v in inputs.items() if k not in env})
    return env


class Observer:
    """Evaluates the properties of a spec on formation states with one ``ops``."""

    def __init__(self, spec: ir.Spec, enc: MemberEncoding):
        self.spec = spec
        self.enc = enc
        self.ids = tuple(s.id for s in spec.spacecraft)
        vocab = Vocabulary.of(spec)
        self.symbols = {"always": state_symbols(vocab), "step": step_symbols(vocab)}
        self._frames: dict[int, tuple[Any, dict[str, Any]]] = {}
        self._inputs: dict[int, tuple[Any, dict[str, Any]]] = {}
        self._compiled: dict[str, Any] = {}

    def state(self, members: Sequence[dict], channels: Sequence[Sequence[Slot]]) -> dict[str, Any]:
        return state_env(self.enc, self.ids, members, channels)

    def frame(self, f) -> dict[str, Any]:
        """:meth:`state` of a formation-model frame, built once per frame (frames are shared
        by every unrolling of a model, so each is observed once)."""
        hit = self._frames.get(id(f))
        if hit is None or hit[0] is not f:
            hit = (f, self.state(f.members, f.channels))
            self._frames[id(f)] = hit
        return hit[1]

    def inputs(self, inputs: Sequence[dict]) -> dict[str, Any]:
        return inputs_env(self.enc, self.ids, inputs)

    def frame_inputs(self, f) -> dict[str, Any]:
        """:meth:`inputs` of a formation-model frame, built once per frame."""
        hit = self._inputs.get(id(f))
        if hit is None or hit[0] is not f:
            hit = (f, self.inputs(f.inputs))
            self._inputs[id(f)] = hit
        return hit[1]

    def holds(self, prop: ir.PropertyDef, now: dict[str, Any], after: dict[str, Any] | None = None,
              inputs: dict[str, Any] | None = None):
        """The property's truth value (a Z3 formula or a bool) in state ``now`` (and, for step
        properties, the state ``after`` the step and the step's ``inputs``)."""
        if prop.kind == "step":
            if after is None:
                raise ValueError(f"step property {prop.id} needs the state after the step")
            env = step_env(now, after, inputs)
        else:
            env = now
        return self.holds_in(prop, env)

    def holds_in(self, prop: ir.PropertyDef, env: dict[str, Any]):
        """The property in a ready environment (state, ``next(...)`` and inputs as needed).
        Concrete ops evaluate the expression with the language's Python interpreter, compiled
        once per property (tests/verify/test_exprs.py holds it equal to the Z3 one)."""
        if self.enc.ops.symbolic:
            return interpret(prop.expr, self.enc.ops, env, self.symbols[prop.kind])
        fn = self._compiled.get(prop.id)
        if fn is None:
            fn = self._compiled[prop.id] = E.compile_python(prop.expr)
        return bool(fn(env))

__all__ = ["Observer", "member_values", "link_values", "state_env", "step_env"]
