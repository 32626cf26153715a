"""Replay a decoded counterexample of the formation model on the runtime itself.

The formation model's inputs are statuses, events, bus events, ground commands and, per link
slot, whether it is delivered. This module drives :meth:`Runtime.step` (the code the agents run)
with exactly those inputs, handing each member the messages the model delivered to it, and
compares every step's runtime state with the model's. A counterexample that replays is a real
behaviour of the flight logic, not an artefact of the model; a mismatch is a model/runtime
disagreement and a bug. The ghost CAM counter is not runtime state: it is taken from the trace.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..runtime.messages import RoleSwitchCommand, RoleSwitchFlag
from ..runtime.state import AgentState, GroundCommand, StepInputs
from ..runtime.step import Runtime
from ..semantics.member import MemberEncoding
from ..semantics.ops import PyOps
from ..spec import ir
from .observe import Observer

COMPARED = ("bus", "app_running", "mode", "role", "regime", "epoch")


@dataclass
class Replay:
    states: list[list[AgentState]]  # per step, per member (in cex["members"] order)
    mismatches: list[str] = field(default_factory=list)

    @property
    def reproduced(self) -> bool:
        return not self.mismatches


def _ground(name: str | None, epoch: int) -> tuple[GroundCommand, ...]:
    return (GroundCommand.from_model_name(name, epoch),) if name else ()


def _view(s: AgentState, spec: ir.Spec) -> dict[str, Any]:
    v = {k: getattr(s, k) for k in COMPARED}
    v["variables"] = dict(zip((x.id for x in spec.variables), s.variables))
    v["power_cycles"] = list(s.power_cycles)
    return v


def replay(spec: ir.Spec, cex: dict) -> Replay:
    """Run ``cex`` (from :func:`.trace.decode`) through the runtime, step by step."""
    rt = Runtime(spec)
    ids = list(cex["members"])
    healthy = {s.id: s.polarity == "working" for s in spec.statuses}
    steps = cex["steps"]
    states = [rt.initial_state() for _ in ids]
    out = Replay([list(states)])
    _compare(spec, 0, states, steps[0], out)
    for i in range(len(steps) - 1):
        row = steps[i]
        inputs = {e["id"]: e for e in row.get("inputs", [])}
        links = {lk["to"]: lk for lk in row["links"]}
        nxt = []
        for x, me in enumerate(ids):
            e = inputs.get(me, {})
            statuses = dict(healthy)
            for name in e.get("unhealthy", []) or []:
                statuses[name] = not healthy[name]
            slots = {s["slot"]: s for s in links[me]["in_flight"]}
            sender = links[me]["from"]
            inbox = tuple(
                (RoleSwitchFlag if slots[k]["kind"] == "flag" else RoleSwitchCommand)(sender, slots[k]["epoch"])
                for k in e.get("delivered", []) or [] if k in slots)
            inp = StepInputs(statuses, bool(e.get("diagnosis_changed", False)),
                             (e["event"],) if e.get("event") else (),
                             _ground(e.get("ground"), int(e.get("ground_epoch", 0))), inbox,
                             e.get("bus_event"), bool(e.get("bus_warning", False)))
            state, _ = rt.step(states[x], inp, me)
            nxt.append(state)
        states = nxt
        out.states.append(list(states))
        _compare(spec, i + 1, states, steps[i + 1], out)
    return out


def _compare(spec: ir.Spec, i: int, states: list[AgentState], row: dict, out: Replay) -> None:
    for s, want in zip(states, row["members"]):
        got = _view(s, spec)
        for k, v in got.items():
            if k in want and want[k] != v:
                out.mismatches.append(f"step {i} {want['id']}.{k}: runtime {v!r}, model {want[k]!r}")


def observe(spec: ir.Spec, cex: dict, rep: Replay) -> list[dict[str, Any]]:
    """The observables of :mod:`visors_logic.spec.observables` at each replayed step, computed
    on the runtime states (with the trace's link contents and ghost CAM counters), and the
    inputs of the step that leaves it."""
    enc = MemberEncoding(spec, PyOps())
    obs = Observer(spec, enc)
    envs = []
    for states, row in zip(rep.states, cex["steps"]):
        members = []
        for s, m in zip(states, row["members"]):
            e = enc.concrete_initial(s)
            e["cams"] = m.get("cams", 0)
            members.append(e)
        channels = [[(True, sl["epoch"], sl["kind"] == "flag") for sl in lk["in_flight"]]
                    for lk in row["links"]]
        env = obs.state(members, channels)
        if row.get("inputs"):  # the step's inputs, for step properties
            by = {e["id"]: e for e in row["inputs"]}
            inputs = []
            for m in row["members"]:
                e = by[m["id"]]
                statuses = {st.id: (st.id in e["unhealthy"]) != (st.polarity == "working")
                            for st in spec.statuses}
                inputs.append({"ground": e.get("ground") or "none", "event": e.get("event") or "none",
                               "statuses": statuses})
            env.update(obs.inputs(inputs))
        envs.append(env)
    return envs
