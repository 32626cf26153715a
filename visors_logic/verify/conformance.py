"""Fast = reference: the runtime's concrete instantiation of the one step definition equals the
instantiation with no shortcut at all, exhaustively over the finite control state.

The runtime (:class:`~visors_logic.runtime.step.Runtime`) *is* the step definition
(:class:`~visors_logic.semantics.member.MemberEncoding`) over concrete values, made fast by
shortcuts: work under an already-decided condition is skipped, guards run as compiled Python,
FR decisions are memoised, and the adapter converts states, inputs and outputs. The proofs use
the same definition over Z3 terms, where nothing is skipped and guards go through the Z3
interpreter. :func:`check_conformance` runs the runtime against ``MemberEncoding`` over
``PyOps(reference=True)`` - every branch evaluated, guards through the interpreter the proofs
use, every constant checked against its domain - so it is the concrete twin of the Z3 formula,
differing only in the primitives (tests/verify/test_ops.py checks those against Z3 directly).

It enumerates the finite control state of one member (bus, app, mode, role, regime, mode
variables, and representative epoch/priority/counter values) and for every state every single
input (each ground command, GNC event, bus event and warning, fresh and stale role messages,
and fault responses for every L2 input combination and every L1/L3 status) and the combined
inputs one step can carry (a ground command with each event, with a changed diagnosis and with a
received message; an event with a changed diagnosis; a bus event with a command), and reports
every difference.
"""
from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Iterator
from dataclasses import dataclass

from ..runtime.messages import RoleSwitchCommand, RoleSwitchFlag
from ..runtime.state import AgentState, GroundCommand, StepInputs
from ..runtime.step import Runtime
from ..semantics.member import NONE, MemberEncoding, app_status
from ..semantics.ops import PyOps
from ..spec import ir


@dataclass(frozen=True)
class Mismatch:
    state: AgentState
    inputs: str
    field: str
    runtime: object
    model: object

    def __str__(self) -> str:
        return (f"{self.field}: runtime {self.runtime!r} != model {self.model!r}\n"
                f"  state {self.state}\n  inputs {self.inputs}")


def _healthy(spec: ir.Spec) -> dict[str, bool]:
    return {s.id: s.polarity == "working" for s in spec.statuses}


def _diagnoses(spec: ir.Spec) -> Iterator[dict[str, bool]]:
    """Every L2 input combination, plus each fault status alone and with an L2 fault."""
    healthy = _healthy(spec)
    inputs = spec.fault_response.l2.inputs
    for bits in itertools.product((True, False), repeat=len(inputs)):
        d = dict(healthy)
        d.update(zip(inputs, bits))
        yield d
    for s in spec.statuses:
        if s.polarity == "fault":
            d = dict(healthy)
            d[s.id] = True
            yield d
            d2 = dict(d)
            d2[inputs[-1]] = False
            yield d2


