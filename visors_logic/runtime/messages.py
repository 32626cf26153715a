"""Messages that cross the inter-satellite link (ISL).

[FM] Figure 10 "Information flow across the formation": each member sends its state of health
(its own formation statuses, principle 1) every FD cycle; a role switch is a command from the
active member's PSM to the remote PSM; the FSW assert handler sends an emergency shutdown notice
before the app stops. Role-carrying messages hold an epoch so a stale or duplicated one is never
accepted (roles.yaml).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class StateOfHealth:
    """The sender's self-diagnosis, shared so the receiver can fill in its *_remote statuses."""

    sender: str
    seq: int
    maneuver_planning_ok: bool
    maneuver_execution_ok: bool
    role: str
    mode: str
    regime: str
    epoch: int


@dataclass(frozen=True, slots=True)
class RoleSwitchCommand:
    """Sent by an active member that has just demoted itself; promotes a passive receiver.
    ``to``: the one member it is for in a formation of more than two ("" with two)."""

    sender: str
    epoch: int
    seq: int = 0
    to: str = ""


@dataclass(frozen=True, slots=True)
class ShutdownNotice:
    """Last words of a stopping app. ``delegate`` carries the active role (with ``epoch``)."""

    sender: str
    delegate: bool
    epoch: int
    seq: int = 0
    to: str = ""  # the member a delegation is for (more than two members)


@dataclass(frozen=True, slots=True)
class RoleSwitchFlag:
    """[CONOPS] broadcast by a member that promoted itself (auto-switch): an active receiver
    with an older epoch demotes itself, so contact re-established never leaves two actives."""

    sender: str
    epoch: int
    seq: int = 0


# Every message carries the sender's sequence number (stamped by the Agent), so a receiver can
# ignore a message the link delayed behind a newer one for telemetry purposes.
Message = StateOfHealth | RoleSwitchCommand | ShutdownNotice | RoleSwitchFlag


def carries_role(message: Message) -> bool:
    """Whether a message hands over the active role."""
    return isinstance(message, RoleSwitchCommand) or (
        isinstance(message, ShutdownNotice) and message.delegate)
