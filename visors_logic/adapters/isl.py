"""A simple inter-satellite link (ISL / XLINK) model for adapters: two members, one queue per
direction, the misbehaviour the spec allows and nothing more.

The spec's ``assumptions.yaml`` ``link`` (:class:`visors_logic.spec.ir.Link`) says what the link
may do to messages: drop (lose), delay (keep without delivery), duplicate (deliver and keep) and
reorder (deliver out of sending order), with at most ``capacity`` role messages (role-switch
commands, delegating shutdown notices, role-switch flags) in flight per direction. The proofs
assume exactly that channel ([FM] Figure 6: temporary outages "are almost certain to occur on
orbit"), so a simulation that feeds the verified logic a worse link tests something that was
not proved. :class:`IslLink` therefore refuses a configuration that asks for a misbehaviour the
spec does not allow (:class:`LinkOptionError`), and applies the allowed ones at random rates:

* drop: each message is lost with ``drop_probability``; during an ``outage`` every message is
  lost (a link that may not drop but may delay holds it until the outage ends instead);
* delay: each message is held ``1..max_extra_delay_s`` extra seconds with ``delay_probability``;
* duplicate: a delivered message is delivered once more one second later with
  ``duplicate_probability``;
* reorder: a message is held one second (so the next one overtakes it) with
  ``reorder_probability`` (holding it is also a delay: needs ``delay`` too);
* capacity: one role message more than ``capacity`` in flight is lost (may drop) or held at the
  sender until there is room (may delay only).

A message whose sender's radio is dead (or off) at sending time never enters the link; one whose
receiver's radio is dead at delivery is lost with it (a hardware fault, FMECA scenarios 4/5, not
link misbehaviour). Payloads are opaque: the agents' messages and any adapter data (GNSS state
packets, burn announcements) travel the same queues; only role messages count against capacity.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import BadInput
from ..runtime.messages import carries_role
from ..spec import ir


def is_role_message(message: Any) -> bool:
    """Whether a payload counts against the link's role-message capacity."""
    return carries_role(message) or type(message).__name__ == "RoleSwitchFlag"


class LinkOptionError(BadInput, ValueError):
    """The link options ask for a misbehaviour the spec's link (assumptions.yaml) does not allow
    (exit 2 from a command). Remedy: drop that option, or allow the misbehaviour in the spec's
    ``link`` section and prove the spec again."""


@dataclass(frozen=True)
class LinkOptions:
    """Rates of the link's misbehaviour (each needs the spec to allow it, see module docstring)."""

    latency_s: float = 1.0
    drop_probability: float = 0.0
    delay_probability: float = 0.0
    max_extra_delay_s: float = 5.0
    duplicate_probability: float = 0.0
    reorder_probability: float = 0.0
    outages: tuple[tuple[float, float], ...] = ()


@dataclass
class LinkStats:
    sent: int = 0
    delivered: int = 0
    lost: int = 0
    duplicated: int = 0
    delayed: int = 0
    reordered: int = 0
    held_for_capacity: int = 0


@dataclass(order=True)
class _Item:
    due: float
    order: int
    payload: Any = field(compare=False)
    role: bool = field(compare=False, default=False)


