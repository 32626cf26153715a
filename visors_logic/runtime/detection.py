"""Fault detection (FD): telemetry -> statuses at a fixed rate, reporting only changes.

[FM] Fault Detection Implementation and Table 3. Each condition compares telemetry; when it has
held on every sample for at least its persistence duration it counts as true ("if it evaluates
to true for longer than the persistence duration, the corresponding status will be diagnosed").
With samples every ``period`` seconds, a condition true on the samples at t0, t0+period, ...,
t0+k*period counts from the sample where k*period >= persistence; persistence 0 counts at once.
The conditions of one status combine by OR or AND; a status read by another monitor (Table 3:
"ISL HW Error from Subsys FD") is diagnosed first, in the same cycle. FD hands a diagnosis to FR
only if it differs from the previous one it handed over.
"""
from __future__ import annotations

import operator
from collections.abc import Callable, Mapping
from typing import Any

from ..spec import expr as E
from ..spec import ir

_EPS = 1e-9
_OPS: dict[str, Callable[[Any, Any], Any]] = {"==": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le,
        ">": operator.gt, ">=": operator.ge}


def _compile(c: ir.Condition) -> Callable[[Mapping[str, Any]], Any]:
    """A Table 3 row (channel, comparison, value) becomes one comparison; other conditions go
    through the general expression compiler. Both mean the same as ``c.expr``."""
    if c.channel:
        op, channel, value = _OPS[c.compare], c.channel, c.value
        return lambda env: op(env[channel], value)
    return E.compile_python(c.expr)


def _straight_line(monitors: list, spec: ir.Spec) -> Callable:
    """The FD cycle for these monitors as one generated Python function (the loop of
    :meth:`FaultDetector.evaluate_loop`, unrolled: a Table 3 row becomes one comparison).

    The source holds only this module's own tokens, indices and counts: channel and status ids,
    thresholds and expression conditions are bound as values (``c3``, ``v3``, ``f3``), so no spec
    text is ever compiled. tests/test_detection.py checks it against the loop on random traces."""
    names: dict[str, Any] = {}
    out = ["def evaluate(telemetry, runs):", "    env = dict(telemetry)", "    st = {}"]
    k = 0
    for i, ((status, working, all_of, conds), monitor) in enumerate(zip(monitors, spec.monitors)):
        out += [f"    q = runs[{i}]", "    h = 0"]
        for j, ((fn, needed), cond) in enumerate(zip(conds, monitor.conditions)):
            if cond.channel and cond.compare in _OPS:
                names[f"c{k}"], names[f"v{k}"] = cond.channel, cond.value
                test = f"env[c{k}] {cond.compare} v{k}"
            else:
                names[f"f{k}"] = fn
                test = f"f{k}(env)"
            out += [f"    if {test}:", f"        n = q[{j}] = q[{j}] + 1", f"        if n >= {int(needed)}:",
                    "            h += 1", "    else:", f"        q[{j}] = 0"]
            k += 1
        fault = f"h == {len(conds)}" if all_of else "h > 0"
        names[f"s{i}"] = status
        out.append(f"    st[s{i}] = env[s{i}] = {'not ' if working else ''}({fault})")
    out.append("    return st")
    scope: dict[str, Any] = dict(names)
    exec(compile("\n".join(out), f"<fd of {spec.name}>", "exec"), scope)  # our own source (see the docstring)
    return scope["evaluate"]


class FaultDetector:
    """The FD of one member; stateful (persistence counters and the last reported diagnosis)."""

    def __init__(self, spec: ir.Spec):
        self.spec = spec
        self._compiled = [(m, tuple(_compile(c) for c in m.conditions)) for m in spec.monitors]
        self.period = spec.fd_period_s  # builds the monitors (persistence in samples at this rate)
        self.healthy = {s.id: s.polarity == "working" for s in spec.statuses}
        self.reset()

    @property
    def period(self) -> float:
        """Seconds between FD cycles (the spec's rate; a harness may run FD at another)."""
        return self._period

    @period.setter
    def period(self, seconds: float) -> None:
        self._period = seconds
        self._monitors = []
        for m, fns in self._compiled:
            status = self.spec.status[m.status]
            conds = tuple((fn, self._samples(c.persistence_s)) for fn, c in zip(fns, m.conditions))
            self._monitors.append((m.status, status.polarity == "working", m.combine == "and", conds))
        self._cycle = _straight_line(self._monitors, self.spec)

    def _samples(self, persistence: float) -> int:
        """How many consecutive true samples a condition needs: the fewest k >= 1 with
        (k - 1) * period >= persistence (to within _EPS)."""
        k = 1
        while (k - 1) * self.period + _EPS < persistence:
            k += 1
        return k

    def timer_running(self) -> bool:
        """Whether some condition is true but not yet held for its persistence (its next samples
        can change the diagnosis even if the telemetry does not)."""
        return any(0 < r < needed for (_s, _w, _a, conds), runs in zip(self._monitors, self._runs)
                   for (_fn, needed), r in zip(conds, runs))

    def reset(self) -> None:
        """Forget persistence history (app restart)."""
        self._runs = [[0] * len(conds) for (_, _, _, conds) in self._monitors]
        self.last_reported = dict(self.healthy)

    def evaluate(self, telemetry: Mapping[str, Any]) -> dict[str, bool]:
        """One FD cycle: the full diagnosis (status -> value by its polarity)."""
        return self._cycle(telemetry, self._runs)

    def evaluate_loop(self, telemetry: Mapping[str, Any]) -> dict[str, bool]:
        """The same cycle as a loop over the monitors: the definition the generated
        straight-line function (:func:`_straight_line`) is checked against."""
        env = dict(telemetry)
        statuses: dict[str, bool] = {}
        for (status, working, all_of, conds), runs in zip(self._monitors, self._runs):
            held = 0  # conditions that have held for their persistence
            for i, (fn, needed) in enumerate(conds):
                if fn(env):
                    n = runs[i] = runs[i] + 1
                    if n >= needed:
                        held += 1
                else:
                    runs[i] = 0
            fault = held == len(conds) if all_of else held > 0
            value = (not fault) if working else fault
            statuses[status] = value
            env[status] = value
        return statuses

    def step(self, telemetry: Mapping[str, Any]) -> tuple[dict[str, bool], bool]:
        """Run one cycle; returns (diagnosis, whether it is to be passed to FR)."""
        statuses = self.evaluate(telemetry)
        changed = statuses != self.last_reported
        if changed:
            self.last_reported = statuses
        return statuses, changed
