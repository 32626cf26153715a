"""The formation of the spec's N members as a symbolic transition system, generated from the IR.

N copies of :class:`~visors_logic.semantics.member.MemberEncoding` (identical code, as on
orbit) step in lock-step. Each direction (sender, receiver) of the inter-satellite link is a
channel of ``bound`` slots (default: the spec's link capacity) holding role messages (valid,
epoch, is_flag); with two members direction ``x`` is what member ``x`` sends to the other.

**More than two members** ([FM] "Distributed Characterization of Formation Health", Figure 6:
each member stores the most recent diagnosis of every remote; the L2 algorithm "addresses the
problem of selecting one response in a coordinated manner across two spacecraft, but it could
be extended"): the L2 table is applied **per pair**. Each FR call of a member is about one
remote, its *peer* of that step, whose statuses fill the table's ``*_remote`` inputs, and a
role message the call sends (a handover, or a delegating shutdown notice) is addressed to that
peer alone. The model lets the environment choose the peer each step (``peer``, an index into
the member's remotes in mission order), as it chooses the diagnosis, so every way of visiting
the pairs is covered. A member's inbox is what reaches it on every direction into it; of the
handovers in it the member takes the freshest (semantics/member.py), so the arrival order across
senders does not matter and the model is symmetric in its members. Principle 5 then holds per
message: a handover moves the one role it carries
from its sender (demoted first) to its addressee, so at most ``max_active`` (roles.yaml) roles
exist outside the ground regime.

Every step, per slot, the environment
chooses whether the message is delivered and whether it stays; so messages can be dropped (not
delivered, not kept), delayed (kept), duplicated (delivered and kept) and reordered (a new
message goes into a slot the environment picks; delivery is in slot order). A message sent into
a full slot is lost. The spec's ``link`` (assumptions.yaml) says which of these the link may do;
each one it may not do is a constraint on the environment's choice: no drop (every message is
delivered or kept, and a new one goes into a free slot), no delay (a message kept is one
delivered, i.e. duplicated), no duplicate (a delivered message is not kept), no reorder (a new
message goes into a slot above every kept one, and a newer message is delivered only when no
older one stays). Delivering everything and keeping nothing is always allowed, so the
constraints never block a step.

Faults are arbitrary: each step each member gets an arbitrary diagnosis (any status values,
changed or not), any GNC event, any autonomous bus event, a bus warning, and any ground command
(or none). The environment assumptions of the spec (``assumptions.yaml``) restrict only the
ground commands; each is a named predicate so proofs can report which ones they needed.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import z3

from ..runtime.step import Runtime
from ..semantics.member import MemberEncoding
from ..semantics.ops import Z3Ops
from ..spec import ir
from ..spec.observables import link_directions

MEMBERS = (0, 1)  # the members of a two-member formation (FormationModel.members in general)


@dataclass
class Frame:
    """The symbolic state (and, for transitions, inputs) at one time step."""

    members: list[dict]
    # channels[c]: slots (valid, epoch, is_flag) of direction c = model.directions[c]
    channels: list[list[tuple[Any, Any, Any]]]
    inputs: list[dict] = field(default_factory=list)
    link: list[dict] = field(default_factory=list)


class FormationModel:
    """Symbolic formation of the members of ``spec`` with channels of ``bound`` slots."""

    # The members are interchangeable: identical step, a channel per ordered pair with the same
    # constraints, initial state and assumptions alike for each (engine.houdini reduces by it).
    symmetric = True

    def __init__(self, spec: ir.Spec, bound: int | None = None, assumptions: tuple[str, ...] | None = None):
        self.spec = spec
        self.n = len(spec.spacecraft)
        self.members = tuple(range(self.n))
        self.directions = link_directions(self.n)
        # remotes[x]: the other members in mission order (a peer input indexes it)
        self.remotes = tuple(tuple(y for y in self.members if y != x) for x in self.members)
        self.max_active = spec.role_switch.max_active
        self.link_spec = spec.link
        self.bound = spec.link.capacity if bound is None else bound
        self.ops = Z3Ops()
        self.enc = MemberEncoding(spec, self.ops)
        self.d = self.enc.d
        self.runtime = Runtime(spec)
        declared = [a.id for a in spec.assumptions]
        self.assumption_ids = tuple(a for a in ENV_ASSUMPTIONS if a in declared) \
            if assumptions is None else tuple(assumptions)

    # ---------------------------------------------------------------- variables
    def frame(self, i: int) -> Frame:
        ops, d = self.ops, self.d
        members = []
        for x in self.members:
            p = f"m{x}_"
            members.append({
                "bus": ops.enum_var(f"{p}bus@{i}", d.bus), "app": z3.Bool(f"{p}app@{i}"),
                "mode": ops.enum_var(f"{p}mode@{i}", d.modes), "role": ops.enum_var(f"{p}role@{i}", d.roles),
                "regime": ops.enum_var(f"{p}regime@{i}", d.regimes),
                "vars": {v.id: self._var(f"{p}{v.id}@{i}", v) for v in self.spec.variables},
                "epoch": z3.Int(f"{p}epoch@{i}"), "prio": z3.Int(f"{p}prio@{i}"),
                "cycles": [z3.Int(f"{p}cycles_{s}@{i}") for s in d.subsystems],
                "on": [z3.Bool(f"{p}on_{s}@{i}") for s in d.subsystems],
                "commissioned": z3.Bool(f"{p}commissioned@{i}"), "cams": z3.Int(f"{p}cams@{i}"),
                "holding": z3.Bool(f"{p}holding@{i}"), "pending": z3.Bool(f"{p}pending@{i}"),
                "demote": z3.Bool(f"{p}demote@{i}"),
            })
        channels = [[(z3.Bool(f"ch{c}_{k}_valid@{i}"), z3.Int(f"ch{c}_{k}_epoch@{i}"),
                      z3.Bool(f"ch{c}_{k}_flag@{i}"))
                     for k in range(self.bound)] for c in self.channel_names()]
        return Frame(members, channels)

    def channel_names(self) -> list[str]:
        """Each direction's name in Z3 variable names: the sender for two members (as always),
        sender and receiver for more."""
        if self.n == 2:
            return [str(x) for x, _ in self.directions]
        return [f"{x}to{y}" for x, y in self.directions]  # unambiguous for any N (1to11, 11to1)

    def into(self, y: int) -> list[int]:
        """The directions into member ``y``, in sender order."""
        return [c for c, (_, r) in enumerate(self.directions) if r == y]

    def _var(self, name: str, v: ir.Variable):
        if v.type.kind == "enum":
            return self.ops.enum_var(name, v.type.values)
        return z3.Bool(name) if v.type.kind == "bool" else z3.Int(name)

    def add_inputs(self, f: Frame, i: int) -> None:
        ops, d = self.ops, self.d
        f.inputs = []
        for x in self.members:
            p = f"in{x}_"
            f.inputs.append({
                "statuses": {s.id: z3.Bool(f"{p}{s.id}@{i}") for s in self.spec.statuses},
                "changed": z3.Bool(f"{p}changed@{i}"),
                "event": ops.enum_var(f"{p}event@{i}", d.events),
                "ground": ops.enum_var(f"{p}ground@{i}", d.ground),
                "ground_epoch": z3.Int(f"{p}ground_epoch@{i}"),
                "bus_event": ops.enum_var(f"{p}bus_event@{i}", d.bus_events),
                "warning": z3.Bool(f"{p}warning@{i}"),
            })
            if self.n > 2:  # the remote this step's FR call is about (see the module docstring)
                f.inputs[-1]["peer"] = z3.Int(f"{p}peer@{i}")
        f.link = [{"deliver": [z3.Bool(f"ch{c}_{k}_deliver@{i}") for k in range(self.bound)],
                   "stay": [z3.Bool(f"ch{c}_{k}_stay@{i}") for k in range(self.bound)],
                   "slot": z3.Int(f"ch{c}_slot@{i}")} for c in self.channel_names()]

    # ---------------------------------------------------------------- system
    def init(self, f: Frame):
        """Both members as the runtime creates them (at launch); both channels empty."""
        ops = self.ops
        start = self.enc.concrete_initial(self.runtime.initial_state())
        parts = [self.equal(m, start) for m in f.members]
        parts += [z3.Not(valid) for ch in f.channels for valid, _, _ in ch]
        parts += [epoch == 0 for ch in f.channels for _, epoch, _ in ch]
        parts += [z3.Not(flag) for ch in f.channels for _, _, flag in ch]
        return ops.and_(*parts)

    def equal(self, a: dict, b: dict):
        parts = []
        for k in MemberEncoding.STATE_FIELDS:
            if k == "vars":
                parts += [a[k][v] == b[k][v] for v in self.enc.var_ids]
            elif k in ("cycles", "on"):
                parts += [x == y for x, y in zip(a[k], b[k])]
            else:
                parts.append(a[k] == b[k])
        return z3.And(*parts)

    def trans(self, f: Frame, g: Frame):
        """T(f, g) given f's inputs; also returns the per-member step outputs."""
        ops = self.ops
        parts, outs = [], []
        for x in self.members:
            inbox = [(ops.and_(valid, deliver), epoch, flag)
                     for c in self.into(x)
                     for (valid, epoch, flag), deliver in zip(f.channels[c], f.link[c]["deliver"])]
            inp = dict(f.inputs[x])
            inp["inbox"] = inbox
            nxt, out = self.enc.step(f.members[x], inp)
            outs.append(out)
            parts.append(self.equal(g.members[x], nxt))
            if self.n > 2:
                parts.append(z3.And(inp["peer"] >= 0, inp["peer"] < self.n - 1))
        for c, (x, y) in enumerate(self.directions):
            send_valid, send_epoch, send_flag = outs[x]["send"]
            if self.n > 2 and self.spec.role_switch.handover == "addressed":  # to this step's peer only
                send_valid = ops.and_(send_valid, f.inputs[x]["peer"] == self.remotes[x].index(y))
            link = f.link[c]
            parts.append(z3.And(link["slot"] >= 0, link["slot"] < self.bound))
            for k, ((valid, epoch, flag), (valid2, epoch2, flag2)) in enumerate(zip(f.channels[c], g.channels[c])):
                kept = ops.and_(valid, link["stay"][k])
                placed = ops.and_(send_valid, link["slot"] == k, ops.not_(kept))
                parts.append(valid2 == ops.or_(kept, placed))
                parts.append(epoch2 == ops.ite(placed, send_epoch, epoch))
                parts.append(flag2 == ops.ite(placed, send_flag, flag))
            parts += self.link_constraints(f.channels[c], link, send_valid)
        return ops.and_(*parts), outs

    def link_constraints(self, channel, link, send_valid) -> list:
        """What the spec's link may not do, as constraints on one direction's choices."""
        spec, parts = self.link_spec, []
        kept = [z3.And(valid, stay) for (valid, _, _), stay in zip(channel, link["stay"])]
        for k, ((valid, _, _), deliver, stay) in enumerate(zip(channel, link["deliver"], link["stay"])):
            if not spec.drop:
                parts.append(z3.Implies(valid, z3.Or(deliver, stay)))
                parts.append(z3.Implies(z3.And(send_valid, link["slot"] == k), z3.Not(kept[k])))
            if not spec.delay:
                parts.append(z3.Implies(z3.And(valid, stay), deliver))
            if not spec.duplicate:
                parts.append(z3.Implies(z3.And(valid, deliver), z3.Not(stay)))
            if not spec.reorder:
                later = [kept[j] for j in range(k + 1, self.bound)]
                if later:
                    parts.append(z3.Implies(z3.And(send_valid, link["slot"] == k), z3.Not(z3.Or(*later))))
                older_stays = [kept[i] for i in range(k)]
                if older_stays:
                    parts.append(z3.Implies(z3.And(valid, deliver), z3.Not(z3.Or(*older_stays))))
        return parts

    # ---------------------------------------------------------------- environment assumptions
    def assumption(self, name: str, f: Frame):
        return ENV_ASSUMPTIONS[name](self, f)

    def assumptions(self, f: Frame, only: tuple[str, ...] | None = None) -> dict[str, Any]:
        names = self.assumption_ids if only is None else only
        return {n: self.assumption(n, f) for n in names}

    # -- helpers for predicates
    def ground_is(self, f: Frame, x: int, prefix: str):
        names = [g for g in self.d.ground if g.startswith(prefix)]
        return self.ops.or_(*[f.inputs[x]["ground"] == self.ops.enum(self.d.ground, g) for g in names]) \
            if names else self.ops.false

    def in_regimes(self, m: dict, regimes) -> Any:
        return self.enc.is_one_of(m["regime"], list(regimes), self.enc.regime_c)

    def active_count(self, f: Frame):
        a = self.enc.role_c(self.enc.active)
        return z3.Sum(*[z3.If(m["role"] == a, 1, 0) for m in f.members])

    def too_many_active(self, f: Frame):
        """More members hold the maneuvering role than roles.yaml's max_active (for VISORS:
        both active)."""
        return self.active_count(f) > self.max_active

    def any_autonomous(self, f: Frame):
        return z3.Or(*[self.enc.autonomous(m) for m in f.members])


