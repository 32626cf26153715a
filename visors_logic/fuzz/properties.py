"""The named properties of :mod:`visors_logic.verify.properties`, checked on the running agents.

Same names, same meaning:

* the spec's own properties (``properties.yaml``) are **one definition**: the same expression,
  over the same observables (:mod:`visors_logic.verify.observe`), evaluated here with concrete
  values on the runtime states and the link's contents after every tick (``always``) and on
  every tick's before/after pair (``step``);
* so are the built-in ones: prove's own functions (:mod:`visors_logic.verify.properties`,
  written over ``ops``) evaluated here on concrete values - ``fr.power_cycle_bounded`` on the
  agents' states, and the step properties that read FR decisions (``fr.one_level_per_call``,
  ``fr.l3_preempts``, ``modes.cam_flown_when_needed``, ``modes.safe_response_executed``,
  ``fr.no_handover_without_link``) on every step of the one step definition a tick ran: the
  runtime *is* that definition, and records each step's state, inputs and outputs.

The ghost CAM counter (``<m>.cams``) is kept by the world exactly like the formation model's:
+1 on every autonomous mode change into Escape, reset to 0 on entry into a ground-controlled
regime (an episode ends there). ``runtime.no_crash`` is extra: ``Agent.tick`` must not raise.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..spec import ir
from ..verify.observe import step_env

NO_CRASH = "runtime.no_crash"


@dataclass(frozen=True)
class Violation:
    property: str
    step: int          # the failing step: the state index (invariants) or the tick (step properties)
    member: str | None
    message: str

    def as_dict(self) -> dict:
        return {"property": self.property, "step": self.step, "member": self.member,
                "message": self.message}


@dataclass(frozen=True)
class FuzzProperty:
    name: str
    kind: str  # 'invariant' | 'step'
    text: str
    check: Callable
    definition: ir.PropertyDef | None = None  # a properties.yaml entry: evaluated by Observer


class Context:
    """Spec-derived sets the checks read (computed once)."""

    def __init__(self, spec: ir.Spec, runtime):
        self.spec = spec
        self.runtime = runtime
        self.active = spec.maneuvering_role
        facts = spec.facts
        self.autonomous = frozenset(facts.autonomous_regimes)
        self.ground = frozenset(facts.ground_regimes)
        self.fr_regimes = frozenset(facts.fr_regimes)
        self.offnominal = frozenset(facts.offnominal_regimes)
        self.hosts = spec.bus.hosts_software
        self.limit = spec.fault_response.l1.power_cycle_limit
        self.l3_status = spec.fault_response.l3.status
        self.subsystems = spec.fault_response.l1.subsystems
        self.concrete = _Concrete(spec)


def _fmt(x, s) -> str:
    return f"{x} {s.role} in {s.mode}/{s.regime}{'' if s.app_running else ' (app down)'}"


# ---------------------------------------------------------------- invariants: (ctx, world) -> message

class _Concrete:
    """What prove's definitions read of a model (``spec``, ``ops``, ``enc``), with concrete
    values: the same functions, evaluated on the running agents."""

    def __init__(self, spec: ir.Spec):
        from ..semantics.member import MemberEncoding
        from ..semantics.ops import PyOps
        self.spec = spec
        self.ops = PyOps()
        self.enc = MemberEncoding(spec, self.ops)


class _Frame:
    def __init__(self, members: list[dict], inputs: list[dict] | None = None):
        self.members = members
        self.inputs = inputs or []


def _power_cycles(ctx: Context, world) -> str | None:
    """prove's definition of fr.power_cycle_bounded (verify.properties), on concrete values."""
    from ..verify.properties import BY_NAME as PROVE
    frame = _Frame([{"cycles": list(world.state(x).power_cycles)} for x in world.ids])
    # typed for Z3 frames; the definition reads only ``spec``, ``ops`` and ``members``
    invariant: Any = PROVE["fr.power_cycle_bounded"].invariant
    if invariant(ctx.concrete, frame):
        return None
    bad = [(x, sub, n) for x in world.ids for sub, n in zip(ctx.subsystems, world.state(x).power_cycles)
           if n > ctx.limit]
    return "; ".join(f"{x} power cycled {sub} {n} times (limit {ctx.limit})" for x, sub, n in bad)