def _inputs(spec: ir.Spec, enc: MemberEncoding) -> Iterator[tuple[StepInputs, dict]]:
    healthy = _healthy(spec)
    base = {"statuses": healthy, "changed": False, "event": NONE, "ground": NONE, "ground_epoch": 0,
            "bus_event": NONE, "warning": False, "inbox": []}

    def both(step_inputs: StepInputs, **model):
        m = dict(base)
        m.update(model)
        return step_inputs, m

    yield both(StepInputs(healthy))
    for name in enc.d.ground[1:]:
        kind, _, arg = name.partition("__")
        for epoch in ((0, 1, 5) if kind == "role" else (0,)):
            cmd = GroundCommand(kind, arg, epoch)
            yield both(StepInputs(healthy, ground=(cmd,)), ground=name, ground_epoch=epoch)
    for ev in enc.d.events[1:]:
        yield both(StepInputs(healthy, events=(ev,)), event=ev)
    for bev in enc.d.bus_events[1:]:
        yield both(StepInputs(healthy, bus_event=bev), bus_event=bev)
    yield both(StepInputs(healthy, bus_warning=True), warning=True)
    for epoch in (0, 1, 2, 6):
        msg = RoleSwitchCommand("remote", epoch)
        flag = RoleSwitchFlag("remote", epoch)
        yield both(StepInputs(healthy, inbox=(msg,)), inbox=[(True, epoch, False)])
        yield both(StepInputs(healthy, inbox=(msg, msg)), inbox=[(True, epoch, False), (True, epoch, False)])
        yield both(StepInputs(healthy, inbox=(flag,)), inbox=[(True, epoch, True)])
        yield both(StepInputs(healthy, inbox=(flag, msg)), inbox=[(True, epoch, True), (True, epoch, False)])
    inputs = spec.fault_response.l2.inputs
    for bits in itertools.product((True, False), repeat=len(inputs) - 1):
        # A handover arriving with a changed diagnosis of a working app: the received command
        # (phase 4) meets the own row (phase 5), which recv_switch: self_promote makes matter.
        diag = dict(healthy)
        diag.update(zip(inputs, (True, *bits)))
        msg = RoleSwitchCommand("remote", 2)
        yield both(StepInputs(diag, diagnosis_changed=True, inbox=(msg,)), statuses=diag, changed=True,
                   inbox=[(True, 2, False)])
    # Combined inputs in one step: a command with each event, with a fault, with a message.
    faults = [d for d in _diagnoses(spec) if d != healthy][::5]
    commands = [(name, GroundCommand.from_model_name(name, 2)) for name in enc.d.ground[1:]]
    for name, cmd in commands:
        for ev in enc.d.events[1:]:
            yield both(StepInputs(healthy, ground=(cmd,), events=(ev,)), ground=name, ground_epoch=cmd.epoch,
                       event=ev)
        for diag in faults[:3]:
            yield both(StepInputs(diag, diagnosis_changed=True, ground=(cmd,)), statuses=diag, changed=True,
                       ground=name, ground_epoch=cmd.epoch)
        msg = RoleSwitchCommand("remote", 2)
        yield both(StepInputs(healthy, ground=(cmd,), inbox=(msg,)), ground=name, ground_epoch=cmd.epoch,
                   inbox=[(True, 2, False)])
        for bev in enc.d.bus_events[1:]:
            yield both(StepInputs(healthy, ground=(cmd,), bus_event=bev), ground=name, ground_epoch=cmd.epoch,
                       bus_event=bev)
    for ev in enc.d.events[1:]:
        for diag in faults:
            yield both(StepInputs(diag, diagnosis_changed=True, events=(ev,)), statuses=diag, changed=True,
                       event=ev)
    for diag in _diagnoses(spec):
        yield both(StepInputs(diag, diagnosis_changed=True), statuses=diag, changed=True)
        if not diag[app_status(spec)]:
            # FR does not run on an unchanged diagnosis, but the assert handler still does.
            yield both(StepInputs(diag), statuses=diag)


def _states(spec: ir.Spec, runtime: Runtime) -> Iterator[AgentState]:
    fr = spec.fault_response
    subs = fr.l1.subsystems
    limit = fr.l1.power_cycle_limit
    prios = sorted({-1, fr.l1.priority, fr.l3.priority, *(r.priority for r in fr.l2.rows)})
    var_domains = [v.type.values if v.type.kind == "enum" else (False, True) for v in spec.variables]
    base = runtime.initial_state()
    # demote_before_promote: false: a member may be between its handover and its demotion.
    demotes = (False,) if spec.role_switch.demote_before_promote else (False, True)
    for bus, mode, role, regime, values in itertools.product(
            spec.bus.state_ids, spec.mode_ids, spec.role_ids, spec.regime_ids,
            itertools.product(*var_domains)):
        apps = (True, False) if bus == spec.bus.hosts_software else (False,)
        for app in apps:
            for (k, prio), demote in itertools.product(enumerate(prios[::2] if app else prios[:1]), demotes):
                cycles = tuple((limit if (i + k) % 2 else 0) for i in range(len(subs)))
                on = tuple(((i + k) % 3 != 0) for i in range(len(subs)))
                yield base.evolve(bus=bus, app_running=app, mode=mode, role=role, regime=regime,
                                  variables=tuple(values), epoch=1, episode_priority=prio,
                                  power_cycles=cycles, subsystem_on=on, commissioned=bool(k % 2),
                                  holding=app and fr.holding is not None and k % 2 == 1,
                                  switch_pending=app and fr.auto_switch is not None and k >= 1,
                                  demote_pending=demote)


