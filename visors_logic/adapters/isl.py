"""The inter-satellite link (ISL / XLINK) for adapters: the simulation's one ISL model
(:class:`visors_logic.sim.link.Link`) behind the adapters' option names.

The spec's ``assumptions.yaml`` ``link`` (:class:`visors_logic.spec.ir.Link`) says what the link
may do to messages: drop (lose), delay (keep without delivery), duplicate (deliver and keep) and
reorder (deliver out of sending order), with at most ``capacity`` role messages (role-switch
commands, delegating shutdown notices, role-switch flags) in flight per direction. The proofs
assume exactly that channel ([FM] Figure 6: temporary outages "are almost certain to occur on
orbit"), so a simulation that feeds the verified logic a worse link tests something that was
not proved. :class:`IslLink` therefore refuses a configuration that asks for a misbehaviour the
spec does not allow (:class:`LinkOptionError`, located at the spec's link section), and applies
the allowed ones at random rates, exactly as the simulation's link does (one model, sim/link.py):

* drop: each message is lost with ``drop_probability`` (asking it of a link that may not drop
  is refused); during an ``outage`` every message is lost, or, on a link that may delay but not
  drop, held until the outage ends;
* delay: each message is held ``1..max_extra_delay_s`` extra seconds with ``delay_probability``;
* duplicate: a delivered message is delivered once more one tick later with
  ``duplicate_probability``;
* reorder: a message is held one tick (so the next one overtakes it) with
  ``reorder_probability`` (holding it is also a delay: needs ``delay`` too);
* capacity: one role message more than ``capacity`` in flight is lost (may drop) or held at the
  sender until there is room (may delay only).

A message whose sender's radio is dead (or off) at sending time never enters the link (or, on a
link that may delay but not drop, waits in it); likewise at a dead receiver. Payloads are
opaque: the agents' messages and any adapter data (GNSS state packets, burn announcements)
travel the same queues; only role messages count against capacity.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import BadInput
from ..sim.link import Link, LinkConfig, LinkConfigError, LinkStats, _is_role, refusals
from ..spec import ir

__all__ = ["IslLink", "LinkOptionError", "LinkOptions", "LinkStats", "is_role_message"]


def is_role_message(message: Any) -> bool:
    """Whether a payload counts against the link's role-message capacity."""
    return _is_role(message)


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


class IslLink:
    """Both directions of the ISL between two members (see the module docstring)."""

    def __init__(self, allowed: ir.Link, members: Sequence[str], options: LinkOptions | None = None,
                 seed: int = 0, tick_s: float = 1.0):
        o = options if options is not None else LinkOptions()
        self.allowed, self.options, self.tick_s = allowed, o, tick_s
        self.members = tuple(members)
        if len(self.members) != 2:
            raise LinkOptionError(f"the ISL joins two members, got {len(self.members)}")
        config = LinkConfig(latency_s=max(tick_s, o.latency_s), loss_probability=o.drop_probability,
                            outages=[tuple(w) for w in o.outages], duplicate_probability=o.duplicate_probability,
                            duplicate_lag_s=tick_s, reorder_probability=o.reorder_probability, reorder_lag_s=tick_s,
                            delay_probability=o.delay_probability, max_extra_delay_s=o.max_extra_delay_s)
        bad = refusals(config, allowed, tick_s)
        if o.drop_probability > 0 and not allowed.drop:
            # the adapter's option asks for lost messages; the sim's loss_probability on such a link
            # is a late delivery instead (a radio frame lost and sent again)
            bad.insert(0, ("drop_probability", "the link options ask the ISL to drop messages, which the spec's "
                           "link may not do (assumptions.yaml link.drop: false)"))
        if bad:
            raise LinkOptionError(f"{bad[0][1]} (spec link at {allowed.loc})")
        self.link = Link(config, self.members, np.random.default_rng(seed), allowed, tick_s)

    @property
    def queues(self) -> dict:
        """Per receiver: the (due time, payload) in flight, in delivery order."""
        return self.link.queues

    @property
    def stats(self) -> dict[str, LinkStats]:
        """Per sender: what the link did to its payloads."""
        return {m: self.link.stats(m) for m in self.members}

    def other(self, member: str) -> str:
        a, b = self.members
        return b if member == a else a

    def out(self, t: float) -> bool:
        return self.link.out(t)

    def send(self, t: float, sender: str, payloads: Iterable[Any], radio_ok: bool = True) -> None:
        try:
            self.link.send(t, sender, self.other(sender), list(payloads), radio_ok)
        except LinkConfigError as exc:  # a link that may neither drop nor delay, over capacity
            raise LinkOptionError(f"{exc} (spec link at {self.allowed.loc})") from None

    def receive(self, t: float, receiver: str, radio_ok: bool = True) -> list[Any]:
        """The payloads due at ``receiver`` by time ``t``, in delivery order."""
        return self.link.receive(t, receiver, radio_ok)