def _role_epoch_fresh(model: FormationModel, f: Frame):
    parts = []
    for x in model.members:
        # Above both members' reported epochs. A message in flight carries at most its sender's
        # epoch, and epochs never decrease, so this is also above every epoch on the link: the
        # ground needs no view of the link to keep it.
        e = f.inputs[x]["ground_epoch"]
        fresh = [e > m["epoch"] for m in f.members]
        parts.append(z3.Implies(model.ground_is(f, x, "role__"), z3.And(*fresh)))
    return z3.And(*parts)


def _roles_only_on_ground(model: FormationModel, f: Frame):
    ground = model.spec.facts.ground_regimes
    both = z3.And(*[model.in_regimes(m, ground) for m in f.members])
    return z3.And(*[z3.Implies(model.ground_is(f, x, "role__"), both) for x in model.members])


def _autonomy_needs_one_active(model: FormationModel, f: Frame):
    enc = model.enc
    nominal = model.spec.facts.nominal_regime
    starts = [t.trigger for t in model.spec.regime_transitions
              if t.kind == "command" and t.target == nominal]
    a, p = enc.role_c(enc.active), enc.role_c(enc.passive)
    # max_active members active, every other passive (for two members with max_active 1:
    # one active, one passive).
    roles = z3.And(model.active_count(f) == model.max_active,
                   *[z3.Or(m["role"] == a, m["role"] == p) for m in f.members])
    # Roles are settled before autonomy starts: no role command in that same step.
    no_role_cmd = z3.Not(z3.Or(*[model.ground_is(f, y, "role__") for y in model.members]))
    # What the ground can see in telemetry: every member reports the same role epoch (as
    # after assigning all roles together with one fresh epoch, or after a completed
    # handover). Messages carry at most their sender's epoch, so none is fresh then.
    # Without epochs (roles.yaml) there is nothing the ground could check.
    epochs = [m["epoch"] for m in f.members]
    settled = z3.And(*[e == epochs[0] for e in epochs[1:]]) if model.spec.role_switch.epochs \
        else z3.BoolVal(True)
    parts = []
    for x in model.members:
        cmd = model.ops.or_(*[f.inputs[x]["ground"] == model.ops.enum(model.d.ground, f"regime__{t}")
                              for t in starts if f"regime__{t}" in model.d.ground])
        parts.append(z3.Implies(cmd, z3.And(roles, settled, no_role_cmd)))
    return z3.And(*parts)


ENV_ASSUMPTIONS: dict[str, Callable[[FormationModel, Frame], Any]] = {
    "ground.role_epoch_fresh": _role_epoch_fresh,
    "ground.no_roles_in_autonomy": _roles_only_on_ground,
    "ground.autonomy_needs_one_active": _autonomy_needs_one_active,
}
