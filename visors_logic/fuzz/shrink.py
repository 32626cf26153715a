"""Input programs: what the fuzzer fed the agents, tick by tick; replay and minimisation.

A :class:`Program` is the list of inputs per tick (ground commands, GNC and bus events, bus
warnings, telemetry writes, link behaviour changes). It is what a scenario's ``replay`` holds,
and what :func:`minimize` shrinks after hypothesis has: hypothesis shrinks the *choices* of the
state machine, which can leave steps it cannot delete without changing how the following
choices are read; :func:`minimize` deletes inputs and shortens quiet stretches directly, keeping
a candidate only if it is still allowed by the environment assumptions in force and still
violates the same property.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..runtime.state import GroundCommand
from . import assumptions as A
from .harness import DEFAULT_OTHER_BOUND, RuntimeCrash, World, ground_name, parse_ground
from .properties import NO_CRASH, Violation

Item = tuple  # (kind, member, value): kind in ground|event|bus_event|warning|telemetry|link
# A link item is about the direction towards ``member``: its value is the behaviour (two
# members) or (sender, behaviour) (more than two).


@dataclass
class Program:
    ticks: list[list[Item]] = field(default_factory=list)

    @staticmethod
    def from_world(world: World) -> Program:
        ticks: list[list[Item]] = []
        behaviour: dict[Any, str] = {x: "deliver" for x in world.ids}
        for _, _, inputs in world.steps:
            items: list[Item] = []
            for x, p, _writes, link_in, *_ in inputs:
                if isinstance(link_in, dict):  # more than two members: per sender
                    for sender, b in link_in.items():
                        if b != behaviour.get((sender, x), "deliver"):
                            items.append(("link", x, (sender, b)))
                            behaviour[(sender, x)] = b
                elif link_in != behaviour[x]:
                    items.append(("link", x, link_in))
                    behaviour[x] = link_in
                if p.ground is not None:
                    items.append(("ground", x, p.ground))
                if p.event:
                    items.append(("event", x, p.event))
                if p.bus_event:
                    items.append(("bus_event", x, p.bus_event))
                if p.bus_warning:
                    items.append(("warning", x, True))
                for ch, v in p.telemetry.items():
                    items.append(("telemetry", x, (ch, v)))
            ticks.append(items)
        return Program(ticks)

    # -- the scenario form (``replay`` entries, 1 step = one FD period)
    def to_entries(self, period: float) -> list[dict]:
        out: list[dict] = []
        for step, items in enumerate(self.ticks):
            by_member: dict[str, dict] = {}
            for kind, x, value in items:
                e = by_member.setdefault(x, {"t": float(step * period), "id": x})
                if kind == "ground":
                    e["ground"] = ground_name(value)
                    if value.kind == "role":
                        e["ground_epoch"] = value.epoch
                elif kind in ("event", "bus_event"):
                    e[kind] = value
                elif kind == "warning":
                    e["bus_warning"] = True
                elif kind == "telemetry":
                    e.setdefault("telemetry", {})[value[0]] = value[1]
                elif kind == "link":
                    if isinstance(value, tuple):  # more than two members: {sender: behaviour}
                        e.setdefault("link_in", {})[value[0]] = value[1]
                    else:
                        e["link_in"] = value
            out.extend(by_member.values())
        return out

    @staticmethod
    def from_entries(entries: list[dict], period: float, length: int = 0) -> Program:
        ticks: list[list[Item]] = [[] for _ in range(length)]
        for e in entries:
            step = int(round(float(e["t"]) / period))
            while len(ticks) <= step:
                ticks.append([])
            x = e["id"]
            link_in = e.get("link_in")
            if isinstance(link_in, dict):
                ticks[step].extend(("link", x, (str(sender), b)) for sender, b in link_in.items())
            elif link_in:
                ticks[step].append(("link", x, link_in))
            if e.get("ground"):
                ticks[step].append(("ground", x, parse_ground(e["ground"], int(e.get("ground_epoch", 0)))))
            if e.get("event"):
                ticks[step].append(("event", x, e["event"]))
            if e.get("bus_event"):
                ticks[step].append(("bus_event", x, e["bus_event"]))
            if e.get("bus_warning"):
                ticks[step].append(("warning", x, True))
            for ch, v in (e.get("telemetry") or {}).items():
                ticks[step].append(("telemetry", x, (ch, v)))
        return Program(ticks)

    def items(self) -> list[tuple[int, Item]]:
        return [(i, it) for i, items in enumerate(self.ticks) for it in items]


def run(program: Program, make_world: Callable[[], World], in_force: tuple[str, ...] | None = None,
        stop: bool = True, start: tuple[int, World] | None = None,
        checkpoints: list | None = None, every: int = 25) -> tuple[World, Violation | None, bool]:
    """Replay ``program``; returns (world, first violation or None, whether every ground command
    was allowed by ``in_force``). ``in_force=None`` skips the assumption check. ``start`` =
    (tick index, world before that tick) resumes from a checkpoint (the world is cloned);
    ``checkpoints``, if given, collects (tick index, world clone) every ``every`` ticks."""
    if start is not None:
        first, world = start[0], start[1].clone()
    else:
        first, world = 0, make_world()
    for i in range(first, len(program.ticks)):
        if checkpoints is not None and i % every == 0:
            checkpoints.append((i, world.clone()))
        items = program.ticks[i]
        ground = {x: v for kind, x, v in items if kind == "ground"}
        if in_force is not None and not A.allowed(world, ground, in_force):
            return world, None, False
        for kind, x, v in items:
            if kind == "ground":
                world.queue_ground(x, v)
            elif kind == "event":
                world.queue_event(x, v)
            elif kind == "bus_event":
                world.queue_bus(x, v)
            elif kind == "warning":
                world.queue_bus(x, warning=True)
            elif kind == "telemetry":
                world.queue_telemetry(x, v[0], v[1])
            elif kind == "link":
                if isinstance(v, tuple):
                    world.set_link((v[0], x), v[1])
                elif world.n == 2:
                    world.set_link(world.other(x), v)
                else:  # one behaviour for every direction towards x
                    for sender in world.remotes[x]:
                        world.set_link((sender, x), v)
        try:
            found = world.tick()
        except RuntimeCrash as exc:
            return world, Violation(NO_CRASH, exc.step, exc.member, str(exc)), True
        if found and stop:
            return world, found[0], True
    return world, None, True


def minimize(program: Program, target: str, make_world: Callable[[], World],
             in_force: tuple[str, ...], budget_s: float = 10.0) -> Program:
    """A smaller program that still violates ``target`` (best effort within ``budget_s``)."""
    deadline = time.perf_counter() + budget_s
    cache: dict[Any, int | None] = {}
    base: dict[str, Any] = {"program": None, "checkpoints": []}

    def rebase(p: Program) -> None:
        """Checkpoints along ``p``, so candidates that differ late replay only their tail."""
        base["program"], base["checkpoints"] = p, []
        run(p, make_world, in_force, checkpoints=base["checkpoints"])

    def fails(candidate: Program) -> int | None:
        key = tuple(tuple(t) for t in candidate.ticks)
        if key in cache:
            return cache[key]
        start = None
        ref = base["program"]
        if ref is not None:
            same = next((i for i, (a, b) in enumerate(zip(candidate.ticks, ref.ticks)) if a != b),
                        min(len(candidate.ticks), len(ref.ticks)))
            start = next(((i, w) for i, w in reversed(base["checkpoints"]) if i <= same), None)
        world, violation, valid = run(candidate, make_world, in_force, start=start)
        if valid and violation is not None and violation.property == target:
            # the failing tick: a crash aborts its tick before the clock moves on
            result = violation.step if violation.property == NO_CRASH else world.step - 1
        else:
            result = None
        cache[key] = result
        return result

    def truncate(p: Program, failing: int) -> Program:
        return Program([list(t) for t in p.ticks[:failing + 1]])

    failing = fails(program)
    if failing is None:
        return program
    best = truncate(program, failing)
    rebase(best)
    changed = True
    while changed and time.perf_counter() < deadline:
        changed = False
        # 1. shorten runs of empty ticks (binary search on each run's length; first, as it makes
        # every later replay cheaper)
        i = 0
        while i < len(best.ticks) and time.perf_counter() < deadline:
            if best.ticks[i]:
                i += 1
                continue
            j = i
            while j < len(best.ticks) and not best.ticks[j]:
                j += 1
            length = j - i
            lo, hi = 0, length  # hi: a run length known to fail
            while lo < hi and time.perf_counter() < deadline:
                mid = (lo + hi) // 2
                cand = Program(best.ticks[:i] + [[] for _ in range(mid)] + best.ticks[j:])
                f = fails(cand)
                if f is not None:
                    hi = mid
                else:
                    lo = mid + 1
            if hi < length:
                cand = Program(best.ticks[:i] + [[] for _ in range(hi)] + best.ticks[j:])
                f = fails(cand)
                if f is not None:
                    best = truncate(cand, f)
                    rebase(best)
                    changed = True
            i = i + min(hi, length) + 1
        # 2. delete inputs, in chunks from large to single (ddmin-like)
        items = best.items()
        n = max(1, len(items) // 2)
        while n >= 1 and time.perf_counter() < deadline:
            i = 0
            while i < len(items) and time.perf_counter() < deadline:
                drop = set(range(i, min(i + n, len(items))))
                keep = [it for j, it in enumerate(items) if j not in drop]
                cand = _program(len(best.ticks), keep)
                f = fails(cand)
                if f is not None:
                    best = truncate(cand, f)
                    rebase(best)
                    items = best.items()
                    changed = True
                else:
                    i += n
            n //= 2
    return best


def _program(length: int, items: list[tuple[int, Item]]) -> Program:
    ticks: list[list[Item]] = [[] for _ in range(length)]
    for i, it in items:
        ticks[i].append(it)
    return Program(ticks)


def replay_scenario(spec, scenario: dict, checker_props=None) -> tuple[World, Violation | None]:
    """Re-run a fuzz scenario (``source: fuzz``): returns the world and its first violation.

    ``replay`` entries are inputs at time ``t``; ``telemetry`` writes and ``link_in`` (the
    behaviour of the link towards that member; with more than two members a map from sender
    to behaviour) persist until changed, as in the fuzzer, and the
    FSW-assert channel returns to nominal one tick after it is raised.
    """
    from .properties import Checker, catalogue

    link = scenario.get("link", {})
    props = catalogue(spec) if checker_props is None else checker_props

    def make_world() -> World:
        w = World(spec, role_bound=link.get("role_bound", spec.link.capacity),
                  other_bound=link.get("other_bound", DEFAULT_OTHER_BOUND))
        w.checker = Checker(spec, w.runtime, props)
        return w

    length = max(0, len(scenario.get("expected_trace", [])) - 1)
    program = Program.from_entries(scenario.get("replay", []), spec.fd_period_s, length)
    world, violation, _ = run(program, make_world)
    return world, violation


__all__ = ["Program", "run", "minimize", "replay_scenario", "GroundCommand"]