def with_role_switch(spec: ir.Spec, **changes) -> ir.Spec:
    """``spec`` with other role-switch options (``epochs``, ``recv_switch``, ...): the
    conformance check of each protocol option value without a spec directory per value."""
    return dataclasses.replace(spec, role_switch=dataclasses.replace(spec.role_switch, **changes))


def check_conformance(spec: ir.Spec, limit: int | None = None, stride: int = 1,
                      model_spec: ir.Spec | None = None) -> tuple[int, list[Mismatch]]:
    """Compare the runtime with the reference instantiation; returns (cases checked, mismatches).

    ``stride`` > 1 checks every stride-th control state only (a quicker, partial check).
    ``model_spec`` builds the encoding from another spec (same domains): the tests use it to
    show that an option value changes behaviour in both."""
    runtime = Runtime(spec)
    enc = MemberEncoding(model_spec or spec, PyOps(reference=True))
    inputs = list(_inputs(spec, enc))
    # A member whose software is not running reacts only to the bus; one diagnosis and the
    # non-bus inputs are kept to show that everything else is ignored.
    down_inputs = [(si, mi) for si, mi in inputs if not mi["changed"] or mi is inputs[-1][1]]
    mismatches: list[Mismatch] = []
    count = 0
    for n, state in enumerate(_states(spec, runtime)):
        if n % stride:
            continue
        s0 = enc.concrete_initial(state)
        for step_inputs, model_inputs in (inputs if state.app_running else down_inputs):
            count += 1
            after, out = runtime.step(state, step_inputs, "self")
            m_after, m_out = enc.step(s0, model_inputs)
            for field, got, want in _compare(enc, after, out, m_after, m_out):
                mismatches.append(Mismatch(state, repr(step_inputs), field, got, want))
            if limit and len(mismatches) >= limit:
                return count, mismatches
    return count, mismatches


def _compare(enc, after: AgentState, out, m: dict, m_out: dict):
    pairs = [("bus", after.bus, m["bus"]), ("app_running", after.app_running, m["app"]),
             ("mode", after.mode, m["mode"]), ("role", after.role, m["role"]),
             ("regime", after.regime, m["regime"]), ("epoch", after.epoch, m["epoch"]),
             ("episode_priority", after.episode_priority, m["prio"]),
             ("power_cycles", after.power_cycles, tuple(m["cycles"])),
             ("subsystem_on", after.subsystem_on, tuple(m["on"])),
             ("commissioned", after.commissioned, m["commissioned"]),
             ("variables", after.variables, tuple(m["vars"][v] for v in enc.var_ids))]
    sent = [(msg.epoch, isinstance(msg, RoleSwitchFlag)) for msg in out.messages
            if getattr(msg, "delegate", True) and hasattr(msg, "epoch")]
    valid, epoch, is_flag = m_out["send"]
    pairs.append(("role message sent", sent, [(epoch, is_flag)] if valid else []))
    pairs.append(("holding", after.holding, m["holding"]))
    pairs.append(("switch_pending", after.switch_pending, m["pending"]))
    pairs.append(("demote_pending", after.demote_pending, m["demote"]))
    level = out.decision.level if out.decision is not None else None
    m_level = m_out["decision"]["level"] if m_out["fr_ran"] else "none"
    pairs.append(("decision level", level or "none", m_level))
    for field, got, want in pairs:
        if got != want:
            yield field, got, want
