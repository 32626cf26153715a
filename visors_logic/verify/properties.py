"""The named properties: what ``visors-logic prove`` checks, each with a stable name.

Three kinds:

* ``table``: a check of the L2 or FD table alone (:mod:`.tables`);
* ``invariant``: a predicate on the formation state that must hold in every reachable state;
* ``step``: a predicate on every transition (state, inputs, next state) from a reachable state.

Invariants and step properties are about the formation model of :mod:`.formation`: both
members' generated transition relations, two lossy channels, arbitrary faults and ground
commands restricted only by the spec's named assumptions.

Where the spec's expression language can say a principle, it is spec data: the entries of the
spec's ``properties.yaml`` (``always:`` invariants, ``step:`` properties over the observables of
:mod:`visors_logic.spec.observables`) join the catalogue with ``origin == "spec"``
(:func:`catalogue`). The properties below are the **built-in** ones: table checks, and
properties that read what the language does not expose (FR decisions and outputs, inputs,
power-cycle counters).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..semantics.member import NONE
from ..spec import ir
from . import tables
from .formation import FormationModel, Frame


@dataclass(frozen=True)
class Property:
    name: str
    kind: str  # 'table' | 'invariant' | 'step'
    text: str
    cite: str
    check: Callable | None = None  # table: spec -> TableVerdict
    invariant: Callable[[FormationModel, Frame], Any] | None = None
    step: Callable[[FormationModel, Frame, Frame, list], Any] | None = None
    origin: str = "built-in"  # 'built-in' | 'spec' (properties.yaml)
    source: str = ""  # the spec expression, for origin 'spec'
    where: str = ""   # file:line of the spec entry


# ---------------------------------------------------------------- invariants

def _power_cycles(M: FormationModel, f: Frame):
    """Written over ``M.ops``: Z3 terms here, plain values when the fuzzer evaluates the same
    definition on the running agents (:mod:`visors_logic.fuzz.properties`)."""
    ops = M.ops
    limit = ops.int(M.spec.fault_response.l1.power_cycle_limit)
    return ops.and_(*[ops.le(c, limit) for m in f.members for c in m["cycles"]])


# ---------------------------------------------------------------- step properties

def _nominal_or_safe(M: FormationModel, mode):
    facts = M.spec.facts
    modes = [*facts.nominal_modes, facts.safe_mode]
    return M.enc.is_one_of(mode, modes, M.enc.mode_c)


def _implies(ops, a, b):
    return ops.or_(ops.not_(a), b)


# The step properties below read FR decisions and are written over ``M.ops``: Z3 terms for
# prove, plain values when the fuzzer evaluates the same definitions on the running agents'
# steps (visors_logic.fuzz.properties: the runtime is the same step definition, so its outputs
# are these dicts, with concrete values).

def _cam_flown_when_needed(M: FormationModel, f: Frame, g: Frame, outs):
    """An executed L3 escape response makes an active member fly the CAM (enter Escape) from a
    nominal mode or Safe, unless it already flew one in this episode."""
    enc, ops = M.enc, M.ops
    parts = []
    for x in range(len(outs)):
        o, d = outs[x], outs[x]["decision"]
        asked = ops.and_(o["executed"], ops.eq(d["level"], enc.lvl("L3")),
                         ops.eq(d["mode_resp"], enc.mresp("escape")),
                         _nominal_or_safe(M, o["mode_before_fr"]), ops.eq(f.members[x]["cams"], ops.int(0)))
        parts.append(_implies(ops, asked, ops.eq(o["mode_after_fr"], enc.mode_c(M.spec.facts.mode["escape"]))))
    return ops.and_(*parts)


def _safe_response_executed(M: FormationModel, f: Frame, g: Frame, outs):
    """An executed Switch to Safe takes a member in a nominal mode to Safe."""
    enc, ops = M.enc, M.ops
    nominal = M.spec.facts.nominal_modes
    parts = []
    for x in range(len(outs)):
        o, d = outs[x], outs[x]["decision"]
        asked = ops.and_(o["executed"], ops.eq(d["mode_resp"], enc.mresp("switch_to_safe")),
                         enc.is_one_of(o["mode_before_fr"], nominal, enc.mode_c))
        parts.append(_implies(ops, asked, ops.eq(o["mode_after_fr"], enc.mode_c(M.spec.facts.safe_mode))))
    return ops.and_(*parts)


def _no_handover_without_link(M: FormationModel, f: Frame, g: Frame, outs):
    """Principle 2: a running member switches roles only while it hears the remote (the link
    inputs of the L2 table all working). The dying app's delegation (row 1) is the exception
    principle 5 allows, and goes through the shutdown notice, not this FR execution."""
    enc, ops = M.enc, M.ops
    mirror = tables.mirror_map(M.spec)
    link = [n for n, m in mirror.items() if n == m]
    parts = []
    for x in range(len(outs)):
        o, d = outs[x], outs[x]["decision"]
        switched = ops.and_(o["executed"], ops.eq(d["role_resp"], enc.rresp("send_switch")))
        parts.append(_implies(ops, switched, ops.and_(*[f.inputs[x]["statuses"][n] for n in link])))
    return ops.and_(*parts)


def _one_level(M: FormationModel, f: Frame, g: Frame, outs):
    enc, ops = M.enc, M.ops
    parts = []
    for x in range(len(outs)):
        d = outs[x]["decision"]
        lvl = d["level"]
        parts += [
            _implies(ops, ops.ne(d["act"], enc.act(NONE)), ops.eq(lvl, enc.lvl("L1"))),
            _implies(ops, ops.ne(d["role_resp"], enc.rresp("no_switch")), ops.eq(lvl, enc.lvl("L2"))),
            _implies(ops, ops.eq(d["mode_resp"], enc.mresp("escape")), ops.eq(lvl, enc.lvl("L3"))),
            _implies(ops, ops.eq(lvl, enc.lvl(NONE)),
                     ops.and_(ops.eq(d["act"], enc.act(NONE)), ops.eq(d["role_resp"], enc.rresp("no_switch")),
                              ops.eq(d["mode_resp"], enc.mresp("no_mode_switch")))),
            _implies(ops, ops.eq(lvl, enc.lvl("L1")),
                     ops.and_(ops.eq(d["role_resp"], enc.rresp("no_switch")),
                              ops.eq(d["mode_resp"], enc.mresp("no_mode_switch")))),
        ]
    return ops.and_(*parts)


def _l3_preempts(M: FormationModel, f: Frame, g: Frame, outs):
    """An FR call that runs with a collision risk in a fault-response regime answers at L3."""
    enc, ops = M.enc, M.ops
    status = M.spec.fault_response.l3.status
    parts = []
    for x in range(len(outs)):
        # An FR call that runs (FD reported a changed diagnosis to running software), with the
        # regime the member is in at that point of the step.
        risk = ops.and_(outs[x]["fr_ran"], f.inputs[x]["statuses"][status],
                        enc.is_one_of(outs[x]["fr_regime"], enc.fr_regimes, enc.regime_c))
        parts.append(ops.or_(ops.not_(risk), ops.eq(outs[x]["decision"]["level"], enc.lvl("L3"))))
    return ops.and_(*parts)


def _table(method: str):
    def check(spec):
        if method.startswith("fd."):
            return {"fd.single_definition": tables.fd_single_definition,
                    "fd.conditions_can_fire": tables.fd_conditions_can_fire}[method](spec)
        return getattr(tables.L2Checker(spec), method)()
    return check


PROPERTIES: tuple[Property, ...] = (
    Property("l2.complete", "table", "every L2 input combination matches a row",
             "[FM] Figure 13: 'The row which has all matching binary values will be selected'",
             check=_table("complete")),
    Property("l2.deterministic", "table", "no two L2 rows match the same input",
             "[FM] Strategy for Responding to Faults: 'a deterministic outcome can be predicted'",
             check=_table("deterministic")),
    Property("l2.role_wellformed", "table", "an active member never gets recv_switch, a passive never send_switch",
             "[FM] Table 2 principle 5", check=_table("role_wellformed")),
    Property("l2.congruent", "table",
             "mirrored views (link up, some app running) give paired role responses and equal mode responses",
             "[FM] 'both spacecraft will end up choosing a congruent role response ... and the same outcome'",
             check=_table("congruent")),
    Property("fd.single_definition", "table", "every status is diagnosed by exactly one monitor",
             "[FM] Table 3", check=_table("fd.single_definition")),
    Property("fd.conditions_can_fire", "table", "every monitor condition can be true for some telemetry",
             "[FM] Table 3", check=_table("fd.conditions_can_fire")),
    Property("fr.power_cycle_bounded", "invariant",
             "no subsystem is power cycled more than the limit in an episode",
             "[FM] 'a subsystem is never power cycled more than a few times'", invariant=_power_cycles),
    Property("modes.cam_flown_when_needed", "step",
             "an executed L3 escape makes the active member enter Escape from a nominal mode or Safe, "
             "unless it already flew a CAM this episode",
             "[FM] 'recommending a CAM and switch to Escape mode if an imminent collision ... is detected'",
             step=_cam_flown_when_needed),
    Property("modes.safe_response_executed", "step",
             "an executed Switch to Safe takes a member in a nominal mode to Safe",
             "[CONOPS] 'the payload entering Safe mode from any of the nominal payload mission modes'",
             step=_safe_response_executed),
    Property("fr.no_handover_without_link", "step",
             "a running member hands over its role only while the link inputs read working",
             "[FM] Table 2 principle 2: without remote SOH 'it cannot execute any formation level responses'",
             step=_no_handover_without_link),
    Property("fr.one_level_per_call", "step",
             "every FR call prescribes one level, and only that level's kind of response",
             "[FM] 'only one level of response (L1-3) should be prescribed each time the FR component is called'",
             step=_one_level),
    Property("fr.l3_preempts", "step",
             "with a collision risk in a fault-response regime, FR answers at level L3",
             "[FM] 'L3 faults ... are always handled separately and with first priority'", step=_l3_preempts),
)

BY_NAME = {p.name: p for p in PROPERTIES}


# ---------------------------------------------------------------- properties.yaml

def _observer(M: FormationModel):
    """The model's :class:`~.observe.Observer` (built once per model)."""
    obs = getattr(M, "_observer", None)
    if obs is None:
        from .observe import Observer
        obs = Observer(M.spec, M.enc)
        M._observer = obs  # type: ignore[attr-defined]
    return obs


