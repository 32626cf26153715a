"""The simulated inter-satellite link (ISL / XLINK) between the two agents.

Each direction is a FIFO of (delivery time, message). A message sent at tick ``t`` is delivered
at tick ``t + max(1, latency_s)`` (the receiver reads it in its next 1 Hz cycle at the earliest),
unless it is lost: independently with ``loss_probability``, or because the link is out when it
is sent or due (a blackout of both directions, ``outage``), or because one end's radio is dead
(``radio_ok`` of the sender at send time or of the receiver at delivery time is false: a
one-sided failure, e.g. the ISL hardware fault of FMECA scenarios 4/5 or L1 having turned the
radio off).
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np


@dataclass
class LinkConfig:
    latency_s: float = 1.0
    loss_probability: float = 0.0
    outages: list = field(default_factory=list)  # [(start_s, end_s)]


class Link:
    def __init__(self, config: LinkConfig, members: tuple[str, str], rng: np.random.Generator):
        self.c = config
        self.rng = rng
        self.queues = {m: deque() for m in members}  # keyed by receiver
        self.delay = max(1, int(math.ceil(config.latency_s - 1e-9)))
        self.outages = sorted((float(a), float(b)) for a, b in config.outages)
        self.sent = {m: 0 for m in members}
        self.delivered = {m: 0 for m in members}
        self.lost = {m: 0 for m in members}

    def out(self, t: float) -> bool:
        for a, b in self.outages:
            if a <= t < b:
                return True
            if a > t:
                break
        return False

    def send(self, t: float, sender: str, receiver: str, messages, sender_radio_ok: bool) -> None:
        if not messages:
            return
        blocked = not sender_radio_ok or self.out(t)
        q = self.queues[receiver]
        for m in messages:
            self.sent[sender] += 1
            if blocked or (self.c.loss_probability > 0 and self.rng.random() < self.c.loss_probability):
                self.lost[sender] += 1
                continue
            q.append((t + self.delay, m))

    def receive(self, t: float, receiver: str, radio_ok: bool) -> list:
        q = self.queues[receiver]
        if not q or q[0][0] > t:
            return []
        out = []
        blocked = not radio_ok or self.out(t)
        while q and q[0][0] <= t:
            _, m = q.popleft()
            if blocked:
                self.lost[m.sender] = self.lost.get(m.sender, 0) + 1
            else:
                out.append(m)
                self.delivered[receiver] += 1
        return out
