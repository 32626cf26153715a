"""Backend-neutral facts every code generator needs, derived once from the IR.

The backends (Python, C99, F Prime, Graphviz, Markdown) must agree with each other and with the
runtime, so the facts they share - the numbering of modes, roles, statuses and triggers, which
regimes run and gate fault responses, the rows of the FD monitor table, the expanded L2 lookup -
are computed here, from the IR only, in one place. Nothing here iterates a set or a dict whose
order could change between runs: every sequence follows the spec's declaration order or is
sorted.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from .. import __version__
from ..errors import BadInput
from ..spec import expr as E
from ..spec import ir
from ..spec import vocabulary as V

GENERATOR = f"visors-logic {__version__}"

# Closed vocabularies of the fault response (spec/vocabulary.py), in the numbering the C and
# F Prime backends use (index = numeric value). The first entry is the "nothing" value.
ROLE_RESPONSES = V.ROLE_RESPONSES
MODE_RESPONSES = V.MODE_RESPONSES
ACTIONS = V.L1_ACTIONS
LEVELS = V.LEVELS
GATES = ("at_least", "higher")
COMBINES = ("or", "and")
COMPARES = ("==", "!=", "<", "<=", ">", ">=")
COMPARE_NAMES = {"==": "EQ", "!=": "NE", "<": "LT", "<=": "LE", ">": "GT", ">=": "GE"}
L2_CELLS = ("0", "1", "-")  # numeric value = index: 0 not working, 1 working, 2 irrelevant
L2_CELL_NAMES = {"0": "NOT_WORKING", "1": "WORKING", "-": "IRRELEVANT"}
ORIGINS = ("ground", "autonomous")
KINDS = ("command", "autonomous")


class CodegenError(BadInput, ValueError):
    """The IR holds something a backend cannot express faithfully; nothing is written.

    ``problems`` lists every such thing, each saying what it is and what to do.
    """

    def __init__(self, backend: str, problems: Sequence[str]):
        self.backend = backend
        self.problems = list(problems)
        super().__init__(self.render())

    def render(self) -> str:
        lines = [f"cannot generate the {self.backend} backend faithfully:"]
        lines += [f"  - {p}" for p in self.problems]
        return "\n".join(lines)


# ---------------------------------------------------------------- literals and names

def upper(ident: str) -> str:
    """A spec id as an upper-case C / FPP constant name."""
    return re.sub(r"[^A-Za-z0-9_]", "_", ident).upper()


def camel(ident: str) -> str:
    """``visors_conops2022`` -> ``VisorsConops2022`` (FPP module names)."""
    return "".join(part[:1].upper() + part[1:] for part in re.split(r"[^A-Za-z0-9]+", ident) if part)


def float_text(value: float) -> str:
    """Shortest round-trip text of a finite float that C, FPP and Python all read as a double."""
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"non-finite number {value!r}")
    text = repr(value)
    if not any(c in text for c in ".en"):
        text += ".0"
    return text


def one_line(text: Any, c_comment: bool = False) -> str:
    """Spec text made safe for a one-line comment (Python ``#``, or C ``/* */`` with ``c_comment``)."""
    text = " ".join(str(text).split())
    return text.replace("*/", "* /").replace("/*", "/ *") if c_comment else text


def py_literal(value: Any) -> str:
    """A deterministic Python literal for IR values (bool, int, float, str, None, tuples)."""
    if value is None or isinstance(value, (bool, str)):
        return repr(value)
    if isinstance(value, int):
        return repr(value)
    if isinstance(value, float):
        return float_text(value)
    if isinstance(value, tuple):
        inner = ", ".join(py_literal(v) for v in value)
        return f"({inner},)" if len(value) == 1 else f"({inner})"
    raise TypeError(f"no literal for {type(value).__name__}")


def canonical(obj: Any) -> Any:
    """A JSON-able form of IR nodes without locations, paths or hash-ordered sets."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {"@": type(obj).__name__}
        for f in dataclasses.fields(obj):
            if f.name in ("loc", "pos", "source"):
                continue
            value = getattr(obj, f.name)
            if f.default is not dataclasses.MISSING and value == f.default and type(value) is type(f.default):
                continue  # an optional field left at its default: the IR growing must not change it
            out[f.name] = canonical(value)
        return out
    if isinstance(obj, (tuple, list)):
        return [canonical(x) for x in obj]
    if isinstance(obj, (set, frozenset)):
        items = [canonical(x) for x in obj]
        return sorted(items, key=lambda x: json.dumps(x, sort_keys=True))
    if isinstance(obj, float):
        return {"float": float_text(obj)}
    if obj is None or isinstance(obj, (bool, int, str)):
        return obj
    raise TypeError(f"cannot canonicalise {type(obj).__name__}")


def fingerprint(spec: ir.Spec) -> str:
    """SHA-256 (first 16 hex digits) of the spec's meaning: same IR, same fingerprint."""
    text = json.dumps(canonical(spec), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


# ---------------------------------------------------------------- FD table rows

@dataclass(frozen=True)
class FdRow:
    """One row of the FD monitor table ([FM] Table 3): one condition of one monitor."""

    monitor: int          # index of the monitor (diagnosis order)
    status: str
    combine: str          # the monitor's combination, repeated on each of its rows as in Table 3
    condition: ir.Condition

    @property
    def tabular(self) -> bool:
        """Whether the condition is a (channel, comparison, threshold) row the arrays can hold."""
        c = self.condition
        return bool(c.channel) and c.compare in COMPARES and c.value is not None

    @property
    def threshold(self) -> float:
        v = self.condition.value
        return 1.0 if v is True else 0.0 if v is False else float(v)  # type: ignore[arg-type]


# ---------------------------------------------------------------- the model

class Model:
    """The IR plus the derived facts the backends share."""

    def __init__(self, spec: ir.Spec):
        self.spec = spec
        self.name = spec.name
        fr = spec.fault_response
        self.fr = fr
        self.modes = spec.mode_ids
        self.roles = spec.role_ids
        self.regimes = spec.regime_ids
        self.bus_states = spec.bus.state_ids
        self.triggers = tuple(t.id for t in spec.triggers)
        self.variables = tuple(v.id for v in spec.variables)
        self.statuses = tuple(s.id for s in spec.statuses)
        self.channels = tuple(c.id for c in spec.channels)
        # FD reads channels and statuses alike ("ISL HW Error from Subsys FD", [FM] Table 3).
        self.signals = self.channels + self.statuses
        self.active_role = spec.maneuvering_role
        self.passive_role = spec.non_maneuvering_role
        self.subsystems = fr.l1.subsystems
        # The spec's derived facts, shared with the runtime and the proofs (spec.facts).
        self.fr_regimes = spec.facts.fr_regimes
        self.nominal_regime = spec.facts.nominal_regime
        self.gated_regimes = spec.facts.offnominal_regimes
        self.regime_triggers = _first_seen(t.trigger for t in spec.regime_transitions)
        self.bus_triggers = _first_seen(t.trigger for t in spec.bus.transitions)
        self.fd_rows = tuple(FdRow(i, m.status, m.combine, c)
                             for i, m in enumerate(spec.monitors) for c in m.conditions)
        self.fingerprint = fingerprint(spec)

    # -- checks shared by the backends that number things / hold the tables as arrays
    def table_feature_problems(self) -> list[str]:
        """Logic of the IR that the parallel-array tables (C, F Prime) cannot hold."""
        fr = self.fr
        out = []
        if fr.l3.active_override is not None:
            out.append(f"the L3 active_override '{fr.l3.active_override_text}' is an expression over the "
                       "member's state; the FR parameter tables hold no expressions. Generate the python, "
                       "markdown and graphviz backends for this spec")
        if fr.auto_switch is not None:
            out.append(f"the auto_switch (role {fr.auto_switch.role!r}, when '{fr.auto_switch.when_text}') is "
                       "step-level logic the generated C/F Prime tables do not implement")
        if fr.holding is not None:
            out.append(f"the holding period (ends at {fr.holding.event!r}) is step-level logic the generated "
                       "C/F Prime tables do not implement")
        return out

    def vocabulary_problems(self) -> list[str]:
        fr = self.fr
        out = self.unknown_features()
        for row in fr.l2.rows:
            for what, value, vocab in (("if_active", row.if_active, ROLE_RESPONSES),
                                       ("if_passive", row.if_passive, ROLE_RESPONSES),
                                       ("mode", row.mode, MODE_RESPONSES)):
                if value not in vocab:
                    out.append(f"L2 row {row.index}: {what} {value!r} is not one of {', '.join(vocab)}")
        for what, value in (("if_active", fr.l3.if_active), ("if_passive", fr.l3.if_passive),
                            ("override_response", fr.l3.override_response)):
            if value not in MODE_RESPONSES:
                out.append(f"L3 {what} {value!r} is not one of {', '.join(MODE_RESPONSES)}")
        for rule in fr.l1.rules:
            if rule.action not in ACTIONS[1:]:
                out.append(f"L1 rule {rule.status}: action {rule.action!r} is not turn_off or power_cycle")
        if fr.offnominal_gate not in GATES:
            out.append(f"offnominal_gate {fr.offnominal_gate!r} is not one of {', '.join(GATES)}")
        return out

    def fd_table_problems(self) -> list[str]:
        """What the FD parallel arrays (channel, combination, comparison, threshold, persistence,
        status) cannot hold: general 'when' expressions, and reads of a status before it is
        diagnosed in the cycle."""
        out = []
        diagnosed: set[str] = set()
        for row in self.fd_rows:
            c = row.condition
            where = f"monitor of {row.status!r}, condition {c.text!r}" + (f" ({c.loc})" if c.loc.line else "")
            if not row.tabular:
                out.append(f"{where} is a general 'when' expression; the FD parallel arrays hold only "
                           "channel / comparison / threshold rows ([FM] Table 3). Rewrite it as "
                           "'channel:', 'compare:', 'value:' (one row per comparison, combined by the "
                           "monitor's 'combine'), or generate only the python/markdown/graphviz backends")
            elif c.channel not in self.signals:
                out.append(f"{where} reads {c.channel!r}, which is neither a channel nor a status")
            elif c.channel in self.statuses and c.channel not in diagnosed:
                out.append(f"{where} reads status {c.channel!r} before it is diagnosed in the same "
                           "cycle; order its monitor first")
            elif isinstance(c.value, str):
                out.append(f"{where} compares with text {c.value!r}; thresholds are numbers or booleans")
            if isinstance(c.value, float) and not math.isfinite(c.value):
                out.append(f"{where}: threshold {c.value!r} is not a finite number")
            diagnosed.add(row.status)
        combines: dict[str, str] = {}
        for row in self.fd_rows:
            if row.combine not in COMBINES:
                out.append(f"monitor of {row.status!r}: combine {row.combine!r} is not or/and")
            combines.setdefault(row.status, row.combine)
        return out

    # -- L2
    @cached_property
    def l2_lookup(self) -> tuple[int, ...]:
        """Row number (1-based, as printed) chosen for each input index, 0 if none matches.

        Index bit i, most significant first, is input i working - the same index as
        ``FaultResponder.l2_index``; the first matching row wins.
        """
        n = len(self.fr.l2.inputs)
        out = []
        for index in range(1 << n):
            bits = tuple(bool(index >> (n - 1 - i) & 1) for i in range(n))
            row = next((r for r in self.fr.l2.rows if r.matches(bits)), None)
            out.append(row.index if row else 0)
        return tuple(out)

    def l2_row(self, number: int) -> ir.L2Row:
        return next(r for r in self.fr.l2.rows if r.index == number)

    @property
    def l2_all_working(self) -> int:
        """The input index with every formation status working: no formation fault, so L2 has
        nothing to respond to, whichever row matches it (as FaultResponder)."""
        return (1 << len(self.fr.l2.inputs)) - 1

    def l2_decision_tree(self) -> L2Node:
        """The L2 table as a decision tree over its inputs in order ([FM] Figure 7 style).

        A node tests input ``depth``; a leaf is the row that the first-match rule picks for
        every input combination under it (``row`` 0: none matches). The all-working input is
        always its own leaf (``all_working``): it gets no response.
        """
        rows = self.fr.l2.rows
        n = len(self.fr.l2.inputs)

        def build(prefix: str) -> L2Node:
            depth = len(prefix)
            candidates = [r for r in rows
                          if all(c == "-" or c == b for c, b in zip(r.pattern, prefix))]
            spine = set(prefix) <= {"1"}  # the all-working input lies under this node
            if depth == n and spine:
                return L2Node(prefix, depth, row=candidates[0].index if candidates else 0, all_working=True)
            if not candidates:
                return L2Node(prefix, depth, row=0)
            first = candidates[0]
            if depth == n or (not spine and all(c == "-" for c in first.pattern[depth:])):
                return L2Node(prefix, depth, row=first.index)
            return L2Node(prefix, depth, children=(build(prefix + "1"), build(prefix + "0")))

        return build("")

    # -- IR features a backend must know about
    def unknown_features(self) -> list[str]:
        """IR fields this code generator does not implement, set to a non-default value.

        The IR grows (the 2022 ConOps variant added an L3 override, an auto-switch and a
        holding period); a backend that ignored a new field would emit wrong logic, so an
        executable backend refuses any field it was not written for."""
        out = []
        for node, known in _known_nodes(self.spec):
            for f in dataclasses.fields(node):
                if f.name in known or f.name == "loc":
                    continue
                default = f.default if f.default is not dataclasses.MISSING else (
                    f.default_factory() if f.default_factory is not dataclasses.MISSING else dataclasses.MISSING)
                if default is dataclasses.MISSING or getattr(node, f.name) != default:
                    out.append(f"{type(node).__name__}.{f.name} is set, and this code generator does not "
                               "implement it")
        return sorted(set(out))

    # -- mode machine
    @cached_property
    def guarded_transitions(self) -> tuple[ir.ModeTransition, ...]:
        return tuple(t for t in self.spec.mode_transitions if t.guard is not None)

    def guard_symbols(self) -> dict[str, E.Type]:
        """Types of the names a guard may read (the loader's guard symbol table)."""
        spec = self.spec
        symbols: dict[str, E.Type] = {v.id: v.type for v in spec.variables}
        symbols.update(role=E.enum(*self.roles), regime=E.enum(*self.regimes), mode=E.enum(*self.modes))
        for s in spec.statuses:
            symbols.setdefault(s.id, E.BOOL)
        return symbols

    def fd_symbols(self) -> dict[str, E.Type]:
        symbols: dict[str, E.Type] = {c.id: c.type for c in self.spec.channels}
        symbols.update({s: E.BOOL for s in self.statuses})
        return symbols

    def regime_edge(self, source: str, trigger: str) -> ir.RegimeTransition | None:
        """As the runtime's dict: the LAST regime transition declared for (source, trigger)."""
        found = None
        for t in self.spec.regime_transitions:
            if t.source == source and t.trigger == trigger:
                found = t
        return found

    def bus_edge(self, source: str, trigger: str) -> ir.BusTransition | None:
        found = None
        for t in self.spec.bus.transitions:
            if t.source == source and t.trigger == trigger:
                found = t
        return found

    def header_lines(self) -> list[str]:
        """The provenance every generated file starts with (no time stamps, no paths)."""
        return [f"GENERATED by {GENERATOR} from spec {self.name!r} (fingerprint {self.fingerprint}).",
                "Do not edit: change the spec's YAML files and run `visors-logic generate`."]


@dataclass(frozen=True)
class L2Node:
    prefix: str
    depth: int
    row: int = -1  # leaf: row number, 0 = no row matches; -1: an inner node
    children: tuple[L2Node, ...] = ()  # (input working, input not working)
    all_working: bool = False  # the leaf of the all-working input (no response)

    @property
    def leaf(self) -> bool:
        return self.row >= 0


# Fields of the IR nodes the backends implement (Model.unknown_features refuses others).
_KNOWN = {
    "Spec": {"name", "title", "source", "spacecraft", "fd_period_s", "bus", "roles", "role_switch", "regimes",
             "regime_initial", "regime_transitions", "modes", "mode_initial", "boot_default_mode", "variables",
             "triggers", "mode_transitions", "channels", "statuses", "monitors", "fault_response", "fmeca",
             "assumptions", "link", "subsystems",  # subsystems: read through spec.facts
             "properties"},  # properties.yaml is read by prove and fuzz; nothing to generate
    "FaultResponse": {"order", "offnominal_gate", "l1", "l2", "l3", "auto_switch", "holding"},
    "L3": {"status", "if_active", "if_passive", "priority", "active_override", "active_override_text",
           "override_response"},
    "L1": {"power_cycle_limit", "priority", "rules"},
    "L1Rule": {"status", "subsystem", "action"},
    "L2Table": {"inputs", "rows"},
    "L2Row": {"index", "pattern", "if_active", "if_passive", "mode", "priority"},
    "Monitor": {"status", "combine", "conditions"},
    "Condition": {"expr", "text", "persistence_s", "channel", "compare", "value", "cite"},
    "ModeTransition": {"id", "source", "target", "trigger", "kind", "guard", "guard_text", "sets", "regimes",
                       "cite", "generated"},
    "Regime": {"id", "title", "allowed_roles", "autonomous_transitions", "fault_response", "reset_on_entry"},
    "RegimeTransition": {"id", "source", "target", "trigger", "kind"},
    # max_active (a bound on the formation, read by prove and fuzz) and handover (where the
    # runtime addresses a role message) are nothing a member's tables or guards hold
    "RoleSwitch": {"demote_before_promote", "epoch_initial", "accept_when", "accept_when_text", "role_on_boot",
                   "regime_on_boot", "epochs", "recv_switch", "max_active", "handover"},
    "Bus": {"states", "initial", "hosts_software", "transitions"},
    "BusTransition": {"id", "source", "target", "trigger", "kind", "warning_s"},
    # meaning: read through spec.facts (the backends name no id)
    # mirror: the remote's view of a formation status, read by verify (L2 congruence), not by the runtime
    "Status": {"id", "group", "polarity", "title", "subsystem", "error", "meaning", "mirror"},
    "Channel": {"id", "type", "unit", "source", "nominal", "title", "meaning"},
    "Variable": {"id", "type", "initial", "meaning"},
    "Mode": {"id", "title", "nominal", "maneuvers", "meaning"},
    "Trigger": {"id", "source", "title", "meaning"},
}


def _known_nodes(spec: ir.Spec):
    fr = spec.fault_response
    nodes = [spec, fr, fr.l1, fr.l2, fr.l3, spec.role_switch, spec.bus]
    nodes += list(fr.l1.rules) + list(fr.l2.rows) + list(spec.monitors)
    nodes += [c for m in spec.monitors for c in m.conditions]
    nodes += list(spec.mode_transitions) + list(spec.regimes) + list(spec.regime_transitions)
    nodes += list(spec.bus.transitions) + list(spec.statuses) + list(spec.channels) + list(spec.variables)
    nodes += list(spec.modes) + list(spec.triggers)
    return [(n, _KNOWN.get(type(n).__name__, set())) for n in nodes]

def _first_seen(items) -> tuple[str, ...]:
    out: list[str] = []
    for item in items:
        if item not in out:
            out.append(item)
    return tuple(out)
