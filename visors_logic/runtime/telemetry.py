"""The telemetry database of one member ([FM] Figure 10).

It holds the latest value of every channel the spec declares, starting at the channel's nominal
value: local subsystem telemetry written by the spacecraft (or the simulation), and what arrives
from the remote over the ISL. Writing an undeclared channel is an error, so a typo in a
simulation cannot silently monitor nothing.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..spec import ir
from .messages import Message, ShutdownNotice, StateOfHealth


class TelemetryDB:
    """The channels it fills from the link are the spec's (monitors.yaml ``meaning:``):
    ``since_remote`` (seconds since the last message), ``remote_shutdown`` (the last message
    was the remote's shutdown notice), ``remote_planning`` / ``remote_execution`` (the remote's
    shared statuses). A spec without one of them simply has no such channel to fill."""

    def __init__(self, spec: ir.Spec, t0: float = 0.0):
        self.spec = spec
        channel = spec.facts.channel
        self.since_remote = channel.get("since_remote", "")
        self.shutdown = channel.get("remote_shutdown", "")
        self.remote_planning = channel.get("remote_planning", "")
        self.remote_execution = channel.get("remote_execution", "")
        self.nominal = {c.id: c.nominal for c in spec.channels}
        self.values: dict[str, Any] = dict(self.nominal)
        self.last_remote_time = t0
        self.last_remote_seq = -1

    def write(self, values: Mapping[str, Any]) -> None:
        unknown = [k for k in values if k not in self.values]
        if unknown:
            raise KeyError(f"unknown telemetry channel(s) {', '.join(sorted(unknown))}; "
                           f"the spec declares {', '.join(sorted(self.values))}")
        self.values.update(values)

    def receive(self, message: Message, t: float) -> None:
        """Note a message from the remote: it proves the link, and SOH fills remote statuses."""
        self.last_remote_time = t
        if message.seq <= self.last_remote_seq:
            return  # delayed behind a newer message: it proves the link, but its content is old
        self.last_remote_seq = message.seq
        if isinstance(message, ShutdownNotice):
            self._set(self.shutdown, True)
            return
        self._set(self.shutdown, False)
        if isinstance(message, StateOfHealth):
            self._set(self.remote_planning, message.maneuver_planning_ok)
            self._set(self.remote_execution, message.maneuver_execution_ok)

    def _set(self, channel: str, value: Any) -> None:
        if channel in self.values:
            self.values[channel] = value

    def snapshot(self, t: float) -> dict[str, Any]:
        """The values FD reads at time ``t`` (derived channels brought up to date)."""
        if self.since_remote in self.values:
            self.values[self.since_remote] = max(0.0, t - self.last_remote_time)
        return self.values