def from_spec(d: ir.PropertyDef) -> Property:
    """A properties.yaml entry as a catalogue property, evaluated on Z3 frames."""
    where = f"{d.loc.file}:{d.loc.line}" if d.loc.line else d.loc.file
    if d.kind == "always":
        def invariant(M: FormationModel, f: Frame):
            o = _observer(M)
            return o.holds(d, o.frame(f))
        return Property(d.id, "invariant", d.text, d.cite, invariant=invariant, origin="spec",
                        source=d.source, where=where)

    def step(M: FormationModel, f: Frame, g: Frame, outs):
        o = _observer(M)
        return o.holds(d, o.frame(f), o.frame(g), o.frame_inputs(f))
    return Property(d.id, "step", d.text, d.cite, step=step, origin="spec", source=d.source, where=where)


def catalogue(spec: ir.Spec | None) -> list[Property]:
    """Every property of ``spec``: the built-in table checks, its properties.yaml in file order,
    then the other built-in ones. Without a spec, the built-in ones."""
    tables_ = [p for p in PROPERTIES if p.kind == "table"]
    rest = [p for p in PROPERTIES if p.kind != "table"]
    ours = [] if spec is None else [from_spec(d) for d in spec.properties if d.id not in BY_NAME]
    return tables_ + ours + rest


def spec_conflicts(spec: ir.Spec) -> list[ir.PropertyDef]:
    """properties.yaml entries that reuse a built-in property's name."""
    return [d for d in spec.properties if d.id in BY_NAME]