# ---------------------------------------------------------------- step properties: (ctx, obs) -> message

def _idle_step(ctx: Context) -> tuple[dict, dict, dict]:
    """A member that made no FR call in a step: every other member of the frame."""
    enc, ops = ctx.concrete.enc, ctx.concrete.ops
    decision = dict(enc._none_decision(), gated=ops.false)
    mode = ctx.spec.mode_ids[0]
    out = {"fr_ran": False, "executed": False, "decision": decision, "fr_regime": ctx.spec.regime_ids[0],
           "mode_before_fr": mode, "mode_after_fr": mode}
    healthy = {st.id: st.polarity == "working" for st in ctx.spec.statuses}
    return {"cams": 0}, {"statuses": healthy}, out


def _prove_step(name: str):
    """prove's definition of the built-in step property ``name`` (verify.properties), evaluated
    on every step of the one step definition that this member's tick ran (the runtime records
    them: state before, inputs, outputs, as the formation model names them; a member of more
    than two runs one per changed pair), every other member idle. The ghost CAM counter starts
    from the world's count for this member."""

    def check(ctx: Context, ob) -> str | None:
        from ..verify.properties import BY_NAME as PROVE
        step: Any = PROVE[name].step  # typed for Z3 frames; reads spec, ops, enc and the dicts
        idle = _idle_step(ctx)
        me = ob.index
        for before, inp, out in ob.steps:
            state = dict(before, cams=before["cams"] + ob.cams_before)
            rows = [idle] * ob.members
            rows[me] = (state, inp, out)
            frame = _Frame([r[0] for r in rows], [r[1] for r in rows])
            if not step(ctx.concrete, frame, frame, [r[2] for r in rows]):
                d = ob.out.decision
                why = f" ({d.rule or d.reason})" if d is not None else ""
                return f"{ob.id}'s step{why} violates {name} (prove's definition, on the runtime's values)"
        return None

    return check


STEP_BUILT_INS = ("modes.cam_flown_when_needed", "modes.safe_response_executed", "fr.no_handover_without_link",
                  "fr.one_level_per_call", "fr.l3_preempts")
CHECKS = {"fr.power_cycle_bounded": ("invariant", _power_cycles),
          **{name: ("step", _prove_step(name)) for name in STEP_BUILT_INS}}


def _text(name: str) -> str:
    try:
        from ..verify.properties import BY_NAME
        return BY_NAME[name].text
    except Exception:  # the prover's module is optional for fuzzing
        return name


PROPERTIES: tuple[FuzzProperty, ...] = tuple(
    FuzzProperty(name, kind, _text(name), fn) for name, (kind, fn) in CHECKS.items())
BY_NAME = {p.name: p for p in PROPERTIES}


def _spec_property(d: ir.PropertyDef) -> FuzzProperty:
    kind = "invariant" if d.kind == "always" else "step"
    return FuzzProperty(d.id, kind, d.text, lambda ctx, *a: None, definition=d)


def catalogue(spec: ir.Spec | None) -> list[FuzzProperty]:
    """The built-in checks and the spec's properties.yaml (the definitions prove uses)."""
    ours = [] if spec is None else [_spec_property(d) for d in spec.properties if d.id not in BY_NAME]
    return ours + list(PROPERTIES)


def select(only: list[str] | None, spec: ir.Spec | None = None) -> list[FuzzProperty]:
    """Properties by name or group prefix (``formation`` selects ``formation.*``), as prove does."""
    from ..verify.prove import select as select_from
    return select_from(only, catalogue(spec))