class IslLink:
    """Both directions of the ISL between two members (see the module docstring)."""

    def __init__(self, allowed: ir.Link, members: Sequence[str], options: LinkOptions | None = None,
                 seed: int = 0, tick_s: float = 1.0):
        o = options if options is not None else LinkOptions()
        self.allowed, self.options, self.tick_s = allowed, o, tick_s
        need = {"drop": o.drop_probability > 0, "duplicate": o.duplicate_probability > 0,
                "reorder": o.reorder_probability > 0,
                "delay": o.delay_probability > 0 or o.reorder_probability > 0 or o.latency_s > tick_s + 1e-9}
        for name, wanted in need.items():
            if wanted and not getattr(allowed, name):
                raise LinkOptionError(f"the link options ask the ISL to {name} messages, which the spec's link may "
                                      f"not do (assumptions.yaml link.{name}: false at {allowed.loc})")
        if o.outages and not (allowed.drop or allowed.delay):
            raise LinkOptionError("outages need a link that may drop or delay; the spec's link may do neither "
                                  f"(assumptions.yaml link at {allowed.loc})")
        for p in (o.drop_probability, o.delay_probability, o.duplicate_probability, o.reorder_probability):
            if not 0.0 <= p <= 1.0:
                raise LinkOptionError(f"a link probability must be in [0, 1], got {p}")
        self.members = tuple(members)
        if len(self.members) != 2:
            raise LinkOptionError(f"the ISL joins two members, got {len(self.members)}")
        self.rng = np.random.default_rng(seed)
        self.latency = max(tick_s, o.latency_s)
        self.queues: dict[str, list[_Item]] = {m: [] for m in self.members}   # keyed by receiver
        self.backlog: dict[str, list[Any]] = {m: [] for m in self.members}    # keyed by receiver
        self.stats = {m: LinkStats() for m in self.members}                   # keyed by sender
        self._order = 0

    def other(self, member: str) -> str:
        a, b = self.members
        return b if member == a else a

    def out(self, t: float) -> bool:
        return any(a <= t < b for a, b in self.options.outages)

    def _outage_end(self, t: float) -> float:
        return max((b for a, b in self.options.outages if a <= t < b), default=t)

    def _roles_in_flight(self, receiver: str) -> int:
        return sum(1 for item in self.queues[receiver] if item.role)

    def send(self, t: float, sender: str, payloads: Iterable[Any], radio_ok: bool = True) -> None:
        receiver = self.other(sender)
        st, o, a = self.stats[sender], self.options, self.allowed
        pending = self.backlog[receiver] + list(payloads)
        self.backlog[receiver] = []
        if not radio_ok:
            st.lost += len(pending)
            return
        for m in pending:
            st.sent += 1
            role = is_role_message(m)
            if role and self._roles_in_flight(receiver) >= a.capacity:
                if a.drop:
                    st.lost += 1
                elif a.delay:
                    st.held_for_capacity += 1
                    self.backlog[receiver].append(m)
                else:  # neither: the sender broke the assumption the proofs made
                    raise LinkOptionError(f"{sender} has more than {a.capacity} role messages in flight and the "
                                          "spec's link may neither drop nor delay (assumptions.yaml link)")
                continue
            due = t + self.latency
            if self.out(t):
                if a.drop:
                    st.lost += 1
                    continue
                due = self._outage_end(t) + self.latency  # may delay (checked at construction)
                st.delayed += 1
            elif o.drop_probability and self.rng.random() < o.drop_probability:
                st.lost += 1
                continue
            if o.delay_probability and self.rng.random() < o.delay_probability:
                due += float(self.rng.integers(1, max(1, int(math.floor(o.max_extra_delay_s))) + 1))
                st.delayed += 1
            if o.reorder_probability and self.rng.random() < o.reorder_probability:
                due += self.tick_s
                st.reordered += 1
            self._order += 1
            self.queues[receiver].append(_Item(due, self._order, m, role))
            if o.duplicate_probability and self.rng.random() < o.duplicate_probability:
                self._order += 1
                self.queues[receiver].append(_Item(due + self.tick_s, self._order, m, role))
                st.duplicated += 1

    def receive(self, t: float, receiver: str, radio_ok: bool = True) -> list[Any]:
        """The payloads due at ``receiver`` by time ``t``, in delivery order."""
        q = self.queues[receiver]
        due = sorted(item for item in q if item.due <= t + 1e-9)
        if not due:
            return []
        if self.out(t) and not self.allowed.drop:
            return []  # held until the outage ends (the link may delay, checked at construction)
        self.queues[receiver] = [item for item in q if item.due > t + 1e-9]
        st = self.stats[self.other(receiver)]
        if not radio_ok or self.out(t):
            st.lost += len(due)
            return []
        st.delivered += len(due)
        return [item.payload for item in due]
