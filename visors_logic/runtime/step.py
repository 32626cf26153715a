"""The pure step function of one member: ``Runtime.step(state, inputs) -> (state, outputs)``.

This is the payload software's control logic with nothing hidden: no clock, no I/O, no
randomness. It is not written here: :class:`Runtime` is an adapter around the one step
definition, :class:`visors_logic.semantics.member.MemberEncoding`, instantiated with concrete
values (:class:`~visors_logic.semantics.ops.PyOps`). The proofs instantiate the same code with Z3
terms, so the thing that is proved is the thing that runs. The adapter only converts
:class:`AgentState` and :class:`StepInputs` to the definition's values and back, and turns its
outputs into messages, a :class:`Decision` and a log.

Within one step the order is fixed (see ``MemberEncoding.step``): the pending demotion of
``demote_before_promote: false``; the assert handler / bus warning (a stopping app sends its
shutdown notice, delegating the active role when FR row "0------" says send_switch); bus
transitions; a ground command; received role messages; fault response on a changed diagnosis;
the 2022 auto-switch; a GNC event.

**Batches.** One step of the definition takes at most one ground command and one GNC event. A
1 Hz cycle that brings several is, by definition, that many consecutive steps: the first takes
the bus event and warning with the first ground command; each further ground command gets a
step of its own; the last ground command's step also takes the received messages, the changed
diagnosis and the first event; each further event gets a step of its own. So commands still
come before messages, messages before FR, FR before events, as in one cycle, and every
behaviour of the runtime is a behaviour of the proved model with nothing reduced away.

**Quiet cycles.** A cycle with no input at all (no command, event, bus event or warning, no
role-carrying message, no changed diagnosis) of a member that is not about to stop (app status
working or software down), has no pending demotion and whose spec has no auto-switch leaves the
state unchanged; ``step`` then returns at once. That this is the definition's behaviour is
proved with Z3 for every spec the tests load (tests/verify/test_one_semantics.py).
"""
from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

from ..errors import BadInput
from ..semantics.member import NONE, MemberEncoding, app_status, mode_response_triggers
from ..semantics.ops import PyOps
from ..spec import expr as E
from ..spec import ir
from .messages import RoleSwitchCommand, RoleSwitchFlag, ShutdownNotice, carries_role
from .modes import ModeTable
from .response import FaultResponder
from .state import AgentState, Decision, StepInputs, StepOutputs


def _role_message(message) -> bool:
    """What the definition receives: role-carrying messages and (2022) role-switch flags."""
    return carries_role(message) or isinstance(message, RoleSwitchFlag)


def _role_message_for(message, me: str) -> bool:
    """A role message member ``me`` takes: not one addressed to another member (``to``)."""
    return _role_message(message) and getattr(message, "to", "") in ("", me)


class RuntimeBuildError(BadInput, ValueError):
    """The spec lacks something the runtime needs (reported before any machine runs)."""


@dataclass
class Recording:
    """What a Runtime's steps did, for a tool that watches it (the fuzz's recorder): the FR calls
    as (arguments, Decision), the mode edges as (origin, edge), and every step of the definition
    as (state before, inputs, outputs), the values prove's step properties read. Appended to by
    every ``Runtime.step`` while attached (``runtime.recorder = Recording()``); cleared by its owner."""

    decides: list[tuple[dict, Decision]] = field(default_factory=list)
    fires: list[tuple[str, ir.ModeTransition]] = field(default_factory=list)
    steps: list[tuple[dict, dict, dict]] = field(default_factory=list)

    def clear(self) -> None:
        self.decides.clear()
        self.fires.clear()
        self.steps.clear()