class Checker:
    """Checks the selected properties after every tick of a World."""

    def __init__(self, spec: ir.Spec, runtime, props: list[FuzzProperty]):
        from ..semantics.member import MemberEncoding
        from ..semantics.ops import PyOps
        from ..verify.observe import Observer

        self.ctx = Context(spec, runtime)
        self.invariants = [p for p in props if p.kind == "invariant" and p.definition is None]
        self.steps = [p for p in props if p.kind == "step" and p.definition is None]
        self.spec_invariants = [p for p in props if p.kind == "invariant" and p.definition is not None]
        self.spec_steps = [p for p in props if p.kind == "step" and p.definition is not None]
        self.enc = MemberEncoding(spec, PyOps())
        self.observer = Observer(spec, self.enc)
        self._memo: tuple | None = None

    def observe(self, snapshot: tuple) -> dict:
        """The observables of a world snapshot (:meth:`World._snapshot`): runtime states, ghost
        CAM counters and the role messages in flight per direction (in the order of
        :func:`~visors_logic.spec.observables.link_directions`, as ``state_env`` reads them)."""
        from ..runtime.messages import RoleSwitchFlag
        states, cams, links = snapshot
        # States and messages are immutable and reused while unchanged, so identity is a key:
        # a tick's "before" is usually the previous tick's "after".
        key = (tuple(map(id, states)), tuple(cams), tuple(tuple(map(id, roles)) for _b, roles, _t in links))
        if self._memo is not None and self._memo[0] == key:
            return self._memo[1]
        members = []
        for s, c in zip(states, cams):
            m = self.enc.concrete_initial(s)
            m["cams"] = c
            members.append(m)
        channels = [[(True, msg.epoch, isinstance(msg, RoleSwitchFlag)) for msg in roles]
                    for _behaviour, roles, _total in links]
        env = self.observer.state(members, channels)
        self._memo = (key, env, snapshot)  # the snapshot keeps the keyed objects alive
        return env

    def observe_inputs(self, world, entries) -> dict:
        """The step inputs of one tick's record (:meth:`World.tick`): each member's ground
        command and the diagnosis FD handed over (with more than two members, that of the
        tick's last FR call's pair), named as in the formation model."""
        from .harness import ground_name
        by = {e[0]: e for e in entries}
        inputs = []
        for x in world.ids:
            _x, pending, _w, _l, _i, _o, statuses, _c, _d, _p = by[x]
            cmd = pending.ground
            inputs.append({"ground": "none" if cmd is None else ground_name(cmd),
                           "event": pending.event or "none", "statuses": dict(statuses)})
        return self.observer.inputs(inputs)

    def _describe(self, p: FuzzProperty, env: dict) -> str:
        d = p.definition
        assert d is not None
        from ..spec import expr as E
        shown = ", ".join(f"{n}={env[n]!r}" for n in sorted(E.names(d.expr)) if n in env)
        return f"{d.source!r} is false ({shown})"

    def check_state(self, world, env: dict | None = None) -> list[Violation]:
        """Invariants on the world's current state (state index ``world.step``)."""
        out = []
        for p in self.invariants:
            msg = p.check(self.ctx, world)
            if msg:
                out.append(Violation(p.name, world.step, None, msg))
        if self.spec_invariants:
            env = env if env is not None else self.observe(world._snapshot())
            for p in self.spec_invariants:
                assert p.definition is not None
                if not self.observer.holds_in(p.definition, env):
                    out.append(Violation(p.name, world.step, None, self._describe(p, env)))
        return out

    def check(self, world, observations: dict) -> list[Violation]:
        """After a tick: the built-in step checks on the members that changed, the spec's step
        properties on the formation's (before, after) pair, and every invariant."""
        out = []
        for p in self.steps:
            for x, ob in observations.items():
                msg = p.check(self.ctx, ob)
                if msg:
                    out.append(Violation(p.name, ob.step, x, msg))
        after = self.observe(world._snapshot()) if (self.spec_invariants or self.spec_steps) else None
        if self.spec_steps and world.steps:
            assert after is not None
            before = self.observe(world.steps[-1][1])
            step = world.steps[-1][0]
            inputs = self.observe_inputs(world, world.steps[-1][2])
            both = step_env(before, after, inputs)  # built once for every step property
            for p in self.spec_steps:
                assert p.definition is not None
                if not self.observer.holds_in(p.definition, both):
                    out.append(Violation(p.name, step, None, self._describe(p, both)))
        return self.check_state(world, after) + out
