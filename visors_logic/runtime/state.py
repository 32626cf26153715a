"""The control state of one member, and what one step takes in and gives out.

The state is finite apart from the epoch counter, which is what lets the Z3 formation model in
``visors_logic.verify`` encode it variable for variable.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from .messages import Message

Value = bool | int | float | str


@dataclass(frozen=True, slots=True)
class AgentState:
    """Everything one member's payload software remembers between steps.

    ``variables`` holds the spec's mode variables in declaration order; ``power_cycles`` and
    ``subsystem_on`` follow the L1 subsystems in rule order. ``episode_priority`` is the highest
    fault priority handled in the current off-nominal episode (-1: none yet).
    """

    bus: str
    app_running: bool
    mode: str
    role: str
    regime: str
    variables: tuple[Value, ...]
    epoch: int
    episode_priority: int
    power_cycles: tuple[int, ...]
    subsystem_on: tuple[bool, ...]
    commissioned: bool = False
    holding: bool = False         # a response waits for the end of the holding period
    switch_pending: bool = False  # an auto-switch buffer is running
    demote_pending: bool = False  # demote_before_promote: false: handed over, demotes next step

    def evolve(self, **changes) -> AgentState:
        return replace(self, **changes)


@dataclass(frozen=True, slots=True)
class GroundCommand:
    """A command from the ground.

    ``kind`` is one of: ``mode`` (``name`` = a mode trigger such as ``cmd_start_campaign`` or
    ``cmd_mode_safe``), ``regime`` (``name`` = ``cmd_regime_<regime>``), ``role`` (``name`` =
    role, with ``epoch``), ``power_on`` (``name`` = subsystem), ``bus`` (``name`` = a bus
    command trigger such as ``cmd_enter_frp``), ``commissioned`` (after commissioning the boot
    default mode becomes Safe).
    """

    kind: str
    name: str = ""
    epoch: int = 0

    @property
    def model_name(self) -> str:
        """The formation model's name of this command (``mode__cmd_start_campaign``,
        ``role__active``, ``commissioned``): how proofs, fuzz traces and replays spell it."""
        return "commissioned" if self.kind == "commissioned" else f"{self.kind}__{self.name}"

    @staticmethod
    def from_model_name(name: str, epoch: int = 0) -> GroundCommand:
        """The command :attr:`model_name` names; ``epoch`` is kept for role commands only."""
        if name == "commissioned":
            return GroundCommand("commissioned")
        kind, sep, rest = name.partition("__")
        if not sep:
            raise ValueError(f"bad ground command {name!r}")
        return GroundCommand(kind, rest, epoch if kind == "role" else 0)


@dataclass(frozen=True, slots=True)
class StepInputs:
    """What reaches one member during one 1 Hz step.

    ``statuses`` is the full current diagnosis; ``diagnosis_changed`` says whether FD passes it
    to FR this step (FD reports only a diagnosis that differs from the previous one).
    ``events`` are on-board triggers from GNC (``orbit_reached``, ``campaign_complete``,
    ``cam_complete``); ``bus_event`` an autonomous bus trigger (``bus_fault``, ``low_battery``,
    ``recharged``, ``deployed``); ``bus_warning`` a ~5 min warning before the bus leaves FRP.
    ``peer``: in a formation of more than two, the remote whose statuses fill the diagnosis'
    ``*_remote`` inputs this step (the L2 table runs per pair); a handover the step sends is
    addressed to it. None with two members (the only remote).
    """

    statuses: dict[str, bool]
    diagnosis_changed: bool = False
    events: tuple[str, ...] = ()
    ground: tuple[GroundCommand, ...] = ()
    inbox: tuple[Message, ...] = ()
    bus_event: str | None = None
    bus_warning: bool = False
    peer: str | None = None


@dataclass(frozen=True, slots=True)
class Decision:
    """The result of one FR call: at most one level, and what it recommends.

    ``level`` is None when there is nothing to respond to, when the regime runs no fault
    response, or when off-nominal priority gating held the response back (``gated``).
    """

    level: str | None
    role_response: str = "no_switch"
    mode_response: str = "no_mode_switch"
    subsystem_action: tuple[str, str] | None = None  # (subsystem, 'turn_off'|'power_cycle')
    priority: int = -1
    rule: str = ""
    gated: bool = False
    reason: str = ""

    def as_dict(self) -> dict:
        action = None
        if self.subsystem_action:
            action = {"subsystem": self.subsystem_action[0], "action": self.subsystem_action[1]}
        return {"level": self.level, "role_response": self.role_response,
                "mode_response": self.mode_response, "subsystem_action": action,
                "priority": self.priority, "rule": self.rule, "gated": self.gated,
                "reason": self.reason}


NO_DECISION = Decision(None, reason="no fault diagnosed")


@dataclass(frozen=True, slots=True)
class StepOutputs:
    """What one step produced: messages to send, the FR decision, and a log of what changed."""

    messages: tuple[Message, ...] = ()
    decision: Decision | None = None
    log: tuple[str, ...] = field(default=())