class Runtime:
    """One spec compiled for execution; shared by every member (identical code, own state)."""

    def __init__(self, spec: ir.Spec):
        self.app_status = app_status(spec)
        if self.app_status not in spec.status:
            raise RuntimeBuildError(f"spec {spec.name!r} has no status {self.app_status}")
        for trigger in mode_response_triggers(spec).values():
            if trigger not in spec.trigger:
                raise RuntimeBuildError(f"spec {spec.name!r} declares no mode trigger {trigger!r}")
        self.spec = spec
        self.ops = PyOps()
        self.member = MemberEncoding(spec, self.ops)
        # Table forms for the `decide` command, codegen and the fuzz's expectations; each is
        # checked equal to the one definition exhaustively (tests/verify/test_one_semantics.py).
        self.responder = FaultResponder(spec)
        self.member.table = self.responder
        self.modes = ModeTable(spec)
        self.active = spec.facts.active_role
        self.passive = spec.facts.passive_role
        self.accept_guard = E.compile_python(spec.role_switch.accept_when)
        self.addressed = spec.role_switch.handover == "addressed"
        self.bus_edges = {(t.source, t.trigger): t for t in spec.bus.transitions}
        self.regime_edges = {(t.source, t.trigger): t for t in spec.regime_transitions}
        self.subsystems = spec.fault_response.l1.subsystems
        self.variables_initial = tuple(v.initial for v in spec.variables)
        self.var_ids = tuple(v.id for v in spec.variables)
        self.var_index = {v: i for i, v in enumerate(self.var_ids)}
        self.maneuvering_modes = frozenset(spec.facts.maneuvering_modes)
        self.autonomous_regimes = frozenset(spec.facts.autonomous_regimes)
        fr = spec.fault_response
        self.auto_switch = fr.auto_switch
        self.auto_guard = E.compile_python(fr.auto_switch.when) if fr.auto_switch else None
        d = self.member.d
        # Instrumentation (the fuzz's recorder): with a Recording attached, every step appends
        # to it what it did; its owner clears it (the runtime never does).
        self.recorder: Recording | None = None
        self._ground = frozenset(d.ground[1:])
        self._events = frozenset(d.events[1:])

    # ---------------------------------------------------------------- states
    def initial_state(self) -> AgentState:
        """A member at launch: bus in its initial state, software not running."""
        spec = self.spec
        state = AgentState(
            bus=spec.bus.initial, app_running=False, mode=spec.mode_initial,
            role=self.passive, regime=spec.role_switch.regime_on_boot,
            variables=self.variables_initial, epoch=spec.role_switch.epoch_initial,
            episode_priority=-1, power_cycles=(0,) * len(self.subsystems),
            subsystem_on=(True,) * len(self.subsystems))
        return self.boot(state) if state.bus == spec.bus.hosts_software else state

    def boot(self, state: AgentState) -> AgentState:
        """The HSA starts (bus entered FRP): boot mode, boot role and regime; epoch kept."""
        return self.from_model(self.member.boot(self.to_model(state)))

    def maneuvering(self, state: AgentState) -> bool:
        """Whether this member may maneuver now (by its own software, in any regime)."""
        return (state.app_running and state.role == self.active
                and state.mode in self.maneuvering_modes)

    def guard_env(self, state: AgentState, statuses: Mapping[str, bool]) -> dict:
        return self.modes.env(state.mode, state.role, state.regime, state.variables, statuses)

    # ---------------------------------------------------------------- conversions
    def to_model(self, st: AgentState) -> dict:
        """The definition's state of an :class:`AgentState` (the ghost CAM counter at 0)."""
        return self.member.concrete_initial(st)

    def from_model(self, m: dict) -> AgentState:
        values = m["vars"]
        return AgentState(m["bus"], bool(m["app"]), m["mode"], m["role"], m["regime"],
                          tuple(values[v] for v in self.var_ids), int(m["epoch"]), int(m["prio"]),
                          tuple(int(c) for c in m["cycles"]), tuple(bool(o) for o in m["on"]),
                          bool(m["commissioned"]), bool(m["holding"]), bool(m["pending"]), bool(m["demote"]))

    # ---------------------------------------------------------------- the step
    def quiet(self, state: AgentState, inputs: StepInputs, me: str = "") -> bool:
        """Whether this cycle provably changes nothing (see the module docstring)."""
        return (not inputs.ground and not inputs.events and inputs.bus_event is None
                and not inputs.bus_warning and not inputs.diagnosis_changed and self.auto_switch is None
                and not (state.app_running and (state.demote_pending
                                                 or not inputs.statuses.get(self.app_status, True)))
                and not any(_role_message_for(m, me) for m in inputs.inbox))

    def step(self, state: AgentState, inputs: StepInputs, sender: str = "") -> tuple[AgentState, StepOutputs]:
        if self.quiet(state, inputs, sender):
            return state, StepOutputs()
        log: list[str] = []
        messages: list = []
        decision: Decision | None = None
        self.ops.log = log
        rec = self.recorder
        if rec is not None:
            self.ops.fires = rec.fires
        try:
            s = self.to_model(state)
            for inp in self.substeps(inputs, log, sender):
                before = s
                s, out = self.member.step(s, inp)
                if rec is not None:
                    rec.steps.append((before, inp, out))
                stopping, delegating, notice_epoch = out["notice"]
                valid, epoch, is_flag = out["send"]
                # addressed to the pair's remote (more than two members), unless roles.yaml
                # says a handover is broadcast ("": every remote may take it)
                to = (inputs.peer or "") if self.addressed else ""
                if stopping:
                    messages.append(ShutdownNotice(sender, bool(delegating), int(notice_epoch), to=to))
                elif valid:
                    messages.append(RoleSwitchFlag(sender, int(epoch)) if is_flag
                                    else RoleSwitchCommand(sender, int(epoch), to=to))
                if out["fr_ran"]:
                    decision = self._decision(out["decision"], out["fr_regime"], s)
                    if rec is not None:
                        rec.decides.append((out["fr_args"], decision))
                    if decision.level is not None:
                        log.append(f"FR {decision.level}: {decision.reason}")
                    elif decision.gated:
                        log.append(f"FR {decision.reason}")
        finally:
            self.ops.log = self.ops.fires = None
        return self.from_model(s), StepOutputs(tuple(messages), decision, tuple(log))

    def substeps(self, inputs: StepInputs, log: list[str] | None = None, me: str = "") -> Iterator[dict]:
        """The definition's one-command, one-event steps of a cycle (the module docstring).
        A role message addressed to another member (``to``, more than two members) is not in
        this member's inbox: the formation model's channels carry it to its addressee only."""
        ground = [c for c in inputs.ground if self._known_command(c, log)]
        events = [e for e in inputs.events if self._known_event(e, log)]
        inbox = [(True, m.epoch, isinstance(m, RoleSwitchFlag)) for m in inputs.inbox if _role_message_for(m, me)]
        last = max(len(ground), 1) - 1  # the step that takes messages, diagnosis, first event
        for i in range(last + max(len(events), 1)):
            command = ground[i] if i < len(ground) else None
            k = i - last  # index of this step's event
            yield {"statuses": inputs.statuses, "changed": inputs.diagnosis_changed and i == last,
                   "event": events[k] if 0 <= k < len(events) else NONE,
                   "ground": command.model_name if command else NONE,
                   "ground_epoch": command.epoch if command else 0,
                   "bus_event": (inputs.bus_event or NONE) if i == 0 else NONE,
                   "warning": inputs.bus_warning and i == 0,
                   "inbox": inbox if i == last else []}

    def _known_command(self, command, log) -> bool:
        kind, name = command.kind, command.name
        if kind == "role" and name not in self.spec.role:
            raise ValueError(f"ground role command names unknown role {name!r}; "
                             f"the spec has {', '.join(self.spec.role_ids)}")
        if kind == "power_on" and name not in self.subsystems:
            raise ValueError(f"ground power_on names unknown subsystem {name!r}; "
                             f"the spec has {', '.join(self.subsystems)}")
        if kind not in ("mode", "regime", "role", "power_on", "commissioned", "bus"):
            raise ValueError(f"unknown ground command kind {kind!r}")
        if command.model_name in self._ground:
            return True
        if log is not None:
            log.append(f"ground: {command.model_name} ignored (no such command in this spec)")
        return False

    def _known_event(self, event: str, log) -> bool:
        if event in self._events:
            return True
        if log is not None:
            log.append(f"event {event!r} ignored (not a GNC event of this spec)")
        return False

    def _decision(self, d: dict, regime: str, s: dict) -> Decision:
        """The runtime's report of the definition's FR decision."""
        if "decision" in d:  # from the lookup tables: their Decision, as is
            return d["decision"]
        if d["level"] != NONE:
            return self._describe(d, s)
        if not d["in_fr"]:
            return Decision(None, reason=f"no fault response in the {regime} regime")
        if d["gated"]:
            c = self._describe(d["candidate"], s)
            return Decision(None, c.role_response, c.mode_response, c.subsystem_action, c.priority, c.rule,
                            gated=True, reason=f"{c.reason}: held back, priority {c.priority} "
                                               f"below the episode's {s['prio']}")
        return Decision(None, reason="no fault diagnosed")

    def _describe(self, d: dict, s: dict) -> Decision:
        fr = self.spec.fault_response
        rule = d["rule"]
        level = d["level"]
        action = (d["sub"], d["act"]) if d["sub"] != NONE else None
        if rule == "l3":
            reason = f"{fr.l3.status}: {d['mode_resp']} ({s['role']})"
        elif rule == "l3.active_override":
            reason = f"{fr.l3.status}: {d['mode_resp']} (active, {fr.l3.active_override_text})"
        elif rule.startswith("l1."):
            reason = f"{rule[3:]}: {d['act']} {d['sub']}"
        else:
            row = fr.l2.rows[[r.index for r in fr.l2.rows].index(int(rule[6:]))]
            reason = f"L2 row {row.index} ({row.pattern})"
        return Decision(level, d["role_resp"], d["mode_resp"], action, int(d["prio"]), rule, reason=reason)
