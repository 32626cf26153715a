"""Backend: C99 header and source with the tables as const parallel arrays.

The VISORS flight software stores the FD monitor table and the L2 table as F Prime parameters,
"a group of parallel arrays - each one containing a vertical column" ([FM] Fault Response
Implementation). This backend emits exactly that: one ``const`` array per column, numbered like
the FPP enums of :mod:`.fprime`, and the functions that read them:

* ``<p>_fr_decide``   - one FR call (FaultResponder.decide: levels in order, L2 first match,
  off-nominal gating); takes the tables by pointer so a component can pass its current
  parameter values instead of the defaults;
* ``<p>_fr_prepare`` / ``<p>_fr_decide_prepared`` - the same decision on tables prepared once
  (when the component accepts new parameter values): fallbacks applied, the L1 rules that never
  apply dropped, each L2 row as care/value bit sets over the statuses, so that a call packs the
  statuses into a bit set once and matches a row with an AND and a compare per 32-bit word
  (issue 8: <= 20 ns per call; the scan of the tables takes ~2x that);
* ``<p>_mode_fire``   - the mission-mode transition function (ModeTable.fire), guards compiled
  from the expression AST to C through the :class:`~visors_logic.spec.expr.Backend` interface;
* ``<p>_regime_fire``, ``<p>_bus_fire``, ``<p>_role_switch_accepted``;
* ``<p>_fd_reset`` / ``<p>_fd_step`` - FD with the runtime's persistence semantics.

No dynamic memory, no recursion, no floating point outside FD thresholds and guard arithmetic.
Flight-grade (issue 13, checked by tests/codegen/test_c99_flight.py):

* every index read from a parameter table is bounds-checked with a defined fallback (see
  ``FALLBACKS`` below; an uplinked parameter out of range never reads out of bounds);
* builds with ``-std=c99 -Wall -Wextra -Werror -pedantic -Wconversion -Wshadow`` on gcc and clang;
* no MISRA C:2012 *required* (or mandatory) finding from cppcheck's MISRA addon, and no
  advisory one but three kept on purpose (deviations): 2.4 / 2.5 (unused tag / macro: the
  header declares the spec's whole vocabulary for the component that includes it) and 8.7
  (external linkage of tables and functions used by no other file of the library: they are
  its interface to the F´ component). Every function has a single exit (15.5).

A spec feature the tables cannot hold (a general monitor ``when:``, ``auto_switch``,
``holding``, the L3 ``active_override``) is refused with its file:line, not approximated.
"""
from __future__ import annotations

import textwrap
from collections.abc import Callable, Sequence

from ..spec import expr as E
from .model import (
    ACTIONS,
    COMBINES,
    COMPARE_NAMES,
    COMPARES,
    GATES,
    KINDS,
    L2_CELL_NAMES,
    L2_CELLS,
    LEVELS,
    MODE_RESPONSES,
    ORIGINS,
    ROLE_RESPONSES,
    CodegenError,
    Model,
    float_text,
    one_line,
    upper,
)


def base(model: Model) -> str:
    return f"{model.name}_logic"


def relpaths(model: Model) -> tuple[str, str]:
    return f"c/{base(model)}.h", f"c/{base(model)}.c"


#: What the C does with a parameter entry out of its range (also in the generated header).
FALLBACKS = (
    "A table count above the compiled capacity (l1_n_rules, l2_n_rows, n_rows) is clamped to it.",
    "FR scalars out of range (order entries, gate, l3_status, l3_if_active, l3_if_passive) fall "
    "back to the spec's value in <p>fr_default_tables.",
    "An L1 rule whose status, subsystem or action is out of range never applies.",
    "An L2 cell other than 0 (not working) and 1 (working) is irrelevant ('-'); an L2 role or "
    "mode response out of range reads as no_switch / no_mode_switch.",
    "An FD row whose signal or comparison is out of range never holds; one whose status is out "
    "of range never holds and diagnoses nothing (its monitor's rows after it then diagnose the "
    "status again, overriding the rows before it); a combination other than AND is OR.",
)


def feature_problems(model: Model) -> list[str]:
    """The spec features the parallel-array tables (C, F Prime) cannot hold, each with the
    file:line of its YAML, so ``generate`` refuses rather than approximating them."""
    fr = model.fr
    out = []
    if fr.l3.active_override is not None:
        out.append(f"{_at(fr.l3.loc)}the L3 active_override '{fr.l3.active_override_text}' is an expression "
                   "over the member's state; the FR parameter tables hold no expressions. Remove it, or "
                   "generate only the python, markdown and graphviz backends (--backend) for this spec")
    if fr.auto_switch is not None:
        out.append(f"{_at(fr.auto_switch.loc)}the auto_switch (role {fr.auto_switch.role!r}, when "
                   f"'{fr.auto_switch.when_text}') is step-level logic the generated C/F Prime tables do not "
                   "implement. Remove it, or generate only the python, markdown and graphviz backends")
    if fr.holding is not None:
        out.append(f"{_at(fr.holding.loc)}the holding period (ends at {fr.holding.event!r}) is step-level "
                   "logic the generated C/F Prime tables do not implement. Remove it, or generate only the "
                   "python, markdown and graphviz backends")
    return out


def _at(loc) -> str:
    return f"{loc}: " if getattr(loc, "file", "") else ""


# ---------------------------------------------------------------- expressions -> C

class CSource:
    """An expression Backend producing ``(C text, kind)``; kind is ``bool``, ``enum`` or ``num``.

    Numbers are evaluated as ``double`` (exact for the integers a guard can hold), enums as
    their index, booleans as C ``bool``; ``/`` is the runtime's total division.
    """

    def __init__(self, resolve: Callable[[str], tuple[str, str]], enum_prefix: Callable[[E.Type], str],
                 div: str):
        self.resolve = resolve
        self.enum_prefix = enum_prefix
        self.div = div
        self.used_div = False

    def const(self, value, context):
        if isinstance(value, bool):
            return ("true" if value else "false"), "bool"
        if isinstance(value, (int, float)):
            return float_text(value), "num"
        if context is None or context.kind != "enum" or value not in context.values:
            raise CodegenError("c", [f"string constant {value!r} is not compared with an enum; "
                                     "C has no strings in guards"])
        return f"{self.enum_prefix(context)}{upper(value)}", "enum"

    def var(self, name):
        return self.resolve(name)

    def not_(self, operand):
        return f"(!{operand[0]})", "bool"

    def and_(self, operands):
        return "(" + " && ".join(o[0] for o in operands) + ")", "bool"

    def or_(self, operands):
        return "(" + " || ".join(o[0] for o in operands) + ")", "bool"

    def compare(self, op, left, right):
        return f"({left[0]} {op} {right[0]})", "bool"

    def arith(self, op, left, right):
        if op == "/":
            self.used_div = True
            return f"{self.div}({left[0]}, {right[0]})", "num"
        return f"({left[0]} {op} {right[0]})", "num"

    def neg(self, operand):
        return f"(-{operand[0]})", "num"


# ---------------------------------------------------------------- generation

def generate(model: Model) -> dict[str, str]:
    problems = model.vocabulary_problems() + feature_problems(model) + model.fd_table_problems()
    if len(model.regimes) > 32:
        problems.append(f"{len(model.regimes)} regimes: the C transition table holds regime sets as "
                        "32-bit masks")
    if len(model.variables) > 32:
        problems.append(f"{len(model.variables)} mode variables: regime resets are 32-bit masks")
    for what, n in (("L2 rows", len(model.fr.l2.rows)), ("L1 rules", len(model.fr.l1.rules)),
                    ("FD rows", len(model.fd_rows)), ("signals", len(model.signals))):
        if n > 255:
            problems.append(f"{n} {what}: the C tables index them with uint8_t")
    if any(r.index > 255 for r in model.fr.l2.rows):
        problems.append("an L2 row number above 255")
    if len(set(model.fr.l2.inputs)) != len(model.fr.l2.inputs):
        problems.append("an L2 input listed twice: the prepared L2 rows are bit sets over the statuses")
    for v in model.spec.variables:
        if v.type.kind not in ("bool", "int", "enum"):
            problems.append(f"mode variable {v.id!r} has type {v.type}; C holds bool, int and enum")
    if problems:
        raise CodegenError("c", problems)
    writer = _Writer(model)
    h_path, c_path = relpaths(model)
    return {h_path: writer.header(), c_path: writer.source()}


def _mask(bits: Sequence[int], names: Sequence[str]) -> str:
    """A 32-bit set as an unsigned literal (no shifts of enum constants: MISRA C:2012 10.1)."""
    value = sum(1 << b for b in bits)
    return f"0x{value:08x}u" + (f" /* {' | '.join(names)} */" if names else "")


def _array(ctype: str, name: str, values: Sequence[str], per_line: int = 8, static: bool = False,
           comment: str = "") -> list[str]:
    """A const array definition; empty tables get one padding element (C has no empty arrays)."""
    size = len(values)
    items = list(values) or ["0"]
    lines = []
    if comment:
        lines.append(f"/* {comment} */")
    storage = "static const" if static else "const"
    lines.append(f"{storage} {ctype} {name}[{max(size, 1)}] = {{" + ("" if size else "  /* empty */"))
    for start in range(0, len(items), per_line):
        chunk = items[start:start + per_line]
        tail = "," if start + per_line < len(items) else ""
        lines.append("    " + ", ".join(chunk) + tail)
    lines.append("};")
    return lines


