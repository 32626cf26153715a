"""One spacecraft's payload software: telemetry database + FD + FR + mode/role/regime logic.

Both members run the same code built from the same spec and differ only in the id they are
given ([FM]: "these two deployments are functionally identical; and simply able to discern
which spacecraft they are running on via a local identifier"). ``Agent.tick`` is called at the
FD rate (1 Hz) by a simulation or a test harness; the decisions are made by the pure
:meth:`Runtime.step`, and the state after each tick is in ``agent.state``.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import replace
from typing import Any

from ..spec import ir
from .detection import FaultDetector
from .messages import Message, StateOfHealth
from .state import AgentState, Decision, GroundCommand, StepInputs, StepOutputs
from .step import Runtime
from .telemetry import TelemetryDB


class Agent:
    def __init__(self, spec_or_runtime: ir.Spec | Runtime, spacecraft_id: str,
                 state: AgentState | None = None, t0: float = 0.0):
        self.runtime = spec_or_runtime if isinstance(spec_or_runtime, Runtime) else Runtime(spec_or_runtime)
        spec = self.runtime.spec
        known = [s.id for s in spec.spacecraft]
        if spacecraft_id not in known:
            raise ValueError(f"unknown spacecraft {spacecraft_id!r}; the spec has {', '.join(known)}")
        self.id = spacecraft_id
        self.state = state if state is not None else self.runtime.initial_state()
        self.fd = FaultDetector(spec)
        self.db = TelemetryDB(spec, t0)
        self.statuses = dict(self.fd.healthy)
        self.seq = 0
        # Every FR decision of the last tick, one per FR call, in call order (two members: at
        # most one, the tick's ``decision``; more: one per changed pair, see _tick_pairs).
        self.decisions: tuple[Decision, ...] = ()
        # More than two members: one diagnosis per remote ([FM] Figure 6: each member stores
        # the latest diagnosis of every remote), each with its own telemetry database (the
        # remote-filled channels) and FD history; the L2 table runs per pair (Runtime.step with
        # StepInputs.peer). remotes[0]'s pair is self.db / self.fd.
        self.remotes = tuple(s.id for s in spec.spacecraft if s.id != spacecraft_id)
        self.pairs: dict[str, tuple[TelemetryDB, FaultDetector]] = {}
        if len(self.remotes) > 1:
            self.pairs = {self.remotes[0]: (self.db, self.fd)}
            self.pairs.update({r: (TelemetryDB(spec, t0), FaultDetector(spec)) for r in self.remotes[1:]})
            self.pair_statuses = {r: dict(self.fd.healthy) for r in self.remotes}
        # The link subsystem (monitors.yaml ``subsystems``, ``meaning: link``): while L1 has it
        # off, no state of health goes out. None: the spec has no such subsystem (or L1 never
        # turns it off).
        link, powered = spec.facts.link_subsystem, spec.fault_response.l1.subsystems
        self._isl = powered.index(link) if link in powered else None
        # The own statuses the state of health shares (``meaning: planning`` / ``execution``).
        self._planning = spec.facts.status.get("planning")
        self._execution = spec.facts.status.get("execution")

    @property
    def maneuvering(self) -> bool:
        return self.runtime.maneuvering(self.state)

    def tick(self, t: float, telemetry: Mapping[str, Any] | None = None,
             inbox: Iterable[Message] = (), events: Iterable[str] = (),
             ground: Iterable[GroundCommand] = (), bus_event: str | None = None,
             bus_warning: bool = False) -> StepOutputs:
        """One 1 Hz cycle. Returns what was decided and the messages to put on the ISL."""
        if self.pairs:
            return self._tick_pairs(t, telemetry, tuple(inbox), tuple(events), tuple(ground), bus_event,
                                    bus_warning)
        was_running = self.state.app_running
        inbox = tuple(inbox)
        if telemetry:
            self.db.write(telemetry)
        if was_running:
            for message in inbox:
                self.db.receive(message, t)
            self.statuses, changed = self.fd.step(self.db.snapshot(t))
        else:
            changed = False
        inputs = StepInputs(self.statuses, changed, tuple(events), tuple(ground), inbox if was_running else (),
                            bus_event, bus_warning)
        self.state, out = self.runtime.step(self.state, inputs, self.id)
        self.decisions = () if out.decision is None else (out.decision,)
        if out.messages:
            out = StepOutputs(tuple(self._stamp(m) for m in out.messages), out.decision, out.log)
        if self.state.app_running and not was_running:
            # A booting app starts with an empty (nominal) telemetry database and FD history:
            # they are the app's volatile memory. The spacecraft refills it from its next tick.
            self.statuses = self._forget(self.db, self.fd, t)
        if self.state.app_running and self._isl_on():
            self.seq += 1
            out = StepOutputs(out.messages + (self.state_of_health(),), out.decision, out.log)
        return out

    def _tick_pairs(self, t, telemetry, inbox, events, ground, bus_event, bus_warning) -> StepOutputs:
        """The cycle of a member of a formation of more than two: each remote's pair is
        diagnosed apart, and each changed pair is one FR call about that remote (its peer), as
        consecutive steps of the definition: the first takes the ground commands, the bus and
        the received messages, the last the events (commands, messages, FR, events: the order
        of one cycle).

        Every call's decision is in ``self.decisions``; the returned one is the last that ran a
        response (``level`` set), else the last held back or idle: a later pair's held-back
        call does not hide an earlier pair's executed response."""
        was_running = self.state.app_running
        changed: list[str] = []
        by_sender: dict[str, list[Message]] = {}
        if was_running:
            for message in inbox:  # each pair's database reads its own remote's messages, in order
                by_sender.setdefault(message.sender, []).append(message)
        for r, (db, fd) in self.pairs.items():
            if telemetry:
                db.write(telemetry)
            if was_running:
                for message in by_sender.get(r, ()):
                    db.receive(message, t)
                self.pair_statuses[r], moved = fd.step(db.snapshot(t))
                if moved:
                    changed.append(r)
        self.statuses = self.pair_statuses[self.remotes[0]]
        peers = changed or [self.remotes[0]]
        messages: list[Message] = []
        logs: list[str] = []
        decisions: list[Decision] = []
        for i, peer in enumerate(peers):
            first, last = i == 0, i == len(peers) - 1
            inputs = StepInputs(self.pair_statuses[peer], peer in changed, events if last else (),
                                ground if first else (), inbox if first and was_running else (),
                                bus_event if first else None, bus_warning and first, peer=peer)
            self.state, out = self.runtime.step(self.state, inputs, self.id)
            messages += [self._stamp(m) for m in out.messages]
            logs += out.log
            if out.decision is not None:
                decisions.append(out.decision)
        self.decisions = tuple(decisions)
        ran = [d for d in decisions if d.level is not None]
        decision = ran[-1] if ran else decisions[-1] if decisions else None
        if self.state.app_running and not was_running:  # every pair's volatile memory, as above
            self.pair_statuses = {r: self._forget(db, fd, t) for r, (db, fd) in self.pairs.items()}
            self.statuses = self.pair_statuses[self.remotes[0]]
        if self.state.app_running and self._isl_on():
            self.seq += 1
            messages.append(self.state_of_health())
        return StepOutputs(tuple(messages), decision, tuple(logs))

    @staticmethod
    def _forget(db: TelemetryDB, fd: FaultDetector, t: float) -> dict[str, bool]:
        """A booting app's telemetry database and FD history: nominal, empty; healthy statuses."""
        fd.reset()
        db.values = dict(db.nominal)
        db.last_remote_time = t
        return dict(fd.healthy)

    def _stamp(self, message: Message) -> Message:
        self.seq += 1
        return replace(message, seq=self.seq)

    def _isl_on(self) -> bool:
        return self._isl is None or self.state.subsystem_on[self._isl]

    def state_of_health(self) -> StateOfHealth:
        s = self.statuses
        planning = s.get(self._planning, True) if self._planning else True
        execution = s.get(self._execution, True) if self._execution else True
        return StateOfHealth(self.id, self.seq, bool(planning), bool(execution), self.state.role,
                             self.state.mode, self.state.regime, self.state.epoch)
