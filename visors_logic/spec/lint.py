"""Checks ``visors-logic check`` adds to loading: what a valid spec may still get wrong.

:func:`load_spec` refuses a spec no backend can handle. These checks find what every backend
handles but is probably not meant - each a located warning, an error under ``check --strict``:

* **L2 rows that overlap**: an input both rows match. The runtime, the generated code and the
  proofs take the first matching row, so the later row silently never applies there (a
  ``priority`` orders fault responses in the off-nominal regime; it does not choose between
  rows). Reported at the later row with both rows' file:line and an input they share.
* **unreachable states**: a mode, regime or bus state no transition path reaches from the
  initial (or boot) state.
* **monitor conditions that can never fire**: a condition no telemetry satisfies (``x > 5 and
  x < 3``), or an AND-monitor whose conditions exclude each other; its status is never
  diagnosed.

* **implicit meanings**: a mode or trigger whose meaning comes only from its id
  (:mod:`.vocabulary`, DECISION (implicit meanings)).

And one error class that is not about the YAML but about the backends: meanings the code
relies on (:data:`.facts.REQUIRED`), reported by :func:`backend_errors`.
"""
from __future__ import annotations

from collections import deque
from collections.abc import Iterable

from . import ir
from .errors import Diagnostic, Location
from .expr import BOOL as E_BOOL
from .expr import FLOAT as E_FLOAT


def warnings(spec: ir.Spec) -> list[Diagnostic]:
    """Every warning for a loaded spec, in file order."""
    out: list[Diagnostic] = []
    out += l2_overlaps(spec)
    out += unreachable(spec)
    out += dead_conditions(spec)
    out += implicit_meanings(spec)
    return sorted(out, key=lambda d: d.location)


def _warn(loc: Location, message: str, hint: str) -> Diagnostic:
    return Diagnostic(loc, message, hint, "warning")


# ---------------------------------------------------------------- L2 overlaps


def _meet(a: str, b: str) -> str | None:
    """The inputs both patterns match, as a pattern, or None when they are exclusive."""
    out = []
    for x, y in zip(a, b):
        if x == "-":
            out.append(y)
        elif y == "-" or x == y:
            out.append(x)
        else:
            return None
    return "".join(out)


def l2_overlaps(spec: ir.Spec) -> list[Diagnostic]:
    rows = spec.fault_response.l2.rows
    out = []
    for j, later in enumerate(rows):
        for first in rows[:j]:
            shared = _meet(first.pattern, later.pattern)
            if shared is None:
                continue
            same = (first.if_active, first.if_passive, first.mode) == \
                (later.if_active, later.if_passive, later.mode)
            what = ("gives the same responses there (redundant)" if same else
                    f"never applies there: the first matching row wins (priorities {first.priority} "
                    f"and {later.priority} order fault responses, they do not choose a row)")
            out.append(_warn(later.loc,
                             f"L2 rows {first.index} ({first.pattern!r}, {first.loc}) and {later.index} "
                             f"({later.pattern!r}, {later.loc}) overlap on {shared!r}; row "
                             f"{later.index} {what}",
                             "make the patterns exclusive: put a 0 or 1 where one row has '-' "
                             "(prove's l2.deterministic checks the same)"))
    return out


# ---------------------------------------------------------------- reachability