class _Writer:
    def __init__(self, model: Model):
        self.m = model
        self.p = f"{model.name}_"
        self.P = upper(model.name) + "_"
        self.uses_div = False
        m = model
        self.var_index = {v: i for i, v in enumerate(m.variables)}
        self.var_type = {v.id: v.type for v in m.spec.variables}
        self.enum_prefixes: list[tuple[E.Type, str]] = [
            (E.enum(*m.modes), f"{self.P}MODE_"), (E.enum(*m.roles), f"{self.P}ROLE_"),
            (E.enum(*m.regimes), f"{self.P}REGIME_")]
        for v in m.spec.variables:
            if v.type.kind == "enum":
                self.enum_prefixes.append((v.type, f"{self.P}{upper(v.id)}_"))
        # Distinct guards (identical guards share one case), numbered from 1; 0 = no guard.
        self.guards: list[str] = []
        self.guard_of: dict[str, int] = {}
        for t in m.guarded_transitions:
            assert t.guard is not None  # guarded_transitions have a guard
            code = self.guard_code(t.guard)
            if code not in self.guards:
                self.guards.append(code)
            self.guard_of[t.id] = self.guards.index(code) + 1
        self.accept_code = self.guard_code(m.spec.role_switch.accept_when)

    # -- naming
    def enum_prefix(self, t: E.Type) -> str:
        for known, prefix in self.enum_prefixes:
            if known == t:
                return prefix
        raise CodegenError("c", [f"no C constants for enum {t}"])

    def resolve_guard_name(self, name: str) -> tuple[str, str]:
        P = self.P
        if name in ("mode", "role", "regime"):
            return f"((int32_t){name})", "enum"
        if name in self.var_index:
            kind = self.var_type[name].kind
            ref = f"vars[{P}VAR_{upper(name)}]"
            if kind == "bool":
                return f"({ref} != 0)", "bool"
            if kind == "enum":
                return ref, "enum"
            return f"((double){ref})", "num"
        if name in self.m.statuses:
            return f"statuses[{P}STATUS_{upper(name)}]", "bool"
        raise CodegenError("c", [f"guard reads unknown name {name!r}"])

    def guard_code(self, expr: E.Expr) -> str:
        backend = CSource(self.resolve_guard_name, self.enum_prefix, f"{self.p}div")
        code = E.fold(expr, backend, self.m.guard_symbols())[0]
        self.uses_div = self.uses_div or backend.used_div
        return code

    # -- header
    def header(self) -> str:
        m, p, P = self.m, self.p, self.P
        spec = m.spec
        guard = f"{P}LOGIC_H"
        L: list[str] = []
        w = L.extend
        w([f"/* {base(m)}.h - compiled fault-management logic of spec '{m.name}'.", " *"])
        w([f" * {line}" for line in m.header_lines()])
        w([" *",
           " * C99; no dynamic memory, no recursion. The FR and FD tables are const parallel arrays,",
           " * one per column, as the VISORS flight software stores them as F Prime parameters",
           " * ([FM] Fault Response Implementation); their numbering is that of the FPP enums in",
           " * fprime/, so a component can fill these table structs from its current parameter values.",
           " * Semantics: those of visors_logic's runtime (checked by its test suite on every input).",
           " */",
           f"#ifndef {guard}", f"#define {guard}", "",
           "#include <stdbool.h>", "#include <stdint.h>", "",
           "#ifdef __cplusplus", 'extern "C" {', "#endif", "",
           f'#define {P}SPEC_NAME "{m.name}"',
           f'#define {P}SPEC_FINGERPRINT "{m.fingerprint}"', ""])

        def enum(title: str, prefix: str, names: Sequence[str], count: str, first: int = 0) -> None:
            L.append(f"/* {title} */")
            L.append("enum {")
            for i, name in enumerate(names):
                L.append(f"    {prefix}{upper(name)} = {i + first}" + ("," if i < len(names) - 1 else ""))
            L.append("};")
            L.append(f"#define {count} {len(names)}u")
            L.append("")

        enum("Mission modes", f"{P}MODE_", m.modes, f"{P}N_MODES")
        enum("Roles", f"{P}ROLE_", m.roles, f"{P}N_ROLES")
        L.append(f"#define {P}ACTIVE_ROLE {P}ROLE_{upper(m.active_role)}  /* the role that maneuvers */")
        L.append(f"#define {P}PASSIVE_ROLE {P}ROLE_{upper(m.passive_role)}")
        rs = m.spec.role_switch
        L.append("/* The role-switch protocol (roles.yaml role_switch). */")
        L.append(f"#define {P}ROLE_SWITCH_EPOCHS {int(rs.epochs)}  /* role messages carry and check an epoch */")
        L.append(f"#define {P}RECV_SWITCH_SELF_PROMOTE {int(rs.recv_switch == 'self_promote')}"
                 "  /* RecvSwitch promotes on the own row */")
        L.append(f"#define {P}DEMOTE_BEFORE_PROMOTE {int(rs.demote_before_promote)}"
                 "  /* else the sender demotes one step after its handover */")
        L.append("")
        enum("Operating regimes", f"{P}REGIME_", m.regimes, f"{P}N_REGIMES")
        enum("Bus states", f"{P}BUS_", m.bus_states, f"{P}N_BUS_STATES")
        enum("Mission-mode triggers (ground commands are cmd_*)", f"{P}TRIGGER_", m.triggers,
             f"{P}N_TRIGGERS")
        enum("Regime triggers", f"{P}REGIME_TRIGGER_", m.regime_triggers, f"{P}N_REGIME_TRIGGERS")
        enum("Bus triggers", f"{P}BUS_TRIGGER_", m.bus_triggers, f"{P}N_BUS_TRIGGERS")
        enum("Mode variables (int32_t each: bool 0/1, int, or the index of an enum value)",
             f"{P}VAR_", m.variables, f"{P}N_VARS")
        for v in spec.variables:
            if v.type.kind == "enum":
                enum(f"Values of the enum variable {v.id}", f"{P}{upper(v.id)}_", v.type.values,
                     f"{P}N_{upper(v.id)}")
        enum("Statuses (true = working for 'working' statuses, true = error for faults)",
             f"{P}STATUS_", m.statuses, f"{P}N_STATUSES")
        enum("L1 subsystems (index of subsystem_on / power_cycles)", f"{P}SUBSYSTEM_", m.subsystems,
             f"{P}N_SUBSYSTEMS")
        enum("FD signals: telemetry channels, then statuses (a monitor may read a status)",
             f"{P}SIGNAL_", m.signals, f"{P}N_SIGNALS")
        L.append(f"#define {P}N_CHANNELS {len(m.channels)}u")
        L.append("")
        enum("FR levels", f"{P}LEVEL_", LEVELS, f"{P}N_LEVELS")
        enum("Role responses", f"{P}ROLE_RESPONSE_", ROLE_RESPONSES, f"{P}N_ROLE_RESPONSES")
        enum("Mode responses", f"{P}MODE_RESPONSE_", MODE_RESPONSES, f"{P}N_MODE_RESPONSES")
        enum("L1 actions", f"{P}ACTION_", ACTIONS, f"{P}N_ACTIONS")
        enum("Off-nominal gate: a response passes if priority >= (at_least) or > (higher) the episode's",
             f"{P}GATE_", GATES, f"{P}N_GATES")
        enum("L2 input cells: 0 not working, 1 working, - irrelevant ([FM] Figure 13)", f"{P}L2_CELL_",
             [L2_CELL_NAMES[c] for c in L2_CELLS], f"{P}N_L2_CELLS")
        enum("FD combination of a monitor's rows", f"{P}COMBINE_", COMBINES, f"{P}N_COMBINES")
        enum("FD comparisons", f"{P}CMP_", [COMPARE_NAMES[c] for c in COMPARES], f"{P}N_CMPS")
        enum("Trigger origins", f"{P}ORIGIN_", ORIGINS, f"{P}N_ORIGINS")
        enum("Transition kinds", f"{P}KIND_", KINDS, f"{P}N_KINDS")
        n_inputs = len(m.fr.l2.inputs)
        w([f"#define {P}L2_N_INPUTS {n_inputs}u",
           f"#define {P}L2_N_ROWS {len(m.fr.l2.rows)}u",
           f"#define {P}L1_N_RULES {len(m.fr.l1.rules)}u",
           f"#define {P}FD_N_ROWS {len(m.fd_rows)}u",
           f"#define {P}FD_MAX_ROWS {max(len(m.fd_rows), 1)}u  /* capacity of {p}fd_state_t */",
           f"#define {P}FD_PERIOD_S {float_text(spec.fd_period_s)}",
           f"#define {P}N_MODE_TRANSITIONS {len(spec.mode_transitions)}u",
           f"#define {P}N_REGIME_TRANSITIONS {len(spec.regime_transitions)}u",
           f"#define {P}N_BUS_TRANSITIONS {len(spec.bus.transitions)}u",
           f"#define {P}NO_TRANSITION (-1)",
           "",
           "/* Parameter entries out of range (an uplinked table is never trusted):",
           *[f" * {'-' if k == 0 else ' '} {part}" for line in FALLBACKS
             for k, part in enumerate(textwrap.wrap(line.replace("<p>", p), 92))],
           " */",
           ""])
        w(["/* The result of one FR call (fields as visors_logic.Decision). */",
           "typedef struct {",
           f"    int32_t level;          /* {P}LEVEL_*; none when nothing is executed (also when gated) */",
           "    int32_t rule_level;     /* level of the rule that matched, kept when gated */",
           "    int32_t rule;           /* L1: rule position (0-based); L2: row number; L3: 0; none: -1 */",
           f"    int32_t role_response;  /* {P}ROLE_RESPONSE_* */",
           f"    int32_t mode_response;  /* {P}MODE_RESPONSE_* */",
           f"    int32_t subsystem;      /* {P}SUBSYSTEM_* of an L1 action, -1 if none */",
           f"    int32_t action;         /* {P}ACTION_* */",
           "    int32_t priority;       /* -1 if no rule matched */",
           "    bool gated;             /* held back by the off-nominal priority gate */",
           f"}} {p}decision_t;", "",
           "/* The FR tables (F Prime parameters of the fault response component). */",
           "typedef struct {",
           *self.fr_head_fields(),
           "    uint8_t l1_n_rules;",
           "    uint8_t l1_power_cycle_limit;",
           "    int32_t l1_priority;",
           f"    const uint8_t *l1_status;     /* [l1_n_rules] {P}STATUS_* */",
           f"    const uint8_t *l1_subsystem;  /* [l1_n_rules] {P}SUBSYSTEM_* */",
           f"    const uint8_t *l1_action;     /* [l1_n_rules] {P}ACTION_* */",
           "    uint8_t l2_n_rows;",
           f"    const uint8_t *l2_in[{P}L2_N_INPUTS]; /* one column per input: [l2_n_rows] {P}L2_CELL_* */",
           "    const uint8_t *l2_row_number; /* [l2_n_rows] row number as printed */",
           f"    const uint8_t *l2_if_active;  /* [l2_n_rows] {P}ROLE_RESPONSE_* */",
           "    const uint8_t *l2_if_passive;",
           f"    const uint8_t *l2_mode;       /* [l2_n_rows] {P}MODE_RESPONSE_* */",
           "    const int32_t *l2_priority;   /* [l2_n_rows] */",
           f"}} {p}fr_tables_t;", ""])
        w(self.prepared_typedef())
        w(["/* The FD monitor table ([FM] Table 3), one parallel array per column, one row per",
           " * condition; the rows of one status are adjacent, in diagnosis order. */",
           "typedef struct {",
           "    uint8_t n_rows;",
           f"    const uint8_t *signal;        /* {P}SIGNAL_*: the channel (or status) compared */",
           f"    const uint8_t *combine;       /* {P}COMBINE_*: how the row joins its status' rows */",
           f"    const uint8_t *compare;       /* {P}CMP_* */",
           "    const double *threshold;      /* booleans as 0.0 / 1.0 */",
           "    const double *persistence_s;  /* must hold this long (0: at once) */",
           f"    const uint8_t *status;        /* {P}STATUS_* whose fault the row diagnoses */",
           f"}} {p}fd_table_t;", "",
           "/* FD memory between cycles. */",
           "typedef struct {",
           f"    uint32_t run[{P}FD_MAX_ROWS];   /* consecutive samples each row held (saturates) */",
           f"    bool last[{P}N_STATUSES];       /* last diagnosis passed to FR */",
           f"}} {p}fd_state_t;", "",
           f"extern const {p}fr_tables_t {p}fr_default_tables;",
           f"extern const {p}fd_table_t {p}fd_default_table;", "",
           "/* Tables (the defaults of the F Prime parameters, and fixed metadata). */"])
        for decl in self.array_decls():
            L.append(f"extern {decl};")
        w(["",
           "/* One FR call: the level (L3/L1/L2 in t->order, the first that applies) and its",
           " * recommendations, or level none. In the gated (off-nominal) regimes an L1/L2 response",
           " * is executed only if its priority passes episode_priority (-1: none handled yet). */",
           f"void {p}fr_decide(const {p}fr_tables_t *t, const bool statuses[{P}N_STATUSES],",
           f"    uint8_t role, uint8_t regime, const bool subsystem_on[{P}N_SUBSYSTEMS],",
           f"    const uint8_t power_cycles[{P}N_SUBSYSTEMS], int32_t episode_priority,",
           f"    {p}decision_t *out);", "",
           f"/* The prepared tables of t for {p}fr_decide_prepared (t itself is not kept: prepare again",
           " * whenever the component accepts new table values, after checking them with",
           f" * {p}fr_tables_valid, and once for the defaults at start-up). */",
           f"void {p}fr_prepare(const {p}fr_tables_t *t, {p}fr_prepared_t *p);", "",
           f"/* {p}fr_decide on prepared tables: the same decision as {p}fr_decide(t, ...) on the",
           " * tables p was prepared from, in a fraction of its time. Whatever *p holds, it reads in",
           " * bounds and returns in-range responses. */",
           f"void {p}fr_decide_prepared(const {p}fr_prepared_t *p, const bool statuses[{P}N_STATUSES],",
           f"    uint8_t role, uint8_t regime, const bool subsystem_on[{P}N_SUBSYSTEMS],",
           f"    const uint8_t power_cycles[{P}N_SUBSYSTEMS], int32_t episode_priority,",
           f"    {p}decision_t *out);", "",
           "/* Mission-mode transition function: a ground-origin trigger fires only command edges,",
           " * any other only autonomous edges allowed in the regime. Updates *mode and vars;",
           f" * returns the transition index, or {P}NO_TRANSITION (trigger ignored). */",
           f"int32_t {p}mode_fire(uint8_t *mode, int32_t vars[{P}N_VARS], uint8_t trigger, uint8_t origin,",
           f"    uint8_t role, uint8_t regime, const bool statuses[{P}N_STATUSES]);", "",
           "/* Regime transition (the last declared edge for (regime, trigger)); returns its index or",
           f" * {P}NO_TRANSITION. The caller applies {p}regime_reset_* of the new regime. */",
           f"int32_t {p}regime_fire(uint8_t *regime, uint8_t trigger);", "",
           f"/* Bus state transition; returns its index or {P}NO_TRANSITION. */",
           f"int32_t {p}bus_fire(uint8_t *bus, uint8_t trigger);", "",
           "/* Whether a received role-switch command (or delegating notice) is accepted: its epoch",
           f" * is fresh (strictly greater; only when {P}ROLE_SWITCH_EPOCHS) and the spec's accept_when holds. */",
           f"bool {p}role_switch_accepted(int64_t message_epoch, int64_t epoch, uint8_t mode, uint8_t role,",
           f"    uint8_t regime, const int32_t vars[{P}N_VARS], const bool statuses[{P}N_STATUSES]);", "",
           "/* Whether an executed FR decision with this role response promotes the member by its own",
           f" * L2 row: only when {P}RECV_SWITCH_SELF_PROMOTE, for a passive member whose accept_when holds. */",
           f"bool {p}recv_switch_promotes(uint8_t role_response, uint8_t mode, uint8_t role, uint8_t regime,",
           f"    const int32_t vars[{P}N_VARS], const bool statuses[{P}N_STATUSES]);", "",
           "/* Whether every entry of the tables is in range (what a component checks before it accepts",
           " * new parameter values; the functions above never read out of bounds either way, see the",
           " * fallbacks at the top of this header). The FR level order must name L1, L2 and L3 once each;",
           " * FD persistences must be >= 0 and thresholds not NaN. */",
           f"bool {p}fr_tables_valid(const {p}fr_tables_t *t);",
           f"bool {p}fd_table_valid(const {p}fd_table_t *t);", "",
           "/* FD: forget persistence history and report the healthy diagnosis as the last one. */",
           f"void {p}fd_reset({p}fd_state_t *state);", "",
           "/* One FD cycle. values[0..N_CHANNELS) hold the telemetry (booleans 0/1); FD writes each",
           " * status into statuses[] and into values[N_CHANNELS + status] as soon as it is diagnosed",
           " * (later rows may read it). Returns whether the diagnosis differs from the last one",
           " * passed to FR (and then remembers it). */",
           f"bool {p}fd_step(const {p}fd_table_t *t, double period_s, {p}fd_state_t *state,",
           f"    double values[{P}N_SIGNALS], bool statuses[{P}N_STATUSES]);", "",
           "#ifdef __cplusplus", "}", "#endif", "", f"#endif /* {guard} */"])
        return "\n".join(L) + "\n"

    # -- the arrays, as (declaration, initializer values, comment)
    def arrays(self) -> list[tuple[str, str, list[str], str]]:
        m, p, P = self.m, self.p, self.P
        spec, fr = m.spec, m.fr
        st = lambda s: f"{P}STATUS_{upper(s)}"  # noqa: E731
        out: list[tuple[str, str, list[str], str]] = []

        def add(ctype: str, name: str, values: Sequence[str], comment: str = "") -> None:
            out.append((ctype, f"{p}{name}", list(values), comment))

        add("bool", "status_working", ["true" if s.polarity == "working" else "false" for s in spec.statuses],
            "status polarity: true = the status means 'working' (its fault is diagnosed)")
        add("bool", "regime_fault_response", ["true" if r in m.fr_regimes else "false" for r in m.regimes],
            "regimes that run fault response")
        add("bool", "regime_gated", ["true" if r in m.gated_regimes else "false" for r in m.regimes],
            "regimes where a response must pass the episode's priority (off-nominal)")
        add("bool", "regime_autonomous", ["true" if r.autonomous_transitions else "false" for r in spec.regimes],
            "regimes that allow autonomous transitions")
        add("bool", "regime_reset_power_cycles",
            ["true" if "power_cycle_counters" in r.reset_on_entry else "false" for r in spec.regimes],
            "entering the regime resets the power-cycle counters")
        add("bool", "regime_reset_episode_priority",
            ["true" if "episode_priority" in r.reset_on_entry else "false" for r in spec.regimes],
            "entering the regime resets the episode priority to -1")
        masks = [_mask([i for i, v in enumerate(m.variables) if v in r.reset_on_entry],
                       [f"{P}VAR_{upper(v)}" for v in m.variables if v in r.reset_on_entry]) for r in spec.regimes]
        add("uint32_t", "regime_reset_vars", masks, "entering the regime resets these variables to their initial value")
        add("int32_t", "var_initial", [self.var_value(v.id, v.initial) for v in spec.variables],
            "initial value of each mode variable")
        add("uint8_t", "mode_maneuvers", ["1" if x.maneuvers else "0" for x in spec.modes],
            "modes in which the active member maneuvers")
        # L1
        add("uint8_t", "l1_status", [st(r.status) for r in fr.l1.rules], "L1 rules: status (first applicable wins)")
        add("uint8_t", "l1_subsystem", [f"{P}SUBSYSTEM_{upper(r.subsystem)}" for r in fr.l1.rules],
            "L1 rules: subsystem")
        add("uint8_t", "l1_action", [f"{P}ACTION_{upper(r.action)}" for r in fr.l1.rules], "L1 rules: action")
        # L2
        add("uint8_t", "l2_input_status", [st(s) for s in fr.l2.inputs], "the status read by each L2 input column")
        add("uint8_t", "l2_row_number", [str(r.index) for r in fr.l2.rows], "L2: row number as printed")
        for i, name in enumerate(fr.l2.inputs):
            add("uint8_t", f"l2_in_{name}", [f"{P}L2_CELL_{L2_CELL_NAMES[r.pattern[i]]}" for r in fr.l2.rows],
                f"L2 input column {i + 1}: {name} = {''.join(r.pattern[i] for r in fr.l2.rows)}")
        add("uint8_t", "l2_if_active", [f"{P}ROLE_RESPONSE_{upper(r.if_active)}" for r in fr.l2.rows],
            "L2: role response if active")
        add("uint8_t", "l2_if_passive", [f"{P}ROLE_RESPONSE_{upper(r.if_passive)}" for r in fr.l2.rows],
            "L2: role response if passive")
        add("uint8_t", "l2_mode", [f"{P}MODE_RESPONSE_{upper(r.mode)}" for r in fr.l2.rows], "L2: mode response")
        add("int32_t", "l2_priority", [str(r.priority) for r in fr.l2.rows], "L2: priority (off-nominal gating)")
        # FD
        rows = m.fd_rows
        add("uint8_t", "fd_signal", [f"{P}SIGNAL_{upper(r.condition.channel)}" for r in rows], "FD: channel")
        add("uint8_t", "fd_combine", [f"{P}COMBINE_{upper(r.combine)}" for r in rows], "FD: combination")
        add("uint8_t", "fd_compare", [f"{P}CMP_{COMPARE_NAMES[r.condition.compare]}" for r in rows],
            "FD: logical comparison")
        add("double", "fd_threshold", [float_text(r.threshold) for r in rows], "FD: threshold")
        add("double", "fd_persistence_s", [float_text(r.condition.persistence_s) for r in rows],
            "FD: persistence duration [s]")
        add("uint8_t", "fd_status", [st(r.status) for r in rows], "FD: status diagnosed")
        # mode transitions
        ts = spec.mode_transitions
        add("uint8_t", "mt_source", [f"{P}MODE_{upper(t.source)}" for t in ts], "mode transitions: source")
        add("uint8_t", "mt_target", [f"{P}MODE_{upper(t.target)}" for t in ts], "mode transitions: target")
        add("uint8_t", "mt_trigger", [f"{P}TRIGGER_{upper(t.trigger)}" for t in ts], "mode transitions: trigger")
        add("uint8_t", "mt_kind", [f"{P}KIND_{upper(t.kind)}" for t in ts], "mode transitions: kind")
        masks = [_mask([i for i, r in enumerate(m.regimes) if r in t.regimes],
                       [f"{P}REGIME_{upper(r)}" for r in m.regimes if r in t.regimes]) for t in ts]
        add("uint32_t", "mt_regimes", masks, "mode transitions: regimes where an autonomous edge may fire")
        add("uint8_t", "mt_guard", [str(self.guard_of.get(t.id, 0)) for t in ts],
            "mode transitions: guard number (0: none)")
        starts: list[str] = []
        counts: list[str] = []
        set_var: list[str] = []
        set_value: list[str] = []
        for t in ts:
            starts.append(str(len(set_var)))
            counts.append(str(len(t.sets)))
            for k, v in t.sets:
                set_var.append(f"{P}VAR_{upper(k)}")
                set_value.append(self.var_value(k, v))
        add("uint8_t", "mt_sets_start", starts, "mode transitions: first assignment")
        add("uint8_t", "mt_sets_count", counts, "mode transitions: number of assignments")
        add("uint8_t", "mt_set_var", set_var, "assignments: variable")
        add("int32_t", "mt_set_value", set_value, "assignments: value")
        rts = spec.regime_transitions
        add("uint8_t", "rt_source", [f"{P}REGIME_{upper(t.source)}" for t in rts], "regime transitions: source")
        add("uint8_t", "rt_target", [f"{P}REGIME_{upper(t.target)}" for t in rts], "regime transitions: target")
        add("uint8_t", "rt_trigger", [f"{P}REGIME_TRIGGER_{upper(t.trigger)}" for t in rts],
            "regime transitions: trigger")
        bts = spec.bus.transitions
        add("uint8_t", "bt_source", [f"{P}BUS_{upper(t.source)}" for t in bts], "bus transitions: source")
        add("uint8_t", "bt_target", [f"{P}BUS_{upper(t.target)}" for t in bts], "bus transitions: target")
        add("uint8_t", "bt_trigger", [f"{P}BUS_TRIGGER_{upper(t.trigger)}" for t in bts], "bus transitions: trigger")
        add("uint8_t", "bt_kind", [f"{P}KIND_{upper(t.kind)}" for t in bts], "bus transitions: kind")
        if len(set_var) > 255:
            raise CodegenError("c", [f"{len(set_var)} mode-variable assignments: indexed with uint8_t"])
        return out

    def validity(self) -> list[str]:
        """``<p>_fr_tables_valid`` / ``<p>_fd_table_valid``: every entry in range."""
        p, P = self.p, self.P
        return [
            "/* ---------------------------------------------------------------- parameter validity */", "",
            f"bool {p}fr_tables_valid(const {p}fr_tables_t *t)", "{",
            f"    bool ok = (t->gate < {P}N_GATES) && (t->l3_status < {P}N_STATUSES)",
            f"        && (t->l3_if_active < {P}N_MODE_RESPONSES) && (t->l3_if_passive < {P}N_MODE_RESPONSES)",
            f"        && (t->l1_n_rules <= {P}L1_N_RULES) && (t->l2_n_rows <= {P}L2_N_ROWS)",
            "        && (t->order[0] != t->order[1]) && (t->order[0] != t->order[2]) && (t->order[1] != t->order[2]);",
            "    uint32_t k;", "    uint32_t i;",
            "    for (k = 0u; ok && (k < 3u); ++k) {",
            f"        ok = (t->order[k] >= (uint8_t){P}LEVEL_L1) && (t->order[k] <= (uint8_t){P}LEVEL_L3);", "    }",
            "    for (k = 0u; ok && (k < t->l1_n_rules); ++k) {",
            f"        ok = (t->l1_status[k] < {P}N_STATUSES) && (t->l1_subsystem[k] < {P}N_SUBSYSTEMS)",
            f"            && ((t->l1_action[k] == (uint8_t){P}ACTION_TURN_OFF)"
            f" || (t->l1_action[k] == (uint8_t){P}ACTION_POWER_CYCLE));",
            "    }",
            "    for (k = 0u; ok && (k < t->l2_n_rows); ++k) {",
            f"        ok = (t->l2_if_active[k] < {P}N_ROLE_RESPONSES) && (t->l2_if_passive[k] < {P}N_ROLE_RESPONSES)",
            f"            && (t->l2_mode[k] < {P}N_MODE_RESPONSES);",
            f"        for (i = 0u; ok && (i < {P}L2_N_INPUTS); ++i) {{",
            f"            ok = (t->l2_in[i][k] < {P}N_L2_CELLS);", "        }", "    }",
            "    return ok;", "}", "",
            f"bool {p}fd_table_valid(const {p}fd_table_t *t)", "{",
            f"    bool ok = (t->n_rows <= {P}FD_MAX_ROWS);",
            "    uint32_t r;",
            "    for (r = 0u; ok && (r < t->n_rows); ++r) {",
            f"        ok = (t->signal[r] < {P}N_SIGNALS) && (t->combine[r] < {P}N_COMBINES)",
            f"            && (t->compare[r] < {P}N_CMPS) && (t->status[r] < {P}N_STATUSES)",
            "            && (t->persistence_s[r] >= 0.0) && (t->threshold[r] == t->threshold[r]); /* not NaN */",
            "    }",
            "    return ok;", "}", ""]

    def fr_head_fields(self) -> list[str]:
        """The first fields of the FR tables and of their prepared form (the same layout)."""
        P = self.P
        return [f"    uint8_t order[3];             /* {P}LEVEL_*, highest first */",
                f"    uint8_t gate;                 /* {P}GATE_* */",
                f"    uint8_t l3_status;            /* {P}STATUS_* */",
                f"    uint8_t l3_if_active;         /* {P}MODE_RESPONSE_* */",
                "    uint8_t l3_if_passive;",
                "    int32_t l3_priority;"]

    # -- prepared FR tables (fr_prepare / fr_decide_prepared)
    @property
    def status_words(self) -> int:
        """32-bit words of a set of statuses (status s is bit s % 32 of word s / 32)."""
        return max(1, (len(self.m.statuses) + 31) // 32)

    def prepared_typedef(self) -> list[str]:
        p, P = self.p, self.P
        n1, n2 = max(len(self.m.fr.l1.rules), 1), max(len(self.m.fr.l2.rows), 1)
        return [
            f"#define {P}STATUS_WORDS {self.status_words}u  /* 32-bit words of a set of statuses: "
            "status s is bit s % 32 of word s / 32 */", "",
            f"/* The FR tables prepared by {p}fr_prepare for {p}fr_decide_prepared: derived from a",
            f" * {p}fr_tables_t, never uplinked. Every fallback above is applied, the L1 rules that",
            " * never apply are left out, and each L2 row is two sets of statuses: care (the inputs",
            " * whose cell is 0 or 1) and value (those whose cell is 1). Unused entries are 0. */",
            "typedef struct {",
            *self.fr_head_fields(),
            "    uint8_t l1_n_rules;           /* the rules that can apply, in table order */",
            "    uint8_t l1_power_cycle_limit;",
            "    int32_t l1_priority;",
            f"    uint32_t l1_any[{P}STATUS_WORDS];  /* the statuses of those rules */",
            f"    uint8_t l1_rule[{n1}];           /* position of the rule in the table */",
            f"    uint8_t l1_status[{n1}];         /* {P}STATUS_* */",
            f"    uint8_t l1_subsystem[{n1}];      /* {P}SUBSYSTEM_* */",
            f"    uint8_t l1_action[{n1}];         /* {P}ACTION_* */",
            "    uint8_t l2_n_rows;",
            f"    uint32_t l2_care[{n2}][{P}STATUS_WORDS];",
            f"    uint32_t l2_value[{n2}][{P}STATUS_WORDS];",
            f"    int32_t l2_rule[{n2}];           /* row number as printed */",
            f"    uint8_t l2_if_active[{n2}];      /* {P}ROLE_RESPONSE_* */",
            f"    uint8_t l2_if_passive[{n2}];",
            f"    uint8_t l2_mode[{n2}];           /* {P}MODE_RESPONSE_* */",
            f"    int32_t l2_priority[{n2}];",
            f"}} {p}fr_prepared_t;", ""]

    def prepared(self) -> list[str]:
        """``<p>_fr_prepare`` and ``<p>_fr_decide_prepared``: the decision of ``<p>_fr_decide`` with
        the statuses packed once into bit sets and each L2 row matched by an AND and a compare."""
        m, p, P = self.m, self.p, self.P
        words = self.status_words
        n1, n2 = max(len(m.fr.l1.rules), 1), max(len(m.fr.l2.rows), 1)
        input_bits: list[list[int]] = [[] for _ in range(words)]
        for name in m.fr.l2.inputs:
            k = m.statuses.index(name)
            input_bits[k // 32].append(k % 32)
        input_masks = [_mask(bits, [f"{P}STATUS_{upper(m.statuses[32 * w + b])}" for b in bits])
                       for w, bits in enumerate(input_bits)]
        pack: list[str] = []
        for w in range(words):
            terms = []
            for b in range(32):
                k = 32 * w + b
                if k < len(m.statuses):
                    term = f"(statuses[{k}] ? 1u : 0u)"
                    terms.append(term if b == 0 else f"({term} << {b}u)")
            pack.append(f"    s[{w}] = " + ("\n        | ".join(terms) or "0u") + ";")
        in_range = f"{p}in_range"
        return [
            "/* ---------------------------------------------------------------- prepared fault response */", "",
            f"void {p}fr_prepare(const {p}fr_tables_t *t, {p}fr_prepared_t *p)", "{",
            f"    const {p}fr_tables_t *d = &{p}fr_default_tables;",
            f"    const uint32_t n1 = (t->l1_n_rules < {P}L1_N_RULES) ? t->l1_n_rules : {P}L1_N_RULES;",
            f"    const uint32_t n2 = (t->l2_n_rows < {P}L2_N_ROWS) ? t->l2_n_rows : {P}L2_N_ROWS;",
            "    uint32_t j = 0u;", "    uint32_t k;", "    uint32_t i;", "    uint32_t w;",
            "    for (k = 0u; k < 3u; ++k) {",
            "        const uint8_t level = t->order[k];",
            f"        p->order[k] = ((level >= (uint8_t){P}LEVEL_L1) && (level <= (uint8_t){P}LEVEL_L3)) ? level",
            "            : d->order[k];", "    }",
            f"    p->gate = {in_range}(t->gate, {P}N_GATES, d->gate);",
            f"    p->l3_status = {in_range}(t->l3_status, {P}N_STATUSES, d->l3_status);",
            f"    p->l3_if_active = {in_range}(t->l3_if_active, {P}N_MODE_RESPONSES, d->l3_if_active);",
            f"    p->l3_if_passive = {in_range}(t->l3_if_passive, {P}N_MODE_RESPONSES, d->l3_if_passive);",
            "    p->l3_priority = t->l3_priority;",
            "    p->l1_power_cycle_limit = t->l1_power_cycle_limit;",
            "    p->l1_priority = t->l1_priority;",
            f"    for (w = 0u; w < {P}STATUS_WORDS; ++w) {{", "        p->l1_any[w] = 0u;", "    }",
            f"    for (k = 0u; k < {n1}u; ++k) {{",
            "        p->l1_rule[k] = 0u;", "        p->l1_status[k] = 0u;", "        p->l1_subsystem[k] = 0u;",
            "        p->l1_action[k] = 0u;", "    }",
            "    for (k = 0u; k < n1; ++k) {",
            "        const uint8_t status = t->l1_status[k];",
            "        const uint8_t sub = t->l1_subsystem[k];",
            "        const uint8_t action = t->l1_action[k];",
            f"        if (((uint32_t)status < {P}N_STATUSES) && ((uint32_t)sub < {P}N_SUBSYSTEMS)",
            f"            && ((action == {P}ACTION_TURN_OFF) || (action == {P}ACTION_POWER_CYCLE))) {{",
            "            const uint32_t bit = (uint32_t)1u << ((uint32_t)status % 32u);",
            "            p->l1_rule[j] = (uint8_t)k;", "            p->l1_status[j] = status;",
            "            p->l1_subsystem[j] = sub;", "            p->l1_action[j] = action;",
            "            p->l1_any[(uint32_t)status / 32u] |= bit;",
            "            ++j;", "        }", "    }",
            "    p->l1_n_rules = (uint8_t)j;",
            "    p->l2_n_rows = (uint8_t)n2;",
            f"    for (k = 0u; k < {n2}u; ++k) {{",
            f"        for (w = 0u; w < {P}STATUS_WORDS; ++w) {{",
            "            p->l2_care[k][w] = 0u;", "            p->l2_value[k][w] = 0u;", "        }",
            "        p->l2_rule[k] = 0;", "        p->l2_if_active[k] = 0u;", "        p->l2_if_passive[k] = 0u;",
            "        p->l2_mode[k] = 0u;", "        p->l2_priority[k] = 0;", "    }",
            "    for (k = 0u; k < n2; ++k) {",
            f"        for (i = 0u; i < {P}L2_N_INPUTS; ++i) {{",
            "            const uint8_t cell = t->l2_in[i][k];",
            f"            const uint8_t status = {p}l2_input_status[i];",
            "            const uint32_t word = (uint32_t)status / 32u;",
            "            const uint32_t bit = (uint32_t)1u << ((uint32_t)status % 32u);",
            f"            if (cell == {P}L2_CELL_NOT_WORKING) {{",
            "                p->l2_care[k][word] |= bit;",
            f"            }} else if (cell == {P}L2_CELL_WORKING) {{",
            "                p->l2_care[k][word] |= bit;",
            "                p->l2_value[k][word] |= bit;",
            "            } else {",
            "                /* irrelevant ('-'), and any other value: the input does not decide */",
            "            }", "        }",
            "        p->l2_rule[k] = (int32_t)t->l2_row_number[k];",
            f"        p->l2_if_active[k] = {in_range}(t->l2_if_active[k], {P}N_ROLE_RESPONSES,",
            f"            (uint8_t){P}ROLE_RESPONSE_NO_SWITCH);",
            f"        p->l2_if_passive[k] = {in_range}(t->l2_if_passive[k], {P}N_ROLE_RESPONSES,",
            f"            (uint8_t){P}ROLE_RESPONSE_NO_SWITCH);",
            f"        p->l2_mode[k] = {in_range}(t->l2_mode[k], {P}N_MODE_RESPONSES,",
            f"            (uint8_t){P}MODE_RESPONSE_NO_MODE_SWITCH);",
            "        p->l2_priority[k] = t->l2_priority[k];", "    }", "}", "",
            f"static bool {p}prepared_l3(const {p}fr_prepared_t *p, const bool *statuses, uint8_t role,",
            f"    {p}decision_t *out)",
            "{",
            "    const uint8_t status = p->l3_status;",
            "    bool fired = false;",
            f"    if (((uint32_t)status < {P}N_STATUSES) && statuses[status]) {{",
            f"        out->level = {P}LEVEL_L3;", f"        out->rule_level = {P}LEVEL_L3;", "        out->rule = 0;",
            f"        out->mode_response = (int32_t){in_range}((role == {P}ACTIVE_ROLE) ? p->l3_if_active",
            f"            : p->l3_if_passive, {P}N_MODE_RESPONSES, (uint8_t){P}MODE_RESPONSE_NO_MODE_SWITCH);",
            "        out->priority = p->l3_priority;", "        fired = true;", "    }",
            "    return fired;", "}", "",
            "/* The first rule that applies, looked for only if one of their statuses is set. */",
            f"static bool {p}prepared_l1(const {p}fr_prepared_t *p, const uint32_t *s, const bool *statuses,",
            f"    const bool *subsystem_on, const uint8_t *power_cycles, {p}decision_t *out)",
            "{",
            f"    const uint32_t n = (p->l1_n_rules < {P}L1_N_RULES) ? p->l1_n_rules : {P}L1_N_RULES;",
            "    uint32_t any = 0u;", "    uint32_t w;", "    uint32_t j;", "    bool found = false;",
            f"    for (w = 0u; w < {P}STATUS_WORDS; ++w) {{", "        any |= s[w] & p->l1_any[w];", "    }",
            "    for (j = 0u; (any != 0u) && (j < n) && !found; ++j) {",
            "        const uint8_t status = p->l1_status[j];",
            "        const uint8_t sub = p->l1_subsystem[j];",
            "        const uint8_t action = p->l1_action[j];",
            f"        const bool valid = ((uint32_t)status < {P}N_STATUSES) && ((uint32_t)sub < {P}N_SUBSYSTEMS)",
            f"            && ((action == {P}ACTION_TURN_OFF) || (action == {P}ACTION_POWER_CYCLE))",
            f"            && ((uint32_t)p->l1_rule[j] < {P}L1_N_RULES);",
            "        if (valid && statuses[status] && subsystem_on[sub] &&",
            f"            ((action == {P}ACTION_TURN_OFF) || (power_cycles[sub] < p->l1_power_cycle_limit))) {{",
            f"            out->level = {P}LEVEL_L1;", f"            out->rule_level = {P}LEVEL_L1;",
            "            out->rule = (int32_t)p->l1_rule[j];", "            out->subsystem = (int32_t)sub;",
            "            out->action = (int32_t)action;", "            out->priority = p->l1_priority;",
            "            found = true;", "        }", "    }", "    return found;", "}", "",
            "/* The first row whose care statuses have its values; none with every input working. */",
            f"static bool {p}prepared_l2(const {p}fr_prepared_t *p, const uint32_t *s, uint8_t role,",
            f"    {p}decision_t *out)",
            "{",
            "    /* the statuses the L2 inputs read, as a set */",
            f"    static const uint32_t input_bits[{P}STATUS_WORDS] = {{",
            *[f"        {mask}" + ("," if w < words - 1 else "") for w, mask in enumerate(input_masks)],
            "    };",
            f"    const uint32_t n = (p->l2_n_rows < {P}L2_N_ROWS) ? p->l2_n_rows : {P}L2_N_ROWS;",
            "    bool all_working = true;", "    bool found = false;", "    uint32_t w;", "    uint32_t r;",
            f"    for (w = 0u; w < {P}STATUS_WORDS; ++w) {{",
            "        all_working = all_working && ((s[w] & input_bits[w]) == input_bits[w]);", "    }",
            "    for (r = 0u; (r < n) && !all_working && !found; ++r) {",
            "        uint32_t differ = 0u;",
            f"        for (w = 0u; w < {P}STATUS_WORDS; ++w) {{",
            "            differ |= (s[w] ^ p->l2_value[r][w]) & p->l2_care[r][w];", "        }",
            "        if (differ == 0u) {",
            f"            const uint8_t role_response = (role == {P}ACTIVE_ROLE) ? p->l2_if_active[r]",
            "                                                                  : p->l2_if_passive[r];",
            f"            out->level = {P}LEVEL_L2;", f"            out->rule_level = {P}LEVEL_L2;",
            "            out->rule = p->l2_rule[r];",
            f"            out->role_response = (int32_t){in_range}(role_response, {P}N_ROLE_RESPONSES,",
            f"                (uint8_t){P}ROLE_RESPONSE_NO_SWITCH);",
            f"            out->mode_response = (int32_t){in_range}(p->l2_mode[r], {P}N_MODE_RESPONSES,",
            f"                (uint8_t){P}MODE_RESPONSE_NO_MODE_SWITCH);",
            "            out->priority = p->l2_priority[r];",
            "            found = true;", "        }", "    }", "    return found;", "}", "",
            f"void {p}fr_decide_prepared(const {p}fr_prepared_t *p, const bool statuses[{P}N_STATUSES],",
            f"    uint8_t role, uint8_t regime, const bool subsystem_on[{P}N_SUBSYSTEMS],",
            f"    const uint8_t power_cycles[{P}N_SUBSYSTEMS], int32_t episode_priority,",
            f"    {p}decision_t *out)",
            "{",
            f"    const bool runs = (regime < {P}N_REGIMES) && {p}regime_fault_response[regime];",
            f"    uint32_t s[{P}STATUS_WORDS];",
            "    uint32_t k;", "    bool found = false;",
            "    /* the statuses as a set, once (no branch per status) */",
            *pack,
            f"    {p}decision_clear(out);",
            "    for (k = 0u; runs && (k < 3u) && !found; ++k) {",
            "        switch (p->order[k]) {",
            f"        case {P}LEVEL_L3:", f"            found = {p}prepared_l3(p, statuses, role, out);",
            "            break;",
            f"        case {P}LEVEL_L1:",
            f"            found = {p}prepared_l1(p, s, statuses, subsystem_on, power_cycles, out);",
            "            break;",
            f"        case {P}LEVEL_L2:", f"            found = {p}prepared_l2(p, s, role, out);",
            "            break;",
            "        default:", "            break;", "        }", "    }",
            f"    if (found && {p}regime_gated[regime] && (out->level != {P}LEVEL_L3)) {{ /* L3 is never gated */",
            f"        const bool passes = (p->gate == {P}GATE_HIGHER) ? (out->priority > episode_priority)",
            "                                                    : (out->priority >= episode_priority);",
            "        if (!passes) {", f"            out->level = {P}LEVEL_NONE;", "            out->gated = true;",
            "        }", "    }", "}", ""]

    def var_value(self, var: str, value) -> str:
        t = self.var_type[var]
        if t.kind == "enum":
            return f"{self.P}{upper(var)}_{upper(value)}"
        if t.kind == "bool":
            return "1" if value else "0"
        return str(int(value))

    def array_decls(self) -> list[str]:
        return [f"const {ctype} {name}[{max(len(values), 1)}]" for ctype, name, values, _ in self.arrays()]

    # -- source
    def source(self) -> str:
        m, p, P = self.m, self.p, self.P
        spec, fr = m.spec, m.fr
        L: list[str] = []
        w = L.extend
        w([f"/* {base(m)}.c - compiled fault-management logic of spec '{m.name}'.", " *"])
        w([f" * {line}" for line in m.header_lines()])
        w([" */", f'#include "{base(m)}.h"', "",
           "/* ---------------------------------------------------------------- tables */", ""])
        for ctype, name, values, comment in self.arrays():
            per = 4 if ctype == "uint32_t" or any(len(v) > 24 for v in values) else 8
            w(_array(ctype, name, values, per_line=per, comment=comment))
            L.append("")
        inputs = ", ".join(f"{p}l2_in_{name}" for name in fr.l2.inputs)
        order = ", ".join(f"{P}LEVEL_{lv}" for lv in fr.order)
        w([f"const {p}fr_tables_t {p}fr_default_tables = {{",
           f"    {{ {order} }},",
           f"    {P}GATE_{upper(fr.offnominal_gate)},",
           f"    {P}STATUS_{upper(fr.l3.status)},",
           f"    {P}MODE_RESPONSE_{upper(fr.l3.if_active)},",
           f"    {P}MODE_RESPONSE_{upper(fr.l3.if_passive)},",
           f"    {fr.l3.priority},",
           f"    {P}L1_N_RULES,",
           f"    {fr.l1.power_cycle_limit},",
           f"    {fr.l1.priority},",
           f"    {p}l1_status, {p}l1_subsystem, {p}l1_action,",
           f"    {P}L2_N_ROWS,",
           f"    {{ {inputs} }},",
           f"    {p}l2_row_number, {p}l2_if_active, {p}l2_if_passive, {p}l2_mode, {p}l2_priority",
           "};", "",
           f"const {p}fd_table_t {p}fd_default_table = {{",
           f"    {P}FD_N_ROWS,",
           f"    {p}fd_signal, {p}fd_combine, {p}fd_compare, {p}fd_threshold, {p}fd_persistence_s, {p}fd_status",
           "};", ""])
        if fr.l1.power_cycle_limit > 255 or not (0 <= fr.l1.power_cycle_limit):
            raise CodegenError("c", [f"power_cycle_limit {fr.l1.power_cycle_limit} does not fit uint8_t"])
        w(["/* ---------------------------------------------------------------- fault response */", "",
           f"static void {p}decision_clear({p}decision_t *d)", "{",
           f"    d->level = {P}LEVEL_NONE;", f"    d->rule_level = {P}LEVEL_NONE;", "    d->rule = -1;",
           f"    d->role_response = {P}ROLE_RESPONSE_NO_SWITCH;",
           f"    d->mode_response = {P}MODE_RESPONSE_NO_MODE_SWITCH;",
           "    d->subsystem = -1;", f"    d->action = {P}ACTION_NONE;", "    d->priority = -1;",
           "    d->gated = false;", "}", "",
           "/* An FR scalar parameter, or the spec's value when it is out of range. */",
           f"static uint8_t {p}in_range(uint8_t value, uint32_t count, uint8_t fallback)", "{",
           "    return ((uint32_t)value < count) ? value : fallback;", "}", "",
           f"static bool {p}try_l3(const {p}fr_tables_t *t, const bool *statuses, uint8_t role, {p}decision_t *out)",
           "{",
           f"    const {p}fr_tables_t *d = &{p}fr_default_tables;",
           f"    const uint8_t status = {p}in_range(t->l3_status, {P}N_STATUSES, d->l3_status);",
           "    bool fired = false;",
           "    if (statuses[status]) {",
           f"        out->level = {P}LEVEL_L3;", f"        out->rule_level = {P}LEVEL_L3;", "        out->rule = 0;",
           f"        if (role == {P}ACTIVE_ROLE) {{",
           f"            out->mode_response = {p}in_range(t->l3_if_active, {P}N_MODE_RESPONSES, d->l3_if_active);",
           "        } else {",
           f"            out->mode_response = {p}in_range(t->l3_if_passive, {P}N_MODE_RESPONSES, d->l3_if_passive);",
           "        }",
           "        out->priority = t->l3_priority;", "        fired = true;", "    }",
           "    return fired;", "}", "",
           f"static bool {p}try_l1(const {p}fr_tables_t *t, const bool *statuses, const bool *subsystem_on,",
           f"    const uint8_t *power_cycles, {p}decision_t *out)",
           "{",
           f"    const uint32_t n = (t->l1_n_rules < {P}L1_N_RULES) ? t->l1_n_rules : {P}L1_N_RULES;",
           "    uint32_t k;",
           "    bool found = false;",
           "    for (k = 0u; (k < n) && !found; ++k) {",
           "        const uint8_t status = t->l1_status[k];",
           "        const uint8_t sub = t->l1_subsystem[k];",
           "        const uint8_t action = t->l1_action[k];",
           f"        const bool valid = ((uint32_t)status < {P}N_STATUSES) && ((uint32_t)sub < {P}N_SUBSYSTEMS)",
           f"            && ((action == {P}ACTION_TURN_OFF) || (action == {P}ACTION_POWER_CYCLE));",
           "        if (valid && statuses[status] && subsystem_on[sub] &&",
           f"            ((action == {P}ACTION_TURN_OFF) || (power_cycles[sub] < t->l1_power_cycle_limit))) {{",
           f"            out->level = {P}LEVEL_L1;", f"            out->rule_level = {P}LEVEL_L1;",
           "            out->rule = (int32_t)k;", "            out->subsystem = (int32_t)sub;",
           "            out->action = (int32_t)action;", "            out->priority = t->l1_priority;",
           "            found = true;", "        }", "    }", "    return found;", "}", "",
           "/* First matching row. With every input working there is no formation fault and",
           " * nothing to respond to, whichever row matches. Cells other than 0 and 1 are",
           " * irrelevant ('-'). */",
           f"static bool {p}try_l2(const {p}fr_tables_t *t, const bool *statuses, uint8_t role, {p}decision_t *out)",
           "{",
           f"    const uint32_t n = (t->l2_n_rows < {P}L2_N_ROWS) ? t->l2_n_rows : {P}L2_N_ROWS;",
           f"    bool bit[{P}L2_N_INPUTS];", "    bool all_working = true;", "    bool found = false;",
           "    uint32_t i;", "    uint32_t r;",
           f"    for (i = 0u; i < {P}L2_N_INPUTS; ++i) {{",
           f"        bit[i] = statuses[{p}l2_input_status[i]];", "        all_working = all_working && bit[i];",
           "    }",
           "    for (r = 0u; (r < n) && !all_working && !found; ++r) {",
           "        bool match = true;",
           f"        for (i = 0u; (i < {P}L2_N_INPUTS) && match; ++i) {{",
           "            const uint8_t cell = t->l2_in[i][r];",
           f"            if (cell == {P}L2_CELL_NOT_WORKING) {{",
           "                match = !bit[i];",
           f"            }} else if (cell == {P}L2_CELL_WORKING) {{",
           "                match = bit[i];",
           "            } else {",
           "                /* irrelevant ('-'), and any other value: the input does not decide */",
           "            }", "        }",
           "        if (match) {",
           f"            const uint8_t role_response = (role == {P}ACTIVE_ROLE) ? t->l2_if_active[r]",
           "                                                                  : t->l2_if_passive[r];",
           f"            out->level = {P}LEVEL_L2;", f"            out->rule_level = {P}LEVEL_L2;",
           "            out->rule = (int32_t)t->l2_row_number[r];",
           f"            out->role_response = (int32_t){p}in_range(role_response, {P}N_ROLE_RESPONSES,",
           f"                (uint8_t){P}ROLE_RESPONSE_NO_SWITCH);",
           f"            out->mode_response = (int32_t){p}in_range(t->l2_mode[r], {P}N_MODE_RESPONSES,",
           f"                (uint8_t){P}MODE_RESPONSE_NO_MODE_SWITCH);",
           "            out->priority = t->l2_priority[r];",
           "            found = true;", "        }", "    }", "    return found;", "}", "",
           f"void {p}fr_decide(const {p}fr_tables_t *t, const bool statuses[{P}N_STATUSES],",
           f"    uint8_t role, uint8_t regime, const bool subsystem_on[{P}N_SUBSYSTEMS],",
           f"    const uint8_t power_cycles[{P}N_SUBSYSTEMS], int32_t episode_priority,",
           f"    {p}decision_t *out)",
           "{",
           f"    const bool runs = (regime < {P}N_REGIMES) && {p}regime_fault_response[regime];",
           "    uint32_t k;", "    bool found = false;",
           f"    {p}decision_clear(out);",
           "    for (k = 0u; runs && (k < 3u) && !found; ++k) {",
           "        const uint8_t level = t->order[k];",
           f"        switch (((level >= (uint8_t){P}LEVEL_L1) && (level <= (uint8_t){P}LEVEL_L3)) ? level",
           f"                : {p}fr_default_tables.order[k]) {{",
           f"        case {P}LEVEL_L3:", f"            found = {p}try_l3(t, statuses, role, out);",
           "            break;",
           f"        case {P}LEVEL_L1:",
           f"            found = {p}try_l1(t, statuses, subsystem_on, power_cycles, out);", "            break;",
           f"        case {P}LEVEL_L2:", f"            found = {p}try_l2(t, statuses, role, out);",
           "            break;",
           "        default:", "            break;", "        }", "    }",
           f"    if (found && {p}regime_gated[regime] && (out->level != {P}LEVEL_L3)) {{ /* L3 is never gated */",
           f"        const uint8_t gate = {p}in_range(t->gate, {P}N_GATES, {p}fr_default_tables.gate);",
           f"        const bool passes = (gate == {P}GATE_HIGHER) ? (out->priority > episode_priority)",
           "                                                    : (out->priority >= episode_priority);",
           "        if (!passes) {", f"            out->level = {P}LEVEL_NONE;", "            out->gated = true;",
           "        }", "    }", "}", ""])
        w(self.prepared())
        w(self.validity())
        # guards
        L.append("/* ---------------------------------------------------------------- mission modes */")
        L.append("")
        if self.uses_div:
            w([f"static double {p}div(double a, double b)", "{",
               "    return (b != 0.0) ? a / b : 0.0; /* total division, as the runtime and the proofs */",
               "}", ""])
        w([f"static bool {p}guard(uint8_t id, uint8_t mode, uint8_t role, uint8_t regime, const int32_t *vars,",
           "    const bool *statuses)", "{",
           "    bool holds = false;",
           "    (void)mode;", "    (void)role;", "    (void)regime;", "    (void)vars;", "    (void)statuses;",
           "    switch (id) {"])
        for k, code in enumerate(self.guards, start=1):
            users = [t for t in m.guarded_transitions if self.guard_of[t.id] == k]
            L.append(f"    case {k}: /* {one_line(users[0].guard_text, True)} ({', '.join(t.id for t in users)}) */")
            L.append(f"        holds = {code};")
            L.append("        break;")
        w(["    default:", "        holds = false;", "        break;", "    }", "    return holds;", "}", "",
           f"int32_t {p}mode_fire(uint8_t *mode, int32_t vars[{P}N_VARS], uint8_t trigger, uint8_t origin,",
           f"    uint8_t role, uint8_t regime, const bool statuses[{P}N_STATUSES])",
           "{",
           f"    const uint8_t want = (origin == {P}ORIGIN_GROUND) ? {P}KIND_COMMAND : {P}KIND_AUTONOMOUS;",
           f"    int32_t fired = {P}NO_TRANSITION;",
           "    uint32_t i;", "    uint32_t k;",
           f"    for (i = 0u; (i < {P}N_MODE_TRANSITIONS) && (fired < 0); ++i) {{",
           f"        const bool edge = ({p}mt_source[i] == *mode) && ({p}mt_trigger[i] == trigger)"
           f" && ({p}mt_kind[i] == want);",
           f"        const bool allowed = (want != {P}KIND_AUTONOMOUS)",
           f"            || ((regime < 32u) && (({p}mt_regimes[i] & ((uint32_t)1u << regime)) != 0u));",
           f"        if (edge && allowed && (({p}mt_guard[i] == 0u)",
           f"                || {p}guard({p}mt_guard[i], *mode, role, regime, vars, statuses))) {{",
           f"            for (k = {p}mt_sets_start[i]; k < ((uint32_t){p}mt_sets_start[i] + {p}mt_sets_count[i]);"
           " ++k) {",
           f"                vars[{p}mt_set_var[k]] = {p}mt_set_value[k];", "            }",
           f"            *mode = {p}mt_target[i];", "            fired = (int32_t)i;", "        }", "    }",
           "    return fired;", "}", "",
           "/* ---------------------------------------------------------------- regimes, bus, roles */", "",
           f"int32_t {p}regime_fire(uint8_t *regime, uint8_t trigger)", "{",
           f"    int32_t fired = {P}NO_TRANSITION;",
           "    uint32_t n;",
           f"    for (n = {P}N_REGIME_TRANSITIONS; (n > 0u) && (fired < 0); --n) {{ /* the last declared edge wins */",
           "        const uint32_t i = n - 1u;",
           f"        if (({p}rt_source[i] == *regime) && ({p}rt_trigger[i] == trigger)) {{",
           f"            *regime = {p}rt_target[i];", "            fired = (int32_t)i;", "        }", "    }",
           "    return fired;", "}", "",
           f"int32_t {p}bus_fire(uint8_t *bus, uint8_t trigger)", "{",
           f"    int32_t fired = {P}NO_TRANSITION;",
           "    uint32_t n;",
           f"    for (n = {P}N_BUS_TRANSITIONS; (n > 0u) && (fired < 0); --n) {{ /* the last declared edge wins */",
           "        const uint32_t i = n - 1u;",
           f"        if (({p}bt_source[i] == *bus) && ({p}bt_trigger[i] == trigger)) {{",
           f"            *bus = {p}bt_target[i];", "            fired = (int32_t)i;", "        }", "    }",
           "    return fired;", "}", "",
           f"static bool {p}accept_when(uint8_t mode, uint8_t role, uint8_t regime, const int32_t *vars,",
           "    const bool *statuses)", "{",
           "    (void)mode;", "    (void)role;", "    (void)regime;", "    (void)vars;", "    (void)statuses;",
           f"    /* {one_line(spec.role_switch.accept_when_text, True)} */",
           f"    return {self.accept_code};", "}", "",
           f"bool {p}role_switch_accepted(int64_t message_epoch, int64_t epoch, uint8_t mode, uint8_t role,",
           f"    uint8_t regime, const int32_t vars[{P}N_VARS], const bool statuses[{P}N_STATUSES])",
           "{",
           f"    const bool allowed = {p}accept_when(mode, role, regime, vars, statuses);",
           *(["    return (message_epoch > epoch) && allowed;"] if spec.role_switch.epochs else
             ["    (void)message_epoch;", "    (void)epoch;", "    return allowed; /* epochs: false */"]),
           "}", "",
           f"bool {p}recv_switch_promotes(uint8_t role_response, uint8_t mode, uint8_t role, uint8_t regime,",
           f"    const int32_t vars[{P}N_VARS], const bool statuses[{P}N_STATUSES])",
           "{",
           *([f"    return role_response == {P}ROLE_RESPONSE_RECV_SWITCH && role == {P}PASSIVE_ROLE",
              f"        && {p}accept_when(mode, role, regime, vars, statuses);"]
             if spec.role_switch.recv_switch == "self_promote" else
             ["    (void)role_response;", "    (void)mode;", "    (void)role;", "    (void)regime;", "    (void)vars;",
              "    (void)statuses;", "    return false; /* recv_switch: on_command */"]),
           "}", "",
           "/* ---------------------------------------------------------------- fault detection */", "",
           f"void {p}fd_reset({p}fd_state_t *state)", "{", "    uint32_t i;",
           f"    for (i = 0u; i < {P}FD_MAX_ROWS; ++i) {{", "        state->run[i] = 0u;", "    }",
           f"    for (i = 0u; i < {P}N_STATUSES; ++i) {{",
           f"        state->last[i] = {p}status_working[i];", "    }", "}", "",
           f"static bool {p}fd_holds(uint8_t op, double value, double threshold)", "{",
           "    bool holds = false;",
           "    switch (op) {",
           *[line for name, op in (("EQ", "=="), ("NE", "!="), ("LT", "<"), ("LE", "<="), ("GT", ">"), ("GE", ">="))
             for line in (f"    case {P}CMP_{name}:", f"        holds = (value {op} threshold);", "        break;")],
           "    default:", "        holds = false; /* an unknown comparison never holds */", "        break;", "    }",
           "    return holds;", "}", "",
           f"bool {p}fd_step(const {p}fd_table_t *t, double period_s, {p}fd_state_t *state,",
           f"    double values[{P}N_SIGNALS], bool statuses[{P}N_STATUSES])",
           "{",
           f"    const uint32_t n = (t->n_rows < {P}FD_MAX_ROWS) ? t->n_rows : {P}FD_MAX_ROWS;",
           "    uint32_t r;", "    uint32_t i;", "    bool acc = false;", "    bool changed = false;",
           "    for (r = 0u; r < n; ++r) {",
           "        const uint8_t status = t->status[r];",
           "        const uint8_t signal = t->signal[r];",
           "        const bool first = (r == 0u) || (t->status[r - 1u] != status);",
           "        const bool last = ((r + 1u) >= n) || (t->status[r + 1u] != status);",
           f"        const bool valid = ((uint32_t)signal < {P}N_SIGNALS) && ((uint32_t)status < {P}N_STATUSES);",
           "        bool fired = false;",
           f"        if (valid && {p}fd_holds(t->compare[r], values[signal], t->threshold[r])) {{",
           "            uint32_t held;",
           "            if (state->run[r] < UINT32_MAX) {", "                state->run[r] += 1u;", "            }",
           "            held = state->run[r] - 1u;",
           "            /* held on every sample for at least the persistence (as the runtime) */",
           "            fired = ((((double)held * period_s) + 1e-9) >= t->persistence_s[r]);",
           "        } else {", "            state->run[r] = 0u;", "        }",
           "        if (first) {", "            acc = fired;",
           f"        }} else if (t->combine[r] == {P}COMBINE_AND) {{", "            acc = acc && fired;",
           "        } else {", "            acc = acc || fired;", "        }",
           f"        if (last && ((uint32_t)status < {P}N_STATUSES)) {{",
           f"            const bool value = {p}status_working[status] ? !acc : acc;",
           "            statuses[status] = value;",
           f"            values[{P}N_CHANNELS + status] = value ? 1.0 : 0.0;",
           "        }", "    }",
           f"    for (i = 0u; i < {P}N_STATUSES; ++i) {{",
           "        if (statuses[i] != state->last[i]) {", "            changed = true;", "        }", "    }",
           "    if (changed) {",
           f"        for (i = 0u; i < {P}N_STATUSES; ++i) {{", "            state->last[i] = statuses[i];", "        }",
           "    }", "    return changed;", "}"])
        return "\n".join(L) + "\n"
