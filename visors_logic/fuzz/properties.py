"""The named properties of :mod:`visors_logic.verify.properties`, checked on the running agents.

Same names, same meaning; the difference is only that they are evaluated on concrete runtime
states and observed step outputs instead of Z3 terms:

* ``invariant`` properties hold on the formation state after every tick;
* ``step`` properties hold on every tick (state before, inputs, state after, FR decision).

The ghost CAM counter of ``modes.single_cam_per_episode`` is kept by the world exactly like the
formation model's: +1 when a fault response takes a member from another mode into Escape, reset
to 0 on entry into a ground-controlled regime (an episode ends there). ``runtime.no_crash`` is
extra: ``Agent.tick`` must not raise.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

from ..runtime.messages import RoleSwitchCommand
from ..spec import ir

NO_CRASH = "runtime.no_crash"


@dataclass(frozen=True)
class Violation:
    property: str
    step: int          # the failing step: the state index (invariants) or the tick (step properties)
    member: Optional[str]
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


class Context:
    """Spec-derived sets the checks read (computed once)."""

    def __init__(self, spec: ir.Spec, runtime):
        self.spec = spec
        self.runtime = runtime
        self.active = spec.maneuvering_role
        self.autonomous = frozenset(r.id for r in spec.regimes if r.autonomous_transitions)
        self.ground = frozenset(r.id for r in spec.regimes if not r.autonomous_transitions)
        self.fr_regimes = frozenset(r.id for r in spec.regimes if r.fault_response)
        nominal = next((t.source for t in spec.regime_transitions if t.trigger == "fault_response"), None)
        self.offnominal = frozenset(r for r in self.fr_regimes if r != nominal)
        self.hosts = spec.bus.hosts_software
        self.limit = spec.fault_response.l1.power_cycle_limit
        self.l3_status = spec.fault_response.l3.status
        self.subsystems = spec.fault_response.l1.subsystems


def _fmt(x, s) -> str:
    return f"{x} {s.role} in {s.mode}/{s.regime}{'' if s.app_running else ' (app down)'}"


# ---------------------------------------------------------------- invariants: (ctx, world) -> message

def _never_both_active(ctx: Context, world) -> Optional[str]:
    a, b = (world.state(x) for x in world.ids)
    if (a.regime in ctx.autonomous or b.regime in ctx.autonomous) and a.role == b.role == ctx.active:
        return "both members active in an autonomous regime: " + \
            "; ".join(_fmt(x, world.state(x)) for x in world.ids)
    return None


def _never_both_maneuvering(ctx: Context, world) -> Optional[str]:
    a, b = (world.state(x) for x in world.ids)
    if (a.regime in ctx.autonomous or b.regime in ctx.autonomous) and \
            ctx.runtime.maneuvering(a) and ctx.runtime.maneuvering(b):
        return "both members maneuvering in an autonomous regime: " + \
            "; ".join(_fmt(x, world.state(x)) for x in world.ids)
    return None


def _offnominal_roles(ctx: Context, world) -> Optional[str]:
    a, b = (world.state(x) for x in world.ids)
    if (a.regime in ctx.offnominal or b.regime in ctx.offnominal) and a.role == b.role == ctx.active:
        return "roles active-active while a member is off-nominal: " + \
            "; ".join(_fmt(x, world.state(x)) for x in world.ids)
    return None


def _single_cam(ctx: Context, world) -> Optional[str]:
    over = [x for x in world.ids if world.cams[x] > 1]
    if over:
        return "; ".join(f"{x} entered Escape autonomously {world.cams[x]} times in one episode" for x in over)
    return None


def _power_cycles(ctx: Context, world) -> Optional[str]:
    bad = [(x, sub, n) for x in world.ids for sub, n in zip(ctx.subsystems, world.state(x).power_cycles)
           if n > ctx.limit]
    if bad:
        return "; ".join(f"{x} power cycled {sub} {n} times (limit {ctx.limit})" for x, sub, n in bad)
    return None


# ---------------------------------------------------------------- step properties: (ctx, obs) -> message

def _safe_exit(ctx: Context, ob) -> Optional[str]:
    if ob.before.mode == "safe" and ob.inputs.ground is None and ob.after.mode not in ("safe", "escape"):
        return f"{ob.id} left Safe for {ob.after.mode} without a ground command"
    return None


def _no_autonomy_on_ground(ctx: Context, ob) -> Optional[str]:
    b, a = ob.before, ob.after
    if b.regime in ctx.ground and ob.inputs.ground is None and a.app_running:
        changed = [f"{k} {getattr(b, k)} -> {getattr(a, k)}" for k in ("mode", "role", "regime", "variables")
                   if getattr(b, k) != getattr(a, k)]
        if changed:
            return f"{ob.id} in the {b.regime} regime changed without a ground command: " + ", ".join(changed)
    return None


def _no_autonomous_into_frp(ctx: Context, ob) -> Optional[str]:
    if ob.before.bus != ctx.hosts and ob.after.bus == ctx.hosts:
        g = ob.inputs.ground
        if g is None or g.kind != "bus":
            return f"{ob.id}'s bus entered {ctx.hosts} from {ob.before.bus} without a ground bus command"
    return None


def _one_level(ctx: Context, ob) -> Optional[str]:
    d = ob.out.decision
    if d is None:
        return None
    problems = []
    if d.level is None:
        if not d.gated and (d.subsystem_action or d.role_response != "no_switch"
                            or d.mode_response != "no_mode_switch"):
            problems.append("no level but a response")
        # Held back (gated) or not: nothing may be executed.
        if any(isinstance(m, RoleSwitchCommand) for m in ob.out.messages):
            problems.append("no level but a role-switch command was sent")
        if any(n > o for n, o in zip(ob.after.power_cycles, ob.before.power_cycles)):
            problems.append("no level but a subsystem was power cycled")
    else:
        if d.subsystem_action and d.level != "L1":
            problems.append(f"subsystem action at level {d.level}")
        if d.role_response != "no_switch" and d.level != "L2":
            problems.append(f"role response {d.role_response} at level {d.level}")
        if d.mode_response == "escape" and d.level != "L3":
            problems.append(f"escape at level {d.level}")
        if d.level == "L1" and (d.role_response != "no_switch" or d.mode_response != "no_mode_switch"):
            problems.append("L1 with a role or mode response")
    if problems:
        return f"{ob.id}'s FR call ({d.rule or d.reason}): " + "; ".join(problems)
    return None


def _l3_preempts(ctx: Context, ob) -> Optional[str]:
    call = ob.fr_call
    if call is None:
        return None
    statuses, regime = call.get("statuses", {}), call.get("regime")
    d = ob.out.decision
    if statuses.get(ctx.l3_status) and regime in ctx.fr_regimes and d.level != "L3":
        return (f"{ob.id}: {ctx.l3_status} in the {regime} regime answered at level {d.level} "
                f"({d.rule or d.reason})")
    return None


CHECKS = {
    "formation.never_both_active": ("invariant", _never_both_active),
    "formation.never_both_maneuvering": ("invariant", _never_both_maneuvering),
    "regimes.offnominal_roles": ("invariant", _offnominal_roles),
    "modes.single_cam_per_episode": ("invariant", _single_cam),
    "fr.power_cycle_bounded": ("invariant", _power_cycles),
    "modes.safe_exit_by_command_or_escape": ("step", _safe_exit),
    "modes.no_autonomous_in_ground_regime": ("step", _no_autonomy_on_ground),
    "bus.no_autonomous_into_frp": ("step", _no_autonomous_into_frp),
    "fr.one_level_per_call": ("step", _one_level),
    "fr.l3_preempts": ("step", _l3_preempts),
}


def _text(name: str) -> str:
    try:
        from ..verify.properties import BY_NAME
        return BY_NAME[name].text
    except Exception:  # the prover's module is optional for fuzzing
        return name


PROPERTIES: tuple[FuzzProperty, ...] = tuple(
    FuzzProperty(name, kind, _text(name), fn) for name, (kind, fn) in CHECKS.items())
BY_NAME = {p.name: p for p in PROPERTIES}


def select(only: list[str] | None) -> list[FuzzProperty]:
    """Properties by name or group prefix (``formation`` selects ``formation.*``), as prove does."""
    from ..verify.prove import select as select_from
    return select_from(only, PROPERTIES)


class Checker:
    """Checks the selected properties after every tick of a World."""

    def __init__(self, spec: ir.Spec, runtime, props: list[FuzzProperty]):
        self.ctx = Context(spec, runtime)
        self.invariants = [p for p in props if p.kind == "invariant"]
        self.steps = [p for p in props if p.kind == "step"]

    def check_state(self, world) -> list[Violation]:
        """Invariants on the world's current state (state index ``world.step``)."""
        out = []
        for p in self.invariants:
            msg = p.check(self.ctx, world)
            if msg:
                out.append(Violation(p.name, world.step, None, msg))
        return out

    def check(self, world, observations: dict) -> list[Violation]:
        out = []
        for p in self.steps:
            for x, ob in observations.items():
                msg = p.check(self.ctx, ob)
                if msg:
                    out.append(Violation(p.name, ob.step, x, msg))
        return self.check_state(world) + out
