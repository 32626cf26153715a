"""The input abstraction and small bounds under which SPIN, Z3 and the runtime's explicit-state
exploration decide *the same* finite system (``prove --cross-check spin``).

The formation model (:mod:`.formation`) lets the environment pick, every step and per member,
any of 2^14 diagnoses (changed or not), any event, ground command, bus event and warning at
once: fine for Z3, hopeless for explicit-state search. The cross-check therefore decides a
*restricted* formation, the same for every engine:

* **One input per member per step.** Each member gets exactly one of: nothing (the healthy
  diagnosis, unchanged); a *changed diagnosis* that is the healthy one or differs from it in
  exactly one status (each status of ``monitors.yaml`` flipped to its faulty value, one at a
  time); one GNC event; one ground command; one autonomous bus event; a bus warning. All other
  inputs of that step are idle and the diagnosis is the healthy one. With ``interleave`` at
  most one member gets a non-idle input per step.
* **The link** is unrestricted within the spec's ``link`` options (drop, delay, duplicate,
  reorder, capacity = ``bound`` slots), exactly as in the formation model.
* **Fresh ground epochs.** A ground role command carries the epoch ``1 + max`` of both members'
  epochs and every role message in flight (so ``ground.role_epoch_fresh`` holds by
  construction); every other input carries epoch 0 (unread).
* **Bounded counters.** A state in which some epoch (of a member or of a message in flight)
  exceeds ``epoch_cap``, or a ghost CAM counter exceeds ``cams_cap``, has no successor (it is
  still checked). Every other integer of the state is bounded by the spec itself (priorities,
  power-cycle counters below the limit), so the restricted system is finite.

This is an under-approximation of the formation model: a property violated here is violated in
the full model (the trace is a trace of the full model, with these inputs); a property proved
here is proved only for the restricted system. The cross-check compares *engines*, not the
restriction: every engine gets the same restriction (for Z3 an extra always-on constraint on
each step's inputs and source state, :class:`RestrictedModel`), so any disagreement is a bug in
an engine, in the Promela translation, or (for the runtime exploration) a difference between
the runtime and the encoding.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import z3

from ..semantics.member import NONE
from ..spec import ir
from .formation import MEMBERS, FormationModel, Frame


@dataclass(frozen=True)
class Abstraction:
    epoch_cap: int = 1
    cams_cap: int = 1
    interleave: bool = True
    bound: int | None = 1  # channel slots per direction (None: the spec's link capacity)
    # Smaller bounds still: only the choices with these labels (``idle`` is always kept), e.g.
    # ("bus:deployed", "ground:bus__cmd_enter_frp", "diagnosis:collision_risk"); None: all.
    inputs: tuple[str, ...] | None = None

    def describe(self) -> str:
        who = "one member per step, or role commands to both" if self.interleave else "each member"
        only = "" if self.inputs is None else f" (only {', '.join(self.inputs)})"
        return (f"one input per step ({who}){only}: idle | a changed diagnosis with at most one status "
                f"faulty | one event | one ground command (fresh epoch) | one bus event | a bus warning; "
                f"epochs <= {self.epoch_cap}, CAM counters <= {self.cams_cap}")


@dataclass(frozen=True)
class Choice:
    """One member's input in one step of the restricted system."""

    label: str
    statuses: tuple[tuple[str, bool], ...]  # the full diagnosis
    changed: bool = False
    event: str = NONE
    ground: str = NONE
    bus_event: str = NONE
    warning: bool = False

    @property
    def idle(self) -> bool:
        return self.label == "idle"


def healthy(spec: ir.Spec) -> dict[str, bool]:
    return {s.id: s.polarity == "working" for s in spec.statuses}


def choices(spec: ir.Spec, d) -> list[Choice]:
    """Every input one member may get in one step (``d``: the encoding's Domains); idle first."""
    ok = healthy(spec)
    base = tuple(ok.items())
    out = [Choice("idle", base), Choice("diagnosis:healthy", base, changed=True)]
    for s in spec.statuses:
        diag = dict(ok)
        diag[s.id] = not ok[s.id]
        out.append(Choice(f"diagnosis:{s.id}", tuple(diag.items()), changed=True))
    out += [Choice(f"event:{e}", base, event=e) for e in d.events if e != NONE]
    out += [Choice(f"ground:{g}", base, ground=g) for g in d.ground if g != NONE]
    out += [Choice(f"bus:{b}", base, bus_event=b) for b in d.bus_events if b != NONE]
    out.append(Choice("warning", base, warning=True))
    return out


