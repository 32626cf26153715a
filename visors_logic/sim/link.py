"""The simulated inter-satellite link (ISL / XLINK) between the two agents.

Each direction is a FIFO of (delivery time, message). A message sent at tick ``t`` is delivered
at tick ``t + max(1, latency_s)`` (the receiver reads it in its next 1 Hz cycle at the earliest),
unless it is lost: independently with ``loss_probability``, or because the link is out when it
is sent or due (a blackout of both directions, ``outage``), or because one end's radio is dead
(``radio_ok`` of the sender at send time or of the receiver at delivery time is false: a
one-sided failure, e.g. the ISL hardware fault of FMECA scenarios 4/5 or L1 having turned the
radio off).

The spec's ``link`` (assumptions.yaml: capacity, drop, delay, duplicate, reorder) bounds what
this link may do to role messages (role-switch commands, delegating shutdown notices, role-switch
flags), as it bounds the formation model's channel. At most ``capacity`` role messages are in
flight per direction; one more is lost (a duplicate that would exceed it is not made). A link
that may not drop keeps a message it cannot deliver (random loss, an outage, a dead radio)
queued until it can, when it may delay; a link that may neither drop nor delay refuses a
configuration with losses or outages. A link that may not delay refuses a latency of more than
one tick (``delay_s``).

Seeded misbehaviour, each only where the spec allows it (else :class:`LinkConfigError`; a
scenario gets the same refusal located at its ``link:`` key, scenario.py):

* ``duplicate_probability``: a delivered message is also delivered again 1 to
  ``duplicate_lag_s`` ticks later (``duplicate``);
* ``reorder_probability``: a message is held back 1 to ``reorder_lag_s`` ticks beyond the
  latency, so messages sent after it overtake it (``reorder``; holding it is a ``delay``).

* ``delay_probability``: a message is held 1 to ``max_extra_delay_s`` ticks beyond the latency
  (``delay``).

At most ``capacity`` role messages are in flight per direction: one more is lost when the link
may drop, held at the sender (and sent with the sender's next messages, oldest first) when it
may only delay, and refused (:class:`LinkConfigError`: the sender broke the assumption the
proofs made) when it may do neither.

This is the one ISL model: the simulation's engine and the adapters
(:class:`visors_logic.adapters.isl.IslLink`, the same link behind the adapters' option names)
both run it. Payloads are opaque (the agents' messages, adapter data such as GNSS state packets
or burn announcements); only role messages count against the capacity.

All draws come from the simulation's seeded random stream, in sending order, so a scenario's
misbehaviour is reproducible. Each direction's queue is kept ordered by delivery time (ties in
sending order). What the receiver makes of an old or repeated message is the runtime's
business: the telemetry database ignores content older than what it has (sequence numbers),
and role-switch commands carry epochs.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..runtime.messages import carries_role
from ..spec import ir


def _is_role(message) -> bool:
    return carries_role(message) or type(message).__name__ == "RoleSwitchFlag"


class LinkConfigError(ValueError):
    """The scenario asks the link for a misbehaviour the spec's link does not allow."""


@dataclass
class LinkConfig:
    latency_s: float = 1.0
    loss_probability: float = 0.0
    outages: list = field(default_factory=list)  # [(start_s, end_s)]
    duplicate_probability: float = 0.0
    duplicate_lag_s: float = 3.0
    reorder_probability: float = 0.0
    reorder_lag_s: float = 3.0
    delay_probability: float = 0.0
    max_extra_delay_s: float = 5.0


#: The scenario ``link:`` keys of the seeded misbehaviour (LinkConfig fields of the same name).
LINK_MISBEHAVIOUR = ("duplicate_probability", "duplicate_lag_s", "reorder_probability", "reorder_lag_s",
                     "delay_probability", "max_extra_delay_s")


@dataclass
class LinkStats:
    """What the link did to one sender's messages."""

    sent: int = 0
    delivered: int = 0
    lost: int = 0
    duplicated: int = 0
    delayed: int = 0
    reordered: int = 0
    held_for_capacity: int = 0


def refusals(config: LinkConfig, allowed: ir.Link, tick_s: float = 1.0) -> list[tuple[str, str]]:
    """(setting, reason) for each misbehaviour ``config`` asks of a link the spec does not allow."""
    out = []
    if not allowed.delay and config.latency_s > tick_s + 1e-9:
        out.append(("latency_s", f"latency {config.latency_s} s is a delay beyond one {tick_s} s tick, "
                    "and the spec's link may not delay (assumptions.yaml link.delay)"))
    if not (allowed.drop or allowed.delay) and (config.loss_probability > 0 or config.outages):
        out.append(("loss_probability", "losses and outages need a link that may drop or delay; the spec's "
                    "link may do neither (assumptions.yaml link)"))
    if config.duplicate_probability > 0 and not allowed.duplicate:
        out.append(("duplicate_probability", "the spec's link may not duplicate (assumptions.yaml "
                    "link.duplicate)"))
    if config.reorder_probability > 0 and not (allowed.reorder and allowed.delay):
        out.append(("reorder_probability", "reordering holds a message back: the spec's link must allow "
                    "reorder and delay (assumptions.yaml link)"))
    if config.delay_probability > 0 and not allowed.delay:
        out.append(("delay_probability", "the spec's link may not delay (assumptions.yaml link.delay)"))
    for key in ("loss_probability", "duplicate_probability", "reorder_probability", "delay_probability"):
        p = getattr(config, key)
        if not 0.0 <= p <= 1.0:
            out.append((key, f"a link probability must be in [0, 1], got {p}"))
    return out


