"""Input spaces on which the generated code is checked against the runtime."""
from __future__ import annotations

import dataclasses
import itertools
import random
from collections.abc import Iterator

from visors_logic.codegen.model import Model
from visors_logic.spec import expr as E

EPISODE_PRIORITIES = (-1, 0, 20, 40, 50, 60, 70, 80, 100, 101)


def healthy(model: Model) -> dict[str, bool]:
    return {s.id: s.polarity == "working" for s in model.spec.statuses}


def l1_statuses(model: Model) -> tuple[str, ...]:
    out: list[str] = []
    for r in model.fr.l1.rules:
        if r.status not in out:
            out.append(r.status)
    return tuple(out)


def statuses_for(model: Model, l2_index: int, l1_bits=(), collision: bool = False) -> dict[str, bool]:
    st = healthy(model)
    inputs = model.fr.l2.inputs
    n = len(inputs)
    for i, name in enumerate(inputs):
        st[name] = bool(l2_index >> (n - 1 - i) & 1)
    for name, bit in zip(l1_statuses(model), l1_bits):
        st[name] = bit
    st[model.fr.l3.status] = collision
    return st


def fr_exhaustive_l2(model: Model) -> Iterator[tuple]:
    """Every L2 input x role x regime x collision risk x episode priority (no subsystem error)."""
    nsub = len(model.subsystems)
    for index in range(1 << len(model.fr.l2.inputs)):
        for collision in (False, True):
            st = statuses_for(model, index, collision=collision)
            for role in model.roles:
                for regime in model.regimes:
                    for ep in EPISODE_PRIORITIES:
                        yield st, role, regime, (True,) * nsub, (0,) * nsub, ep


def fr_exhaustive_l1(model: Model) -> Iterator[tuple]:
    """Every subsystem-error combination x power state x power-cycle count (at the limit edges)."""
    limit = model.fr.l1.power_cycle_limit
    nsub = len(model.subsystems)
    full = (1 << len(model.fr.l2.inputs)) - 1
    counts = sorted({0, max(limit - 1, 0), limit})
    for bits in itertools.product((False, True), repeat=len(l1_statuses(model))):
        for l2_index in (full, full - 1, 0):
            st = statuses_for(model, l2_index, bits)
            for on in itertools.product((True, False), repeat=nsub):
                for cycles in itertools.product(counts, repeat=nsub):
                    for role in model.roles:
                        yield st, role, "autonomous_offnominal" if l2_index == 0 else model.fr_regimes[0], \
                            on, cycles, 50


def fr_random(model: Model, n: int, seed: int = 7) -> Iterator[tuple]:
    rng = random.Random(seed)
    limit = model.fr.l1.power_cycle_limit
    nsub = len(model.subsystems)
    for _ in range(n):
        st = {s: rng.random() < 0.5 for s in model.statuses}
        yield (st, rng.choice(model.roles), rng.choice(model.regimes),
               tuple(rng.random() < 0.8 for _ in range(nsub)),
               tuple(rng.randint(0, limit + 1) for _ in range(nsub)), rng.randint(-1, 110))


def _domain(t: E.Type) -> tuple:
    if t.kind == "bool":
        return (False, True)
    if t.kind == "enum":
        return t.values
    return (-1, 0, 1, 2)


def valuations(model: Model, exprs) -> Iterator[tuple[tuple, dict]]:
    """Every value of the mode variables x every value of the statuses the expressions read."""
    read = set()
    for e in exprs:
        read |= E.names(e)
    status_names = sorted(n for n in read if n in model.statuses and n not in model.variables)
    var_domains = [_domain(v.type) for v in model.spec.variables]
    for variables in itertools.product(*var_domains):
        for bits in itertools.product((False, True), repeat=len(status_names)):
            st = healthy(model)
            st.update(zip(status_names, bits))
            yield tuple(variables), st


def mode_cases(model: Model) -> Iterator[tuple]:
    """Every (mode, trigger, origin, regime, role, guard valuation)."""
    guards = [t.guard for t in model.guarded_transitions]
    vals = list(valuations(model, guards))
    for mode in model.modes:
        for trigger in model.triggers:
            for origin in ("ground", "autonomous"):
                for regime in model.regimes:
                    for role in model.roles:
                        for variables, st in vals:
                            yield mode, variables, trigger, origin, role, regime, st


def telemetry_trace(model: Model, steps: int, seed: int) -> list[dict]:
    """Telemetry that sits on, just above, just below and far from every FD threshold, with
    runs long enough for every persistence to elapse."""
    rng = random.Random(seed)
    spec = model.spec
    thresholds: dict[str, list[float]] = {c.id: [] for c in spec.channels}
    for row in model.fd_rows:
        c = row.condition
        if c.channel in thresholds and row.tabular and not isinstance(c.value, bool):
            thresholds[c.channel].append(float(c.value))
    values = {c.id: c.nominal for c in spec.channels}
    hold = {c.id: 0 for c in spec.channels}
    out = []
    for _ in range(steps):
        for c in spec.channels:
            if hold[c.id] > 0:
                hold[c.id] -= 1
                continue
            hold[c.id] = rng.choice((0, 1, 3, 8, 30, 70, 130, 320))
            if c.type.kind == "bool":
                values[c.id] = (not c.nominal) if rng.random() < 0.4 else c.nominal
            else:
                ts = thresholds[c.id]
                if ts and rng.random() < 0.7:
                    t = rng.choice(ts)
                    values[c.id] = rng.choice((t, t + 0.5, t - 0.5, t * 3 + 1, -t))
                else:
                    values[c.id] = c.nominal
        out.append(dict(values))
    return out


def edited_spec(spec):
    """The VISORS spec with its FR tables edited as the ground might: another level order, the
    strict gate, a changed row 1, a row without any 0 ("11-----" answers everything after row 3)
    and no all-working row."""
    fr = spec.fault_response
    rows = list(fr.l2.rows)
    rows[0] = dataclasses.replace(rows[0], if_active="no_switch", priority=90)
    rows[3] = dataclasses.replace(rows[3], pattern="11-----", mode="switch_to_safe")
    rows = rows[:-1]
    return dataclasses.replace(spec, fault_response=dataclasses.replace(
        fr, order=("L2", "L3", "L1"), offnominal_gate="higher", l2=dataclasses.replace(fr.l2, rows=tuple(rows))))