def formation_inputs(spec: ir.Spec, d) -> tuple[str, ...]:
    """The choices that drive the formation logic: diagnoses of the L2 inputs and the L3 status
    (not the L1 subsystem statuses, whose power cycles and turn-offs only multiply states),
    every event, bus event and the warning, and every ground command except powering a
    subsystem on (a no-op without L1 faults)."""
    fr = spec.fault_response
    keep = set(fr.l2.inputs) | {fr.l3.status}
    out = []
    for c in choices(spec, d):
        kind, _, what = c.label.partition(":")
        if c.idle or (kind == "diagnosis" and what != "healthy" and what not in keep):
            continue
        if kind == "ground" and what.startswith("power_on__"):
            continue
        out.append(c.label)
    return tuple(out)


def default_abstraction(spec: ir.Spec) -> Abstraction:
    """The restriction ``prove --cross-check spin`` and ``generate --backend promela`` use."""
    from ..semantics.member import Domains
    return Abstraction(inputs=formation_inputs(spec, Domains.of(spec)))


def is_role_command(ground: str) -> bool:
    return ground.startswith("role__")


class RestrictedModel(FormationModel):
    """The formation model with the abstraction's restriction as an always-on assumption
    (named ``abstraction``): every engine of :mod:`.prove` then decides the restricted system."""

    RESTRICTION = "abstraction"
    symmetric = False  # the restriction is not checked to treat the members alike

    def __init__(self, spec: ir.Spec, abstraction: Abstraction = Abstraction(),
                 assumptions: tuple[str, ...] | None = None):
        super().__init__(spec, bound=abstraction.bound, assumptions=assumptions)
        self.abstraction = abstraction
        every = choices(spec, self.d)
        if abstraction.inputs is not None:
            labels = {c.label for c in every}
            unknown = [x for x in abstraction.inputs if x not in labels]
            if unknown:
                raise ValueError(f"unknown input choice(s) {', '.join(unknown)}; the choices are "
                                 f"{', '.join(sorted(labels))}")
            every = [c for c in every if c.idle or c.label in abstraction.inputs]
        self.choices = every

    def assumptions(self, f: Frame, only: tuple[str, ...] | None = None) -> dict[str, Any]:
        out = super().assumptions(f, only)
        out[self.RESTRICTION] = self.restriction(f)
        return out

    # ---------------------------------------------------------------- the restriction
    def fresh_epoch(self, f: Frame):
        """1 + the largest epoch of a member or of a role message in flight."""
        terms = [m["epoch"] for m in f.members]
        terms += [z3.If(valid, epoch, 0) for ch in f.channels for valid, epoch, _ in ch]
        best = terms[0]
        for t in terms[1:]:
            best = z3.If(t > best, t, best)
        return best + 1

    def choice_holds(self, f: Frame, x: int, c: Choice):
        inp, ops, d = f.inputs[x], self.ops, self.d
        parts = [inp["statuses"][s] == z3.BoolVal(v) for s, v in c.statuses]
        parts += [inp["changed"] == z3.BoolVal(c.changed), inp["warning"] == z3.BoolVal(c.warning),
                  inp["event"] == ops.enum(d.events, c.event), inp["ground"] == ops.enum(d.ground, c.ground),
                  inp["bus_event"] == ops.enum(d.bus_events, c.bus_event)]
        return z3.And(*parts)

    def ground_epoch(self, f: Frame, x: int):
        """The epoch the restricted ground puts on member ``x``'s command this step."""
        role = [g for g in self.d.ground if is_role_command(g)]
        cmd = z3.Or(*[f.inputs[x]["ground"] == self.ops.enum(self.d.ground, g) for g in role]) \
            if role else z3.BoolVal(False)
        return z3.If(cmd, self.fresh_epoch(f), 0)

    def caps(self, f: Frame):
        a = self.abstraction
        parts = [m["epoch"] <= a.epoch_cap for m in f.members]
        parts += [epoch <= a.epoch_cap for ch in f.channels for _, epoch, _ in ch]
        parts += [m["cams"] <= a.cams_cap for m in f.members]
        return z3.And(*parts)

    def restriction(self, f: Frame):
        parts = []
        for x in MEMBERS:
            parts.append(z3.Or(*[self.choice_holds(f, x, c) for c in self.choices]))
            parts.append(f.inputs[x]["ground_epoch"] == self.ground_epoch(f, x))
        if self.abstraction.interleave:
            idle = self.choices[0]
            roles = [c for c in self.choices if is_role_command(c.ground)]
            both_roles = z3.And(*[z3.Or(*[self.choice_holds(f, x, c) for c in roles]) for x in MEMBERS])
            parts.append(z3.Or(*[self.choice_holds(f, x, idle) for x in MEMBERS], both_roles))
        parts.append(self.caps(f))
        return z3.And(*parts)