class Link:
    def __init__(self, config: LinkConfig, members: tuple[str, ...], rng: np.random.Generator,
                 allowed: ir.Link | None = None, tick_s: float = 1.0):
        self.c = config
        self.allowed = allowed = allowed if allowed is not None else ir.Link()
        bad = refusals(config, allowed, tick_s)
        if bad:
            raise LinkConfigError(bad[0][1])
        self.rng = rng
        self.queues: dict[str, deque] = {m: deque() for m in members}  # keyed by receiver
        self.delay = max(1, int(math.ceil(config.latency_s - 1e-9)))
        self.outages = sorted((float(a), float(b)) for a, b in config.outages)
        self.sent = {m: 0 for m in members}
        self.delivered = {m: 0 for m in members}
        self.lost = {m: 0 for m in members}
        self.duplicated = {m: 0 for m in members}  # by sender
        self.reordered = {m: 0 for m in members}   # by sender: held back behind later messages
        self.delayed = {m: 0 for m in members}     # by sender: held back (delay_probability)
        self.held = {m: 0 for m in members}        # by sender: role messages held for capacity
        self.backlog: dict[str, list] = {m: [] for m in members}  # keyed by receiver: (sender, message)

    @staticmethod
    def _put(q: deque, due: float, message) -> None:
        """Insert keeping q ordered by delivery time (stable: ties stay in sending order)."""
        i = len(q)
        while i > 0 and q[i - 1][0] > due:
            i -= 1
        q.insert(i, (due, message))

    def _lag(self, max_s: float) -> int:
        return int(self.rng.integers(1, max(1, int(round(max_s))) + 1))

    @property
    def predictable(self) -> bool:
        """No random misbehaviour: what the link does follows from the schedule alone (event
        stepping may then fast-forward the periodic traffic, events.py)."""
        c = self.c
        return (c.loss_probability == 0.0 and c.duplicate_probability == 0.0 and c.reorder_probability == 0.0
                and c.delay_probability == 0.0)

    def out(self, t: float) -> bool:
        for a, b in self.outages:
            if a <= t < b:
                return True
            if a > t:
                break
        return False

    def send(self, t: float, sender: str, receiver: str, messages, sender_radio_ok: bool) -> None:
        held = self.backlog[receiver]
        if not messages and not held:
            return
        if held:  # role messages held for capacity go first, oldest first (counted as sent already)
            self.backlog[receiver] = []
        blocked = not sender_radio_ok or self.out(t)
        q = self.queues[receiver]
        keep = not self.allowed.drop and self.allowed.delay  # held back instead of lost
        for again, m in [(True, m) for _, m in held] + [(False, m) for m in messages]:
            if not again:
                self.sent[sender] += 1
            role = _is_role(m)
            if role and sum(_is_role(x) for _, x in q) >= self.allowed.capacity:
                # more role messages in flight than the link holds: lost, held at the sender, or
                # (a link that may do neither) the sender broke the assumption the proofs made
                if self.allowed.drop:
                    self.lost[sender] += 1
                elif self.allowed.delay:
                    self.backlog[receiver].append((sender, m))
                    self.held[sender] += not again
                else:
                    raise LinkConfigError(f"{sender} has more than {self.allowed.capacity} role messages in "
                                          "flight and the spec's link may neither drop nor delay "
                                          "(assumptions.yaml link)")
                continue
            if blocked or (self.c.loss_probability > 0 and self.rng.random() < self.c.loss_probability):
                if keep:
                    self._put(q, t + 2 * self.delay, m)  # delivered late, not lost
                    continue
                self.lost[sender] += 1
                continue
            due = t + self.delay
            if self.c.delay_probability > 0 and self.rng.random() < self.c.delay_probability:
                due += self._lag(math.floor(self.c.max_extra_delay_s))
                self.delayed[sender] += 1
            if self.c.reorder_probability > 0 and self.rng.random() < self.c.reorder_probability:
                due += self._lag(self.c.reorder_lag_s)
                self.reordered[sender] += 1
            self._put(q, due, m)
            if self.c.duplicate_probability > 0 and self.rng.random() < self.c.duplicate_probability:
                if role and sum(_is_role(x) for _, x in q) >= self.allowed.capacity:
                    continue  # the copy would exceed the role-message capacity: not made
                self._put(q, due + self._lag(self.c.duplicate_lag_s), m)
                self.duplicated[sender] += 1

    def receive(self, t: float, receiver: str, radio_ok: bool) -> list:
        q = self.queues[receiver]
        if not q or q[0][0] > t:
            return []
        out = []
        blocked = not radio_ok or self.out(t)
        while q and q[0][0] <= t:
            if blocked and not self.allowed.drop and self.allowed.delay:
                break  # kept in order until the link can deliver
            _, m = q.popleft()
            if blocked:
                sender = getattr(m, "sender", None) or self._other(receiver)
                self.lost[sender] = self.lost.get(sender, 0) + 1
            else:
                out.append(m)
                self.delivered[receiver] += 1
        return out

    def _other(self, member: str) -> str:
        """The sender of a two-member link's messages to ``member`` (for payloads that do not name it)."""
        return next((m for m in self.sent if m != member), member)

    def stats(self, sender: str) -> LinkStats:
        """What the link did to ``sender``'s messages so far."""
        receiver = self._other(sender)
        return LinkStats(self.sent[sender], self.delivered.get(receiver, 0), self.lost.get(sender, 0),
                         self.duplicated[sender], self.delayed[sender], self.reordered[sender], self.held[sender])