def _reach(starts: Iterable[str], edges: Iterable[tuple[str, str]]) -> set[str]:
    succ: dict[str, set[str]] = {}
    for a, b in edges:
        succ.setdefault(a, set()).add(b)
    seen = set(starts)
    todo = deque(seen)
    while todo:
        for nxt in succ.get(todo.popleft(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def unreachable(spec: ir.Spec) -> list[Diagnostic]:
    out = []
    modes = _reach({spec.mode_initial, spec.boot_default_mode},
                   ((t.source, t.target) for t in spec.mode_transitions))
    for m in spec.modes:
        if m.id not in modes:
            out.append(_warn(m.loc, f"mode {m.id!r} is unreachable: no transition path leads to it "
                             f"from {spec.mode_initial!r}",
                             "add a transition into it (or 'command_any_to_any: true'), or remove it"))
    regimes = _reach({spec.regime_initial, spec.role_switch.regime_on_boot},
                     ((t.source, t.target) for t in spec.regime_transitions))
    for r in spec.regimes:
        if r.id not in regimes:
            out.append(_warn(r.loc, f"regime {r.id!r} is unreachable: no transition path leads to it "
                             f"from {spec.regime_initial!r}",
                             "add a regime transition into it, or remove it"))
    bus = _reach({spec.bus.initial}, ((t.source, t.target) for t in spec.bus.transitions))
    for s in spec.bus.states:
        if s.id not in bus:
            out.append(_warn(s.loc, f"bus state {s.id!r} is unreachable from {spec.bus.initial!r}",
                             "add a bus transition into it, or remove it"))
    return out


# ---------------------------------------------------------------- FD conditions


def dead_conditions(spec: ir.Spec) -> list[Diagnostic]:
    """Conditions (and AND-combinations) no telemetry satisfies, decided by Z3 with the same
    expression semantics the proofs use."""
    import z3

    from ..semantics.exprs import interpret, z3_vars
    from ..semantics.ops import Z3Ops

    ops = Z3Ops()
    symbols = {c.id: c.type for c in spec.channels}
    from . import expr as E
    symbols.update({s.id: E.BOOL for s in spec.statuses})
    env = z3_vars(symbols, ops, "t_")
    out = []
    for m in spec.monitors:
        terms = []
        for c in m.conditions:
            term = interpret(c.expr, ops, env, symbols)
            terms.append(term)
            solver = z3.Solver()
            solver.add(term)
            if solver.check() == z3.unsat:
                out.append(_warn(c.loc, f"monitor condition {c.text!r} of status {m.status!r} can "
                                 "never be true: no telemetry satisfies it",
                                 "fix the comparison or the threshold (prove's fd.conditions_can_fire "
                                 "checks the same)"))
        if m.combine == "and" and len(terms) > 1:
            solver = z3.Solver()
            solver.add(*terms)
            if solver.check() == z3.unsat:
                out.append(_warn(m.loc, f"the conditions of status {m.status!r} (combine: and) "
                                 "exclude each other, so it is never diagnosed",
                                 "use 'combine: or', or make the conditions compatible"))
    return out


# ---------------------------------------------------------------- meanings the backends rely on

#: The runtime tabulates the L2 decision for every input combination (2**n per role) when it is
#: built, and the proofs and the fuzzer use that runtime: 16 inputs are 65,536 rows ([FM]
#: Figure 13 has 7); more would take minutes and gigabytes before the first step.
MAX_L2_INPUTS = 16

#: Where each kind of meaning is declared, for the fixes.
_WHERE = {"mode": "modes.yaml modes", "trigger": "modes.yaml triggers (an on-board trigger)",
          "status": "monitors.yaml statuses", "channel": "monitors.yaml channels",
          "subsystem": "monitors.yaml subsystems", "variable": "modes.yaml variables"}
_WHY = {
    "mode": "the proofs' properties, the fault responses and the simulation's GNC refer to it",
    "trigger": "the fault response fires it to execute that mode response",
    "status": "the assert handler reads it: false means the FSW app is stopping",
}
#: The type (and for statuses the polarity) a meaning needs.
_CHANNEL_TYPES = {"since_remote": E_FLOAT, "remote_shutdown": E_BOOL, "remote_planning": E_BOOL,
                  "remote_execution": E_BOOL, "formation_cost": E_FLOAT}


def backend_errors(spec: ir.Spec) -> list[Diagnostic]:
    """Meanings the runtime, the proofs and the simulation need (:data:`.facts.REQUIRED`),
    checked at load so a spec without them is refused (exit 2, located, with the fix) instead
    of crashing a later command; and the meanings' ids must fit what they are used as."""
    from .facts import REQUIRED

    facts = spec.facts
    out = []
    modes_loc = spec.modes[0].loc if spec.modes else Location(spec.source)
    triggers_loc = spec.triggers[0].loc if spec.triggers else modes_loc
    statuses_loc = spec.statuses[0].loc if spec.statuses else Location(spec.source)
    have = {"mode": facts.mode, "trigger": facts.mode_response_trigger, "status": facts.status}
    where = {"mode": modes_loc, "trigger": triggers_loc, "status": statuses_loc}
    for kind, words in REQUIRED.items():
        for word in words:
            if word in have[kind]:
                continue
            if kind == "mode":
                fix = (f"add 'meaning: {word}' to the mode that is {word.capitalize()} in {_WHERE[kind]}"
                       f" (or declare a mode with 'id: {word}')")
            elif kind == "trigger":
                fix = (f"declare an on-board trigger with 'meaning: {word}' in {_WHERE[kind]}, e.g. "
                       f"{{id: fr_{word}, source: autonomous, meaning: {word}}}")
            else:
                fix = f"add 'meaning: {word}' to the FSW App Running (Local) status in {_WHERE[kind]}"
            out.append(Diagnostic(where[kind], f"no {kind} has meaning {word!r}: {_WHY[kind]}", fix))
    for word in ("app", "planning", "execution"):
        ident = facts.status.get(word)
        if ident is not None and spec.status[ident].polarity != "working":
            st = spec.status[ident]
            out.append(Diagnostic(st.loc, f"status {ident!r} has meaning {word!r} but polarity "
                                  f"{st.polarity!r}: the runtime reads true as working",
                                  f"give it 'polarity: working', or move 'meaning: {word}' to a "
                                  "working status"))
    for word, want in _CHANNEL_TYPES.items():
        ident = facts.channel.get(word)
        if ident is not None and spec.channel[ident].type != want:
            ch = spec.channel[ident]
            out.append(Diagnostic(ch.loc, f"channel {ident!r} has meaning {word!r}, which the "
                                  f"telemetry database writes as a {want}, but it is a {ch.type}",
                                  f"declare it 'type: {want}'"))
    l2 = spec.fault_response.l2
    if len(l2.inputs) > MAX_L2_INPUTS:
        out.append(Diagnostic(l2.loc, f"the L2 table has {len(l2.inputs)} inputs; the runtime "
                              f"tabulates all 2^{len(l2.inputs)} input combinations and holds at "
                              f"most {MAX_L2_INPUTS} inputs",
                              f"use at most {MAX_L2_INPUTS} inputs ([FM] Figure 13 has 7)"))
    return out


def implicit_meanings(spec: ir.Spec) -> list[Diagnostic]:
    """Ids that have a meaning only because the id is the meaning word (vocabulary.py,
    DECISION (implicit meanings)): valid, but a rename would silently lose the meaning."""
    out = []
    for i in spec.facts.implicit:
        if i.kind == "mirror":
            out.append(_warn(i.loc, f"status {i.id!r} is paired with {i.meaning!r} (the remote's "
                             "view) only because of their ids", f"write 'mirror: {i.meaning}' on it "
                             f"({_WHERE['status']}), so renaming them keeps the pair"))
        else:
            out.append(_warn(i.loc, f"{i.kind} {i.id!r} has meaning {i.meaning!r} only because of "
                             f"its id", f"write 'meaning: {i.meaning}' on it ({_WHERE[i.kind]}), so "
                             "renaming it keeps the meaning"))
    return out
